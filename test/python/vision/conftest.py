"""Fixtures of the vision suite: the arm, a CLI runner, synthetic cameras and scenes."""
import json

import pytest

from redarm.arm import default_arm
from redarm.cli import main


@pytest.fixture(scope="session")
def arm():
    return default_arm()


@pytest.fixture
def cli(capsys):
    def run(*argv):
        code = main([str(a) for a in argv])
        out, err = capsys.readouterr()
        doc = json.loads(out) if "--json" in argv and out.strip() and out.lstrip().startswith("{") else None
        return code, doc, out, err
    return run

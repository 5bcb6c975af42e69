"""Shared fixtures of the planners' suite: the arm, and a CLI runner that captures exit and output."""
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
        code = main(list(argv))
        out, err = capsys.readouterr()
        doc = json.loads(out) if "--json" in argv and out.strip() else None
        return code, doc, out, err
    return run

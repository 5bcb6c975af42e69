"""Fixtures for the bridge tests: a fake Mega on a pty and a bridge in a thread in front of it."""
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

from bridge_util import make_bridge  # noqa: E402
from fake_mega import FakeMega  # noqa: E402


@pytest.fixture
def mega():
    m = FakeMega()
    yield m
    m.close()


@pytest.fixture
def bridge(mega):
    b = make_bridge(mega.path)
    yield b
    b.stop()

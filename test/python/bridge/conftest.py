"""Fixtures for the bridge tests: a fake Mega on a pty and a bridge in a thread in front of it."""
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

from fake_mega import FakeMega  # noqa: E402
from redarm.bridge import BridgeThread, Policy  # noqa: E402


@pytest.fixture
def mega():
    m = FakeMega()
    yield m
    m.close()


FAKE_PROTOCOL = Path(__file__).resolve().parent / "fake_protocol.json"


def make_bridge(port, **policy):
    """A bridge on a free port; /protocol.json is the fake Mega's table (the kernel's may not exist yet)."""
    from redarm.bridge.static import StaticFiles

    base = dict(line_max=96, status_ms=100)
    base.update(policy)
    return BridgeThread(port, "127.0.0.1", 0, policy=Policy(**base),
                        static=StaticFiles(protocol_json=FAKE_PROTOCOL))


@pytest.fixture
def bridge(mega):
    b = make_bridge(mega.path)
    yield b
    b.stop()

"""Helpers for the bridge tests (imported by name; conftest.py only holds fixtures)."""
import time
from pathlib import Path

from redarm.bridge import BridgeThread, Policy
from redarm.bridge.static import StaticFiles

FAKE_PROTOCOL = Path(__file__).resolve().parent / "fake_protocol.json"


def make_bridge(port, **policy):
    """A bridge on a free port; /protocol.json is the fake Mega's table (the kernel's may change)."""
    base = dict(line_max=96, status_ms=100)
    base.update(policy)
    return BridgeThread(port, "127.0.0.1", 0, policy=Policy(**base),
                        static=StaticFiles(protocol_json=FAKE_PROTOCOL))


def wait_for(pred, timeout=10.0):
    """Poll pred until it holds or the timeout passes; returns whether it held."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if pred():
            return True
        time.sleep(0.01)
    return False

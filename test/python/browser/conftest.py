"""Browser fixtures: one headless Chromium per module (helpers in browser_util.py)."""
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

from browser_util import new_driver, quit_driver  # noqa: E402


@pytest.fixture(scope="module")
def driver():
    drv = new_driver()
    yield drv
    quit_driver(drv)

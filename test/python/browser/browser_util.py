"""Helpers for the browser tests: Chromium through chromedriver, screenshots, metrics, waiting."""
import json
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "bridge"))
ROOT = HERE.parents[2]
ARTIFACTS = ROOT / "test-artifacts" / "browser"
CHROMIUM, CHROMEDRIVER = "/usr/bin/chromium", "/usr/bin/chromedriver"


def record_metric(name: str, value):
    """Measured figures go to test-artifacts/browser/metrics.json (reported, not only asserted)."""
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    path = ARTIFACTS / "metrics.json"
    data = json.loads(path.read_text()) if path.exists() else {}
    data[name] = value
    path.write_text(json.dumps(data, indent=2) + "\n")


def new_driver(width=1400, height=900):
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    if not (os.path.exists(CHROMIUM) and os.path.exists(CHROMEDRIVER)):
        pytest.skip("Debian's chromium and chromium-driver are not installed (mk/deps.mk installs them)")
    profile = tempfile.mkdtemp(prefix="redarm-chromium-")
    opts = webdriver.ChromeOptions()
    opts.binary_location = CHROMIUM
    for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
              "--disable-dev-shm-usage", "--no-first-run", f"--user-data-dir={profile}",
              f"--window-size={width},{height}"):
        opts.add_argument(a)
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    drv = webdriver.Chrome(service=Service(CHROMEDRIVER), options=opts)
    drv.set_page_load_timeout(20)
    drv._redarm_profile = profile
    return drv


def quit_driver(drv):
    try:
        drv.quit()
    finally:
        shutil.rmtree(drv._redarm_profile, ignore_errors=True)


def shot(drv, name: str) -> Path:
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    path = ARTIFACTS / f"{name}.png"
    drv.save_screenshot(str(path))
    return path


# waits return as soon as their condition holds; the slack only matters on a machine so
# loaded (8 developers on 2 cores) that the browser runs several times slower than usual
SLACK = float(os.environ.get("REDARM_TEST_SLACK", "3"))


def wait_until(pred, timeout=5.0, what="condition"):
    end = time.monotonic() + timeout * SLACK
    last = None
    while time.monotonic() < end:
        try:
            last = pred()
            if last:
                return last
        except Exception as exc:  # noqa: BLE001 - the page may be mid-update; retry until timeout
            last = exc
        time.sleep(0.02)
    raise AssertionError(f"timed out waiting for {what} (last: {last!r})")


def js_errors(drv):
    return [e for e in drv.get_log("browser") if e["level"] == "SEVERE" and "favicon" not in e["message"]]

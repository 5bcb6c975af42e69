"""The UI's own kinematics (web-ui/js/kin.js, run in Chromium) against the host's redarm.kinematics and zones."""
import json
import subprocess
import sys

import numpy as np
import pytest
from selenium.webdriver.common.by import By

from browser_util import wait_until
from fake_mega import FakeMega
from redarm.bridge import BridgeThread, Policy
from redarm.kinematics import classify, fk

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")
TYPES = ("RR", "RL", "LR", "LL")


@pytest.fixture(scope="module")
def page(driver):
    mega = FakeMega()
    br = BridgeThread(mega.path, "127.0.0.1", 0, policy=Policy(line_max=96))
    driver.get(br.url)
    wait_until(lambda: driver.execute_script("return !!(window.redarm && window.redarm.arm)"), 8, "the arm loaded")
    yield driver
    br.stop()
    mega.close()


def test_fk_and_ik_agree_with_python(page):
    rng = np.random.default_rng(7)
    q = rng.uniform(-85, 85, size=(200, 4))
    js = page.execute_script(
        "const a = window.redarm.arm; return arguments[0].map(q => { const p = a.fk(q);"
        " const s = a.ik(p.x, p.y, {phi: p.phi, type: (q[1] < 0 ? 'L' : 'R') + (q[2] < 0 ? 'L' : 'R'), fromDeg: q});"
        " return [p.x, p.y, p.phi, s]; });", q.tolist())
    ref = fk(np.radians(q))
    for (x, y, phi, sol), r, qq in zip(js, ref, q):
        assert abs(x - r[0]) < 1e-9 and abs(y - r[1]) < 1e-9 and abs(np.radians(phi) - r[3]) < 1e-9
        assert sol is not None, f"no IK for a reachable pose {qq}"
        back = fk(np.radians(sol))
        assert abs(back[0] - r[0]) < 0.5 and abs(back[1] - r[1]) < 0.5, "IK lands on the target (sampled psi)"
        assert TYPES[int(classify(np.radians(sol)))] == TYPES[int(classify(np.radians(qq)))]
        assert all(-90 - 1e-9 <= v <= 90 + 1e-9 for v in sol)


def test_zone_map_matches_redarm_zones(page):
    out = subprocess.run([sys.executable, "-m", "redarm", "zones", "--json"], capture_output=True, text=True, timeout=120)
    if out.returncode != 0:
        pytest.skip(f"redarm zones is not available: {out.stderr.strip()[:200]}")
    ref = {",".join(sorted(t["types"])): t["area_mm2"] for t in json.loads(out.stdout)["type_sets"]}
    js = page.execute_script(
        "const z = window.redarm.arm.zones(4); const T = ['RR','RL','LR','LL'];"
        "return [...z.area.entries()].map(([m, a]) => [T.filter((_, i) => m & (1 << i)).sort().join(','), a]);")
    mine = dict(js)
    big = {k for k, a in ref.items() if a > 1500}
    assert big <= set(mine), (sorted(big - set(mine)))
    for k in big:
        assert abs(mine[k] - ref[k]) / ref[k] < 0.1, (k, mine[k], ref[k])  # forward sampling dilates borders a little
    legend = page.find_elements(By.CSS_SELECTOR, "#legend div")
    assert len(legend) >= len(big)

"""The web UI on the virtual robot: the real kernel ELF under `redarm sim --headless --fast`, behind the bridge.

Turn the motors on, move a joint slider, see the servo models reach the angle (the sim trace) and
the drawing follow; press stop and see motion end. Skipped, with the reason, until the kernel ELF
answers M115 on the simulator (the kernel and sim areas land it on main).
"""
import json
import subprocess
import sys
import time

import pytest
import serial
from selenium.webdriver.common.by import By

from browser_util import record_metric, shot, wait_until
from redarm.paths import FIRMWARE_ELF
from redarm.sim.trace import TraceReader

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")
QUANTUM_DEG = 0.4  # the DRS-0101 counts 0.325 deg


def kernel_answers(port: str) -> str:
    """The kernel's M115 line on `port`, or '' when the ELF does not speak the protocol."""
    with serial.Serial(port, 115200, timeout=0.2) as s:
        s.reset_input_buffer()
        end = time.monotonic() + 4
        buf = b""
        s.write(b"M115\n")
        while time.monotonic() < end:
            buf += s.read(256)
            for line in buf.decode("ascii", "replace").splitlines():
                if line.startswith("FIRMWARE_NAME:redarm"):
                    return line
    return ""


@pytest.fixture(scope="module")
def robot():
    if not FIRMWARE_ELF.exists():
        pytest.skip(f"{FIRMWARE_ELF} is not built (make firmware)")
    proc = subprocess.Popen([sys.executable, "-m", "redarm", "sim", "--headless", "--fast"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = proc.stdout.readline()
        try:
            info = json.loads(line)
        except ValueError:
            proc.kill()
            pytest.skip(f"redarm sim --headless did not start: {line!r} {proc.stderr.read()[:300]!r}")
        m115 = kernel_answers(info["usb"])
        if not m115:
            pytest.skip("the kernel ELF on main does not answer M115 on the simulator yet")
        # the bridge as users run it, in its own process (the trace reading here must not slow it)
        serve = subprocess.Popen([sys.executable, "-m", "redarm", "serve", info["wifi"], "--http", "127.0.0.1:0",
                                  "--json"], stdout=subprocess.PIPE, text=True)
        try:
            br = Served(json.loads(serve.stdout.readline()))
            yield info, br, TraceReader(info["trace"])
        finally:
            serve.terminate()
            serve.wait(10)
    finally:
        proc.terminate()
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:
            proc.kill()


class Served:
    """What the tests need of a bridge started by `redarm serve --json`."""

    def __init__(self, announce: dict):
        self.url, self.ws_url = announce["url"], announce["ws"]


def el(drv, id_):
    return drv.find_element(By.ID, id_)


def ensure_ui(driver, br):
    """Each test may run alone: open the UI on this bridge unless it is open already."""
    if not driver.current_url.startswith(br.url):
        driver.get(br.url)
    wait_until(lambda: "in control" in el(driver, "conn").text, 10, "the UI online")
    wait_until(lambda: el(driver, "state").text in ("idle", "holding", "stopped"), 10, "a status from the kernel")


def joints_deg(trace):
    return trace.last_joints()


def test_motors_slider_servos_and_drawing(robot, driver):
    info, br, trace = robot
    ensure_ui(driver, br)
    if el(driver, "motors").get_attribute("aria-pressed") != "true":
        el(driver, "motors").click()
    wait_until(lambda: el(driver, "state").text == "holding", 10, "motors on (state holding)")
    slider = el(driver, "j0")
    w = slider.rect["width"]
    from selenium.webdriver.common.action_chains import ActionChains
    ActionChains(driver).move_to_element_with_offset(slider, int(0.25 * (w - 16)), 0).click().perform()
    target = float(slider.get_attribute("value"))
    assert 20 < target < 90
    wait_until(lambda: abs(joints_deg(trace)[0] - target) < QUANTUM_DEG, 20, f"servo 1 at {target} in the trace")
    wait_until(lambda: abs(driver.execute_script(
        "const d = window.redarm.metrics.draws; return d[d.length - 1].A;") - target) < QUANTUM_DEG, 5,
        "the drawing at the angle")
    # and M114 says so too
    driver.find_element(By.CSS_SELECTOR, '[data-tab="console"]').click()
    el(driver, "kin").send_keys("M114\n")
    data = wait_until(lambda: [e.text for e in driver.find_elements(By.CSS_SELECTOR, "#log .data") if "A:" in e.text], 5, "M114")
    a = float(data[-1].split("A:")[1].split()[0])
    assert abs(a - target) < QUANTUM_DEG
    shot(driver, "sim-moved")


def test_stop_ends_motion_on_the_virtual_robot(robot, driver):
    info, br, trace = robot
    ensure_ui(driver, br)
    driver.find_element(By.CSS_SELECTOR, '[data-tab="move"]').click()
    el(driver, "feed").clear()
    el(driver, "feed").send_keys("300")  # deg/min: slow enough to stop mid-move even with --fast
    slider = el(driver, "j1")
    w = slider.rect["width"]
    from selenium.webdriver.common.action_chains import ActionChains
    start = joints_deg(trace)[1]
    ActionChains(driver).move_to_element_with_offset(slider, int(0.45 * (w - 16)), 0).click().perform()
    wait_until(lambda: abs(joints_deg(trace)[1] - start) > 3, 10, "joint 2 moving")
    t0 = time.monotonic()
    el(driver, "stop").click()
    wait_until(lambda: el(driver, "state").text == "stopped", 5, "the UI shows stopped")
    record_metric("sim_stop_click_to_stopped_shown_ms", round((time.monotonic() - t0) * 1000, 1))
    record_metric("sim_stop_click_to_stop_event_in_page_ms", round(driver.execute_script(
        "return window.redarm.metrics.stop_to_event_ms"), 1))
    time.sleep(0.3)
    held = joints_deg(trace)[1]
    time.sleep(1.0)
    assert abs(joints_deg(trace)[1] - held) < QUANTUM_DEG, "motion ended"
    sent = [e.get_attribute("textContent") for e in driver.find_elements(By.CSS_SELECTOR, "#log .tx")]
    line = [s for s in sent if s.startswith("G1 B")][-1]  # a speed was given: G1 at F
    assert line.endswith("F300")
    target = float(line.split()[1][1:])
    assert abs(held - target) > 2, f"stopped at {held} short of the target {target}"
    rx_stop = [e for e in trace.of_kind("uart") if e.get("port") == "wifi" and e.get("dir") == "rx" and "21" in [e["hex"][i:i + 2] for i in range(0, len(e.get("hex", "")), 2)]]
    moves = [e for e in trace.of_kind("joints") if rx_stop and e["t_s"] >= rx_stop[-1]["t_s"]]
    last_change = next((e["t_s"] for e in reversed(moves) if abs(e["deg"][1] - held) >= 0.3), rx_stop[-1]["t_s"] if rx_stop else None)
    if rx_stop:
        record_metric("sim_stop_byte_to_motion_end_s", round(last_change - rx_stop[-1]["t_s"], 4))
    shot(driver, "sim-stopped")
    el(driver, "clear").click()
    wait_until(lambda: el(driver, "state").text == "holding", 5, "M999 back to holding")


def test_cartesian_target_with_a_chosen_type(robot, driver):
    import numpy as np
    from selenium.webdriver.support.ui import Select

    from redarm.kinematics import fk

    info, br, trace = robot
    ensure_ui(driver, br)
    driver.find_element(By.CSS_SELECTOR, '[data-tab="move"]').click()
    if el(driver, "state").text == "stopped":
        el(driver, "clear").click()
    if el(driver, "motors").get_attribute("aria-pressed") != "true":
        el(driver, "motors").click()
    wait_until(lambda: el(driver, "state").text == "holding", 5, "holding")
    el(driver, "feed").clear()
    for id_, v in (("cx", "220"), ("cy", "80")):
        el(driver, id_).clear()
        el(driver, id_).send_keys(v)
    Select(el(driver, "ctype")).select_by_visible_text("LL")
    assert "LL" in el(driver, "cnote").text, "the UI's own IK previews an LL solution"
    el(driver, "cgo").click()
    sent = wait_until(lambda: [e.get_attribute("textContent") for e in driver.find_elements(By.CSS_SELECTOR, "#log .tx")
                               if "X220" in e.get_attribute("textContent")], 5, "the Cartesian line")
    assert sent[-1].startswith("G0 X220 Y80") and "TLL" in sent[-1], sent[-1]

    def arrived():
        q = joints_deg(trace)
        x, y = fk(np.radians(q))[:2]
        return q[1] < 0 and q[2] < 0 and abs(x - 220) < 3 and abs(y - 80) < 3 and q
    q = wait_until(arrived, 20, "the servos at (220, 80) in an LL configuration")
    wait_until(lambda: "LL" in el(driver, "readout").text, 3, "the readout shows the type")
    shot(driver, "sim-cartesian-LL")
    assert all(-90 - QUANTUM_DEG <= v <= 90 + QUANTUM_DEG for v in q), q  # the servo counts 0.325 deg


def test_servo_health_from_the_kernel_diagnostics(robot, driver):
    info, br, trace = robot
    ensure_ui(driver, br)
    driver.find_element(By.CSS_SELECTOR, '[data-tab="health"]').click()
    el(driver, "hquery").click()
    cards = wait_until(lambda: (lambda cs: len(cs) == 4 and cs)([c for c in driver.execute_script(
        "return [...document.querySelectorAll('#servos .servo')].map(c => c.textContent)") if c.startswith("servo")]),
        5, "four servo cards from M122")
    assert len(cards) == 4 and all(" V" in c for c in cards), cards
    shot(driver, "sim-health")


def test_sequence_saved_to_the_robot_and_loaded_back(robot, driver):
    info, br, trace = robot
    ensure_ui(driver, br)
    if el(driver, "state").text == "stopped":
        el(driver, "clear").click()
    if el(driver, "motors").get_attribute("aria-pressed") != "true":
        el(driver, "motors").click()
    wait_until(lambda: el(driver, "state").text == "holding", 5, "holding")
    driver.execute_script(
        "const s = window.redarm.seq; s.points = [{A: 10, B: 20, C: -5, D: 0, Z: 30, G: 100},"
        " {A: -20, B: 30, C: 10, D: 5, Z: 20, G: 40}]; s.render();")
    driver.find_element(By.CSS_SELECTOR, '[data-tab="seq"]').click()
    from selenium.webdriver.support.ui import Select
    Select(el(driver, "sslot")).select_by_visible_text("5")
    el(driver, "ssave").click()
    driver.switch_to.alert.accept()
    wait_until(lambda: "Saving to slot 5: done" in el(driver, "snote").text, 30, "saved on the robot")
    driver.execute_script("window.redarm.seq.points = []; window.redarm.seq.render();")
    el(driver, "sload").click()
    wait_until(lambda: "Loading slot 5: done" in el(driver, "snote").text, 10, "loaded from the robot")
    pts = driver.execute_script("return window.redarm.seq.points")
    assert len(pts) == 2
    for got, want in zip(pts, [(10, 20, -5, 0, 30, 100), (-20, 30, 10, 5, 20, 40)]):
        # EEPROM packs angles in 12 bits and Z, gripper in 8 and 7: near, not exact
        assert all(abs(got[k] - w) < 1.5 for k, w in zip("ABCDZ", want)) and abs(got["G"] - want[5]) < 2, got
    shot(driver, "sim-sequence")

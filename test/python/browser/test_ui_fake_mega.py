"""The web UI in headless Chromium against the bridge and a fake Mega: load, drive, stop, observe, reconnect."""
import statistics
import time

import pytest
from selenium.webdriver.common.action_chains import ActionChains
from selenium.webdriver.common.by import By
from selenium.webdriver.common.keys import Keys

from browser_util import js_errors, new_driver, quit_driver, record_metric, shot, wait_until
from fake_mega import FakeMega
from redarm.bridge import BridgeThread, Policy
from wsclient import WsClient

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")


@pytest.fixture
def rig():
    """A fake Mega behind a bridge that serves the real web-ui, arm.json and the kernel's protocol.json."""
    mega = FakeMega()
    br = BridgeThread(mega.path, "127.0.0.1", 0, policy=Policy(line_max=96, status_ms=100))
    yield mega, br
    br.stop()
    mega.close()


def open_ui(drv, br):
    drv.get(br.url)
    wait_until(lambda: "in control" in drv.find_element(By.ID, "conn").text, 8, "the UI online and in control")
    wait_until(lambda: drv.execute_script("return window.redarm.metrics.draws.length") > 0, 5, "a first drawing")


def el(drv, id_):
    return drv.find_element(By.ID, id_)


def set_slider(drv, slider, fraction):
    """A real pointer click on the range input at `fraction` of its width (input + change events)."""
    w = slider.rect["width"]
    ActionChains(drv).move_to_element_with_offset(slider, int((fraction - 0.5) * (w - 16)), 0).click().perform()
    return float(slider.get_attribute("value"))


def test_first_paint_loads_tables_and_draws(rig, driver):
    mega, br = rig
    driver.get(br.url)  # warm: what a second visit (cached, revalidated by ETag) costs
    times = []
    for _ in range(3):
        driver.get("about:blank")
        driver.get(br.url)
        t = wait_until(lambda: driver.execute_script(
            "const p = performance.getEntriesByName('first-contentful-paint')[0];"
            "const n = performance.getEntriesByType('navigation')[0];"
            "return p && n && n.loadEventEnd > 0 && [p.startTime, n.responseEnd, n.loadEventEnd];"), 5, "paint timing")
        times.append(t)
    fcp = statistics.median(t[0] for t in times)
    record_metric("first_contentful_paint_ms", {"median": round(fcp, 1), "runs": [round(t[0], 1) for t in times],
                                                "load_event_ms": round(statistics.median(t[2] for t in times), 1)})
    wait_until(lambda: "in control" in el(driver, "conn").text, 8, "online")
    wait_until(lambda: len(driver.find_elements(By.CSS_SELECTOR, "#legend div")) >= 5, 5, "the zone legend")
    assert fcp < 1500, f"first contentful paint {fcp:.0f} ms (target 300 ms; this bound only catches breakage)"
    assert "Mega up" in el(driver, "mega").text
    # the command table came from /protocol.json: the console lists the kernel's commands
    codes = [e.get_attribute("textContent") for e in driver.find_elements(By.CSS_SELECTOR, "#kcmds code")]
    assert "M2412" in codes and "G0" in codes
    assert driver.execute_script("return window.redarm.cmds.typeWord && window.redarm.cmds.typeWord.letter") == "T"
    assert not js_errors(driver)
    shot(driver, "desktop-idle")


def test_motors_slider_and_drawing_follow(rig, driver):
    mega, br = rig
    open_ui(driver, br)
    el(driver, "motors").click()
    wait_until(lambda: mega.motors, 3, "M17 at the fake Mega")
    wait_until(lambda: el(driver, "motors").get_attribute("aria-pressed") == "true", 3, "motors shown on")
    slider = el(driver, "j0")
    shown = set_slider(driver, slider, 0.8)
    line = wait_until(lambda: [l for l in mega.received if l.startswith("G0 A")], 3, "the joint move")[-1]
    target = float(line.split()[1][1:])
    assert 40 < target <= 90 and target == shown
    wait_until(lambda: abs(mega.joints[0] - target) < 0.01, 5, f"joint A at {target}")
    wait_until(lambda: abs(driver.execute_script(
        "const d = window.redarm.metrics.draws; return d[d.length - 1].A;") - target) < 0.01, 3, "the drawing at the angle")
    assert any(l.startswith("G0 A") for l in mega.received)
    shot(driver, "desktop-moved")


def test_stop_ends_motion_and_resume(rig, driver):
    mega, br = rig
    mega.speed = 15.0
    open_ui(driver, br)
    el(driver, "motors").click()
    wait_until(lambda: mega.motors, 3, "motors on")
    set_slider(driver, el(driver, "j1"), 0.95)
    wait_until(lambda: mega.state == "moving" and abs(mega.joints[1]) > 2, 3, "a move under way")
    shot(driver, "moving")
    t0 = time.monotonic()
    el(driver, "stop").click()
    wait_until(lambda: mega.state == "stopped", 2, "the fake Mega stopped")
    record_metric("stop_click_to_fake_mega_ms_incl_selenium", round((time.monotonic() - t0) * 1000, 1))
    wait_until(lambda: driver.execute_script("return window.redarm.metrics.stop_to_event_ms"), 2, "@stop in the page")
    record_metric("stop_click_to_stop_event_in_page_ms", round(driver.execute_script(
        "return window.redarm.metrics.stop_to_event_ms"), 1))
    held = mega.joints[1]
    time.sleep(0.3)
    assert mega.joints[1] == held, "motion ended"
    wait_until(lambda: el(driver, "state").text == "stopped", 2, "the state chip")
    assert el(driver, "clear").is_displayed()
    shot(driver, "stopped")
    el(driver, "clear").click()
    wait_until(lambda: mega.state == "holding", 2, "M999 left the stopped state")
    wait_until(lambda: not el(driver, "clear").is_displayed(), 2, "Resume hidden again")


def test_console_lines_errors_and_events(rig, driver):
    mega, br = rig
    open_ui(driver, br)
    driver.find_element(By.CSS_SELECTOR, '[data-tab="console"]').click()
    box = el(driver, "kin")
    box.send_keys("M115", Keys.ENTER)
    wait_until(lambda: any("FIRMWARE_NAME" in e.text for e in driver.find_elements(By.CSS_SELECTOR, "#log .data")), 3, "M115 data")
    box.send_keys("M9", Keys.ENTER)
    err = wait_until(lambda: driver.find_elements(By.CSS_SELECTOR, "#log .error"), 3, "the error line")
    assert "error:1" in err[-1].text
    mega.send("@fault servo:3 reason:overload")
    wait_until(lambda: any("@fault" in e.text for e in driver.find_elements(By.CSS_SELECTOR, "#log .event")), 3, "the event")
    assert driver.find_elements(By.CSS_SELECTOR, "#log .tx")
    assert not driver.find_elements(By.CSS_SELECTOR, "#log .status"), "@status hidden unless asked"
    shot(driver, "console")


def test_health_from_diagnostics(rig, driver):
    mega, br = rig
    open_ui(driver, br)
    driver.find_element(By.CSS_SELECTOR, '[data-tab="health"]').click()
    # The button works once the command table (/protocol.json) has named the diagnostics
    # command: until then it is hidden or disabled, and a click does nothing (the test used
    # to click at once and, under load, now and then waited for cards that never came).
    wait_until(lambda: el(driver, "hquery").is_displayed() and el(driver, "hquery").is_enabled(), 5,
               "the servo status button ready")
    where = el(driver, "hquery").location
    el(driver, "hquery").click()
    all_cards = lambda: driver.execute_script(  # noqa: E731
        "return [...document.querySelectorAll('#servos .servo')].map(c => c.textContent)")
    try:
        cards = wait_until(lambda: [c for c in all_cards() if "servo 3" in c], 5, "servo cards")
    except AssertionError as exc:  # what the page said, for the next time this happens
        log = driver.execute_script(  # textContent: the console tab is hidden, and .text of it is ''
            "return [...document.querySelectorAll('#log > *')].slice(-12).map(e => e.textContent)")
        raise AssertionError(f"{exc}; cards {all_cards()!r}; note {el(driver, 'hnote').text!r}; "
                             f"conn {el(driver, 'conn').text!r}; log tail {log!r}; "
                             f"the fake Mega got {mega.received[-6:]!r}") from exc
    assert any("7.4 V" in c and "temperature (raw)98" in c and "faultok" in c for c in cards), cards
    # cards that arrive while the pointer heads for the button must not move it (a CI run once
    # clicked where it had been, as the status card rendered above it, and read no servo)
    assert el(driver, "hquery").location == where
    assert driver.execute_script("return document.querySelectorAll('#servos .servo.bad').length") == 0
    shot(driver, "health")


def test_sequence_run_save_and_export(rig, driver):
    mega, br = rig
    open_ui(driver, br)
    driver.execute_script("localStorage.removeItem('redarm.sequence'); window.redarm.seq.points = []; window.redarm.seq.render();")
    el(driver, "motors").click()
    wait_until(lambda: mega.motors, 3, "motors on")
    driver.find_element(By.CSS_SELECTOR, '[data-tab="seq"]').click()
    el(driver, "sadd").click()
    mega.target = [30.0, -20.0, 10.0, 0.0]
    mega.state = "moving"
    wait_until(lambda: driver.execute_script("return window.redarm.pose.A") == 30.0, 5, "the arm at the second pose")
    el(driver, "sadd").click()
    rows = driver.find_elements(By.CSS_SELECTOR, "#slist li")
    assert len(rows) == 2
    rows[1].find_elements(By.CSS_SELECTOR, ".ops button")[0].click()  # move the second point up
    first = driver.find_elements(By.CSS_SELECTOR, "#slist li")[0].find_element(By.TAG_NAME, "input")
    assert first.get_attribute("value") == "30"
    gcode = driver.execute_script("return window.redarm.seq.gcode()")
    assert "G0 A30 B-20 C10 D0" in gcode and "M280 P1 S" in gcode
    n0 = len(mega.received)
    el(driver, "srun").click()
    wait_until(lambda: "Sequence done" in el(driver, "snote").text, 10, "the run")
    run = mega.received[n0:]
    assert run[0] == "G0 A30 B-20 C10 D0" and "M400" in run and run.count("M400") == 2
    el(driver, "sslot").send_keys("2")
    el(driver, "ssave").click()
    driver.switch_to.alert.accept()
    wait_until(lambda: "done" in el(driver, "snote").text, 10, "saving")
    assert len(mega.sequences[2]) == 2 and mega.sequences[2][0][0][0] == 30.0
    driver.execute_script("window.redarm.seq.points = []; window.redarm.seq.render();")
    el(driver, "sload").click()
    wait_until(lambda: len(driver.find_elements(By.CSS_SELECTOR, "#slist li")) == 2, 5, "points loaded from the robot")
    shot(driver, "sequence")


def test_observer_sees_take_over_and_takes_back(rig, driver):
    mega, br = rig
    open_ui(driver, br)
    other = WsClient(br.ws_url)
    other.control(type="take")
    wait_until(lambda: "observing" in el(driver, "conn").text, 3, "observing")
    take = el(driver, "take")
    assert take.is_displayed() and not el(driver, "motors").is_enabled()
    assert el(driver, "stop").is_enabled(), "stop stays available to observers"
    shot(driver, "observer")
    take.click()
    wait_until(lambda: "in control" in el(driver, "conn").text, 3, "control back")
    other.close()


def test_reconnects_after_the_bridge_restarts(driver):
    mega = FakeMega()
    br = BridgeThread(mega.path, "127.0.0.1", 0, policy=Policy(line_max=96))
    port = br.bridge.http_port
    try:
        open_ui(driver, br)
        br.stop()
        wait_until(lambda: "offline" in el(driver, "conn").text, 5, "offline shown")
        shot(driver, "offline")
        br = BridgeThread(mega.path, "127.0.0.1", port, policy=Policy(line_max=96))
        t0 = time.monotonic()
        wait_until(lambda: "online" in el(driver, "conn").text, 12, "reconnected")
        record_metric("reconnect_after_restart_s", round(time.monotonic() - t0, 2))
    finally:
        br.stop()
        mega.close()


def test_status_to_drawing_latency(rig, driver):
    mega, br = rig
    open_ui(driver, br)
    lat = []
    for i in range(30):
        a = round(11.11 + i, 2)
        t_send = time.time() * 1000
        mega.send(f"@status state:holding X:1 Y:1 Z:30 R:{a} A:{a} B:0.00 C:0.00 D:0.00 G:50 type:RR Q:8")
        # the first frame drawn from this status or a later one (frames coalesce statuses)
        drawn = wait_until(lambda: driver.execute_script(
            "const m = window.redarm.metrics;"
            "const s = m.statuses.find(s => Math.abs(s.A - arguments[0]) < 1e-6);"
            "const d = s && m.draws.find(d => d.seq >= s.seq);"
            "return d ? d.wall_ms : null;", a), 2, "a drawing of the injected status")
        lat.append(drawn - t_send)
        time.sleep(0.05)
    med, worst = statistics.median(lat), max(lat)
    record_metric("status_to_drawing_ms", {"median": round(med, 1), "max": round(worst, 1), "samples": len(lat)})
    assert med < 100, f"status to drawing: median {med:.1f} ms (target 100 ms)"


def test_phone_layout_stop_in_view_and_touch_targets(rig):
    mega, br = rig
    drv = new_driver(390, 844)
    try:
        drv.execute_cdp_cmd("Emulation.setDeviceMetricsOverride",
                            {"width": 390, "height": 844, "deviceScaleFactor": 2, "mobile": True})
        open_ui(drv, br)
        shot(drv, "phone-top")
        drv.execute_script("window.scrollTo(0, document.body.scrollHeight)")
        time.sleep(0.2)
        stop = el(drv, "stop")
        r = drv.execute_script("return arguments[0].getBoundingClientRect().toJSON()", stop)
        assert r["top"] >= 0 and r["bottom"] <= 844 and r["height"] >= 44 and r["width"] >= 44, r
        for id_ in ("motors", "j0", "cgo", "conn"):
            h = drv.execute_script("return arguments[0].getBoundingClientRect().height", el(drv, id_))
            assert h >= 24, (id_, h)
        small = drv.execute_script(
            "return [...document.querySelectorAll('button.btn, .tabs button')].filter(b => b.offsetParent)"
            ".map(b => b.getBoundingClientRect().height).filter(h => h < 40).length")
        assert small == 0
        shot(drv, "phone-scrolled")
        tab = drv.find_element(By.CSS_SELECTOR, '[data-tab="seq"]')
        drv.execute_script("arguments[0].scrollIntoView({block: 'center'})", tab)
        tab.click()
        shot(drv, "phone-sequence")
    finally:
        quit_driver(drv)

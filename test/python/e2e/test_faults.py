"""Each injected servo fault is detected, reported and recovered from."""
import time

import pytest

FAULTS = [
    ("silent", "servo 2 silent on"),
    ("corrupt", "servo 3 corrupt 1.0"),
    ("overload", "servo 1 overload"),
    ("overheat", "servo 4 overheat"),
    ("push", "servo 2 push 25"),
]


@pytest.mark.parametrize("name,command", FAULTS, ids=[f[0] for f in FAULTS])
def test_injected_fault_detected_reported_recovered(robot, name, command):
    servo = int(command.split()[1])
    robot.ok("M999")
    robot.ok("M17")
    robot.ok("G0 A-30 B-30 C-30 D-30")
    robot.wait_idle()
    robot.ok("G0 A30 B30 C30 D30 F1200")  # a 3 s move: the kernel polls the servos meanwhile
    robot.sim.control(command)
    fault = robot.usb.read_until(lambda l: l.startswith("@fault"), timeout_s=30)
    assert fault, f"{name}: no @fault line"
    status = robot.status()
    assert status["state"] == "fault" and status.get("F", "none") != "none", status
    assert robot.cmd("G0 A0 B0 C0 D0").code == 17  # motion refused while latched
    robot.sim.control(f"servo {servo} clear")
    robot.ok("M999")
    robot.ok("M17")
    robot.ok("G0 A5 B5 C5 D5")
    robot.wait_idle()
    ok, q = robot.wait_joints([5, 5, 5, 5])
    assert ok, (name, q)


def test_servo_silent_at_boot_recovers_with_m999():
    """A servo that does not answer the boot's init (powered after the Mega) latches no_reply;
    once it answers, M999 re-initialises the bus and recovers (it was refused forever)."""
    from .robot import booted
    with booted(inject=["0 servo 2 silent on"]) as r:
        deadline = time.monotonic() + 10
        while "@fault" not in r.tx_text("usb") and time.monotonic() < deadline:
            time.sleep(0.05)
        assert "@fault joint:2 id:2 error:no_reply" in r.tx_text("usb")
        assert r.cmd("M999").code in (17, 19)  # still silent: an error, still faulted
        assert r.status()["state"] == "fault"
        r.sim.control("servo 2 clear")
        r.ok("M999")
        assert r.status()["state"] != "fault"
        r.ok("M17")
        r.ok("G0 A5 B5 C5 D5")
        r.wait_idle()
        ok, q = r.wait_joints([5, 5, 5, 5])
        assert ok, q


@pytest.mark.parametrize("what,error", [("overheat", "temperature"), ("voltage", "voltage")])
def test_m999_refuses_a_fault_whose_cause_persists(robot, what, error):
    """Over-temperature and input voltage persist until the cause goes: M999 answers error:17
    (the servo reads beyond its limits) instead of ok and torque on for the 504 ms before the
    servo raises it again."""
    robot.sim.control("servo 3 clear")
    robot.cmd("M999")
    robot.ok("M17")
    robot.ok("G0 A10 B10 C10 D10")
    robot.wait_idle()
    robot.sim.control(f"servo 3 {what}")
    fault = robot.usb.read_until(lambda l: l.startswith("@fault"), timeout_s=10)
    assert fault and f"error:{error}" in fault[-1], fault
    r = robot.cmd("M999")
    assert r.code == 17, r
    assert any(f"@fault joint:3 id:3 error:{error}" in e for e in r.events), r
    assert robot.status()["state"] == "fault"
    assert robot.cmd("M17").code == 17
    robot.sim.control("servo 3 clear")
    robot.ok("M999")
    robot.ok("M17")
    robot.ok("G0 A0 B0 C0 D0")
    robot.wait_idle()
    ok, q = robot.wait_joints([0, 0, 0, 0])
    assert ok, q

"""Each injected servo fault is detected, reported and recovered from."""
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

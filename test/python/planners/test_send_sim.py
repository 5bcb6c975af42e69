"""A planned motion sent to the virtual robot (the real kernel ELF on simavr) arrives whole."""
import pytest

from redarm.sim import SimProcess, harness_missing


@pytest.fixture(scope="module")
def sim():
    missing = harness_missing()
    if missing:
        pytest.fail(f"{missing} (make test builds it)")
    with SimProcess(fast=True) as s:
        yield s


def test_p2p_path_sent_and_executed(sim, cli):
    from redarm import client
    code, doc, _, _ = cli("plan", "p2p", "--start", "-100,210", "--goal", "120,10", "--obstacle", "195,90,80",
                          "--send", sim.usb, "--motors-on", "--json")
    assert code == 0 and doc["sent"]["lines_sent"] == len(doc["path"]) == 22
    with client.connect(sim.usb) as arm:
        pose = arm.pose()
    assert (pose.a, pose.b, pose.c) == tuple(doc["path"][-1]["joints_deg"])
    assert abs(pose.x - doc["goal_vertex"][0]) < 0.05 and abs(pose.y - doc["goal_vertex"][1]) < 0.05


def test_motors_off_is_refused_before_anything_moves(sim, cli):
    from redarm import client
    with client.connect(sim.usb) as arm:
        arm.motors_off()
        before = arm.pose()
    code, _, _, err = cli("plan", "trajectory", "--thesis", "--send", sim.usb)
    assert code == 2 and len(err.strip().splitlines()) == 1 and "Traceback" not in err
    with client.connect(sim.usb) as arm:
        after = arm.pose()
    assert (after.a, after.b, after.c) == (before.a, before.b, before.c)

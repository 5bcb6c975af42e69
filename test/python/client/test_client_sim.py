"""The client against the real kernel ELF on the simulator (build/sim/redarm-sim, built by make test)."""
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

import redarm.client as client
from redarm.client import RobotError
from redarm.paths import FIRMWARE_ELF
from redarm.sim import process as simproc

# REDARM_CLIENT_ELF points these tests at another kernel build (a branch being developed)
ELF = Path(os.environ.get("REDARM_CLIENT_ELF", FIRMWARE_ELF))

pytestmark = pytest.mark.skipif(not simproc.HARNESS.exists(),
                                reason="simulator harness not built (make sim-harness; make test builds it)")


@pytest.fixture(scope="module")
def sim():
    if not ELF.exists():
        pytest.fail(f"{ELF} missing: run `make firmware` (make test does)")
    log = open(os.devnull, "w")
    s = simproc.SimProcess(elf=ELF, fast=True, stderr=log)
    yield s
    s.stop()
    log.close()


@pytest.fixture
def arm(sim):
    with client.connect(sim.usb, timeout_s=10.0, connect_timeout_s=20.0) as a:
        try:
            a.reset()  # a test before may have left it stopped
        except RobotError:
            pass
        yield a


def test_connect_and_reports(arm):
    info = arm.info()
    assert info.name == "redarm"
    pose = arm.pose()
    assert pose.type in ("RR", "RL", "LR", "LL")
    status = arm.status()
    assert status.state in ("idle", "moving", "holding", "stopped", "fault")
    assert status.free_slots is not None and status.free_slots > 0


def test_joint_move_reaches_its_target(arm):
    arm.motors_on()
    arm.move_joints(a=10, b=20, c=-30, d=5, wait=True)
    p = arm.pose()
    assert p.joints_deg == pytest.approx((10, 20, -30, 5), abs=0.5)


def test_cartesian_move_and_unreachable_target(arm):
    arm.motors_on()
    arm.move_to(250, 50, z=30, wait=True)
    p = arm.pose()
    assert (p.x, p.y) == pytest.approx((250, 50), abs=0.5)
    with pytest.raises(RobotError) as info:
        arm.move_to(900, 0)
    assert info.value.name in ("unreachable", "joint_limits")
    assert arm.pose().x == pytest.approx(250, abs=0.5)  # nothing moved


def _damage(mode, data):
    """What a bad cable does to one line on its way in."""
    i = len(data) // 2
    if mode == "flip":
        return data[:i] + bytes([data[i] ^ 0x01]) + data[i + 1:]
    if mode == "drop":
        return data[:i] + data[i + 1:]
    if mode == "noise":
        return data[:i] + b"\xff" + data[i + 1:]
    return data[:-1]  # glue: the newline lost, the line runs into the next


@pytest.mark.parametrize("mode", ["flip", "drop", "noise", "glue"])
def test_damaged_lines_run_exactly_once(arm, mode):
    """Relative moves (G91): a line lost or run twice would show in the final angles."""
    arm.motors_on()
    arm.move_joints(a=0, b=0, c=0, d=0, wait=True)
    lines = ["G91"] + ["G0 A1 B-1"] * 18 + ["G90"]
    wire = arm.link.transport
    real_write = wire.write
    count = [0]

    def damaging_write(data):
        count[0] += 1
        if count[0] % 6 == 0 and data.startswith(b"N") and len(data) > 8:
            data = _damage(mode, data)
        real_write(data)
    wire.write = damaging_write
    try:
        result = arm.stream(lines)
    finally:
        wire.write = real_write
    assert result.acked == len(lines) and result.resends >= 1
    arm.wait()
    assert arm.pose().joints_deg == pytest.approx((18, -18, 0, 0), abs=0.01)


def test_stop_then_reset(arm):
    arm.motors_on()
    arm.move_joints(a=-40, b=40, c=40, d=0)
    arm.stop()
    time.sleep(0.2)
    assert arm.status().state == "stopped"
    with pytest.raises(RobotError) as info:
        arm.move_joints(a=0)
    assert info.value.name == "stopped"
    arm.reset()
    arm.move_joints(a=0, b=0, c=0, d=0, wait=True)


def test_cli_run_on_the_simulator(sim, tmp_path):
    f = tmp_path / "square.gcode"
    f.write_text("M17\nG0 X250 Y-20\nG1 X250 Y20 F6000\nG1 X230 Y20\nG0 A0 B0 C0 D0\n")
    r = subprocess.run([sys.executable, "-m", "redarm", "run", sim.usb, str(f), "--json", "--timeout", "10"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["ok"] and doc["acked"] == 5
    with client.connect(sim.usb, timeout_s=10) as arm:
        assert arm.pose().joints_deg == pytest.approx((0, 0, 0, 0), abs=0.5)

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
    if b"FIRMWARE_NAME:redarm" not in ELF.read_bytes():
        pytest.skip(f"{ELF.name} is not the redarm kernel yet (the placeholder firmware)")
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


def test_stream_with_corrupted_lines_runs_each_once(arm):
    arm.motors_on()
    lines = [f"G0 A{(i % 9) - 4} B{(i % 5) * 3} C{-(i % 7)} D0" for i in range(60)]
    wire = arm.link.transport
    real_write = wire.write
    count = [0]

    def corrupting_write(data):
        count[0] += 1
        if count[0] % 7 == 0 and data.startswith(b"N") and len(data) > 8:
            data = data[:5] + bytes([data[5] ^ 0x01]) + data[6:]  # one flipped bit on the way in
        real_write(data)
    wire.write = corrupting_write
    try:
        result = arm.stream(lines)
    finally:
        wire.write = real_write
    assert result.acked == 60 and result.resends >= 1
    arm.wait()
    assert arm.pose().joints_deg == pytest.approx((59 % 9 - 4, (59 % 5) * 3, -(59 % 7), 0), abs=0.5)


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
    f.write_text("M17\nG0 X250 Y-50\nG0 X250 Y50\nG0 X200 Y50 TRR\nG0 A0 B0 C0 D0\n")
    r = subprocess.run([sys.executable, "-m", "redarm", "run", sim.usb, str(f), "--json", "--timeout", "10"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["ok"] and doc["acked"] == 5

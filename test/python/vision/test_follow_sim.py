"""End to end on the virtual robot: a rendered video of an obstacle crossing the thesis's
trajectory (eq. 4.3), `redarm follow`'s loop streaming to the real kernel ELF; the arm
reaches the goal and no link ever touches the true obstacle, judged from the servo models'
angles in the simulator's trace. The annotated frames are kept in test-artifacts/vision/."""
import json

import numpy as np
import pytest

from conftest_paths import ARTIFACTS
from e2e.robot import kernel_or_skip, servo_to_joint  # the e2e suite's own way to start the kernel
from redarm.planners.collision import clearance_mm
from redarm.planners.dynamic import DynamicPlanner
from redarm.planners.scenario import Scenario, thesis_trajectory
from redarm.vision.annotate import AnnotatedSink
from redarm.vision.calibration import THESIS_WORLD_MM, Calibration
from redarm.vision.follow import FollowLoop
from redarm.vision.locate import Locator
from redarm.vision.render import BLUE_BGR, Look, Square, close_camera, render, write_video
from redarm.vision.sources import VideoSource
from redarm.vision.tracking import Tracker

POINTS, FPS = 26, 5.0  # one frame per trajectory step (eq. 4.3 over 5 s, 26 points: CI time)
SCENE = Scenario(points=POINTS)  # the planners' scenario: a 31 mm square sliding up across the arm's way


def _truth(t_s):
    return SCENE.obstacle_at(t_s)


@pytest.fixture(scope="module")
def video(tmp_path_factory):
    cam = close_camera()
    d = tmp_path_factory.mktemp("follow")
    frames = []
    for k in range(60):
        sq = [Square(x, y, s) for x, y, s in _truth(k / FPS)] + [Square(120, -250, 40, BLUE_BGR)]
        frames.append(render(cam, sq, Look(noise_sigma=4, blur_px=0.8, gain=0.9, gradient=0.2, seed=k)))
    path = d / "crossing.avi"
    write_video(path, frames, FPS)
    cal = Calibration(cam.image_points(), THESIS_WORLD_MM)
    return path, cal, frames


@pytest.fixture(scope="module")
def robot():
    r = kernel_or_skip()
    r.usb.close()  # the client opens the USB pty itself (exclusively)
    yield r
    r.close()


def _joint_path_rad(trace):
    """Servo-model angles over time as joint radians, with their sim times."""
    ev = trace.of_kind("joints")
    q = np.radians([[servo_to_joint(i, d) for i, d in enumerate(e["deg"][:3])] for e in ev])
    return np.array([e["t_s"] for e in ev]), q


def test_follow_reaches_the_goal_and_never_touches_the_obstacle(robot, video, arm):
    from redarm import client
    path, cal, frames = video
    out = ARTIFACTS / "vision" / "follow.avi"  # a short video: PNG encoding costs more than the run
    out.parent.mkdir(parents=True, exist_ok=True)
    planner = DynamicPlanner(thesis_trajectory(POINTS), arm, resolution_mm=10, samples=24,
                             reaction_time_s=0.2, clearance_mm=5)
    marks, records = [], []  # (frame, joints events in the trace after its move)
    seen = [0]

    def joints_so_far():  # incremental: the trace also holds every UART byte, so never rescan it
        seen[0] += sum(1 for e in robot.trace.poll() if e["kind"] == "joints")
        return seen[0]

    def on_move(index, t_s, step):
        marks.append((index, joints_so_far()))

    with client.connect(robot.sim.usb) as arm_link, VideoSource(path) as source:
        loop = FollowLoop(planner, Locator(cal), Tracker(), arm_link, sink=AnnotatedSink(out, FPS),
                          emit=records.append, on_move=on_move)
        loop.start()
        seen[0] = len(robot.trace.of_kind("joints"))
        start_mark = seen[0]
        summary = loop.run(source)
        arm_link.wait()
        pose = arm_link.pose()
    loop.sink.close()
    assert summary["goal_reached"] and summary["replans"] > 0, summary
    goal_deg = np.degrees(thesis_trajectory(POINTS)[-1])
    assert np.allclose([pose.a, pose.b, pose.c], goal_deg, atol=0.4)
    robot.trace.poll()
    ts, q = _joint_path_rad(robot.trace)
    assert len(q) > start_mark + 20
    # every stretch of servo motion between two recorded moves, against the true obstacle over the
    # frames it can belong to (the servos finish a move a little after the kernel's M400 ok)
    worst = np.inf
    bounds = [start_mark] + [m for _, m in marks] + [len(q)]
    frames_of = [marks[0][0]] + [f for f, _ in marks] + [marks[-1][0] + 1]
    for k in range(1, len(bounds)):
        lo, hi = max(bounds[k - 1] - 1, 0), min(bounds[k] + 2, len(q))
        seg = q[lo:hi]
        if len(seg) < 1:
            continue
        dense = np.concatenate([a + np.linspace(0, 1, 12)[:, None] * (b - a) for a, b in zip(seg[:-1], seg[1:])]
                               ) if len(seg) > 1 else seg
        for t in np.arange(frames_of[k - 1] - 1, frames_of[k] + 2.01, 0.25) / FPS:
            ob = _truth(max(t, 0.0))
            if len(ob):
                worst = min(worst, float(clearance_mm(dense, ob, arm).min()))
    assert np.isfinite(worst) and worst > 0, f"a link touched the obstacle (clearance {worst:.2f} mm)"
    assert loop.sink.count == summary["frames"] and out.stat().st_size > 10_000
    (out.parent / "follow-summary.json").write_text(json.dumps(summary | {"min_clearance_mm": worst}, indent=2))
    print(f"follow: {summary}, min clearance {worst:.1f} mm")


def test_follow_cli_stops_the_arm_when_the_video_ends_early(robot, video, cli, tmp_path):
    from redarm import client
    path, cal, frames = video
    short, cal_file = tmp_path / "short.avi", tmp_path / "cal.json"
    write_video(short, frames[:4], FPS)
    cal.save(cal_file)
    code, _, out, err = cli("follow", robot.sim.usb, "--video", short, "--calib", cal_file, "--points", POINTS)
    assert code == 2 and "before the goal" in err and "the arm was stopped" in err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert len([l for l in out.splitlines() if l.startswith('{"frame"')]) == 4
    with client.connect(robot.sim.usb) as arm_link:
        assert arm_link.status().state == "stopped"  # `!` was sent: the kernel waits for M999
        arm_link.reset()

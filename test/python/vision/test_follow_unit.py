"""The follow loop's safety without a simulator: a camera that stops, cluttered frames, the end of a
video before the goal: the arm is stopped (`!`) and the reason is one clear message."""
import numpy as np
import pytest

from redarm.planners.dynamic import DynamicPlanner
from redarm.planners.scenario import thesis_trajectory
from redarm.vision.calibration import THESIS_WORLD_MM, Calibration
from redarm.vision.follow import FollowConfig, FollowLoop, FollowStopped
from redarm.vision.locate import Locator
from redarm.vision.render import Look, Square, close_camera, render
from redarm.vision.sources import Source, SourceLost
from redarm.vision.tracking import Tracker

CAM = close_camera()
CAL = Calibration(CAM.image_points(), THESIS_WORLD_MM)


class FakeRobot:
    def __init__(self):
        self.lines, self.stops = [], 0

    def motors_on(self):
        self.lines.append("M17")

    def send(self, line):
        self.lines.append(line)

    def wait(self):
        self.lines.append("M400")

    def stop(self):
        self.stops += 1


class Frames(Source):
    def __init__(self, frames, lose_after=None):
        self.list, self.lose_after, self.name = frames, lose_after, "test camera"

    def frames(self):
        for i, f in enumerate(self.list):
            if self.lose_after is not None and i >= self.lose_after:
                raise SourceLost(f"{self.name} stopped delivering frames (after {i} frames)")
            yield i, i / 10, f


@pytest.fixture(scope="module")
def base(arm):
    return DynamicPlanner(thesis_trajectory(11), arm, samples=12)


def _loop(base, robot, **cfg):
    return FollowLoop(base, Locator(CAL), Tracker(), robot, FollowConfig(**cfg))


EMPTY = render(CAM, [], Look(noise_sigma=3))


def test_a_camera_that_stops_stops_the_arm(arm):
    robot = FakeRobot()
    loop = _loop(DynamicPlanner(thesis_trajectory(11), arm, samples=12), robot)
    loop.start()
    with pytest.raises(FollowStopped, match="stopped delivering frames.*the arm was stopped"):
        loop.run(Frames([EMPTY] * 20, lose_after=3))
    assert robot.stops == 1 and sum(l.startswith("G0") for l in robot.lines) == 1 + 3


def test_cluttered_frames_hold_then_stop(arm):
    robot = FakeRobot()
    clutter = render(CAM, [Square(100 + 40 * i, -300 + 70 * j, 20) for i in range(4) for j in range(3)])
    loop = _loop(DynamicPlanner(thesis_trajectory(11), arm, samples=12), robot, max_obstacles=6, untrusted_frames=3)
    records = []
    loop.emit = records.append
    with pytest.raises(FollowStopped, match="too many regions"):
        loop.run(Frames([EMPTY, clutter, clutter, clutter, EMPTY]))
    assert robot.stops == 1 and sum(l.startswith("G0") for l in robot.lines) == 1  # held while it could not trust
    assert "not trusted" in records[1]["warning"]


def test_no_obstacle_follows_the_trajectory_to_the_goal(arm):
    robot = FakeRobot()
    traj = thesis_trajectory(11)
    loop = _loop(DynamicPlanner(traj, arm, samples=12), robot)
    summary = loop.run(Frames([EMPTY] * 15))
    assert summary["goal_reached"] and summary["replans"] == 0 and robot.stops == 0
    sent = np.radians([[float(w[1:]) for w in l.split()[1:4]] for l in robot.lines if l.startswith("G0")])
    assert np.allclose(sent, traj[1:], atol=1e-4)  # exactly the desired trajectory, point by point


def test_video_over_before_the_goal(arm):
    robot = FakeRobot()
    with pytest.raises(FollowStopped, match="before the goal"):
        _loop(DynamicPlanner(thesis_trajectory(11), arm, samples=12), robot).run(Frames([EMPTY] * 4))
    assert robot.stops == 1


def test_follow_cli_bad_input_is_one_line(cli, tmp_path):
    for argv, why in [(["follow", "/dev/null-nope", "--camera", "7", "--calib", "thesis"], "no camera"),
                      (["follow", "/dev/null-nope", "--video", tmp_path / "x.avi", "--calib", "thesis"], "no video"),
                      (["follow", "/dev/null-nope", "--trajectory", tmp_path / "t.json", "--camera", "0",
                        "--calib", "thesis"], "cannot read the trajectory")]:
        code, _, _, err = cli(*argv)
        assert code == 2 and why in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err

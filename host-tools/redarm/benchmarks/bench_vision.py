"""Vision benchmarks: detection + mapping of a 640 x 480 frame (target 60 fps), and from a frame
showing the obstacle to the first replanned command on the wire (target < 50 ms).

Wall times are best-of / median over many runs; the CPU time of the process is given too (on
a machine shared by several users it is the steadier figure).
"""
import time

import numpy as np

from . import benchmark, best_wall_and_cpu


def _scene():
    from ..vision.calibration import THESIS_WORLD_MM, Calibration
    from ..vision.render import BLUE_BGR, Look, Square, close_camera, render
    cam = close_camera()
    cal = Calibration(cam.image_points(), THESIS_WORLD_MM)
    return cam, cal, lambda sq: render(cam, sq + [Square(120, -250, 40, BLUE_BGR)], Look(noise_sigma=5, blur_px=0.8))


@benchmark("vision_locate", "detection + mapping to mm of a 640 x 480 frame (target >= 60 fps)")
def vision_locate(quick: bool) -> dict:
    from ..vision.locate import Locator
    from ..vision.render import Square
    _, cal, frame_of = _scene()
    image = frame_of([Square(300, 20, 31)])
    loc = Locator(cal)
    assert len(loc.locate(image)) == 1
    n = 50 if quick else 400
    samples = []
    for _ in range(n):
        t0 = time.perf_counter()
        loc.locate(image)
        samples.append(time.perf_counter() - t0)
    best, cpu = best_wall_and_cpu(lambda: loc.locate(image), 20 if quick else 100)
    warp, _ = best_wall_and_cpu(lambda: cal.warp_top(image), 10 if quick else 50)
    med = float(np.median(samples))
    return {"frame_px": "640x480", "best_ms": round(best * 1e3, 3), "median_ms": round(med * 1e3, 3),
            "cpu_ms": round(cpu * 1e3, 3), "fps_best": round(1 / best), "fps_median": round(1 / med),
            "top_view_warp_ms": round(warp * 1e3, 3), "target_fps": 60, "ok": 1 / med >= 60}


def _fresh(base):
    """A planner sharing base's graph, with its own obstacle state (building one takes ~0.5 s)."""
    from ..planners.dynamic import DynamicPlanner
    p = DynamicPlanner.__new__(DynamicPlanner)
    p.__dict__.update(base.__dict__)
    p.blocked, p._indices, p.plan, p.replans = base.blocked.copy(), base.g.indices.copy(), [], []
    return p


class _Null:
    """Searching for the obstacle's placement needs no robot."""

    def send(self, line):
        pass

    def wait(self):
        pass


@benchmark("vision_frame_to_wire", "frame showing a new obstacle -> first replanned G0 on the wire, "
           "virtual robot (target < 50 ms)")
def vision_frame_to_wire(quick: bool) -> dict:
    from .. import client
    from ..arm import default_arm
    from ..kinematics import fk
    from ..planners.dynamic import DynamicPlanner
    from ..planners.scenario import thesis_trajectory
    from ..sim import SimProcess, harness_missing
    from ..vision.follow import FollowLoop
    from ..vision.locate import Locator
    from ..vision.render import Square
    from ..vision.tracking import Tracker

    missing = harness_missing()
    if missing:
        return {"skipped": missing}
    arm = default_arm()
    traj = thesis_trajectory(51)
    base = DynamicPlanner(traj, arm)
    _, cal, frame_of = _scene()
    k, tool = 15, fk(traj, arm)[:, :2]

    def loop_at_k(robot):
        p = _fresh(base)
        p.current, p.progress = int(p.g.traj[k]), k
        return FollowLoop(p, Locator(cal), Tracker(), robot)

    ahead = next((a for a in range(1, 10)  # an obstacle ahead on the path that forces a detour, not a wait
                  if loop_at_k(_Null()).frame(0, 0.0, frame_of([Square(*tool[k + a], 31.0)])).get("replanned")), None)
    if ahead is None:
        return {"skipped": "no replanning obstacle placement found"}
    image = frame_of([Square(*tool[k + ahead], 31.0)])
    n = 8 if quick else 40
    lat, plan_ms, detect_ms, cpu_ms = [], [], [], []
    with SimProcess(fast=True, stderr=open("/dev/null", "w")) as sim, client.connect(sim.usb) as robot:
        robot.motors_on()
        for _ in range(n):
            loop = loop_at_k(robot)
            c0 = time.process_time()
            rec = loop.frame(0, 0.0, image)  # includes waiting for the move (M400): CPU is an upper bound
            c1 = time.process_time()
            if rec.get("replanned"):
                cpu_ms.append((c1 - c0) * 1e3)
                lat.append(rec["latency_ms"])
                plan_ms.append(rec["timing_ms"]["plan"])
                detect_ms.append(rec["timing_ms"]["detect"])
    if not lat:
        return {"skipped": "the frame did not cause a replan on the robot"}
    lat = np.array(lat)
    return {"runs": len(lat), "obstacle_points_ahead": ahead, "median_ms": round(float(np.median(lat)), 3),
            "best_ms": round(float(lat.min()), 3), "max_ms": round(float(lat.max()), 3),
            "detect_median_ms": round(float(np.median(detect_ms)), 3),
            "plan_median_ms": round(float(np.median(plan_ms)), 3),
            "frame_cpu_median_ms": round(float(np.median(cpu_ms)), 3), "target_ms": 50.0,
            "ok": float(np.median(lat)) < 50.0}

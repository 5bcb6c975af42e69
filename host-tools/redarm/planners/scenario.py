"""Headless rerun of the thesis's Webots experiment: trajectory eq. 4.3, a 31 mm obstacle crossing it.

The obstacle's path is ours (the thesis shows it only in pictures): by default it slides
across the arm's way while the arm moves, so the links, not just the tool, must avoid it.
"""
import time
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..kinematics import fk
from .collision import clearance_mm
from .dynamic import DynamicPlanner


def thesis_trajectory(n_points=51, duration_s=5.0) -> np.ndarray:
    """Eq. 4.3: theta1 = 0.4 - 0.7 t/5, theta2 = 0.5 - 0.9 t/5, theta3 = 0.5 - 0.12 t/5, t in [0, 5]."""
    if int(n_points) < 2:
        raise InputError("the trajectory needs at least 2 points")
    t = np.linspace(0.0, duration_s, int(n_points)) / duration_s * 5.0
    return np.stack([0.4 - 0.7 * t / 5, 0.5 - 0.9 * t / 5, 0.5 - 0.12 * t / 5], axis=-1)


@dataclass
class Scenario:
    side_mm: float = 31.0
    from_xy: tuple = (330.0, -100.0)  # below the trajectory's lower half...
    to_xy: tuple = (330.0, 140.0)  # ...up across it, head-on to the arm coming down
    start_s: float = 0.5  # the obstacle appears (enters the camera's view) at this time
    move_s: float = 4.0  # and takes this long to cross
    duration_s: float = 5.0
    points: int = 51
    max_ticks: int = 400

    def obstacle_at(self, t_s):
        if t_s < self.start_s:
            return np.zeros((0, 3))
        f = min(1.0, (t_s - self.start_s) / self.move_s)
        xy = (1 - f) * np.asarray(self.from_xy) + f * np.asarray(self.to_xy)
        return np.array([[xy[0], xy[1], self.side_mm]])


def run(planner: DynamicPlanner, sc: Scenario, progress=None) -> dict:
    """Tick by tick (one trajectory step of time each): obstacles, then one move."""
    dt = sc.duration_s / (sc.points - 1)
    qs, obstacles, updates, min_clr = [planner.g.q[planner.current]], [], [], np.inf
    blocked_xy, t = [], 0.0
    for tick in range(sc.max_ticks):
        ob = sc.obstacle_at(t)
        u = planner.update_obstacles(ob, now_s=t)
        updates.append(u["time_s"])
        obstacles.append(ob.tolist())
        if len(planner.blocked_points()):
            blocked_xy.extend(planner.blocked_points().tolist())
        before = planner.g.q[planner.current]
        step = planner.step()
        if step is None:
            break
        # the move happens while the obstacle is where the camera saw it: check the real one
        if len(ob):
            seg = before + np.linspace(0, 1, 9)[:, None] * (step.q - before)
            min_clr = min(min_clr, float(clearance_mm(seg, ob, planner.arm).min()))
        qs.append(step.q)
        t += dt
        if progress:
            progress.update(1)
    q = np.array(qs)
    return {
        "goal_reached": planner.at_goal,
        "ticks": len(qs) - 1,
        "time_s": round(t, 3),
        "q": q,
        "xy": fk(q, planner.arm)[:, :2],
        "min_clearance_mm": min_clr,
        "obstacles": obstacles,
        "blocked_points": sorted(set(blocked_xy)),
        "update_s": updates,
    }


def report(planner: DynamicPlanner, res: dict, sc: Scenario) -> dict:
    """The JSON document of `redarm plan dynamic`."""
    times = np.array([r.time_s for r in planner.replans]) if planner.replans else np.zeros(0)
    found = [r for r in planner.replans if r.path]
    return {
        "goal_reached": bool(res["goal_reached"]),
        "ticks": res["ticks"],
        "time_s": res["time_s"],
        "graph": {"vertices": planner.vertices, "edges": planner.edges,
                  "resolution_mm": planner.res, "threshold_rad": planner.threshold},
        "obstacle": {"side_mm": sc.side_mm, "from_xy": list(sc.from_xy), "to_xy": list(sc.to_xy),
                     "start_s": sc.start_s, "move_s": sc.move_s},
        "margin": {"clearance_mm": planner.clearance, "reaction_time_s": planner.reaction_s},
        "min_clearance_mm": None if not np.isfinite(res["min_clearance_mm"]) else round(res["min_clearance_mm"], 3),
        "touched_obstacle": bool(res["min_clearance_mm"] <= 0),
        "blocked_points": [i + 1 for i in res["blocked_points"]],  # 1-based, like rejoins_point
        "replans": [{"at_s": round(r.at_s, 3), "from_vertex": r.from_vertex,
                     "rejoins_point": r.target_point + 1 if r.target_point >= 0 else None,
                     "path_vertices": len(r.path), "time_ms": round(r.time_s * 1e3, 4)} for r in planner.replans],
        "replan_ms": {"count": len(times), "found_path": len(found),
                      "median": round(float(np.median(times)) * 1e3, 4) if len(times) else None,
                      "max": round(float(times.max()) * 1e3, 4) if len(times) else None},
        "joints_deg": [[round(float(v), 3) for v in np.degrees(q)] for q in res["q"]],
        "timing_s": {"build": planner.build_s, "query": float(times.sum()),
                     "obstacle_updates": float(np.sum(res["update_s"]))},
    }

"""Planner benchmarks: each thesis workload timed and printed beside the thesis's figure.

Best-of-N wall times (the machine is shared); medians where a distribution matters.
"""
import time

import numpy as np

from ..arm import default_arm
from . import benchmark, best_of, best_wall_and_cpu

THESIS_OBSTACLE = np.array([[195.0, 90.0, 80.0]])


def _ms(s):
    return round(s * 1e3, 4)


@benchmark("p2p_build", "static graph of the thesis experiment, 10 values per joint (thesis 19.8 s; target < 10 ms)")
def p2p_build(quick: bool) -> dict:
    from ..planners.p2p import StaticGraph
    arm = default_arm()
    g = StaticGraph(THESIS_OBSTACLE, arm)
    t, cpu = best_wall_and_cpu(lambda: StaticGraph(THESIS_OBSTACLE, arm), 10 if quick else 40)
    return {"configurations": g.configurations, "vertices": g.vertices, "edges": int(len(g.edges)),
            "build_ms": _ms(t), "build_cpu_ms": _ms(cpu), "thesis_s": 19.8, "speedup_vs_thesis": round(19.8 / t), "target_ms": 10.0,
            "ok": t < 0.010}


def _query_times(quick, goal):
    from ..planners.p2p import StaticGraph
    g = StaticGraph(THESIS_OBSTACLE, default_arm())
    s, gl = np.array([-100.0, 210.0]), np.array(goal)
    fresh, cached = [], []
    for _ in range(50 if quick else 300):
        g._trees.clear()  # a goal never asked before: snapping and a full BFS
        t0 = time.perf_counter()
        r = g.query(s, gl)
        fresh.append(time.perf_counter() - t0)
    for _ in range(50 if quick else 300):
        t0 = time.perf_counter()
        g.query(s, gl)
        cached.append(time.perf_counter() - t0)
    return r, np.array(fresh), np.array(cached)


@benchmark("p2p_query", "nearest vertices + BFS, (-100, 210) -> (120, 10) (thesis 0.019 s; target < 0.05 ms)")
def p2p_query(quick: bool) -> dict:
    r, fresh, cached = _query_times(quick, (120.0, 10.0))
    return {"path_vertices": len(r["path"]), "query_ms_best": _ms(fresh.min()), "query_ms_median": _ms(np.median(fresh)),
            "cached_tree_ms_median": _ms(np.median(cached)), "thesis_s": 0.019, "target_ms": 0.05,
            "ok": bool(fresh.min() < 5e-5)}


@benchmark("p2p_unreachable", "reporting the unreachable goal (100, -300) (thesis 0.24 s; target < 0.05 ms)")
def p2p_unreachable(quick: bool) -> dict:
    r, fresh, _ = _query_times(quick, (100.0, -300.0))
    return {"reachable": r["reachable"], "query_ms_best": _ms(fresh.min()), "query_ms_median": _ms(np.median(fresh)),
            "thesis_s": 0.24, "target_ms": 0.05, "ok": bool(fresh.min() < 5e-5 and not r["reachable"])}


@benchmark("p2p_build_30", "static graph with 30 values per joint, 27,000 configurations (target < 2 s)")
def p2p_build_30(quick: bool) -> dict:
    from ..planners.p2p import P2PParams, StaticGraph
    arm = default_arm()
    n = 20 if quick else 30
    g = StaticGraph(THESIS_OBSTACLE, arm, P2PParams(joint_samples=n))
    t, cpu = best_wall_and_cpu(lambda: StaticGraph(THESIS_OBSTACLE, arm, P2PParams(joint_samples=n)), 1 if quick else 2)
    t_free = best_of(lambda: StaticGraph([], arm, P2PParams(joint_samples=n)), 1)
    return {"configurations": g.configurations, "vertices": g.vertices, "edges": int(len(g.edges)),
            "build_s": round(t, 3), "build_cpu_s": round(cpu, 3), "build_without_obstacle_s": round(t_free, 3),
            "target_s": 2.0, "ok": t < 2.0}


@benchmark("trajectory_arc", "the thesis's arc, 15 points x 100 samples: IK + exact DP (thesis: Floyd-Warshall; target < 2 ms)")
def trajectory_arc(quick: bool) -> dict:
    from ..planners import trajectory as tp
    from ..planners.paths import arc_points
    arm = default_arm()
    xy = arc_points(140, 0, 155, -124, 124, 15)
    layers = tp.build_layers(xy, 100, arm)
    n = 20 if quick else 100
    build = best_of(lambda: tp.build_layers(xy, 100, arm), n)
    dp = best_of(lambda: tp.optimal(layers), n)
    both = best_of(lambda: tp.optimal(tp.build_layers(xy, 100, arm)), n)
    return {"solutions": layers.total, "ik_ms": _ms(build), "dp_ms": _ms(dp), "plan_ms": _ms(both),
            "greedy_ms": _ms(best_of(lambda: tp.greedy(layers), n)), "target_ms": 2.0, "ok": both < 0.002}


@benchmark("dynamic_replan", "dynamic replanning at 10 mm, the headless thesis scenario (target < 2 ms a replan)")
def dynamic_replan(quick: bool) -> dict:
    from ..planners.dynamic import DynamicPlanner
    from ..planners.scenario import Scenario, run, thesis_trajectory
    arm = default_arm()
    t0 = time.perf_counter()
    p = DynamicPlanner(thesis_trajectory(), arm, resolution_mm=10)
    build = time.perf_counter() - t0
    res = run(p, Scenario())
    times = np.array([r.time_s for r in p.replans])
    upd = np.array(res["update_s"])
    # the same replan again and again from a fixed state: the figure least disturbed by the machine
    p.current, p.progress = int(p.g.traj[24]), 24
    p.update_obstacles([(330.0, 20.0, 31.0)])
    again = best_of(p.replan, 20 if quick else 100)
    return {"vertices": p.vertices, "edges": p.edges, "build_s": round(build, 3), "goal_reached": res["goal_reached"],
            "replans": len(times), "replan_ms_median": _ms(np.median(times)), "replan_ms_max": _ms(times.max()),
            "replan_ms_best_repeated": _ms(again), "obstacle_update_ms_median": _ms(np.median(upd)),
            "target_ms": 2.0, "ok": bool(np.median(times) < 0.002)}

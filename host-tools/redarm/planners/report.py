"""Run each planner from plain parameters and shape the results as the CLI's JSON documents."""
import time

import numpy as np

from ..errors import InputError, UnreachableError
from ..kinematics import TYPE_NAMES
from . import trajectory as tp
from .execution import cumulative_time_s
from .p2p import P2PParams, StaticGraph, inside_obstacle


def _r(x, nd=4):
    return [round(float(v), nd) for v in np.ravel(x)]


def plan_summary(layers, plan, arm, stop_s):
    stops = list(plan.type_changes)
    cum = cumulative_time_s(plan.q, arm, stops, stop_s)
    return {
        "cost_rad": round(plan.cost_rad, 6),
        "types": plan.type_names(),
        "type_changes": plan.type_changes,
        "stops": stops,
        "changes": tp.change_deviation_mm(layers, plan, arm),
        "time_s": round(float(cum[-1]), 4),
        "cumulative_time_s": _r(cum),
        "joints_deg": [_r(np.degrees(q), 3) for q in plan.q],
    }


def trajectory(xy, k_samples, arm, from_q=None, stop_s=0.2):
    """(JSON dict, layers, {name: Plan}) for the path points xy."""
    t0 = time.perf_counter()
    layers = tp.build_layers(xy, k_samples, arm)
    t1 = time.perf_counter()
    best = tp.optimal(layers)
    t2 = time.perf_counter()
    plans = {"optimal": best, "fastest": tp.optimal(layers, tp.time_weights(arm, stop_s), "fastest"),
             "greedy": tp.greedy(layers, from_q)}
    t3 = time.perf_counter()
    try:
        plans["one_change"] = tp.plan_max_changes(layers, 1, "one_change")
    except UnreachableError:
        plans["one_change"] = None  # the path needs two changes or more
    t4 = time.perf_counter()
    out = {
        "points": len(xy), "samples": int(k_samples),
        "path_xy": [_r(p, 3) for p in xy],
        "solutions_total": layers.total,
        "solutions_per_point": [int(len(t)) for t in layers.types],
        "types_per_point": [sorted({TYPE_NAMES[i] for i in t}) for t in layers.types],
    }
    for name, plan in plans.items():
        out[name] = plan_summary(layers, plan, arm, stop_s) if plan is not None else None
    out["assumptions"] = {
        "max_speed_deg_s": _r(np.degrees(arm.max_speed_rad_s[:3]), 3), "stop_s": stop_s,
        "greedy_starts_from_deg": _r(np.degrees(np.zeros(3) if from_q is None else from_q[:3]), 3),
        "one_change": "least total joint motion among plans with at most one type change",
        "fastest": "least estimated execution time (moves at the speed limits, stop_s per type change)",
    }
    out["timing_s"] = {"build": t1 - t0, "query": t2 - t1, "greedy": t3 - t2, "one_change": t4 - t3}
    return out, layers, plans


def p2p(start, goal, obstacles, arm, params: P2PParams):
    """(JSON dict, graph, query result)."""
    for name, p in (("start", start), ("goal", goal)):
        if len(obstacles) and inside_obstacle(np.asarray(p), obstacles):
            raise InputError(f"the {name} ({p[0]:g}, {p[1]:g}) lies inside an obstacle")
    graph = StaticGraph(obstacles, arm, params)
    if graph.vertices == 0:
        raise UnreachableError("every configuration collides with an obstacle: the graph is empty")
    res = graph.query(start, goal)
    for name, p, v in (("start", start, res["start"]), ("goal", goal, res["goal"])):
        d = float(np.hypot(*(graph.xy[v] - p)))
        if d >= params.alpha_mm:
            raise UnreachableError(f"the {name} ({p[0]:g}, {p[1]:g}) is {d:.1f} mm from the nearest "
                                   f"collision-free configuration (more than alpha = {params.alpha_mm:g} mm)")
    out = {
        "configurations": graph.configurations,
        "vertices": graph.vertices,
        "edges": int(len(graph.edges)),
        "components": int(graph.n_components),
        "start_vertex": _r(graph.xy[res["start"]], 2),
        "goal_vertex": _r(graph.xy[res["goal"]], 2),
        "snap_mm": {"start": round(float(np.hypot(*(graph.xy[res["start"]] - start))), 3),
                    "goal": round(float(np.hypot(*(graph.xy[res["goal"]] - goal))), 3)},
        "reachable": bool(res["reachable"]),
        "path": [{"joints_deg": _r(np.degrees(graph.q[v]), 3), "xy": _r(graph.xy[v], 3),
                  "type": TYPE_NAMES[graph.types[v]]} for v in res["path"]],
        "parameters": {"joint_samples": params.joint_samples, "alpha_mm": params.alpha_mm,
                       "beta_rad": params.beta_rad, "cell_mm": params.cell_mm,
                       "obstacles": [_r(o, 3) for o in obstacles]},
        "timing_s": {"build": graph.build_s, "query": res["query_s"]},
    }
    return out, graph, res

"""`redarm plan trajectory|p2p|dynamic`: the thesis's three planners, with plots, G-code and sending."""
import math
import re
import sys

import numpy as np

from ..arm import default_arm, load_arm
from ..errors import InputError
from . import emit_json

EXIT_NO_PATH = 1  # a valid question whose answer is "no path" (errors exit 2)


def _numbers_may_be_negative(p):
    """Let `--start -100,210` through: argparse only takes plain numbers like -100 as values."""
    p._negative_number_matcher = re.compile(r"^-\d[\d.,eE+-]*$")


def _common(p, plot_help):
    _numbers_may_be_negative(p)
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--plot", metavar="PNG", help=plot_help)
    p.add_argument("--gcode", metavar="FILE", help="write the planned motion as G-code (G0 A B C D, degrees)")
    p.add_argument("--send", metavar="PORT", help="stream the planned motion to a robot (validated whole first)")
    p.add_argument("--motors-on", action="store_true", help="with --send: turn the motors on (M17) first")
    p.add_argument("--arm", metavar="JSON", help="arm description (default: config/arm.json)")


def register(sub):
    p = sub.add_parser("plan", help="plan motions: trajectory (least joint motion), p2p (static obstacles), dynamic",
                       description="The thesis's planners (ch. 3-4). Lengths in mm, angles in degrees.")
    ps = p.add_subparsers(dest="planner", metavar="PLANNER")
    t = ps.add_parser("trajectory", help="follow a path with the least total joint motion (exact DP), vs greedy",
                      description="Divide a path into N points, sample K link-3 orientations per point (both "
                                  "elbows), and find the plan of least total joint motion (eq. 3.1) exactly; "
                                  "compare it with the thesis's greedy approach and the best one-change plan.")
    g = t.add_mutually_exclusive_group(required=True)
    g.add_argument("--arc", metavar="CX,CY,R,FROM_DEG,TO_DEG", help="an arc of a circle (CCW when TO > FROM)")
    g.add_argument("--line", metavar="X0,Y0,X1,Y1", help="a straight segment")
    g.add_argument("--points-file", metavar="FILE", help="a polyline: JSON [[x,y],...] or one 'x,y' per line")
    g.add_argument("--thesis", action="store_true", help="the thesis's arc: centre (140, 0), R 155, -124..124 deg")
    t.add_argument("--points", type=int, default=15, metavar="N", help="path points (default 15)")
    t.add_argument("--samples", type=int, default=100, metavar="K", help="link-3 orientations per point (default 100)")
    t.add_argument("--from-joints", metavar="A,B,C", help="the robot's joints (deg) the greedy plan starts nearest (default 0,0,0)")
    t.add_argument("--stop-s", type=float, default=0.2, help="time lost per stop at a type change (default 0.2 s)")
    t.add_argument("--approach", choices=("optimal", "fastest", "greedy", "one_change"), default="optimal",
                   help="which plan --gcode/--send execute (default optimal)")
    _common(t, "workspace with the plans and the Fig. 3.18 execution-time comparison")
    t.set_defaults(func=run_trajectory)

    q = ps.add_parser("p2p", help="point to point around static obstacles (BFS on a configuration graph)",
                      description="Build the thesis's configuration graph (joint lattice, obstacles removed, "
                                  "alpha/beta/cell rules, collision-free motions) and find a BFS path between the "
                                  "vertices nearest start and goal. Exit 1 when there is no path.")
    q.add_argument("--start", required=True, metavar="X,Y")
    q.add_argument("--goal", required=True, metavar="X,Y")
    q.add_argument("--obstacle", action="append", default=[], metavar="CX,CY,SIDE", help="a square obstacle (repeatable)")
    q.add_argument("--joint-samples", type=int, default=10, help="values per joint over its limits (default 10)")
    q.add_argument("--alpha", type=float, default=50.0, help="max tool distance of an edge, mm (default 50)")
    q.add_argument("--beta", type=float, default=0.8, help="max joint distance of an edge, rad (default 0.8)")
    q.add_argument("--cell", type=float, default=10.0, help="workspace cell side a, mm (default 10)")
    _common(q, "workspace with the graph, obstacle and the path drawn as arm poses")
    q.set_defaults(func=run_p2p)

    d = ps.add_parser("dynamic", help="follow trajectory eq. 4.3 while a moving obstacle crosses it (headless)",
                      description="The thesis's Webots experiment, headless: a grid graph of IK solutions, "
                                  "obstacles blocking cells and motions, BFS back to the trajectory.")
    d.add_argument("--resolution", type=float, default=10.0, help="workspace grid cell, mm (default 10)")
    d.add_argument("--samples", type=int, default=24, help="IK solutions sampled per cell (default 24)")
    d.add_argument("--threshold", type=float, default=0.5, help="max joint motion of an edge, rad (default 0.5)")
    d.add_argument("--reaction-time", type=float, default=0.2, help="s; the margin grows by speed x this (default 0.2)")
    d.add_argument("--clearance", type=float, default=5.0, help="fixed margin around obstacles, mm (default 5)")
    d.add_argument("--side", type=float, default=31.0, help="obstacle side, mm (default 31)")
    d.add_argument("--obstacle-from", default="330,-100", metavar="X,Y")
    d.add_argument("--obstacle-to", default="330,140", metavar="X,Y")
    d.add_argument("--gif", metavar="FILE", help="also write an animation (needs pillow)")
    _common(d, "trajectory, blocked part, replanned path, obstacle and arm poses")
    d.set_defaults(func=run_dynamic)
    p.set_defaults(func=lambda a: (p.print_help(), 2)[1])


def _arm(args):
    return load_arm(args.arm) if args.arm else default_arm()


def _execute(args, q, arm, stops=(), comment=None):
    from ..planners.execution import gcode_lines, send_plan, write_gcode

    out = {}
    if args.gcode or args.send:
        lines = gcode_lines(q, arm, stops, comment)  # validates the whole plan first
        if args.gcode:
            write_gcode(args.gcode, lines)
            out["gcode"] = args.gcode
        if args.send:
            out["sent"] = send_plan(args.send, lines, args.motors_on)
    return out


def _finish(args, out, text_lines):
    if args.json:
        emit_json(out)
    else:
        print("\n".join(text_lines))


def run_trajectory(args) -> int:
    from ..planners import paths, report

    arm = _arm(args)
    if args.thesis:
        xy = paths.arc_points(140, 0, 155, -124, 124, args.points)
    elif args.arc:
        xy = paths.arc_points(*paths.parse_floats(args.arc, 5, "--arc"), args.points)
    elif args.line:
        xy = paths.line_points(*paths.parse_floats(args.line, 4, "--line"), args.points)
    else:
        xy = paths.resample(paths.load_points(args.points_file), args.points)
    if not 2 <= args.samples <= 1000:
        raise InputError("--samples must be from 2 to 1000 (the DP holds a samples^2 matrix per point)")
    if args.points > 100_000:
        raise InputError("--points must be at most 100000")
    if not math.isfinite(args.stop_s) or args.stop_s < 0:
        raise InputError("--stop-s must be a finite number >= 0")
    from_q = np.radians(paths.parse_floats(args.from_joints, 3, "--from-joints")) if args.from_joints else None
    out, layers, plans = report.trajectory(xy, args.samples, arm, from_q, args.stop_s)
    chosen = plans[args.approach]
    if chosen is None:
        raise InputError(f"no {args.approach} plan exists for this path")
    out.update(_execute(args, chosen.q, arm, chosen.type_changes, f"redarm plan trajectory ({args.approach})"))
    if args.plot:
        from ..planners.plots import plot_trajectory
        plot_trajectory(args.plot, out, layers, plans, arm)
    text = [f"{out['points']} points, {out['solutions_total']} IK solutions"]
    for name in ("optimal", "fastest", "one_change", "greedy"):
        s = out[name]
        if s:
            text.append(f"{name:>10}: cost {s['cost_rad']:.3f} rad, time {s['time_s']:.3f} s, "
                        f"type changes after points {s['type_changes'] or 'none'}")
    _finish(args, out, text)
    return 0


def run_p2p(args) -> int:
    from ..planners import paths, report
    from ..planners.p2p import P2PParams

    arm = _arm(args)
    start = np.array(paths.parse_floats(args.start, 2, "--start"))
    goal = np.array(paths.parse_floats(args.goal, 2, "--goal"))
    obstacles = np.array([paths.parse_floats(o, 3, "--obstacle") for o in args.obstacle]).reshape(-1, 3)
    params = P2PParams(args.joint_samples, args.alpha, args.beta, args.cell)
    out, graph, res = report.p2p(start, goal, obstacles, arm, params)
    if res["reachable"]:
        out.update(_execute(args, graph.q[res["path"]], arm, comment="redarm plan p2p"))
    if args.plot:
        from ..planners.plots import plot_p2p
        plot_p2p(args.plot, out, graph, res, arm)
    text = [f"graph: {out['vertices']} vertices, {out['edges']} edges, built in {out['timing_s']['build'] * 1e3:.2f} ms",
            f"start -> {out['start_vertex']}, goal -> {out['goal_vertex']}"]
    text.append(f"path of {len(out['path'])} vertices" if out["reachable"] else "no path: the goal is not connected to the start")
    _finish(args, out, text)
    if not out["reachable"]:
        print(f"redarm plan p2p: no collision-free path from ({start[0]:g}, {start[1]:g}) to "
              f"({goal[0]:g}, {goal[1]:g})", file=sys.stderr)
        return EXIT_NO_PATH
    return 0


def run_dynamic(args) -> int:
    from ..planners import paths
    from ..planners.dynamic import DynamicPlanner
    from ..planners.scenario import Scenario, report, run, thesis_trajectory

    arm = _arm(args)
    if not (math.isfinite(args.side) and args.side > 0):
        raise InputError("--side must be a finite number > 0")
    sc = Scenario(side_mm=args.side, from_xy=tuple(paths.parse_floats(args.obstacle_from, 2, "--obstacle-from")),
                  to_xy=tuple(paths.parse_floats(args.obstacle_to, 2, "--obstacle-to")))
    planner = DynamicPlanner(thesis_trajectory(sc.points, sc.duration_s), arm, args.resolution, args.samples,
                             args.threshold, args.reaction_time, args.clearance)
    from tqdm import tqdm
    with tqdm(total=sc.points - 1, unit="move", desc="simulating", leave=False, disable=None) as bar:
        res = run(planner, sc, progress=bar)
    out = report(planner, res, sc)
    if res["goal_reached"]:
        out.update(_execute(args, res["q"], arm, comment="redarm plan dynamic (as executed)"))
    if args.plot or args.gif:
        from ..planners.plots import plot_dynamic
        out.update(plot_dynamic(args.plot, args.gif, res, planner, sc))
    r = out["replan_ms"]
    text = [f"graph: {planner.vertices} vertices, {planner.edges} edges (built in {planner.build_s:.2f} s)",
            f"goal reached: {out['goal_reached']} after {out['ticks']} ticks of {sc.duration_s / (sc.points - 1):g} s; "
            f"least clearance {out['min_clearance_mm']} mm (touched: {out['touched_obstacle']})",
            f"replans: {r['count']} (median {r['median']} ms, max {r['max']} ms)"]
    _finish(args, out, text)
    if not res["goal_reached"]:
        print("redarm plan dynamic: the arm did not reach the goal", file=sys.stderr)
        return EXIT_NO_PATH
    return 0

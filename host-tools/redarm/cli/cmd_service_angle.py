"""`redarm service-angle X Y`: the orientations of link 3 (and the tool) with which the arm reaches a point."""
import math

from ..errors import InputError
from ..geometry import parse_obstacle
from ..kinematics.core import arm_or_default
from . import emit_json


def register(sub):
    p = sub.add_parser("service-angle", help="service angle at a point (thesis Fig. 2.10, 2.11)",
                       description="Feasible orientations psi = theta1+theta2+theta3 of link 3 per solution "
                       "type at (X, Y), whether they form one connected set, and the tool orientations "
                       "phi = psi + theta4 within the fourth joint's limit. Closed form, no sampling.")
    p.add_argument("x_mm", type=float, metavar="X", help="x of the point in mm")
    p.add_argument("y_mm", type=float, metavar="Y", help="y of the point in mm")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.add_argument("--plot", metavar="PNG", help="write a plot of the configurations and intervals")
    p.add_argument("--obstacle", action="append", default=[], metavar="CX,CY,SIDE",
                   help="square obstacle (centre and side in mm), repeatable: configurations whose "
                   "links touch it do not count (write --obstacle=-100,50,20 when CX is negative)")
    p.set_defaults(func=run)


def _deg(rad: float) -> float:
    return round(math.degrees(rad), 6)


def run(args) -> int:
    from ..analysis.service_angle import service_angle

    if not (math.isfinite(args.x_mm) and math.isfinite(args.y_mm)):
        raise InputError("X and Y must be finite numbers")
    arm = arm_or_default(None)
    if args.plot:
        from ..analysis.plots import check_plot_path
        check_plot_path(args.plot)
    obstacles = [parse_obstacle(o) for o in args.obstacle]
    sa = service_angle(args.x_mm, args.y_mm, arm, obstacles)
    intervals = [{"type": p.type, "from_deg": _deg(p.from_rad), "to_deg": _deg(p.to_rad),
                  "span_deg": _deg(p.to_rad - p.from_rad)} for p in sa.pieces]
    out = {
        "x_mm": args.x_mm, "y_mm": args.y_mm,
        "obstacles": [{"cx_mm": cx, "cy_mm": cy, "side_mm": sd} for cx, cy, sd in obstacles],
        "point": "end of link 3" + (" (the tool: l4 = 0)" if arm.link_mm[3] == 0 else
                                    f" (the tool is l4 = {arm.link_mm[3]:g} mm further along phi)"),
        "psi": "theta1 + theta2 + theta3 in degrees, continuous along each piece (not wrapped to +-180)",
        "types": sorted({p.type for p in sa.pieces}),
        "intervals": intervals,
        "total_deg": _deg(sa.total_rad()),
        "continuous": sa.continuous,
        "groups": [[sa.pieces[i].type for i in g] for g in sa.groups],
        "tool_intervals": [{"from_deg": _deg(lo), "to_deg": _deg(hi), "types": names}
                           for lo, hi, names in sa.tool_intervals()],
        "tool_total_deg": _deg(sa.tool_total_rad()),
    }
    if args.plot:
        from ..analysis.plots import plot_service_angle
        plot_service_angle(sa, args.plot, arm, obstacles)
        out["plot"] = args.plot
    if args.json:
        emit_json(out)
    else:
        state = "continuous" if sa.continuous else f"not continuous ({len(sa.groups)} groups)"
        print(f"service angle at ({args.x_mm:g}, {args.y_mm:g}): {out['total_deg']:.2f} deg, {state}")
        for i in intervals:
            print(f"  {i['type']}  psi {i['from_deg']:9.3f} .. {i['to_deg']:9.3f} deg")
        for t in out["tool_intervals"]:
            print(f"  tool phi {t['from_deg']:9.3f} .. {t['to_deg']:9.3f} deg ({'+'.join(t['types'])})")
    return 0

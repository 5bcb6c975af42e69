"""`redarm ik X Y`: the joint angles that put the tool at (X, Y), nearest to a given configuration."""
import math

import numpy as np

from ..errors import InputError, UnreachableError
from ..kinematics import TYPE_NAMES, nearest, psi_intervals
from ..kinematics.core import arm_or_default
from . import emit_json


def register(sub):
    p = sub.add_parser("ik", help="inverse kinematics: the nearest solution for a point (deg)",
                       description="The solution of least total joint motion from --from (default all "
                       "zeros) that reaches (X, Y) within the joint limits, optionally of given types "
                       "and with a given tool orientation; also the feasible link-3 orientations per type.")
    p.add_argument("x_mm", type=float, metavar="X", help="x in mm")
    p.add_argument("y_mm", type=float, metavar="Y", help="y in mm")
    p.add_argument("--phi", type=float, metavar="DEG", help="required tool orientation in degrees")
    p.add_argument("--type", action="append", metavar="TYPE", choices=TYPE_NAMES,
                   help="allowed solution type (repeatable; default any)")
    p.add_argument("--from", dest="from_deg", type=float, nargs=4, metavar="DEG", default=[0.0] * 4,
                   help="current joints theta1..theta4 in degrees")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=run)


def run(args) -> int:
    values = [args.x_mm, args.y_mm] + list(args.from_deg) + ([args.phi] if args.phi is not None else [])
    if not all(math.isfinite(v) for v in values):
        raise InputError("X, Y, --phi and --from must be finite numbers")
    arm = arm_or_default(None)
    xy = np.array([args.x_mm, args.y_mm])
    phi = None if args.phi is None else math.radians(args.phi)
    iv = psi_intervals(xy, arm).intervals(0)
    available = [n for n in TYPE_NAMES if iv[n]]
    res = nearest(xy, np.radians(args.from_deg), types=args.type, phi_rad=phi, arm=arm)
    if not res.found:
        r = math.hypot(*xy)
        if not available:
            raise UnreachableError(f"no configuration within the joint limits reaches ({args.x_mm:g}, {args.y_mm:g})"
                                   f" ({r:.1f} mm from the base; the arm reaches {arm.reach_mm:g} mm)")
        wanted = "+".join(args.type) if args.type else "any type"
        extra = f" with phi = {args.phi:g} deg" if phi is not None else ""
        raise UnreachableError(f"({args.x_mm:g}, {args.y_mm:g}) is reachable by {'+'.join(available)}, "
                               f"but not by {wanted}{extra}")
    q = res.q
    out = {
        "x_mm": args.x_mm, "y_mm": args.y_mm, "joints_deg": [round(math.degrees(v), 6) for v in q],
        "type": TYPE_NAMES[int(res.types)], "psi_deg": round(math.degrees(q[:3].sum()), 6),
        "phi_deg": round(math.degrees(q.sum()), 6), "motion_deg": round(math.degrees(float(res.cost_rad)), 6),
        "types_available": available,
        "psi_intervals_deg": {n: [[round(math.degrees(a), 6), round(math.degrees(b), 6)] for a, b in iv[n]]
                              for n in TYPE_NAMES},
    }
    if args.json:
        emit_json(out)
    else:
        print(" ".join(f"{k}={v}" for k, v in out.items() if k != "psi_intervals_deg"))
    return 0

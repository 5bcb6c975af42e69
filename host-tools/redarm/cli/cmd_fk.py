"""`redarm fk A B C D`: the tool pose for joint angles in degrees."""
import math

import numpy as np

from ..errors import InputError
from ..kinematics import TYPE_NAMES, classify, fk, within_limits
from . import emit_json


def register(sub):
    p = sub.add_parser("fk", help="forward kinematics: tool pose for joint angles (deg)")
    p.add_argument("angles_deg", nargs=4, type=float, metavar="DEG", help="theta1..theta4 in degrees")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=run)


def run(args) -> int:
    if not all(math.isfinite(a) for a in args.angles_deg):
        raise InputError("angles must be finite numbers")
    q = np.radians(args.angles_deg)
    x, y, z, phi = fk(q)
    out = {
        "x_mm": round(float(x), 6), "y_mm": round(float(y), 6), "z_mm": round(float(z), 6),
        "phi_deg": round(math.degrees(phi), 6), "type": TYPE_NAMES[int(classify(q))],
        "within_limits": bool(within_limits(q)),
    }
    if args.json:
        emit_json(out)
    else:
        print(" ".join(f"{k}={v}" for k, v in out.items()))
    return 0

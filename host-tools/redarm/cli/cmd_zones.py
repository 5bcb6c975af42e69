"""`redarm zones`: which sets of IK solution types reach each point of the workspace (Fig. 2.6, 2.8)."""
import math

from tqdm import tqdm

from ..errors import InputError
from ..geometry import parse_obstacle
from ..kinematics.core import arm_or_default
from . import emit_json


def register(sub):
    p = sub.add_parser("zones", help="workspace zones by the sets of IK solution types (thesis Fig. 2.6, 2.8)",
                       description="Classify a grid over the workspace by which solution types (RR, RL, "
                       "LR, LL) reach each point within the joint limits; with obstacles, configurations "
                       "whose links touch a square are removed.")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.add_argument("--plot", metavar="PNG", help="write the zones map to this PNG")
    p.add_argument("--obstacle", action="append", default=[], metavar="CX,CY,SIDE",
                   help="square obstacle (centre and side in mm), repeatable; the thesis's is 195,90,80 "
                   "(write --obstacle=-100,50,20 when CX is negative)")
    p.add_argument("--resolution", type=float, metavar="MM",
                   help="grid step in mm (default 2, or 4 with obstacles)")
    p.add_argument("--samples", type=int, metavar="K",
                   help="with obstacles, sample K link-3 orientations per point as the thesis does, "
                   "instead of the exact collision boundaries")
    p.set_defaults(func=run)


def _compare(out: dict, with_obstacles: bool) -> dict:
    """Our map beside the thesis's statements (Fig. 2.6: ten zones; Fig. 2.8: with its obstacle
    the RR and LL zones each fall into two separate parts)."""
    split = sorted(name for name, t in out["types"].items() if t["regions"] >= 2)
    known = [s["thesis_zone"] for s in out["type_sets"] if s["thesis_zone"]]
    result = {"distinct_sets": out["zone_count"], "thesis_zones": 10,
              "matching_thesis_sets": len(known),
              "new_sets": [s["types"] for s in out["type_sets"] if not s["thesis_zone"]],
              "types_in_several_parts": split}
    if with_obstacles:
        result["thesis_says"] = "with the obstacle at (195, 90), side 80: RR and LL each in two parts"
    else:
        result["thesis_says"] = "ten zones for the default arm"
    return result


def run(args) -> int:
    from ..analysis.zones import zone_map  # matplotlib and friends only when asked for

    obstacles = [parse_obstacle(o) for o in args.obstacle]
    resolution = args.resolution if args.resolution is not None else (4.0 if obstacles else 2.0)
    if not math.isfinite(resolution) or resolution <= 0:
        raise InputError(f"--resolution must be a positive number of mm, got {resolution}")
    if args.samples is not None and not 8 <= args.samples <= 3600:
        raise InputError(f"--samples must be between 8 and 3600, got {args.samples}")
    arm = arm_or_default(None)
    if args.plot:
        from ..analysis.plots import check_plot_path
        check_plot_path(args.plot)

    def bar(chunks):
        return tqdm(chunks, desc="zones", unit="chunk", leave=False, disable=None)

    method = "sampled" if args.samples is not None else "exact"
    zmap = zone_map(resolution, obstacles, args.samples or 360, arm, progress=bar, method=method)
    sets = zmap.type_sets()
    out = {
        "resolution_mm": resolution, "method": zmap.method,
        "k_samples": zmap.k_samples or None,
        "obstacles": [{"cx_mm": cx, "cy_mm": cy, "side_mm": s} for cx, cy, s in obstacles],
        "zone_count": len(sets), "thesis_zone_count": 10,
        "workspace_area_mm2": round(sum(s["area_mm2"] for s in sets), 3),
        "type_sets": sets, "types": zmap.type_summary(),
    }
    out["thesis_comparison"] = _compare(out, bool(obstacles))
    if args.plot:
        from ..analysis.plots import plot_zones
        plot_zones(zmap, args.plot)
        out["plot"] = args.plot
    if args.json:
        emit_json(out)
    else:
        print(f"{len(sets)} distinct type sets (thesis: 10), grid {resolution:g} mm, {zmap.method}")
        split = out["thesis_comparison"]["types_in_several_parts"]
        if split:
            print(f"  types in several separate parts: {', '.join(split)}")
        for s in sets:
            zone = f"zone {s['thesis_zone']:>2}" if s["thesis_zone"] else "new    "
            print(f"  {zone}  {'+'.join(s['types']):<12} {s['area_mm2']:>10.0f} mm2  regions {s['regions']}")
        if args.plot:
            print(f"plot: {args.plot}")
    return 0

"""PNG plots of the zones map and the service angle (matplotlib, Agg: no display needed)."""
import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Circle, Patch, Rectangle  # noqa: E402

from ..errors import RedarmError  # noqa: E402
from ..kinematics import TYPE_NAMES, ik_at, joint_points  # noqa: E402
from .zones import THESIS_ZONES, ZoneMap, mask_names  # noqa: E402

TYPE_COLOURS = {"RR": "#d62728", "RL": "#ff7f0e", "LR": "#2ca02c", "LL": "#1f77b4"}
ZONE_COLOURS = ["#e41a1c", "#ff7f00", "#ffd92f", "#a65628", "#984ea3", "#4daf4a",
                "#f781bf", "#80b1d3", "#377eb8", "#1b3f8b"]
EXTRA_COLOURS = ["#999999", "#66c2a5", "#fc8d62", "#8da0cb", "#e78ac3", "#a6d854", "#b3b3b3"]


def _save(fig, path):
    try:
        fig.savefig(path, dpi=100)
    except OSError as exc:
        raise RedarmError(f"cannot write plot {path}: {exc}") from None
    finally:
        plt.close(fig)


def _set_colour(names, extra):
    zone = THESIS_ZONES.get(tuple(names))
    if zone:
        return ZONE_COLOURS[zone[0] - 1]
    key = tuple(names)
    extra.setdefault(key, EXTRA_COLOURS[len(extra) % len(EXTRA_COLOURS)])
    return extra[key]


def _workspace_axes(ax, zmap_or_arm_reach, obstacles=()):
    reach = zmap_or_arm_reach
    ax.add_patch(Circle((0, 0), reach, fill=False, ls="--", lw=0.8, color="0.4"))
    for cx, cy, side in obstacles:
        ax.add_patch(Rectangle((cx - side / 2, cy - side / 2), side, side, fc="0.15", ec="k", hatch="//", alpha=0.8))
    ax.plot(0, 0, "ks", ms=6)
    ax.set_xlim(-reach * 1.05, reach * 1.05)
    ax.set_ylim(-reach * 1.05, reach * 1.05)
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.grid(True, lw=0.3, alpha=0.5)


def plot_zones(zmap: ZoneMap, path) -> None:
    """The zones map beside one small map per type (thesis Fig. 2.6 and 2.8)."""
    sets = zmap.type_sets()
    extra = {}
    image = np.ones(zmap.mask.shape + (4,))
    handles = []
    for s in sets:
        colour = matplotlib.colors.to_rgba(_set_colour(s["types"], extra))
        value = sum(1 << TYPE_NAMES.index(n) for n in s["types"])
        image[zmap.mask == value] = colour
        label = ("zone %d: " % s["thesis_zone"] if s["thesis_zone"] else "new: ") + "+".join(s["types"])
        handles.append(Patch(color=colour, label=f"{label} ({s['area_mm2']:.0f} mm²)"))
    half = zmap.resolution_mm / 2
    extent = (zmap.x_mm[0] - half, zmap.x_mm[-1] + half, zmap.y_mm[0] - half, zmap.y_mm[-1] + half)
    reach = zmap.arm.reach_mm
    fig = plt.figure(figsize=(15, 9.5))
    grid = fig.add_gridspec(2, 4, width_ratios=[2.2, 2.2, 1, 1], left=0.06, right=0.98, top=0.9,
                            bottom=0.22, wspace=0.35, hspace=0.3)
    summary = zmap.type_summary()
    ax = fig.add_subplot(grid[:, :2])
    ax.imshow(image, origin="lower", extent=extent, interpolation="nearest")
    _workspace_axes(ax, reach, zmap.obstacles)
    pts = joint_points(np.zeros(4), zmap.arm)
    ax.plot(pts[:, 0], pts[:, 1], "-o", color="k", lw=2, ms=4, label="arm at home")
    title = f"Zones of IK solution types: {len(sets)} distinct type sets (thesis: 10)"
    if len(zmap.obstacles):
        how = f"sampled K = {zmap.k_samples}" if zmap.k_samples else "exact collision boundaries"
        title += f"\nwith {len(zmap.obstacles)} obstacle(s), {how}"
    ax.set_title(title)
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.08), ncol=3, fontsize=8,
              title="type set (zone numbers as in thesis Fig. 2.6)")
    for t, name in enumerate(TYPE_NAMES):
        sub = fig.add_subplot(grid[t // 2, 2 + t % 2])
        has = (zmap.mask >> t & 1).astype(bool)
        rgba = np.ones(has.shape + (4,))
        rgba[has] = matplotlib.colors.to_rgba(TYPE_COLOURS[name])
        sub.imshow(rgba, origin="lower", extent=extent, interpolation="nearest")
        _workspace_axes(sub, reach, zmap.obstacles)
        parts = summary[name]["regions"]
        sub.set_title(f"type {name}: {has.sum() * zmap.cell_area_mm2:.0f} mm², {parts} part(s)", fontsize=9)
        sub.tick_params(labelsize=7)
        if t % 2:
            sub.set_ylabel("")
    fig.suptitle(f"redarm workspace, grid {zmap.resolution_mm:g} mm ({zmap.method})", y=0.99)
    _save(fig, path)


def plot_service_angle(sa, path, arm, obstacles=()) -> None:
    """The arm at configurations reaching the point, and the psi and tool intervals as bars."""
    fig, (ax, bars) = plt.subplots(1, 2, figsize=(14, 6.5), gridspec_kw={"width_ratios": [1.1, 1]})
    fig.subplots_adjust(left=0.06, right=0.9, top=0.88, bottom=0.1, wspace=0.25)
    _workspace_axes(ax, arm.reach_mm, obstacles)
    wrist = np.array([sa.x_mm, sa.y_mm])
    seen = set()
    for p in sa.pieces:
        for psi in np.linspace(p.from_rad, p.to_rad, 5 if p.to_rad > p.from_rad else 1):
            q, _ = ik_at(wrist, np.array(psi), arm, reach_slack=1e-9)
            pts = joint_points(q[p.elbow], arm)
            label = None if p.type in seen else f"{p.type} configurations"
            seen.add(p.type)
            ax.plot(pts[:, 0], pts[:, 1], "-o", color=TYPE_COLOURS[p.type], lw=1.2, ms=2.5, alpha=0.8, label=label)
    ax.plot(sa.x_mm, sa.y_mm, "k*", ms=14, label="point P")
    ax.legend(loc="lower left", fontsize=8)
    ax.set_title(f"Configurations reaching P = ({sa.x_mm:g}, {sa.y_mm:g}) mm")

    rows = list(TYPE_NAMES) + ["tool φ"]
    group_of = {i: g for g, members in enumerate(sa.groups) for i in members}
    for i, p in enumerate(sa.pieces):
        y = TYPE_NAMES.index(p.type)
        lo, hi = math.degrees(p.from_rad), math.degrees(p.to_rad)
        bars.barh(y, max(hi - lo, 0.6), left=lo, color=TYPE_COLOURS[p.type], height=0.6)
        if len(sa.groups) > 1:  # which pieces the arm can sweep between without leaving P
            bars.text(0.5 * (lo + hi), y - 0.36, f"group {group_of[i] + 1}", ha="center", fontsize=7)
    for lo, hi, _ in sa.tool_intervals():
        bars.barh(4, math.degrees(hi - lo), left=math.degrees(lo), color="0.45", height=0.6)
    bars.set_yticks(range(len(rows)), rows)
    bars.invert_yaxis()
    bars.set_xlabel("ψ = θ1 + θ2 + θ3 (types) and φ = ψ + θ4 (tool) [deg]")
    bars.grid(True, axis="x", lw=0.3)
    groups = len(sa.groups)
    state = "continuous" if sa.continuous else f"not continuous: {groups} separate groups"
    bars.set_title(f"Service angle {math.degrees(sa.total_rad()):.1f}° ({state})\n"
                   f"tool orientations {math.degrees(sa.tool_total_rad()):.1f}°")
    legend = [Patch(color=TYPE_COLOURS[n], label=n) for n in TYPE_NAMES] + [Patch(color="0.45", label="tool φ")]
    bars.legend(handles=legend, loc="center left", bbox_to_anchor=(1.0, 0.5), fontsize=8)
    _save(fig, path)


__all__ = ["plot_zones", "plot_service_angle", "mask_names"]


def check_plot_path(path) -> None:
    """Fail before the work when the PNG cannot be written where asked."""
    from pathlib import Path

    parent = Path(path).expanduser().resolve().parent
    if not parent.is_dir():
        raise RedarmError(f"cannot write plot {path}: directory {parent} does not exist")

"""Workspace zones: which sets of solution types reach each point (thesis Fig. 2.6 and 2.8).

Without obstacles each grid point is classified exactly by the closed-form psi intervals.
With obstacles the collision boundaries join the limit boundaries (obstacle_events) and each
arc is tested at its midpoint with the links checked against the squares; or, as the thesis
does, by K sampled link-3 orientations (method "sampled"). Types that exist only at isolated
configurations (a point exactly on a limit curve) do not count: they have no area.
"""
import math
from dataclasses import dataclass, field

import numpy as np

from ..arm import ArmModel
from ..errors import InputError
from ..geometry import as_squares, points_collide
from ..kinematics import TYPE_NAMES, classify, ik_at, joint_points, psi_intervals, sample_psi, within_limits
from ..kinematics.intervals import boundary_psi, sorted_bounds
from .obstacle_events import collision_psi_events
from ..kinematics.core import arm_or_default
from .regions import count_regions

# The thesis names its ten zones by number; the text fixes 1-6 and 10, 7-9 are the mirror
# images (theta -> -theta swaps R and L) of 4, 3 and 2 and their order is our guess.
THESIS_ZONES = {
    ("RR",): (1, "stated"), ("RL", "RR"): (2, "stated"), ("LR", "RL", "RR"): (3, "stated"),
    ("LL", "RL", "RR"): (4, "stated"), ("LL", "RR"): (5, "stated"),
    ("LL", "LR", "RL", "RR"): (6, "stated"), ("LL", "LR", "RR"): (7, "inferred: mirror of 4"),
    ("LL", "LR", "RL"): (8, "inferred: mirror of 3"), ("LL", "LR"): (9, "inferred: mirror of 2"),
    ("LL",): (10, "stated"),
}
MIN_RESOLUTION_MM = 0.5
SPECK_CELLS = 4  # connected parts smaller than this are not counted as regions
MAX_CELLS = 4_000_000


def mask_names(mask: int) -> list:
    return sorted(TYPE_NAMES[t] for t in range(4) if mask >> t & 1)


@dataclass
class ZoneMap:
    """mask (ny, nx): bit t set where type t reaches the cell centre (x_mm[i], y_mm[j])."""

    x_mm: np.ndarray
    y_mm: np.ndarray
    mask: np.ndarray
    resolution_mm: float
    obstacles: np.ndarray
    method: str
    k_samples: int = 0
    arm: ArmModel = field(default=None, repr=False)

    @property
    def cell_area_mm2(self) -> float:
        return self.resolution_mm ** 2

    def type_sets(self) -> list:
        """Distinct non-empty type sets, largest first, with area, cells and connected regions."""
        values, counts = np.unique(self.mask[self.mask > 0], return_counts=True)
        out = []
        for value, count in zip(values.tolist(), counts.tolist()):
            names = mask_names(value)
            zone, basis = THESIS_ZONES.get(tuple(names), (None, None))
            out.append({"types": names, "area_mm2": round(count * self.cell_area_mm2, 3),
                        "cells": count, "regions": count_regions(self.mask == value, SPECK_CELLS),
                        "thesis_zone": zone, "thesis_zone_basis": basis})
        return sorted(out, key=lambda s: -s["area_mm2"])

    def type_summary(self) -> dict:
        """Per type: its area and in how many connected parts it lies (thesis Fig. 2.8b)."""
        out = {}
        for t, name in enumerate(TYPE_NAMES):
            has = (self.mask >> t & 1).astype(bool)
            out[name] = {"area_mm2": round(float(has.sum()) * self.cell_area_mm2, 3),
                         "regions": count_regions(has, SPECK_CELLS)}
        return out


def grid_axes(resolution_mm: float, reach_mm: float):
    res = float(resolution_mm)
    if not math.isfinite(res) or res < MIN_RESOLUTION_MM:
        raise InputError(f"resolution must be a number >= {MIN_RESOLUTION_MM} mm, got {resolution_mm}")
    half = math.ceil(reach_mm / res)
    if (2 * half + 1) ** 2 > MAX_CELLS:
        raise InputError(f"resolution {res} mm gives too many cells; use {2 * reach_mm / math.sqrt(MAX_CELLS):.2f} mm or more")
    axis = np.arange(-half, half + 1) * res
    return axis, axis.copy()


def zone_map(resolution_mm: float = 2.0, obstacles=(), k_samples: int = 360, arm: ArmModel = None,
             progress=None, method: str = "exact") -> ZoneMap:
    """Classify a square grid of cell centres covering the reach circle.

    method "exact": closed-form boundaries (and collision events with obstacles); "sampled":
    the thesis's K link-3 orientations per point (only differs with obstacles).
    progress: optional callable(iterable) -> iterable (a tqdm) over the chunks of work.
    """
    if method not in ("exact", "sampled"):
        raise InputError(f"unknown zones method {method!r} (exact or sampled)")
    arm = arm_or_default(arm)
    squares = as_squares(obstacles)
    xs, ys = grid_axes(resolution_mm, arm.reach_mm)
    gx, gy = np.meshgrid(xs, ys)
    pts = np.stack([gx.ravel(), gy.ravel()], axis=-1)
    inside = np.flatnonzero(np.hypot(pts[:, 0], pts[:, 1]) <= arm.reach_mm + 1e-9)
    mask = np.zeros(pts.shape[0], dtype=np.int16)
    blocked = squares.shape[0] > 0
    sampled = blocked and method == "sampled"
    chunk = 1000 if blocked else 20000
    chunks = [inside[i:i + chunk] for i in range(0, inside.size, chunk)]
    for idx in (progress(chunks) if progress else chunks):
        if sampled:
            mask[idx] = _sampled_mask(pts[idx], squares, int(k_samples), arm)
        elif blocked:
            mask[idx] = _event_mask(pts[idx], squares, arm)
        else:
            mask[idx] = psi_intervals(pts[idx], arm).type_mask(include_points=False)
    name = "sampled" if sampled else ("collision-events" if blocked else "closed-form")
    return ZoneMap(x_mm=xs, y_mm=ys, mask=mask.reshape(gx.shape), resolution_mm=float(resolution_mm),
                   obstacles=squares, method=name, k_samples=int(k_samples) if sampled else 0, arm=arm)


def _event_mask(pts, squares, arm) -> np.ndarray:
    """Types with a collision-free arc: every limit and collision boundary in closed form (or
    by bisection for link 2, see obstacle_events), then one test at each arc's midpoint."""
    bounds = sorted_bounds(np.concatenate([boundary_psi(pts, arm), collision_psi_events(pts, squares, arm)], axis=1))
    mids = 0.5 * (bounds[:, :-1] + bounds[:, 1:])
    ok_arc = np.isfinite(mids) & (np.diff(bounds, axis=1) > 0)
    q, possible = ik_at(pts[:, None, :], np.nan_to_num(mids), arm)
    valid = possible & ok_arc[..., None] & within_limits(q, arm)
    which = np.nonzero(valid)
    qv = q[which]
    free = ~points_collide(joint_points(qv, arm), squares)
    hits = np.zeros((pts.shape[0], 4), dtype=bool)
    hits[which[0][free], classify(qv[free])] = True
    return (hits * (1 << np.arange(4))).sum(axis=1).astype(np.int16)


def _sampled_mask(pts, squares, k_samples, arm) -> np.ndarray:
    """Types with a collision-free configuration among K psi samples plus the midpoint of every
    closed-form feasible arc (so no arc, however short, goes untested)."""
    sets = psi_intervals(pts, arm)
    mids = 0.5 * (sets.bounds[:, :-1] + sets.bounds[:, 1:])
    mids = np.where(np.any(sets.arc_type >= 0, axis=-1), mids, np.nan)
    psi = np.concatenate([np.broadcast_to(sample_psi(k_samples), (pts.shape[0], k_samples)), mids], axis=1)
    q, possible = ik_at(pts[:, None, :], np.nan_to_num(psi), arm)
    valid = possible & np.isfinite(psi)[..., None] & within_limits(q, arm)
    which = np.nonzero(valid)
    qv = q[which]
    free = ~points_collide(joint_points(qv, arm), squares)
    hits = np.zeros((pts.shape[0], 4), dtype=bool)
    hits[which[0][free], classify(qv[free])] = True
    return (hits * (1 << np.arange(4))).sum(axis=1).astype(np.int16)

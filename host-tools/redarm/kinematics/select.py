"""Choosing one IK solution: the nearest (least sum |dtheta|) to a configuration, vectorised.

Candidates are K sampled link-3 orientations plus every closed-form boundary of the feasible
sets (the optimum often sits on a joint limit); the best is then refined by a golden-section
search on psi around it, keeping only feasible points of an allowed type.
"""
from dataclasses import dataclass

import numpy as np

from ..arm import ArmModel
from ..errors import InputError
from .core import arm_or_default, as_joints, check_xy, classify, type_mask, within_limits
from .ik import ik_at, sample_psi, wrist_target
from .intervals import psi_intervals

GOLDEN = (np.sqrt(5.0) - 1.0) / 2.0


@dataclass
class Nearest:
    """q (..., 4) NaN where nothing qualifies; found (...); types (...) -1 where not found;
    cost_rad (...) the sum of |dtheta| over the four joints (inf where not found)."""

    q: np.ndarray
    found: np.ndarray
    types: np.ndarray
    cost_rad: np.ndarray


def _evaluate(wrist, psi, elbow, ref, phi, allowed, arm):
    """Cost (N, C) of elbow (N, C) at psi (N, C) and its joints (N, C, 4); inf when not allowed.

    elbow None: both elbows, cost (N, C, 2) and joints (N, C, 2, 4).
    """
    q, ok = ik_at(wrist[:, None, :], psi, arm, None if phi is None else phi[:, None])
    r = ref[:, None, None, :]
    if elbow is not None:
        q = np.take_along_axis(q, elbow[..., None, None], axis=-2)[..., 0, :]
        ok = np.take_along_axis(ok, elbow[..., None], axis=-1)[..., 0]
        r = ref[:, None, :]
    if phi is None:  # theta4 is free: leave it where it is
        q[..., 3] = np.clip(r[..., 3], arm.min_rad[3], arm.max_rad[3])
    ok &= within_limits(q, arm) & (((allowed >> classify(q)) & 1) == 1)
    cost = np.where(ok, np.abs(q - r).sum(axis=-1), np.inf)
    return cost, q


def nearest(xy, q_ref, types=None, phi_rad=None, arm: ArmModel = None, k_samples: int = 120,
            refine_steps: int = 32) -> Nearest:
    """The solution nearest to q_ref for each target xy (..., 2).

    types: None (any), a name or names ("RR", ["RL", "LL"]); phi_rad: required tool
    orientation (theta4 = phi - psi within its limit), else theta4 stays at q_ref's.
    """
    arm = arm_or_default(arm)
    xy = check_xy(xy)
    shape = xy.shape[:-1]
    ref = np.broadcast_to(as_joints(q_ref), shape + (4,)).reshape(-1, 4)
    if not np.all(np.isfinite(ref)):
        raise InputError("the reference configuration must be finite")
    allowed = type_mask(types)
    phi = None
    if phi_rad is not None:
        phi = np.broadcast_to(np.asarray(phi_rad, dtype=float), shape).reshape(-1)
        if not np.all(np.isfinite(phi)):
            raise InputError("phi must be a finite number")
    flat_xy = xy.reshape(-1, 2)
    n = flat_xy.shape[0]
    wrist = wrist_target(flat_xy, arm, phi)

    bounds = psi_intervals(wrist, arm).bounds
    psi = np.concatenate([np.broadcast_to(sample_psi(k_samples), (n, int(k_samples))),
                          np.nan_to_num(bounds, nan=0.0)], axis=1)
    cost, _ = _evaluate(wrist, psi, None, ref, phi, allowed, arm)  # (N, C, 2)
    best = np.argmin(cost.reshape(n, -1), axis=1)
    rows = np.arange(n)
    best_psi = psi[rows, best // 2]
    best_elbow = best % 2
    best_cost = cost.reshape(n, -1)[rows, best]

    # Golden section in [psi - h, psi + h] for each target at once; infeasible points cost inf,
    # and only strict improvements on the best feasible point are kept.
    h = 2 * np.pi / (int(k_samples) - 1)
    lo, hi = best_psi - h, best_psi + h
    el = best_elbow[:, None]
    for _ in range(int(refine_steps)):
        a = hi - GOLDEN * (hi - lo)
        b = lo + GOLDEN * (hi - lo)
        c, _ = _evaluate(wrist, np.stack([a, b], axis=1), np.repeat(el, 2, axis=1), ref, phi, allowed, arm)
        left = c[:, 0] <= c[:, 1]
        hi = np.where(left, b, hi)
        lo = np.where(left, lo, a)
        for col, p in ((0, a), (1, b)):
            better = c[:, col] < best_cost
            best_cost = np.where(better, c[:, col], best_cost)
            best_psi = np.where(better, p, best_psi)
    final_cost, final_q = _evaluate(wrist, best_psi[:, None], el, ref, phi, allowed, arm)
    found = np.isfinite(final_cost[:, 0])
    q = np.where(found[:, None], final_q[:, 0], np.nan)
    t = np.where(found, classify(q), -1).astype(np.int8)
    return Nearest(q=q.reshape(shape + (4,)), found=found.reshape(shape), types=t.reshape(shape),
                   cost_rad=final_cost[:, 0].reshape(shape))

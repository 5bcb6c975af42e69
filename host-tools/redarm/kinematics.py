"""Vectorised kinematics of the planar 4R arm (thesis ch. 2): FK, sampled geometric IK, types.

Every function takes arrays of any leading shape; angles in radians, lengths in mm. The
C++ twin is firmware/mega-kernel/src/kinematics/; both are checked against
test/vectors/kinematics.json.
"""
from dataclasses import dataclass

import numpy as np

from .arm import ArmModel, default_arm
from .errors import InputError

TYPE_NAMES = ("RR", "RL", "LR", "LL")
TYPE_INDEX = {name: i for i, name in enumerate(TYPE_NAMES)}


def _arm(arm):
    return default_arm() if arm is None else arm


def _joints(q) -> np.ndarray:
    q = np.asarray(q, dtype=float)
    if q.shape[-1] == 3:  # theta4 = 0
        q = np.concatenate([q, np.zeros(q.shape[:-1] + (1,))], axis=-1)
    if q.shape[-1] != 4:
        raise InputError(f"joint arrays need 3 or 4 angles in the last axis, got {q.shape}")
    return q


def classify(q) -> np.ndarray:
    """Solution type index (0 RR, 1 RL, 2 LR, 3 LL) by the signs of theta2, theta3; 0 counts as R."""
    q = np.asarray(q, dtype=float)
    return (q[..., 1] < 0).astype(np.int8) * 2 + (q[..., 2] < 0).astype(np.int8)


def within_limits(q, arm: ArmModel = None) -> np.ndarray:
    arm = _arm(arm)
    q = _joints(q)
    return np.all((q >= arm.min_rad - 1e-12) & (q <= arm.max_rad + 1e-12), axis=-1)


def fk(q, arm: ArmModel = None) -> np.ndarray:
    """Tool pose (x_mm, y_mm, z_mm, phi_rad) for joints q (..., 3|4), by thesis eq. 2.3-2.4."""
    arm = _arm(arm)
    q = _joints(q)
    a = np.cumsum(q, axis=-1)
    out = np.empty(q.shape[:-1] + (4,))
    out[..., 0] = np.cos(a) @ arm.link_mm
    out[..., 1] = np.sin(a) @ arm.link_mm
    out[..., 2] = arm.base_height_mm
    out[..., 3] = a[..., 3]
    return out


def joint_points(q, arm: ArmModel = None) -> np.ndarray:
    """(..., 5, 2): base, joints 2..4 and tool in the plane, for drawing and collision checks."""
    arm = _arm(arm)
    q = _joints(q)
    a = np.cumsum(q, axis=-1)
    steps = np.stack([np.cos(a) * arm.link_mm, np.sin(a) * arm.link_mm], axis=-1)
    pts = np.zeros(q.shape[:-1] + (5, 2))
    pts[..., 1:, :] = np.cumsum(steps, axis=-2)
    return pts


@dataclass
class SampledIK:
    """All sampled IK solutions for a batch of targets.

    q: (..., K, 2, 4) joints (theta4 = 0, or set for a required phi); axis -2 is the elbow
    (0: theta2 >= 0 branch, 1: theta2 < 0 branch); valid: (..., K, 2) within limits and
    geometrically possible; types: (..., K, 2); psi_rad: (K,) link-3 orientations.
    """

    q: np.ndarray
    valid: np.ndarray
    types: np.ndarray
    psi_rad: np.ndarray

    def count(self) -> np.ndarray:
        return self.valid.sum(axis=(-1, -2))


def _check_xy(xy) -> np.ndarray:
    xy = np.asarray(xy, dtype=float)
    if xy.shape[-1] != 2:
        raise InputError(f"targets need (x, y) in the last axis, got shape {xy.shape}")
    if not np.all(np.isfinite(xy)):
        raise InputError("targets must be finite numbers")
    return xy


def wrap_angle(a):
    """Wrap to (-pi, pi]."""
    return np.pi - np.mod(np.pi - np.asarray(a, dtype=float), 2 * np.pi)


def ik_sampled(xy, k_samples: int = 360, arm: ArmModel = None, phi_rad=None) -> SampledIK:
    """The thesis's geometric IK: the wrist on a circle of radius l3 around the target.

    psi = linspace(-pi, pi, K); for each, the two-link l1/l2 problem with both elbows.
    With phi_rad, theta4 = phi - psi and its limit is enforced too.
    """
    arm = _arm(arm)
    if int(k_samples) < 2:
        raise InputError("k_samples must be at least 2")
    xy = _check_xy(xy)
    l1, l2, l3, l4 = arm.link_mm
    psi = np.linspace(-np.pi, np.pi, int(k_samples))
    wrist = xy
    if phi_rad is not None and l4 > 0:
        phi = np.asarray(phi_rad, dtype=float)
        wrist = xy - l4 * np.stack([np.cos(phi), np.sin(phi)], axis=-1)
    px = wrist[..., None, 0] - l3 * np.cos(psi)  # (..., K): end of link 2
    py = wrist[..., None, 1] - l3 * np.sin(psi)
    c2 = (px * px + py * py - l1 * l1 - l2 * l2) / (2 * l1 * l2)
    possible = np.abs(c2) <= 1.0
    t2_abs = np.arccos(np.clip(c2, -1.0, 1.0))
    t2 = np.stack([t2_abs, -t2_abs], axis=-1)  # (..., K, 2)
    base = np.arctan2(py, px)[..., None]
    t1 = base - np.arctan2(l2 * np.sin(t2), l1 + l2 * np.cos(t2))
    t1 = wrap_angle(t1)
    t3 = wrap_angle(psi[:, None] - t1 - t2)
    if phi_rad is None:
        t4 = np.zeros_like(t1)
    else:
        t4 = wrap_angle(np.asarray(phi_rad, dtype=float)[..., None, None] - psi[:, None])
        t4 = np.broadcast_to(t4, t1.shape)
    q = np.stack([t1, t2, t3, t4], axis=-1)
    valid = possible[..., None] & within_limits(q, arm)
    return SampledIK(q=q, valid=valid, types=classify(q), psi_rad=psi)

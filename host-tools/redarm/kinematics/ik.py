"""The thesis's geometric IK: joint 3's end on the circle of radius l3 around the wrist target.

For a link-3 orientation psi the wrist target fixes the end of link 2; the two-link l1/l2
problem then has two elbows. Elbow 0 is the theta2 >= 0 branch (types RR, RL), elbow 1 the
theta2 <= 0 branch (LR, LL); they meet where theta2 = 0.
"""
from dataclasses import dataclass

import numpy as np

from ..arm import ArmModel
from ..errors import InputError
from .core import arm_or_default, check_xy, classify, cos_sin, within_limits, wrap_angle

# |cos theta2| may exceed 1 by rounding on the reach circles: that much counts as reachable.
REACH_SLACK = 1e-12


def wrist_target(xy, arm: ArmModel, phi_rad=None) -> np.ndarray:
    """Where link 3 must end for the tool to stand at xy (they differ only when l4 > 0)."""
    l4 = arm.link_mm[3]
    if phi_rad is None or l4 == 0.0:
        return xy
    phi = np.asarray(phi_rad, dtype=float)
    return xy - l4 * np.stack([np.cos(phi), np.sin(phi)], axis=-1)


def ik_at(wrist_xy, psi_rad, arm: ArmModel = None, phi_rad=None, reach_slack=REACH_SLACK):
    """Both elbows for link-3 orientations psi: q (..., 2, 4) and possible (..., 2).

    wrist_xy (..., 2) and psi_rad (...) broadcast. `possible` is geometric reach only; the
    limits are the caller's (within_limits). theta4 = wrap(phi - psi), or 0 without phi.
    """
    arm = arm_or_default(arm)
    l1, l2, l3, _ = arm.link_mm
    psi = np.asarray(psi_rad, dtype=float)
    cos_psi, sin_psi = cos_sin(psi)
    px = wrist_xy[..., 0] - l3 * cos_psi  # end of link 2
    py = wrist_xy[..., 1] - l3 * sin_psi
    c2 = (px * px + py * py - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)
    possible = np.abs(c2) <= 1.0 + reach_slack
    c2 = np.clip(c2, -1.0, 1.0)
    t2_abs = np.arccos(c2)
    s2 = np.sqrt((1.0 - c2) * (1.0 + c2))  # sin(t2_abs) >= 0, without a libm sin
    base = np.arctan2(py, px)
    off = np.arctan2(l2 * s2, l1 + l2 * c2)
    t1 = np.stack([wrap_angle(base - off), wrap_angle(base + off)], axis=-1)
    t2 = np.stack([t2_abs, -t2_abs], axis=-1)
    t3 = wrap_angle(psi[..., None] - t1 - t2)
    if phi_rad is None:
        t4 = np.zeros_like(t1)
    else:
        t4 = np.broadcast_to(wrap_angle(np.asarray(phi_rad, dtype=float) - psi)[..., None], t1.shape)
    q = np.stack([t1, t2, t3, t4], axis=-1)
    return q, np.stack([possible, possible], axis=-1)


@dataclass
class SampledIK:
    """All sampled IK solutions for a batch of targets.

    q: (..., K, 2, 4) joints (theta4 = 0, or set for a required phi); axis -2 is the elbow
    (0: theta2 >= 0 branch, 1: theta2 <= 0 branch); valid: (..., K, 2) within limits and
    geometrically possible; types: (..., K, 2); psi_rad: (K,) link-3 orientations.
    """

    q: np.ndarray
    valid: np.ndarray
    types: np.ndarray
    psi_rad: np.ndarray

    def count(self) -> np.ndarray:
        return self.valid.sum(axis=(-1, -2))

    def type_counts(self) -> np.ndarray:
        """(..., 4) number of valid samples of each type RR, RL, LR, LL."""
        onehot = (self.types[..., None] == np.arange(4)) & self.valid[..., None]
        return onehot.sum(axis=(-2, -3))


MAX_SAMPLES = 1_000_000
IK_BLOCK = 65536  # (target, psi) pairs per block: bounded temporaries for big batches


def sample_psi(k_samples: int) -> np.ndarray:
    """psi_k = linspace(-pi, pi, K), both ends included (the thesis's sampling)."""
    try:
        k = int(k_samples)
    except (TypeError, ValueError, OverflowError):
        raise InputError(f"k_samples must be an integer, got {k_samples!r}") from None
    if k != k_samples or not 2 <= k <= MAX_SAMPLES:
        raise InputError(f"k_samples must be an integer from 2 to {MAX_SAMPLES}, got {k_samples!r}")
    return np.linspace(-np.pi, np.pi, k)


def ik_sampled(xy, k_samples: int = 360, arm: ArmModel = None, phi_rad=None) -> SampledIK:
    """The thesis's sampled IK: psi = linspace(-pi, pi, K), both elbows, limits kept.

    With phi_rad (broadcast over the targets), theta4 = phi - psi and its limit counts too.
    """
    arm = arm_or_default(arm)
    psi = sample_psi(k_samples)
    xy = check_xy(xy)
    if phi_rad is not None:
        phi_rad = np.asarray(phi_rad, dtype=float)
        if not np.all(np.isfinite(phi_rad)):
            raise InputError("phi must be a finite number")
    wrist = wrist_target(xy, arm, phi_rad)
    shape = wrist.shape[:-1]
    flat = wrist.reshape(-1, 2)
    phi = None if phi_rad is None else np.broadcast_to(phi_rad, shape).reshape(-1)
    k = psi.shape[0]
    q = np.empty((flat.shape[0], k, 2, 4))
    valid = np.empty((flat.shape[0], k, 2), dtype=bool)
    step = max(1, IK_BLOCK // k)  # targets per block
    for i in range(0, flat.shape[0], step):
        block_phi = None if phi is None else phi[i:i + step, None]
        qb, possible = ik_at(flat[i:i + step, None, :], psi, arm, block_phi)
        q[i:i + step] = qb
        valid[i:i + step] = possible & within_limits(qb, arm)
    q = q.reshape(shape + (k, 2, 4))
    return SampledIK(q=q, valid=valid.reshape(shape + (k, 2)), types=classify(q), psi_rad=psi)

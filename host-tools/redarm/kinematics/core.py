"""FK, joint points, solution types and limits of the planar 4R arm (thesis eq. 2.2-2.4), vectorised.

Every function takes arrays of any leading shape; angles in radians, lengths in mm.
"""
import numpy as np

from ..arm import ArmModel, default_arm
from ..errors import InputError

TYPE_NAMES = ("RR", "RL", "LR", "LL")
TYPE_INDEX = {name: i for i, name in enumerate(TYPE_NAMES)}
# An angle computed at a limit may land an ulp outside it; this much slack counts as inside.
LIMIT_SLACK_RAD = 1e-12


def arm_or_default(arm) -> ArmModel:
    return default_arm() if arm is None else arm


def as_joints(q) -> np.ndarray:
    """q as a float array (..., 4); (..., 3) gets theta4 = 0."""
    q = np.asarray(q, dtype=float)
    if q.ndim == 0:
        raise InputError("joint arrays need 3 or 4 angles, got a scalar")
    if q.shape[-1] == 3:
        q = np.concatenate([q, np.zeros(q.shape[:-1] + (1,))], axis=-1)
    if q.shape[-1] != 4:
        raise InputError(f"joint arrays need 3 or 4 angles in the last axis, got {q.shape}")
    return q


TWO_PI = 2.0 * np.pi


def wrap_angle(a):
    """Wrap to (-pi, pi]. By rint rather than np.mod, which is several times slower."""
    a = np.asarray(a, dtype=float)
    w = a - TWO_PI * np.rint(a * (1.0 / TWO_PI))
    return np.where(w <= -np.pi, w + TWO_PI, w)


def classify(q) -> np.ndarray:
    """Type index (0 RR, 1 RL, 2 LR, 3 LL) by the signs of theta2, theta3; exactly 0 counts as R."""
    q = np.asarray(q, dtype=float)
    return (q[..., 1] < 0).astype(np.int8) * 2 + (q[..., 2] < 0).astype(np.int8)


def type_mask(name_or_names) -> int:
    """Bit mask (1 << type) of one type name or an iterable of names; None means all types."""
    if name_or_names is None:
        return 0b1111
    names = [name_or_names] if isinstance(name_or_names, str) else list(name_or_names)
    mask = 0
    for name in names:
        key = str(name).upper()
        if key not in TYPE_INDEX:
            raise InputError(f"unknown solution type {name!r} (use RR, RL, LR or LL)")
        mask |= 1 << TYPE_INDEX[key]
    return mask


def within_limits(q, arm: ArmModel = None) -> np.ndarray:
    arm = arm_or_default(arm)
    q = as_joints(q)
    return np.all((q >= arm.min_rad - LIMIT_SLACK_RAD) & (q <= arm.max_rad + LIMIT_SLACK_RAD), axis=-1)


FK_CHUNK = 8192  # configurations per block: the block's temporaries stay in the CPU cache


def fk(q, arm: ArmModel = None) -> np.ndarray:
    """Tool pose (x_mm, y_mm, z_mm, phi_rad) for joints q (..., 3|4), by thesis eq. 2.3-2.4.

    Evaluated through the half-angle tangent t = tan(a/2): cos a = 2/(1+t^2) - 1 and
    sin a = 2t/(1+t^2). numpy's float64 tan is SIMD-vectorised where sin and cos are scalar
    libm calls; with cache-sized blocks this makes 10^5 poses several times faster than the
    plain numpy form, at the same double accuracy.
    """
    arm = arm_or_default(arm)
    q = as_joints(q)
    lead = q.shape[:-1]
    flat = q.reshape(-1, 4)
    n = flat.shape[0]
    n_links = 4 if arm.link_mm[3] != 0.0 else 3
    links = np.ascontiguousarray(arm.link_mm[:n_links])
    out = np.empty((4, n))
    for start in range(0, n, FK_CHUNK):
        _fk_block(flat[start:start + FK_CHUNK], out[:, start:start + FK_CHUNK], links)
    out[2] = arm.base_height_mm
    return out.T.reshape(lead + (4,))


def _fk_block(flat, out, links):
    n_links = links.shape[0]
    half = np.empty((n_links, flat.shape[0]))  # cumulative half angles, one contiguous block
    np.multiply(flat[:, 0], 0.5, out=half[0])
    for i in range(1, n_links):
        np.multiply(flat[:, i], 0.5, out=half[i])
        half[i] += half[i - 1]
    if n_links == 4:
        np.multiply(half[3], 2.0, out=out[3])
    else:
        np.multiply(flat[:, 3], 0.5, out=out[3])
        out[3] += half[2]
        out[3] *= 2.0
    t = np.tan(half, out=half)
    w = np.multiply(t, t)
    w += 1.0
    np.divide(2.0, w, out=w)  # 1 + cos a
    np.dot(links, w, out=out[0])
    out[0] -= links.sum()
    t *= w  # sin a
    np.dot(links, t, out=out[1])


def cos_sin(a):
    """(cos a, sin a) through t = tan(a/2), SIMD-fast in numpy where cos and sin are not."""
    a = np.asarray(a, dtype=float)
    if a.ndim == 0:
        return np.cos(a), np.sin(a)
    t = np.tan(np.multiply(a, 0.5))
    w = np.multiply(t, t)
    w += 1.0
    np.divide(2.0, w, out=w)  # 1 + cos a
    t *= w
    w -= 1.0
    return w, t


def joint_points(q, arm: ArmModel = None) -> np.ndarray:
    """(..., 5, 2): base, joints 2..4 and tool in the plane, for drawing and collision checks."""
    arm = arm_or_default(arm)
    q = as_joints(q)
    lead = q.shape[:-1]
    a = q.reshape(-1, 4).T.copy()  # (4, N): each row contiguous for the SIMD passes
    for i in range(1, 4):
        a[i] += a[i - 1]
    c, s = cos_sin(a)
    c *= arm.link_mm[:, None]
    s *= arm.link_mm[:, None]
    pts = np.zeros((5, 2, a.shape[1]))
    for i in range(4):
        np.add(pts[i, 0], c[i], out=pts[i + 1, 0])
        np.add(pts[i, 1], s[i], out=pts[i + 1, 1])
    return pts.transpose(2, 0, 1).reshape(lead + (5, 2))


def check_xy(xy) -> np.ndarray:
    """Targets as a float array (..., 2), finite, or an InputError."""
    xy = np.asarray(xy, dtype=float)
    if xy.ndim == 0 or xy.shape[-1] != 2:
        raise InputError(f"targets need (x, y) in the last axis, got shape {xy.shape}")
    if not np.all(np.isfinite(xy)):
        raise InputError("targets must be finite numbers (got NaN or infinity)")
    return xy

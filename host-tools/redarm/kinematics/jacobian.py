"""Jacobian of (x, y, phi) and Yoshikawa's manipulability of the planar 4R arm, vectorised."""
import numpy as np

from ..arm import ArmModel
from .core import arm_or_default, as_joints


def jacobian(q, arm: ArmModel = None) -> np.ndarray:
    """(..., 3, 4): d(x_mm, y_mm, phi_rad) / d(theta1..theta4)."""
    arm = arm_or_default(arm)
    q = as_joints(q)
    a = np.cumsum(q, axis=-1)
    lx = arm.link_mm * np.cos(a)
    ly = arm.link_mm * np.sin(a)
    # Joint j moves every link from j on: suffix sums of the link vectors.
    sx = np.flip(np.cumsum(np.flip(lx, -1), -1), -1)
    sy = np.flip(np.cumsum(np.flip(ly, -1), -1), -1)
    j = np.empty(q.shape[:-1] + (3, 4))
    j[..., 0, :] = -sy
    j[..., 1, :] = sx
    j[..., 2, :] = 1.0
    return j


def manipulability(q, arm: ArmModel = None, full: bool = False) -> np.ndarray:
    """Yoshikawa's w = sqrt(det(J J^T)) of the 3 x 3 block theta1..theta3 (theta4 only turns
    the tool), which is l1 l2 |sin theta2| for this arm; full=True uses the whole 3 x 4 J."""
    j = jacobian(q, arm)
    if not full:
        return np.abs(np.linalg.det(j[..., :3]))
    return np.sqrt(np.clip(np.linalg.det(j @ np.swapaxes(j, -1, -2)), 0.0, None))

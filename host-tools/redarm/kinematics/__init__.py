"""Vectorised kinematics of the planar 4R arm (thesis ch. 2): FK, IK, types, intervals, Jacobian.

Every function takes arrays of any leading shape; angles in radians, lengths in mm. The C++
twin is firmware/mega-kernel/src/kinematics/; both are checked against
test/vectors/kinematics.json (tools/gen_vectors.py).
"""
from .core import (TYPE_INDEX, TYPE_NAMES, as_joints, check_xy, classify, fk, joint_points,
                   type_mask, within_limits, wrap_angle)
from .ik import SampledIK, ik_at, ik_sampled, sample_psi, wrist_target
from .intervals import PsiSets, boundary_psi, psi_intervals
from .jacobian import jacobian, manipulability
from .select import Nearest, nearest

__all__ = [
    "TYPE_NAMES", "TYPE_INDEX", "classify", "type_mask", "within_limits", "fk", "joint_points",
    "wrap_angle", "as_joints", "check_xy", "SampledIK", "ik_at", "ik_sampled", "sample_psi",
    "wrist_target", "PsiSets", "boundary_psi", "psi_intervals", "jacobian", "manipulability",
    "Nearest", "nearest",
]

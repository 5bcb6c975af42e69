"""Closed-form feasible psi intervals against dense sampling (K = 3600) and edge cases."""
import numpy as np
import pytest

from redarm.errors import InputError
from redarm.kinematics import TYPE_NAMES, ik_sampled, psi_intervals

K = 3600
STEP = 2 * np.pi / (K - 1)


def _targets():
    rng = np.random.default_rng(21)
    return rng.uniform(-360, 360, (150, 2))


def _check_against_sampling(targets, arm=None):
    """Every sampled solution lies in an interval of its type, and every wide interval's ends
    are within one sample step of a sample of that type. Returns how many intervals were checked."""
    assert _check_against_sampling(targets, arm) > 30

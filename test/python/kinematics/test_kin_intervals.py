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
    sets = psi_intervals(targets, arm)
    sol = ik_sampled(targets, K, arm)
    psi = np.broadcast_to(sol.psi_rad[:, None], sol.valid.shape[1:])
    checked = 0
    for i in range(len(targets)):
        iv = sets.intervals(i)
        for t, name in enumerate(TYPE_NAMES):
            got = psi[sol.valid[i] & (sol.types[i] == t)]
            spans = np.reshape(iv[name], (-1, 2))
            inside = np.any((got[:, None] >= spans[:, 0] - 1e-9) & (got[:, None] <= spans[:, 1] + 1e-9), axis=1)
            assert inside.all(), (targets[i], name)
            for lo, hi in spans:
                if hi - lo > 2 * STEP:
                    ins = got[(got >= lo - 1e-9) & (got <= hi + 1e-9)]
                    assert ins.min() - lo <= STEP + 1e-9 and hi - ins.max() <= STEP + 1e-9
                    checked += 1
    return checked


def test_intervals_agree_with_dense_sampling_within_one_step():
    assert _check_against_sampling(_targets()) > 50


def test_type_mask_matches_sampling_where_intervals_are_wide():
    targets = _targets()
    sets = psi_intervals(targets)
    wide = sets.measure_rad() > 2 * STEP
    sampled = ik_sampled(targets, K).type_counts() > 0
    assert np.array_equal(wide & sampled, wide)


def test_reach_boundary_gives_one_isolated_configuration():
    iv = psi_intervals([350.0, 0.0]).intervals(0)
    assert iv["RR"] == [(0.0, 0.0)]
    assert all(not iv[n] for n in ("RL", "LR", "LL"))


@pytest.mark.parametrize("xy", [[500.0, 0.0], [0.0, 0.0], [-300.0, -100.0], [350.0001, 0.0]])
def test_unreachable_targets_have_no_intervals(xy):
    sets = psi_intervals(xy)
    assert sets.type_mask() == 0
    assert all(not v for v in sets.intervals(0).values())


def test_hand_worked_interval_end_at_a_joint_limit():
    # (250, 0): the RR interval starts where theta3 = 0 (wrist 100 mm back along psi) and is
    # symmetric to LL; at psi = 36.87 deg the wrist is at (170, -60): |W| = 180.28 mm.
    iv = psi_intervals([250.0, 0.0]).intervals(0)
    (lo, hi), = iv["RR"]
    (llo, lhi), = iv["LL"]
    assert np.isclose(lo, -lhi) and np.isclose(hi, -llo)
    assert np.isclose(np.degrees(lo), 36.8698976, atol=1e-6)  # atan(3/4)


def test_bad_input():
    with pytest.raises(InputError):
        psi_intervals([np.nan, 1.0])
    with pytest.raises(InputError):
        psi_intervals([1.0])


def test_every_interval_end_is_an_active_constraint_to_1e_9():
    """Closed form means the ends are exact: at each end a joint sits on a limit or at 0."""
    from redarm.kinematics import ik_at

    targets = _targets()
    sets = psi_intervals(targets)
    checked = 0
    for i in range(len(targets)):
        for t, elbow, lo, hi in sets.arcs(i):
            for end in (lo, hi):
                if abs(abs(end) - np.pi) < 1e-12:
                    continue  # the cut at +-pi, not a boundary
                q, _ = ik_at(targets[i], np.array(end), reach_slack=1e-9)
                th = q[elbow, :3]
                gap = min(np.min(np.abs(th - np.pi / 2)), np.min(np.abs(th + np.pi / 2)), np.min(np.abs(th)))
                # theta2 = 0 is the reach circle |W| = l1 + l2, where theta2 itself is only
                # sqrt-conditioned: measure that boundary in mm
                wrist = targets[i] - 100.0 * np.array([np.cos(end), np.sin(end)])
                gap = min(gap, abs(np.hypot(*wrist) - 250.0), abs(np.hypot(*wrist) - 50.0))
                assert gap < 1e-9, (targets[i], TYPE_NAMES[t], end, np.degrees(th))
                checked += 1
    assert checked > 100


def test_intervals_for_another_arm_with_asymmetric_limits():
    """Nothing is tied to the thesis arm: other links and one-sided limits agree with sampling."""
    from redarm.arm import ArmModel

    arm = ArmModel(link_mm=np.array([120.0, 140.0, 60.0, 0.0]), base_height_mm=100.0,
                   min_rad=np.radians([-120, -30, -150, -90]), max_rad=np.radians([60, 135, 20, 90]),
                   max_speed_rad_s=np.ones(4))
    rng = np.random.default_rng(8)
    targets = rng.uniform(-330, 330, (120, 2))
    assert _check_against_sampling(targets, arm) > 30

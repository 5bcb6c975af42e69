"""Hand-worked FK and IK cases for the numpy kinematics."""
import numpy as np

from redarm.kinematics import classify, fk, ik_sampled


def test_fk_straight_arm_reaches_sum_of_links():
    x, y, z, phi = fk([0.0, 0.0, 0.0, 0.0])
    assert (x, y, z, phi) == (350.0, 0.0, 150.0, 0.0)


def test_fk_right_angle_at_joint2():
    x, y, _, phi = fk(np.radians([0, 90, 0, 0]))
    assert np.isclose(x, 150.0) and np.isclose(y, 200.0) and np.isclose(phi, np.pi / 2)


def test_ik_sampled_round_trip_and_types():
    target = np.array([200.0, 100.0])
    sol = ik_sampled(target, 360)
    q = sol.q[sol.valid]
    assert len(q) > 0
    assert np.max(np.abs(fk(q)[:, :2] - target)) < 1e-9
    assert np.array_equal(classify(q), sol.types[sol.valid])

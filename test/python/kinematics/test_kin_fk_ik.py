"""Hand-worked FK, IK, selection and Jacobian cases for the numpy kinematics."""
import numpy as np
import pytest

from redarm.errors import InputError
from redarm.kinematics import (classify, fk, ik_at, ik_sampled, jacobian, joint_points, manipulability,
                               nearest, within_limits)

D = np.radians


def test_fk_hand_cases():
    assert np.allclose(fk([0, 0, 0, 0]), [350, 0, 150, 0])
    # elbow up 90, wrist down 90: (150, 0) -> (150, 100) -> (250, 100), phi = 0
    assert np.allclose(fk(D([0, 90, -90, 0])), [250, 100, 150, 0])
    assert np.allclose(fk(D([90, 0, 0, 45])), [0, 350, 150, D(135)])
    assert np.allclose(joint_points(D([0, 90, -90, 0]))[:, :], [[0, 0], [150, 0], [150, 100], [250, 100], [250, 100]])


def test_fk_batch_shapes_and_accuracy():
    rng = np.random.default_rng(3)
    q = rng.uniform(-4, 4, (7, 5, 4))
    a = np.cumsum(q, axis=-1)
    want_x = 150 * np.cos(a[..., 0]) + 100 * np.cos(a[..., 1]) + 100 * np.cos(a[..., 2])
    got = fk(q)
    assert got.shape == (7, 5, 4)
    assert np.max(np.abs(got[..., 0] - want_x)) < 1e-12
    assert np.allclose(got[..., 3], a[..., 3])
    assert fk(q[..., :3]).shape == (7, 5, 4)


def test_type_convention_zero_counts_as_right():
    assert classify([0.1, 0.0, 0.0]) == 0  # RR
    assert classify([0.0, 0.2, -0.1]) == 1  # RL
    assert classify([0.0, -0.2, 0.0]) == 2  # LR
    assert classify([0.0, -0.2, -0.3]) == 3  # LL


def test_within_limits():
    assert within_limits(D([90, -90, 90, -90]))
    assert not within_limits(D([90.01, 0, 0, 0]))
    assert list(within_limits(D([[0, 0, 0, 0], [0, 0, 0, 91]]))) == [True, False]


def test_ik_at_hand_case():
    q, possible = ik_at(np.array([250.0, 100.0]), np.array(0.0))
    assert possible.all()
    assert np.allclose(np.degrees(q[0]), [0, 90, -90, 0])
    # the other elbow mirrors link 2 about the base-to-wrist line
    assert np.allclose(fk(q[1])[:2], [250, 100])
    assert q[1, 1] < 0


def test_sampled_round_trip_many_targets():
    rng = np.random.default_rng(4)
    targets = fk(rng.uniform(-np.pi / 2, np.pi / 2, (500, 4)))[:, :2]
    sol = ik_sampled(targets, 72)
    q = sol.q[sol.valid]
    assert len(q) > 0
    idx = np.nonzero(sol.valid)[0]
    assert np.max(np.abs(fk(q)[:, :2] - targets[idx])) < 1e-9
    assert within_limits(q).all()
    assert np.array_equal(classify(q), sol.types[sol.valid])


@pytest.mark.parametrize("bad", [[np.nan, 0.0], [0.0, np.inf], [1.0, 2.0, 3.0]])
def test_bad_targets_raise_input_error(bad):
    with pytest.raises(InputError):
        ik_sampled(bad, 36)


def test_unreachable_gives_empty_not_garbage():
    sol = ik_sampled([[500.0, 0.0], [0.0, 0.0]], 72)
    assert sol.count().tolist() == [0, 0]
    res = nearest([500.0, 0.0], [0, 0, 0, 0])
    assert not res.found and np.all(np.isnan(res.q)) and res.types == -1


def test_nearest_picks_the_hand_case_and_respects_type_and_phi():
    ref = D([0, 88, -88, 0])
    res = nearest([250.0, 100.0], ref)
    assert res.found
    assert np.allclose(fk(res.q)[:2], [250, 100], atol=1e-9)
    assert np.allclose(np.degrees(res.q), [0, 90, -90, 0], atol=1e-3)
    ll = nearest([250.0, 100.0], ref, types="LL")
    assert ll.found and ll.types == 3 and within_limits(ll.q)
    phi = D(30)
    with_phi = nearest([250.0, 100.0], ref, phi_rad=phi)
    assert with_phi.found and np.isclose(with_phi.q.sum(), phi) and within_limits(with_phi.q)
    # (100, -200) is reached only with psi in [-149.8, -115.5] deg: phi = 90 needs |theta4| > 90
    assert not nearest([100.0, -200.0], ref, phi_rad=D(90)).found
    with pytest.raises(InputError):
        nearest([250.0, 100.0], ref, types="XY")


def test_nearest_is_no_worse_than_dense_sampling():
    rng = np.random.default_rng(9)
    targets = fk(rng.uniform(-np.pi / 2, np.pi / 2, (40, 4)))[:, :2]
    ref = rng.uniform(-1, 1, (40, 4))
    res = nearest(targets, ref)
    dense = ik_sampled(targets, 3600)
    q = dense.q.copy()
    q[..., 3] = ref[:, None, None, 3]
    cost = np.where(dense.valid, np.abs(q - ref[:, None, None, :]).sum(-1), np.inf).min(axis=(1, 2))
    assert res.found.all()
    assert np.all(res.cost_rad <= cost + 1e-9)
    assert np.max(np.abs(fk(res.q)[:, :2] - targets)) < 1e-6


def test_jacobian_and_manipulability():
    j = jacobian(np.zeros(4))
    assert np.allclose(j, [[0, 0, 0, 0], [350, 200, 100, 0], [1, 1, 1, 1]])
    rng = np.random.default_rng(2)
    q = rng.uniform(-2, 2, (200, 4))
    assert np.allclose(manipulability(q), 150 * 100 * np.abs(np.sin(q[:, 1])))
    # J against finite differences of fk
    h = 1e-6
    q0 = q[0]
    num = np.stack([(fk(q0 + h * e)[[0, 1, 3]] - fk(q0 - h * e)[[0, 1, 3]]) / (2 * h) for e in np.eye(4)], -1)
    assert np.allclose(jacobian(q0), num, atol=1e-5)
    assert manipulability(np.zeros(4)) == 0.0


@pytest.mark.parametrize("k", [1, 0, -5, 2.5, float("nan"), 10**9, "many"])
def test_bad_sample_counts(k):
    with pytest.raises(InputError):
        ik_sampled([200.0, 100.0], k)


def test_fk_with_a_fourth_link_and_many_blocks():
    from redarm.arm import ArmModel

    arm = ArmModel(link_mm=np.array([150.0, 100.0, 100.0, 20.0]), base_height_mm=150.0,
                   min_rad=-np.ones(4), max_rad=np.ones(4), max_speed_rad_s=np.ones(4))
    q = np.random.default_rng(12).uniform(-3, 3, (20_000, 4))  # several FK blocks
    a = np.cumsum(q, axis=-1)
    got = fk(q, arm)
    assert np.max(np.abs(got[:, 0] - np.cos(a) @ arm.link_mm)) < 1e-12
    assert np.max(np.abs(got[:, 1] - np.sin(a) @ arm.link_mm)) < 1e-12
    assert np.allclose(got[:, 3], a[:, 3], rtol=0, atol=1e-14)
    assert np.allclose(joint_points(q, arm)[:, 4], got[:, :2])

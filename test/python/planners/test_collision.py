"""Clearances and certified motions against hand-worked cases and dense brute force."""
import numpy as np

from redarm.geometry import config_collides
from redarm.planners.collision import clearance_mm, link_clearance_mm, motion_free, sweep_bound_mm


def test_straight_arm_hand_cases(arm):
    q = np.zeros(3)  # links along +x from 0 to 350 mm
    assert clearance_mm(q, [(200, 50, 10)], arm) == 45.0  # 50 - 5 above the links
    assert clearance_mm(q, [(200, 0, 10)], arm) == 0.0  # the links pass through it
    assert np.isclose(clearance_mm(q, [(360, 0, 10)], arm), 5.0)  # 5 mm past the tool
    assert np.isclose(clearance_mm(q, [(400, 30, 20)], arm), np.hypot(40, 20))  # to a corner


def test_clearance_zero_is_exactly_the_shared_hit_test(arm):
    rng = np.random.default_rng(1)
    q = rng.uniform(-1.6, 1.6, (20000, 3))
    squares = [(195, 90, 80), (-50, 200, 30)]
    assert np.array_equal(clearance_mm(q, squares, arm) == 0, config_collides(q, np.array(squares, float), arm))


def test_clearance_matches_dense_sampling(arm):
    rng = np.random.default_rng(2)
    q = rng.uniform(-1.6, 1.6, (300, 3))
    sq = (195.0, 90.0, 80.0)
    from redarm.kinematics import joint_points
    pts = joint_points(q, arm)[:, :4]  # base, J1, J2, tool (l4 = 0)
    t = np.linspace(0, 1, 2001)[:, None]
    dense = np.full(len(q), np.inf)
    for k in range(3):
        p = pts[:, k, None, :] * (1 - t) + pts[:, k + 1, None, :] * t
        gap = np.maximum(np.abs(p - sq[:2]) - sq[2] / 2, 0)
        dense = np.minimum(dense, np.hypot(gap[..., 0], gap[..., 1]).min(1))
    got = clearance_mm(q, [sq], arm)
    assert np.all(got <= dense + 1e-9) and np.all(dense - got < 0.2)  # 350 mm / 2000 samples


def test_sweep_bound_holds(arm):
    rng = np.random.default_rng(3)
    qa, qb = rng.uniform(-1.5, 1.5, (2, 500, 3))
    from redarm.kinematics import joint_points
    t = np.linspace(0, 1, 50)[:, None, None]
    path = joint_points(qa + t * (qb - qa), arm)  # (50, 500, 5, 2)
    moved = np.linalg.norm(path - path[:1], axis=-1).max(0)  # every joint point's largest move
    bound = sweep_bound_mm(qb - qa, arm)  # (500, 3) per link: links 1..3 end at points 1..3
    assert np.all(moved[:, 1:4] <= bound + 1e-9)


def test_certified_motions_never_collide_when_sampled(arm):
    rng = np.random.default_rng(4)
    qa = rng.uniform(-1.5, 1.5, (3000, 3))
    qb = qa + rng.uniform(-0.6, 0.6, (3000, 3))
    sq = np.array([(195.0, 90.0, 80.0)])
    free = motion_free(qa, qb, sq, arm)
    t = np.linspace(0, 1, 200)[:, None, None]
    sampled_hit = config_collides(qa + t * (qb - qa), sq, arm).any(0)
    assert not np.any(free & sampled_hit)  # sound
    assert free.sum() >= 0.97 * (~sampled_hit).sum()  # and not uselessly conservative
    assert link_clearance_mm(qa, sq, arm).shape == (3000, 3)

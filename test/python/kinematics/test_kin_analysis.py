"""Zones and service angle: properties the thesis states (Fig. 2.6, 2.8, 2.10, 2.11)."""
import math

import numpy as np
import pytest

from redarm.analysis.service_angle import service_angle, union_measure_mod_2pi
from redarm.analysis.zones import zone_map
from redarm.errors import InputError, UnreachableError
from redarm.kinematics import TYPE_NAMES, ik_sampled


@pytest.fixture(scope="module")
def zones10():
    return zone_map(10.0)


def test_ten_zones_for_the_thesis_arm(zones10):
    sets = zones10.type_sets()
    assert len(sets) == 10
    assert all(s["thesis_zone"] for s in sets)
    area = {tuple(s["types"]): s["area_mm2"] for s in sets}
    # mirror symmetry (theta -> -theta swaps R and L, y -> -y)
    assert area[("RR",)] == area[("LL",)]
    assert area[("RL", "RR")] == area[("LL", "LR")]


def test_zone_map_agrees_with_sampling_at_single_type_points(zones10):
    x, y = np.meshgrid(zones10.x_mm, zones10.y_mm)
    single = np.isin(zones10.mask, [1, 8])
    pts = np.stack([x[single], y[single]], -1)[::7]
    counts = ik_sampled(pts, 720).type_counts() > 0
    assert np.all(counts.sum(axis=1) <= 1)


def test_obstacle_removes_configurations():
    free = zone_map(10.0)
    blocked = zone_map(10.0, [(195, 90, 80)])
    assert blocked.method == "collision-events"
    x, y = np.meshgrid(blocked.x_mm, blocked.y_mm)
    inside = (np.abs(x - 195) < 40) & (np.abs(y - 90) < 40)  # the boundary is a rounding matter
    assert np.all(blocked.mask[inside] == 0)
    for name in TYPE_NAMES:
        assert blocked.type_summary()[name]["area_mm2"] < free.type_summary()[name]["area_mm2"]


def test_bad_resolution():
    for bad in (0.0, -1.0, float("nan"), 0.01):
        with pytest.raises(InputError):
            zone_map(bad)


def test_single_type_point_has_one_type():
    sa = service_angle(0.0, 180.0)  # zone 1: RR only
    assert {p.type for p in sa.pieces} == {"RR"}
    assert sa.continuous and sa.total_rad() > 0


def test_zone_5_point_is_not_continuous_like_fig_2_11():
    sa = service_angle(200.0, 100.0)  # RR and LL: two groups, the tool must leave the point
    assert {p.type for p in sa.pieces} == {"RR", "LL"}
    assert not sa.continuous and len(sa.groups) == 2


def test_zone_6_point_can_be_continuous():
    sa = service_angle(300.0, -50.0)
    assert {p.type for p in sa.pieces} == set(TYPE_NAMES)
    assert sa.continuous


def test_service_angle_matches_dense_sampling():
    k = 3600
    for xy in [(300.0, -50.0), (200.0, 100.0), (-90.0, 250.0), (100.0, -200.0)]:
        sa = service_angle(*xy)
        sol = ik_sampled(np.array(xy), k)
        psi = np.broadcast_to(sol.psi_rad[:, None], sol.valid.shape)[sol.valid]
        measure = len(np.unique(np.round(psi, 9))) * 2 * np.pi / (k - 1)
        assert abs(measure - sa.total_rad()) < 4 * 2 * np.pi / (k - 1) * max(1, len(sa.pieces))


def test_tool_intervals_add_theta4_limits():
    sa = service_angle(100.0, -200.0)  # LL only, psi in [-149.75, -115.49] deg
    (lo, hi, names), = sa.tool_intervals()
    assert names == ["LL"]
    assert math.isclose(lo, sa.pieces[0].from_rad - math.pi / 2)
    assert math.isclose(hi, sa.pieces[0].to_rad + math.pi / 2)


def test_unreachable_and_bad_points():
    with pytest.raises(UnreachableError):
        service_angle(500.0, 0.0)
    with pytest.raises(UnreachableError):
        service_angle(0.0, 0.0)  # inside the annulus but beyond theta2's limit
    with pytest.raises(InputError):
        service_angle(float("nan"), 0.0)


def test_union_measure_wraps():
    assert math.isclose(union_measure_mod_2pi([(-0.5, 0.5), (2 * math.pi - 0.7, 2 * math.pi + 0.1)]), 1.2)
    assert math.isclose(union_measure_mod_2pi([(0, 7.0)]), 2 * math.pi)


def _cells(zmap, names):
    value = sum(1 << TYPE_NAMES.index(n) for n in names)
    x, y = np.meshgrid(zmap.x_mm, zmap.y_mm)
    return np.stack([x[zmap.mask == value], y[zmap.mask == value]], -1)


def test_zones_4_and_5_are_never_continuous_zone_6_is_both(zones10):
    """Thesis: in zones 4 (RR, RL, LL) and 5 (RR, LL) the orientations fall into separate
    groups (Fig. 2.11a, b); in zone 6 some points are continuous and some are not (Fig. 2.11c)."""
    for names in (("LL", "RL", "RR"), ("LL", "RR"), ("LL", "LR", "RR")):
        cells = _cells(zones10, names)
        assert len(cells) > 0
        assert not any(service_angle(*p).continuous for p in cells[::5])
    zone6 = {service_angle(*p).continuous for p in _cells(zones10, TYPE_NAMES)[::9]}
    assert zone6 == {True, False}


def test_exact_obstacle_zones_contain_what_dense_sampling_finds():
    """Every type that K = 720 samples find collision-free, the collision events find too
    (except where it exists at one isolated configuration, which has no area)."""
    from redarm.kinematics import psi_intervals

    squares = [(195, 90, 80)]
    exact = zone_map(12.0, squares)
    sampled = zone_map(12.0, squares, k_samples=720, method="sampled")
    x, y = np.meshgrid(exact.x_mm, exact.y_mm)
    edge = (np.abs(np.abs(x - 195) - 40) < 1e-9) | (np.abs(np.abs(y - 90) - 40) < 1e-9)  # P on the square
    extra = ((sampled.mask & ~exact.mask) != 0) & ~edge
    if extra.any():
        pts = np.stack([x[extra], y[extra]], -1)
        only_points = psi_intervals(pts).type_mask(include_points=False) & sampled.mask[extra] & ~exact.mask[extra]
        assert not only_points.any()


def test_service_angle_with_obstacle_matches_dense_collision_sampling():
    from redarm.geometry import config_collides

    squares = [(195, 90, 80)]
    k = 3600
    step = 2 * np.pi / (k - 1)
    for xy in [(280.0, 0.0), (250.0, 150.0), (300.0, -50.0)]:
        sa = service_angle(*xy, obstacles=squares)
        sol = ik_sampled(np.array(xy), k)
        free = sol.valid & ~config_collides(sol.q, squares)
        psi = np.broadcast_to(sol.psi_rad[:, None], free.shape)
        # each free sample lies (mod 2 pi) in a piece of its own type
        for p_rad, t in zip(psi[free], sol.types[free]):
            name = TYPE_NAMES[t]
            assert any(pc.type == name and (p_rad - pc.from_rad + 1e-9) % (2 * np.pi) <= pc.to_rad - pc.from_rad + 2e-9
                       for pc in sa.pieces), (xy, name, p_rad)
        measure = len(np.unique(np.round(psi[free], 9))) * step
        assert abs(measure - sa.total_rad()) < 4 * step * max(1, len(sa.pieces))
        assert sa.total_rad() <= service_angle(*xy).total_rad()
    assert service_angle(280.0, 0.0, obstacles=squares).total_rad() < service_angle(280.0, 0.0).total_rad()

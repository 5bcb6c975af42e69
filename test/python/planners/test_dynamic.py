"""Dynamic replanner: blocking against brute force, the thesis scenario never touching the obstacle."""
import numpy as np
import pytest

from redarm.errors import InputError
from redarm.geometry import config_collides
from redarm.planners.dynamic import DynamicPlanner
from redarm.planners.scenario import Scenario, run, thesis_trajectory


@pytest.fixture(scope="module")
def planner_factory(arm):
    base = DynamicPlanner(thesis_trajectory(), arm)

    def fresh():
        p = DynamicPlanner.__new__(DynamicPlanner)
        p.__dict__.update({k: v for k, v in base.__dict__.items()})
        p.blocked, p._indices = base.blocked.copy(), base.g.indices.copy()
        p.plan, p.replans = [], []
        return p
    return fresh


def test_trajectory_eq_4_3():
    q = thesis_trajectory(51)
    assert np.allclose(q[0], [0.4, 0.5, 0.5]) and np.allclose(q[-1], [-0.3, -0.4, 0.38])


def test_graph_edges_keep_the_rules(planner_factory):
    p = planner_factory()
    src, dst = p._src, p.g.indices
    grid = (src < len(p.g.q) - len(p.g.traj)) & (dst < len(p.g.q) - len(p.g.traj))
    assert np.all(np.abs(p.g.cell[src] - p.g.cell[dst]).max(1)[grid] <= 1)  # same or adjacent cells
    assert np.all(np.abs(p.g.q[src] - p.g.q[dst]).sum(1)[grid] <= p.threshold + 1e-12)


def test_blocking_equals_brute_force(planner_factory, arm):
    p = planner_factory()
    info = p.update_obstacles([(330, 20, 31)])
    grown = p.grown
    assert np.isclose(grown[0, 2], 31 + 2 * 5.0)  # no speed known yet: the fixed clearance only
    ref = config_collides(p.g.q, grown, arm)
    assert np.array_equal(p.blocked[:-1], ref) and info["blocked_vertices"] == ref.sum() > 0
    # every edge still usable is free when sampled densely (a blocked vertex's own row is only
    # used to escape from it, checked then against the obstacle itself)
    src, dst = p._src, p._indices
    live = (dst != p.sink) & ~p.blocked[src]
    near = (p._clr[src] + p._clr[dst] <= p._bound).any(1)  # the motions that needed checking
    rng = np.random.default_rng(0)
    live = np.flatnonzero(live & (near | (rng.random(len(live)) < 0.02)))
    assert (near[live]).sum() > 100
    t = np.linspace(0, 1, 60)[:, None, None]
    a, b = p.g.q[src[live]], p.g.q[dst[live]]
    assert not config_collides(a + t * (b - a), grown, arm).any()


def test_margin_grows_with_the_obstacle_speed(planner_factory):
    p = planner_factory()
    p.update_obstacles([(330, 0, 31)], now_s=0.0)
    p.update_obstacles([(330, 10, 31)], now_s=0.1)  # 100 mm/s for 0.2 s reaction: 20 mm more
    assert np.isclose(p.grown[0, 2], 31 + 2 * (5 + 20))


def test_thesis_scenario_reaches_the_goal_without_touching(planner_factory, arm):
    p = planner_factory()
    sc = Scenario()
    res = run(p, sc)
    assert res["goal_reached"] and res["min_clearance_mm"] > 0
    assert len(p.replans) > 0 and all(r.path for r in p.replans[:1])
    # replay every executed move densely against the obstacle where it was at that tick
    q, dt = res["q"], sc.duration_s / (sc.points - 1)
    t = np.linspace(0, 1, 40)[:, None]
    for k in range(1, len(q)):
        ob = sc.obstacle_at((k - 1) * dt)
        if len(ob):
            assert not config_collides(q[k - 1] + t * (q[k] - q[k - 1]), ob, arm).any()
    assert np.allclose(q[-1], thesis_trajectory()[-1])  # the desired final configuration


def test_an_obstacle_on_the_arm_makes_it_step_away_or_wait(planner_factory, arm):
    p = planner_factory()
    from redarm.kinematics import joint_points
    elbow = joint_points(p.g.q[p.current], arm)[2]
    p.update_obstacles([(elbow[0], elbow[1], 10)])
    assert p.blocked[p.current]
    step = p.step()
    assert step.waiting or not config_collides(step.q, np.array([(elbow[0], elbow[1], 10.0)]), arm)


@pytest.mark.parametrize("kwargs", [{"resolution_mm": 0}, {"resolution_mm": 0.5}, {"samples": 1},
                                    {"threshold_rad": float("nan")}, {"reaction_time_s": -1}])
def test_bad_parameters(arm, kwargs):
    with pytest.raises(InputError):
        DynamicPlanner(thesis_trajectory(), arm, **kwargs)


def test_cli_bad_input(cli):
    code, _, _, err = cli("plan", "dynamic", "--side", "nan")
    assert code == 2 and len(err.strip().splitlines()) == 1
    code, _, _, err = cli("plan", "dynamic", "--obstacle-from", "1,2,3")
    assert code == 2 and "2 comma-separated" in err

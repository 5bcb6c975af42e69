"""Trajectory planner: DP against exhaustive search, greedy by hand, the thesis's arc, the CLI."""
import itertools

import numpy as np
import pytest

from redarm.planners import trajectory as tp
from redarm.planners.execution import cumulative_time_s, gcode_lines


def _tiny(rng, sizes):
    q = [rng.uniform(-1.5, 1.5, (n, 3)) for n in sizes]
    types = [rng.integers(0, 4, n) for n in sizes]
    return tp.Layers(np.zeros((len(sizes), 2)), q, types, [np.zeros(n) for n in sizes])


def _all_paths(layers):
    for idx in itertools.product(*[range(len(t)) for t in layers.types]):
        q = np.stack([layers.q[i][j] for i, j in enumerate(idx)])
        types = [layers.types[i][j] for i, j in enumerate(idx)]
        yield idx, np.abs(np.diff(q, axis=0)).sum(), sum(a != b for a, b in zip(types, types[1:]))


@pytest.mark.parametrize("seed", range(6))
def test_dp_is_the_exhaustive_optimum(seed):
    layers = _tiny(np.random.default_rng(seed), [3, 4, 2, 5, 3])
    best = min(c for _, c, _ in _all_paths(layers))
    assert np.isclose(tp.optimal(layers).cost_rad, best)
    for m in (0, 1, 2):
        ok = [c for _, c, k in _all_paths(layers) if k <= m]
        if ok:
            plan = tp.plan_max_changes(layers, m)
            assert np.isclose(plan.cost_rad, min(ok)) and len(plan.type_changes) <= m


def test_time_weights_minimise_the_time_estimate(arm):
    layers = _tiny(np.random.default_rng(9), [3, 3, 4, 3])
    fastest = tp.optimal(layers, tp.time_weights(arm, 0.2))
    best = min(cumulative_time_s(np.stack([layers.q[i][j] for i, j in enumerate(idx)]), arm,
                                 [i + 1 for i, (a, b) in enumerate(zip(
                                     [layers.types[i][j] for i, j in enumerate(idx)],
                                     [layers.types[i][j] for i, j in enumerate(idx)][1:])) if a != b], 0.2)[-1]
               for idx, _, _ in _all_paths(layers))
    assert np.isclose(cumulative_time_s(fastest.q, arm, fastest.type_changes, 0.2)[-1], best)


def test_greedy_keeps_its_type_until_impossible():
    # hand-made: point 1 offers RR near home; RR exists at 2, not at 3 (only LL): one change after 2
    L = tp.Layers(np.zeros((3, 2)),
                  [np.array([[0.1, 0.1, 0.1], [1.0, -0.5, -0.5]]), np.array([[0.2, 0.2, 0.2], [0.2, -0.2, -0.2]]),
                   np.array([[0.3, -0.3, -0.3]])],
                  [np.array([0, 3]), np.array([0, 3]), np.array([3])], [np.zeros(2), np.zeros(2), np.zeros(1)])
    g = tp.greedy(L)
    assert list(g.index) == [0, 0, 0] and g.type_changes == [2]
    assert np.isclose(g.cost_rad, 0.3 + 1.1)
    best = tp.optimal(L)  # changing after point 1 costs 0.7 + 0.3
    assert best.type_changes == [1] and np.isclose(best.cost_rad, 1.0)


def test_thesis_arc(arm):
    from redarm.planners.paths import arc_points
    layers = tp.build_layers(arc_points(140, 0, 155, -124, 124, 15), 100, arm)
    assert layers.total == 406  # thesis: 408
    assert tp.optimal(layers).type_changes == [5, 8]  # thesis: 5 and 8
    assert tp.greedy(layers).type_changes == [12]  # thesis: 12
    assert tp.plan_max_changes(layers, 1).type_changes == [7]  # thesis: 7
    assert tp.optimal(layers).cost_rad < tp.greedy(layers).cost_rad


def test_mirror_ties_break_towards_the_earliest_changes(arm):
    from redarm.planners.paths import arc_points
    layers = tp.build_layers(arc_points(140, 0, 155, -124, 124, 15), 100, arm)
    best = tp.optimal(layers)
    # the arc run backwards is its own mirror image: its optimum (after its points 5 and 8, the
    # original's 10 and 7) costs exactly as much, so the original has two optima
    mirrored = tp.build_layers(arc_points(140, 0, 155, 124, -124, 15), 100, arm)
    assert np.isclose(tp.optimal(mirrored).cost_rad, best.cost_rad, atol=1e-9)
    assert best.type_changes == [5, 8] and tp.optimal(mirrored).type_changes == [5, 8]


def test_cli_json(cli, tmp_path):
    g = tmp_path / "t.gcode"
    code, doc, _, _ = cli("plan", "trajectory", "--arc", "140,0,155,-124,124", "--points", "15",
                          "--samples", "100", "--json", "--gcode", str(g))
    assert code == 0 and doc["solutions_total"] == 406
    for name in ("optimal", "greedy"):
        assert set(doc[name]) >= {"cost_rad", "types", "type_changes"} and len(doc[name]["types"]) == 15
    assert set(doc["timing_s"]) >= {"build", "query"}
    lines = g.read_text().splitlines()
    assert sum(ln.startswith("G0 A") for ln in lines) == 15 and sum(ln.startswith("M400") for ln in lines) == 2
    code, doc, _, _ = cli("plan", "trajectory", "--line", "200,-100,200,100", "--points", "5", "--samples", "36", "--json")
    assert code == 0 and len(doc["optimal"]["joints_deg"]) == 5


def test_points_file_is_resampled_by_arc_length(cli, tmp_path):
    f = tmp_path / "path.txt"
    f.write_text("# a corner\n200,-100\n200,0\n250 0\n")
    code, doc, _, _ = cli("plan", "trajectory", "--points-file", str(f), "--points", "4", "--samples", "36", "--json")
    assert code == 0 and np.allclose(doc["path_xy"], [[200, -100], [200, -50], [200, 0], [250, 0]])


@pytest.mark.parametrize("argv,needle", [
    (["--arc", "140,0,155,10,10"], "empty"),
    (["--arc", "140,0,nan,0,90"], "finite"),
    (["--line", "0,0,1"], "4 comma-separated"),
    (["--line", "400,0,500,0"], "no solution"),
    (["--line", "200,0,250,0", "--points", "1"], "at least 2"),
    (["--points-file", "/nonexistent"], "cannot read"),
])
def test_cli_bad_input_is_one_line(cli, argv, needle):
    code, _, out, err = cli("plan", "trajectory", *argv)
    assert code == 2 and needle in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_gcode_refuses_a_plan_outside_the_limits(arm):
    from redarm.errors import InputError
    with pytest.raises(InputError):
        gcode_lines(np.array([[0, 0, 0], [0, 2.0, 0]]), arm)
    with pytest.raises(InputError):
        gcode_lines(np.array([[0, np.nan, 0]]), arm)

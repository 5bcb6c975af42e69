"""Static p2p planner: the thesis's experiment, every edge against the rules, brute force, the CLI."""
import numpy as np
import pytest

from redarm.geometry import config_collides
from redarm.kinematics import classify, fk
from redarm.planners.p2p import P2PParams, StaticGraph

THESIS = np.array([[195.0, 90.0, 80.0]])


@pytest.fixture(scope="module")
def thesis_graph(arm):
    return StaticGraph(THESIS, arm, P2PParams())


def test_thesis_experiment(thesis_graph):
    g = thesis_graph
    assert g.configurations == 1000 and g.vertices == 811  # thesis: 811 kept
    r = g.query((-100, 210), (120, 10))
    assert np.allclose(g.xy[r["start"]], (-97.18, 210.19), atol=0.01)  # thesis snaps
    assert np.allclose(g.xy[r["goal"]], (111.07, 12.78), atol=0.01)
    assert r["reachable"] and len(r["path"]) == 22  # thesis: 22 vertices
    far = g.query((-100, 210), (100, -300))  # thesis: unreachable
    assert not far["reachable"] and far["path"] == []


def _rules(g, u, v, p):
    dq = np.linalg.norm(g.q[u] - g.q[v], axis=-1)
    dxy = np.linalg.norm(g.xy[u] - g.xy[v], axis=-1)
    cell = np.floor(g.xy / p.cell_mm)
    same_cell = (cell[u] == cell[v]).all(-1)
    return (dq < p.beta_rad) & (dxy < p.alpha_mm) & (same_cell | (g.types[u] == g.types[v]))


def test_every_edge_keeps_the_rules_and_never_collides(thesis_graph, arm):
    g, p = thesis_graph, P2PParams()
    u, v = g.edges.T
    assert np.all(_rules(g, u, v, p)) and np.all(u != v)
    assert not config_collides(g.q, THESIS, arm).any()
    t = np.linspace(0, 1, 100)[:, None, None]
    assert not config_collides(g.q[u] + t * (g.q[v] - g.q[u]), THESIS, arm).any()
    r = g.query((-100, 210), (120, 10))
    path = np.array(r["path"])
    pairs = {tuple(e) for e in np.sort(g.edges, 1)}
    assert all(tuple(sorted(e)) in pairs for e in zip(path[:-1], path[1:]))


def test_edges_equal_brute_force_without_obstacles(arm):
    p = P2PParams(joint_samples=6, alpha_mm=80, beta_rad=1.0, cell_mm=20)
    g = StaticGraph([], arm, p)
    u, v = np.triu_indices(g.vertices, 1)
    ref = {(a, b) for a, b in zip(u[_rules(g, u, v, p)], v[_rules(g, u, v, p)])}
    got = {tuple(e) for e in np.sort(g.edges, 1)}
    assert got == ref and len(ref) > 100


def test_obstacle_edges_are_the_brute_force_pairs_with_free_motions(arm):
    p = P2PParams(joint_samples=8)
    g = StaticGraph(THESIS, arm, p)
    u, v = np.triu_indices(g.vertices, 1)
    keep = _rules(g, u, v, p)
    u, v = u[keep], v[keep]
    t = np.linspace(0, 1, 200)[:, None, None]
    free = ~config_collides(g.q[u] + t * (g.q[v] - g.q[u]), THESIS, arm).any(0)
    got = {tuple(e) for e in np.sort(g.edges, 1)}
    ref_free = {(a, b) for a, b, f in zip(u, v, free) if f}
    assert got <= ref_free and len(got) >= 0.98 * len(ref_free)  # certified: a few grazing motions left out


def test_snap_prefers_a_connected_configuration_at_the_same_spot():
    # four vertices: two configurations near the goal, the nearest one cut off from the start
    g = StaticGraph.__new__(StaticGraph)
    g.params = P2PParams(cell_mm=10)
    g.xy = np.array([[0.0, 0.0], [100.0, 0.0], [100.0, 3.0], [300.0, 0.0]])
    g._x, g._y = g.xy[:, 0].copy(), g.xy[:, 1].copy()
    g.component = np.array([0, 1, 0, 1])
    assert g.snap(np.array([0.0, 0.0]), np.array([100.0, 0.5])) == (0, 2, True)  # 2.5 mm farther, connected
    assert g.snap(np.array([0.0, 0.0]), np.array([300.0, 0.0])) == (0, 3, False)  # nothing connected near


def test_cli_json_and_exit_codes(cli, tmp_path):
    code, doc, _, _ = cli("plan", "p2p", "--start", "-100,210", "--goal", "120,10", "--obstacle", "195,90,80",
                          "--joint-samples", "10", "--alpha", "50", "--beta", "0.8", "--cell", "10", "--json",
                          "--gcode", str(tmp_path / "p.gcode"))
    assert code == 0 and doc["vertices"] == 811 and doc["reachable"] and len(doc["path"]) == 22
    assert doc["start_vertex"] == [-97.18, 210.19] and doc["goal_vertex"] == [111.07, 12.78]
    assert set(doc["path"][0]) == {"joints_deg", "xy", "type"} and set(doc["timing_s"]) >= {"build", "query"}
    assert len((tmp_path / "p.gcode").read_text().splitlines()) == 23  # a comment and 22 moves
    code, doc, _, err = cli("plan", "p2p", "--start", "-100,210", "--goal", "100,-300", "--obstacle", "195,90,80", "--json")
    assert code == 1 and doc["reachable"] is False and doc["path"] == [] and "no collision-free path" in err


@pytest.mark.parametrize("argv,needle", [
    (["--start", "195,90", "--goal", "120,10", "--obstacle", "195,90,80"], "inside an obstacle"),
    (["--start", "-100,210", "--goal", "600,0"], "from the nearest"),
    (["--start", "nan,0", "--goal", "120,10"], "finite"),
    (["--start", "-100,210", "--goal", "120,10", "--obstacle", "1,2,-3"], "side"),
    (["--start", "-100,210", "--goal", "120,10", "--alpha", "0"], "alpha"),
    (["--start", "-100,210", "--goal", "120,10", "--joint-samples", "500"], "joint-samples"),
    (["--start", "0,0", "--goal", "120,10", "--obstacle", "0,0,1000"], "inside an obstacle"),
])
def test_cli_bad_input_is_one_line(cli, argv, needle):
    code, _, _, err = cli("plan", "p2p", *argv)
    assert code == 2 and needle in err and len(err.strip().splitlines()) == 1


def test_send_without_a_robot_sends_nothing(cli):
    code, _, _, err = cli("plan", "p2p", "--start", "-100,210", "--goal", "120,10", "--obstacle", "195,90,80",
                          "--send", "/dev/redarm-does-not-exist")
    assert code == 2 and len(err.strip().splitlines()) == 1 and "Traceback" not in err

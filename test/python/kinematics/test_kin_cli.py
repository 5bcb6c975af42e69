"""The zones, service-angle and bench commands through main() and one real subprocess."""
import json
import subprocess
import sys

import pytest

from redarm.paths import REPO_ROOT as ROOT

ARTIFACTS = ROOT / "test-artifacts" / "kinematics"  # the plots are kept for a person to look at
from redarm.cli import main


def _run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_zones_json_and_plot(capsys):
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    png = ARTIFACTS / "zones.png"
    png.unlink(missing_ok=True)
    code, out, _ = _run(capsys, "zones", "--json", "--resolution", "10", "--plot", str(png))
    assert code == 0
    data = json.loads(out)
    assert data["zone_count"] == len(data["type_sets"]) == 10
    assert all(s["types"] == sorted(s["types"]) and s["area_mm2"] > 0 for s in data["type_sets"])
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_zones_with_obstacle(capsys):
    code, out, _ = _run(capsys, "zones", "--json", "--resolution", "15", "--samples", "60", "--obstacle", "195,90,80")
    assert code == 0
    data = json.loads(out)
    assert data["method"] == "sampled" and data["obstacles"] == [{"cx_mm": 195.0, "cy_mm": 90.0, "side_mm": 80.0}]


def test_service_angle_json_and_plot(capsys):
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    png = ARTIFACTS / "service-angle-200-100.png"
    png.unlink(missing_ok=True)
    code, out, _ = _run(capsys, "service-angle", "200", "100", "--json", "--plot", str(png))
    assert code == 0
    data = json.loads(out)
    assert {i["type"] for i in data["intervals"]} == {"RR", "LL"}
    assert data["continuous"] is False
    assert data["total_deg"] == pytest.approx(sum(i["to_deg"] - i["from_deg"] for i in data["intervals"]), abs=1e-5)
    assert all(t["to_deg"] > t["from_deg"] for t in data["tool_intervals"])
    assert png.stat().st_size > 10_000


def test_service_angle_negative_coordinates(capsys):
    code, out, _ = _run(capsys, "service-angle", "100", "-200", "--json")
    assert code == 0 and json.loads(out)["types"] == ["LL"]


@pytest.mark.parametrize("argv", [
    ["service-angle", "nan", "0"], ["service-angle", "inf", "0"], ["service-angle", "1000", "0"],
    ["service-angle", "0", "0"], ["zones", "--resolution", "0"], ["zones", "--resolution", "nan"],
    ["zones", "--obstacle", "1,2"], ["zones", "--samples", "2", "--obstacle", "1,2,3"],
    ["bench", "no_such_benchmark"],
])
def test_bad_input_is_one_line_and_exit_2(capsys, argv):
    code, out, err = _run(capsys, *argv)
    assert code == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_bad_plot_path_is_one_line(capsys):
    code, _, err = _run(capsys, "service-angle", "200", "100", "--plot", "/nonexistent/dir/sa.png")
    assert code == 2 and len(err.strip().splitlines()) == 1


def test_bench_list_and_quick_fk(capsys):
    code, out, _ = _run(capsys, "bench", "--list")
    assert code == 0 and "fk_numpy" in out and "ik_round_trip" in out
    code, out, _ = _run(capsys, "bench", "--quick", "--json", "fk_numpy")
    fig = json.loads(out)["benchmarks"]["fk_numpy"]
    assert code == 0 and fig["max_diff_vs_plain_mm"] < 1e-9


def test_subprocess_error_has_no_trace():
    proc = subprocess.run([sys.executable, "-m", "redarm", "service-angle", "nan", "1"], capture_output=True,
                          text=True, cwd=ROOT, env={"PYTHONPATH": str(ROOT / "host-tools")}, timeout=60)
    assert proc.returncode == 2
    assert proc.stderr.startswith("redarm service-angle:") and "Traceback" not in proc.stderr


def test_ik_command(capsys):
    code, out, _ = _run(capsys, "ik", "250", "100", "--from", "0", "88", "-88", "0", "--json")
    data = json.loads(out)
    assert code == 0 and data["type"] == "RL"
    assert data["joints_deg"] == pytest.approx([0, 90, -90, 0], abs=1e-3)
    assert data["types_available"] == ["RR", "RL", "LR", "LL"]
    code, out, _ = _run(capsys, "ik", "250", "100", "--type", "LL", "--phi", "10", "--json")
    data = json.loads(out)
    assert code == 0 and data["type"] == "LL" and data["phi_deg"] == pytest.approx(10)


@pytest.mark.parametrize("argv, words", [
    (["ik", "500", "0"], "no configuration"), (["ik", "200", "100", "--type", "RL"], "not by RL"),
    (["ik", "100", "-200", "--phi", "90"], "phi = 90"), (["ik", "nan", "0"], "finite"),
])
def test_ik_errors(capsys, argv, words):
    code, out, err = _run(capsys, *argv)
    assert code == 2 and out == "" and words in err and len(err.strip().splitlines()) == 1


def test_negative_obstacle_centre_with_equals(capsys):
    code, out, _ = _run(capsys, "zones", "--json", "--resolution", "25", "--samples", "24", "--obstacle=-100,50,20")
    assert code == 0 and json.loads(out)["obstacles"][0]["cx_mm"] == -100.0


def test_service_angle_with_obstacle(capsys):
    code, out, _ = _run(capsys, "service-angle", "280", "0", "--json", "--obstacle", "195,90,80")
    with_obstacle = json.loads(out)
    code2, out2, _ = _run(capsys, "service-angle", "280", "0", "--json")
    assert code == code2 == 0
    assert with_obstacle["total_deg"] < json.loads(out2)["total_deg"]
    assert with_obstacle["obstacles"] == [{"cx_mm": 195.0, "cy_mm": 90.0, "side_mm": 80.0}]
    code, out, err = _run(capsys, "service-angle", "195", "90", "--obstacle", "195,90,80")
    assert code == 2 and "obstacle" in err

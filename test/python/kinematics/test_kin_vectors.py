"""The shared vectors (test/vectors/kinematics.json) against the numpy kinematics."""
import json

import numpy as np
import pytest

from redarm.paths import REPO_ROOT as ROOT
from redarm.arm import default_arm
from redarm.kinematics import TYPE_NAMES, fk, ik_sampled, jacobian, joint_points, manipulability, psi_intervals

VECTORS = json.loads((ROOT / "test" / "vectors" / "kinematics.json").read_text())


def test_arm_matches_config():
    arm = default_arm()
    assert np.allclose(VECTORS["arm"]["link_mm"], arm.link_mm)
    assert np.allclose(VECTORS["arm"]["min_rad"], arm.min_rad)
    assert np.allclose(VECTORS["arm"]["max_rad"], arm.max_rad)


def test_fk_and_points():
    q = np.array([c["q_rad"] for c in VECTORS["fk"]])
    assert np.allclose(fk(q), [c["pose"] for c in VECTORS["fk"]], atol=1e-9)
    assert np.allclose(joint_points(q), [c["points_mm"] for c in VECTORS["fk"]], atol=1e-9)


@pytest.mark.parametrize("case", VECTORS["ik"], ids=lambda c: f"{c['xy_mm']}")
def test_ik_solutions_counts_and_intervals(case):
    sol = ik_sampled(case["xy_mm"], case["k"])
    got = sol.q[sol.valid]
    want = np.array([s["q_rad"] for s in case["solutions"]]).reshape(-1, 4)
    assert got.shape == want.shape and np.allclose(got, want, atol=1e-9)
    assert [TYPE_NAMES[t] for t in sol.types[sol.valid]] == [s["type"] for s in case["solutions"]]
    assert dict(zip(TYPE_NAMES, sol.type_counts().tolist())) == case["counts"]
    iv = psi_intervals(case["xy_mm"]).intervals(0)
    for name in TYPE_NAMES:
        assert np.allclose(np.reshape(iv[name], (-1, 2)), np.reshape(case["psi_intervals"][name], (-1, 2)), atol=1e-9)


def test_jacobian_and_w():
    q = np.array([c["q_rad"] for c in VECTORS["jacobian"]])
    assert np.allclose(jacobian(q), [c["J"] for c in VECTORS["jacobian"]], atol=1e-9)
    w = manipulability(q)
    assert np.allclose(w, [c["w"] for c in VECTORS["jacobian"]], atol=1e-9)
    assert np.allclose(w, 150 * 100 * np.abs(np.sin(q[:, 1])), atol=1e-9)

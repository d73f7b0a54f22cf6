"""graspforce.mujoco.export: the paper's grasps as MJCF, and back (Jacobians to 1e-8)."""

from __future__ import annotations

import numpy as np
import pytest

import graspforce as gf
from graspforce.cli import main
from graspforce.errors import InputError
from graspforce.mujoco import export, grasp_at, load_hand

pytestmark = pytest.mark.mujoco  # MuJoCo loads, exports or simulates in every test


@pytest.mark.parametrize(
    ("name", "model"), [("tip", "hard"), ("tripod", "soft"), ("cylinder", "hard")]
)
def test_round_trip_of_the_paper_grasps(tmp_path, name, model):
    sc = gf.scenarios.paper_grasp(name, model)
    path = export(sc, tmp_path / f"{name}.xml")
    hand = load_hand(path)
    assert hand.dof == 25 and hand.joint_names == sc.hand.joint_names
    np.testing.assert_array_equal(hand.lower, sc.hand.lower)
    np.testing.assert_array_equal(hand.upper, sc.hand.upper)
    np.testing.assert_array_equal(hand.torque_lower, sc.hand.torque_lower)
    np.testing.assert_array_equal(hand.torque_upper, sc.hand.torque_upper)
    back = grasp_at(hand, sc.q, "object", contacts="sites", keyframe="grasp")
    assert back.model == model and len(back.contacts) == len(sc.contacts)
    assert back.mass == pytest.approx(sc.object.mass)
    for a, b in zip(back.contacts, sc.contacts):
        np.testing.assert_allclose(a.position, b.position, atol=1e-12)
        np.testing.assert_allclose(a.frame, b.frame, atol=1e-12)
        assert a.mu == b.mu and a.torsion == b.torsion
    assert np.max(np.abs(back.problem.jacobian - sc.problem.jacobian)) < 1e-8
    np.testing.assert_allclose(back.grasp.center, sc.grasp.center, atol=1e-12)


def test_export_needs_a_hand_scenario(tmp_path):
    c = [gf.Contact([0, -0.01, 0], [0, 1, 0], 0.5), gf.Contact([0, 0.01, 0], [0, -1, 0], 0.5)]
    with pytest.raises(InputError, match="human hand"):
        export(gf.ForceProblem(gf.Grasp(c)), tmp_path / "x.xml")
    assert not (tmp_path / "x.xml").exists()


def test_cli_export(tmp_path, capsys):
    out = tmp_path / "tip.xml"
    assert main(["export", "tip", "--mjcf", str(out)]) == 0
    assert load_hand(str(out)).dof == 25
    assert main(["export", "tip", "--mjcf", str(tmp_path / "tip.txt")]) == 2
    assert main(["export", "examples/antipodal.yaml", "--mjcf", str(out)]) == 2
    assert "without a hand" in capsys.readouterr().err

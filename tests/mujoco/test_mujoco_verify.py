"""graspforce.verify: MuJoCo holds the optimal forces with a 5 % squeeze, not at half."""

from __future__ import annotations

import json

import numpy as np
import pytest

import graspforce as gf
from _mj_models import pinch, pinch_with_pair
from graspforce.cli import main
from graspforce.errors import InputError
from graspforce.mujoco import grasp_at, load_hand

pytestmark = pytest.mark.mujoco  # MuJoCo loads, exports or simulates in every test

FAST = {"duration": 0.25}


def _pinch_problem(mu=0.5, mass=0.2):
    """Closed form: two opposed contacts, weight along the faces: l_n = m g / (2 mu)."""
    c = [gf.Contact([-0.02, 0, 0], [1, 0, 0], mu), gf.Contact([0.02, 0, 0], [-1, 0, 0], mu)]
    return gf.ForceProblem(gf.Grasp(c)), np.array([0, 0, -mass * 9.81, 0, 0, 0])


def test_closed_form_pinch_with_pads():
    problem, w = _pinch_problem()
    sol = gf.solve(problem, w)
    np.testing.assert_allclose(sol.normal_forces, 0.2 * 9.81 / (2 * 0.5), rtol=1e-6)
    held = gf.verify(problem, sol, squeeze=1.05, hold_factor=False, **FAST)
    assert held.held and held.mode == "pads" and held.drift_mm < 0.1
    for c in held.contacts:  # MuJoCo's normal force is the prescribed one
        assert c.simulated[0] == pytest.approx(c.prescribed[0], rel=1e-3)
        assert c.prescribed[0] == pytest.approx(1.05 * 1.962, rel=1e-6)
    slips = gf.verify(problem, sol, squeeze=0.5, hold_factor=False, **FAST)
    assert not slips.held and slips.drift_mm > 2.0


def test_hold_factor_of_the_pinch_is_one():
    problem, w = _pinch_problem()
    res = gf.verify(problem, gf.solve(problem, w), **FAST)
    # the optimum sits on the slip boundary: anything below k = 1 slips
    assert 0.97 <= res.hold_factor <= 1.0 + 0.01


def test_closed_form_pinch_with_a_mjcf_hand(tmp_path):
    hand = load_hand(pinch(tmp_path, mu=0.5))
    sc = grasp_at(hand, [0.02, 0.02], "box")
    sol = gf.solve(sc.problem, sc.weight)
    np.testing.assert_allclose(sol.normal_forces, 0.2 * 9.81 / (2 * 0.5), rtol=1e-6)
    np.testing.assert_allclose(sc.joint_torques(sol), sol.normal_forces, rtol=1e-9)  # slides
    res = gf.verify(sc, sol, squeeze=1.05, hold_factor=False, mode="torques", **FAST)
    assert res.held and res.mode == "hand"
    assert not gf.verify(sc, sol, squeeze=0.5, hold_factor=False, mode="torques", **FAST).held


def test_paper_tripod_held_with_margin_slips_at_half():
    sc = gf.scenarios.paper_grasp("tripod", "hard")
    sol = gf.solve(sc.problem, sc.weight)
    res = gf.verify(sc, sol, squeeze=1.05, hold_factor=False, **FAST)
    assert res.held and res.mode == "hand", res.summary()
    for c in res.contacts:  # the joint torques produce the planned forces
        np.testing.assert_allclose(c.simulated, c.prescribed, atol=0.05 * 7.0)
    assert not gf.verify(sc, sol, squeeze=0.5, hold_factor=False, **FAST).held


def test_soft_contacts_hold_torsion():
    sc = gf.scenarios.paper_grasp("tripod", "soft")
    sol = gf.solve(sc.problem, sc.weight)
    res = gf.verify(sc, sol, squeeze=1.05, hold_factor=False, pads=True, **FAST)
    assert res.held and all(len(c.simulated) == 4 for c in res.contacts)


def test_verify_bad_input():
    problem, w = _pinch_problem()
    sol = gf.solve(problem, w)
    with pytest.raises(InputError, match="unknown verify settings"):
        gf.verify(problem, sol, speed=3)
    with pytest.raises(InputError, match="duration must be finite"):
        gf.verify(problem, sol, duration=-1)
    with pytest.raises(InputError, match="squeeze"):
        gf.verify(problem, sol, squeeze=float("nan"))
    with pytest.raises(InputError, match="must be a number"):
        gf.verify(problem, sol, duration="long")
    with pytest.raises(InputError, match="at most"):
        gf.verify(problem, sol, duration=1e6)  # bounded time
    with pytest.raises(InputError, match="Solution"):
        gf.verify(problem, "forces")
    other, _ = _pinch_problem()
    three = gf.ForceProblem(gf.Grasp([*other.grasp.contacts, other.grasp.contacts[0]]))
    with pytest.raises(InputError, match="not a solution of this problem"):
        gf.verify(three, sol)
    infeasible = gf.solve(problem, [0, 0, 0, 5.0, 0, 0])  # about the contact line
    assert not infeasible.found
    with pytest.raises(InputError, match="no forces"):
        gf.verify(problem, infeasible)


def test_cli_verify(tmp_path, capsys):
    assert main(["verify", "tripod", "--no-hold-factor", "--duration", "0.25"]) == 0
    assert "held" in capsys.readouterr().out
    args = ["verify", "tripod", "--squeeze", "0.5", "--no-hold-factor", "--duration", "0.25"]
    assert main(args) == 1
    capsys.readouterr()
    assert main(["verify", "examples/antipodal.yaml", "--json", "--duration", "0.25"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["held"] and out["mode"] == "pads" and out["hold_factor"] > 0.9


def test_cli_verify_mjcf_scene_and_bad_input(tmp_path, capsys):
    scene = "examples/hands/gripper3_box.xml"
    assert (
        main(
            [
                "verify",
                scene,
                "--object",
                "object",
                "--mode",
                "torques",
                "--no-hold-factor",
                "--duration",
                "0.25",
            ]
        )
        == 0
    )
    capsys.readouterr()
    bad = tmp_path / "bad.xml"
    bad.write_text("<mujoco><worldbody><body>")
    for argv in (
        ["verify", str(bad), "--object", "object"],
        ["verify", scene],  # no --object
        ["verify", scene, "--object", "cup"],  # missing body
        ["verify", scene, "--object", "object", "--keyframe", "nope"],
        ["verify", "tripod", "--squeeze", "nan"],
        ["verify", "tripod", "--duration", "-1"],
        ["verify", scene, "--object", "object", "--posture", "0.1,0.2"],  # wrong length
        ["verify", scene, "--object", "object", "--posture", "a,b"],
        ["verify", pinch(tmp_path), "--object", "ghost"],  # an object without mass
    ):
        assert main(argv) == 2, argv
        err = capsys.readouterr().err
        assert "error:" in err and "Traceback" not in err
    assert (
        main(
            [
                "verify",
                pinch(tmp_path),
                "--object",
                "box",
                "--posture",
                "0.02,0.02",
                "--mode",
                "torques",
                "--no-hold-factor",
                "--duration",
                "0.2",
            ]
        )
        == 0
    )


def test_model_geometry_and_a_bare_mjmodel(tmp_path):
    hand = load_hand(pinch(tmp_path, mu=0.5))
    sc = grasp_at(hand, [0.02, 0.02], "box")
    sol = gf.solve(sc.problem, sc.weight)
    res = gf.verify(sc, sol, geometry="model", hold_factor=False, mode="torques", **FAST)
    assert res.held and res.settings["geometry"] == "model"
    bare = grasp_at(load_hand(hand.model), [0.02, 0.02], "box")  # no file: its own geoms
    res = gf.verify(
        bare, gf.solve(bare.problem, bare.weight), hold_factor=False, mode="torques", **FAST
    )
    assert res.held and res.settings["geometry"] == "model"
    assert (
        gf.verify(sc, sol, hold_factor=False, mode="torques", **FAST).settings["geometry"] == "pads"
    )


def test_hand_hand_pairs_do_not_act_unless_asked(tmp_path):
    """An explicit <pair> between two hand geoms bypasses MuJoCo's contype filter: left in,
    it pushes the left pad off the box (the plan slips); the check leaves it out by default."""
    hand = load_hand(pinch_with_pair(tmp_path))
    sc = grasp_at(hand, [0.02, 0.02], "box")
    sol = gf.solve(sc.problem, sc.weight)
    res = gf.verify(sc, sol, hold_factor=False, mode="torques", **FAST)
    assert res.held, res.summary()
    for c in res.contacts:
        np.testing.assert_allclose(c.simulated, c.prescribed, rtol=1e-3, atol=1e-6)
    kept = gf.verify(sc, sol, hold_factor=False, model_pairs=True, mode="torques", **FAST)
    assert not kept.held, kept.summary()
    bare = grasp_at(load_hand(hand.model), [0.02, 0.02], "box")  # compiled: pairs stay
    with pytest.raises(InputError, match="explicit <pair>"):
        gf.verify(
            bare, gf.solve(bare.problem, bare.weight), hold_factor=False, mode="torques", **FAST
        )

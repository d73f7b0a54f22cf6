"""The MJCF commands: ``graspforce controls MODEL.xml --object BODY`` and ``graspforce verify``
in its default own-model mode (exit codes 0/1/2 and what they print), on pinches of our own."""

from __future__ import annotations

import json

import numpy as np
import pytest

from _mj_models import pinch_xml
from graspforce.cli import main

pytestmark = pytest.mark.mujoco  # MuJoCo loads and simulates in every test


def _scene(tmp_path, *, mass=0.05, noslip=True, name="pinch.xml"):
    """The pinch (two motor-driven slide pads) closed on its cube: the pads 0.1 mm into it in
    the keyframe "grasp" (the CLI's default posture); ``noslip``: MuJoCo's no-slip solver and
    elliptic cones (its default soft friction creeps tens of mm in 0.4 s on these light pads,
    and the cube is dropped)."""
    path = tmp_path / name
    path.write_text(pinch_xml(mass=mass, noslip=noslip, grasp_key=True))
    return str(path)


def test_controls_prints_each_actuators_control(tmp_path, capsys):
    assert main(["controls", _scene(tmp_path), "--object", "box"]) == 0
    out = capsys.readouterr().out
    assert "2 contacts" in out and "ctrlrange [-1, 1]" in out and "ctrlrange [-10, 10]" in out
    assert main(["controls", _scene(tmp_path), "--object", "box", "--json"]) == 0
    ctrl = list(json.loads(capsys.readouterr().out)["controls"].values())
    # each pad squeezes m g / (2 mu) = 0.4905 N: the left motor (gear 2) at half of it
    n = 0.05 * 9.81 / (2 * 0.5)
    np.testing.assert_allclose(ctrl, [n / 2, n], rtol=1e-6)


def test_controls_follow_gravity(tmp_path, capsys):
    assert main(["controls", _scene(tmp_path), "--object", "box", "--gravity", "0,0,-19.62",
                 "--json"]) == 0  # fmt: skip
    ctrl = list(json.loads(capsys.readouterr().out)["controls"].values())
    np.testing.assert_allclose(ctrl[1], 0.05 * 19.62 / (2 * 0.5), rtol=1e-6)


def test_controls_infeasible_load_exits_1(tmp_path, capsys):
    # 0.5 kg needs 4.9 N per pad; the left motor makes at most gear x ctrl = 2 N
    assert main(["controls", _scene(tmp_path, mass=0.5), "--object", "box"]) == 1
    assert "found no forces (infeasible); no controls" in capsys.readouterr().out


def test_controls_bad_input_exits_2(tmp_path, capsys):
    assert main(["controls", _scene(tmp_path)]) == 2
    assert "needs --object BODY" in capsys.readouterr().err
    assert main(["controls", _scene(tmp_path), "--object", "nothing"]) == 2
    assert "no body named 'nothing'" in capsys.readouterr().err
    assert main(["controls", _scene(tmp_path), "--object", "box", "--gravity", "0,0"]) == 2
    assert "gravity must be 3" in capsys.readouterr().err


def test_verify_own_model_holds_exit_0(tmp_path, capsys):
    args = ["verify", _scene(tmp_path), "--object", "box", "--no-hold-factor", "--json"]
    assert main(args) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["mode"] == "own" and res["held"] and res["squeeze"] == 1.0
    assert res["drift_mm"] < 2.0 and res["settings"]["clipped"] == []
    # MuJoCo's contact forces beside the plan's: the normal forces agree within 5 %
    for c in res["contacts"]:
        assert c["simulated"][0] == pytest.approx(c["prescribed"][0], rel=0.05)


def test_verify_own_model_that_drops_exits_1(tmp_path, capsys):
    path = _scene(tmp_path, noslip=False)  # MuJoCo's default soft friction: the cube creeps out
    assert main(["verify", path, "--object", "box", "--no-hold-factor"]) == 1
    out = capsys.readouterr().out
    assert "SLIPS" in out and "(own)" in out
    # the torque-driven hand check of the same plan (noslip, stiff contacts) holds
    assert main(["verify", path, "--object", "box", "--no-hold-factor", "--mode", "torques"]) == 0


def test_verify_infeasible_and_bad_input(tmp_path, capsys):
    assert main(["verify", _scene(tmp_path, mass=0.5), "--object", "box"]) == 1
    assert "nothing to verify" in capsys.readouterr().out
    with pytest.raises(SystemExit) as e:  # argparse's own exit for a bad choice
        main(["verify", _scene(tmp_path), "--object", "box", "--mode", "fast"])
    assert e.value.code == 2 and "invalid choice: 'fast'" in capsys.readouterr().err
    assert main(["verify", _scene(tmp_path), "--object", "box", "--keyframe", "open"]) == 2
    assert "no keyframe named 'open'" in capsys.readouterr().err


def test_friction_safety_plans_inside_the_cone(tmp_path, capsys):
    """--friction-safety ETA plans with mu/ETA: each pad squeezes ETA times harder (m g/(2 mu/ETA));
    a value below 1 is refused with exit 2."""
    scene = _scene(tmp_path)
    assert main(["controls", scene, "--object", "box", "--friction-safety", "1.5", "--json"]) == 0
    ctrl = list(json.loads(capsys.readouterr().out)["controls"].values())
    n = 1.5 * 0.05 * 9.81 / (2 * 0.5)
    np.testing.assert_allclose(ctrl, [n / 2, n], rtol=1e-6)
    assert main(["verify", scene, "--object", "box", "--friction-safety", "0.5"]) == 2
    assert "friction_safety (eta) must be" in capsys.readouterr().err


def test_a_posture_off_the_object_says_which_options_place_the_hand(tmp_path, capsys):
    """The pads 5 mm off the cube: the error names the posture's source and the command
    line's own options (not grasp_at's keywords); --distance takes the pads as contacts."""
    scene, off = _scene(tmp_path), ["--posture", "0.015,0.015"]
    assert main(["controls", scene, "--object", "box", *off]) == 2
    err = capsys.readouterr().err
    assert "does not touch 'box' at the --posture given" in err
    assert "--keyframe NAME" in err and "--distance METRES" in err and "contacts=" not in err
    assert main(["verify", scene, "--object", "box", *off, "--no-hold-factor"]) == 2
    assert "does not touch 'box'" in capsys.readouterr().err
    assert main(["controls", scene, "--object", "box", *off, "--distance", "0.01"]) == 0
    assert "2 contacts" in capsys.readouterr().out
    assert main(["controls", scene, "--object", "box", *off, "--distance", "nan"]) == 2
    assert "--distance must be a finite gap >= 0 [m], got nan" in capsys.readouterr().err

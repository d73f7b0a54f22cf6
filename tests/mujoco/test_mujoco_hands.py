"""Hands users have, read as their MJCF describes them: actuation at a posture, Shadow on its
block through its own servos, Adroit's ball as an object (third-party assets skip cleanly)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import graspforce as gf
from _mj_models import joint_chain_xml, tendon_finger_xml
from _shadow import gymnasium_assets, shadow_on_block, shadow_scenario
from graspforce.errors import InputError
from graspforce.mujoco import grasp_at, load_hand
from graspforce.mujoco.actuators import read_actuation

pytestmark = pytest.mark.mujoco  # MuJoCo loads and simulates in every test
mujoco = pytest.importorskip("mujoco")


def _assets():
    assets = gymnasium_assets()
    if assets is None:
        pytest.skip("gymnasium-robotics (the Shadow and Adroit MJCF assets) is not installed")
    return assets


SERVOS = joint_chain_xml(
    [("j1", {}), ("j2", {}), ("j3", {})],
    [("position", {"joint": "j1", "kp": 5, "ctrlrange": [-0.5, 1], "forcerange": [-2, 2]}),
     ("general", {"joint": "j2", "ctrlrange": [-0.5, 1], "biastype": "affine", "gainprm": 10,
                  "biasprm": [0, -10, 0]}),
     ("motor", {"joint": "j3", "gear": 2, "ctrlrange": [-1, 3]})],
)  # fmt: skip


def test_servo_and_motor_bounds_by_hand_arithmetic():
    hand = load_hand(mujoco.MjModel.from_xml_string(SERVOS))
    q = np.array([0.3, 0.2, 0.1])
    ha = read_actuation(hand, hand.data(q), hand_weight=False)
    act = ha.actuation
    # j1: u in [5 (-0.5 - 0.3), 5 (1 - 0.3)] = [-4, 3.5], within forcerange [-2, 2]
    # j2: u in [10 (-0.5 - 0.2), 10 (1 - 0.2)] = [-7, 8]; j3: u = gain ctrl in [-1, 3]
    np.testing.assert_allclose(act.lower, [-2, -7, -1])
    np.testing.assert_allclose(act.upper, [2, 8, 3])
    np.testing.assert_allclose(act.matrix, np.diag([1, 1, 2]))  # gear in the moment
    # controls: servo ctrl = q + u / kp, motor ctrl = u / gain
    np.testing.assert_allclose(ha.controls([1.0, -3.0, 2.0]), [0.3 + 0.2, 0.2 - 0.3, 2.0])
    with pytest.raises(InputError, match="outside its ctrlrange"):
        ha.controls([0.0, 0.0, 4.0])


#: one tendon over two hinges (moment arms 10 and 20 mm), a spring on the distal one
GRIPPER = tendon_finger_xml((0.01, 0.02), gear=1, ctrlrange=(0, 50), limits=(-2, 2),
                            spring=(0.4, 0.1))  # fmt: skip


def test_underactuated_tendon_gripper_with_a_spring():
    hand = load_hand(mujoco.MjModel.from_xml_string(GRIPPER))
    q = np.array([0.3, 0.5])
    ha = read_actuation(hand, hand.data(q), hand_weight=False)
    act = ha.actuation
    assert (act.n_actuators, act.n_couplings, act.n_unreachable) == (1, 0, 1)
    np.testing.assert_allclose(act.matrix[:, 0], [0.01, 0.02])  # moment arms [m]
    np.testing.assert_allclose(act.offset, [0.0, -0.4 * (0.5 - 0.1)])  # the spring [N m]
    np.testing.assert_allclose([act.lower[0], act.upper[0]], [0, 50])
    # a torque the tendon makes, plus the spring: u recovered, no unreachable part
    tau = act.matrix[:, 0] * 7.0 + act.offset
    np.testing.assert_allclose(act.actuator_forces(tau), [7.0])


def _docs_gripper():
    """The docs' tendon gripper (docs/hands/make_figures.py: one tendon motor per two-hinge
    finger, a distal spring, a 50 g box) closed by 12 N per tendon in MuJoCo and left to
    settle: its hand, posture and box pose."""
    import importlib.util

    from _paths import ROOT

    spec = importlib.util.spec_from_file_location("_figs", ROOT / "docs/hands/make_figures.py")
    figs = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(figs)
    return figs.settled_tendon_gripper()


def test_underactuated_gripper_at_the_posture_mujoco_settled_to():
    """The settled posture is a hair off the symmetry (the fingers 0.3 mrad apart): the
    exact mechanism rows admit no force, a 1e-5 N m tolerance admits the tension that
    closed it (12 N) and MuJoCo holds the box with it."""
    hand, q, pose = _docs_gripper()
    assert abs(q[0] - q[2]) > 1e-5 or abs(q[1] - q[3]) > 1e-5  # really off the symmetry
    exact = grasp_at(hand, q, "box", object_pose=pose)
    assert gf.solve(exact.problem, exact.weight).status == "infeasible"
    sc = grasp_at(hand, q, "box", object_pose=pose, mechanism_tolerance=1e-5)
    assert sc.actuation.tolerance == 1e-5
    sol = gf.solve(sc.problem, sc.weight)
    assert sol.status == "optimal" and sol.certificate.holds
    np.testing.assert_allclose(sol.actuator_forces, [12.0, 12.0], rtol=1e-3)
    res = gf.verify(sc, sol, hold_factor=False)
    assert res.held, res.summary()
    with pytest.raises(InputError, match="tolerance"):
        grasp_at(hand, q, "box", object_pose=pose, mechanism_tolerance=-1.0)


def test_adroit_ball_is_an_object():
    path = _assets() / "adroit_hand" / "adroit_relocate.xml"
    hand = load_hand(str(path))
    assert not any(n.startswith("OBJ") for n in hand.joint_names)  # the ball's six joints
    assert hand.dof == 30
    q = hand.model.qpos0[hand.qpos_adr]
    sc = grasp_at(hand, q, "Object", contacts=[("ffdistal", [0, 0, 0.01], [0, -1, 0])], mu=1.0)
    assert sc.object_name == "Object" and sc.actuation.n_actuators == 30
    arm = load_hand(str(path), base="forearm")  # the arm's six joints fixed
    assert arm.dof == 24 and "ARTx" not in arm.joint_names


GRAVITIES = [(0, 0, -9.81), (0, 0, 9.81), (9.81, 0, 0), (-9.81, 0, 0), (0, 9.81, 0), (0, -9.81, 0)]


@pytest.fixture(scope="module")
def shadow_closed():
    """Shadow's fingers closed on the block by its own servos in plain MuJoCo (palm up)."""
    return shadow_on_block(_assets())


def _shadow_scene(shadow_closed, gravity):
    path, m, d = shadow_closed
    return shadow_scenario(load_hand(path), d, gravity), m, d


def test_shadow_contacts_are_mujocos(shadow_closed):
    sc, m, d = _shadow_scene(shadow_closed, GRAVITIES[0])
    obj = m.body("object").id
    theirs = sorted(
        (int(c.geom1), int(c.geom2)) for c in d.contact[: d.ncon]
        if obj in (m.geom_bodyid[c.geom1], m.geom_bodyid[c.geom2])
    )  # fmt: skip
    ours = sorted(tuple(sorted((h, o))) for h, o, _, _ in sc.contact_geoms)
    assert ours == [tuple(sorted(p)) for p in theirs]
    assert sc.hand.dof == 24 and sc.actuation.n_couplings == 4  # the J1c tendons
    assert not sc.hand_actuation.passive


# Under +z and +y gravity the plan is optimal but MuJoCo drops the block (drift ~100 mm).
# Measured causes (session report): the grasp is statically indeterminate (the palm's 8
# contact rows act on 2 wrist joints, the thumb's proximal contact's 4 rows on 2 joints), so
# the actuators fix J^T lambda but not lambda; MuJoCo's compliance picks another lambda.  With
# the block held fixed and the actuators making exactly the plan's u (controls recomputed
# every step), the contacts settle to a net force on the block of (0.20, 0.26, 0.18) N under
# +z and (-0.03, 0.69, 0.01) N under +y, against its 0.70 N weight: released, it goes.  Not
# the friction cone (elliptic cones, friction_safety 1.73, no-slip: still dropped), not the
# servos' compliance (force-source controls, the closed loop mujoco.hold: still dropped); the
# fixture's closing servos themselves drop the block when closed under +z or +y gravity.  A
# Powell search over all 20 controls finds, under +z, controls that pass the 0.4 s check but
# slip away within 2 s, and none over a 2 s window (docs/hands/shadow.md): no hold to offer.
_DROPS = {(0, 0, 9.81), (0, 9.81, 0)}


@pytest.mark.parametrize(
    "gravity",
    [
        pytest.param(
            g, marks=pytest.mark.xfail(strict=True, reason="drops: indeterminate grasp, see above")
        )
        if g in _DROPS
        else g
        for g in GRAVITIES
    ],
)
def test_shadow_optimal_answers_hold_through_its_own_actuators(shadow_closed, gravity):
    sc, _, _ = _shadow_scene(shadow_closed, gravity)
    sol = gf.solve(sc.problem, sc.weight)
    if not sol.found:
        assert sol.status == "infeasible"
        return
    # the problem is on the joint Jacobian: joint torques, and u from the actuation
    np.testing.assert_allclose(sol.joint_torques, sc.joint_torques(sol))
    np.testing.assert_allclose(sol.actuator_forces, sc.actuator_forces(sol))
    ctrl = sc.controls(sol)  # within every ctrlrange, or an error
    m = sc.hand.model
    assert np.all(ctrl >= m.actuator_ctrlrange[:, 0] - 1e-9)
    res = gf.verify(sc, sol, hold_factor=False)
    assert res.mode == "own" and not res.settings["clipped"]
    assert res.held, res.summary()


def test_shadow_grasp_is_statically_indeterminate_and_says_so(shadow_closed):
    """The palm's two contacts (8 rows) on 2 wrist joints and the thumb's proximal contact
    (4 rows) on 2 joints leave internal forces no actuator sees: adding one to the plan
    changes no actuator force, so the controls cannot fix it; describe and verify say so,
    without a warning (most hands that touch with the palm are indeterminate: a warning on
    every grasp_at would be noise)."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sc, _, _ = _shadow_scene(shadow_closed, GRAVITIES[0])
    D = sc.indeterminate
    assert D.shape[1] > 0
    np.testing.assert_allclose(D.T @ D, np.eye(D.shape[1]), atol=1e-12)
    np.testing.assert_allclose(sc.problem.G @ D, 0, atol=1e-12)
    sol = gf.solve(sc.problem, sc.weight)
    other = sol.lam + 0.05 * D[:, 0]  # the same load, the same actuator forces
    np.testing.assert_allclose(sc.problem.G @ other, sc.problem.G @ sol.lam, atol=1e-12)
    act = sc.actuation
    np.testing.assert_allclose(
        act.actuator_forces(sc.joint_jacobian.T @ other), sc.actuator_forces(sol), atol=1e-12
    )
    assert "statically indeterminate" in sc.describe()
    res = gf.verify(sc, sol, hold_factor=False, duration=0.1)
    assert res.indeterminate == D.shape[1] and "indeterminate" in res.summary()

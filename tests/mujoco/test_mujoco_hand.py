"""graspforce.mujoco: loading hands, torque limits, Jacobians, contacts at a posture."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import graspforce as gf
import graspforce.objects
from _extras import optional
from _mj_models import arm_xml, joint_chain_xml, pinch, tendon_finger_xml
from graspforce.errors import DimensionError, InputError, MissingExtraError
from graspforce.mujoco import grasp_at, load_hand

mujoco = optional("mujoco")  # or a stand-in that fails on use (tests/_extras.py)

EXAMPLES = "examples/hands"


def _model(xml: str):
    return mujoco.MjModel.from_xml_string(xml)


# -- Jacobians against finite differences -------------------------------------------------
def _fd_rows(hand, q, body, lp, ln, soft, h=1e-6):
    """Finite differences of the contact position (in the frame at q) and of the rotation
    about the normal, over every joint."""
    d0 = hand.data(q)
    r0 = np.asarray(d0.xmat[body]).reshape(3, 3)
    n = r0 @ ln
    sc = []
    for j in range(hand.dof):
        dq = np.zeros(hand.dof)
        dq[j] = h
        dp, dm = hand.data(q + dq), hand.data(q - dq)
        pp = dp.xpos[body] + dp.xmat[body].reshape(3, 3) @ lp
        pm = dm.xpos[body] + dm.xmat[body].reshape(3, 3) @ lp
        col = list((pp - pm) / (2 * h))
        if soft:  # angular velocity about n from the rotation difference
            rd = dp.xmat[body].reshape(3, 3) @ dm.xmat[body].reshape(3, 3).T
            w = np.array([rd[2, 1] - rd[1, 2], rd[0, 2] - rd[2, 0], rd[1, 0] - rd[0, 1]]) / 2
            col.append(n @ w / (2 * h))
        sc.append(col)
    return np.array(sc).T, n


@pytest.mark.mujoco
@pytest.mark.parametrize("soft", [False, True])
def test_jacobian_matches_finite_differences(tmp_path, soft):
    path = tmp_path / "arm.xml"
    path.write_text(arm_xml())
    hand = load_hand(str(path))
    assert hand.joint_names == ["abd", "j1", "j2", "s"] and hand.kinds[-1] == "slide"
    rng = np.random.default_rng(3)
    lp, ln = np.array([0.004, 0.001, 0.03]), np.array([1.0, 0.2, 0.1])
    ln = ln / np.linalg.norm(ln)
    for _ in range(3):
        q = rng.uniform([-0.8, -1.5, -1.5, -0.008], [0.8, 1.5, 1.5, 0.008])
        sc = grasp_at(
            hand,
            q,
            "object",
            contacts=[("l2", lp, ln)],
            mu=0.5,
            model="soft" if soft else "hard",
            torsion=0.002 if soft else None,
        )
        fd, n = _fd_rows(hand, q, hand.body_id("l2"), lp, ln, soft)
        r = sc.contacts[0].frame
        np.testing.assert_allclose(r[:, 0], n, atol=1e-12)
        expect = r.T @ fd[:3]
        if soft:
            expect = np.vstack([expect, fd[3:]])
        np.testing.assert_allclose(sc.problem.jacobian, expect, atol=1e-7)


@pytest.mark.mujoco
def test_example_hand_jacobians_finite_differences():
    hand = load_hand(f"{EXAMPLES}/hand16_box.xml")
    assert hand.dof == 16 and hand.actuation == "joint"
    q = hand.model.key_qpos[0][hand.qpos_adr]
    sc = grasp_at(hand, q, "object", keyframe="grasp")
    assert len(sc.contacts) == 4
    for i, (b, lp, c) in enumerate(zip(sc.contact_bodies, sc.contact_local, sc.contacts)):
        d = hand.data(q, qpos0=sc.qpos)
        ln = np.asarray(d.xmat[b]).reshape(3, 3).T @ c.normal
        fd, _ = _fd_rows(hand, q, b, lp, ln, False)
        np.testing.assert_allclose(
            sc.problem.jacobian[3 * i : 3 * i + 3], c.frame.T @ fd, atol=1e-7
        )


# -- torque limits ------------------------------------------------------------------------
LIMITS = joint_chain_xml(
    [("motor_gear", {}), ("motor_force", {}), ("servo", {}),
     ("clipped", {"actuatorfrcrange": [-0.5, 0.25]}), ("passive", {}), ("servo_limited", {})],
    [("motor", {"joint": "motor_gear", "gear": 3, "ctrlrange": [-1, 2]}),
     ("motor", {"joint": "motor_force", "gear": 2, "ctrlrange": [-10, 10],
                "forcerange": [-1.5, 1]}),
     ("position", {"joint": "servo", "kp": 5}),
     ("motor", {"joint": "clipped", "ctrlrange": [-4, 4]}),
     ("motor", {"joint": "clipped", "gear": -1, "ctrlrange": [0, 1]}),
     ("position", {"joint": "servo_limited", "kp": 5, "forcerange": [-0.7, 0.7]})],
)  # fmt: skip


@pytest.mark.mujoco
def test_torque_limits_from_actuators():
    hand = load_hand(_model(LIMITS))
    assert hand.actuation == "joint"
    lo, hi = hand.torque_lower, hand.torque_upper
    assert (lo[0], hi[0]) == (-3.0, 6.0)  # gear x ctrlrange
    assert (lo[1], hi[1]) == (-3.0, 2.0)  # gear x forcerange (tighter than ctrl)
    assert lo[2] == -np.inf and hi[2] == np.inf  # a servo without forcerange
    # two motors add to [-5, 4]; the joint's actuatorfrcrange clips to [-0.5, 0.25]
    assert (lo[3], hi[3]) == (-0.5, 0.25)
    assert (lo[4], hi[4]) == (0.0, 0.0)  # no actuator: passive
    assert (lo[5], hi[5]) == (-0.7, 0.7)


@pytest.mark.mujoco
def test_no_actuators_means_unlimited(tmp_path):
    path = tmp_path / "arm.xml"
    path.write_text(arm_xml())
    hand = load_hand(str(path))
    assert hand.actuation == "none" and np.all(np.isinf(hand.torque_upper))


def _coupled(joint_motor=None) -> str:
    """A tendon (coefficients 1 and 0.5, gear 2) over two hinges; maybe a motor on jb too."""
    return tendon_finger_xml((1, 0.5), gear=2, ctrlrange=(-1, 1), joint_motor=joint_motor,
                             obj=True)  # fmt: skip


@pytest.mark.mujoco
def test_coupled_actuation_uses_the_actuator_jacobian():
    hand = load_hand(_model(_coupled(joint_motor=(-0.3, 0.3))))
    assert hand.actuation == "coupled"
    np.testing.assert_allclose(hand.torque_lower, [-1, -0.3])  # actuator space, no gear
    q = np.array([0.3, 0.4])
    sc = grasp_at(hand, q, "object", contacts=[("b", [0, 0, 0.05], [1, 0, 0])], mu=0.5)
    mom = np.array([[2.0, 1.0], [0.0, 1.0]])  # tendon gear x coef; the joint motor
    np.testing.assert_allclose(hand.moment_matrix(hand.data(q)), mom, atol=1e-12)
    # the problem's Jacobian is the joint Jacobian (tau = J^T lambda); its actuator rows
    # f = J_u^T lambda satisfy M^T f = J^T lambda for any lambda
    np.testing.assert_array_equal(sc.problem.jacobian, sc.joint_jacobian)
    rows = sc.problem.limit_rows
    lam = np.array([1.0, 0.2, -0.3])
    f = rows.matrix[:, rows.actuators].T @ lam
    np.testing.assert_allclose(mom.T @ f, sc.joint_jacobian.T @ lam, atol=1e-12)


@pytest.mark.mujoco
def test_underactuated_tendon_hand_has_an_equality_row():
    hand = load_hand(_model(_coupled()))
    q = np.array([0.3, 0.4])
    sc = grasp_at(hand, q, "object", contacts=[("b", [0, 0, 0.05], [1, 0, 0])], mu=0.5)
    act = sc.actuation
    assert (act.n_actuators, act.n_couplings, act.n_unreachable) == (1, 0, 1)
    np.testing.assert_allclose(act.matrix[:, 0], [2.0, 1.0])  # tendon gear x coefs


# -- contacts found at a posture --------------------------------------------------------------
@pytest.mark.mujoco
@pytest.mark.parametrize("condim", [3, 4])
def test_contacts_found_match_hand_computed(tmp_path, condim):
    hand = load_hand(pinch(tmp_path, mu=0.7, mut=0.003, condim=condim))
    # pads (radius 10 mm) at x = -0.05 + q_l and 0.05 - q_r touch the cube (half 20 mm)
    sc = grasp_at(hand, [0.02, 0.02], "box")
    assert len(sc.contacts) == 2 and sc.mass == pytest.approx(0.2)
    by_x = sorted(sc.contacts, key=lambda c: c.position[0])
    np.testing.assert_allclose(by_x[0].position, [-0.02, 0, 0], atol=1e-9)
    np.testing.assert_allclose(by_x[0].normal, [1, 0, 0], atol=1e-9)  # into the object
    np.testing.assert_allclose(by_x[1].normal, [-1, 0, 0], atol=1e-9)
    assert all(c.mu == pytest.approx(0.7) for c in sc.contacts)  # the pair's larger friction
    if condim == 4:
        assert all(c.model == "soft" and c.torsion == pytest.approx(0.003) for c in sc.contacts)
    else:
        assert all(c.model == "hard" for c in sc.contacts)
    np.testing.assert_allclose(sc.weight, [0, 0, -0.2 * 9.81, 0, 0, 0])
    np.testing.assert_allclose(sc.grasp.center, [0, 0, 0], atol=1e-12)
    # slides: the pad moves along +x (left) and -x (right): rows n^T axis = 1
    left = [b for b in sc.contact_bodies].index(hand.body_id("left"))
    assert sc.joint_jacobian[3 * left, 0] == pytest.approx(1.0)


@pytest.mark.mujoco
def test_object_pose_moves_the_contacts(tmp_path):
    hand = load_hand(pinch(tmp_path))
    sc = grasp_at(hand, [0.02, 0.02], "box", object_pose=[0, 0, 0.005, 1, 0, 0, 0])
    for c in sc.contacts:  # the pads stay at z = 0; the contact is where they touch
        assert abs(c.position[2]) < 1e-9
    assert sc.grasp.center[2] == pytest.approx(0.005)


# -- bad input --------------------------------------------------------------------------
@pytest.mark.mujoco
def test_bad_model_file(tmp_path):
    bad = tmp_path / "bad.xml"
    bad.write_text("<mujoco><worldbody><body><geom type='sphere'/></body></worldbody>")
    with pytest.raises(InputError, match="not a valid MJCF"):
        load_hand(str(bad))
    with pytest.raises(InputError, match="does not exist"):
        load_hand(str(tmp_path / "nope.xml"))
    with pytest.raises(InputError, match="MJCF or URDF"):
        load_hand(42)


@pytest.mark.mujoco
def test_missing_body_wrong_posture_and_massless_object(tmp_path):
    hand = load_hand(pinch(tmp_path))
    with pytest.raises(InputError, match=r"no body named 'cup'.*box"):
        grasp_at(hand, [0.02, 0.02], "cup")
    with pytest.raises(DimensionError, match="2 entries"):
        grasp_at(hand, [0.02, 0.02, 0.0], "box")
    with pytest.raises(InputError, match="outside its limits"):
        grasp_at(hand, [0.2, 0.02], "box")
    with pytest.raises(InputError, match="no mass"):
        grasp_at(hand, [0.02, 0.02], "ghost")
    with pytest.raises(InputError, match="no contact"):
        grasp_at(hand, [0.0, 0.0], "box")
    with pytest.raises(InputError, match="part of the hand"):
        grasp_at(hand, [0.02, 0.02], "left")


@pytest.mark.mujoco
def test_urdf_hand_loads(tmp_path):
    urdf = tmp_path / "finger.urdf"
    urdf.write_text("""<robot name="finger">
  <link name="base"><inertial><mass value="0.1"/><inertia ixx="1e-4" iyy="1e-4" izz="1e-4"
    ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="l1"><inertial><mass value="0.05"/><inertia ixx="1e-5" iyy="1e-5" izz="1e-5"
    ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><sphere radius="0.01"/></geometry></collision></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-1" upper="1.5" effort="2"
    velocity="1"/></joint>
</robot>""")
    hand = load_hand(str(urdf))
    assert hand.joint_names == ["j1"]
    np.testing.assert_allclose([hand.lower[0], hand.upper[0]], [-1, 1.5])


def test_graspforce_imports_without_mujoco():
    code = (
        "import sys; sys.modules['mujoco'] = None\n"
        "import graspforce as gf, graspforce.mujoco as gm\n"
        "from graspforce.errors import MissingExtraError\n"
        "try:\n    gm.load_hand('x.xml')\nexcept MissingExtraError as e:\n"
        "    assert 'graspforce[mujoco]' in str(e) and isinstance(e, ImportError); print('ok')\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.stdout.strip() == "ok", out.stderr
    assert issubclass(MissingExtraError, ImportError)


URDF_PINCH = """<robot name="pinch">
  <link name="base"><inertial><mass value="0.1"/>
    <inertia ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="left"><inertial><mass value="0.01"/>
    <inertia ixx="1e-6" iyy="1e-6" izz="1e-6" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><sphere radius="0.01"/></geometry></collision></link>
  <link name="right"><inertial><mass value="0.01"/>
    <inertia ixx="1e-6" iyy="1e-6" izz="1e-6" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><sphere radius="0.01"/></geometry></collision></link>
  <joint name="l" type="prismatic"><parent link="base"/><child link="left"/>
    <origin xyz="-0.05 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.05" upper="0.05" effort="4" velocity="1"/></joint>
  <joint name="r" type="prismatic"><parent link="base"/><child link="right"/>
    <origin xyz="0.05 0 0"/><axis xyz="-1 0 0"/>
    <limit lower="-0.05" upper="0.05" effort="3" velocity="1"/></joint>
</robot>"""


@pytest.mark.mujoco
def test_urdf_hand_with_an_added_object_is_verified(tmp_path):
    path = tmp_path / "pinch.urdf"
    path.write_text(URDF_PINCH)
    hand = load_hand(str(path))
    assert hand.actuation == "joint"  # URDF effort limits -> the joints' actuatorfrcrange
    np.testing.assert_allclose(hand.torque_upper, [4, 3])
    box = gf.objects.Box.cube(0.04, 0.2)
    sc = grasp_at(hand, [0.02, 0.02], "box", object=box, mu=0.5)
    xs = sorted(c.position[0] for c in sc.contacts)
    np.testing.assert_allclose(xs, [-0.02, 0.02], atol=1e-9)
    assert sc.mass == pytest.approx(0.2)
    sol = gf.solve(sc.problem, sc.weight)
    assert gf.verify(sc, sol, hold_factor=False, mode="torques", duration=0.2).held
    assert not gf.verify(sc, sol, squeeze=0.5, hold_factor=False, mode="torques", duration=0.2).held


@pytest.mark.mujoco
@pytest.mark.parametrize("kind", ["box", "cylinder"])
def test_an_added_object_is_kept_exactly_in_the_rebuilt_model(tmp_path, kind):
    """MjSpec.to_xml writes six significant digits; the text the pads check rebuilds from
    must keep the object's pose, size and mass as given (a pose from a simulation)."""
    import mujoco
    from scipy.spatial.transform import Rotation

    path = tmp_path / "pinch.urdf"
    path.write_text(URDF_PINCH)
    hand = load_hand(str(path))
    R = Rotation.from_rotvec([1e-3 / 3, 0.0, 0.0]).as_matrix()  # about x: the x faces stay
    at = dict(position=[0, 1e-4 / 3, 1e-4 / 7], rotation=R)
    if kind == "box":
        shape = gf.objects.Box([0.04, 0.04 / 3, 0.04 / 7], 0.2 / 3, **at)
        size = shape.half
    else:  # axis along z: the pads touch its side
        shape = gf.objects.Cylinder(0.02, 0.04 / 3, 0.2 / 3, **at)
        size = [0.02, 0.02 / 3]
    sc = grasp_at(hand, [0.02, 0.02], "box", object=shape, mu=0.5)
    with pytest.raises(InputError, match="without the object= body it adds"):
        grasp_at(hand, None, "box", object=shape, qpos=np.zeros(hand.model.nq))
    m = mujoco.MjModel.from_xml_string(sc.hand.xml)
    b = m.body("box").id
    np.testing.assert_array_equal(m.body_pos[b], shape.position)
    geom_size = m.geom_size[m.body_geomadr[b]][: len(size)]
    np.testing.assert_allclose(geom_size, size, rtol=0, atol=1e-18)
    assert m.body_mass[b] == pytest.approx(0.2 / 3, rel=1e-15)
    x, y, z, w = Rotation.from_matrix(R).as_quat()
    np.testing.assert_allclose(m.body_quat[b], [w, x, y, z], rtol=0, atol=1e-15)


@pytest.mark.mujoco
def test_grasp_at_takes_a_simulated_state_whole(tmp_path):
    """qpos=data.qpos after a simulation: the pads' joints and the cube's pose come from it,
    the same scenario as q and object_pose given apart; bad states are refused by name."""
    import mujoco

    from _mj_models import pinch_xml

    path = tmp_path / "pinch.xml"
    path.write_text(pinch_xml(mass=0.05, noslip=True, grasp_key=True))
    m = mujoco.MjModel.from_xml_path(str(path))
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    d.ctrl[:] = [0.3, 0.6]  # squeeze and step: a state from a simulation
    for _ in range(200):
        mujoco.mj_step(m, d)
    state = d.qpos.copy()
    state[4] -= 2e-4  # the cube 0.2 mm lower than the keyframe's: still between the pads
    hand = load_hand(str(path))
    whole = grasp_at(hand, None, "box", qpos=state)
    apart = grasp_at(hand, state[hand.qpos_adr], "box", object_pose=state[2:9])
    np.testing.assert_array_equal(whole.q, apart.q)
    G = whole.problem.grasp.grasp_matrix()  # object_pose's quaternion is renormalised: 1 ulp
    np.testing.assert_allclose(G, apart.problem.grasp.grasp_matrix(), rtol=1e-14, atol=1e-17)
    at_key = grasp_at(hand, state[hand.qpos_adr], "box", keyframe="grasp")
    assert np.abs(G - at_key.problem.grasp.grasp_matrix()).max() > 1e-4  # the moment arms
    with pytest.raises(DimensionError, match=r"data\.qpos\) must have length 9, got length 8"):
        grasp_at(hand, None, "box", qpos=state[:8])
    with pytest.raises(InputError, match="must contain only finite numbers"):
        grasp_at(hand, None, "box", qpos=np.full(9, np.nan))
    with pytest.raises(InputError, match="not both"):
        grasp_at(hand, None, "box", qpos=state, keyframe="grasp")


@pytest.mark.mujoco
def test_robustness_runs_on_a_mujoco_hand_through_its_actuation():
    """A MuJoCo scenario carries its actuation: robustness keeps it at the planned posture and
    holds the Jacobian fixed (no link per contact), and says both."""
    from _paths import ROOT
    from graspforce.robustness import robustness

    sc = grasp_at(load_hand(str(ROOT / "examples/hands/hand16_box.xml")), None, "object",
                  keyframe="grasp")  # fmt: skip
    assert sc.problem.actuation is not None
    res = robustness(sc, samples=64, sigma=0.002, seed=1, workers=1)
    notes = res.cases["notes"].iloc[0]
    assert "hand Jacobian held fixed (no link information)" in notes
    assert "actuation held at the planned posture" in notes
    assert len(res.samples) == 64 and res.samples["grip_status"].eq("Solved").mean() > 0.5

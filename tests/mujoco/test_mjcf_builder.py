"""graspforce.mujoco.builder: exact numbers, MJCF's section order, parts that compile to
what they say; and the committed example hands are build_hands.py's scenes."""

from __future__ import annotations

import importlib.util
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from _paths import EXAMPLES
from graspforce.errors import InputError
from graspforce.mujoco.builder import Mjcf, box, capsule, free_object, hinge, num, slide, sphere

mujoco = pytest.importorskip("mujoco")
pytestmark = pytest.mark.mujoco  # MuJoCo compiles the models of most tests here


def test_numbers_read_back_exactly():
    rng = np.random.default_rng(7)
    x = np.concatenate([rng.normal(size=50) * 10.0 ** rng.integers(-12, 6, 50), [1 / 3, 0.1]])
    np.testing.assert_array_equal(np.array(num(x).split(), dtype=float), x)
    assert num([0.0, -1.0, 2.0, 0.045]) == "0 -1 2 0.045"  # whole numbers as integers
    assert num(-0.0) == "-0" and np.signbit(float(num(-0.0)))
    assert num(np.pi, digits=4) == "3.142"


def test_sections_keep_mjcfs_order_whatever_order_they_are_made_in():
    doc = Mjcf("m", comment="a note")
    doc.key("k", [0.0])
    doc.motor(joint="j", ctrlrange=[-1, 1])
    doc.fixed_tendon("t", [("j", 0.01)])
    doc.exclude("a", "b")
    doc.default(joint={"damping": 0.1})
    doc.default("cls", geom={"rgba": "1 0 0 1"})
    doc.section("compiler").set("angle", "radian")
    root = ET.fromstring(doc.to_xml())  # the comment is dropped by the parser
    tags = [el.tag for el in root]
    assert tags == ["compiler", "default", "worldbody", "contact", "tendon", "actuator",
                    "keyframe"]  # fmt: skip
    assert root.find("default/default").get("class") == "cls"
    assert "<!-- a note -->" in doc.to_xml()
    assert root.find("actuator/motor").attrib == {"joint": "j", "ctrlrange": "-1 1"}  # no Nones
    with pytest.raises(InputError, match="unknown MJCF section 'actuators'; allowed: compiler"):
        doc.section("actuators")


def test_parts_compile_to_what_they_say():
    doc = Mjcf("parts", compiler={"angle": "radian"})
    arm = doc.body(doc.worldbody, "arm", pos=[0, 0, 0.1])
    hinge(arm, "h", [0, 1, 0], [-1, 2])
    slide(arm, "s", [1, 0, 0], [-0.01, 0.02])
    capsule(arm, [0, 0, 0, 0, 0, 0.05], 0.005)
    sphere(arm, 0.01, name="tip", pos=[0, 0, 0.05])
    box(arm, [0.01, 0.02, 0.03], name="plate", pos=[0.02, 0, 0])
    free_object(doc.worldbody, "obj", "cylinder", [0.02, 0.04], pos=[0.3, 0, 0], mass=0.25,
                joint="obj_free", geom_quat=[0.5, 0.5, 0.5, 0.5])  # fmt: skip
    doc.fixed_tendon("t", [("h", 0.01), ("s", -2.0)])
    doc.motor(name="m", tendon="t", gear=3, ctrlrange=[0, 5])
    doc.key("home", [0.5, 0.001, 0.3, 0, 0, 1, 0, 0, 0])
    m = doc.model()
    assert (m.nq, m.nv, m.nbody, m.ngeom, m.nu) == (9, 8, 3, 4, 1)
    assert m.jnt_type.tolist() == [mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE,
                                   mujoco.mjtJoint.mjJNT_FREE]  # fmt: skip
    np.testing.assert_array_equal(m.jnt_range[:2], [[-1, 2], [-0.01, 0.02]])
    np.testing.assert_allclose(m.geom("tip").size[0], 0.01)
    np.testing.assert_allclose(m.geom("plate").size, [0.01, 0.02, 0.03])
    np.testing.assert_allclose(m.geom("plate").pos, [0.02, 0, 0])
    capsule_geom = 0
    np.testing.assert_allclose(m.geom_size[capsule_geom, :2], [0.005, 0.025])  # half length
    np.testing.assert_allclose(m.body("obj").mass, 0.25)
    np.testing.assert_allclose(m.geom_quat[-1], [0.5, 0.5, 0.5, 0.5])
    d = mujoco.MjData(m)
    d.ctrl[0] = 2.0  # the motor's joint torques: gear x control x the tendon's coefficients
    mujoco.mj_forward(m, d)
    np.testing.assert_allclose(d.qfrc_actuator[:2], [3 * 2 * 0.01, 3 * 2 * -2.0])
    np.testing.assert_allclose(m.actuator_ctrlrange[0], [0, 5])
    np.testing.assert_array_equal(m.key_qpos[0], [0.5, 0.001, 0.3, 0, 0, 1, 0, 0, 0])


def _build_hands():
    spec = importlib.util.spec_from_file_location("build_hands", EXAMPLES / "hands/build_hands.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize("hand", ["gripper3", "hand16"])
@pytest.mark.parametrize("obj", ["box", "cylinder"])
def test_committed_example_hands_are_build_hands_scenes(hand, obj):
    """The committed scene is, byte for byte, build_hands.py's scene with the committed
    posture; that posture puts every fingertip centre on its target (the IK's bound, 1e-7 m).
    (The IK itself is not rerun: it takes a minute, and its redundant fingers let scipy
    versions settle on different postures.)"""
    bh = _build_hands()
    add_hand, objects, gravity = {"gripper3": bh.gripper, "hand16": bh.hand16}[hand]()
    committed = (EXAMPLES / "hands" / f"{hand}_{obj}.xml").read_text()
    qpos = ET.fromstring(committed).find("keyframe/key").get("qpos")
    doc = bh._scene(f"{hand}_{obj}", add_hand, objects[obj], gravity)
    doc.key("grasp", qpos)
    assert doc.to_xml() == committed
    m = doc.model()
    d = mujoco.MjData(m)
    d.qpos[:] = m.key_qpos[0]
    mujoco.mj_kinematics(m, d)
    for finger, target in objects[obj][4].items():
        assert np.max(np.abs(d.site(f"{finger}_tipc").xpos - target)) < 1e-7, finger

"""Small MJCF models shared by the graspforce.mujoco tests (built by graspforce.mujoco.builder)."""

from __future__ import annotations

from pathlib import Path

from graspforce.mujoco.builder import Mjcf, box, capsule, free_object, hinge, slide, sphere


def pinch_xml(
    mu=0.5, mut=0.002, condim=3, mass=0.2, *, noslip=False, grasp_key=False, fence=False
) -> str:
    """Two sphere pads (radius 10 mm) on slides along x squeezing a 40 mm cube of ``mass``
    [kg] (hand-computed contacts); the left pad's motor has gear 2 and ctrlrange [-1, 1], the
    right one's ctrlrange [-10, 10] and forcerange [-3, 3]; a massless "ghost" box far away.

    ``noslip``: MuJoCo's no-slip solver (20 iterations) and elliptic cones. ``grasp_key``: a
    keyframe "grasp" with the pads 0.1 mm into the cube (q = 0.0201, 0.0201). ``fence``: a
    hand geom on the base pressing into the left pad through an explicit <pair>.
    """
    option = {"gravity": [0, 0, -9.81]}
    if noslip:
        option.update(noslip_iterations=20, cone="elliptic")
    doc = Mjcf("pinch", option=option)
    base = doc.body(doc.worldbody, "base")
    if fence:
        box(base, [0.0025, 0.005, 0.005], name="fence", pos=[-0.0232, 0.012, 0], contype=0,
            conaffinity=0)  # fmt: skip
    for side, x, axis in (("l", -0.05, [1, 0, 0]), ("r", 0.05, [-1, 0, 0])):
        pad = doc.body(base, "left" if side == "l" else "right", pos=[x, 0, 0])
        slide(pad, side, axis, [-0.05, 0.05])
        sphere(pad, 0.01, name=f"{side}pad", mass=0.01, friction=[mu, mut, 0.0001],
               condim=condim)  # fmt: skip
    free_object(doc.worldbody, "box", "box", [0.02, 0.02, 0.02], pos=[0, 0, 0], mass=mass,
                friction=[0.1, 0.001, 0.0001])  # fmt: skip
    box(doc.body(doc.worldbody, "ghost", pos=[0, 0.3, 0]), [0.01, 0.01, 0.01], mass=0)
    if fence:
        doc.pair("lpad", "fence")
    doc.motor(joint="l", gear=2, ctrlrange=[-1, 1])
    doc.motor(joint="r", ctrlrange=[-10, 10], forcelimited="true", forcerange=[-3, 3])
    if grasp_key:
        doc.key("grasp", [0.0201, 0.0201, 0, 0, 0, 1, 0, 0, 0])
    return doc.to_xml()


def pinch(tmp_path: Path, mu=0.5, mut=0.002, condim=3, mass=0.2) -> str:
    """The pinch (:func:`pinch_xml`) written to ``tmp_path``; returns the path."""
    path = tmp_path / f"pinch_{condim}.xml"
    path.write_text(pinch_xml(mu, mut, condim, mass))
    return str(path)


def pinch_with_pair(tmp_path: Path) -> str:
    """The pinch with a hand geom ("fence", on the base) pressing into the left pad through an
    explicit <pair>: a hand-hand contact that pushes the pad away from the box when it acts."""
    path = tmp_path / "pinch_pair.xml"
    path.write_text(pinch_xml(fence=True))
    return str(path)


def arm_xml() -> str:
    """A planar two-link arm with a fingertip, hinges about y and an abduction about z (and a
    slide on the last link); no actuators; a free sphere far away as the object."""
    doc = Mjcf("arm", compiler={"angle": "radian"})
    root = doc.body(doc.worldbody, "root", pos=[0, 0, 0.02])
    hinge(root, "abd", [0, 0, 1], [-1, 1])
    capsule(root, [0, 0, 0, 0, 0, 0.02], 0.005)
    l1 = doc.body(root, "l1", pos=[0, 0, 0.02])
    hinge(l1, "j1", [0, 1, 0], [-2, 2])
    capsule(l1, [0, 0, 0, 0, 0, 0.05], 0.005)
    l2 = doc.body(l1, "l2", pos=[0, 0, 0.05])
    hinge(l2, "j2", [0, 1, 0], [-2, 2])
    slide(l2, "s", [0, 0, 1], [-0.01, 0.01])
    capsule(l2, [0, 0, 0, 0, 0, 0.04], 0.005)
    free_object(doc.worldbody, "object", "sphere", 0.01, pos=[0.3, 0, 0], mass=0.1)
    return doc.to_xml()


def tendon_finger_xml(
    coefs, *, gear=1, ctrlrange=(0, 50), limits=None, spring=None, joint_motor=None, obj=False
) -> str:
    """A planar finger of two links (bodies a and b, hinges ja and jb about y, 50 mm capsules)
    and ONE fixed tendon "flex" (length = coefs · (ja, jb)) driven by a motor of ``gear`` and
    ``ctrlrange``. ``limits``: both joints' range [rad]; ``spring``: (stiffness [N m/rad],
    springref [rad]) of jb; ``joint_motor``: a second motor on jb with this ctrlrange;
    ``obj``: a free 10 mm sphere of 0.1 kg ("object") 0.2 m away."""
    doc = Mjcf("tendon_finger", compiler={"angle": "radian"})
    a = doc.body(doc.worldbody, "a")
    hinge(a, "ja", [0, 1, 0], limits)
    capsule(a, [0, 0, 0, 0, 0, 0.05], 0.005)
    b = doc.body(a, "b", pos=[0, 0, 0.05])
    stiffness, springref = spring if spring is not None else (None, None)
    hinge(b, "jb", [0, 1, 0], limits, stiffness=stiffness, springref=springref)
    capsule(b, [0, 0, 0, 0, 0, 0.05], 0.005)
    if obj:
        free_object(doc.worldbody, "object", "sphere", 0.01, pos=[0.2, 0, 0], mass=0.1)
    doc.fixed_tendon("flex", [("ja", coefs[0]), ("jb", coefs[1])])
    doc.motor(tendon="flex", gear=gear, ctrlrange=ctrlrange)
    if joint_motor is not None:
        doc.motor(joint="jb", ctrlrange=joint_motor)
    return doc.to_xml()


def slide_finger_xml() -> str:
    """One sphere on a slide along x (body "f", no actuator) beside a free sphere ("o")."""
    doc = Mjcf("slide_finger")
    f = doc.body(doc.worldbody, "f")
    slide(f, None, [1, 0, 0])
    sphere(f, 0.01, pos=[-0.011, 0, 0])
    free_object(doc.worldbody, "o", "sphere", 0.01, pos=None, mass=0.1)
    return doc.to_xml()


def joint_chain_xml(joints, actuators) -> str:
    """A chain of bodies b1, b2, ... 0.1 m apart along z, each with one hinge about z and a
    10 mm sphere. ``joints``: [(name, joint attributes)]; ``actuators``: [(MJCF type,
    attributes)], e.g. ("position", {"joint": "j1", "kp": 5})."""
    doc = Mjcf("joint_chain", compiler={"angle": "radian"})
    parent = doc.worldbody
    for k, (name, attrs) in enumerate(joints, start=1):
        parent = doc.body(parent, f"b{k}", pos=None if k == 1 else [0, 0, 0.1])
        hinge(parent, name, [0, 0, 1], **attrs)
        sphere(parent, 0.01)
    for kind, attrs in actuators:
        doc.actuator(kind, **attrs)
    return doc.to_xml()

"""Write the two example hands of graspforce.mujoco and their grasp scenes (MJCF).

Run: ``python examples/hands/build_hands.py [--out DIR]``. It writes to DIR (default
``results/hands`` under the current directory) one scene per hand and object (hand + free
object + keyframe ``grasp`` with a posture whose fingertip spheres touch the object),
postures found by inverse kinematics of the fingertip centres with MuJoCo's own forward
kinematics (scipy least squares within the joint limits). No meshes, no downloads. The
scenes tracked in ``examples/hands/`` are this script's output: regenerate them on purpose,
from the repository root, with

    python examples/hands/build_hands.py --out examples/hands

* ``gripper3_*.xml``: a three-finger, nine-joint gripper of this project: a palm disc with
  one finger at x = +45 mm and two at x = -45 mm (y = ±25 mm), each finger three hinges
  flexing toward the
  centre, links 50 / 40 / 30 mm (capsules, radius 8 mm), a fingertip sphere of radius 10 mm.
  Actuators show the three ways a torque limit is stated: the base motors have gear 10 and
  ctrlrange ±0.2 (±2 N·m); the middle motors a forcerange ±1.2 N·m; the distal joints an
  ``actuatorfrcrange`` of ±0.6 N·m. Gravity -z: the weight is carried by friction.
* ``hand16_*.xml``: a four-finger, sixteen-joint hand laid out after the Allegro Hand
  (Wonik Robotics) as published in its open URDF (simlabrobotics/allegro_hand_ros,
  allegro_hand_description; the same numbers are in MuJoCo Menagerie's wonik_allegro MJCF):
  finger spacing 43.5 mm; base (abduction) link 16.4 mm, proximal 54.0 mm, medial 38.4 mm,
  distal 26.7 mm to the fingertip, fingertip radius 12 mm; finger joint ranges
  [-0.47, 0.47], [-0.196, 1.61], [-0.174, 1.709], [-0.227, 1.618] rad; thumb links 17.7,
  51.4 and 42.3 mm with ranges [0.263, 1.396], [-0.105, 1.163], [-0.189, 1.644],
  [-0.162, 1.719] rad; palm 40.8 x 113 x 95 mm. The thumb's mounting (on the palm's front,
  pointing out of it, opposing the fingertips) is this project's simplification, not the
  Allegro's exact offset. Torque limit ±0.7 N·m per joint (the figure commonly quoted from
  Wonik's specification; not checked here). The object is pinched between the three
  fingertips and the thumb; gravity along -y (the hand lies on its side), so the weight
  is carried by friction.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import mujoco
import numpy as np
from scipy.optimize import least_squares

from graspforce.mujoco.builder import (
    Mjcf,
    box,
    capsule,
    cylinder,
    free_object,
    hinge,
    num,
    site,
    sphere,
)

HAND_RGBA = "0.3 0.3 0.35 1"
#: a cylinder lying along y (its axis turned from z by 90 degrees about x)
ALONG_Y = "0.7071068 0.7071068 0 0"


def _link(parent, name, pos, joint, axis, range_, length, radius, **joint_attrs):
    """A body at ``pos`` with one hinge and a capsule from its origin ``length`` along z."""
    body = Mjcf.body(parent, name, pos=pos)
    hinge(body, joint, axis, range_, **joint_attrs)
    capsule(body, [0, 0, 0, 0, 0, length], radius)
    return body


def _fingertip(body, name, z, radius):
    """The fingertip sphere ``NAME_pad`` and its centre site ``NAME_tipc`` at height z."""
    sphere(body, radius, name=f"{name}_pad", pos=[0, 0, z])
    site(body, f"{name}_tipc", [0, 0, z])


# -- the three-finger gripper -------------------------------------------------------------
def _gripper_finger(palm, name, x, y, sign):
    """A planar finger at (x, y) flexing toward -sign·x (sign = +1 on +x)."""
    axis = [0, -sign, 0]  # positive flexion turns +z toward -sign x
    base = _link(palm, f"{name}_base", [x, y, 0.01], f"{name}_j1", axis, [-0.3, 1.6], 0.05, 0.008)
    mid = _link(base, f"{name}_mid", [0, 0, 0.05], f"{name}_j2", axis, [-0.3, 1.8], 0.04, 0.008)
    tip = _link(
        mid, f"{name}_tip", [0, 0, 0.04], f"{name}_j3", axis, [-0.3, 1.8], 0.02, 0.008,
        actuatorfrclimited="true", actuatorfrcrange=[-0.6, 0.6],
    )  # fmt: skip
    _fingertip(tip, name, 0.03, 0.01)


GRIPPER_FINGERS = [("a", 0.045, 0.0, 1), ("b", -0.045, 0.025, -1), ("c", -0.045, -0.025, -1)]


def _gripper_hand(doc, palm):
    cylinder(palm, 0.06, 0.005, rgba=HAND_RGBA)
    for finger in GRIPPER_FINGERS:
        _gripper_finger(palm, *finger)
    for n, *_ in GRIPPER_FINGERS:
        doc.motor(name=f"{n}_m1", joint=f"{n}_j1", gear=10, ctrlrange=[-0.2, 0.2])
        doc.motor(
            name=f"{n}_m2", joint=f"{n}_j2", ctrlrange=[-5, 5], forcelimited="true",
            forcerange=[-1.2, 1.2],
        )  # fmt: skip
        doc.motor(name=f"{n}_m3", joint=f"{n}_j3", ctrlrange=[-5, 5])


def gripper():
    tips = {"a": [0.04, 0.0, 0.1], "b": [-0.04, 0.025, 0.1], "c": [-0.04, -0.025, 0.1]}
    objects = {  # object: (MJCF type, size, geom attributes, position, fingertip-sphere centres)
        "box": ("box", [0.03, 0.045, 0.03], {"mass": 0.2}, [0.0, 0.0, 0.1], tips),
        "cylinder": (
            "cylinder", [0.03, 0.05], {"geom_quat": ALONG_Y, "mass": 0.3}, [0.0, 0.0, 0.1], tips
        ),
    }  # fmt: skip
    return _gripper_hand, objects, [0, 0, -9.81]


# -- the sixteen-joint Allegro-like hand -----------------------------------------------------
_F = dict(base=0.0164, proximal=0.054, medial=0.0384, distal=0.0267, tip=0.012)

#: a finger's links: name, joint axis, joint range [rad], capsule length [m] (the distal
#: capsule is shorter than its link: the fingertip sphere covers the rest)
_FINGER_LINKS = [
    ("base", [0, 0, 1], [-0.47, 0.47], _F["base"]),
    ("proximal", [0, 1, 0], [-0.196, 1.61], _F["proximal"]),
    ("medial", [0, 1, 0], [-0.174, 1.709], _F["medial"]),
    ("distal", [0, 1, 0], [-0.227, 1.618], 0.012),
]


def _hand_finger(palm, name, y):
    body, pos = palm, [0.0, y, 0.0]
    for k, (link, axis, range_, length) in enumerate(_FINGER_LINKS):
        body = _link(body, f"{name}_{link}", pos, f"{name}_j{k}", axis, range_, length, 0.01)
        pos = [0, 0, _F[link]]  # the next link starts where this one ends
    _fingertip(body, name, _F["distal"], _F["tip"])


def _thumb(palm):
    """On the palm's front (x = +20.4 mm), pointing out of it (+x); j0 turns it about that
    axis (the frame as written is j0 = 0.83 rad, mid-range), j1 swings it sideways, j2 and
    j3 flex it toward +z (the fingertips)."""
    capsule(palm, [0.0104, 0, -0.09, 0.0104, 0, -0.12], 0.01)
    base = Mjcf.body(palm, "thumb_base", pos=[0.0204, 0, -0.12])
    hinge(base, "thumb_j0", [1, 0, 0], [0.263, 1.396], ref=0.83)
    sphere(base, 0.01)
    prox = Mjcf.body(base, "thumb_proximal", quat="0.7071068 0 0.7071068 0")
    hinge(prox, "thumb_j1", [1, 0, 0], [-0.105, 1.163])
    capsule(prox, [0, 0, 0, 0, 0, 0.0177], 0.01)
    med = _link(
        prox, "thumb_medial", [0, 0, 0.0177], "thumb_j2", [0, -1, 0], [-0.189, 1.644], 0.0514, 0.01
    )
    dist = _link(
        med, "thumb_distal", [0, 0, 0.0514], "thumb_j3", [0, -1, 0], [-0.162, 1.719], 0.02, 0.01
    )
    _fingertip(dist, "thumb", 0.0303, 0.012)


HAND16_FINGERS = [("index", 0.0435), ("middle", 0.0), ("ring", -0.0435)]


def _hand16_hand(doc, palm):
    box(palm, [0.0204, 0.0565, 0.0475], pos=[0, 0, -0.0475], rgba=HAND_RGBA)
    for name, y in HAND16_FINGERS:
        _hand_finger(palm, name, y)
    _thumb(palm)
    for n in [n for n, _ in HAND16_FINGERS] + ["thumb"]:
        for k in range(4):
            doc.motor(name=f"{n}_m{k}", joint=f"{n}_j{k}", ctrlrange=[-0.7, 0.7])


def hand16():
    zt = -0.04  # height of the object top face [m]
    tips = {
        "index": [0.1, 0.0435, zt + _F["tip"]],
        "middle": [0.1, 0.0, zt + _F["tip"]],
        "ring": [0.1, -0.0435, zt + _F["tip"]],
        "thumb": [0.1, 0.0, zt - 0.04 - _F["tip"]],
    }
    pos = [0.1, 0.0, zt - 0.02]
    objects = {
        "box": ("box", [0.025, 0.065, 0.02], {"mass": 0.15}, pos, tips),
        "cylinder": ("cylinder", [0.02, 0.065], {"geom_quat": ALONG_Y, "mass": 0.15}, pos, tips),
    }
    return _hand16_hand, objects, [0, -9.81, 0]


# -- scenes ---------------------------------------------------------------------------
def _scene(model, add_hand, obj, gravity) -> Mjcf:
    """The hand, its actuators and the free object ``obj`` (MJCF type, size, geom
    attributes, position), without a keyframe."""
    shape, size, attrs, pos = obj[:4]
    doc = Mjcf(
        model,
        comment="written by examples/hands/build_hands.py; see its docstring for the dimensions",
        compiler={"angle": "radian", "autolimits": "true"},
        option={"timestep": "0.0005", "cone": "elliptic", "noslip_iterations": "20",
                "gravity": gravity},
    )  # fmt: skip
    doc.default(
        joint={"damping": "0.05"},
        geom={"friction": "1 0.005 0.0001", "density": "1000", "rgba": "0.8 0.8 0.85 1"},
    )
    add_hand(doc, doc.body(doc.worldbody, "palm"))
    free_object(
        doc.worldbody, "object", shape, size, pos=pos, joint="object_free", **attrs,
        rgba="0.85 0.6 0.2 0.7",
    )  # fmt: skip
    return doc


def _ik(m, targets):
    """Hand posture [rad] putting each fingertip centre (site NAME_tipc) on its target: one
    least-squares problem per finger (joints NAME_j*), a few seeded starts, the nearest to
    mid-range among the exact ones."""
    d = mujoco.MjData(m)
    qpos = m.qpos0.copy()
    rng = np.random.default_rng(0)
    for name, target in targets.items():
        site = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, f"{name}_tipc")
        js = [j for j in range(m.njnt) if m.joint(j).name.startswith(f"{name}_j")]
        adr = m.jnt_qposadr[js]
        lo, hi = m.jnt_range[js, 0], m.jnt_range[js, 1]
        mid = 0.5 * (lo + hi)

        def res(q, adr=adr, site=site, target=target, mid=mid):
            d.qpos[:] = qpos
            d.qpos[adr] = q
            mujoco.mj_kinematics(m, d)
            return np.concatenate([(d.site_xpos[site] - target) / 1e-3, 1e-4 * (q - mid)])

        best = None
        for start in [mid, *rng.uniform(lo, hi, (30, len(js)))]:
            sol = least_squares(res, start, bounds=(lo, hi), xtol=1e-15, ftol=1e-15, gtol=1e-15)
            err = np.max(np.abs(res(sol.x)[:3])) * 1e-3
            if best is None or err < best[0] - 1e-12:
                best = (err, sol.x)
        if best[0] > 1e-7:
            raise RuntimeError(f"IK: {name} misses its target by {best[0]:.2e} m")
        print(f"  {name}: fingertip error {best[0]:.1e} m")
        qpos[adr] = best[1]
    return qpos


def build(name, spec, out: Path):
    """Write ``out/NAME_OBJECT.xml`` for every object of the hand ``spec``."""
    add_hand, objects, gravity = spec
    for obj, description in objects.items():
        model = f"{name}_{obj}"
        doc = _scene(model, add_hand, description, gravity)
        qpos = _ik(doc.model(), description[4])
        doc.key("grasp", num(qpos, digits=10))
        path = out / f"{model}.xml"
        path.write_text(doc.to_xml())
        print(f"wrote {path}")


def parse_args(argv=None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--out",
        type=Path,
        default=Path("results", "hands"),
        metavar="DIR",
        help="folder for the scenes (default: %(default)s; --out examples/hands "
        "regenerates the tracked example scenes)",
    )
    return ap.parse_args(argv)


def main(argv=None) -> None:
    out = parse_args(argv).out
    out.mkdir(parents=True, exist_ok=True)
    build("gripper3", gripper(), out)
    build("hand16", hand16(), out)


if __name__ == "__main__":
    main()

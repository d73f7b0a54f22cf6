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


def _v(x) -> str:
    return " ".join(f"{float(v):.10g}" for v in np.atleast_1d(x))


# -- the three-finger gripper -------------------------------------------------------------
def _gripper_finger(name, x, y, sign):
    """A planar finger at (x, y) flexing toward -sign·x (sign = +1 on +x)."""
    axis = f"0 {-sign} 0"  # positive flexion turns +z toward -sign x
    return f"""
      <body name="{name}_base" pos="{_v([x, y, 0.01])}">
        <joint name="{name}_j1" axis="{axis}" range="-0.3 1.6"/>
        <geom type="capsule" fromto="0 0 0 0 0 0.05" size="0.008"/>
        <body name="{name}_mid" pos="0 0 0.05">
          <joint name="{name}_j2" axis="{axis}" range="-0.3 1.8"/>
          <geom type="capsule" fromto="0 0 0 0 0 0.04" size="0.008"/>
          <body name="{name}_tip" pos="0 0 0.04">
            <joint name="{name}_j3" axis="{axis}" range="-0.3 1.8" actuatorfrclimited="true"
                   actuatorfrcrange="-0.6 0.6"/>
            <geom type="capsule" fromto="0 0 0 0 0 0.02" size="0.008"/>
            <geom name="{name}_pad" type="sphere" pos="0 0 0.03" size="0.01"/>
            <site name="{name}_tipc" pos="0 0 0.03" size="0.002"/>
          </body>
        </body>
      </body>"""


def gripper():
    fingers = [("a", 0.045, 0.0, 1), ("b", -0.045, 0.025, -1), ("c", -0.045, -0.025, -1)]
    bodies = "".join(_gripper_finger(*f) for f in fingers)
    acts = "".join(
        f'<motor name="{n}_m1" joint="{n}_j1" gear="10" ctrlrange="-0.2 0.2"/>'
        f'<motor name="{n}_m2" joint="{n}_j2" ctrlrange="-5 5" forcelimited="true" '
        f'forcerange="-1.2 1.2"/>'
        f'<motor name="{n}_m3" joint="{n}_j3" ctrlrange="-5 5"/>'
        for n, *_ in fingers
    )
    body = f"""
    <body name="palm">
      <geom type="cylinder" size="0.06 0.005" rgba="0.3 0.3 0.35 1"/>{bodies}
    </body>"""
    targets = {  # fingertip-sphere centres [m] given the object's contact points below
        "box": (
            '<geom type="box" size="0.03 0.045 0.03" mass="0.2"/>',
            [0.0, 0.0, 0.1],
            {"a": [0.04, 0.0, 0.1], "b": [-0.04, 0.025, 0.1], "c": [-0.04, -0.025, 0.1]},
        ),
        "cylinder": (
            '<geom type="cylinder" size="0.03 0.05" quat="0.7071068 0.7071068 0 0" mass="0.3"/>',
            [0.0, 0.0, 0.1],
            {"a": [0.04, 0.0, 0.1], "b": [-0.04, 0.025, 0.1], "c": [-0.04, -0.025, 0.1]},
        ),
    }
    return body, acts, targets, "0 0 -9.81", {"a": ["a"], "b": ["b"], "c": ["c"]}


# -- the sixteen-joint Allegro-like hand -----------------------------------------------------
_F = dict(base=0.0164, proximal=0.054, medial=0.0384, distal=0.0267, tip=0.012)


def _hand_finger(name, y):
    return f"""
      <body name="{name}_base" pos="{_v([0.0, y, 0.0])}">
        <joint name="{name}_j0" axis="0 0 1" range="-0.47 0.47"/>
        <geom type="capsule" fromto="0 0 0 0 0 {_F["base"]}" size="0.01"/>
        <body name="{name}_proximal" pos="0 0 {_F["base"]}">
          <joint name="{name}_j1" axis="0 1 0" range="-0.196 1.61"/>
          <geom type="capsule" fromto="0 0 0 0 0 {_F["proximal"]}" size="0.01"/>
          <body name="{name}_medial" pos="0 0 {_F["proximal"]}">
            <joint name="{name}_j2" axis="0 1 0" range="-0.174 1.709"/>
            <geom type="capsule" fromto="0 0 0 0 0 {_F["medial"]}" size="0.01"/>
            <body name="{name}_distal" pos="0 0 {_F["medial"]}">
              <joint name="{name}_j3" axis="0 1 0" range="-0.227 1.618"/>
              <geom type="capsule" fromto="0 0 0 0 0 0.012" size="0.01"/>
              <geom name="{name}_pad" type="sphere" pos="0 0 {_F["distal"]}" size="{_F["tip"]}"/>
              <site name="{name}_tipc" pos="0 0 {_F["distal"]}" size="0.002"/>
            </body>
          </body>
        </body>
      </body>"""


def hand16():
    fingers = [("index", 0.0435), ("middle", 0.0), ("ring", -0.0435)]
    bodies = "".join(_hand_finger(n, y) for n, y in fingers)
    # thumb: on the palm's front (x = +20.4 mm), pointing out of it (+x); j0 turns it about
    # that axis (the frame as written is j0 = 0.83 rad, mid-range), j1 swings it sideways,
    # j2 and j3 flex it toward +z (the fingertips)
    thumb = """
      <geom type="capsule" fromto="0.0104 0 -0.09 0.0104 0 -0.12" size="0.01"/>
      <body name="thumb_base" pos="0.0204 0 -0.12">
        <joint name="thumb_j0" axis="1 0 0" range="0.263 1.396" ref="0.83"/>
        <geom type="sphere" size="0.01"/>
        <body name="thumb_proximal" quat="0.7071068 0 0.7071068 0">
          <joint name="thumb_j1" axis="1 0 0" range="-0.105 1.163"/>
          <geom type="capsule" fromto="0 0 0 0 0 0.0177" size="0.01"/>
          <body name="thumb_medial" pos="0 0 0.0177">
            <joint name="thumb_j2" axis="0 -1 0" range="-0.189 1.644"/>
            <geom type="capsule" fromto="0 0 0 0 0 0.0514" size="0.01"/>
            <body name="thumb_distal" pos="0 0 0.0514">
              <joint name="thumb_j3" axis="0 -1 0" range="-0.162 1.719"/>
              <geom type="capsule" fromto="0 0 0 0 0 0.02" size="0.01"/>
              <geom name="thumb_pad" type="sphere" pos="0 0 0.0303" size="0.012"/>
              <site name="thumb_tipc" pos="0 0 0.0303" size="0.002"/>
            </body>
          </body>
        </body>
      </body>"""
    body = f"""
    <body name="palm">
      <geom type="box" pos="0 0 -0.0475" size="0.0204 0.0565 0.0475" rgba="0.3 0.3 0.35 1"/>
      {bodies}{thumb}
    </body>"""
    names = [n for n, _ in fingers] + ["thumb"]
    acts = "".join(
        f'<motor name="{n}_m{k}" joint="{n}_j{k}" ctrlrange="-0.7 0.7"/>'
        for n in names
        for k in range(4)
    )
    zt = -0.04  # height of the object top face [m]
    targets = {
        "box": (
            '<geom type="box" size="0.025 0.065 0.02" mass="0.15"/>',
            [0.1, 0.0, zt - 0.02],
            {
                "index": [0.1, 0.0435, zt + _F["tip"]],
                "middle": [0.1, 0.0, zt + _F["tip"]],
                "ring": [0.1, -0.0435, zt + _F["tip"]],
                "thumb": [0.1, 0.0, zt - 0.04 - _F["tip"]],
            },
        ),
        "cylinder": (
            '<geom type="cylinder" size="0.02 0.065" quat="0.7071068 0.7071068 0 0" mass="0.15"/>',
            [0.1, 0.0, zt - 0.02],
            {
                "index": [0.1, 0.0435, zt + _F["tip"]],
                "middle": [0.1, 0.0, zt + _F["tip"]],
                "ring": [0.1, -0.0435, zt + _F["tip"]],
                "thumb": [0.1, 0.0, zt - 0.04 - _F["tip"]],
            },
        ),
    }
    return body, acts, targets, "0 -9.81 0", None


# -- scenes ---------------------------------------------------------------------------
def _scene(model, body, acts, obj_geom, obj_pos, gravity, qpos=None):
    key = "" if qpos is None else f'<keyframe><key name="grasp" qpos="{_v(qpos)}"/></keyframe>'
    return f"""<mujoco model="{model}">
  <!-- written by examples/hands/build_hands.py; see its docstring for the dimensions -->
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.0005" cone="elliptic" noslip_iterations="20" gravity="{gravity}"/>
  <default>
    <joint damping="0.05"/>
    <geom friction="1 0.005 0.0001" density="1000" rgba="0.8 0.8 0.85 1"/>
  </default>
  <worldbody>{body}
    <body name="object" pos="{_v(obj_pos)}">
      <freejoint name="object_free"/>
      {obj_geom.replace("/>", ' rgba="0.85 0.6 0.2 0.7"/>')}
    </body>
  </worldbody>
  <actuator>{acts}</actuator>
  {key}
</mujoco>
"""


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
    body, acts, targets, gravity, _ = spec
    for obj, (geom, pos, tips) in targets.items():
        model = f"{name}_{obj}"
        m = mujoco.MjModel.from_xml_string(_scene(model, body, acts, geom, pos, gravity))
        qpos = _ik(m, tips)
        path = out / f"{model}.xml"
        path.write_text(_scene(model, body, acts, geom, pos, gravity, qpos))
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

"""The pictures and numbers of the hand pages (docs/hands/*.md).

    MUJOCO_GL=egl PYTHONPATH=src python docs/hands/make_figures.py [--out DIR]

Needs MuJoCo with an offscreen GL (EGL here) and, for Shadow and Adroit, the MJCF assets of
gymnasium-robotics (``pip install --no-deps gymnasium-robotics``; nothing of it is imported).
Writes shadow.png, adroit.png and tendon_gripper.png into DIR (default: this folder) and
prints, per hand, the contacts, the planned and MuJoCo's normal forces, the controls and the
own-model verdict that the pages quote.  Each picture is MuJoCo's own rendering of the scene
in the state the page describes, with MuJoCo's contact points and contact forces drawn.
"""

from __future__ import annotations

import argparse
import os
import sys
import warnings
from pathlib import Path

import mujoco
import numpy as np

import graspforce as gf
from graspforce.mujoco import grasp_at, load_hand
from graspforce.mujoco.builder import (
    Mjcf,
    box,
    capsule,
    element,
    free_object,
    geom,
    hinge,
)

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[1] / "tests"))  # the Shadow scene the tests use

from _shadow import gymnasium_assets, shadow_on_block, shadow_scenario  # noqa: E402


def _tendon_finger(palm, side: str, x: float, a: int) -> None:
    """A finger of two hinges about (0, a, 0) at x: proximal 50 mm, distal 40 mm (capsules,
    radius 7 mm), a torsion spring of 0.3 N m/rad on the distal hinge."""
    prox = Mjcf.body(palm, f"{side}_prox", pos=[x, 0, 0.005])
    hinge(prox, f"{side}_j1", [0, a, 0], [-0.5, 1.5])
    capsule(prox, [0, 0, 0, 0, 0, 0.05], 0.007)
    dist = Mjcf.body(prox, f"{side}_dist", pos=[0, 0, 0.05])
    hinge(dist, f"{side}_j2", [0, a, 0], [-0.5, 1.8], stiffness=0.3)
    capsule(dist, [0, 0, 0, 0, 0, 0.04], 0.007)


def tendon_gripper_xml() -> str:
    """An underactuated two-finger gripper: per finger ONE tendon motor drives two hinges
    (moment arms 10 mm and 8 mm), a torsion spring on the distal hinge; a 50 g box."""
    doc = Mjcf(
        "tendon_gripper",
        compiler={"angle": "radian", "autolimits": "true"},
        option={"timestep": 0.001, "cone": "elliptic", "noslip_iterations": 20},
    )
    doc.default(joint={"damping": 0.02}, geom={"friction": "1 0.005 0.0001",
                                               "rgba": "0.75 0.75 0.8 1"})  # fmt: skip
    element(doc.worldbody, "light", pos=[0, -0.3, 0.4], dir=[0, 0.6, -0.8])
    geom(doc.worldbody, "plane", [0.2, 0.2, 0.01], name="floor", pos=[0, 0, -0.02],
         rgba="0.9 0.9 0.9 1", contype=0, conaffinity=0)  # fmt: skip
    palm = doc.body(doc.worldbody, "palm")
    box(palm, [0.06, 0.02, 0.005], rgba="0.3 0.3 0.35 1")
    for side, x, a in (("R", 0.045, -1), ("L", -0.045, 1)):
        _tendon_finger(palm, side, x, a)
    free_object(doc.worldbody, "box", "box", [0.03, 0.015, 0.02], pos=[0, 0, 0.06], mass=0.05,
                rgba="0.85 0.45 0.2 1")  # fmt: skip
    for side in ("R", "L"):
        doc.exclude("palm", f"{side}_prox")
    for side in ("R", "L"):
        doc.fixed_tendon(f"{side}_flex", [(f"{side}_j1", 0.01), (f"{side}_j2", 0.008)])
    for side in ("R", "L"):
        doc.motor(name=f"{side}_tendon", tendon=f"{side}_flex", ctrlrange=[0, 30])
    return doc.to_xml()


def render(m, d, path: Path, *, lookat, distance, azimuth, elevation, per_newton=0.05,
           size=(640, 480)) -> None:  # fmt: skip
    """MuJoCo's own rendering of (m, d) with its contact points and forces (an arrow of
    ``per_newton`` [m] per N), as a PNG."""
    from PIL import Image

    m.vis.scale.contactwidth, m.vis.scale.contactheight = 0.15, 0.03
    m.vis.scale.forcewidth = 0.06
    m.vis.map.force = per_newton * m.stat.meanmass  # MuJoCo divides by the mean body mass
    cam = mujoco.MjvCamera()
    cam.lookat[:], cam.distance, cam.azimuth, cam.elevation = lookat, distance, azimuth, elevation
    opt = mujoco.MjvOption()
    opt.flags[mujoco.mjtVisFlag.mjVIS_CONTACTPOINT] = True
    opt.flags[mujoco.mjtVisFlag.mjVIS_CONTACTFORCE] = True
    with mujoco.Renderer(m, size[1], size[0]) as r:
        r.update_scene(d, camera=cam, scene_option=opt)
        Image.fromarray(r.render()).save(path)


def _run_own(sc, sol, seconds=0.4):
    """The scenario's own model driven by sol's controls for ``seconds``: (model, data)."""
    m = sc.hand.model
    d = mujoco.MjData(m)
    d.qpos[:] = sc.qpos
    d.ctrl[:] = sc.controls(sol)
    for _ in range(round(seconds / m.opt.timestep)):
        mujoco.mj_step(m, d)
    return m, d


def report(sc, sol, res) -> None:
    print(sc.describe())
    print(f"solve: {sol.status}, objective {sol.objective:.4g}")
    if not sol.found:
        return
    print("  #  body                 planned l_n [N]   MuJoCo l_n [N]")
    for c, b in zip(res.contacts, sc.contact_bodies):
        name = sc.hand.model.body(b).name
        print(f"  {c.index + 1:2d} {name:20s} {c.prescribed[0]:12.3f} {c.simulated[0]:16.3f}")
    m = sc.hand.model
    print("controls:")
    for a, c in enumerate(sc.controls(sol)):
        lo, hi = m.actuator_ctrlrange[a]
        print(f"  {m.actuator(a).name:18s} {c: .4g}  [{lo:.3g}, {hi:.3g}]")
    print(res.summary().splitlines()[0])


def shadow(out: Path, assets: Path) -> None:
    """Shadow's fingers closed on the block by its own servos (palm up), as the tests do."""
    path, _, d = shadow_on_block(assets)
    sc = shadow_scenario(load_hand(path), d)
    obj = sc.object_body
    sol = gf.solve(sc.problem, sc.weight)
    res = gf.verify(sc, sol, hold_factor=False)
    report(sc, sol, res)
    m2, d2 = _run_own(sc, sol)
    render(m2, d2, out / "shadow.png", lookat=d2.xpos[obj], distance=0.26, azimuth=160,
           elevation=-50, per_newton=0.15)  # fmt: skip


def adroit(out: Path, assets: Path) -> None:
    """Adroit at qpos0 with the relocate ball: its 30 servos read, the ball an object."""
    path = str(assets / "adroit_hand" / "adroit_relocate.xml")
    hand = load_hand(path)
    arm = load_hand(path, base="forearm")
    print(f"Adroit: {hand.dof} hand joints ({arm.dof} with the arm fixed), "
          f"{hand.model.nu} actuators")  # fmt: skip
    q = hand.model.qpos0[hand.qpos_adr]
    d = hand.data(q)
    from graspforce.mujoco.actuators import read_actuation

    ha = read_actuation(hand, d, hand_weight=False)
    print(ha.describe())
    m = hand.model
    dd = mujoco.MjData(m)
    mujoco.mj_forward(m, dd)
    render(m, dd, out / "adroit.png", lookat=[0, -0.12, 0.1], distance=0.6, azimuth=120,
           elevation=-25)  # fmt: skip


def settled_tendon_gripper():
    """The gripper closed on its box by 12 N per tendon in MuJoCo (the box held in place for
    300 steps, then let go for 1000): (hand, posture, box pose)."""
    xml = tendon_gripper_xml()
    m = mujoco.MjModel.from_xml_string(xml)
    d = mujoco.MjData(m)
    d.ctrl[:] = 12.0  # 12 N per tendon
    box = m.jnt_qposadr[m.body_jntadr[m.body("box").id]]
    start = d.qpos[box : box + 7].copy()
    for _ in range(300):  # the fingers close on the box held in place, then it is let go
        mujoco.mj_step(m, d)
        d.qpos[box : box + 7], d.qvel[:] = start, 0.0
    for _ in range(1000):
        mujoco.mj_step(m, d)
    hand = load_hand(m, xml=xml)
    return hand, d.qpos[hand.qpos_adr].copy(), d.qpos[box : box + 7].copy()


def tendon_gripper(out: Path) -> None:
    """The underactuated gripper closed on its box by its tendons in MuJoCo, then planned."""
    hand, q, pose = settled_tendon_gripper()
    print("settled posture", np.round(q, 5), "box x [um]", round(pose[0] * 1e6, 1))
    for tol in (0.0, 1e-6, 1e-5, 1e-4, 1e-3):  # the page's tolerance table
        settled = grasp_at(hand, q, "box", object_pose=pose, mechanism_tolerance=tol)
        sol = gf.solve(settled.problem, settled.weight)
        line = f"  mechanism_tolerance {tol:g} N m: {sol.status}"
        if sol.found:
            res = gf.verify(settled, sol, hold_factor=False)
            line += (f", u {np.round(sol.actuator_forces, 3)} N, held {res.held}, "
                     f"drift {res.drift_mm:.2g} mm")  # fmt: skip
        print(line)
    # the same grasp mirrored exactly (the mean of the two fingers, the box centred): two
    # hard contacts leave one squeeze, and each finger's mechanism fixes it on its own
    q = np.tile((q[:2] + q[2:]) / 2, 2)
    pose[0], pose[3:] = 0.0, (1.0, 0.0, 0.0, 0.0)
    sc = grasp_at(hand, q, "box", object_pose=pose)
    sol = gf.solve(sc.problem, sc.weight)
    res = gf.verify(sc, sol, hold_factor=False)
    report(sc, sol, res)
    print("actuator forces u [N]:", np.round(sol.actuator_forces, 4))
    m2, d2 = _run_own(sc, sol)
    render(m2, d2, out / "tendon_gripper.png", lookat=[0, 0, 0.05], distance=0.22, azimuth=70,
           elevation=-15, per_newton=0.02)  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=HERE, help="folder for the PNGs")
    args = ap.parse_args()
    os.environ.setdefault("MUJOCO_GL", "egl")
    args.out.mkdir(parents=True, exist_ok=True)
    warnings.simplefilter("ignore")
    print("== tendon gripper")
    tendon_gripper(args.out)
    assets = gymnasium_assets()
    if assets is None:
        print("gymnasium-robotics is not installed: no Shadow or Adroit figures")
        return
    print("== Shadow")
    shadow(args.out, assets)
    print("== Adroit")
    adroit(args.out, assets)


if __name__ == "__main__":
    main()

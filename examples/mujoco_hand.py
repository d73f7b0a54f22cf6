"""Your own hand, end to end: MJCF -> contacts -> optimal forces -> controls -> MuJoCo -> picture.

    PYTHONPATH=src python examples/mujoco_hand.py [SCENE.xml] [--out DIR]

Default scene: ``examples/hands/hand16_box.xml`` (the sixteen-joint Allegro-like hand pinching
a box; posture in its keyframe ``grasp``). Prints the hand, the contacts MuJoCo finds, the
optimal forces, joint torques and the controls of the hand's own actuators, and MuJoCo's check
of the model driven by those controls, then draws the grasp (matplotlib) to
``OUT/SCENE.png`` (default ``OUT = results/mujoco_hand`` under the current directory).
Exit 0 when MuJoCo holds the object, 1 when it slips.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import mujoco
import numpy as np

import graspforce as gf
from graspforce.mujoco import grasp_at, load_hand

ROOT = Path(__file__).resolve().parents[1]


def _capsule(ax, d, g, m, color):
    r = np.asarray(d.geom_xmat[g]).reshape(3, 3)
    c, h = np.asarray(d.geom_xpos[g]), m.geom_size[g, 1]
    a, b = c - h * r[:, 2], c + h * r[:, 2]
    ax.plot(*np.array([a, b]).T, color=color, lw=6, solid_capstyle="round", alpha=0.8)


def _box(ax, d, g, m, color):
    r = np.asarray(d.geom_xmat[g]).reshape(3, 3)
    c, s = np.asarray(d.geom_xpos[g]), m.geom_size[g]
    corners = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)]) * s
    pts = corners @ r.T + c
    for i in range(8):
        for j in range(i + 1, 8):
            if np.sum(corners[i] != corners[j]) == 1:
                ax.plot(*pts[[i, j]].T, color=color, lw=1.2)


def _cylinder(ax, d, g, m, color):
    r = np.asarray(d.geom_xmat[g]).reshape(3, 3)
    c, (rad, h) = np.asarray(d.geom_xpos[g]), m.geom_size[g, :2]
    t = np.linspace(0, 2 * np.pi, 40)
    for z in (-h, h):
        ring = np.stack([rad * np.cos(t), rad * np.sin(t), np.full_like(t, z)], 1) @ r.T + c
        ax.plot(*ring.T, color=color, lw=1.2)
    for k in range(0, 40, 10):
        seg = np.array([[rad * np.cos(t[k]), rad * np.sin(t[k]), z] for z in (-h, h)]) @ r.T + c
        ax.plot(*seg.T, color=color, lw=1.2)


def draw(sc, sol, path):
    """The hand's geoms at the posture, the object, and the contact forces (arrows)."""
    m = sc.hand.model
    d = mujoco.MjData(m)
    d.qpos[:] = sc.qpos
    mujoco.mj_forward(m, d)
    fig = plt.figure(figsize=(10, 5))
    forces = sol.object_forces
    scale = 0.03 / max(1e-9, np.max(np.linalg.norm(forces, axis=1)))
    for k, (elev, azim) in enumerate(((20, -60), (5, -90))):
        ax = fig.add_subplot(1, 2, k + 1, projection="3d")
        for g in range(m.ngeom):
            obj = int(m.geom_bodyid[g]) == sc.object_body
            color = "tab:orange" if obj else "0.45"
            kind = m.geom_type[g]
            if kind == mujoco.mjtGeom.mjGEOM_CAPSULE:
                _capsule(ax, d, g, m, color)
            elif kind == mujoco.mjtGeom.mjGEOM_BOX:
                _box(ax, d, g, m, color)
            elif kind == mujoco.mjtGeom.mjGEOM_CYLINDER:
                _cylinder(ax, d, g, m, color)
            elif kind == mujoco.mjtGeom.mjGEOM_SPHERE:
                ax.scatter(*d.geom_xpos[g], s=(2e4 * m.geom_size[g, 0]) ** 2 / 40, color=color)
        for i, (c, f) in enumerate(zip(sc.contacts, forces), start=1):
            p = c.position
            ax.quiver(*p, *(f * scale), color="tab:red", lw=2)
            if k == 0:  # labels in the first view only (they overlap in the side view)
                ax.text(*(p + f * scale * 1.1), f"{i}: {np.linalg.norm(f):.2f} N", fontsize=8)
        w = sc.weight[:3] * scale
        ax.quiver(*sc.grasp.center, *w, color="tab:blue", lw=2)
        if k == 0:
            ax.text(
                *(sc.grasp.center + w * 1.1),
                f"load {np.linalg.norm(sc.weight[:3]):.2f} N",
                fontsize=8,
                color="tab:blue",
            )
        lo, hi = np.min(d.geom_xpos, axis=0) - 0.03, np.max(d.geom_xpos, axis=0) + 0.03
        span = np.max(hi - lo) / 2
        mid = (lo + hi) / 2
        ax.set(
            xlim=(mid[0] - span, mid[0] + span),
            ylim=(mid[1] - span, mid[1] + span),
            zlim=(mid[2] - span, mid[2] + span),
            xlabel="x [m]",
            ylabel="y [m]",
            zlabel="z [m]",
        )
        ax.view_init(elev, azim)
        ax.tick_params(labelsize=7)
    fig.suptitle(f"{sc.name}: optimal contact forces (red), load on the object (blue)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scene", nargs="?", default=str(ROOT / "examples/hands/hand16_box.xml"))
    ap.add_argument(
        "--out",
        type=Path,
        default=Path("results", "mujoco_hand"),
        metavar="DIR",
        help="folder for the files this example writes (default: %(default)s)",
    )
    args = ap.parse_args(argv)
    if args.out.suffix.lower() == ".png":  # the old form took a picture path
        ap.error(f"--out takes a folder (SCENE.png is written in it), got {args.out}")
    hand = load_hand(args.scene)  # 1. the hand: joints, limits, its actuators
    print(hand.describe())
    q = hand.model.key_qpos[0][hand.qpos_adr]  # posture from the keyframe
    sc = grasp_at(hand, q, "object", keyframe="grasp", name=Path(args.scene).stem)  # 2.
    print(sc.describe())
    # 3. optimal forces within the actuators' limits, planned with mu / 1.2: MuJoCo's soft
    # contacts creep at the friction cone's edge (planned on it, this pinch slips 12.5 mm)
    sol = gf.solve(sc.problem.with_options(friction_safety=1.2), sc.weight)
    print(f"solve: {sol.status}; normal forces {np.round(sol.normal_forces, 3)} N")
    print(f"joint torques {np.round(sol.joint_torques, 4)} N·m")
    print(f"controls (data.ctrl) {np.round(sc.controls(sol), 4)}")
    res = gf.verify(sc, sol)  # 4. MuJoCo drives the model by those controls: held? hold factor?
    print(res.summary())
    args.out.mkdir(parents=True, exist_ok=True)
    picture = args.out / f"{Path(args.scene).stem}.png"
    draw(sc, sol, picture)  # 5. picture
    print(f"wrote {picture}")
    return 0 if res.held else 1


if __name__ == "__main__":
    raise SystemExit(main())

"""Per hand: load, contacts (grasp_at), solve, controls and verify (0.4 s hold) times [s].

Run: PYTHONPATH=src python benchmarks/mujoco_hands.py   (needs gymnasium-robotics's assets)
"""

from __future__ import annotations

import importlib.util
import time
from pathlib import Path

import mujoco

import graspforce as gf
from graspforce.mujoco import grasp_at, load_hand


def _timed(f):
    t = time.perf_counter()
    out = f()
    return out, time.perf_counter() - t


def shadow(assets: Path):
    path = str(assets / "hand" / "manipulate_block.xml")
    m = mujoco.MjModel.from_xml_path(path)
    d = mujoco.MjData(m)
    for a in range(m.nu):  # close the fingers with the hand's own servos
        name, (lo, hi) = m.actuator(a).name, m.actuator_ctrlrange[a]
        if any(k in name for k in ("FFJ", "MFJ", "RFJ", "LFJ")) and name[-1] in "12":
            d.ctrl[a] = 0.6 * hi
        share = {"THJ4": 0.8 * hi, "THJ3": 0.5 * hi, "THJ1": 0.5 * hi, "THJ0": 0.3 * lo}
        d.ctrl[a] = share.get(name[-4:], d.ctrl[a])
    for _ in range(1000):
        mujoco.mj_step(m, d)
    hand, t_load = _timed(lambda: load_hand(path))
    obj = m.body("object").id
    adr = m.jnt_qposadr[m.body_jntadr[obj]]
    q, pose = d.qpos[hand.qpos_adr], d.qpos[adr : adr + 7]
    sc, t_contacts = _timed(lambda: grasp_at(hand, q, "object", object_pose=pose))
    sol, t_solve = _timed(lambda: gf.solve(sc.problem, sc.weight))
    _, t_ctrl = _timed(lambda: sc.controls(sol))
    res, t_verify = _timed(lambda: gf.verify(sc, sol, hold_factor=False))
    return "shadow (block, palm up)", t_load, t_contacts, t_solve, t_ctrl, t_verify, res.held


def main():
    spec = importlib.util.find_spec("gymnasium_robotics")
    if spec is None:
        raise SystemExit("gymnasium-robotics is not installed (pip install --no-deps ...)")
    assets = Path(spec.origin).parent / "envs" / "assets"
    print(f"{'hand':26s} {'load':>7s} {'contacts':>9s} {'solve':>7s} {'controls':>9s} "
          f"{'verify':>7s}  held")  # fmt: skip
    for row in (shadow(assets),):
        name, *times, held = row
        print(f"{name:26s} " + " ".join(f"{t:8.4f}" for t in times) + f"  {held}")


if __name__ == "__main__":
    main()

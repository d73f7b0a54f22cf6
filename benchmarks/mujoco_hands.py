"""Per hand: load, contacts (grasp_at), solve, controls and verify (0.4 s hold) times [s].

Run: PYTHONPATH=src python benchmarks/mujoco_hands.py   (needs gymnasium-robotics's assets)
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

import graspforce as gf
from _shadow import gymnasium_assets, shadow_on_block, shadow_scenario
from graspforce.mujoco import load_hand


def _timed(f):
    t = time.perf_counter()
    out = f()
    return out, time.perf_counter() - t


def shadow(assets: Path):
    path, _, d = shadow_on_block(assets)  # closed by the hand's own servos
    hand, t_load = _timed(lambda: load_hand(path))
    sc, t_contacts = _timed(lambda: shadow_scenario(hand, d))
    sol, t_solve = _timed(lambda: gf.solve(sc.problem, sc.weight))
    _, t_ctrl = _timed(lambda: sc.controls(sol))
    res, t_verify = _timed(lambda: gf.verify(sc, sol, hold_factor=False))
    return "shadow (block, palm up)", t_load, t_contacts, t_solve, t_ctrl, t_verify, res.held


def main():
    assets = gymnasium_assets()
    if assets is None:
        raise SystemExit("gymnasium-robotics is not installed (pip install --no-deps ...)")
    print(f"{'hand':26s} {'load':>7s} {'contacts':>9s} {'solve':>7s} {'controls':>9s} "
          f"{'verify':>7s}  held")  # fmt: skip
    for row in (shadow(assets),):
        name, *times, held = row
        print(f"{name:26s} " + " ".join(f"{t:8.4f}" for t in times) + f"  {held}")


if __name__ == "__main__":
    main()

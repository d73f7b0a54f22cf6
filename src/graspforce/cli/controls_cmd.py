"""``graspforce controls MODEL.xml --object BODY``: the data.ctrl that holds the object.

Solves the grasp MuJoCo's collision finds at the posture (keyframe or qpos0) under the
scene's gravity (or --gravity) and prints, per actuator, the control with which the hand's
own actuators make the optimal forces (:meth:`graspforce.mujoco.MujocoScenario.controls`).
Exit codes: 0 controls printed, 1 no forces (infeasible) or a control beyond its
ctrlrange, 2 bad input.
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from ..errors import InputError
from ..solvers import methods, solve
from .verify_cmd import _scene, add_friction_safety, add_scene_args, with_friction_safety


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "controls",
        help="the data.ctrl with which an MJCF hand's own actuators hold the object",
        description="Solve an MJCF scene's grasp at its posture and print the controls "
        "(data.ctrl) of the hand's actuators that produce the optimal contact forces.",
    )
    p.add_argument("grasp", metavar="MODEL", help="an MJCF/URDF scene (.xml/.urdf)")
    add_scene_args(p)
    add_friction_safety(p)
    p.add_argument("--method", default="socp", help=f"one of: {', '.join(methods())}")
    p.add_argument("--json", action="store_true", help="print the controls as JSON")
    return p


def run(args: argparse.Namespace) -> int:
    sc = _scene(args)
    sol = solve(with_friction_safety(sc.problem, args), sc.weight, method=args.method)
    if not sol.found:
        print(f"{sc.name}: {args.method} found no forces ({sol.status}); no controls")
        return 1
    try:
        ctrl = sc.controls(sol)
    except InputError as e:
        print(f"{sc.name}: {e}")
        return 1
    m = sc.hand.model
    names = [m.actuator(a).name or f"actuator{a}" for a in range(m.nu)]
    if args.json:
        print(json.dumps({"name": sc.name, "controls": dict(zip(names, map(float, ctrl)))}))
        return 0
    print(f"{sc.name}: {len(sc.contacts)} contacts, objective {sol.objective:.4g}")
    for n, c, lo, hi in zip(names, ctrl, m.actuator_ctrlrange[:, 0], m.actuator_ctrlrange[:, 1]):
        print(f"  {n:24s} {c: .6g}   (ctrlrange [{lo:.4g}, {hi:.4g}])")
    return 0 if np.all(np.isfinite(ctrl)) else 1

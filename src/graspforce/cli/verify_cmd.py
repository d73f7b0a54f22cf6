"""``graspforce verify GRASP [--method M]``: simulate the optimal forces in MuJoCo.

Exit codes: 0 held, 1 slips (or no forces: the load is infeasible), 2 bad input.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from ..errors import InputError, NoContactError
from ..solvers import methods, solve
from .common import resolve_target, solving, status


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "verify",
        help="simulate a grasp's optimal forces in MuJoCo: held (exit 0) or slips (exit 1)",
        description="Solve the grasp, then simulate it in MuJoCo with the internal forces "
        "scaled by --squeeze (1.05 = a 5 % margin): the hand driven by tau = J^T lambda "
        "(paper grasps, MJCF hands) or force pads along the normals (grasp files). Reports "
        "drift, rotation, per-contact forces and the hold factor (smallest squeeze that holds).",
    )
    p.add_argument(
        "grasp",
        metavar="GRASP",
        help="tip, tripod, cylinder (optionally :soft), a grasp file, or an MJCF/URDF scene "
        "(.xml/.urdf, with --object)",
    )
    p.add_argument("--method", default="socp", help=f"one of: {', '.join(methods())}")
    p.add_argument("--model", default="hard", help="contact model of a paper grasp")
    p.add_argument(
        "--squeeze", type=float, default=None, help="internal-force scale k (default 1.05; 1 own)"
    )
    p.add_argument(
        "--mode",
        choices=("own", "torques", "pads"),
        default=None,
        help="own: an MJCF scene's own model driven by its actuators (default for scenes); "
        "torques: the hand driven by tau = J^T lambda; pads: force pads",
    )
    add_scene_args(p, "of an MJCF scene ")
    add_friction_safety(p)
    p.add_argument("--pads", action="store_true", help="force pads even for a hand grasp")
    p.add_argument("--duration", type=float, default=None, help="simulated time [s]")
    p.add_argument("--no-hold-factor", action="store_true", help="skip the hold-factor search")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    return p


def add_scene_args(p: argparse.ArgumentParser, of: str = "") -> None:
    """The options that place an MJCF/URDF hand on its object (verify, controls)."""
    p.add_argument("--object", help=f"object body {of}(its subtree is the object)")
    p.add_argument(
        "--keyframe", help=f"keyframe {of}holding the posture (default: the first, if any)"
    )
    p.add_argument(
        "--posture",
        metavar="Q1,Q2,...",
        help=f"hand joint values {of}[rad or m], model joint order (default: the "
        "keyframe's, else qpos0)",
    )
    p.add_argument("--gravity", metavar="X,Y,Z", help=f"gravity {of}[m/s^2] (default: the scene's)")
    p.add_argument(
        "--distance",
        type=float,
        metavar="METRES",
        help="also take hand-object geom pairs at most this far apart as contacts (for mesh "
        "fingers MuJoCo's collision misses)",
    )


def _scene(args):
    """An MJCF/URDF scene: the posture from --keyframe (default: the first keyframe, else
    qpos0), contacts from MuJoCo's collision detection."""
    from ..mujoco._require import mujoco
    from ..mujoco.contacts import grasp_at
    from ..mujoco.hand import load_hand

    if not args.object:
        raise InputError("an MJCF/URDF scene needs --object BODY (the object's body name)")
    if args.distance is not None and not (np.isfinite(args.distance) and args.distance >= 0):
        raise InputError(f"--distance must be a finite gap >= 0 [m], got {args.distance}")
    hand = load_hand(args.grasp)
    m = hand.model
    key = args.keyframe if args.keyframe is not None else (0 if m.nkey else None)
    if key is None:
        qpos = m.qpos0
    else:
        mj = mujoco()
        k = key if isinstance(key, int) else mj.mj_name2id(m, mj.mjtObj.mjOBJ_KEY, key)
        if k < 0:
            names = [m.key(i).name for i in range(m.nkey)]
            raise InputError(f"no keyframe named {key!r}; the model has {names}")
        qpos = m.key_qpos[k]
    q = qpos[hand.qpos_adr] if args.posture is None else _posture(args.posture)
    gravity = (
        None if getattr(args, "gravity", None) is None else _posture(args.gravity, "--gravity")
    )
    try:
        return grasp_at(
            hand,
            q,
            args.object,
            keyframe=key,
            gravity=gravity,
            distance=args.distance,
            name=Path(args.grasp).name,
        )
    except NoContactError:
        raise InputError(_no_contact(args, key)) from None


def _no_contact(args, key) -> str:
    """The no-contact error in the command line's words: where the posture came from and
    which options set it (no key only when the model has no keyframe: _scene's default)."""
    if args.posture is not None:
        where = "the --posture given"
    elif key is not None:
        where = f"keyframe {key!r}"
    else:
        where = "the model's qpos0 (it has no keyframe)"
    return (
        f"the hand does not touch {args.object!r} at {where}: give --keyframe NAME or "
        "--posture Q1,Q2,... with the fingers on the object, or --distance METRES for mesh "
        "fingers the collision misses"
    )


def add_friction_safety(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--friction-safety",
        type=float,
        default=None,
        metavar="ETA",
        help="plan with mu/ETA (ETA >= 1; default: the grasp's own, 1 for a scene): MuJoCo's "
        "soft contacts creep at the cone's edge, so forces planned on it may slip",
    )


def with_friction_safety(problem, args):
    """The problem planned with --friction-safety, when given (ForceProblem.with_options)."""
    eta = getattr(args, "friction_safety", None)
    return problem if eta is None else problem.with_options(friction_safety=eta)


def _posture(text: str, flag: str = "--posture") -> np.ndarray:
    try:
        return np.array([float(v) for v in text.split(",")])
    except ValueError as e:
        raise InputError(f"{flag} must be comma-separated numbers, got {text!r}") from e


def _result_json(res, name, method):
    return {
        "name": name,
        "method": method,
        "held": res.held,
        "squeeze": res.squeeze,
        "mode": res.mode,
        "drift_mm": res.drift_mm,
        "rotation_deg": res.rotation_deg,
        "hold_factor": None
        if res.hold_factor is None or not np.isfinite(res.hold_factor)
        else res.hold_factor,
        "contacts": [
            {
                "index": c.index + 1,
                "prescribed": [float(v) for v in c.prescribed],
                "simulated": [float(v) for v in c.simulated],
            }
            for c in res.contacts
        ],
        "settings": res.settings,
    }


def run(args: argparse.Namespace) -> int:
    if args.squeeze is not None and not (np.isfinite(args.squeeze) and args.squeeze >= 0):
        raise InputError(f"--squeeze must be a finite number >= 0, got {args.squeeze}")
    if Path(args.grasp).suffix.lower() in (".xml", ".urdf", ".mjcf"):
        status(f"loading {args.grasp} and finding its contacts (MuJoCo)")
        sc = _scene(args)
        subject, wrench, name = sc, sc.weight, sc.name
    else:
        target = resolve_target(args.grasp, model=args.model)
        subject = target.scenario if target.scenario is not None else target.problem
        wrench, name = target.wrench, target.name
    problem = subject if not hasattr(subject, "problem") else subject.problem
    problem = with_friction_safety(problem, args)
    solving(args.method)
    sol = solve(problem, wrench, method=args.method)
    if not sol.found:
        print(f"{name}: {args.method} found no forces ({sol.status}); nothing to verify")
        return 1
    from ..mujoco.physics import verify

    settings = {} if args.duration is None else {"duration": args.duration}
    search = "" if args.no_hold_factor else ", then the hold-factor search (a few more runs)"
    # --squeeze None: the mode's default (1 for the own model, 1.05 for the other checks)
    at = "the default squeeze" if args.squeeze is None else f"squeeze {args.squeeze:g}"
    status(f"simulating the grasp in MuJoCo at {at}{search}")
    res = verify(
        subject,
        sol,
        squeeze=args.squeeze,
        hold_factor=not args.no_hold_factor,
        pads=args.pads,
        mode=args.mode,
        **settings,
    )
    if args.json:
        print(json.dumps(_result_json(res, name, args.method), indent=2))
    else:
        print(f"grasp: {name}   method: {args.method}")
        print(res.summary())
        if not res.held and problem.friction_safety == 1.0:
            print("  (planned on the friction cone's edge: try --friction-safety 1.2)")
    return 0 if res.held else 1

"""``graspforce export GRASP --mjcf FILE``: write a paper grasp (hand + object) as MJCF."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..errors import InputError
from .common import resolve_target, status


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "export",
        help="write a paper grasp (the 25-DOF hand holding its object) as a MuJoCo MJCF file",
        description="Write the hand (DH chains as MJCF bodies, joint limits, torque-limited "
        "motors), the object (free body) and the planned contacts (sites contact_1, ...) "
        "of a paper grasp, posture in keyframe 'grasp'.",
    )
    p.add_argument("grasp", metavar="GRASP", help="tip, tripod or cylinder (optionally :soft)")
    p.add_argument("--mjcf", required=True, metavar="FILE", help="output file (.xml)")
    p.add_argument("--model", default="hard", help="contact model (hard or soft)")
    return p


def run(args: argparse.Namespace) -> int:
    out = Path(args.mjcf)
    if out.suffix.lower() != ".xml":
        raise InputError(f"--mjcf must end in .xml, got {out.name}")
    target = resolve_target(args.grasp, model=args.model)
    if target.scenario is None:
        raise InputError(
            f"{args.grasp!r} is a grasp file without a hand; export writes the paper grasps "
            "(tip, tripod, cylinder) of the built-in hand"
        )
    from ..mujoco.mjcf import export

    status(f"writing the MJCF scene {out}")
    export(target.scenario, out)
    print(f"wrote {out} ({target.name}, {len(target.scenario.contacts)} contacts)")
    return 0

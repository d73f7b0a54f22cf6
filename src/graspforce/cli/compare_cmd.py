"""``graspforce compare GRASP_FILE_OR_SCENARIO``: every method on one problem, side by side."""

from __future__ import annotations

import argparse
import json
import math

from ..errors import InputError
from .common import MAX_SEGMENTS, compile_note, resolve_target, segments_arg, status


def _segments(text: str) -> tuple[int, ...]:
    return tuple(segments_arg(v) for v in text.split(","))


def _finite(obj):
    """JSON has no NaN/inf: non-finite numbers become null (as in ``solve --json``)."""
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_finite(v) for v in obj]
    if hasattr(obj, "tolist"):
        return _finite(obj.tolist())
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    return obj


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "compare",
        help="run every method on one problem and print forces, objectives, times, %% diffs",
        description="Solve one grasp (file or paper grasp) with every method and print the "
        "forces, both objectives, solve times and percent differences from socp (relative to "
        "the largest contact force, as in the paper's Tables 4-9).",
    )
    p.add_argument("grasp", metavar="GRASP_FILE_OR_SCENARIO")
    p.add_argument("--model", default="hard", help="contact model of a paper grasp")
    p.add_argument("--methods", default=None, help="comma-separated methods (default: all)")
    p.add_argument(
        "--segments",
        type=_segments,
        default=(4, 10, 20),
        help=f"n_s values for the linear method, each 3..{MAX_SEGMENTS} (default 4,10,20)",
    )
    p.add_argument("--repeat", type=int, default=5, help="solves per method; median time")
    p.add_argument("--json", action="store_true", help="machine-readable records")
    return p


def run(args: argparse.Namespace) -> int:
    from ..solvers.compare import compare

    target = resolve_target(args.grasp, model=args.model)
    methods = None if args.methods is None else [m.strip() for m in args.methods.split(",")]
    if methods is not None and not all(methods):
        raise InputError("--methods must be a comma-separated list of method names")
    from ..solvers import methods as available

    chosen = methods or list(available())
    status(f"solving with {len(chosen)} methods, {args.repeat} times each{compile_note(chosen)}")
    table = compare(
        target.problem, target.wrench, methods=methods, segments=args.segments, repeat=args.repeat
    )
    if args.json:
        print(json.dumps(_finite(table.records()), indent=2, allow_nan=False))
    else:
        print(f"grasp: {target.name}")
        print(table.format_text())
    return 0 if any(r.solution.found for r in table.rows) else 1

"""``graspforce solve GRASP_FILE [--method M] [--json]``."""

from __future__ import annotations

import argparse

from ..errors import InputError
from ..solvers import methods, solve
from .common import (
    MAX_SEGMENTS,
    dump_json,
    resolve_target,
    segments_arg,
    solution_json,
    solution_text,
    solving,
)


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "solve",
        help="solve one grasp file (or paper grasp) and print the forces",
        description="Solve the grasp force problem described in a JSON/YAML grasp file "
        "(or a paper grasp: tip, tripod, cylinder[:soft]). Exit 0 solved, 1 infeasible, "
        "2 bad input.",
    )
    p.add_argument("grasp", metavar="GRASP_FILE", help="grasp file (.json/.yaml) or paper grasp")
    p.add_argument("--method", default=None, help=f"one of: {', '.join(methods())} (default socp)")
    p.add_argument(
        "--segments",
        type=segments_arg,
        default=None,
        help=f"cone edges for --method linear (3..{MAX_SEGMENTS})",
    )
    p.add_argument("--model", default="hard", help="contact model for a paper grasp")
    p.add_argument("--json", action="store_true", help="print machine-readable JSON")
    return p


def run(args: argparse.Namespace) -> int:
    target = resolve_target(args.grasp, model=args.model)
    method = args.method or target.method or "socp"
    options = {}
    if args.segments is not None:
        if method != "linear":
            raise InputError("--segments applies only to --method linear")
        options["segments"] = args.segments
    solving(method, options)
    sol = solve(target.problem, target.wrench, method=method, **options)
    if args.json:
        print(dump_json(solution_json(sol, target.name)))
    else:
        print(solution_text(sol, target.name))
    # 1: no forces found (infeasible, or the solver stopped short; the status says which)
    return 0 if sol.found else 1

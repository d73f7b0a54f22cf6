"""``graspforce show GRASP_OR_FILE [--out FILE.png] [--html FILE.html]``: draw a grasp and its
optimal forces, as a picture and/or an interactive 3-D page. Exit 1 when no forces were found
(infeasible load, or the solver stopped short): the picture says so."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..errors import InputError
from ..solvers import methods, solve
from .common import resolve_target, solving, status


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "show",
        help="draw a paper grasp (hand, object, contacts, forces, cones) or a grasp file",
        description="Draw the hand posture, the object, the contact frames and (unless "
        "--no-solve) the optimal contact forces with their friction cones: to a picture "
        "(--out, .png/.pdf/.svg) and/or a self-contained interactive 3-D HTML page (--html: "
        "rotate, zoom, hover a contact for its forces, margin and joint torques; works "
        "offline). Exit 0 drawn with forces, 1 no forces found (the picture says "
        "'infeasible'), 2 bad input.",
    )
    p.add_argument(
        "grasp",
        metavar="GRASP_OR_FILE",
        help="tip, tripod, cylinder (optionally :soft) or a grasp file",
    )
    p.add_argument("--out", default=None, help="output image (.png, .pdf or .svg)")
    p.add_argument("--html", default=None, metavar="FILE.html", help="interactive 3-D page")
    p.add_argument("--model", default="hard", help="contact model of a paper grasp")
    p.add_argument("--method", default="socp", help=f"one of: {', '.join(methods())}")
    p.add_argument("--no-solve", action="store_true", help="draw the geometry only")
    return p


def _check_outputs(args) -> tuple[Path | None, Path | None]:
    if args.out is None and args.html is None:
        raise InputError("give --out FILE.png and/or --html FILE.html")
    out = None if args.out is None else Path(args.out)
    if out is not None and out.suffix.lower() not in (".png", ".pdf", ".svg"):
        raise InputError(f"--out must end in .png, .pdf or .svg, got {out.name}")
    html = None if args.html is None else Path(args.html)
    if html is not None and html.suffix.lower() not in (".html", ".htm"):
        raise InputError(f"--html must end in .html or .htm, got {html.name}")
    return out, html


def run(args: argparse.Namespace) -> int:
    out, html = _check_outputs(args)
    target = resolve_target(args.grasp, model=args.model)
    sol = None
    if not args.no_solve:
        solving(args.method)
        sol = solve(target.problem, target.wrench, method=args.method)
    from .. import viz

    written = []
    if out is not None:
        status(f"rendering {out}")
        if target.scenario is not None:
            viz.draw_scenario(target.scenario, sol, out)
        else:
            viz.draw_problem(target.problem, sol, out, title=target.name)
        written.append(str(out))
    if html is not None:
        status(f"writing the interactive page {html}")
        if target.scenario is not None:
            fig = viz.scenario_figure(target.scenario, sol)
        else:
            fig = viz.problem_figure(target.problem, sol, title=target.name)
        viz.write_html(fig, html)
        written.append(str(html))
    outcome = "" if sol is None else f" ({args.method}: {sol.status})"
    print(f"wrote {' and '.join(written)}{outcome}")
    return 0 if sol is None or sol.found else 1

"""``graspforce robustness [GRASP_OR_FILE] ...``: probability of failure under contact
uncertainty (Monte Carlo), the Table 10 replica, p_f(kappa) figures and sensitivities."""

from __future__ import annotations

import argparse
import os

from ..errors import InputError
from .common import compile_note, status


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "robustness",
        help="probability of grasp failure under contact-location uncertainty",
        description="Monte Carlo probability of grasp failure when the contacts land "
        "elsewhere than planned (paper Table 10, eqs. 25-28). Without GRASP: the paper's "
        "grasps (tip, tripod, cylinder; hard and soft). Writes DIR/robustness.parquet "
        "(per-sample rows), summary tables, DIR/robustness.md and p_f(kappa) PNGs.",
    )
    p.add_argument(
        "grasp",
        nargs="*",
        metavar="GRASP_OR_FILE",
        help="grasp file (.json/.yaml) or paper grasp (tip, tripod, cylinder[:soft])",
    )
    p.add_argument(
        "--method",
        action="append",
        default=None,
        help="method (repeatable; 'linear:10' = 10 segments); default: socp for a file, the "
        "paper's methods (lmi, nonlinear, linear:4/10/20) for paper grasps",
    )
    p.add_argument("--sigma-mm", type=float, default=2.0, help="SD of each offset [mm] (2)")
    p.add_argument("--mu-cv", type=float, default=0.0, help="friction coefficient of variation")
    p.add_argument(
        "--samples", type=int, default=2000, help="draws per grasp (2000; at most --max-samples)"
    )
    p.add_argument(
        "--rel-halfwidth",
        type=float,
        default=None,
        help="stop when the CI half-width <= this fraction of p_f (then --max-samples caps)",
    )
    p.add_argument(
        "--max-samples", type=int, default=200_000, help="largest number of draws (200000)"
    )
    p.add_argument("--kappa", type=float, nargs="+", default=[1.1, 1.25, 1.5])
    p.add_argument(
        "--criterion",
        action="append",
        default=None,
        choices=("grip", "replan", "rerun", "reach"),
        help="repeatable; default grip and replan",
    )
    p.add_argument("--jacobian", default="auto", choices=("auto", "follow", "fixed"))
    p.add_argument("--seed", type=int, default=0)
    g = p.add_mutually_exclusive_group()
    g.add_argument(
        "--workers", type=int, default=1, help="local processes (default 1; 0 = one per CPU core)"
    )
    g.add_argument("--scheduler", default=None, help="Dask scheduler address tcp://host:port")
    p.add_argument("--out", default="robustness_out", help="output directory")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument(
        "--html",
        action="store_true",
        help="also write DIR/robustness.html: the report with interactive p_f(kappa) figures",
    )
    return p


def run(args: argparse.Namespace) -> int:
    from ..io.atomic import ensure_writable_dir
    from ..io.sources import is_paper_grasp
    from ..robustness import PAPER_METHODS, parse_method, robustness
    from ..robustness.report import write_report

    if args.sigma_mm < 0:
        raise InputError(f"--sigma-mm must be >= 0, got {args.sigma_mm}")
    if args.samples > args.max_samples:  # every draw is a row in memory: keep it bounded
        raise InputError(
            f"--samples {args.samples} is more than --max-samples {args.max_samples}; "
            "raise --max-samples to draw more"
        )
    sources = args.grasp or None
    paper_only = sources is None or all(is_paper_grasp(s) for s in sources)
    methods = args.method or (list(PAPER_METHODS) if paper_only else ["socp"])
    for m in methods:
        parse_method(m)  # unknown names fail here, before any sampling
    ensure_writable_dir(args.out)  # and an unwritable --out too
    grasps = ", ".join(sources) if sources else "the paper's grasps, hard and soft"
    draws = (
        f"{args.samples} samples each"
        if args.rel_halfwidth is None
        else f"samples until the CI half-width is {args.rel_halfwidth:g} p_f "
        f"(at most {args.max_samples})"
    )
    compiled = compile_note([parse_method(m)[0] for m in methods])
    status(f"planning {grasps} with {', '.join(methods)}, then drawing {draws}{compiled}")
    result = robustness(
        sources,
        method=methods,
        sigma=args.sigma_mm * 1e-3,
        samples=args.samples,
        criteria=tuple(args.criterion or ("grip", "replan")),
        kappas=tuple(args.kappa),
        seed=args.seed,
        workers=args.workers,
        scheduler=args.scheduler,
        rel_halfwidth=args.rel_halfwidth,
        max_samples=args.max_samples,
        jacobian=args.jacobian,
        mu_cv=args.mu_cv,
        progress=not args.no_progress,
    )
    status(f"writing the rows, tables and figures to {args.out}")
    paths = result.to_parquet(args.out)
    md = write_report(result, args.out)
    print(f"rows: {paths['robustness']} ({len(result.samples)} rows)")
    print(f"report: {md}")
    if args.html:
        from ..robustness.report import write_html_report

        print(f"interactive report: {write_html_report(result, args.out)}")
    for note in result.cases.notes:
        if note:
            print(f"note: {note}")
    if len(result.curves):
        k = result.settings["kappas"][0]
        crit = result.settings["criteria"][0]
        print(f"\np_f at kappa = {k} ({crit}):")
        print(result.table10(crit, k).to_string())
    print(f"\nwritten to {os.path.abspath(args.out)}")
    if not len(result.samples):
        print("no plan could be made for any grasp and method: nothing was sampled")
        return 1
    return 0

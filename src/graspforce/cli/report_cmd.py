"""``graspforce report DIR [--out DIR2]``: report.md + PNGs from a study's result rows."""

from __future__ import annotations

import argparse


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "report",
        help="write the study report (Tables 3-9, comparisons, figures) from result rows",
        description="Regenerate the paper's tables and figures from DIR/results.parquet "
        "(written by 'graspforce study') into DIR2/report.md with PNGs beside it. "
        "Exit 0 on success, 2 on bad input.",
    )
    p.add_argument("results", metavar="DIR", help="study directory (or a results .parquet)")
    p.add_argument("--out", metavar="DIR2", help="output directory (default: DIR)")
    p.add_argument(
        "--html",
        action="store_true",
        help="also write DIR2/report.html: the same report as one self-contained page with "
        "interactive figures (hover for values; works offline)",
    )
    return p


def run(args: argparse.Namespace) -> int:
    from pathlib import Path

    from ..report import write_report
    from ..study.rows import read_metadata, read_rows
    from .common import status

    status(f"reading the result rows of {args.results}")
    rows = read_rows(args.results)
    src = Path(args.results)
    out = args.out or (src if src.is_dir() else src.parent)
    meta = read_metadata(args.results)
    status(f"writing the report's tables and figures to {out}")
    path = write_report(rows, out, meta)
    print(f"report written to {path} ({len(rows)} rows)")
    if args.html:
        from ..report.interactive import write_html_report

        status(f"writing the interactive report to {out}")
        print(f"interactive report written to {write_html_report(rows, out, meta)}")
    return 0

"""``report.md``: the study's tables and figures as one Markdown document.

:func:`write_report` reads nothing but the rows (and, for the run's header, the file's
metadata), writes the PNGs beside ``report.md`` and then ``report.md`` itself, each file
atomically (temporary file in the same directory + ``os.replace``).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import pandas as pd

from ..io.atomic import ensure_writable_dir, write_text
from .capacity import capacity_table
from .fidelity import PAPER_COMPARISON_TABLES, paper_comparison
from .figures import write_figures
from .paper import CITATION, PAPER_FORCES
from .tables import (
    Table,
    comparisons,
    grasps,
    percent_differences,
    representative_forces,
    table3,
    variant_order,
)

__all__ = ["build_tables", "render", "render_table", "write_report"]

_PAPER_TABLES = (  # (paper's number, grasp, model)
    (4, "tip", "hard"),
    (5, "tip", "soft"),
    (6, "cylinder", "hard"),
    (7, "cylinder", "soft"),
)


def _cell(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def render_table(t: Table) -> str:
    """A Markdown pipe table with its title and notes."""
    lines = [f"### {t.title}", ""]
    if t.rows:
        lines.append("| " + " | ".join(_cell(h) for h in t.headers) + " |")
        lines.append("|" + "|".join("---" for _ in t.headers) + "|")
        lines += ["| " + " | ".join(_cell(c) for c in r) + " |" for r in t.rows]
    else:
        lines.append("_no rows for this table in these results_")
    if t.notes:
        lines.append("")
        lines += [f"- {n}" for n in t.notes]
    lines.append("")
    return "\n".join(lines)


def build_tables(df: pd.DataFrame, paper: bool = False) -> dict[str, Table | list[Table]]:
    """Every table of the report, computed from the rows: keys ``table3``, ``table4``..
    ``table9`` (those whose grasp/model is present), ``comparisons`` (list of six); with
    ``paper``, also ``paper4``..``paper7``: the paper's cells beside ours at its
    representative load (:mod:`.fidelity`, solved, not read from the rows)."""
    out: dict[str, Any] = {"table3": table3(df)}
    present = set(zip(df["grasp"], df["model"]))
    for num, g, m in _PAPER_TABLES:
        if (g, m) in present:
            t = representative_forces(df, g, m)
            t.title = f"Table {num}: {t.title}"
            out[f"table{num}"] = t
    vs = variant_order(df)
    ref = "nonlinear" if "nonlinear" in vs else (vs[0] if vs else None)
    for num, g in ((8, "tip"), (9, "tripod")):
        if ref and (g, "hard") in present and len(vs) > 1:
            t = percent_differences(df, g, "hard", reference=ref)
            t.title = f"Table {num}: {t.title}"
            out[f"table{num}"] = t
    out["comparisons"] = comparisons(df)
    if paper:
        for num in PAPER_COMPARISON_TABLES:
            if (PAPER_FORCES[num]["grasp"], PAPER_FORCES[num]["model"]) in present:
                out[f"paper{num}"] = paper_comparison(num)
    return out


def _uses_paper_scenarios(meta: dict[str, Any]) -> bool:
    """True when the rows come from graspforce.scenarios (not a test stand-in)."""
    return (meta.get("settings") or {}).get("scenarios") == "graspforce.scenarios"


def _paper_section(tables: dict[str, Any]) -> list[str]:
    nums = [n for n in PAPER_COMPARISON_TABLES if f"paper{n}" in tables]
    if not nums:
        return []
    lines = ["## The paper's Tables 4-7 cell by cell (at its representative load)", "",
             "Inferred geometry and load: docs/fidelity.md. Solved here, not read from the "
             "rows: the study's sweep does not contain the paper's load.", ""]  # fmt: skip
    return lines + [render_table(tables[f"paper{n}"]) for n in nums]


def _run_section(df: pd.DataFrame, meta: dict[str, Any]) -> list[str]:
    counts = df["status"].value_counts()
    status = ", ".join(f"{k} {v}" for k, v in counts.items())
    lines = [
        "## Run",
        "",
        f"- Rows: {len(df)} ({status}); grasps {', '.join(grasps(df))}; "
        f"methods {', '.join(variant_order(df))}; directions "
        f"{df['direction'].nunique()}; magnitudes per direction "
        f"{df['magnitude_index'].nunique()}; seed(s) "
        f"{', '.join(str(s) for s in sorted(df['seed'].unique()))}.",
    ]
    if meta:
        rps = meta.get("rows_per_second")
        lines.append(
            f"- Recorded with the rows: wall time {meta.get('wall_time_s', float('nan')):.1f} s, "
            f"{rps:.1f} rows/s, executor {meta.get('executor')}, "
            f"graspforce {meta.get('graspforce_version')}, study id {meta.get('study_id')}."
            if rps
            else f"- Executor {meta.get('executor')}."
        )
        est = meta.get("estimate_full") or {}
        sec = est.get("seconds")
        if sec and sec == sec:
            lines.append(
                "- Estimated full default study (every grasp, model and method, 18 x 100 "
                "loads) from this run (an upper bound: this run's start-up overhead is "
                "charged to every solve): "
                f"~{sec / 60:.1f} min on {meta.get('workers')} worker(s)."
            )
    bad = df[~df["found"]]
    if len(bad):
        worst = bad.groupby(["grasp", "model", "variant"]).size().sort_values(ascending=False)
        lines.append(
            "- Solves without an answer: "
            + "; ".join(f"{g} {m} {v}: {n}" for (g, m, v), n in worst.head(8).items())
            + ("; ..." if len(worst) > 8 else "")
            + "."
        )
    lines.append("")
    return lines


def render(df: pd.DataFrame, figures: dict[str, Path], meta: dict[str, Any] | None = None) -> str:
    """The whole report as Markdown text."""
    tables = build_tables(df, paper=_uses_paper_scenarios(meta or {}))
    lines = [
        "# graspforce study report",
        "",
        f"Reproducing the study of {CITATION}. Every number below is computed from the "
        "result rows (`results.parquet`); the paper's published Table 3 figures are printed "
        "beside ours for reference only.",
        "",
        *_run_section(df, meta or {}),
        "## Solve times (Table 3)",
        "",
        render_table(tables["table3"]),
        "## Representative forces (Tables 4-7)",
        "",
    ]
    for num in (4, 5, 6, 7):
        if f"table{num}" in tables:
            lines.append(render_table(tables[f"table{num}"]))
    lines += _paper_section(tables)
    lines += ["## Percent differences between methods (Tables 8-9)", ""]
    for num in (8, 9):
        if f"table{num}" in tables:
            lines.append(render_table(tables[f"table{num}"]))
    lines += ["## The six comparisons of the paper's Results section", ""]
    lines += [render_table(t) for t in tables["comparisons"]]
    cap = capacity_table(df)
    if cap is not None:
        lines += ["## Capacity (extra load along Table 2's directions)", "", render_table(cap)]
    lines += ["## Figures", ""]
    captions = {
        "solve_time": "Solve time per method (log scale)",
        "grip_force": "Total grip force per method vs load magnitude",
        "lp_convergence": "Linear method: total normal force vs cone segments",
    }
    for name, p in figures.items():
        lines += [f"![{captions.get(name, name)}]({Path(p).name})", ""]
    return "\n".join(lines)


def write_report(
    rows: pd.DataFrame, out_dir: str | os.PathLike[str], meta: dict[str, Any] | None = None
) -> Path:
    """Write ``out_dir/report.md`` and its PNGs from the rows; returns the report's path."""
    out = ensure_writable_dir(out_dir)
    figures = write_figures(rows, out)
    path = out / "report.md"
    write_text(path, render(rows, figures, meta))
    return path

"""``report.md``: the study's tables and figures as one Markdown document.

:func:`write_report` reads nothing but the rows (and, for the run's header, the file's
metadata), writes the PNGs beside ``report.md`` and then ``report.md`` itself, each file
atomically (temporary file in the same directory + ``os.replace``).
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import pandas as pd

from ..io.atomic import ensure_writable_dir, write_text
from . import calculations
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

__all__ = ["CALCULATIONS", "build_tables", "marked", "render", "render_table", "write_report"]

#: The paper's calculations (:mod:`.calculations`) the report prints, by marker name: each is
#: written between ``<!-- numbers:NAME -->`` and ``<!-- /numbers -->`` so that
#: docs/paper_numbers.py (which writes the same tables into docs/fidelity.md) can check the report.
CALCULATIONS = ("table4-roles", "table6-cones", "table7-checks", "ratio-test")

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


def marked(name: str, text: str) -> str:
    """``text`` between the markers docs/paper_numbers.py fills and checks (block form)."""
    return f"<!-- numbers:{name} -->\n\n{text.strip()}\n\n<!-- /numbers -->\n"


def build_tables(
    df: pd.DataFrame, paper: bool = False, robustness: str | os.PathLike[str] | None = None
) -> dict[str, Table | list[Table]]:
    """Every table of the report, computed from the rows: keys ``table3``, ``table4``..
    ``table9`` (those whose grasp/model is present), ``comparisons`` (list of six); with
    ``paper``, also ``paper4``..``paper7``: the paper's cells beside ours at its
    representative load (:mod:`.fidelity`, solved, not read from the rows), the paper's
    calculations (:data:`CALCULATIONS`, :mod:`.calculations`) and ``table8-along-t`` (Table 8
    at one load along t beside our sweep median); with ``robustness`` (a robustness.md
    written by ``graspforce robustness``), ``table10``: its Table 10 beside the paper's."""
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
        out["table4-roles"] = calculations.table4_roles()
        out["table6-cones"] = calculations.table6_cones()
        out["table7-checks"] = calculations.table7_checks()
        out["ratio-test"] = calculations.ratio_test()
        if ("tip", "hard") in present:
            out["table8-along-t"] = calculations.table8_along_t(sweep=out.get("table8"))
    if robustness is not None:
        t10 = calculations.table10(robustness)
        if t10 is not None:
            out["table10"] = t10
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
    lines += [render_table(tables[f"paper{n}"]) for n in nums]
    lines += ["## The paper's calculations (Tables 4, 6, 7, 8)", "",
              "From the paper's printed cells (and, for Table 4, our solve at its load); the "
              "same tables as docs/fidelity.md's.", ""]  # fmt: skip
    lines += [marked(k, render_table(tables[k])) for k in CALCULATIONS if k in tables]
    return lines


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


def _table10_section(tables: dict[str, Any]) -> list[str]:
    if "table10" not in tables:
        return []
    return ["## Robustness (Table 10)", "", marked("table10", render_table(tables["table10"]))]


def render(
    df: pd.DataFrame,
    figures: dict[str, Path],
    meta: dict[str, Any] | None = None,
    robustness: str | os.PathLike[str] | None = None,
    tables: dict[str, Any] | None = None,
) -> str:
    """The whole report as Markdown text (``tables``: :func:`build_tables`' output, if
    already computed)."""
    if tables is None:
        tables = build_tables(df, paper=_uses_paper_scenarios(meta or {}), robustness=robustness)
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
    ]
    lines += _paper_section(tables)
    if "table8-along-t" in tables:
        lines += ["## Table 8 cell by cell (at one load along t)", "",
                  marked("table8-along-t", render_table(tables["table8-along-t"]))]  # fmt: skip
    lines += _table10_section(tables)
    lines += ["## At our own loads: representative forces (Tables 4-7 layout)", "",
              "The study's own representative load (not the paper's): "
              "direction 1 at the middle magnitude of our sweep.", ""]  # fmt: skip
    for num in (4, 5, 6, 7):
        if f"table{num}" in tables:
            lines.append(render_table(tables[f"table{num}"]))
    lines += ["## Over our own sweep: percent differences between methods (Tables 8-9)", ""]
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


def tables_json(tables: dict[str, Any], run: list[str] | None = None) -> str:
    """Every table's title, headers, formatted rows, notes and numbers (``data``, records)
    as JSON, and the run's header lines (``run``): ``tables.json``, the committed numbers
    docs/paper_numbers.py quotes, small enough to keep beside the report."""

    def one(t: Table) -> dict[str, Any]:
        data = None
        if t.data is not None:
            data = json.loads(t.data.to_json(orient="records", double_precision=15))
        return {"title": t.title, "headers": t.headers, "rows": t.rows, "notes": t.notes,
                "data": data}  # fmt: skip

    out: dict[str, Any] = {"run": [s for s in (run or []) if s.startswith("- ")]}
    for k, v in tables.items():
        out[k] = [one(t) for t in v] if isinstance(v, list) else one(v)
    return json.dumps(out, ensure_ascii=False, indent=1) + "\n"


def write_report(
    rows: pd.DataFrame,
    out_dir: str | os.PathLike[str],
    meta: dict[str, Any] | None = None,
    robustness: str | os.PathLike[str] | None = None,
) -> Path:
    """Write ``out_dir/report.md``, ``out_dir/tables.json`` (:func:`tables_json`) and the
    PNGs from the rows (``robustness``: a robustness.md whose Table 10 the report prints
    beside the paper's); returns the report's path."""
    out = ensure_writable_dir(out_dir)
    figures = write_figures(rows, out)
    tables = build_tables(rows, paper=_uses_paper_scenarios(meta or {}), robustness=robustness)
    path = out / "report.md"
    write_text(out / "tables.json", tables_json(tables, _run_section(rows, meta or {})))
    write_text(path, render(rows, figures, meta, tables=tables))
    return path

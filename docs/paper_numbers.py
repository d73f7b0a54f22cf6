"""One source for the paper-comparison numbers quoted in the documents.

Every number between ``<!-- numbers:NAME -->`` and ``<!-- /numbers -->`` in README.md,
docs/paper.md, docs/fidelity.md and docs/full-study/report.md is computed here, from

- the committed full-study results ``docs/full-study/tables.json`` (written by
  ``graspforce report`` beside report.md: every table of the report, its cells and numbers),
- the committed Table 10 replica ``docs/robustness/robustness.md``,
- and cheap deterministic calculations (:mod:`graspforce.report.calculations`: the paper's
  printed cells, and a few solves at the tip's inferred load; a few seconds).

The report's blocks are written by ``graspforce report`` itself (the same functions); this
script only checks them. Run from the repository root:

    PYTHONPATH=src python docs/paper_numbers.py            # print every block
    PYTHONPATH=src python docs/paper_numbers.py --check    # exit 1 if a document is out of date
    PYTHONPATH=src python docs/paper_numbers.py --write    # rewrite the blocks in README/docs
"""

from __future__ import annotations

import argparse
import functools
import json
import re
import sys
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
TABLES = ROOT / "docs" / "full-study" / "tables.json"
ROBUSTNESS = "docs/robustness/robustness.md"  # relative: the report prints the path as given
#: The documents this script writes (the report is written by ``graspforce report``).
WRITTEN = ("README.md", "docs/paper.md", "docs/fidelity.md")
REPORT = "docs/full-study/report.md"
#: Blocks each document must carry (a block removed by mistake fails the check).
REQUIRED = {
    "docs/paper.md": ("run-inline", "times", "tip-lp-inline", "table10"),
    "docs/fidelity.md": (
        "tip-targets",
        "table4-roles",
        "tip-lp",
        "table8-along-t",
        "ratio-test",
        "table6-cones",
        "table7-checks",
        "table3-verdicts",
        "table10",
    ),
    REPORT: (
        "table4-roles",
        "table6-cones",
        "table7-checks",
        "ratio-test",
        "table8-along-t",
        "table10",
    ),
}
MARKER = re.compile(r"<!-- numbers:(?P<name>[\w-]+) -->(?P<body>.*?)<!-- /numbers -->", re.S)


# ----------------------------------------------------------------- committed results
@functools.lru_cache(maxsize=1)
def study_tables() -> dict:
    """docs/full-study/tables.json as {key: Table} (lists of Tables for lists)."""
    from graspforce.report.tables import Table

    def one(d: dict) -> Table:
        data = pd.DataFrame(d["data"]) if d.get("data") is not None else None
        return Table(d["title"], d["headers"], d["rows"], d["notes"], data)

    raw = json.loads(TABLES.read_text(encoding="utf-8"))
    return {k: ([one(x) for x in v] if isinstance(v, list) else one(v)) for k, v in raw.items()
            if k != "run"} | {"run": raw.get("run", [])}  # fmt: skip


def _col(table, header: str) -> int:
    return table.headers.index(header)


def _t3_means() -> dict[tuple[str, str, str], float]:
    """{(variant, model, grasp): our mean solve time [s]} from Table 3."""
    t = study_tables()["table3"]
    out = {}
    for r in t.rows:
        for g in ("tip", "tripod", "cylinder"):
            h = f"{g} mean [s]"
            if h in t.headers and r[_col(t, h)] != "—":
                out[(r[0], {"HF": "hard", "SF": "soft"}[r[1]], g)] = float(r[_col(t, h)])
    return out


def _ms(x: float) -> str:
    return f"{1e3 * x:.2g} ms" if x < 1e-3 else f"{1e3 * x:.3g} ms"


def _paper_time(x: float) -> str:
    return f"{x:g} s" if x >= 1 else f"{1e3 * x:g} ms"


# -------------------------------------------------------------------------- blocks
def block_run_inline() -> str:
    line = next((s for s in study_tables()["run"] if "wall time" in s), "")
    m = re.search(r"wall time ([\d.]+) s", line)
    return f"the {m.group(1)} s run" if m else "the committed run"


def block_times() -> str:
    from graspforce.report.paper import TABLE3

    ours = _t3_means()
    cols = [(g, m) for g in ("tip", "tripod", "cylinder") for m in ("hard", "soft")]
    head = ["method"] + [f"{g} {'HF' if m == 'hard' else 'SF'}" for g, m in cols]
    rows = []
    for v, label in (("socp", "socp (ours, exact)"), ("nonlinear", "nonlinear (ours / paper)"),
                     ("lmi", "lmi (ours / paper)"),
                     ("linear-20", "linear-20 (ours / paper, HF only)")):  # fmt: skip
        cells = [label]
        for g, m in cols:
            c = _ms(ours[(v, m, g)]) if (v, m, g) in ours else "—"
            if (v, m) in TABLE3:
                c += f" / {_paper_time(TABLE3[(v, m)][g][0])}"
            cells.append(c)
        rows.append(cells)
    return _pipe(head, rows)


def block_speed_inline() -> str:
    """The speed sentence of docs/paper.md: our mean-time ranges and the speed-up over Table 3."""
    from graspforce.report.paper import TABLE3

    ours = _t3_means()

    def span(v: str) -> str:
        xs = [x for (w, _, _), x in ours.items() if w == v]
        return f"{_ms(min(xs))[:-3]}–{_ms(max(xs))}"

    speedup = [TABLE3[(v, m)][g][0] / x for (v, m, g), x in ours.items() if (v, m) in TABLE3]
    cells = {(m, g) for (_, m, g) in ours}
    fastest = all(ours[("socp", *c)] < min(ours[("nonlinear", *c)], ours[("lmi", *c)])
                  for c in cells)  # fmt: skip
    where = "everywhere" if fastest else "in most cells"
    return (
        f"every method here is {min(speedup):.0f}–{float(f'{max(speedup):.2g}'):.0f}× faster "
        f"than the paper's MATLAB, and the exact `socp` is the fastest quadratic method {where} "
        f"({span('socp')} mean, each answer certified); the nonlinear method, the paper's "
        f"recommendation, is {span('nonlinear')} (an interior-point NLP in the null-space "
        f"coordinates), and the LMI method, the paper's slowest, {span('lmi')} (a conic "
        f"interior-point method instead of fmincon)"
    )


def _pipe(head: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
    return "\n".join(lines + ["| " + " | ".join(r) + " |" for r in rows])


def _tip_medians() -> dict[tuple[int, str, str], str]:
    """{(contact, component, variant): our sweep median (paper's per-component ratio)}."""
    t = study_tables()["table8"]
    out = {}
    for r in t.rows:
        c, q = re.match(r"λ_(\d+),(\w)", r[1]).groups()
        for v in ("linear-4", "linear-10", "linear-20"):
            out[(int(c), q, v)] = r[_col(t, f"{v}: per-component median (paper's way)")]
    return out


def _along_t():
    from graspforce.report.calculations import table8_along_t

    return table8_along_t(sweep=study_tables()["table8"])


def block_tip_lp() -> str:
    from graspforce.report.paper import PAPER_DIFFS

    med, one = _tip_medians(), _along_t().data
    lp = ("linear-4", "linear-10", "linear-20")
    rows = []
    for q in "nto":
        paper = " / ".join(f"{PAPER_DIFFS[8]['rows'][(1, q)][j]:g}" for j in (1, 2, 3))
        sweep = " / ".join(med[(1, q, v)] for v in lp)
        r = one[(one["contact"] == 1) & (one["component"] == q)].iloc[0]
        single = " / ".join(_pct(r[f"along t {v}"]) for v in lp)
        rows.append([f"lambda_{q}", paper, sweep, single])
    return _pipe(["tip, contact 1", "paper 4 / 10 / 20 seg [%]", "ours, sweep median [%]",
                  "ours, one load along t [%]"], rows)  # fmt: skip


def _fmt(x: float) -> str:
    from graspforce.report.tables import fmt

    return fmt(float(x))


def _pct(x: float) -> str:
    """A ratio [%] computed here (not read from tables.json): rounding-level ones as
    '< floor', whose digits would change with the numpy and solver builds."""
    from graspforce.report.calculations import ROUNDING_PCT
    from graspforce.report.tables import fmt

    return fmt(float(x), floor=ROUNDING_PCT)


def block_tip_lp_inline() -> str:
    med, one = _tip_medians(), _along_t().data
    r = one[(one["contact"] == 1) & (one["component"] == "n")].iloc[0]
    lp = ("linear-4", "linear-10", "linear-20")
    return (
        "ours (median over the study's tip loads "
        + " / ".join(med[(1, "n", v)] for v in lp)
        + " %; at one load along t "
        + " / ".join(_pct(r[f"along t {v}"]) for v in lp)
        + " %, n % = o %, the paper's pattern)"
    )


@functools.lru_cache(maxsize=1)
def _tip_targets() -> dict[str, dict[str, np.ndarray]]:
    import graspforce.scenarios as S
    from graspforce.report.calculations import _solve

    out = {}
    for geo in ("paper", "opposed"):
        sc = S.paper_grasp("tip", "hard", geometry=geo)
        w = S.representative_load("tip", "hard", geometry=geo)
        variants = ("nonlinear", "lmi", "linear-4", "linear-10", "linear-20")
        out[geo] = {v: _solve(sc.problem, w, v) for v in variants}
    return out


def block_tip_targets() -> str:
    from graspforce.report.paper import PAPER_FORCES

    p = PAPER_FORCES[4]["rows"]
    f = _tip_targets()

    def tang(x):
        return ", ".join(_fmt(np.hypot(x[i, 1], x[i, 2])) for i in (0, 1))

    lp = ("linear-4", "linear-10", "linear-20")
    rows = [
        ["HF nonlinear / LMI lambda_n", f"{p[(1, 'n')][0]:g}",
         f"{_fmt(f['paper']['nonlinear'][0, 0])} / {_fmt(f['paper']['lmi'][0, 0])}",
         _fmt(f["opposed"]["nonlinear"][0, 0])],
        ["tangential magnitudes",
         ", ".join(_fmt(np.hypot(p[(c, "t")][0], p[(c, "o")][0])) for c in (1, 2)),
         tang(f["paper"]["nonlinear"]), tang(f["opposed"]["nonlinear"])],
        ["linear 4 / 10 / 20 lambda_n", " / ".join(f"{p[(1, 'n')][j]:g}" for j in (2, 3, 4)),
         " / ".join(_fmt(f["paper"][v][0, 0]) for v in lp),
         " / ".join(_fmt(f["opposed"][v][0, 0]) for v in lp)],
    ]  # fmt: skip
    return _pipe(["quantity", "paper", 'ours ("paper")', 'ours ("opposed")'], rows)


def block_table3_verdicts() -> str:
    """The paper's four orderings of Table 3 against our means (fidelity.md)."""
    t = _t3_means()
    G, M = ("tip", "tripod", "cylinder"), ("hard", "soft")
    lp = ("linear-4", "linear-10", "linear-20")
    lmi_first = sum(t[("lmi", m, g)] < t[("nonlinear", m, g)] for g in G for m in M)
    lp_nl = sum(t[(v, "hard", g)] < t[("nonlinear", "hard", g)] for g in G for v in lp)
    lp_lmi = sum(t[(v, "hard", g)] < t[("lmi", "hard", g)] for g in G for v in lp)
    lp20 = [(g, t[("linear-20", "hard", g)], t[("nonlinear", "hard", g)])
            for g in ("tripod", "cylinder")]  # fmt: skip
    hf_paper = sum(t[(v, "hard", g)] < t[(v, "soft", g)] for g in G for v in ("nonlinear", "lmi"))
    pairs = [(g, v) for g in G for v in {k[0] for k in t} if (v, "soft", g) in t]
    hf_all = sum(t[(v, "hard", g)] < t[(v, "soft", g)] for g, v in pairs)

    def verdict(k, n):
        return "holds" if k == n else ("reversed" if k == 0 else f"holds in {k} / {n}")

    lp20_ok = sum(b < a for _, a, b in lp20)
    rows = [
        ["nonlinear faster than LMI, every grasp and model", "6 / 6",
         f"nonlinear faster in {6 - lmi_first} / 6 (tip HF {_ms(t[('nonlinear', 'hard', 'tip')])} "
         f"vs LMI {_ms(t[('lmi', 'hard', 'tip')])})", verdict(6 - lmi_first, 6)],
        ["linear faster than nonlinear and LMI in most cases", "16 / 18",
         f"faster than nonlinear in {lp_nl} / 9, than LMI in {lp_lmi} / 9",
         f"against nonlinear: {verdict(lp_nl, 9)}; against LMI: {verdict(lp_lmi, 9)}"],
        ["nonlinear faster than LP-20 on tripod and cylinder", "2 / 2",
         "; ".join(f"{g}: LP-20 {_ms(a)}, nonlinear {_ms(b)}" for g, a, b in lp20),
         verdict(lp20_ok, 2)],
        ["HF faster than SF (nonlinear and LMI; the paper has no SF LP)", "6 / 6 pairs",
         f"{hf_paper} / 6 for nonlinear and LMI; {hf_all} of our {len(pairs)} pairs with "
         "every method", verdict(hf_paper, 6)],
    ]  # fmt: skip
    return _pipe(["ordering (paper)", "paper", "ours (docs/full-study/report.md)", "verdict"],
                 rows)  # fmt: skip


def _calc(name: str):
    """A report calculation table (same function and marker name as the report)."""
    from graspforce.report import calculations as C
    from graspforce.report.markdown import render_table

    make = {
        "table4-roles": C.table4_roles,
        "table6-cones": C.table6_cones,
        "table7-checks": C.table7_checks,
        "ratio-test": C.ratio_test,
        "table8-along-t": _along_t,
        "table10": lambda: C.table10(ROBUSTNESS),
    }[name]
    return lambda: render_table(make())


BLOCKS = {
    "run-inline": block_run_inline,
    "times": block_times,
    "speed-inline": block_speed_inline,
    "tip-lp": block_tip_lp,
    "tip-lp-inline": block_tip_lp_inline,
    "tip-targets": block_tip_targets,
    "table3-verdicts": block_table3_verdicts,
    **{
        k: _calc(k)
        for k in (
            "table4-roles",
            "table6-cones",
            "table7-checks",
            "ratio-test",
            "table8-along-t",
            "table10",
        )
    },
}


@functools.cache
def block(name: str) -> str:
    if name not in BLOCKS:
        raise KeyError(f"unknown numbers block {name!r}; known: {', '.join(BLOCKS)}")
    return BLOCKS[name]().strip()


# ------------------------------------------------------------------- fill and check
def fill(text: str) -> str:
    """``text`` with every marked block replaced by what this script computes. A block
    whose body starts with a newline is a block (blank lines around it), else inline."""

    def one(m: re.Match) -> str:
        body = block(m["name"])
        if m["body"].startswith("\n"):
            body = f"\n\n{body}\n\n"
        return f"<!-- numbers:{m['name']} -->{body}<!-- /numbers -->"

    return MARKER.sub(one, text)


def problems(root: Path = ROOT, texts: dict[str, str] | None = None) -> list[str]:
    """What is out of date: one line per document whose blocks differ from this script's
    or that lacks a required block. ``texts`` ({path: text}) replaces the files' contents."""
    out = []
    for rel in (*WRITTEN, REPORT):
        text = (texts or {}).get(rel)
        if text is None:
            text = (root / rel).read_text(encoding="utf-8")
        found = {m["name"] for m in MARKER.finditer(text)}
        missing = [n for n in REQUIRED.get(rel, ()) if n not in found]
        if missing:
            out.append(f"{rel}: missing blocks {', '.join(missing)}")
        stale = [m["name"] for m in MARKER.finditer(text) if fill(m[0]) != m[0]]
        if stale:
            out.append(f"{rel}: out of date: {', '.join(stale)} (run docs/paper_numbers.py --write"
                       + (", or regenerate the report" if rel == REPORT else "") + ")")  # fmt: skip
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--check", action="store_true", help="exit 1 if a document is stale")
    g.add_argument(
        "--write", action="store_true", help="rewrite the blocks of " + ", ".join(WRITTEN)
    )
    args = ap.parse_args(argv)
    if args.check:
        bad = problems()
        print("\n".join(bad) or "every document matches")
        return 1 if bad else 0
    if args.write:
        for rel in WRITTEN:
            p = ROOT / rel
            old = p.read_text(encoding="utf-8")
            new = fill(old)
            if new != old:
                p.write_text(new, encoding="utf-8")
                print(f"updated {rel}")
        return 0
    for name in BLOCKS:
        print(f"<!-- numbers:{name} -->\n{block(name)}\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())

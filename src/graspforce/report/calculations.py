"""The paper's own numbers checked against themselves and against ours, one table each.

These tables do not read the study's rows: they are calculations on the paper's printed
cells (:mod:`.paper`) and, where a solve is needed, one solve per method at a load the
paper's rows imply (the tip's, docs/fidelity.md). The report prints them in its section
"The paper's calculations"; ``docs/paper_numbers.py`` writes the same tables into
docs/fidelity.md, so each number has one source.

- :func:`table4_roles`: which of Table 4's cells were fitted and which are held out.
- :func:`table6_cones`: where the paper's HF cylinder contacts sit against their cones.
- :func:`table7_checks`: Table 7's LMI palm row outside its cone; nonlinear vs LMI ratios.
- :func:`ratio_test`: in the tip grasp null(G) is one direction, so at one load the ratio
  t % / n % of Table 8 must be the same in every column (both readings of the LMI column).
- :func:`table8_along_t`: Table 8 at a single load along t beside the paper.
- :func:`table10`: the Table 10 replica (parsed from a robustness report) beside the paper.
"""

from __future__ import annotations

import functools
import re
from pathlib import Path

import numpy as np
import pandas as pd

from .paper import PAPER_DIFFS, PAPER_FORCES, exponent_read
from .tables import Table, fmt

__all__ = [
    "ALONG_T_FORCE",
    "ratio_test",
    "table4_roles",
    "table6_cones",
    "table7_checks",
    "table8_along_t",
    "table10",
]

#: [N] the single load of :func:`table8_along_t`: the magnitude of the force the printed
#: Table 4 row balances (|(0, 0.485, -0.486)| = 0.687 N). The LP-vs-nonlinear ratios do not
#: depend on it (the tip problem without weight is homogeneous in the load).
ALONG_T_FORCE = 0.687
#: [%] a per-component ratio below this is rounding (1e-11 relative: the methods agree exactly
#: in exact arithmetic, and the printed digits would change with the numpy/solver build)
ROUNDING_PCT = 1e-9
_LP = ("linear-4", "linear-10", "linear-20")
_MU_CYLINDER = 1.0  # the paper's cylinder friction coefficient


def _solve(problem, w, variant: str) -> np.ndarray:
    from ..solvers import solve

    name, _, seg = variant.partition("-")
    sol = solve(problem, w, method=name, **({"segments": int(seg)} if seg else {}))
    if sol.status != "optimal":
        raise RuntimeError(f"{variant} found no answer at the load ({sol.status})")
    return np.asarray(sol.forces, dtype=float)


def table4_roles() -> Table:
    """Table 4's 30 cells by role, with our residual at the representative load.

    Fitted: the load ``g = -G lambda_row`` reproduces the nonlinear row (and the LMI row, the
    same printed numbers) by construction; the pad offset and the t axes are fitted to all
    30 cells. Held out in the prediction of docs/fidelity.md (offset from the nonlinear row's
    moment balance alone): the 18 LP cells. Residual = ours - paper [N] at
    ``TIP_PAD_OFFSET``.
    """
    from .fidelity import paper_comparison

    data = paper_comparison(4).data
    cells = data[data["kind"] == "cell"]
    role = {
        "nonlinear": "fitted (the load balances this row)",
        "lmi": "fitted (the same printed row as nonlinear)",
    }
    rows, recs = [], []
    for v in PAPER_FORCES[4]["variants"]:
        res = (cells[f"{v} ours"] - cells[f"{v} paper"]).to_numpy(dtype=float)
        r = role.get(v, "offset and t fitted to all 30 cells; held out if the offset is "
                        "taken from the nonlinear row's moment balance (4.88 mm)")  # fmt: skip
        rms, mx = float(np.sqrt(np.mean(res**2))), float(np.max(np.abs(res)))
        rows.append([v, str(len(res)), r, fmt(rms), fmt(mx)])
        recs.append({"variant": v, "cells": len(res), "rms": rms, "max": mx})
    return Table(
        "Table 4: fitted and held-out cells (tip, HF, residual ours - paper at the "
        "representative load)",
        ["method", "cells", "role", "rms residual [N]", "max residual [N]"],
        rows,
        [
            "Ours: graspforce.scenarios.paper_grasp('tip', 'hard') (pads TIP_PAD_OFFSET = "
            "4.8 mm apart) at representative_load('tip', 'hard'); docs/fidelity.md, 'Tip "
            "geometry'.",
        ],
        pd.DataFrame(recs),
    )


def table6_cones() -> Table:
    """Each printed Table 6 contact against its cone: |(lambda_t, lambda_o)| vs mu lambda_n."""
    spec = PAPER_FORCES[6]
    rows, recs = [], []
    for j, v in enumerate(spec["variants"][:2]):
        for c in dict.fromkeys(k for k, _ in spec["rows"]):
            n = spec["rows"][(c, "n")][j]
            tang = float(np.hypot(spec["rows"][(c, "t")][j], spec["rows"][(c, "o")][j]))
            where = "on the cone" if tang >= 0.99 * _MU_CYLINDER * n else "inside"
            if tang > 1.01 * _MU_CYLINDER * n:
                where = "outside (violates)"
            rows.append([v, str(c), fmt(n), fmt(tang, 4), where])
            recs.append({"variant": v, "contact": c, "n": n, "tangential": tang})
    return Table(
        "Table 6: the paper's HF cylinder contacts against their cones (mu = 1)",
        ["method", "contact", "λ_n [N]", "|(λ_t, λ_o)| [N]", "where (1 % rounding band)"],
        rows,
        ["Printed cells only (3 digits); mu lambda_n with the paper's mu = 1."],
        pd.DataFrame(recs),
    )


def table7_checks() -> Table:
    """Table 7 (cylinder, SF): each contact's cone check in both printed rows and the
    nonlinear / LMI ratio of its normal and tangential force. The problem is convex with a
    strictly convex objective, so both rows should be the same optimum (ratio 1)."""
    spec = PAPER_FORCES[7]
    rows, recs = [], []
    for c in dict.fromkeys(k for k, _ in spec["rows"]):
        get = {q: spec["rows"][(c, q)] for q in "nto"}
        tang = [float(np.hypot(get["t"][j], get["o"][j])) for j in (0, 1)]
        cone = ["outside" if tang[j] > 1.01 * _MU_CYLINDER * get["n"][j] else "ok" for j in (0, 1)]
        rn, rt = get["n"][0] / get["n"][1], tang[0] / tang[1]
        rows.append([str(c), fmt(get["n"][0]), fmt(tang[0]), cone[0], fmt(get["n"][1]),
                     fmt(tang[1]), cone[1], fmt(rn), fmt(rt)])  # fmt: skip
        recs.append({"contact": c, "ratio n": rn, "ratio tangential": rt,
                     "lmi outside": cone[1] == "outside"})  # fmt: skip
    return Table(
        "Table 7: the paper's SF cylinder rows checked (cone, nonlinear vs LMI)",
        [
            "contact",
            "nonlinear λ_n",
            "nonlinear |(λ_t, λ_o)|",
            "nonlinear cone",
            "lmi λ_n",
            "lmi |(λ_t, λ_o)|",
            "lmi cone",
            "λ_n nonlinear / lmi",
            "|(λ_t, λ_o)| nonlinear / lmi",
        ],
        rows,
        [
            "Cone: |(λ_t, λ_o)| <= mu λ_n with mu = 1 (eq. 14's P(λ) >= 0 needs it), 1 % "
            "rounding band.",
            "A convex problem with a strictly convex objective (||λ||²) has one optimum: "
            "ratios away from 1 mean the two printed rows are not both optima of one load.",
        ],
        pd.DataFrame(recs),
    )


def ratio_test() -> Table:
    """Table 8's t % / n % per column and contact: one number if every difference lies
    along null(G) (one direction for two hard contacts). The LMI column both as printed
    (a x 10^k) and read with the exponent's sign lost (a x 10^-k)."""
    rows8 = PAPER_DIFFS[8]["rows"]
    cols = [("lmi as printed", 0, False), ("lmi, sign-loss reading", 0, True)]
    cols += [(v, j, False) for j, v in enumerate(_LP, start=1)]
    rows, recs = [], []
    for label, j, read in cols:
        cells = [label]
        for c in (1, 2):
            t, n = rows8[(c, "t")][j], rows8[(c, "n")][j]
            if read:
                t, n = exponent_read(t), exponent_read(n)
            cells += [f"{fmt(t)} / {fmt(n)}", fmt(t / n)]
            recs.append({"column": label, "contact": c, "ratio": t / n})
        rows.append(cells)
    return Table(
        "Table 8: the t % / n % ratio test",
        ["column", "contact 1: t % / n %", "ratio", "contact 2: t % / n %", "ratio"],
        rows,
        [
            "Two hard contacts: null(G) is one direction (the squeeze), so every method's "
            "difference from the nonlinear one at a load is a multiple of it and t % / n % is "
            "the same in every column. The sign-loss reading fits the LP columns; the printed "
            "one is about 10^6 times off.",
        ],
        pd.DataFrame(recs),
    )


@functools.lru_cache(maxsize=2)
def _along_t(force: float) -> dict[str, np.ndarray]:
    from .. import scenarios

    sc = scenarios.paper_grasp("tip", "hard")
    w = np.zeros(6)
    w[:3] = force * np.asarray(sc.grasp.contacts[0].tangent, dtype=float)
    return {v: _solve(sc.problem, w, v) for v in ("nonlinear", *_LP)}


def table8_along_t(force: float = ALONG_T_FORCE, sweep: Table | None = None) -> Table:
    """Table 8 read at one load: a force ``force`` [N] along the tip's t axis (paper
    layout, no weight), the paper's per-component ratio 100 |lambda_LP - lambda_nl| /
    |lambda_nl| beside the paper's cells and, if ``sweep`` (our Table 8 from the study's rows)
    is given, the sweep median beside them."""
    f = _along_t(float(force))
    ref = f["nonlinear"]
    med = {}
    if sweep is not None and sweep.data is not None:
        med = {(int(r["contact"]), r["component"]): r for _, r in sweep.data.iterrows()}
    headers = ["contact", "component"]
    for v in _LP:
        headers += [f"{v} paper", f"{v} ours, one load along t"]
        if med:
            headers.append(f"{v} ours, sweep median")
    rows, recs = [], []
    for c in (1, 2):
        for k, q in enumerate("nto"):
            with np.errstate(divide="ignore", invalid="ignore"):
                ours = {v: 100 * abs(f[v][c - 1, k] - ref[c - 1, k]) / abs(ref[c - 1, k])
                        for v in _LP}  # fmt: skip
            cells = [str(c), f"λ_{c},{q}"]
            rec = {"contact": c, "component": q}
            for j, v in enumerate(_LP, start=1):
                paper = PAPER_DIFFS[8]["rows"][(c, q)][j]
                cells += [fmt(paper), fmt(ours[v], floor=ROUNDING_PCT)]
                rec |= {f"paper {v}": paper, f"along t {v}": ours[v]}
                if med:
                    m = float(med[(c, q)][f"{v} median ratio"])
                    cells.append(fmt(m))
                    rec[f"sweep {v}"] = m
            rows.append(cells)
            recs.append(rec)
    return Table(
        "Table 8 at one load along t beside the paper and the sweep median (tip, HF, "
        "nonlinear vs linear, per-component ratio [%])",
        headers,
        rows,
        [
            f"One load: {force:g} N along the tip's t axis (paper layout, no weight); the LP "
            "difference is then a multiple of the squeeze along the tilted pad line, so n % "
            "= o % and contact 1 = contact 2, the paper's pattern. The ratios do not depend "
            f"on the magnitude; below {ROUNDING_PCT:g} % they are rounding (λ_t is unchanged "
            "in exact arithmetic).",
            "Sweep median: the median over the study's tip loads (our Table 8's per-component "
            "columns), a mix of loads, where n % and o % differ.",
        ],
        pd.DataFrame(recs),
    )


#: Table 10 as printed, p_f [%]: {(grasp, model): {method: p_f}}. The exact methods' rows
#: are the same for hard and soft contacts; the linear rows are hard contacts only.
_T10_EXACT = {"tip": {"lmi": 1.2, "nonlinear": 0.5}, "tripod": {"lmi": 0.0, "nonlinear": 0.0}}
_T10_LP = {"tip": (43.3, 39.5, 38.6), "tripod": (99.9, 47.85, 41.7)}
_PAPER_T10 = {
    (g, m): _T10_EXACT[g] | ({f"linear:{s}": p for s, p in zip((4, 10, 20), _T10_LP[g])}
                             if m == "hard" else {})
    for g in _T10_EXACT
    for m in ("hard", "soft")
}  # fmt: skip


def _md_rows(text: str, heading: str) -> tuple[list[str], list[list[str]]]:
    """The first pipe table after the line starting with ``heading``."""
    lines = text.splitlines()
    start = next((i for i, s in enumerate(lines) if s.startswith(heading)), None)
    if start is None:
        return [], []
    table = []
    for s in lines[start + 1 :]:
        if s.startswith("|"):
            table.append([c.strip() for c in s.strip().strip("|").split("|")])
        elif table:
            break
    if len(table) < 2:
        return [], []
    return table[0], [r for r in table[2:] if len(r) == len(table[0])]


def table10(robustness_report: str | Path) -> Table | None:
    """Table 10 beside the paper, from a robustness report (``graspforce robustness``'s
    robustness.md, section "Table 10 beside the paper"): p_f [%] under each criterion run
    there, for the paper's printed cells (tip and tripod). None if the file has no such
    table."""
    path = Path(robustness_report)
    if not path.is_file():
        return None
    head, body = _md_rows(path.read_text(encoding="utf-8"), "## Table 10 beside the paper")
    if not head:
        return None
    crit = [h for h in head if h not in ("grasp", "model", "method", "paper p_f [%]")]
    headers = ["grasp", "model", "method", "paper p_f [%]", *crit]
    rows, recs = [], []
    for r in body:
        d = dict(zip(head, r))
        paper = _PAPER_T10.get((d["grasp"], d["model"]), {}).get(d["method"])
        if paper is None:
            continue
        rows.append([d["grasp"], d["model"], d["method"], f"{paper:g}"] + [d[c] for c in crit])
        rec = {"grasp": d["grasp"], "model": d["model"], "method": d["method"], "paper": paper}
        for c in crit:
            m = re.match(r"\s*([-\d.eE+]+)", d[c])
            rec[c] = float(m.group(1)) if m else float("nan")
        recs.append(rec)
    settings = next(
        (s for s in path.read_text(encoding="utf-8").splitlines() if s.startswith("Contact ")),
        "",
    )
    return Table(
        "Table 10 beside the paper: failure probability p_f [%] (95 % Wilson interval)",
        headers,
        rows,
        [
            f"Ours: {path.as_posix()} ({settings.strip()}); the paper states no sigma, "
            "distribution or failure test (docs/fidelity.md, 'Table 10').",
            "Paper: Table 10 as printed (exact methods: the same p_f for hard and soft; "
            "linear: hard only; no cylinder row); rows without a paper cell are left out. "
            "kappa = 1.1 for grip and replan is our own choice.",
        ],
        pd.DataFrame(recs),
    )

"""The paper's tables and comparisons, computed from the study's result rows alone.

Every function takes the rows (a pandas DataFrame as read by
:func:`graspforce.study.read_rows`) and returns a :class:`Table` (a caption, column
headers, and rows of cells); nothing is read from anywhere else except the paper's
published Table 3 (:mod:`.paper`), which is printed beside ours, never mixed into it.

Relative force difference (Tables 8-9 and comparisons 4-6).  For two solutions A (the
reference) and B of the same load, component k of contact i differs by

    d_ik = 100 |lambda_B,ik - lambda_A,ik| / max_j ||f_A,j||   [%]

where f_A,j = (l_n, l_t, l_o) of contact j: the difference relative to the LARGEST contact
force of that solve (a per-component ratio explodes where a component is near zero).  The
paper's Tables 8-9 print nonlinear-vs-LMI differences of 1.07 x 10^5 ... 7.8 x 10^9 %; the
evidence (docs/fidelity.md) says these are 10^-5 ... 10^-9 % with the exponent's minus sign
lost, not an artefact of dividing by small components: the text calls them "very small",
Table 4 prints the two methods identical to three digits, the same column of Table 9 holds
0.00018, and the normal forces (never near zero in a held grasp) carry the same 10^5.  Both
the printed value and that reading are shown beside ours.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from ..core.contact_model import ContactModel
from ..names import PAPER_GRASPS
from .paper import CONTACT_NAMES, PAPER_DIFFS, TABLE3, TABLE3_NOTE, exponent_read

__all__ = [
    "Table",
    "comparisons",
    "fmt",
    "force_variants",
    "paired_forces",
    "percent_differences",
    "relative_difference",
    "representative_forces",
    "representative_load",
    "table3",
    "variant_order",
]

GRASP_ORDER = PAPER_GRASPS
MODEL_ORDER = ("hard", "soft")
MODEL_LABEL = {"hard": "HF", "soft": "SF"}
#: [N] below this largest contact force a solve has no force scale (no load to hold).
SCALE_FLOOR = 1e-6
REPRESENTATIVE_RULE = (
    "Representative load: Table 2 direction 1 (+x; the lowest direction in the rows if 1 was "
    "not run) at the median magnitude (the lower middle one of the magnitudes run)."
)


@dataclass
class Table:
    """A rendered-ready table: ``headers`` and ``rows`` of already formatted cells."""

    title: str
    headers: list[str]
    rows: list[list[str]]
    notes: list[str] = field(default_factory=list)
    data: pd.DataFrame | None = None  # the numbers behind the cells, for tests and users


def fmt(x: float, digits: int = 3, floor: float | None = None) -> str:
    """``x`` with ``digits`` significant digits; scientific when tiny or huge; '—' for NaN;
    ``< floor`` when ``floor`` is given and |x| is below it (a difference at rounding level,
    whose last digits depend on the BLAS and solver builds)."""
    if x is None or not np.isfinite(x):
        return "—"
    if floor is not None and abs(x) < floor:
        return f"< {np.format_float_scientific(floor, trim='-', exp_digits=1)}"
    if x == 0:
        return "0"
    a = abs(x)
    if a < 1e-3 or a >= 1e5:
        return f"{x:.{digits - 1}e}"
    return f"{x:.{digits}g}"


def _order(values: Sequence[str], preferred: Sequence[str]) -> list[str]:
    vals = list(dict.fromkeys(values))
    return [v for v in preferred if v in vals] + sorted(v for v in vals if v not in preferred)


def variant_order(df: pd.DataFrame) -> list[str]:
    """Variants present, in study order: socp, nonlinear, lmi, linear by n_s, socp_sum."""
    base = {"socp": 0, "nonlinear": 1, "lmi": 2, "linear": 3, "socp_sum": 4, "rnn": 5, "barrier": 6}
    v = df[["variant", "method", "segments"]].drop_duplicates()
    v = v.assign(rank=v["method"].map(base).fillna(9)).sort_values(["rank", "segments"])
    return list(dict.fromkeys(v["variant"]))


#: Variants whose optimal forces are not unique (a linear objective over exact cones): their
#: totals are meaningful, their individual force components are not, so the force tables
#: (4-9) leave them out.
NON_UNIQUE_FORCES = ("socp_sum",)


def force_variants(df: pd.DataFrame) -> list[str]:
    """:func:`variant_order` without :data:`NON_UNIQUE_FORCES`."""
    return [v for v in variant_order(df) if v not in NON_UNIQUE_FORCES]


def grasps(df: pd.DataFrame) -> list[str]:
    return _order(df["grasp"], GRASP_ORDER)


def models(df: pd.DataFrame) -> list[str]:
    return _order(df["model"], MODEL_ORDER)


# ----------------------------------------------------------------------- Table 3
def table3(df: pd.DataFrame) -> Table:
    """Mean and SD [s] of solve time per variant x model (rows) and grasp (columns).

    Over the solves that found an answer (``found``); the count n = found / all is shown.
    The paper's published means and SDs are printed beside ours, labelled as such.
    """
    gs = grasps(df)
    headers = ["method", "model"]
    for g in gs:
        headers += [f"{g} mean [s]", f"{g} SD [s]", f"{g} n", f"{g} paper mean", f"{g} paper SD"]
    rows, data = [], []
    for v in variant_order(df):
        for m in models(df):
            sub = df[(df["variant"] == v) & (df["model"] == m)]
            if sub.empty:
                continue
            cells = [v, MODEL_LABEL.get(m, m)]
            for g in gs:
                s = sub[sub["grasp"] == g]
                t = s.loc[s["found"], "solve_time"]
                mean = float(t.mean()) if len(t) else float("nan")
                sd = float(t.std(ddof=1)) if len(t) > 1 else float("nan")
                paper = TABLE3.get((v, m), {}).get(g)
                cells += [fmt(mean), fmt(sd), f"{len(t)}/{len(s)}"]
                cells += [fmt(paper[0]), fmt(paper[1])] if paper else ["—", "—"]
                data.append({"variant": v, "model": m, "grasp": g, "mean": mean, "sd": sd})
            rows.append(cells)
    return Table(
        "Table 3: solve time per method, contact model and grasp (ours beside the paper's)",
        headers,
        rows,
        [
            "Ours: this machine, Python, solve call only (set-up done once per grasp), over "
            "the solves that found an answer (n = found/all).",
            TABLE3_NOTE,
        ],
        pd.DataFrame(data),
    )


# ------------------------------------------------------------------- forces
def _forces(s: pd.Series) -> np.ndarray:
    return np.stack([np.asarray(f, dtype=float) for f in s])


def representative_load(df: pd.DataFrame, grasp: str, model: str) -> tuple[int, int, float]:
    """(direction, magnitude_index, magnitude [N]) chosen by :data:`REPRESENTATIVE_RULE`."""
    sub = df[(df["grasp"] == grasp) & (df["model"] == model)]
    if sub.empty:
        raise KeyError(f"no rows for {grasp} {model}")
    dirs = sorted(sub["direction"].unique())
    d = 1 if 1 in dirs else int(dirs[0])
    ks = sorted(sub.loc[sub["direction"] == d, "magnitude_index"].unique())
    k = int(ks[(len(ks) - 1) // 2])
    at = (sub["direction"] == d) & (sub["magnitude_index"] == k)
    mag = float(sub.loc[at, "magnitude"].iloc[0])
    return int(d), k, mag


def _components(model: str) -> tuple[str, ...]:
    return ContactModel(model).components


def _contact_label(grasp: str, i: int, nc: int) -> str:
    names = CONTACT_NAMES.get(grasp, ())
    return f"{i + 1} {names[i]}" if len(names) == nc else str(i + 1)


def representative_forces(
    df: pd.DataFrame, grasp: str, model: str, max_contacts: int = 7, title: str = ""
) -> Table:
    """Forces lambda [N] (l_m [N m]) of every variant at the representative load.

    When the grasp has more than ``max_contacts`` contacts, only the ``max_contacts``
    contacts whose components differ most between variants (largest max - min over
    variants of any component) are shown, in contact order (the paper's Tables 6-7 also
    show a subset).
    """
    d, k, mag = representative_load(df, grasp, model)
    sub = df[
        (df["grasp"] == grasp)
        & (df["model"] == model)
        & (df["direction"] == d)
        & (df["magnitude_index"] == k)
    ]
    variants = [v for v in force_variants(df) if v in set(sub["variant"])]
    comps = _components(model)
    nc = int(sub["n_contacts"].iloc[0])
    per = len(comps)
    lam = {}
    status = {}
    for v in variants:
        r = sub[sub["variant"] == v].iloc[0]
        lam[v] = np.asarray(r["forces"], dtype=float)
        status[v] = r["status"]
    L = np.stack([lam[v] for v in variants])  # (variants, m)
    with np.errstate(invalid="ignore"):
        spread = np.nan_to_num(np.nanmax(L, axis=0) - np.nanmin(L, axis=0), nan=np.inf)
    per_contact = spread.reshape(nc, per).max(axis=1)
    shown = list(range(nc))
    notes = [
        REPRESENTATIVE_RULE,
        f"Here: direction {d}, magnitude {fmt(mag)} N (index {k}). Forces in contact frames "
        "[l_n, l_t, l_o] in N" + (", l_m in N m." if model == "soft" else "."),
    ]
    if nc > max_contacts:
        shown = sorted(np.argsort(-per_contact, kind="stable")[:max_contacts].tolist())
        notes.append(
            f"Showing the {max_contacts} of {nc} contacts whose components differ most between "
            "methods (largest max - min over methods of any component)."
        )
    bad = [v for v in variants if status[v] != "optimal"]
    if bad:
        notes.append("No answer (status): " + ", ".join(f"{v} ({status[v]})" for v in bad))
    rows, data = [], []
    for i in shown:
        for j, c in enumerate(comps):
            vals = [L[a, i * per + j] for a in range(len(variants))]
            rows.append([_contact_label(grasp, i, nc), f"λ_{i + 1},{c}", *[fmt(x) for x in vals]])
            data.append({"contact": i + 1, "component": c, **dict(zip(variants, vals))})
    label = MODEL_LABEL.get(model, model)
    return Table(
        title or f"Representative forces, {grasp} grasp, {label} contact",
        ["contact", "component", *variants],
        rows,
        notes,
        pd.DataFrame(data),
    )


def relative_difference(ref: np.ndarray, other: np.ndarray, per: int) -> np.ndarray:
    """d_ik = 100 |other - ref| / max_j ||f_ref,j|| [%] for stacked lambdas (..., m).

    ``per`` components per contact; the force part f = first three components.  Solves
    whose largest contact force is below :data:`SCALE_FLOOR` [N] (a load that cancels the
    weight: nothing to hold) give NaN and are left out of means and maxima.
    """
    ref = np.asarray(ref, dtype=float)
    other = np.asarray(other, dtype=float)
    f = ref.reshape(*ref.shape[:-1], -1, per)[..., :3]
    scale = np.linalg.norm(f, axis=-1).max(axis=-1, keepdims=True)
    scale = np.where(scale > SCALE_FLOOR, scale, np.nan)
    return 100.0 * np.abs(other - ref) / scale


def paired_forces(
    df: pd.DataFrame, grasp: str, model_a: str, va: str, model_b: str, vb: str
) -> tuple[np.ndarray, np.ndarray, pd.DataFrame]:
    """Forces of (model_a, va) and (model_b, vb) at the loads both solved, aligned by
    (direction, magnitude_index): (n, m_a), (n, m_b) and the keys."""
    key = ["direction", "magnitude_index"]
    a = df[(df["grasp"] == grasp) & (df["model"] == model_a) & (df["variant"] == va) & df["found"]]
    b = df[(df["grasp"] == grasp) & (df["model"] == model_b) & (df["variant"] == vb) & df["found"]]
    j = a[[*key, "forces", "total_normal_force"]].merge(
        b[[*key, "forces", "total_normal_force"]], on=key, suffixes=("_a", "_b")
    )
    j = j.sort_values(key).reset_index(drop=True)
    if j.empty:
        return np.zeros((0, 0)), np.zeros((0, 0)), j
    return _forces(j["forces_a"]), _forces(j["forces_b"]), j


def percent_differences(
    df: pd.DataFrame, grasp: str, model: str = "hard", reference: str = "nonlinear"
) -> Table:
    """Tables 8-9: per component, mean (max) over all loads of d_ik (module docstring),
    reference vs every other variant; plus the paper's per-component ratio for contrast."""
    variants = [v for v in force_variants(df) if v != reference]
    sub = df[(df["grasp"] == grasp) & (df["model"] == model)]
    comps = _components(model)
    per = len(comps)
    nc = int(sub["n_contacts"].iloc[0])
    cols: dict[str, tuple[np.ndarray, np.ndarray, int]] = {}
    medians: dict[str, np.ndarray] = {}
    naive = None
    for v in variants:
        A, B, j = paired_forces(df, grasp, model, reference, model, v)
        if len(j) == 0:
            continue
        d = relative_difference(A, B, per)
        keep = np.isfinite(d).all(axis=1)
        if not keep.any():
            continue
        d, A, B = d[keep], A[keep], B[keep]
        cols[v] = (d.mean(axis=0), d.max(axis=0), int(keep.sum()))
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = 100 * np.abs(B - A) / np.abs(A)
            medians[v] = np.nanmedian(np.where(np.isfinite(ratio), ratio, np.nan), axis=0)
            if v == "lmi":
                naive = np.nanmax(ratio, axis=0)
    headers = ["contact", "component"] + [f"{reference} vs {v}" for v in cols]
    headers += [f"{v}: per-component median (paper's way)" for v in medians]
    printed = _printed_diffs(grasp, model, reference, list(cols))
    headers += [f"paper {v}" for v in printed]
    if naive is not None:
        headers.append(f"{reference} vs lmi, per-component ratio (paper's way), max")
    rows, data = [], []
    for i in range(nc):
        for jc, c in enumerate(comps):
            idx = i * per + jc
            cells = [_contact_label(grasp, i, nc), f"λ_{i + 1},{c}"]
            rec = {"contact": i + 1, "component": c}
            for v, (mean, mx, _) in cols.items():
                cells.append(f"{fmt(mean[idx])} ({fmt(mx[idx])})")
                rec[f"{v} mean"] = mean[idx]
                rec[f"{v} max"] = mx[idx]
            for v, med in medians.items():
                cells.append(fmt(med[idx]))
                rec[f"{v} median ratio"] = med[idx]
            for v, by in printed.items():
                val = by.get((i + 1, c))
                cells.append(_printed_cell(v, val))
                rec[f"paper {v}"] = float("nan") if val is None else val
            if naive is not None:
                cells.append(fmt(naive[idx]))
                rec["naive lmi max"] = naive[idx]
            rows.append(cells)
            data.append(rec)
    n_loads = {v: c[2] for v, c in cols.items()}
    label = MODEL_LABEL.get(model, model)
    return Table(
        f"Percent differences between methods, {grasp} grasp, {label} contact",
        headers,
        rows,
        [
            "Cells: mean (max) over all loads solved by both methods of "
            "100 |Δλ_ik| / max_j ||f_j|| [%], the component difference relative to the "
            f"largest contact force of the {reference} solve.",
            "Loads compared: " + ", ".join(f"{v} {n}" for v, n in n_loads.items()) + " (loads "
            f"where the {reference} solve holds less than {SCALE_FLOOR:g} N are left out).",
            "Per-component columns divide by the component itself, as the paper did (median "
            "over the loads; the last column: the maximum, which explodes where a component "
            "is near zero).",
            "Paper columns: its Table 8/9 as printed; its nonlinear-vs-LMI 'a×10^k' cells are "
            "read as a×10^-k % (exponent sign lost: docs/fidelity.md), shown as printed → read.",
        ],
        pd.DataFrame(data),
    )


_PAPER_DIFF_TABLE = {(spec["grasp"], "hard"): t for t, spec in PAPER_DIFFS.items()}
_PAPER_DIFF_COLS = ("lmi", "linear-4", "linear-10", "linear-20")


def _printed_diffs(grasp, model, reference, variants) -> dict[str, dict]:
    """The paper's printed Table 8/9 column per variant we compare ({(contact, comp): %})."""
    t = _PAPER_DIFF_TABLE.get((grasp, model))
    if t is None or reference != "nonlinear":
        return {}
    rows = PAPER_DIFFS[t]["rows"]
    return {
        v: {k: vals[_PAPER_DIFF_COLS.index(v)] for k, vals in rows.items()}
        for v in variants
        if v in _PAPER_DIFF_COLS
    }


def _printed_cell(variant: str, value: float | None) -> str:
    if value is None:
        return "—"
    if variant == "lmi" and value >= 1e5:
        return f"{fmt(value)} → {fmt(exponent_read(value))}"
    return fmt(value)


# ---------------------------------------------------------- the six comparisons
def _mean_time(df: pd.DataFrame, **eq: object) -> float:
    m = df["found"].copy()
    for k, v in eq.items():
        m &= df[k] == v
    t = df.loc[m, "solve_time"]
    return float(t.mean()) if len(t) else float("nan")


def _force_reference(df: pd.DataFrame) -> str | None:
    vs = variant_order(df)
    for v in ("nonlinear", "socp", "lmi"):
        if v in vs:
            return v
    return vs[0] if vs else None


def _c1(df: pd.DataFrame) -> Table:
    rows, data, slower = [], [], []
    for g in grasps(df):
        for v in variant_order(df):
            h = _mean_time(df, grasp=g, variant=v, model="hard")
            s = _mean_time(df, grasp=g, variant=v, model="soft")
            if not (np.isfinite(h) and np.isfinite(s)):
                continue
            r = s / h
            slower.append(r > 1)
            rows.append([g, v, fmt(h), fmt(s), fmt(r)])
            data.append({"grasp": g, "variant": v, "hard": h, "soft": s, "ratio": r})
    ratios = [d["ratio"] for d in data]
    stmt = (
        f"SF is slower than HF in {sum(slower)} of {len(slower)} (grasp, method) pairs; "
        f"median SF/HF time ratio {fmt(float(np.median(ratios)))}."
        if ratios
        else "Needs both contact models."
    )
    return Table(
        "1. Computation time, HF vs SF contact",
        ["grasp", "method", "HF mean [s]", "SF mean [s]", "SF/HF"],
        rows,
        [stmt],
        pd.DataFrame(data),
    )


def _c2(df: pd.DataFrame) -> Table:
    vs = variant_order(df)
    rows, data, notes = [], [], []
    for g in grasps(df):
        t = {v: _mean_time(df, grasp=g, variant=v, model="hard") for v in vs}
        t = {v: x for v, x in t.items() if np.isfinite(x)}
        if not t:
            continue
        ref = t.get("nonlinear", float("nan"))
        rows.append([g, *[fmt(t.get(v, np.nan)) for v in vs], min(t, key=t.get)])
        data.append({"grasp": g, **t})
        parts = [f"{g}: fastest {min(t, key=t.get)}"]
        if "lmi" in t and np.isfinite(ref):
            parts.append(f"LMI/nonlinear {fmt(t['lmi'] / ref)}")
        lin = [v for v in t if v.startswith("linear")]
        if lin and np.isfinite(ref):
            faster = [v for v in lin if t[v] < ref]
            parts.append(f"linear faster than nonlinear for {', '.join(faster) or 'none'}")
        notes.append("; ".join(parts) + ".")
    return Table(
        "2. Computation time among methods (HF contact), mean [s]",
        ["grasp", *vs, "fastest"],
        rows,
        notes,
        pd.DataFrame(data),
    )


def _c3(df: pd.DataFrame) -> Table:
    lin = df[df["method"] == "linear"]
    segs = sorted(int(s) for s in lin["segments"].unique())
    rows, data, notes = [], [], []
    for g in grasps(lin) if not lin.empty else []:
        for m in models(lin):
            t = [_mean_time(lin, grasp=g, model=m, segments=s) for s in segs]
            rows.append([g, MODEL_LABEL.get(m, m), *[fmt(x) for x in t]])
            data.append({"grasp": g, "model": m, **dict(zip(segs, t))})
            if len(segs) > 1 and np.isfinite(t[0]) and np.isfinite(t[-1]):
                notes.append(
                    f"{g} {MODEL_LABEL.get(m, m)}: n_s {segs[0]} -> {segs[-1]} multiplies the "
                    f"time by {fmt(t[-1] / t[0])}."
                )
    return Table(
        "3. Computation time of the linear method vs segments n_s, mean [s]",
        ["grasp", "model", *[f"n_s = {s}" for s in segs]],
        rows,
        notes or ["Needs the linear method."],
        pd.DataFrame(data),
    )


def _c4(df: pd.DataFrame) -> Table:
    rows, data, notes = [], [], []
    for v in [x for x in ("nonlinear", "socp") if x in variant_order(df)]:
        for g in grasps(df):
            A, B, j = paired_forces(df, g, "hard", v, "soft", v)
            if len(j) == 0:
                continue
            nc = A.shape[1] // 3
            Bf = B.reshape(len(j), nc, 4)[:, :, :3].reshape(len(j), -1)
            stats = _pair_stats(A, Bf, j, 3)
            if stats is None:
                continue
            d, j, tn = stats
            rows.append([g, v, str(len(j)), fmt(float(np.mean(d))), fmt(float(np.max(d))),
                         fmt(float(tn.mean()))])  # fmt: skip
            data.append({"grasp": g, "variant": v, "mean": float(np.mean(d)),
                         "max": float(np.max(d)), "total_normal": float(tn.mean())})  # fmt: skip
            notes.append(
                f"{g} ({v}): SF forces differ from HF by {fmt(float(np.mean(d)))} % on average "
                f"(worst component, relative to the largest HF contact force); SF needs "
                f"{fmt(abs(float(tn.mean())))} % {'more' if tn.mean() > 0 else 'less'} total "
                "normal force."
            )
    return Table(
        "4. Optimal forces, HF vs SF contact",
        ["grasp", "method", "loads", "mean max |Δf| [%]", "max |Δf| [%]", "Σλ_n SF vs HF [%]"],
        rows,
        notes or ["Needs both contact models."],
        pd.DataFrame(data),
    )


def _pair_stats(A: np.ndarray, B: np.ndarray, j: pd.DataFrame, per: int):
    """Per load: the worst component difference [% of the largest force of A] and the total
    normal force of B vs A [%], over the loads where the difference is defined; None if none."""
    d = relative_difference(A, B, per).max(axis=1)
    keep = np.isfinite(d)
    if not keep.any():
        return None
    d, j = d[keep], j[keep]
    a, b = j["total_normal_force_a"], j["total_normal_force_b"]
    return d, j, 100 * (b - a) / a


def _method_diffs(df: pd.DataFrame, model: str, ref: str, only_linear: bool) -> list[dict]:
    out = []
    per = ContactModel(model).size
    for g in grasps(df):
        for v in force_variants(df):
            if v == ref or (only_linear and not v.startswith("linear")):
                continue
            A, B, j = paired_forces(df, g, model, ref, model, v)
            if len(j) == 0:
                continue
            stats = _pair_stats(A, B, j, per)
            if stats is None:
                continue
            d, j, tn = stats
            out.append({"grasp": g, "model": model, "variant": v, "loads": len(j),
                        "mean": float(np.mean(d)), "max": float(np.max(d)),
                        "total_normal": float(tn.mean())})  # fmt: skip
    return out


def _c5(df: pd.DataFrame) -> Table:
    ref = "nonlinear" if "nonlinear" in variant_order(df) else _force_reference(df)
    data = _method_diffs(df, "hard", ref, only_linear=False) if ref else []
    rows = [[d["grasp"], f"{ref} vs {d['variant']}", str(d["loads"]), fmt(d["mean"]),
             fmt(d["max"]), fmt(d["total_normal"])] for d in data]  # fmt: skip
    notes = []
    for g in grasps(df):
        ds = [d for d in data if d["grasp"] == g]
        if ds:
            close = [d["variant"] for d in ds if d["max"] < 0.1]
            notes.append(
                f"{g}: methods within 0.1 % of {ref} at every load: "
                f"{', '.join(close) or 'none'}; largest mean difference "
                f"{max(ds, key=lambda d: d['mean'])['variant']} "
                f"({fmt(max(d['mean'] for d in ds))} %)."
            )
    return Table(
        "5. Optimal forces among methods (HF contact)",
        ["grasp", "pair", "loads", "mean max |Δλ| [%]", "max |Δλ| [%]", "Σλ_n vs ref [%]"],
        rows,
        notes or ["Needs two methods."],
        pd.DataFrame(data),
    )


def _total_excess(df: pd.DataFrame, g: str, m: str, ref: str, v: str) -> float:
    """Mean 100 (sum l_n^v - sum l_n^ref) / sum l_n^ref [%] over the loads both solved."""
    _, _, j = paired_forces(df, g, m, ref, m, v)
    if len(j) == 0:
        return float("nan")
    a, b = j["total_normal_force_a"], j["total_normal_force_b"]
    ok = a > 1e-9
    return float((100 * (b[ok] - a[ok]) / a[ok]).mean()) if ok.any() else float("nan")


def _signed(x: float) -> str:
    return ("+" if x >= 0 else "") + fmt(x)


def _objective_split(df: pd.DataFrame, g: str, m: str) -> str | None:
    """Separate the linear method's two errors with ``socp_sum`` (sum l_n, exact cones):
    linearisation (linear-n_s vs socp_sum) and objective (socp vs socp_sum)."""
    vs = variant_order(df)
    if "socp_sum" not in vs:
        return None
    lin = [v for v in vs if v.startswith("linear")]
    parts = [f"{v} {_signed(_total_excess(df, g, m, 'socp_sum', v))} %" for v in lin]
    obj = _total_excess(df, g, m, "socp_sum", "socp") if "socp" in vs else float("nan")
    if not parts and not np.isfinite(obj):
        return None
    return (
        f"{g} {MODEL_LABEL.get(m, m)}: total normal force above the exact-cone minimum "
        f"(socp_sum): {', '.join(parts)} (linearisation); socp {_signed(obj)} % (its objective is "
        "||λ||², not Σλ_n)."
    )


def _c6(df: pd.DataFrame) -> Table:
    vs = variant_order(df)
    ref = "socp" if "socp" in vs else _force_reference(df)
    data = []
    for m in models(df):
        data += _method_diffs(df, m, ref, only_linear=True) if ref else []
    rows = [[d["grasp"], MODEL_LABEL.get(d["model"], d["model"]), d["variant"], fmt(d["mean"]),
             fmt(d["max"]), fmt(d["total_normal"])] for d in data]  # fmt: skip
    notes = []
    for g in grasps(df):
        for m in models(df):
            ds = [d for d in data if d["grasp"] == g and d["model"] == m]
            if len(ds) > 1:
                seq = " -> ".join(fmt(d["mean"]) for d in ds)
                mono = all(a["mean"] >= b["mean"] for a, b in itertools.pairwise(ds))
                notes.append(
                    f"{g} {MODEL_LABEL.get(m, m)}: mean difference from {ref} by n_s: {seq} % "
                    f"({'decreasing' if mono else 'not monotone'})."
                )
            split = _objective_split(df, g, m)
            if split:
                notes.append(split)
    return Table(
        f"6. Optimal forces of the linear method vs segments (reference {ref})",
        ["grasp", "model", "variant", "mean max |Δλ| [%]", "max |Δλ| [%]", "Σλ_n vs ref [%]"],
        rows,
        notes or ["Needs the linear method with a reference method."],
        pd.DataFrame(data),
    )


def comparisons(df: pd.DataFrame) -> list[Table]:
    """The six comparisons listed at the start of the paper's Results section."""
    return [_c1(df), _c2(df), _c3(df), _c4(df), _c5(df), _c6(df)]

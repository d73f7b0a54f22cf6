"""Markdown report of a robustness run: Table 10 replica, p_f(kappa) figures, sensitivities.

``write_report(result, directory)`` writes ``robustness.md`` and one PNG per method
(``robustness_pf_<method>.png``: p_f(kappa), one panel per grasp, one curve per criterion,
Wilson bands, zero drawn at zero on a symlog axis) and returns the Markdown path. Every
number comes from the result's tables.
"""

from __future__ import annotations

import os
import re

import numpy as np
import pandas as pd

from ..io.atomic import save_figure, write_text
from ..viz.style import GUIDE_COLOUR, criterion_colour
from .analysis import RobustnessResult

__all__ = [
    "PAPER_TABLE10",
    "curve_figure",
    "curve_figure_obj",
    "curves_plotly",
    "markdown",
    "table10_side_by_side",
    "write_html_report",
    "write_report",
]

#: Table 10 as printed: p_f [%] per (grasp, model) and method (absent: "—" in the paper;
#: "47.85" is printed without its % sign).
PAPER_TABLE10: dict[tuple[str, str], dict[str, float]] = {
    ("tip", "hard"): {"lmi": 1.2, "nonlinear": 0.5, "linear:4": 43.3, "linear:10": 39.5,
                      "linear:20": 38.6},
    ("tip", "soft"): {"lmi": 1.2, "nonlinear": 0.5},
    ("tripod", "hard"): {"lmi": 0.0, "nonlinear": 0.0, "linear:4": 99.9, "linear:10": 47.85,
                         "linear:20": 41.7},
    ("tripod", "soft"): {"lmi": 0.0, "nonlinear": 0.0},
}  # fmt: skip
#: What each criterion's column means in the side-by-side table.
CRITERION_NOTES = {
    "grip": "grip at κ = {kappa}: the planned normal forces times κ must still hold; κ is our "
    "own choice (the paper states no margin)",
    "replan": "replan at κ = {kappa}: the re-run may need at most κ times the planned total "
    "normal force (our reading of eq. 25 with a margin κ of our own choosing)",
    "rerun": "rerun: the method re-run on the perturbed grasp returns no admissible forces "
    "(status not optimal); no κ",
    "reach": "reach: a perturbed contact leaves its face or the hand cannot reach it within "
    "its joint limits; no κ, the same for every method and contact model",
}


def _pct(p: float, lo: float, hi: float) -> str:
    return f"{100 * p:.1f} [{100 * lo:.1f}, {100 * hi:.1f}]"


def table10_side_by_side(result: RobustnessResult, kappa: float | None = None) -> pd.DataFrame:
    """Per (grasp, model, method): the paper's p_f [%] beside every criterion's p_f [%]
    (Wilson interval) at ``kappa`` (default: the first of the run) for grip and replan."""
    s = result.settings
    kappa = s["kappas"][0] if kappa is None else float(kappa)
    c = result.curves
    rows = []
    for (grasp, model, method), d in c.groupby(["grasp", "model", "method"], sort=False):
        paper = PAPER_TABLE10.get((grasp, model), {}).get(method)
        row = {"grasp": grasp, "model": model, "method": method,
               "paper p_f [%]": "—" if paper is None else f"{paper:g}"}  # fmt: skip
        for crit in s["criteria"]:
            e = d[(d.criterion == crit) & np.isclose(d.kappa, kappa)]
            label = f"{crit} (κ = {kappa:g})" if crit in ("grip", "replan") else crit
            row[label] = _pct(*e[["p_f", "lower", "upper"]].iloc[0]) if len(e) else "—"
        rows.append(row)
    return pd.DataFrame(rows)


def _paper_table10_md() -> str:
    cols = ("lmi", "nonlinear", "linear:4", "linear:10", "linear:20")
    lines = ["| grasp | model | " + " | ".join(cols) + " |", "|---" * (len(cols) + 2) + "|"]
    for (g, m), row in PAPER_TABLE10.items():
        cells = [f"{row[c]:g}%" if c in row else "—" for c in cols]
        lines.append(f"| {g} | {m} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9]+", "_", text).strip("_")


def _md_table(df: pd.DataFrame, index: bool = True) -> str:
    if index:
        df = df.reset_index()
    cols = [str(c) for c in df.columns]
    lines = ["| " + " | ".join(cols) + " |", "| " + " | ".join("---" for _ in cols) + " |"]
    for row in df.itertuples(index=False):
        lines.append("| " + " | ".join(_fmt(v) for v in row) + " |")
    return "\n".join(lines)


def _fmt(v: object) -> str:
    if isinstance(v, float):
        if np.isnan(v):
            return "—"
        if np.isinf(v):
            return "∞" if v > 0 else "-∞"
        return f"{v:.4g}"
    return str(v)


#: (marker, line style) per criterion, with its colour (viz.style.criterion_colour):
#: distinct in colour, marker and dash.
_CRITERION_MARKS = {"grip": ("o", "-"), "replan": ("s", "--")}
_OTHER_MARKS = [("^", ":"), ("D", "-."), ("v", "-")]


def _criterion_style(name: str, j: int) -> tuple[str, str, str]:
    """(colour, marker, line style) of criterion ``name``, the ``j``-th of its figure."""
    mk, ls = _CRITERION_MARKS.get(name, _OTHER_MARKS[j % len(_OTHER_MARKS)])
    return criterion_colour(name, j), mk, ls


def _short(text: str, n: int = 38) -> str:
    text = str(text)
    return text if len(text) <= n else "…" + text[-(n - 1) :]


def curve_figure_obj(result: RobustnessResult, method: str):
    """The p_f(kappa) figure of one method: one panel per grasp (small multiples), one
    curve per criterion with its Wilson band.

    The y axis is linear from 0 to 1e-3 and logarithmic above (symlog): a curve with no
    failure sits at p_f = 0, drawn at zero, not at an invented floor; 1 % and 0.1 % are
    marked. The legend sits inside the figure (below the panels); long grasp-file names
    are shortened in the panel titles.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    c = result.curves[result.curves.method == method]
    cases = list(dict.fromkeys(c["case"]))
    ncol = min(3, max(1, len(cases)))
    nrow = -(-len(cases) // ncol) if cases else 1
    fig, axes = plt.subplots(nrow, ncol, figsize=(3.6 * ncol, 2.9 * nrow + 0.8),
                             squeeze=False, sharex=True, sharey=True)  # fmt: skip
    crits = list(dict.fromkeys(c["criterion"]))
    styles = {k: _criterion_style(k, i) for i, k in enumerate(crits)}
    for ax, case in zip(axes.flat, cases):
        for crit in crits:
            d = c[(c["case"] == case) & (c["criterion"] == crit)].sort_values("kappa")
            if d.empty:
                continue
            col, mk, ls = styles[crit]
            ax.fill_between(d.kappa, d.lower, d.upper, color=col, alpha=0.18, lw=0)
            ax.plot(d.kappa, d.p_f, ls=ls, color=col, marker=mk, ms=3, mfc="none",
                    markevery=max(1, len(d) // 10), label=crit)  # fmt: skip
        ax.set_yscale("symlog", linthresh=1e-3, linscale=0.5)
        ax.set_ylim(0, 1.05)
        ax.axhline(0.01, color=GUIDE_COLOUR, lw=0.6)
        ax.axhline(0.001, color=GUIDE_COLOUR, lw=0.6, ls=":")
        ax.set_title(_short(case), fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
    for ax in axes.flat[len(cases) :]:
        ax.set_visible(False)
    for ax in axes[-1]:
        ax.set_xlabel("factor κ")
    for ax in axes[:, 0]:
        ax.set_ylabel("p_f")
    sig = result.settings.get("sigma")
    fig.suptitle(
        f"{method}: p_f(κ) with 95 % bands, σ = {np.round(np.asarray(sig) * 1e3, 3).tolist()} "
        "mm (grip: grip factor; replan: allowed force ratio)", fontsize=9,
    )  # fmt: skip
    handles, labels = axes.flat[0].get_legend_handles_labels()
    if handles:
        fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=8,
                   frameon=False)  # fmt: skip
    fig.tight_layout(rect=(0, 0.06, 1, 0.95))
    return fig


def curve_figure(result: RobustnessResult, method: str, path: str) -> str:
    """PNG of p_f(kappa) for one method (:func:`curve_figure_obj`)."""
    save_figure(curve_figure_obj(result, method), path, close=True, dpi=120)
    return path


def markdown(result: RobustnessResult, figures: dict[str, str] | None = None) -> str:
    """The report text (figures: method -> PNG file name to link)."""
    s = result.settings
    out = ["# Robustness to contact-location uncertainty", ""]
    sig = np.asarray(s["sigma"]) * 1e3
    out.append(
        f"Contact offsets ~ N(mean, σ²) per contact and surface direction, σ = "
        f"{np.round(sig, 3).tolist()} mm, mean = {s['mean']} m; friction CV = {s['mu_cv']}; "
        f"hand Jacobian: {s['jacobian']}; seed {s['seed']}; confidence {s['confidence']}."
    )
    out.append("")
    out.append("Criteria (failure at κ when the factor S > κ):")
    out.append("")
    out.append(
        "- **grip**: S = min{s : ∃λ, G'λ = −g', λ_i ∈ K_i' (exact cones, true μ), "
        "λ_n,i ≤ s f_i*, τ_L ≤ J'ᵀλ ≤ τ_U}: the planned normal forces f* times κ must "
        "still hold the load at the perturbed contacts."
    )
    out.append(
        "- **replan** (paper eq. 25): S = Σ λ'_n / Σ f*, the same method re-run on the "
        "perturbed grasp (∞ when it finds no solution)."
    )
    out.append(
        "- **rerun**: S = 0 when the method re-run on the perturbed grasp returns status "
        "optimal, ∞ otherwise (fails at every κ exactly when it finds no admissible forces)."
    )
    out.append(
        "- **reach**: S = ∞ when a perturbed contact's unclipped offset leaves its face or "
        "inverse kinematics within the joint limits cannot put its phalanx there, else 0."
    )
    out.append("")
    if len(result.curves):
        out += _side_by_side_section(result)
    if len(result.cases):
        out.append("## Grasps")
        out.append("")
        out.append(_md_table(result.cases, index=False))
        out.append("")
    if len(result.plans):
        out.append("## Plans")
        out.append("")
        out.append(_md_table(result.plans, index=False))
        out.append("")
    if len(result.curves):
        for crit in s["criteria"]:
            for kappa in s["kappas"]:
                out.append(f"## Table 10 replica: criterion {crit}, κ = {kappa}")
                out.append("")
                out.append("p_f with its Wilson interval [%]:")
                out.append("")
                out.append(_md_table(result.table10(crit, kappa)))
                out.append("")
    out.append("Paper's Table 10 (its criterion and σ are not stated in the paper):")
    out.append("")
    out.append(_paper_table10_md())
    out.append("")
    if len(result.targets):
        out.append("## Factor needed for a target p_f")
        out.append("")
        t = result.targets.pivot_table(
            index=["case", "method", "criterion"],
            columns="target_p_f",
            values=["kappa", "lower", "upper"],
            aggfunc="first",
        )
        t.columns = [f"{a} (p_f ≤ {b:g})" for a, b in t.columns]
        out.append(_md_table(t))
        out.append("")
    if figures:
        out.append("## p_f(κ) curves")
        out.append("")
        for method, fname in figures.items():
            out.append(f"![p_f(κ), {method}]({fname})")
            out.append("")
    if len(result.contacts):
        kappa = s["kappas"][0]
        out.append(f"## Sensitivity ranking per contact (κ = {kappa})")
        out.append("")
        out.append(
            "α_σ of a contact = Σ over its two location variables of α_σ,i = "
            "(∂p_f/∂σ_i)(σ_i/p_f) (eq. 28): the relative change of p_f per relative change "
            "of that contact's σ. |α_μ| = norm of (α_μ,u, α_μ,v) (eq. 27). Score-function "
            "estimates ± standard error."
        )
        out.append("")
        c = result.contacts[np.isclose(result.contacts.kappa, kappa)]
        for (case, method, crit), d in c.groupby(["case", "method", "criterion"], sort=False):
            d = d.sort_values("rank")
            out.append(f"**{case}, {method}, {crit}** (p_f = {d.p_f.iloc[0]:.4g})")
            out.append("")
            show = d[["rank", "contact", "alpha_sigma", "se_alpha_sigma", "alpha_mu_norm"]]
            out.append(_md_table(show, index=False))
            out.append("")
    return "\n".join(out)


def _side_by_side_section(result: RobustnessResult) -> list[str]:
    s = result.settings
    kappa = s["kappas"][0]
    sig = np.round(np.asarray(s["sigma"]) * 1e3, 3).tolist()
    out = [f"## Table 10 beside the paper (every criterion, κ = {kappa:g})", ""]
    out.append(
        f"Perturbation: each contact's two surface offsets independent normals, mean "
        f"{s['mean']} m, σ = {sig} mm (the paper does not state its σ or distribution: it "
        "cites Ref. [28] for them); cells: p_f [%] with its Wilson interval."
    )
    out.append("")
    out.append(_md_table(table10_side_by_side(result), index=False))
    out.append("")
    out += [f"- {CRITERION_NOTES[c].format(kappa=f'{kappa:g}')}." for c in s["criteria"]]
    out.append("")
    return out


def curves_plotly(result: RobustnessResult, method: str):
    """Interactive p_f(kappa) of one method: one panel per grasp, one curve per criterion
    with its Wilson band (hover: kappa, p_f and the interval); linear y axis (zero at zero)."""
    import plotly.graph_objects as go
    from plotly.subplots import make_subplots

    c = result.curves[result.curves.method == method]
    cases = list(dict.fromkeys(c["case"]))
    ncol = min(3, max(1, len(cases)))
    nrow = max(1, -(-len(cases) // ncol))
    fig = make_subplots(nrow, ncol, subplot_titles=[_short(x) for x in cases],
                        shared_yaxes=True)  # fmt: skip
    crits = list(dict.fromkeys(c["criterion"]))
    for k, case in enumerate(cases):
        r, col = k // ncol + 1, k % ncol + 1
        for i, crit in enumerate(crits):
            d = c[(c["case"] == case) & (c["criterion"] == crit)].sort_values("kappa")
            colour = criterion_colour(crit, i)
            band = list(d.kappa) + list(d.kappa[::-1])
            fig.add_trace(go.Scatter(x=band, y=list(d.upper) + list(d.lower[::-1]),
                                     fill="toself", line=dict(width=0), fillcolor=colour,
                                     opacity=0.2, hoverinfo="skip", showlegend=False,
                                     legendgroup=crit), r, col)  # fmt: skip
            fig.add_trace(go.Scatter(
                x=d.kappa, y=d.p_f, mode="lines", line=dict(color=colour), name=crit,
                legendgroup=crit, showlegend=k == 0, customdata=list(zip(d.lower, d.upper)),
                hovertemplate=f"{_short(case)} {crit}<br>κ %{{x:.3g}}<br>p_f %{{y:.4g}} "
                "[%{customdata[0]:.3g}, %{customdata[1]:.3g}]<extra></extra>",
            ), r, col)  # fmt: skip
    fig.update_layout(title=f"{method}: p_f(κ) with 95 % Wilson bands",
                      height=300 * nrow + 100)  # fmt: skip
    fig.update_yaxes(range=[0, 1.02])
    return fig


def write_html_report(result: RobustnessResult, directory: str) -> str:
    """Write ``robustness.html`` (the text and tables of robustness.md with interactive
    p_f(kappa) figures) into ``directory``; returns its path. Needs the ``html`` extra."""
    from ..io.htmlpage import write_page

    figs, names = {}, {}
    for method in result.settings["methods"]:
        if len(result.curves) and (result.curves.method == method).any():
            fname = f"robustness_pf_{_slug(method)}.png"
            figs[fname], names[method] = curves_plotly(result, method), fname
    path = os.path.join(directory, "robustness.html")
    write_page(path, markdown(result, names), figs, "graspforce robustness report")
    return path


def write_report(result: RobustnessResult, directory: str) -> str:
    """Write robustness.md and the p_f(kappa) PNGs into ``directory``; return the .md path."""
    os.makedirs(directory, exist_ok=True)
    figures = {}
    if len(result.curves):
        for method in result.settings["methods"]:
            if not (result.curves.method == method).any():
                continue
            fname = f"robustness_pf_{_slug(method)}.png"
            curve_figure(result, method, os.path.join(directory, fname))
            figures[method] = fname
    text = markdown(result, figures)
    path = os.path.join(directory, "robustness.md")
    write_text(path, text)
    return path

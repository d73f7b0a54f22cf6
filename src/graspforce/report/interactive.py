"""The study report as one HTML page: its Markdown tables and interactive figures (plotly).

``write_html_report(rows, out_dir, meta)`` writes ``out_dir/report.html`` beside
``report.md``: the same text and tables, with the three figures as plotly charts (hover for
values; same data and selection as the PNGs of :mod:`.figures`). Needs the ``html`` extra.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import pandas as pd

from ..io.atomic import ensure_writable_dir
from ..io.htmlpage import write_page
from ..viz.style import series_colour
from .figures import STYLES, grip_force_data, lp_convergence_data
from .markdown import render
from .tables import MODEL_LABEL, grasps, models, variant_order

__all__ = ["figures_html", "write_html_report"]

_DASH = {"-": "solid", "--": "dash", ":": "dot", "-.": "dashdot"}
_SYMBOL = {
    "o": "circle-open", "s": "square-open", "^": "triangle-up-open", "D": "diamond-open",
    "v": "triangle-down-open", "P": "cross-open", "X": "x-open", "*": "star-open",
}  # fmt: skip


def _style(j: int) -> dict:
    mk, ls, lw = STYLES[j % len(STYLES)]
    col = series_colour(j)
    return dict(line=dict(dash=_DASH[ls], width=lw, color=col),
                marker=dict(symbol=_SYMBOL[mk], size=6, color=col))  # fmt: skip


def _solve_time(df: pd.DataFrame):
    import plotly.graph_objects as go
    from plotly.subplots import make_subplots

    ms, vs = models(df), variant_order(df)
    fig = make_subplots(1, len(ms), subplot_titles=[f"{MODEL_LABEL.get(m, m)} contact"
                                                   for m in ms], shared_yaxes=True)  # fmt: skip
    for c, m in enumerate(ms):
        for j, v in enumerate(vs):
            s = df[(df["model"] == m) & (df["variant"] == v) & df["found"]]
            s = s[s["solve_time"] > 0]
            if s.empty:
                continue
            fig.add_trace(go.Box(x=s["grasp"], y=s["solve_time"] * 1e3, name=v, legendgroup=v,
                                 showlegend=c == 0, boxpoints=False, offsetgroup=v,
                                 marker_color=series_colour(j)),
                          1, c + 1)  # fmt: skip
    fig.update_layout(boxmode="group", title="Solve time per method (this machine)")
    fig.update_yaxes(type="log", title_text="solve time [ms]", col=1)
    return fig


def _grip_force(df: pd.DataFrame):
    import plotly.graph_objects as go
    from plotly.subplots import make_subplots

    ms, gs, vs = models(df), grasps(df), variant_order(df)
    titles = [f"{g}, {MODEL_LABEL.get(m, m)}" for m in ms for g in gs]
    fig = make_subplots(len(ms), len(gs), subplot_titles=titles)
    for r, m in enumerate(ms):
        for c, g in enumerate(gs):
            data, _ = grip_force_data(df, g, m)
            for j, v in enumerate(vs):
                s = data[data["variant"] == v].sort_values("magnitude")
                if s.empty:
                    continue
                fig.add_trace(go.Scatter(
                    x=s["magnitude"], y=s["force"], mode="lines+markers", name=v, legendgroup=v,
                    showlegend=(r, c) == (0, 0), **_style(j),
                    hovertemplate=f"{v}<br>load %{{x:.4g}} N<br>Σλ_n %{{y:.4g}} N<extra></extra>",
                ), r + 1, c + 1)  # fmt: skip
    fig.update_layout(
        height=330 * len(ms) + 80,
        title="Total grip force Σλ_n [N] vs load "
        "magnitude [N] (mean over all directions; a curve ends where its method "
        "first fails a direction)",
    )
    fig.update_xaxes(title_text="applied load magnitude [N]", row=len(ms))
    fig.update_yaxes(title_text="Σλ_n [N]", col=1)
    return fig


def _lp_convergence(df: pd.DataFrame):
    import plotly.graph_objects as go

    data = lp_convergence_data(df)
    fig = go.Figure()
    for j, ((g, m), s) in enumerate(data.groupby(["grasp", "model"], sort=False)):
        fig.add_trace(go.Scatter(x=s["segments"], y=s["excess"], mode="lines+markers",
                                 name=f"{g} {MODEL_LABEL.get(m, m)}", **_style(j)))  # fmt: skip
    ref = data["reference"].iloc[0] if len(data) else "reference"
    fig.update_layout(title="Linear method: total normal force vs segments",
                      xaxis_title="polyhedral cone segments n_s",
                      yaxis_title=f"Σλ_n linear vs {ref} [%]")  # fmt: skip
    return fig


def figures_html(df: pd.DataFrame) -> dict[str, Any]:
    """{PNG file name: plotly figure} for the report's figures."""
    return {"solve_time.png": _solve_time(df), "grip_force.png": _grip_force(df),
            "lp_convergence.png": _lp_convergence(df)}  # fmt: skip


def write_html_report(
    rows: pd.DataFrame, out_dir: str | os.PathLike[str], meta: dict[str, Any] | None = None
) -> Path:
    """Write ``out_dir/report.html`` (text and tables of report.md, interactive figures)."""
    out = ensure_writable_dir(out_dir)
    figs = figures_html(rows)
    names = {Path(n).stem: out / n for n in figs}
    return write_page(out / "report.html", render(rows, names, meta), figs,
                      "graspforce study report")  # fmt: skip

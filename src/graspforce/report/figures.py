"""The report's figures, drawn from the result rows alone (matplotlib, Agg backend).

- ``solve_time.png``: solve time [s] per method, one panel per contact model, grouped by
  grasp, log scale (box: quartiles, whiskers: 5th-95th percentiles).
- ``grip_force.png``: total grip force sum_i l_n,i [N] per method vs the applied load's
  magnitude [N], the mean over the directions run; one panel per grasp x contact model.
  Each method's curve holds only the magnitudes at which that method solved every direction
  run (a mean over fewer directions would dip where infeasible loads drop out), so every
  point averages the same directions and a curve ends where the method first fails a
  direction (a conservative LP, e.g. linear-4 on soft contacts, ends early; a method that
  fails some direction at every magnitude has no curve and is named in the panel title).
  Methods that agree (socp, nonlinear, lmi compute the same optimum) would hide each other:
  each has its own marker and line style, drawn wider first.
- ``lp_convergence.png``: how the linear method's total normal force approaches the
  reference as the cone segments n_s grow:
  100 (sum l_n^linear - sum l_n^ref) / sum l_n^ref [%], the mean over the loads both solved.
  The reference is ``socp_sum`` when the rows have it: the same objective (sum l_n) over the
  exact cones, so the gap is the linearisation error alone, >= 0 and vanishing as n_s grows.
  Without it, socp (else nonlinear): that reference minimises ||lambda||^2 instead, so the
  gap levels off at the difference of the two objectives' optima.

Each function writes one PNG atomically (temp file + os.replace) and returns its path; the
``*_figure`` builders return the matplotlib figure (every panel with more than one series has
a legend: tested).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import pandas as pd

from ..io.atomic import save_figure
from ..viz.style import INK, series_colour
from .tables import MODEL_LABEL, grasps, models, paired_forces, variant_order

__all__ = [
    "STYLES",
    "grip_force",
    "grip_force_data",
    "grip_force_figure",
    "lp_convergence",
    "lp_convergence_figure",
    "solve_time",
    "solve_time_figure",
    "write_figures",
]

#: (marker, line style, line width) per series, in order: distinct even where lines coincide.
STYLES = [("o", "-", 3.2), ("s", "--", 2.6), ("^", ":", 2.2), ("D", "-.", 1.8),
          ("v", "-", 1.4), ("P", "--", 1.1), ("X", ":", 0.9), ("*", "-.", 0.8)]  # fmt: skip


def _save(fig, path: Path) -> Path:
    return save_figure(fig, path, close=True, bbox_inches="tight")


def solve_time(df: pd.DataFrame, path: Path) -> Path:
    """Box plots of solve time per variant, grasp groups, log y (found solves)."""
    return _save(solve_time_figure(df), path)


def solve_time_figure(df: pd.DataFrame):
    """The figure of :func:`solve_time`."""
    ms, gs, vs = models(df), grasps(df), variant_order(df)
    fig, axes = plt.subplots(1, len(ms), figsize=(6.5 * len(ms), 4.2), squeeze=False)
    width = 0.8 / max(len(vs), 1)
    for ax, m in zip(axes[0], ms):
        for j, v in enumerate(vs):
            data, pos = [], []
            for i, g in enumerate(gs):
                t = df.loc[
                    (df["model"] == m) & (df["grasp"] == g) & (df["variant"] == v) & df["found"],
                    "solve_time",
                ].to_numpy()
                t = t[t > 0]
                if len(t):
                    data.append(t)
                    pos.append(i - 0.4 + width * (j + 0.5))
            if not data:
                continue
            bp = ax.boxplot(
                data, positions=pos, widths=width * 0.85, whis=(5, 95), showfliers=False,
                patch_artist=True, manage_ticks=False,
            )  # fmt: skip
            for b in bp["boxes"]:
                b.set_facecolor(series_colour(j))
                b.set_alpha(0.75)
            ax.plot([], [], "s", color=series_colour(j), label=v)
        ax.set_yscale("log")
        ax.set_xticks(range(len(gs)), gs)
        ax.set_ylabel("solve time [s]")
        ax.set_title(f"{MODEL_LABEL.get(m, m)} contact")
        ax.grid(True, axis="y", which="both", alpha=0.3)
        ax.legend(fontsize=8, ncol=2)
    fig.suptitle("Solve time per method (this machine)")
    return fig


def grip_force_data(df: pd.DataFrame, grasp: str, model: str) -> tuple[pd.DataFrame, int]:
    """Mean total normal force per (variant, magnitude) over the directions run, at the
    magnitudes where that variant solved every direction; and the number of magnitudes run.

    Returns (frame with columns variant, magnitude, force; n_magnitudes_run)."""
    sub = df[(df["model"] == model) & (df["grasp"] == grasp)]
    n_run = int(sub["magnitude_index"].nunique())
    if sub.empty:
        return pd.DataFrame(columns=["variant", "magnitude", "force"]), n_run
    ok = sub.groupby(["variant", "magnitude_index"])["found"].transform("all")
    keep = sub[ok]  # (variant, magnitude) pairs solved in every direction
    curve = keep.groupby(["variant", "magnitude_index"], sort=False).agg(
        magnitude=("magnitude", "mean"), force=("total_normal_force", "mean")
    )
    return curve.reset_index()[["variant", "magnitude", "force"]], n_run


def grip_force(df: pd.DataFrame, path: Path) -> Path:
    """Mean over directions of the total normal force vs load magnitude, per variant."""
    return _save(grip_force_figure(df), path)


def grip_force_figure(df: pd.DataFrame):
    """The figure of :func:`grip_force` (see the module docstring for what is drawn)."""
    ms, gs, vs = models(df), grasps(df), variant_order(df)
    fig, axes = plt.subplots(
        len(ms), len(gs), figsize=(4.4 * len(gs), 3.6 * len(ms)), squeeze=False
    )
    for r, m in enumerate(ms):
        for c, g in enumerate(gs):
            ax = axes[r][c]
            data, n_run = grip_force_data(df, g, m)
            for j, v in enumerate(vs):
                s = data[data["variant"] == v].sort_values("magnitude")
                if s.empty:
                    continue
                mk, ls, lw = STYLES[j % len(STYLES)]
                ax.plot(
                    s["magnitude"],
                    s["force"],
                    marker=mk,
                    ls=ls,
                    lw=lw,
                    ms=2 + lw,
                    color=series_colour(j),
                    mfc="none",
                    markevery=max(1, len(s) // 12),
                    label=v,
                )  # fmt: skip  (colour by variant: stable when one has no curve)
            run = set(df[(df["grasp"] == g) & (df["model"] == m)]["variant"])
            missing = [v for v in vs if v in run and v not in set(data["variant"])]
            note = f"; no curve: {', '.join(missing)}" if missing else ""
            ax.set_title(f"{g}, {MODEL_LABEL.get(m, m)} ({n_run} magnitudes run{note})",
                         fontsize=9)  # fmt: skip
            ax.set_xlabel("applied load magnitude [N]")
            ax.set_ylabel("total normal force Σλ_n [N]")
            ax.grid(True, alpha=0.3)
            if ax.get_legend_handles_labels()[1]:
                ax.legend(fontsize=7)
    fig.suptitle(
        "Total grip force per method (mean over all directions; a curve ends where its "
        "method first fails a direction)", fontsize=10,
    )  # fmt: skip
    fig.tight_layout()
    return fig


def lp_convergence_data(df: pd.DataFrame) -> pd.DataFrame:
    """(grasp, model, segments, excess %) of linear's total normal force over the ref's."""
    vs = variant_order(df)
    ref = next((r for r in ("socp_sum", "socp", "nonlinear") if r in vs), None)
    out = []
    if ref is None:
        return pd.DataFrame(columns=["grasp", "model", "segments", "excess", "reference"])
    lin = df[df["method"] == "linear"][["variant", "segments"]].drop_duplicates()
    for g in grasps(df):
        for m in models(df):
            for v, s in lin.sort_values("segments").itertuples(index=False):
                _, _, j = paired_forces(df, g, m, ref, m, v)
                if len(j) == 0:
                    continue
                a, b = j["total_normal_force_a"], j["total_normal_force_b"]
                out.append({"grasp": g, "model": m, "segments": int(s), "reference": ref,
                            "excess": float((100 * (b - a) / a).mean())})  # fmt: skip
    return pd.DataFrame(out)


def lp_convergence(df: pd.DataFrame, path: Path) -> Path:
    """Excess [%] of linear's total normal force over the reference's, vs n_s."""
    return _save(lp_convergence_figure(df), path)


def lp_convergence_figure(df: pd.DataFrame):
    """The figure of :func:`lp_convergence`."""
    data = lp_convergence_data(df)
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    if data.empty:
        ax.text(0.5, 0.5, "no linear-method rows with a reference", ha="center")
    else:
        for j, ((g, m), s) in enumerate(data.groupby(["grasp", "model"], sort=False)):
            mk, ls, _ = STYLES[j % len(STYLES)]
            ax.plot(s["segments"], s["excess"], marker=mk, ls=ls, color=series_colour(j),
                    label=f"{g} {MODEL_LABEL.get(m, m)}")  # fmt: skip
        ax.axhline(0.0, color=INK, lw=0.8)
        ax.set_xticks(sorted(data["segments"].unique()))
        ax.set_ylabel(f"Σλ_n linear vs {data['reference'].iloc[0]} [%]")
        ax.legend(fontsize=8)
    ax.set_xlabel("polyhedral cone segments n_s")
    ax.grid(True, alpha=0.3)
    ax.set_title("Linear method: total normal force vs segments")
    return fig


def write_figures(df: pd.DataFrame, out_dir: Path) -> dict[str, Path]:
    """All figures into ``out_dir``; returns {name: path}."""
    out_dir = Path(out_dir)
    return {
        "solve_time": solve_time(df, out_dir / "solve_time.png"),
        "grip_force": grip_force(df, out_dir / "grip_force.png"),
        "lp_convergence": lp_convergence(df, out_dir / "lp_convergence.png"),
    }

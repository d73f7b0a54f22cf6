"""Capacity over many directions, and its picture.

``capacity_map(problem, directions)`` with ``directions`` (k, 3) unit vectors (Table 2's 18,
:func:`graspforce.scenarios.directions`, or a dense sphere, :func:`sphere`) computes, per
direction u, the largest extra FORCE t_f u [N] (wrench [u; 0]) and the largest extra MOMENT
t_m u [N m] (wrench [0; u]) the grasp holds on top of the base load; with (k, 6) wrench
directions it computes one scale per wrench.  One :class:`CapacitySolver` (one Clarabel
set-up) serves every direction.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from ..core.checks import check_matrix
from ..core.contact import fibonacci_sphere
from ..errors import InputError
from ._types import ProblemSource
from .capacity import Capacity, CapacitySolver

__all__ = ["CapacityMap", "capacity_map", "plot_capacity_map", "sphere"]


def sphere(count: int) -> np.ndarray:
    """``count`` unit directions (count, 3) spread evenly on the sphere (Fibonacci lattice)."""
    if (
        isinstance(count, bool)
        or not isinstance(count, (int, np.integer))
        or not 1 <= count <= 10**6
    ):
        raise InputError(f"count must be an integer in [1, 1000000], got {count!r}")
    return fibonacci_sphere(int(count))


@dataclass(frozen=True)
class CapacityMap:
    """Per direction: ``force`` (k,) [N] and ``moment`` (k,) [N m] capacities for (k, 3)
    directions (``moment`` None for (k, 6) wrench directions, where ``force`` holds the
    wrench scale); the per-direction :class:`Capacity` results in ``force_results`` /
    ``moment_results``; ``seconds``: total solve time."""

    directions: np.ndarray
    force: np.ndarray
    moment: np.ndarray | None
    force_results: list[Capacity]
    moment_results: list[Capacity] | None
    seconds: float


def capacity_map(
    problem_or_scenario: ProblemSource, directions: ArrayLike, base: ArrayLike | None = None
) -> CapacityMap:
    """Capacities along every direction (see module docstring)."""
    D = check_matrix("directions", directions, (None, None))
    if D.shape[1] not in (3, 6) or D.shape[0] == 0:
        raise InputError(f"directions must be (k, 3) forces or (k, 6) wrenches, got {D.shape}")
    solver = CapacitySolver(problem_or_scenario, base)
    if D.shape[1] == 6:
        res = [solver.solve(d) for d in D]
        return CapacityMap(
            D, np.array([r.scale for r in res]), None, res, None, sum(r.solve_time for r in res)
        )
    zero = np.zeros(3)
    fr = [solver.solve(np.concatenate([u, zero])) for u in D]
    mr = [solver.solve(np.concatenate([zero, u])) for u in D]
    sec = sum(r.solve_time for r in fr + mr)
    return CapacityMap(
        D, np.array([r.scale for r in fr]), np.array([r.scale for r in mr]), fr, mr, sec
    )


def plot_capacity_map(cmap: CapacityMap, path: str | os.PathLike[str], title: str = "") -> Path:
    """PNG: per direction the largest force [N] and moment [N m]; bars for a few
    directions (numbered from 1, Table 2's order), 3-D capacity surfaces t u for many."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..io.atomic import save_figure
    from ..viz.style import CAPACITY_CMAP, CAPACITY_COLOUR, HIGHLIGHT_COLOUR, INK, UNBOUNDED_COLOUR

    if cmap.moment is None:
        raise InputError("plot_capacity_map needs a map over (k, 3) directions")
    k = len(cmap.directions)
    panels = (("force", cmap.force, "N"), ("moment", cmap.moment, "N m"))
    if k <= 40:
        fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
        for ax, (name, v, unit) in zip(axes, panels):
            finite = np.where(np.isfinite(v), v, np.nan)
            top = np.nanmax(finite) if np.isfinite(finite).any() else 1.0
            shown = np.where(np.isinf(v), 1.1 * top, finite)
            bars = ax.bar(np.arange(1, k + 1), shown, color=CAPACITY_COLOUR)
            for b, val in zip(bars, v):
                if np.isinf(val):
                    b.set_color(UNBOUNDED_COLOUR)
                    ax.text(
                        b.get_x() + b.get_width() / 2,
                        b.get_height(),
                        "inf",
                        ha="center",
                        va="bottom",
                        fontsize=7,
                    )
            ax.set_ylabel(f"largest extra {name} [{unit}]\n(along the direction)")
            ax.grid(axis="y", alpha=0.3)
        axes[-1].set_xlabel("direction (Table 2 numbering)")
        axes[-1].set_xticks(np.arange(1, k + 1))
    else:  # a map of the sphere: azimuth x elevation, colour = capacity (log scale)
        from matplotlib.colors import LogNorm

        u = cmap.directions
        az = np.degrees(np.arctan2(u[:, 1], u[:, 0]))
        el = np.degrees(np.arcsin(np.clip(u[:, 2], -1.0, 1.0)))
        fig, axes = plt.subplots(1, 2, figsize=(12, 4.6))
        for ax, (name, v, unit) in zip(axes, panels):
            ok = np.isfinite(v) & (v > 0)
            if ok.any():
                sc = ax.scatter(
                    az[ok],
                    el[ok],
                    c=v[ok],
                    s=14,
                    cmap=CAPACITY_CMAP,
                    norm=LogNorm(v[ok].min(), max(v[ok].max(), 1.0001 * v[ok].min())),
                )
                fig.colorbar(sc, ax=ax, label=f"largest extra {name} [{unit}] (log)")
            inf, zero = np.isinf(v), v == 0
            ax.scatter(az[inf], el[inf], marker="x", c=HIGHLIGHT_COLOUR, s=14, label="unbounded")
            ax.scatter(az[zero], el[zero], marker=".", c=INK, s=10, label="zero")
            ax.set_xlim(-180, 180)
            ax.set_ylim(-90, 90)
            ax.set_xlabel("azimuth of the direction [deg] (from +x toward +y)")
            ax.set_ylabel("elevation [deg] (toward +z)")
            ax.set_title(f"{name} capacity over {len(v)} directions", fontsize=10)
            if inf.any() or zero.any():
                ax.legend(loc="lower left", fontsize=8)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return save_figure(fig, Path(path), close=True, dpi=110)

"""Every method on one problem and load, side by side (the paper's Tables 4-9).

:func:`compare` solves one (problem, wrench) with each method (``linear`` once per entry of
``segments``) and returns a :class:`ComparisonTable`: per method the contact forces
lambda (m,) in contact frames [N, N m], both objectives (||lambda||^2 [N^2] and the sum of
normal forces [N], whatever the method minimised), the solve time [s], status, and the
percent difference of every force component from the reference method's answer,

    d_j = 100 (lambda_j - lambda_ref,j) / max_i ||f_ref,i||     [%]

i.e. relative to the largest contact force (the norm of a contact's (l_n, l_t, l_o)) of the
reference solve, so that near-zero components (released contacts) do not blow up the
percentages; the study report's Tables 8-9 use the same scale.
"""

from __future__ import annotations

import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..core.checks import check_int
from ..core.grasp import Grasp
from ..core.problem import ForceProblem
from ..core.solution import Solution
from ..errors import InputError, UnknownMethodError
from . import get_solver
from . import methods as available_methods

__all__ = ["ComparisonRow", "ComparisonTable", "compare"]

_ORDER = ("socp", "nonlinear", "lmi", "linear", "socp_sum")
_COMPONENTS = ("n", "t", "o", "m")


@dataclass
class ComparisonRow:
    """One method's answer in a comparison."""

    label: str
    method: str
    options: dict[str, Any]
    solution: Solution
    time: float
    percent_diff: np.ndarray | None = None

    @property
    def status(self) -> str:
        return self.solution.status

    @property
    def forces(self) -> np.ndarray:
        """Stacked lambda (m,) [N, N m] in contact frames (NaN when not found)."""
        return self.solution.lam

    @property
    def objective_quadratic(self) -> float:
        """||lambda||^2 [N^2] (all components, as the quadratic methods report)."""
        lam = self.solution.lam
        return float(lam @ lam) if np.all(np.isfinite(lam)) else float("nan")

    @property
    def objective_normal(self) -> float:
        """Sum of normal forces [N] (the linear method's objective)."""
        return float(np.sum(self.solution.normal_forces))

    @property
    def max_percent_diff(self) -> float:
        if self.percent_diff is None or not np.all(np.isfinite(self.percent_diff)):
            return float("nan")
        return float(np.abs(self.percent_diff).max())


@dataclass
class ComparisonTable:
    """Rows of :class:`ComparisonRow`, with the reference they are compared to."""

    problem: ForceProblem
    wrench: np.ndarray
    reference: str | None
    rows: list[ComparisonRow] = field(default_factory=list)

    def row(self, label: str) -> ComparisonRow:
        for r in self.rows:
            if r.label == label:
                return r
        raise InputError(f"no row {label!r}; rows are {[r.label for r in self.rows]}")

    @property
    def labels(self) -> list[str]:
        return [r.label for r in self.rows]

    def records(self) -> list[dict[str, Any]]:
        """One flat dict per method (for tables / DataFrames)."""
        out = []
        for r in self.rows:
            out.append(
                {
                    "label": r.label,
                    "method": r.method,
                    "status": r.status,
                    "objective_quadratic": r.objective_quadratic,
                    "objective_normal": r.objective_normal,
                    "time": r.time,
                    "iterations": r.solution.iterations,
                    "max_percent_diff": r.max_percent_diff,
                    "forces": [float(x) for x in r.forces],
                    "percent_diff": None
                    if r.percent_diff is None
                    else [float(x) for x in r.percent_diff],
                }
            )
        return out

    def format_text(self, digits: int = 3) -> str:
        """A plain-text table: forces per component, objectives, times, percent differences."""
        p = self.problem
        labels = self.labels
        names = [
            f"{i + 1} {_COMPONENTS[j]}" for i in range(p.n_contacts) for j in range(p.sizes[i])
        ]
        w0 = max(22, *(len(n) for n in names))
        w = max(12, digits + 8, *(len(lb) + 1 for lb in labels))

        def line(name: str, cells: Iterable[str]) -> str:
            return name.ljust(w0) + "".join(c.rjust(w) for c in cells)

        def num(x: float, d: int = digits) -> str:
            return "—" if not np.isfinite(x) else f"{x:.{d}f}"

        g = self.wrench
        out = [
            f"Load g = [{', '.join(f'{v:g}' for v in g)}] [N, N m]; {p!r}",
            "Contact forces lambda in contact frames [N; m component N m]",
            line("contact component", labels),
        ]
        for k, name in enumerate(names):
            out.append(line(name, (num(r.forces[k]) for r in self.rows)))
        out.append(line("||lambda||^2 [N^2]", (num(r.objective_quadratic) for r in self.rows)))
        out.append(line("sum l_n [N]", (num(r.objective_normal) for r in self.rows)))
        out.append(line("time [ms]", (num(1e3 * r.time, 3) for r in self.rows)))
        out.append(line("iterations", (str(r.solution.iterations) for r in self.rows)))
        out.append(line("status", (r.status for r in self.rows)))
        if self.reference is not None:
            out.append("")
            out.append(f"Percent difference from {self.reference} [% of its largest contact force]")
            out.append(line("contact component", labels))
            for k, name in enumerate(names):
                out.append(
                    line(
                        name,
                        (
                            "—" if r.percent_diff is None else num(r.percent_diff[k], 2)
                            for r in self.rows
                        ),
                    )
                )
            out.append(
                line("max |difference| [%]", (num(r.max_percent_diff, 2) for r in self.rows))
            )
        return "\n".join(out)

    def __str__(self) -> str:
        return self.format_text()


def largest_contact_force(problem: ForceProblem, lam: np.ndarray) -> float:
    """max_i ||(l_n, l_t, l_o)_i|| [N] of a stacked lambda (the torsion l_m is left out)."""
    return max(float(np.linalg.norm(f[:3])) for f in problem.split(np.asarray(lam, float)))


def _plan(methods: Sequence[str] | None, segments: Sequence[int]) -> list[tuple[str, str, dict]]:
    have = available_methods()
    if methods is None:
        chosen = [m for m in _ORDER if m in have] + [m for m in have if m not in _ORDER]
    else:
        if isinstance(methods, str):
            methods = [methods]
        chosen = list(methods)
        for m in chosen:
            if m not in have:
                raise UnknownMethodError(
                    f"unknown method {m!r}; available methods: {', '.join(have)}"
                )
    try:
        segs = [int(s) for s in segments]
    except (TypeError, ValueError) as e:
        raise InputError(f"segments must be a sequence of integers, got {segments!r}") from e
    if "linear" in chosen and not segs:
        raise InputError("segments must list at least one n_s when 'linear' is compared")
    plan = []
    for m in chosen:
        if m == "linear":
            plan += [(f"linear-{s}", m, {"segments": s}) for s in segs]
        else:
            plan.append((m, m, {}))
    return plan


def compare(
    problem: ForceProblem | Grasp,
    wrench: ArrayLike,
    methods: Sequence[str] | None = None,
    segments: Sequence[int] = (4, 10, 20),
    reference: str = "socp",
    repeat: int = 1,
) -> ComparisonTable:
    """Solve one load with every method; see the module docstring.

    ``methods``: names (default: every registered method, ``socp`` first); ``segments``:
    the n_s values for ``linear``; ``reference``: the row label percent differences are
    taken from (default ``socp``; if absent or not found, no percentages); ``repeat``:
    solves per method, the reported time is their median (set-up excluded: solvers are built
    before timing).
    """
    check_int("repeat", repeat, 1)
    if isinstance(problem, Grasp):
        problem = ForceProblem(problem)
    if not isinstance(problem, ForceProblem):
        raise InputError(
            f"expected a graspforce.ForceProblem or Grasp, got {type(problem).__name__}"
        )
    g = problem.check_wrench(wrench)
    table = ComparisonTable(problem, g, None)
    for label, method, opts in _plan(methods, segments):
        try:
            solver = get_solver(problem, method, **opts)
        except InputError:
            if methods is not None:
                raise
            continue  # a default method that does not apply to this problem
        times = []
        sol = None
        for _ in range(repeat):
            t0 = time.perf_counter()
            sol = solver.solve(g)
            times.append(time.perf_counter() - t0)
        table.rows.append(ComparisonRow(label, method, opts, sol, float(np.median(times))))
    ref = next((r for r in table.rows if r.label == reference), None)
    if ref is not None and ref.solution.found:
        table.reference = reference
        scale = largest_contact_force(problem, ref.forces)
        scale = scale if scale > 0 else 1.0
        for r in table.rows:
            if r.solution.found:
                r.percent_diff = 100.0 * (r.forces - ref.forces) / scale
    return table

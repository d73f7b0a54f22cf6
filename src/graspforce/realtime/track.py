"""Forces along a load trajectory (e.g. a carried object sampled at 1 kHz).

Without smoothing every step is the exact ``socp`` optimum for its load.  With smoothness
s > 0 step t minimises instead

    ||W lambda||^2 + s ||W (lambda - lambda_{t-1})||^2
        = (1 + s) ||W lambda - s W lambda_{t-1} / (1 + s)||^2 + const,

i.e. the projection of the shifted target x0 = s W lambda_{t-1}/(1 + s) onto the same feasible
set (equilibrium, cones, f_min, torque limits): the kernel only changes z = x0 - A^T w / 2.  It
trades optimality for force continuity (s -> inf freezes the forces as long as they stay
feasible).  After an infeasible step the next step starts unsmoothed.
"""

from __future__ import annotations

import time
from functools import partial

import numpy as np
from numpy.typing import ArrayLike

from ..core.checks import check_matrix
from ..core.problem import ForceProblem
from ..core.status import KERNEL_STATUS, KernelCode, Status
from ..errors import InputError
from .result import BatchResult, actuator_rows, primal_solution
from .solver import RealtimeSolver

__all__ = ["track"]

_OPTIMAL = KernelCode.OPTIMAL.value  # a plain int for the per-step test


def _smoothness(value: float) -> float:
    """The smoothness weight as a finite float >= 0 (InputError otherwise)."""
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise InputError(f"smoothness must be a finite number >= 0, got {value!r}")
    s = float(value)
    if not np.isfinite(s) or s < 0:
        raise InputError(f"smoothness must be a finite number >= 0, got {value!r}")
    return s


def track(
    problem: ForceProblem,
    wrench_trajectory: ArrayLike,
    smoothness: float = 0.0,
    solver: RealtimeSolver | None = None,
) -> BatchResult:
    """Solve a sequence of loads (T, 6) in order, each warm-started from the previous one.

    ``smoothness`` s >= 0 penalises s ||W (lambda_t - lambda_{t-1})||^2 (module docstring);
    ``solver`` reuses a set-up :class:`RealtimeSolver` for ``problem``.  A step whose fast path
    fails falls back to the unsmoothed exact ``socp`` optimum (flagged in ``fallback``), and so
    does every step while the kernel compiles in the background (first use after an install,
    see :mod:`graspforce.compiling`).

    Returns a :class:`~graspforce.realtime.result.BatchResult` of T members with ``latency``
    (T,) [s], each step's wall-clock time, and ``smoothness``; ``objective`` is
    ||lambda||^2 [N^2].  ``result.solution(t)`` builds step t's Solution, certified from
    the primal answer when s = 0 (a smoothed step is not the plain optimum: no certificate).
    """
    if solver is None:
        solver = RealtimeSolver(problem)
    elif solver.problem is not problem:
        raise InputError("solver was set up for a different problem")
    s = _smoothness(smoothness)
    gs = check_matrix("wrench_trajectory (T x 6 loads [N, N m])", wrench_trajectory, (None, 6))
    T, m = gs.shape[0], problem.n_vars
    forces = np.full((T, m), np.nan)
    codes = np.zeros(T, dtype=np.int64)
    latency = np.zeros(T)
    fallback = np.zeros(T, dtype=bool)
    iterations = np.zeros(T, dtype=np.int64)
    info = solver._info  # the kernel's per-solve info: [0] the Newton iterations
    x0 = solver._x0
    weights = solver._weights
    c = s / (1.0 + s)
    x0[:] = 0.0
    try:
        for t in range(T):
            before = solver.stats["fallback"]
            t0 = time.perf_counter()
            code = solver.solve_into(gs[t], forces[t])
            latency[t] = time.perf_counter() - t0
            codes[t] = code
            iterations[t] = info[0]
            fallback[t] = solver.stats["fallback"] > before
            if s > 0.0:
                if code == _OPTIMAL:
                    np.multiply(forces[t], weights, out=x0)
                    x0 *= c
                else:
                    x0[:] = 0.0
    finally:
        x0[:] = 0.0  # the solver goes back to the plain objective
    status = np.array([KERNEL_STATUS[int(k)] for k in codes], dtype=str)
    ok = status == Status.OPTIMAL
    forces[~ok] = np.nan
    J = problem.jacobian
    torques = None if J is None else forces @ J
    objective = np.where(
        ok, np.einsum("ij,ij->i", np.nan_to_num(forces), np.nan_to_num(forces)), np.nan
    )
    member = partial(_step_solution, problem, gs, forces, status, objective, latency,
                     iterations, fallback, s)  # fmt: skip
    return BatchResult(
        status, objective, forces, np.full(T, m), torques,
        actuator_rows(problem.actuation, torques), latency, iterations, fallback, gs,
        latency=latency, smoothness=s, _make_solution=member,
    )  # fmt: skip


def _step_solution(problem, gs, forces, status, objective, latency, iterations, fallback, s, t):
    """Step t of a :func:`track` result as a Solution."""
    return primal_solution(
        problem, gs[t].copy(), forces[t].copy(), str(status[t]), objective=float(objective[t]),
        solve_time=float(latency[t]), iterations=int(iterations[t]),
        info={"fallback": bool(fallback[t]), "smoothness": s}, certify=s == 0.0,
    )  # fmt: skip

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
from dataclasses import dataclass

import numpy as np

from ..core.checks import check_matrix
from ..core.problem import ForceProblem
from ..core.status import KERNEL_STATUS, KernelCode, Status
from ..errors import InputError
from .solver import RealtimeSolver

__all__ = ["TrackResult", "track"]

_OPTIMAL = KernelCode.OPTIMAL.value  # a plain int for the per-step test


@dataclass
class TrackResult:
    """Forces along a trajectory of T loads.

    forces : (T, m) stacked contact forces in contact frames [N, N m] (NaN rows where the
        step has no answer).  joint_torques : (T, k) tau = J^T lambda [N m], or None without a
        Jacobian.  status : (T,) status strings.  latency : (T,) wall-clock seconds per step.
    fallback : (T,) True where the step fell back to ``socp``.  objective : (T,) ||lambda||^2.
    """

    forces: np.ndarray
    joint_torques: np.ndarray | None
    status: np.ndarray
    latency: np.ndarray
    fallback: np.ndarray
    objective: np.ndarray
    smoothness: float

    @property
    def found(self) -> np.ndarray:
        """(T,) True where the step is optimal."""
        return self.status == Status.OPTIMAL


def _smoothness(value: object) -> float:
    """The smoothness weight as a finite float >= 0 (InputError otherwise)."""
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise InputError(f"smoothness must be a finite number >= 0, got {value!r}")
    s = float(value)
    if not np.isfinite(s) or s < 0:
        raise InputError(f"smoothness must be a finite number >= 0, got {value!r}")
    return s


def track(
    problem: ForceProblem,
    wrench_trajectory: object,
    smoothness: float = 0.0,
    solver: RealtimeSolver | None = None,
) -> TrackResult:
    """Solve a sequence of loads (T, 6) in order, each warm-started from the previous one.

    ``smoothness`` s >= 0 penalises s ||W (lambda_t - lambda_{t-1})||^2 (module docstring);
    ``solver`` reuses a set-up :class:`RealtimeSolver` for ``problem``.  A step whose fast path
    fails falls back to the unsmoothed exact ``socp`` optimum (flagged in ``fallback``), and so
    does every step while the kernel compiles in the background (first use after an install,
    see :mod:`graspforce.compiling`).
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
    return TrackResult(forces, torques, status, latency, fallback, objective, s)

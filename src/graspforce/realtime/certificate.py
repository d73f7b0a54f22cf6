"""The real-time answer's certificate, built lazily from the kernel's dual multipliers.

The kernel maximises the dual of  min ||x||^2  s.t.  E x = beta,  a_j^T x <= c_j  (x = W lambda,
E = V_r^T from G W^-1 = U S V^T, beta = -S_r^-1 U_r^T g; a_j = +/- W^-1 J_j / n_j and
c_j = +/- tau_j / n_j for each finite limit, n_j = |W^-1 J_j|) with multipliers w = (w_E, nu).
Its Lagrangian term w_E^T (E x - beta) = w_E^T S_r^-1 U_r^T (G lambda + g), so the equilibrium
multiplier of graspforce's convention (:class:`graspforce.solution.Certificate`) is
y = U_r S_r^-1 w_E, and each torque row's nu_row (a_j^T x - c_j) = (nu_row / n_j) (tau_j - tau_U,j)
(or (tau_L,j - tau_j) for a lower row): nu_U,j or nu_L,j = nu_row / n_j.  Building the
Certificate costs far more than a real-time solve, so :class:`LazySolution` builds it on first
access of ``.certificate`` only.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..solution import Certificate, Solution

__all__ = ["LazySolution", "certificate_from_kernel", "optimal_solution"]


class LazySolution(Solution):
    """A :class:`Solution` whose ``certificate`` is computed on first access."""

    @property  # type: ignore[override]
    def certificate(self) -> Certificate | None:
        d = self.__dict__
        make: Callable[[], Certificate] | None = d.get("_make_certificate")
        if d.get("_certificate") is None and make is not None:
            d["_certificate"] = make()
            d["_make_certificate"] = None
        return d.get("_certificate")

    @certificate.setter
    def certificate(self, value: Certificate | None) -> None:
        self.__dict__["_certificate"] = value


def optimal_solution(
    problem, wrench, lam, objective: float, solve_time: float, iterations: int, make
) -> LazySolution:
    """The real-time "optimal" answer, built without the dataclass __init__ (part of the timed
    call): the same fields as ``LazySolution(problem, wrench, lam, "optimal", "realtime", ...)``
    (the status is known valid), with ``make()`` building the certificate on first access."""
    sol = object.__new__(LazySolution)
    sol.__dict__.update(
        problem=problem,
        wrench=wrench,
        lam=lam,
        status="optimal",
        method="realtime",
        objective=objective,
        solve_time=solve_time,
        iterations=iterations,
        info={"fallback": False},
        _certificate=None,
        _make_certificate=make,
    )
    return sol


def certificate_from_kernel(problem, wrench, lam, w, S, torque_rows) -> Certificate:
    """Certificate of the kernel's answer lam from its multipliers w = (w_E, nu) (module doc).

    S (r, 6) = (U_r / s_r)^T; torque_rows: per kernel torque row (joint, +1 upper / -1 lower,
    n_j).
    """
    r = S.shape[0]
    y = S.T @ w[:r]
    k = problem.n_joints
    nu_l, nu_u = np.zeros(k), np.zeros(k)
    for (j, side, nrm), nu in zip(torque_rows, w[r:]):
        (nu_u if side > 0 else nu_l)[j] += nu / nrm
    return Certificate.from_multipliers(problem, wrench, lam, y, nu_l, nu_u)

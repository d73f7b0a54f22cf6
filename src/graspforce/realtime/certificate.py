"""The real-time answer's certificate, built lazily from the kernel's dual multipliers.

The kernel maximises the dual of  min ||x||^2  s.t.  E x = beta,  a_j^T x <= c_j  (x = W lambda,
E = V_r^T from G W^-1 = U S V^T, beta = -S_r^-1 U_r^T g) with multipliers w = (w_E, nu).  Its
torque rows are the conic form's stored rows A_j lambda <= b_j (:mod:`graspforce.core.conic_form`)
rescaled to unit length in x: a_j = W^-1 A_j^T / n_j, c_j = b_j / n_j.  So

    w_E^T (E x - beta) = w_E^T S_r^-1 U_r^T (G lambda + g)   ->  y = U_r S_r^-1 w_E = S^T w_E
    nu_j (a_j^T x - c_j) = (nu_j / n_j) (A_j lambda - b_j)   ->  the stored row's dual nu_j / n_j

and :meth:`graspforce.core.conic_form.ConicForm.multipliers` turns the stored rows' duals into the
certificate's nu_U, nu_L (dividing by each row's scale), exactly as for ``socp``.

Minimum normal forces are not rows of the kernel: it projects onto C_i = K_i n {l_n >= f_min,i}.
Their multipliers follow from complementarity: with u_i = (grad f + G^T y + J nu)_i the
stationarity part of contact i, z_i = u_i - nu_f,i e_n must lie in K_i* and be orthogonal to
lambda_i, so nu_f,i = u_i^T lambda_i / l_n,i on the contacts at their minimum (the certificate's
``released`` set; 0 elsewhere).  The certificate then judges everything as for every method.

Infeasible loads.  An exact kernel ray v = (v_E, nu) (b^T v > 0, P_K(-A^T v / 2) = 0) maps by the
same formulas to a Farkas ray (y, nu_U, nu_L) of graspforce's convention
(:meth:`graspforce.core.solution.Certificate.from_ray`): b^T v = y^T g - nu_U^T tau_U + nu_L^T tau_L
and G^T y + J (nu_U - nu_L) = W A^T v in K*.  A load outside range(G) has the ray y = U_perp
U_perp^T g (G^T y = 0, y^T g > 0), and a torque row 0 <= b < 0 (a joint no contact moves, whose
limits exclude tau = 0) the ray nu = e_row alone.

Building a Certificate costs far more than a real-time solve, so :class:`LazySolution` builds it
on first access of ``.certificate`` only.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
from numba import njit

from ..core.solution import TOLERANCES, Certificate, Solution, tolerance_scale
from ..core.status import Status

if TYPE_CHECKING:
    from ..core.conic_form import ConicForm

__all__ = ["KernelDuals", "LazySolution", "optimal_solution", "pick_ray"]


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


def lazy_solution(
    problem,
    wrench,
    lam,
    status: str,
    objective: float,
    solve_time: float,
    iterations: int,
    info: dict,
    make,
) -> LazySolution:
    """A real-time answer built without the dataclass __init__ (part of the timed call): the
    same fields as ``LazySolution(problem, wrench, lam, status, "realtime", ...)`` for a status
    known valid, with ``make()`` (or None) building the certificate on first access."""
    sol = object.__new__(LazySolution)
    sol.__dict__ = {  # a fresh dict assigned: 0.5 us, where update(**fields) took 0.86
        "problem": problem,
        "wrench": wrench,
        "lam": lam,
        "status": status,
        "method": "realtime",
        "objective": objective,
        "solve_time": solve_time,
        "iterations": iterations,
        "info": info,
        "_certificate": None,
        "_make_certificate": make,
    }
    return sol


def optimal_solution(
    problem, wrench, lam, objective: float, solve_time: float, iterations: int, make
) -> LazySolution:
    """The real-time "optimal" answer (:func:`lazy_solution`)."""
    info = {"fallback": False}
    return lazy_solution(
        problem, wrench, lam, Status.OPTIMAL, objective, solve_time, iterations, info, make
    )


class KernelDuals:
    """The map from kernel multipliers (rank + q,) to the certificate's (module docstring).

    ``form`` the problem's conic form, ``S`` (r, 6) = (U_r / s_r)^T, ``position`` (q,) each
    kernel torque row's index in the form's stacked limit rows, ``norm`` (q,) its n_j,
    ``up`` (6 - r, 6) the left null space of G (for rays of loads outside range(G)),
    ``never`` stacked indices of rows 0 <= b < 0.
    """

    def __init__(
        self, form: ConicForm, S, position, norm, up, never, sign=None, never_sign=None
    ) -> None:
        self.form, self.problem = form, form.problem
        self.S, self.r = S, S.shape[0]
        self.position, self.norm = position, norm
        self.up, self.never = up, never
        # -1 on the lower side of an equality pair (kernel row -a^T x <= -c): its multiplier
        # enters the form's one equality dual with a minus sign
        self.sign = np.ones(position.size) if sign is None else sign
        self.never_sign = np.ones(never.size) if never_sign is None else never_sign

    def multipliers(self, w: np.ndarray) -> dict[str, np.ndarray]:
        """y (6,), nu_upper/nu_lower (k,) (and zero nu_min/nu_max) of kernel multipliers w."""
        duals = np.zeros(6 + self.form.n_limit_rows)
        duals[:6] = self.S.T @ w[: self.r]
        # the two sides of an equality row share one position: accumulate (+upper, -lower)
        np.add.at(duals, 6 + self.position, self.sign * w[self.r :] / self.norm)
        return self.form.multipliers(duals, 1.0)

    def certificate(self, g: np.ndarray, lam: np.ndarray, w: np.ndarray) -> Certificate:
        """Certificate of the kernel's optimal answer lam (m,) for the load g, duals w."""
        p = self.problem
        mult = self.multipliers(w)
        nu_min = self._min_normal_multipliers(g, lam, mult)
        return Certificate.from_multipliers(
            p, g, lam, mult["y"], mult["nu_lower"], mult["nu_upper"], nu_min=nu_min
        )

    def _min_normal_multipliers(self, g, lam, mult) -> np.ndarray:
        """nu_f,i = u_i^T lambda_i / l_n,i on contacts at their f_min (module docstring)."""
        p = self.problem
        nu = np.zeros(p.n_contacts)
        lim = self.form.block("min_normal")
        if lim is None:
            return nu
        s = tolerance_scale(p, g, lam)
        ln = lam[p.normal_index]
        at_min = lim.index[ln[lim.index] <= p.min_normal[lim.index] + TOLERANCES["set"] * s]
        if at_min.size == 0:
            return nu
        u = 2.0 * p.weights**2 * lam + p.G.T @ mult["y"]
        if p.limit_rows.n_rows:
            u += p.limit_rows.matrix @ (mult["nu_upper"] - mult["nu_lower"])
        for i in at_min:
            o, e = p.offsets[i], p.offsets[i + 1]
            nu[i] = float(u[o:e] @ lam[o:e]) / ln[i]
        return nu

    def ray(self, g: np.ndarray, v: np.ndarray) -> Certificate:
        """The Farkas certificate of an infeasible load g from the kernel's exact ray v."""
        return self._from_ray(g, self.multipliers(v))

    def outside_range_ray(self, g: np.ndarray) -> Certificate:
        """The ray y = U_perp U_perp^T g of a load outside range(G)."""
        duals = np.zeros(6 + self.form.n_limit_rows)
        duals[:6] = self.up.T @ (self.up @ g)
        return self._from_ray(g, self.form.multipliers(duals, 1.0))

    def impossible_row_ray(self, g: np.ndarray) -> Certificate:
        """The ray nu = e_row of a torque row 0 <= b < 0 (no force satisfies it)."""
        duals = np.zeros(6 + self.form.n_limit_rows)
        duals[6 + self.never[0]] = self.never_sign[0]
        return self._from_ray(g, self.form.multipliers(duals, 1.0))

    def _from_ray(self, g: np.ndarray, mult: dict[str, np.ndarray]) -> Certificate:
        return Certificate.from_ray(self.problem, g, mult["y"], mult["nu_lower"], mult["nu_upper"])


@njit(cache=True, _nrt=False)
def pick_ray(g, S, bconst, certs, n_certs, out):
    """Copy into ``out`` the first stored exact kernel certificate v (rows of ``certs``, the
    first ``n_certs``) with b^T v > 0 for the load g (b = (S g, bconst)); False if none.

    The kernel stores a certificate only once P_K(-A^T v / 2) = 0 exactly, which does not
    depend on g, so b^T v > 0 (the kernel's own test, 1e-10 |b| |v| beyond round-off) decides
    which stored certificate proves the load infeasible.
    """
    r, nrow = S.shape[0], out.size
    for e in range(n_certs):
        btv = 0.0
        bn = 0.0
        vn = 0.0
        ok = True
        for i in range(nrow):
            if i < r:
                bi = 0.0
                for j in range(6):
                    bi += S[i, j] * g[j]
            else:
                bi = bconst[i]
                if certs[e, i] < 0.0:
                    ok = False
            btv += bi * certs[e, i]
            bn += bi * bi
            vn += certs[e, i] * certs[e, i]
        if ok and btv > 1e-10 * math.sqrt(bn * vn):
            for i in range(nrow):
                out[i] = certs[e, i]
            return True
    return False

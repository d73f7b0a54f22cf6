"""The infeasibility certificate of a method that has none of its own (``nonlinear``).

An NLP's phase 1 can find that no point meets the constraints, but what it returns is no
proof.  A Farkas ray is: (y, nu >= 0) with

    z = G^T y + J (nu_U - nu_L) - E^T nu_f + E^T nu_x  in K*   and
    b = y^T g - nu_U^T tau_U + nu_L^T tau_L + nu_f^T f_min - nu_x^T f_max > 0

(for every feasible lambda, 0 <= z^T lambda <= -b: a contradiction; checked by
:meth:`graspforce.Certificate.from_ray`).  The ray is Clarabel's, from the conic form's
feasibility problem: the rows of :class:`graspforce.core.conic_form.ConicForm` (exact cones) with
a zero objective, right-hand side divided by the load scale as in every conic solve; the duals
of its equilibrium and limit rows are these multipliers; when Clarabel cannot decide that
one, the same rows with socp's objective ||W lambda||^2.  Each is set up on first use only, so
the cost is paid on the infeasible path.  (Both are needed: on the paper's tripod SF sweep,
row 177, infeasible by cvxpy and ``lmi``, Clarabel stops at NumericalError on the socp
program and proves the feasibility problem infeasible; on row 1279 it is the other way round.)

Near the edge of feasibility (a load just past a grasp's capacity) Clarabel's own
infeasibility detection stalls on both programs: its homogeneous embedding needs the ray to
be well away from zero.  So the ray is first sought directly, as the solution of the Farkas
alternative itself, a small conic LP in x = (y, w) (w the duals of the stored limit rows,
so nu = w / row_scale as in :meth:`ConicForm.multipliers`):

    maximise   b(x) = (y^T g - w^T b_lim) / sigma
    subject to D_i^-1 (G^T y + A_lim^T w)_i in SOC  (z in K*, exactly, per contact)
               w >= 0,   |y_k| <= 1 / ||G_k,:||_inf,   w <= 1     (a normalisation)

(on an actuation's equality rows w is free: -1 <= w <= 1 there)

It is always feasible (x = 0) and bounded, and an interior-point method solves it to
accuracy ~1e-10 in b whatever the load: b* > 0 exactly when the load is infeasible, so a
load past the boundary by a relative 1e-6 has b* ~ 1e-6 (measured) and a ray whose cone
violation (~1e-13) is far below the certificate's 1e-6 b / s.  When that violation is not
small enough, the LP is solved once more with the cones tightened by a margin 1e-3 b*
(D_i^-1 z_i - delta e_0 in SOC), which puts z strictly inside K* at a cost of ~1e-3 of
the bound.  Every ray is judged by :meth:`graspforce.Certificate.from_ray` alone.
"""

from __future__ import annotations

from typing import Any

import clarabel
import numpy as np
from scipy import sparse

from ..core.conic_form import (
    ConicForm,
    friction_cones,
    load_scale,
    map_status,
    settings,
    solve_clarabel,
)
from ..core.problem import ForceProblem
from ..core.solution import Certificate

__all__ = ["FarkasRay", "RayLP"]

#: what the feasibility problem's status says about the load
_VERDICT = {"optimal": "feasible", "infeasible": "infeasible"}

#: the ray LP's cone margin, relative to its first bound b* (module docstring)
_MARGIN = 1e-3


class RayLP:
    """The Farkas alternative of a problem's conic form as a normalised conic LP (module
    docstring): ``RayLP(form)(g, sigma, margin) -> (status, duals (6 + n_limit_rows,),
    bound b* [scaled])``; ``duals`` go through :meth:`ConicForm.multipliers` like any
    solver's duals of the equilibrium and limit rows."""

    def __init__(self, form: ConicForm) -> None:
        p = form.problem
        self.form = form
        n_lim = form.n_limit_rows
        self.n = n = 6 + n_lim
        # x = S xhat: y_k scaled by 1 / ||G_k,:||_inf, so every x entry has unit range
        row = np.abs(p.G).max(axis=1)
        self._S = np.concatenate([1.0 / np.where(row > 0, row, 1.0), np.ones(n_lim)])
        M = sparse.hstack([sparse.csr_matrix(p.G.T), form.limit_A.T]) @ sparse.diags(self._S)
        cone = sparse.diags(-1.0 / p.cone_scaling) @ M  # s = D^-1 z (- margin e_0) in SOC
        eye = sparse.identity(n, format="csr")
        box_y = sparse.identity(n, format="csr")[:6]
        rows = [cone, -eye[6:], eye, -box_y]
        self._A = sparse.vstack(rows, format="csc")
        self._m = p.n_vars
        # w >= 0 on the inequality rows; an actuation's equality rows (the first e limit
        # rows, zero cone) have a free dual: -1 <= w <= 1 there
        self._e = e = form.n_equality_rows
        w_floor = np.concatenate([np.ones(e), np.zeros(n_lim - e)])
        self._b0 = np.concatenate([np.zeros(self._m), w_floor, np.ones(n), np.ones(6)])
        self._normal = p.normal_index
        self._cones = [*friction_cones(p.sizes), clarabel.NonnegativeConeT(n_lim + n + 6)]
        self._solver: Any = None

    def __call__(self, g: np.ndarray, sigma: float, margin: float) -> tuple[str, np.ndarray, float]:
        c = self._S * self.form.rhs(g, sigma, 0)  # minimise -b(x) = rhs . x
        b = self._b0.copy()
        b[self._normal] = -margin
        P = sparse.csc_matrix((self.n, self.n))
        solver = clarabel.DefaultSolver(P, c, self._A, b, self._cones, settings())
        result = solve_clarabel(solver)
        x = self._S * np.array(result.x)
        # w >= 0 holds for Clarabel's slack, not always to the last bit for x itself: a
        # negative w of 1e-12 would void the ray, a clipped one moves z by as little
        x[6 + self._e :] = np.maximum(x[6 + self._e :], 0.0)
        return map_status(result.status), x, -float(c @ np.array(result.x))


class FarkasRay:
    """``FarkasRay(problem)(g) -> (verdict, certificate)``: "infeasible" with a Farkas
    certificate that holds, or "feasible" / "undecided" and None, for the load g (6,)
    [N, N m] in range(G)."""

    #: the feasibility programs tried after the ray LP, in turn (module docstring)
    objectives = ("zero", "quadratic")

    def __init__(self, problem: ForceProblem) -> None:
        self.problem = problem
        self._form: ConicForm | None = None
        self._solvers: dict[str, Any] = {}
        self._ray_lp: RayLP | None = None

    @property
    def form(self) -> ConicForm:
        if self._form is None:
            self._form = ConicForm(self.problem)
        return self._form

    def _solver(self, kind: str) -> Any:
        if kind not in self._solvers:
            rows, m = self.form.rows(), self.problem.n_vars
            if kind == "zero":
                P, q = sparse.csc_matrix((m, m)), np.zeros(m)
            else:
                P, q = self.form.objective(kind)
            self._solvers[kind] = clarabel.DefaultSolver(
                P, q, rows.A.tocsc(), rows.b, rows.cones, settings()
            )
        return self._solvers[kind]

    def ray(self, g: np.ndarray, sigma: float) -> Certificate | None:
        """The ray LP's certificate (module docstring), or None when its bound is not > 0."""
        if self._ray_lp is None:
            self._ray_lp = RayLP(self.form)
        cert, margin = None, 0.0
        for _ in range(2):  # plain, then with the cones tightened (module docstring)
            status, x, bound = self._ray_lp(g, sigma, margin)
            if status != "optimal" or not bound > 0:
                return cert
            cert = Certificate.from_ray(self.problem, g, **self.form.multipliers(x, 1.0))
            if cert.holds:
                return cert
            margin = _MARGIN * bound
        return cert

    def __call__(self, g: np.ndarray) -> tuple[str, Certificate | None]:
        sigma = load_scale(self.problem, g)
        sigma = sigma if sigma > 0 else 1.0
        cert = self.ray(g, sigma)
        if cert is not None and cert.holds:
            return "infeasible", cert
        verdict = "undecided"
        form = self.form
        for kind in self.objectives:
            solver = self._solver(kind)
            solver.update(b=form.rhs(g, sigma, self.problem.n_vars))
            result = solve_clarabel(solver)
            verdict = _VERDICT.get(map_status(result.status), "undecided")
            if verdict == "infeasible":
                duals = np.array(result.z[: 6 + form.n_limit_rows])
                cert = Certificate.from_ray(self.problem, g, **form.multipliers(duals, 1.0))
                if cert.holds:
                    return verdict, cert
                verdict = "undecided"
            elif verdict == "feasible":
                return verdict, None
        return verdict, None

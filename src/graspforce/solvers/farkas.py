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
"""

from __future__ import annotations

from typing import Any

import clarabel
import numpy as np
from scipy import sparse

from ..core.conic_form import ConicForm, load_scale, map_status, settings
from ..core.problem import ForceProblem
from ..core.solution import Certificate

__all__ = ["FarkasRay"]

#: what the feasibility problem's status says about the load
_VERDICT = {"optimal": "feasible", "infeasible": "infeasible"}


class FarkasRay:
    """``FarkasRay(problem)(g) -> (verdict, certificate)``: "infeasible" with a Farkas
    certificate that holds, or "feasible" / "undecided" and None, for the load g (6,)
    [N, N m] in range(G)."""

    #: the objectives tried in turn (module docstring)
    objectives = ("zero", "quadratic")

    def __init__(self, problem: ForceProblem) -> None:
        self.problem = problem
        self._form: ConicForm | None = None
        self._solvers: dict[str, Any] = {}

    def _solver(self, kind: str) -> Any:
        if kind not in self._solvers:
            if self._form is None:
                self._form = ConicForm(self.problem)
            rows, m = self._form.rows(), self.problem.n_vars
            if kind == "zero":
                P, q = sparse.csc_matrix((m, m)), np.zeros(m)
            else:
                P, q = self._form.objective(kind)
            self._solvers[kind] = clarabel.DefaultSolver(
                P, q, rows.A.tocsc(), rows.b, rows.cones, settings()
            )
        return self._solvers[kind]

    def __call__(self, g: np.ndarray) -> tuple[str, Certificate | None]:
        sigma = load_scale(self.problem, g)
        sigma = sigma if sigma > 0 else 1.0
        verdict = "undecided"
        for kind in self.objectives:
            solver = self._solver(kind)
            form = self._form
            solver.update(b=form.rhs(g, sigma, self.problem.n_vars))
            result = solver.solve()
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

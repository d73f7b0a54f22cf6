"""The infeasibility certificate of a method that has none of its own (``nonlinear``).

An NLP's phase 1 can find that no point meets the constraints, but what it returns is no
proof.  A Farkas ray is: (y, nu >= 0) with

    z = G^T y + J (nu_U - nu_L) - E^T nu_f + E^T nu_x  in K*   and
    b = y^T g - nu_U^T tau_U + nu_L^T tau_L + nu_f^T f_min - nu_x^T f_max > 0

(for every feasible lambda, 0 <= z^T lambda <= -b: a contradiction; checked by
:meth:`graspforce.Certificate.from_ray`).  The ray is Clarabel's, from the conic form's
feasibility problem: the rows of :class:`graspforce.conic_form.ConicForm` (exact cones) with
a zero objective, right-hand side divided by the load scale as in every conic solve; the duals
of its equilibrium and limit rows are these multipliers.  Set up on first use only, so the
cost is paid on the infeasible path.  (A zero objective, not socp's: on the paper's tripod SF
sweep row 177, infeasible by cvxpy and ``lmi``, Clarabel stops at NumericalError on the socp
and socp_sum programs and proves the feasibility problem infeasible.)
"""

from __future__ import annotations

from typing import Any

import clarabel
import numpy as np
from scipy import sparse

from ..conic_form import ConicForm, load_scale, map_status, settings
from ..problem import ForceProblem
from ..solution import Certificate

__all__ = ["FarkasRay"]

#: what the feasibility problem's status says about the load
_VERDICT = {"optimal": "feasible", "infeasible": "infeasible"}


class FarkasRay:
    """``FarkasRay(problem)(g) -> (verdict, certificate)``: "infeasible" with its Farkas
    certificate (which may still fail to hold), or "feasible" / "undecided" and None, for the
    load g (6,) [N, N m] in range(G)."""

    def __init__(self, problem: ForceProblem) -> None:
        self.problem = problem
        self._form: ConicForm | None = None
        self._solver: Any = None

    def _setup(self) -> None:
        self._form = form = ConicForm(self.problem)
        rows = form.rows()
        m = self.problem.n_vars
        P = sparse.csc_matrix((m, m))
        self._solver = clarabel.DefaultSolver(
            P, np.zeros(m), rows.A.tocsc(), rows.b, rows.cones, settings()
        )

    def __call__(self, g: np.ndarray) -> tuple[str, Certificate | None]:
        if self._solver is None:
            self._setup()
        form = self._form
        sigma = load_scale(self.problem, g)
        sigma = sigma if sigma > 0 else 1.0
        self._solver.update(b=form.rhs(g, sigma, self.problem.n_vars))
        result = self._solver.solve()
        verdict = _VERDICT.get(map_status(result.status), "undecided")
        if verdict != "infeasible":
            return verdict, None
        duals = np.array(result.z[: 6 + form.n_limit_rows])
        return verdict, Certificate.from_ray(self.problem, g, **form.multipliers(duals, 1.0))

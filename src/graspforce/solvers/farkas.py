"""The infeasibility certificate of a method that has none of its own (``nonlinear``).

An NLP's phase 1 can find that no point meets the constraints, but what it returns is no
proof.  A Farkas ray is: (y, nu >= 0) with

    z = G^T y + J (nu_U - nu_L) - E^T nu_f + E^T nu_x  in K*   and
    b = y^T g - nu_U^T tau_U + nu_L^T tau_L + nu_f^T f_min - nu_x^T f_max > 0

(for every feasible lambda, 0 <= z^T lambda <= -b: a contradiction; checked by
:meth:`graspforce.Certificate.from_ray`).  The ray is Clarabel's, from the conic form of the
same problem (the ``socp`` program of :mod:`.conic`, whose equilibrium and limit rows' duals
are these multipliers), set up on first use only: the cost is paid on the infeasible path.
"""

from __future__ import annotations

import numpy as np

from ..problem import ForceProblem
from ..solution import Certificate

__all__ = ["FarkasRay"]


class FarkasRay:
    """``FarkasRay(problem)(g) -> (status, certificate)``: the conic program's status for the
    load g (6,) [N, N m] and, when it is "infeasible", its Farkas certificate (else None)."""

    def __init__(self, problem: ForceProblem) -> None:
        self.problem = problem
        self._conic = None

    def __call__(self, g: np.ndarray) -> tuple[str, Certificate | None]:
        if self._conic is None:
            from .socp import SocpSolver  # the conic form of the same problem

            self._conic = SocpSolver(self.problem)
        raw = self._conic._solve(g)
        status, cert = raw[1], raw[4] if len(raw) > 4 else None
        return status, cert if status == "infeasible" else None

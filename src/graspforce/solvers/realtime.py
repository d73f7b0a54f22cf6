"""``method="realtime"``: the ``socp`` optimum by warm-started semismooth Newton on the dual.

A thin :class:`MethodSolver` around :class:`graspforce.realtime.RealtimeSolver` (see there and
:mod:`graspforce.realtime.kernel` for the algorithm), so ``gf.solve(problem, g,
method="realtime")`` works like every other method; the solver is set up once per problem
and cached, and consecutive solves warm-start from the previous load.  Options:
``max_iter`` (Newton iterations before the ``socp`` fallback) and ``fallback`` (bool).
The answer carries the certificate built from the kernel's duals (a Farkas ray when
infeasible), computed on first access as :class:`RealtimeSolver` does.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..core.problem import ForceProblem
from ..core.solution import Solution
from ..core.status import Status
from ..errors import InputError
from .base import MethodSolver, RawResult
from .registry import register

__all__ = ["RealtimeMethod"]

#: the options RealtimeSolver takes
_OPTIONS = ("max_iter", "fallback")


@register("realtime")
class RealtimeMethod(MethodSolver):
    """Registry entry for the real-time solver (compiled kernel, numba)."""

    supports_actuation = True  # the kernel takes the effective limit rows (problem.limit_rows)

    def __init__(self, problem: ForceProblem, **options: Any) -> None:
        super().__init__(problem, **options)
        unknown = sorted(set(options) - set(_OPTIONS))
        if unknown:
            raise InputError(
                f"unknown option(s) {unknown} for method 'realtime'; allowed: {', '.join(_OPTIONS)}"
            )
        from ..realtime import RealtimeSolver  # numba is imported only when this is used

        self.realtime = RealtimeSolver(problem, **options)

    def solve(self, wrench: ArrayLike) -> Solution:
        """RealtimeSolver.solve, with the range test and the exact-constraint check every
        method's answer gets (:class:`MethodSolver`).  The certificate (kernel duals, or the
        Farkas ray when infeasible) is built on first access of ``sol.certificate``, as for
        RealtimeSolver: building it costs several times the solve."""
        p = self.problem
        g = p.check_wrench(wrench)
        if p.outside_range(g):
            return super().solve(g)  # infeasible for every method, with the range ray
        sol = self.realtime.solve(g)
        if sol.found and not sol.check():
            sol.status = Status.NUMERICAL_ERROR
            sol.info["reason"] = (
                "solver reported optimal but the answer fails the exact-constraint check"
            )
            sol.__dict__["_make_certificate"] = None  # a non-optimal answer has none
            sol.certificate = None
        return sol

    def _solve(self, g: np.ndarray) -> RawResult:
        sol = self.realtime.solve(g)
        lam = sol.lam if sol.status == "optimal" else None
        return lam, sol.status, sol.iterations, dict(sol.info), sol.certificate

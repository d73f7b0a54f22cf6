"""``method="realtime"``: the ``socp`` optimum by warm-started semismooth Newton on the dual.

A thin :class:`MethodSolver` around :class:`graspforce.realtime.RealtimeSolver` (see there and
:mod:`graspforce.realtime.kernel` for the algorithm), so ``gf.solve(problem, g,
method="realtime")`` works like every other method; the solver is set up once per problem
and cached, and consecutive solves warm-start from the previous load.  Options:
``max_iter`` (Newton iterations before the ``socp`` fallback) and ``fallback`` (bool).
The answer carries the certificate built from the kernel's duals (a Farkas ray when
infeasible), as every method's does; :class:`RealtimeSolver` itself builds it only on access.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import InputError
from ..problem import ForceProblem
from .base import MethodSolver, RawResult
from .registry import register

__all__ = ["RealtimeMethod"]

#: the options RealtimeSolver takes
_OPTIONS = ("max_iter", "fallback")


@register("realtime")
class RealtimeMethod(MethodSolver):
    """Registry entry for the real-time solver (compiled kernel, numba)."""

    def __init__(self, problem: ForceProblem, **options: Any) -> None:
        super().__init__(problem, **options)
        unknown = sorted(set(options) - set(_OPTIONS))
        if unknown:
            raise InputError(
                f"unknown option(s) {unknown} for method 'realtime'; allowed: {', '.join(_OPTIONS)}"
            )
        from ..realtime import RealtimeSolver  # numba is imported only when this is used

        self.realtime = RealtimeSolver(problem, **options)

    def _solve(self, g: np.ndarray) -> RawResult:
        sol = self.realtime.solve(g)
        lam = sol.lam if sol.status == "optimal" else None
        # the kernel-dual certificate (or Farkas ray), built here as every method's is, so an
        # "optimal" answer whose certificate fails is downgraded like any other method's
        return lam, sol.status, sol.iterations, dict(sol.info), sol.certificate

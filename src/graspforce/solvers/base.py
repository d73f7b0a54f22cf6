"""What every method shares: the set-up/solve split, timing, and checking the answer.

A method is a class built once per (problem, options) and then called per load:
``MethodSolver(problem, **options).solve(wrench) -> Solution``.  The base class rejects
loads outside range(G) before any solver runs (they are infeasible for every method, and a
solver must never "balance" them by projection), times the solve, computes the reported
objective, and downgrades an "optimal" answer that fails the exact-constraint check (or
whose :class:`~graspforce.Certificate` does not hold) to "numerical_error", so no method can
return forces that break a constraint, or are not optimal, unannounced.

An exact method (``farkas_fallback = True``: its feasible set is the conic form's, exact
cones and every limit) that ends without a verdict ("numerical_error" or "max_iterations",
or "infeasible" with a ray that does not hold) asks the conic form's Farkas alternative
(:class:`~graspforce.solvers.farkas.FarkasRay`): just past a grasp's capacity an
interior-point method stalls where a ray exists, and a ray that holds is a proof, whatever
the method's own iterations did.  The answer is then
"infeasible" with that ray; otherwise the method's own status stands.
"""

from __future__ import annotations

import time
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike

from ..core.problem import ForceProblem
from ..core.solution import Certificate, Solution
from ..core.status import Status
from ..errors import InputError
from .farkas import FarkasRay

__all__ = ["MethodSolver", "RawResult", "actuation_methods", "refuse_actuation"]

#: (lambda, status, iterations, info[, certificate[, checked]]): ``checked`` True when the
#: method already ran the exact-constraint check on this lambda and it passed (finish then
#: does not run it twice: the check is a third of a small socp solve)
RawResult = (
    tuple[np.ndarray | None, str, int, dict[str, Any]]
    | tuple[np.ndarray | None, str, int, dict[str, Any], Certificate | None]
    | tuple[np.ndarray | None, str, int, dict[str, Any], Certificate | None, bool]
)


def actuation_methods() -> list[str]:
    """The registered methods that honour an actuation model."""
    from .registry import _REGISTRY  # the registry imports this module's subclasses

    return sorted(n for n, cls in _REGISTRY.items() if getattr(cls, "supports_actuation", False))


def refuse_actuation(what: str) -> None:
    """Raise the one clear error of a method (or tool) that cannot pose an actuation."""
    raise InputError(
        f"{what!r} does not support an actuation model (gf.Actuation: J^T lambda = A u + "
        f"C eta + tau_0); methods that do: {', '.join(actuation_methods())}; or give the "
        "problem torque limits instead (actuation=None)"
    )


class MethodSolver:
    """Base class of the registered methods.

    Subclasses set ``name``, build their constant data in ``__init__`` and implement
    ``_solve(g) -> (lam or None, status, iterations, info[, certificate[, checked]])`` (the
    :data:`RawResult`) for a load g in range(G).  A method that returns a certificate has
    "optimal" answers only when it holds.
    """

    name: ClassVar[str] = ""
    #: True: objective reported is ||lambda||^2; False: sum of normal forces (LP methods).
    quadratic: ClassVar[bool] = True
    #: True when the method poses the actuation rows (``problem.limit_rows``: actuator limits
    #: and the mechanism's equality rows); a method that does not refuses such a problem.
    supports_actuation: ClassVar[bool] = False
    #: True: the method's feasible set is the conic form's (module docstring)
    farkas_fallback: ClassVar[bool] = False
    #: undecided statuses the Farkas fallback may settle
    _UNDECIDED: ClassVar[tuple[str, ...]] = ("numerical_error", "max_iterations")

    def __init__(self, problem: ForceProblem, **options: Any) -> None:
        if getattr(problem, "actuation", None) is not None and not self.supports_actuation:
            refuse_actuation(self.name)
        self.problem = problem
        self.options = options

    def _solve(self, g: np.ndarray) -> RawResult:  # pragma: no cover - abstract
        raise NotImplementedError

    def solve(self, wrench: ArrayLike) -> Solution:
        """Solve for one load wrench g (6,) [N, N m] acting on the object."""
        p = self.problem
        g = p.check_wrench(wrench)
        start = time.perf_counter()
        cert: Certificate | None = None
        checked = False
        if p.outside_range(g):
            lam, status, iterations = None, "infeasible", 0
            info: dict[str, Any] = {
                "reason": "load outside range(G): no contact forces can produce it",
                "range_residual": p.range_residual(g),
            }
            cert = Certificate.from_ray(p, g, g - p.G @ (p.pinv @ g))
        else:
            raw = self._solve(g)
            lam, status, iterations, info = raw[:4]
            cert = raw[4] if len(raw) > 4 else None
            checked = bool(raw[5]) if len(raw) > 5 else False
        elapsed = time.perf_counter() - start
        sol = self.finish(g, lam, status, iterations, info, elapsed, cert, checked=checked)
        if self.farkas_fallback and self._undecided(sol) and "farkas" not in info:
            sol = self._settle(sol, start)
        return sol

    def _undecided(self, sol: Solution) -> bool:
        """No verdict, or an "infeasible" one without a ray that holds."""
        if sol.status == "infeasible":
            return sol.certificate is None or not sol.certificate.holds
        return sol.status in self._UNDECIDED

    def _farkas_ray(self) -> FarkasRay:
        """The problem's Farkas alternative, set up on first use (only undecided loads pay)."""
        if getattr(self, "_farkas", None) is None:
            self._farkas = FarkasRay(self.problem)
        return self._farkas

    def _settle(self, sol: Solution, start: float) -> Solution:
        """An undecided answer: "infeasible" when the Farkas alternative gives a ray that holds
        (module docstring), else the answer as it was, with the verdict in its info."""
        verdict, cert = self._farkas_ray()(sol.wrench)
        info = sol.info
        info["farkas"] = verdict
        if cert is None or not cert.holds:
            sol.solve_time = time.perf_counter() - start
            return sol
        info["undecided_status"] = sol.status
        info["certificate"] = "Farkas ray of the conic form's alternative"
        said = sol.status
        if said == "infeasible":  # an answer whose own ray did not settle it
            said = f"an unsettled 'infeasible' ({info.get('solver_status', 'no ray that holds')})"
        info["reason"] = f"{self.name} stopped at {said}; a Farkas ray proves the load infeasible"
        lam = np.full(self.problem.n_vars, np.nan)
        return self.finish(sol.wrench, lam, "infeasible", sol.iterations, info,
                           time.perf_counter() - start, cert)  # fmt: skip

    def finish(
        self,
        g: np.ndarray,
        lam: np.ndarray | None,
        status: str,
        iterations: int,
        info: dict[str, Any],
        elapsed: float,
        certificate: Certificate | None = None,
        *,
        checked: bool = False,
    ) -> Solution:
        """Build the Solution; check an 'optimal' answer against the exact constraints (unless
        ``checked``: the method did, and it passed) and, when the method gave one, its
        certificate (primal, dual residuals and gap)."""
        p = self.problem
        if lam is None or status != "optimal":
            lam = np.full(p.n_vars, np.nan) if lam is None else lam
            if status == Status.OPTIMAL:
                status = Status.NUMERICAL_ERROR
        sol = Solution(
            p,
            g,
            np.asarray(lam, dtype=float),
            status,
            self.name,
            solve_time=elapsed,
            iterations=int(iterations),
            info=info,
            certificate=certificate,
            objective_kind="quadratic" if self.quadratic else "sum",
        )
        if sol.found and not (checked or sol.check()):
            sol.status = Status.NUMERICAL_ERROR
            info["reason"] = (
                "solver reported optimal but the answer fails the exact-constraint check"
            )
        elif sol.found and certificate is not None and not certificate.holds:
            sol.status = Status.NUMERICAL_ERROR
            info["reason"] = (
                "solver reported optimal but its certificate does not hold (relative primal "
                f"{certificate.primal_residual:.1e}, dual {certificate.dual_residual:.1e}, "
                f"gap {certificate.duality_gap:.1e})"
            )
        if np.all(np.isfinite(sol.lam)):
            lam_ = sol.lam
            sol.objective = (
                float(lam_ @ lam_) if self.quadratic else float(lam_[p.normal_index].sum())
            )
        return sol

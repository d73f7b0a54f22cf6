"""The Clarabel-based methods (``socp``, ``lmi``, ``socp_sum``): one conic program each.

Clarabel solves  min 1/2 x^T P x + q^T x  s.t.  A x + s = b,  s in K.  The rows of A, b, K
come from :class:`graspforce.core.conic_form.ConicForm` (equilibrium, torque and normal-force
limits, then the friction rows each method supplies); they are built once per problem.  A
load g only changes b: the whole right-hand side is divided by the load's force scale sigma
(:func:`graspforce.core.conic_form.load_scale`), so Clarabel always sees unit-size data and the
answer scales exactly with the load; lambda = sigma x.  (Clarabel's data update needs
presolve off and structural zeros kept: :func:`graspforce.core.conic_form.settings`.)

Certificate.  Clarabel's duals of the equilibrium and limit rows are the multipliers of
:mod:`graspforce.core.solution`'s Lagrangian (P = 2 W^2 makes Clarabel's objective f itself);
times sigma^(p-1) they belong to the unscaled problem.  The friction rows' duals are not
needed: the certificate takes the cone duals from stationarity and checks them against the
EXACT dual cones, so ``lmi``'s PSD blocks are judged by the same test as ``socp``'s SOCs.
An answer is "optimal" only when that certificate holds; when Clarabel stops short
(NumericalError, MaxIterations), the base class asks the conic form's Farkas alternative
(:mod:`.farkas`, :mod:`.base`), which decides the loads just past a grasp's capacity
that Clarabel's own infeasibility detection cannot.
"""

from __future__ import annotations

from typing import Any

import clarabel
import numpy as np
from scipy import sparse

from ..core.conic_form import (
    RETRY_SETTINGS,
    ConicForm,
    load_scale,
    map_status,
    settings,
    solve_clarabel,
    status_name,
)
from ..core.problem import ForceProblem
from ..core.solution import Certificate, Solution
from ..errors import InputError, SolverError
from .base import MethodSolver, RawResult

__all__ = ["ClarabelMethod", "map_status", "settings"]


class ClarabelMethod(MethodSolver):
    """A method posed as one Clarabel conic program: the conic form plus friction rows.

    Subclasses set ``objective_kind`` ("quadratic" or "sum") and may override
    :meth:`_friction` (default: the exact SOC rows); options are Clarabel settings.
    """

    objective_kind = "quadratic"
    supports_actuation = True  # the conic form poses the actuation rows
    #: an undecided answer asks the conic form's Farkas alternative (solvers/base.py)
    farkas_fallback = True

    def __init__(self, problem: ForceProblem, **options: Any) -> None:
        super().__init__(problem, **options)
        self.form = form = ConicForm(problem)
        friction = self._friction(form)
        rows = form.rows(friction)
        self._n_friction = friction[0].shape[0]
        P, q = form.objective(self.objective_kind)
        self._data = (P, q, rows.A.tocsc(), rows.b, rows.cones)
        self._settings = dict(options)  # Clarabel's (a subclass may keep others in .options)
        self._solver = self._build(options)
        self._retries: dict[int, Any] = {}  # built on first use (see _solve)

    def _build(self, options: dict[str, Any]) -> Any:
        """A Clarabel solver of this method's program with the given settings."""
        try:
            return clarabel.DefaultSolver(*self._data, settings(**options))
        except (AttributeError, TypeError, ValueError) as e:
            raise InputError(f"bad Clarabel setting for method {self.name!r}: {e}") from e
        except Exception as e:  # Clarabel raises plain exceptions from Rust
            raise SolverError(f"Clarabel could not set up method {self.name!r}: {e}") from e

    def _retry_solver(self, i: int) -> Any:
        if i not in self._retries:
            self._retries[i] = self._build({**self._settings, **RETRY_SETTINGS[i]})
        return self._retries[i]

    def _friction(self, form: ConicForm) -> tuple[sparse.spmatrix, list[Any]]:
        """Friction rows (b = 0) and their cones."""
        return form.friction_soc()

    @property
    def _degree(self) -> int:
        return 2 if self.objective_kind == "quadratic" else 1

    def _solve(self, g: np.ndarray) -> RawResult:
        sigma = load_scale(self.problem, g)
        if sigma == 0.0 and self.form.zero_is_feasible():
            return self._zero_answer(g)
        sigma = sigma if sigma > 0 else 1.0  # zero load, limits exclude lambda = 0
        b = self.form.rhs(g, sigma, self._n_friction)
        first = self._attempt(self._solver, g, sigma, b)
        if self._decided(g, first):
            return (*first, True)  # a decided optimum passed the exact-constraint check
        iterations = first[2]
        for i, retry in enumerate(RETRY_SETTINGS):  # conic_form.RETRY_SETTINGS: why
            raw = self._attempt(self._retry_solver(i), g, sigma, b)
            iterations += raw[2]
            if self._decided(g, raw):
                raw[3].update(retry=retry, first_status=first[3]["solver_status"])
                return raw[0], raw[1], iterations, raw[3], raw[4], True
        return first[0], first[1], iterations, first[3], first[4]

    def _attempt(self, solver: Any, g: np.ndarray, sigma: float, b: np.ndarray) -> RawResult:
        """One Clarabel solve of the load g (right-hand side b = rhs / sigma) and its answer:
        forces moved onto the equilibrium plane, with their certificate or ray."""
        solver.update(b=b)
        result = solve_clarabel(solver)
        status = map_status(result.status)
        info: dict[str, Any] = {"solver_status": status_name(result.status)}
        if getattr(result, "message", None):  # Clarabel panicked (conic_form.solve_clarabel)
            info["panic"] = result.message
        lam = cert = None
        n_dual = 6 + self.form.n_limit_rows
        duals = np.array(result.z[:n_dual])
        if status == "optimal":
            lam = sigma * np.array(result.x)
            lam -= self.problem.pinv @ (self.problem.G @ lam + g)
            mult = self.form.multipliers(duals, sigma ** (self._degree - 1))
            cert = Certificate.from_multipliers(
                self.problem, g, lam, objective=self.objective_kind, **mult
            )
        elif status == "infeasible":
            cert = Certificate.from_ray(self.problem, g, **self.form.multipliers(duals, 1.0))
        return lam, status, int(result.iterations), info, cert

    def _undecided(self, sol: Solution) -> bool:
        """Also Clarabel's "almost infeasible" answer: just past a capacity its ray's margin
        can be within a few digits of rounding (measured b / s = 2e-13, seed 79468 of
        tests/solvers/test_numerical_edges.py), so the Farkas ray LP is asked; its ray
        replaces Clarabel's when it holds (base._settle keeps Clarabel's otherwise)."""
        almost = str(sol.info.get("solver_status", "")).startswith("Almost")
        return (sol.status == "infeasible" and almost) or super()._undecided(sol)

    def _decided(self, g: np.ndarray, raw: RawResult) -> bool:
        """A certified optimum (certificate holds, exact-constraint check passes) or an
        infeasible answer whose ray holds: no retry can improve on it."""
        lam, status, cert = raw[0], raw[1], raw[4]
        if cert is None or not cert.holds:
            return False
        if status == "infeasible":
            return True
        return status == "optimal" and Solution(self.problem, g, lam, status, self.name).check()

    def _zero_answer(self, g: np.ndarray) -> RawResult:
        """A zero load with no minimum normal force: lambda = 0 exactly (and y = 0 proves it)."""
        lam = np.zeros(self.problem.n_vars)
        cert = Certificate.from_multipliers(
            self.problem, g, lam, np.zeros(6), objective=self.objective_kind
        )
        return lam, "optimal", 0, {"solver_status": "zero load"}, cert

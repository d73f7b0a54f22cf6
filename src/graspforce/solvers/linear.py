"""``method="linear", segments=n_s``: the paper's eq. 24, a linear program solved by HiGHS.

    minimise    sum_i l_n,i                                  (sum of normal forces) [N]
    subject to  G lambda = -g                                (eq. 1)
                F_i lambda_i >= 0  per contact               (polyhedral cone, face form, eq. 23)
                tau_L <= J^T lambda <= tau_U                 (eq. 4)
                l_n,i >= max(0, f_min,i)                     (eq. 8 and the margin)

The paper's LP objective c^T gamma is left open there; the sum of normal forces is used
(DESIGN.md), and ``Solution.objective`` reports it (``quadratic = False``).  The variables
are lambda itself (equivalent to gamma with lambda = -G^+ g + N gamma, and sparser).

Cones (:func:`graspforce.contact.polyhedral_faces`): HF, the polygon with n_s edges at
angles 2 pi l / n_s on the exact cone (eq. 21), one face through each pair of neighbouring
edges; SF (not in the paper), the convex hull of n_s edges at a Fibonacci lattice on the
unit sphere of (l_t/mu, l_o/mu, l_m/mu_t).  Both are INNER approximations: every edge lies
on the exact cone's surface, so an LP solution is inside the exact cone (the base class
checks it against the exact cones all the same).

The HiGHS model is built once per (problem, segments); a new load only changes the bounds
of the six equilibrium rows.  An LP's optimum need not be unique, and a simplex solver
warm-started from the previous basis may return a different optimal vertex than a cold
start, so the answer for a load must not depend on which loads were solved before.  Every
solve therefore starts from one fixed basis: the optimal basis of a reference load solved
once at set-up (g_ref = -G lambda_ref, lambda_ref one unit normal force per contact, scaled
to meet the torque limits; it depends on the problem only).  The solution is cleared
(``Highs.clearSolver``) and that basis set before every run: the same load gives the same
vertex whatever came before, and the simplex starts near the optimum (measured on the
paper's cylinder grasp: 33-83 instead of 100-173 iterations, 1.3-2.3x faster).  When the
reference LP has no optimal basis (torque limits or f_min exclude it), every solve is a
cold start, and so is a run that the warm start leaves undecided (neither optimal nor
infeasible: seen as HiGHS status "Unknown" on some infeasible loads).  The answer is
moved onto the equilibrium plane exactly (lambda <- lambda - G^+(G lambda + g)).
"""

from __future__ import annotations

import os
import sys
from dataclasses import dataclass
from typing import Any

import highspy
import numpy as np
from scipy import sparse

from ..checks import check_int, check_positive
from ..conic_form import ConicForm, load_scale
from ..contact import polyhedral_faces
from ..errors import SolverError
from ..problem import ForceProblem
from ..solution import Certificate
from .base import MethodSolver, RawResult
from .registry import register

__all__ = ["LinearSolver", "face_rows", "map_highs_status"]

_INF = highspy.kHighsInf


def _new_highs() -> highspy.Highs:
    """A silent Highs instance.

    HiGHS prints its banner to the C-level stdout when the first instance of a process is
    created, before any option can be set; that one construction runs with fd 1 pointed at
    /dev/null (restored at once).
    """
    try:
        sys.stdout.flush()
        saved = os.dup(1)
    except (OSError, ValueError, AttributeError):
        h = highspy.Highs()
    else:
        try:
            with open(os.devnull, "w") as null:
                os.dup2(null.fileno(), 1)
                h = highspy.Highs()
        finally:
            os.dup2(saved, 1)
            os.close(saved)
    h.setOptionValue("output_flag", False)
    return h


def face_rows(problem: ForceProblem, segments: int) -> sparse.csr_matrix:
    """Block-diagonal F = diag(F_1, ..., F_nc): lambda in the polyhedral cones iff F lambda >= 0."""
    p = problem
    blocks = []
    for i, md in enumerate(p.models):
        torsion = None if md == "hard" else float(p.torsion[i])
        blocks.append(polyhedral_faces(segments, float(p.mu[i]), torsion, model=md))
    return sparse.block_diag(blocks, format="csr")


def _face_owner(problem: ForceProblem, F: sparse.csr_matrix) -> np.ndarray:
    """(n_faces,) the contact each face row of the block-diagonal F belongs to."""
    first = F.indices[F.indptr[:-1]]  # every face row has entries in its own block only
    return np.searchsorted(problem.offsets, first, side="right") - 1


def _face_margins(values: np.ndarray, owner: np.ndarray, n_contacts: int) -> np.ndarray:
    """(n_c,) the smallest face value F_i lambda_i of each contact [N] (>= 0 inside)."""
    out = np.full(n_contacts, np.inf)
    np.minimum.at(out, owner, values)
    return out


@dataclass(frozen=True)
class _Rows:
    """Row layout of the LP: 6 equilibrium rows, the face rows, the limit rows."""

    eq: int
    faces: int
    limits: int

    @property
    def faces_at(self) -> int:
        return self.eq

    @property
    def total(self) -> int:
        return self.eq + self.faces + self.limits

    @property
    def all(self) -> np.ndarray:
        return np.arange(self.total, dtype=np.int32)


def _time_limit(time_limit: object) -> float | None:
    """None or a number of seconds > 0."""
    return None if time_limit is None else check_positive("time_limit [s]", time_limit)


def _highs_model(
    problem: ForceProblem, A: sparse.csc_matrix, rows: _Rows, time_limit: float | None
) -> highspy.Highs:
    """The LP min sum l_n s.t. rows of A within bounds (set per load), l_n >= 0, in HiGHS."""
    p, m = problem, problem.n_vars
    cost = np.zeros(m)
    cost[p.normal_index] = 1.0
    col_lower = np.full(m, -_INF)
    col_lower[p.normal_index] = (
        0.0  # implied by the faces; kept as a bound (its dual is a cone dual)
    )
    lp = highspy.HighsLp()
    lp.num_col_ = m
    lp.num_row_ = rows.total
    lp.col_cost_ = cost
    lp.col_lower_ = col_lower
    lp.col_upper_ = np.full(m, _INF)
    lp.row_lower_ = np.zeros(rows.total)
    lp.row_upper_ = np.zeros(rows.total)
    lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
    lp.a_matrix_.start_ = A.indptr.astype(np.int32)
    lp.a_matrix_.index_ = A.indices.astype(np.int32)
    lp.a_matrix_.value_ = A.data.astype(float)
    h = _new_highs()
    h.setOptionValue("primal_feasibility_tolerance", 1e-9)
    h.setOptionValue("dual_feasibility_tolerance", 1e-9)
    if time_limit is not None:
        h.setOptionValue("time_limit", time_limit)
    if h.passModel(lp) == highspy.HighsStatus.kError:
        raise SolverError("HiGHS rejected the linear model")
    return h


def map_highs_status(status: Any) -> str:
    """HiGHS model status -> one of graspforce's statuses (before verification)."""
    S = highspy.HighsModelStatus
    if status == S.kOptimal:
        return "optimal"
    # the objective is bounded below (l_n >= 0), so "unbounded or infeasible" is infeasible
    if status in (S.kInfeasible, S.kUnboundedOrInfeasible):
        return "infeasible"
    if status in (S.kIterationLimit, S.kTimeLimit):
        return "max_iterations"
    return "numerical_error"


@register("linear")
class LinearSolver(MethodSolver):
    """Eq. 24 with HiGHS; ``segments`` = n_s edges per cone (>= 3 HF, >= 4 SF; default 10).

    ``time_limit`` [s] (default: none) bounds one HiGHS run.
    """

    quadratic = False

    def __init__(
        self, problem: ForceProblem, segments: int = 10, time_limit: float | None = None
    ) -> None:
        super().__init__(problem, segments=segments, time_limit=time_limit)
        self.segments = check_int(
            "segments (edges of each polyhedral friction cone)", segments, 3,
            hint=" (hard) / >= 4 (soft)",
        )  # fmt: skip
        self.form = form = ConicForm(problem)
        self._faces = F = face_rows(problem, self.segments)  # InputError for too few segments
        self.n_faces = F.shape[0]
        A = sparse.vstack([form.equilibrium, F, form.limit_A], format="csc")
        self._rows = _Rows(6, self.n_faces, form.n_limit_rows)
        self._highs = _highs_model(problem, A, self._rows, _time_limit(time_limit))
        self._face_owner = _face_owner(problem, F)
        self._basis = None  # no warm start while the reference basis is computed
        self._basis = self._reference_basis()

    def _reference_basis(self) -> Any:
        """The optimal basis at the reference load (module docstring), or None.

        lambda_ref = t e_n per contact, t <= 1 the largest that meets every limit row
        A lambda <= b (f_min rows then ask t >= f_min; if no t fits, there is no reference).
        """
        p, form = self.problem, self.form
        lam = np.zeros(p.n_vars)
        lam[p.normal_index] = 1.0
        t = 1.0
        if form.n_limit_rows:
            a = form.limit_A @ lam
            b = form.limit_b
            pos = a > 0
            if np.any(pos):
                t = min(t, float((b[pos] / a[pos]).min()))
            if not np.all(b[~pos] >= a[~pos] * t - 1e-12) or not t > 0:
                return None
        g_ref = -(p.G @ (t * lam))
        if self._run(g_ref)[0] != "optimal":
            return None
        return self._highs.getBasis()

    def _run(self, g: np.ndarray) -> tuple[str, Any, float]:
        """One HiGHS run for load g [N, N m] from the fixed basis (or cold): (status,
        HiGHS model status, the scale sigma the LP was solved in)."""
        p, h, r = self.problem, self._highs, self._rows
        sigma = load_scale(p, g)
        sigma = sigma if sigma > 0 else 1.0
        lower = np.concatenate([-g, np.zeros(r.faces), np.full(r.limits, -_INF)]) / sigma
        upper = np.concatenate([-g, np.full(r.faces, _INF), self.form.limit_b]) / sigma
        h.changeRowsBounds(r.total, r.all, lower, upper)
        for warm in (True, False) if self._basis is not None else (False,):
            h.clearSolver()  # no solution or basis of an earlier load carries over
            if warm:
                h.setBasis(self._basis)  # the fixed reference basis (module docstring)
            try:
                h.run()
            except Exception as e:  # pragma: no cover - HiGHS raising is a backend fault
                raise SolverError(f"HiGHS failed: {e}") from e
            model_status = h.getModelStatus()
            status = map_highs_status(model_status)
            if status in ("optimal", "infeasible"):
                break  # else (seen: "Unknown" on an infeasible load) a cold start decides
        return status, model_status, sigma

    def _solve(self, g: np.ndarray) -> RawResult:
        p, h = self.problem, self._highs
        sigma = load_scale(p, g)
        if sigma == 0.0 and self.form.zero_is_feasible():
            lam = np.zeros(p.n_vars)
            return lam, "optimal", 0, {"solver_status": "zero load"}, self._certify(g, lam, None)
        status, model_status, sigma = self._run(g)
        hinfo = h.getInfo()
        iterations = int(max(hinfo.simplex_iteration_count, hinfo.ipm_iteration_count, 0))
        info: dict[str, Any] = {
            "solver_status": h.modelStatusToString(model_status),
            "segments": self.segments,
            "faces": self.n_faces,
        }
        if iterations == 0 and status == "optimal":
            # no simplex iteration was needed: the reference basis was already optimal, or
            # (cold start) HiGHS's presolve reduced the LP to nothing
            info["solved_by"] = "reference basis" if self._basis is not None else "presolve"
        if status == "infeasible":
            return None, status, iterations, info, self._ray(g)
        if status != "optimal":
            return None, status, iterations, info
        sol = h.getSolution()
        lam = sigma * np.array(sol.col_value, dtype=float)
        lam -= p.pinv @ (p.G @ lam + g)
        return lam, status, iterations, info, self._certify(g, lam, sol)

    def _ray(self, g: np.ndarray) -> Certificate | None:
        """HiGHS's dual ray as a Farkas certificate of the LP (polyhedral cones), or None.

        Its face-row part w gives cone duals F^T w; the l_n >= 0 bounds add any
        nonnegative remainder on the normal components (e_n is in every polyhedral dual
        cone).  The sign is the one whose bound y^T g - ... is positive.
        """
        p, r, F = self.problem, self._rows, self._faces
        _, has_ray, values = self._highs.getDualRay()
        if not has_ray:
            return None
        ray = np.asarray(values, dtype=float)
        best = None
        for sign in (1.0, -1.0):
            mult = self.form.multipliers(
                sign * np.concatenate([ray[:6], ray[r.faces_at + r.faces :]]), 1.0
            )
            w = np.maximum(-sign * ray[r.faces_at : r.faces_at + r.faces], 0.0)
            z = self._stationary_z(mult)
            cone = F.T @ w
            rest = np.zeros(p.n_vars)
            rest[p.normal_index] = np.maximum((z - cone)[p.normal_index], 0.0)
            cert = Certificate.from_ray(p, g, cone_duals=cone + rest, **mult)
            if best is None or cert.dual_residual < best.dual_residual:
                best = cert
        return best

    def _stationary_z(self, mult: dict[str, np.ndarray]) -> np.ndarray:
        """G^T y + J (nu_U - nu_L) - E^T nu_f + E^T nu_x (the z of a Farkas ray)."""
        p = self.problem
        z = p.G.T @ mult["y"]
        if p.jacobian is not None:
            z = z + p.jacobian @ (mult["nu_upper"] - mult["nu_lower"])
        z[p.normal_index] += mult["nu_max"] - mult["nu_min"]
        return z

    def _certify(self, g: np.ndarray, lam: np.ndarray, sol: Any) -> Certificate:
        """The LP's certificate from HiGHS's duals (module docstring, "Certificate")."""
        p, r, F = self.problem, self._rows, self._faces
        margins = _face_margins(F @ lam, self._face_owner, p.n_contacts)
        if sol is None:  # the zero answer: y = 0 and z = e_n prove it
            return Certificate.from_multipliers(
                p, g, lam, np.zeros(6), objective="sum", margins=margins
            )
        row_dual = np.asarray(sol.row_dual, dtype=float)
        col_dual = np.asarray(sol.col_dual, dtype=float)
        w = np.maximum(row_dual[r.faces_at : r.faces_at + r.faces], 0.0)
        duals = -np.concatenate([row_dual[:6], row_dual[r.faces_at + r.faces :]])
        mult = self.form.multipliers(duals, 1.0)
        cone = F.T @ w + col_dual  # the l_n >= 0 bounds' duals are cone duals (e_n in K*)
        return Certificate.from_multipliers(
            p, g, lam, objective="sum", cone_duals=cone, margins=margins, **mult
        )

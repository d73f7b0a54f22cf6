"""``method="linear", segments=n_s``: the paper's eq. 24, a linear program solved by HiGHS.

    minimise    sum_i l_n,i                                  (sum of normal forces) [N]
    subject to  G lambda = -g                                (eq. 1)
                lambda_i in the polyhedral cone of contact i (eqs. 21-23)
                tau_L <= J^T lambda <= tau_U                 (eq. 4)
                actuator limits, J_N^T lambda = N^T tau_0    (an actuation, if any)
                l_n,i >= max(0, f_min,i)                     (eq. 8 and the margin)

The paper's LP objective c^T gamma is left open there; the sum of normal forces is used
(the smallest total squeeze), and ``Solution.objective`` reports it (``quadratic = False``).

Variables: the cone's edge weights (span form, eq. 21): lambda_i = T_i sigma_i, sigma_i >= 0,
T_i's columns the n_s edges (each with normal component 1, so sum l_n = sum sigma).  The
rows are then only the six equilibrium rows G T sigma = -g and the limit rows; the face form
(F_i lambda_i >= 0, eq. 23: the same cone) would add a row per face (15 x 36 = 540 for the
cylinder's soft contacts at n_s = 20), and HiGHS solved it 4-6x slower.  The faces still give
the cone margins of the answer (``Certificate`` margins).

Cones (:func:`graspforce.core.contact.polyhedral_faces`): HF, the polygon with n_s edges at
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
paper's cylinder grasp with the face form: 33-83 instead of 100-173 iterations, 1.3-2.3x
faster).  When the
reference LP has no optimal basis (torque limits or f_min exclude it), every solve is a
cold start, and so is a run that the warm start leaves undecided (neither optimal nor
infeasible: seen as HiGHS status "Unknown" on some infeasible loads), and so is every solve
of a problem whose actuation has equality rows (the reference force would break them).
The answer is moved onto the equilibrium plane exactly (lambda <- lambda - G^+(G lambda + g)).

Certificate.  HiGHS's row duals give y (equilibrium) and the limit rows' multipliers; the cone
duals are the stationarity residual z = c - G^T y - A_lim^T nu in lambda (c = e_n per
contact), whose edge values T_i^T z_i are HiGHS's reduced costs, >= 0 at an optimum.  z is
moved into the polyhedral dual cone exactly by adding to each z_n,i the least delta_i >= 0
that makes every edge value >= 0 (each edge has normal component 1), so the certificate's
dual residual is that shift, i.e. the reduced costs' violation.  An infeasible LP's Farkas
ray (HiGHS's dual ray) is treated the same way (``_ray``).
"""

from __future__ import annotations

import os
import sys
from dataclasses import dataclass
from typing import Any

import highspy
import numpy as np
from scipy import sparse

from ..core.checks import check_int, check_positive
from ..core.conic_form import ConicForm, load_scale
from ..core.contact import polyhedral_edges, polyhedral_faces
from ..core.problem import ForceProblem
from ..core.solution import Certificate
from ..core.status import Status
from ..errors import InputError, SolverError
from .base import MethodSolver, RawResult
from .registry import register

__all__ = ["ALGORITHMS", "LinearSolver", "edge_columns", "face_rows", "map_highs_status"]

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


def _per_contact(problem: ForceProblem, segments: int, build, fmt: str) -> sparse.spmatrix:
    """diag(build(segments, mu_i, torsion_i, model_i) over the contacts), sparse in ``fmt``."""
    p = problem
    blocks = []
    for i, md in enumerate(p.models):
        torsion = float(p.torsion[i]) if md.soft else None
        blocks.append(build(segments, float(p.mu[i]), torsion, model=md))
    return sparse.block_diag(blocks, format=fmt)


def face_rows(problem: ForceProblem, segments: int) -> sparse.csr_matrix:
    """Block-diagonal F = diag(F_1, ..., F_nc): lambda in the polyhedral cones iff F lambda >= 0."""
    return _per_contact(problem, segments, polyhedral_faces, "csr")


def _face_owner(problem: ForceProblem, F: sparse.csr_matrix) -> np.ndarray:
    """(n_faces,) the contact each face row of the block-diagonal F belongs to."""
    first = F.indices[F.indptr[:-1]]  # every face row has entries in its own block only
    return np.searchsorted(problem.offsets, first, side="right") - 1


def edge_columns(problem: ForceProblem, segments: int) -> sparse.csc_matrix:
    """Block-diagonal T = diag(T_1, ..., T_nc) (m, n_edges): lambda = T sigma, sigma >= 0."""
    return _per_contact(problem, segments, polyhedral_edges, "csc")


def _face_margins(values: np.ndarray, owner: np.ndarray, n_contacts: int) -> np.ndarray:
    """(n_c,) the smallest face value F_i lambda_i of each contact [N] (>= 0 inside)."""
    out = np.full(n_contacts, np.inf)
    np.minimum.at(out, owner, values)
    return out


@dataclass(frozen=True)
class _Rows:
    """Row layout of the LP: 6 equilibrium rows, then the limit rows."""

    eq: int
    limits: int

    @property
    def total(self) -> int:
        return self.eq + self.limits

    @property
    def all(self) -> np.ndarray:
        return np.arange(self.total, dtype=np.int32)


def _time_limit(time_limit: object) -> float | None:
    """None or a number of seconds > 0."""
    return None if time_limit is None else check_positive("time_limit [s]", time_limit)


#: HiGHS algorithms of the linear method: ``"simplex"`` (default; an optimal vertex from the
#: fixed reference basis) and ``"ipm"`` (interior point without crossover: a point inside the
#: optimal face, as MATLAB's linprog "interior-point-legacy" the paper used returns).
ALGORITHMS = ("simplex", "ipm")


def _check_algorithm(algorithm: object) -> str:
    if algorithm not in ALGORITHMS:
        raise InputError(f"algorithm must be one of {ALGORITHMS}, got {algorithm!r}")
    return str(algorithm)


def _highs_model(
    A: sparse.csc_matrix,
    cost: np.ndarray,
    rows: _Rows,
    time_limit: float | None,
    algorithm: str = "simplex",
) -> highspy.Highs:
    """The LP min cost^T sigma s.t. rows of A within bounds (set per load), sigma >= 0."""
    m = A.shape[1]
    lp = highspy.HighsLp()
    lp.num_col_ = m
    lp.num_row_ = rows.total
    lp.col_cost_ = cost
    lp.col_lower_ = np.zeros(m)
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
    if algorithm == "ipm":
        # no crossover: the answer stays inside the optimal face (no vertex is sought)
        h.setOptionValue("solver", "ipm")
        h.setOptionValue("run_crossover", "off")
    if h.passModel(lp) == highspy.HighsStatus.kError:
        raise SolverError("HiGHS rejected the linear model")
    return h


def map_highs_status(status: Any) -> Status:
    """HiGHS model status -> one of graspforce's statuses (before verification)."""
    S = highspy.HighsModelStatus
    if status == S.kOptimal:
        return Status.OPTIMAL
    # the objective is bounded below (l_n >= 0), so "unbounded or infeasible" is infeasible
    if status in (S.kInfeasible, S.kUnboundedOrInfeasible):
        return Status.INFEASIBLE
    if status in (S.kIterationLimit, S.kTimeLimit):
        return Status.MAX_ITERATIONS
    return Status.NUMERICAL_ERROR


@register("linear")
class LinearSolver(MethodSolver):
    """Eq. 24 with HiGHS; ``segments`` = n_s edges per cone (>= 3 HF, >= 4 SF; default 10).

    ``time_limit`` [s] (default: none) bounds one HiGHS run.  ``algorithm``: ``"simplex"``
    (default) or ``"ipm"`` (:data:`ALGORITHMS`; interior point without crossover, no warm
    start: where the optimum is not unique it returns a point inside the optimal face, not
    a vertex; docs/fidelity.md, "The LP readings").
    """

    quadratic = False
    supports_actuation = True  # actuator rows are limit rows; equality rows are HiGHS equalities

    def __init__(
        self,
        problem: ForceProblem,
        segments: int = 10,
        time_limit: float | None = None,
        algorithm: str = "simplex",
    ) -> None:
        super().__init__(problem, segments=segments, time_limit=time_limit, algorithm=algorithm)
        self.algorithm = _check_algorithm(algorithm)
        self.segments = check_int(
            "segments (edges of each polyhedral friction cone)", segments, 3,
            hint=" (hard) / >= 4 (soft)",
        )  # fmt: skip
        self.form = form = ConicForm(problem)
        self._faces = F = face_rows(problem, self.segments)  # InputError for too few segments
        self.n_faces = F.shape[0]
        self._edges = T = edge_columns(problem, self.segments)
        # every contact's cone has n_s edges (polyhedral_edges), in contact order
        self._edge_owner = np.repeat(np.arange(problem.n_contacts), self.segments)
        A = sparse.vstack([form.equilibrium @ T, form.limit_A @ T], format="csc")
        self._rows = _Rows(6, form.n_limit_rows)
        cost = np.asarray(T[problem.normal_index].sum(axis=0)).ravel()  # = 1 per edge
        self._highs = _highs_model(A, cost, self._rows, _time_limit(time_limit), self.algorithm)
        self._face_owner = _face_owner(problem, F)
        # transposes used per answer, made once (a scipy .T per solve cost ~0.1 ms each)
        self._edges_T = T.T.tocsr()
        self._rows_T = sparse.vstack([form.equilibrium, form.limit_A], format="csc").T.tocsr()
        self._basis = None  # no warm start while the reference basis is computed
        if self.algorithm == "simplex":  # an interior-point run has no basis to start from
            self._basis = self._reference_basis()

    def _reference_basis(self) -> Any:
        """The optimal basis at the reference load (module docstring), or None.

        lambda_ref = t e_n per contact, t <= 1 the largest that meets every limit row
        A lambda <= b (f_min rows then ask t >= f_min; if no t fits, there is no reference).
        """
        p, form = self.problem, self.form
        if form.n_equality_rows:
            return None  # t e_n does not meet the mechanism's equality rows: cold starts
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
        # the first n_equality_rows limit rows are equalities (actuation), the rest "<= b"
        e = self.form.n_equality_rows
        lim_lower = np.concatenate([self.form.limit_b[:e], np.full(r.limits - e, -_INF)])
        lower = np.concatenate([-g, lim_lower]) / sigma
        upper = np.concatenate([-g, self.form.limit_b]) / sigma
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
            "algorithm": self.algorithm,
            "faces": self.n_faces,
            "edges": self._edges.shape[1],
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
        lam = sigma * (self._edges @ np.array(sol.col_value, dtype=float))
        lam -= p.pinv @ (p.G @ lam + g)
        return lam, status, iterations, info, self._certify(g, lam, sol)

    def _ray(self, g: np.ndarray) -> Certificate | None:
        """HiGHS's dual ray as a Farkas certificate of the LP (polyhedral cones), or None.

        Its rows give (y, nu); z = G^T y + J (nu_U - nu_L) - ... must lie in the polyhedral
        dual cone, T_i^T z_i >= 0 per contact (the ray's reduced costs); the cone duals are
        z moved into that cone along the normals (:meth:`_into_dual_cone`), so the
        certificate's residual is the ray's violation.  The sign is the one that proves
        more (smaller residual).
        """
        _, has_ray, values = self._highs.getDualRay()
        if not has_ray:
            return None
        ray = np.asarray(values, dtype=float)
        best = None
        for sign in (1.0, -1.0):
            mult = self.form.multipliers(sign * ray, 1.0)
            z = self._stationary_z(mult)
            cert = Certificate.from_ray(self.problem, g, cone_duals=self._into_dual_cone(z), **mult)
            if best is None or cert.dual_residual < best.dual_residual:
                best = cert
        return best

    def _into_dual_cone(self, z: np.ndarray) -> np.ndarray:
        """z + delta_i e_n,i with the least delta_i >= 0 putting every T_i^T z_i >= 0.

        Every edge has normal component 1, so adding delta to z_n,i adds delta to each of
        contact i's edge values: the result lies in the polyhedral dual cone exactly, and
        |result - z| is the dual-cone violation of z.
        """
        p = self.problem
        low = np.full(p.n_contacts, np.inf)
        np.minimum.at(low, self._edge_owner, self._edges_T @ z)
        out = np.array(z, dtype=float)
        out[p.normal_index] += np.maximum(-low, 0.0)
        return out

    def _stationary_z(self, mult: dict[str, np.ndarray]) -> np.ndarray:
        """G^T y + R (nu_U - nu_L) - E^T nu_f + E^T nu_x (the z of a Farkas ray; R the
        problem's limit rows: joints, actuators, equality rows)."""
        p = self.problem
        z = p.G.T @ mult["y"]
        if p.limit_rows.n_rows:
            z = z + p.limit_rows.matrix @ (mult["nu_upper"] - mult["nu_lower"])
        z[p.normal_index] += mult["nu_max"] - mult["nu_min"]
        return z

    def _certify(self, g: np.ndarray, lam: np.ndarray, sol: Any) -> Certificate:
        """The LP's certificate from HiGHS's duals (module docstring, "Certificate")."""
        p, F = self.problem, self._faces
        margins = _face_margins(F @ lam, self._face_owner, p.n_contacts)
        if sol is None:  # the zero answer: y = 0 and z = e_n prove it
            return Certificate.from_multipliers(
                p, g, lam, np.zeros(6), objective="sum", margins=margins
            )
        row_dual = np.asarray(sol.row_dual, dtype=float)
        mult = self.form.multipliers(-row_dual, 1.0)
        # the stationarity residual in lambda: c - G^T y_eq - A_lim^T y_lim (HiGHS's signs),
        # whose edge values T^T z are HiGHS's reduced costs (>= 0 at an optimum)
        c = np.zeros(p.n_vars)
        c[p.normal_index] = 1.0
        z = c - self._rows_T @ row_dual
        cone = self._into_dual_cone(z)
        return Certificate.from_multipliers(
            p, g, lam, objective="sum", cone_duals=cone, margins=margins, **mult
        )

"""``method="nonlinear"``: the paper's eq. 12, an NLP in the internal-force coordinates gamma.

Size limit: the null-space basis is dense, m (m - 6) numbers, so problems with more than
:data:`MAX_VARIABLES` force components are refused (``socp`` has the same optimum).

    lambda(gamma) = -G^+ g + N(G) gamma                          (eq. 11)     [N, N m]
    minimise      ||W lambda(gamma)||^2   (= gamma^T gamma + const. for W = I) [N^2]
    subject to    friction per contact, tau_L <= J^T lambda <= tau_U, l_n >= f_min
                  (an actuation: its actuator rows as limit rows, and its equality rows
                  J_N^T lambda = N^T tau_0 met exactly by taking gamma in null([G; J_N^T])
                  and lambda_0 the least-norm solution of both)

solved by a general NLP method from gamma = 0 as in the paper, equilibrium holding by
construction.  ``algorithm="interior-point"`` (the default): the primal-dual interior-point
method of solvers/_ipm.py (exact second derivatives, two phases from gamma = 0; fmincon's
default algorithm is of this family), run at smoothing eps = 1e-3 s, then 1e-4 s, 1e-5 s and
1e-7 s while the polish below cannot certify its answer; each run's last phase-2 iterate
(converged or not) and its active set (multiplier above constraint value) seed the polish,
and the polished point is kept only when its certificate holds.  Its phase 1 also decides
infeasibility: a converged phase 1 whose least violation t* of the eps-smoothed constraints
exceeds eps + 1e-7 proves the exact problem infeasible (the smoothing moves a cone margin
by at most eps).  When no run settles it, or with ``algorithm="slsqp"`` or
``polish=False``, SciPy's SLSQP (the stand-in for MATLAB's fmincon, analytic gradients)
solves it as described below; that path is the one the rest of this docstring describes,
and the one whose ``max_iter``/``ftol``/``restarts`` options apply.

Friction constraint (the choice, and why).  In scaled coordinates x_i = D_i lambda_i, with
D_i = diag(mu, 1, 1) (HF) or diag(1, 1/mu, 1/mu, 1/mu_t) (SF), every exact cone is the unit
cone x_n >= ||x_tan||.  No single C^1 function with a non-vanishing gradient describes a cone
exactly at its apex, where released contacts sit: the plain form x_n - ||x_tan|| is not
differentiable there, and the squared form x_n^2 - ||x_tan||^2 >= 0 (with x_n >= 0) has a
zero gradient there, so SQP's linearisation is empty and, started at gamma = 0, SLSQP stops
far from the optimum (measured: up to 12 % above it, often infeasible, at 15 contacts).  So
the NLP uses the hyperbolic *inner* smoothing

    c_i(gamma) = x_n - sqrt(||x_tan||^2 + eps^2) >= 0,     eps = smoothing * s

(s the load's force scale, ``smoothing`` = 1e-8 by default): C-infinity everywhere, gradient
never zero (dc/dx_n = 1), and its feasible set lies strictly inside the exact cone, within
eps of it, so the NLP optimum is within O(eps) of the exact one.

Coordinates.  gamma's basis N of null(G) is orthonormal in the cone-scaled x = D lambda
(N = N0 R^-1 with D N0 = U R, N0 the problem's orthonormal basis), not in lambda.  The
choice matters for soft contacts: 1/mu_t is ~340 for the paper's mu_t (a torsion moment
costs ~mu_t^2 = 1e-5 of a force in ||lambda||^2 but is tied to the forces by the cone), so
in lambda-orthonormal coordinates the Lagrangian's curvature is spread over ~1e5 and
SLSQP's BFGS (started at I) stalled on about 1 load in 40 of the paper's cylinder grasp
(line-search failure or iteration limit, iterates up to 0.2 s outside the cone).  In
x-orthonormal coordinates every cone has unit scale; gamma = 0 is the same start.

Polish (a final step, on by default, ``polish=False`` to see SLSQP's own answer).  SLSQP's
iterates are not feasible, and it stops with a small violation of the order of its
tolerance.  The polish identifies the active set at SLSQP's answer (released contacts:
x_i = 0; sliding: x_n = ||x_tan||; active torque and f_min rows) and solves the EXACT
problem's KKT system for that set by Newton's method (min-norm least-squares steps).  The
result is accepted only if it is feasible for every exact constraint and its multipliers
have the right signs (>= 0 for inequalities, in the dual cone z_n >= ||z_tan|| for released
contacts): a KKT point of this convex problem, hence its unique global optimum.  When the
KKT point of the guessed set fails that check, the set is corrected as in a primal-dual
active-set method (violated cones and rows added, wrong-signed multipliers dropped, a
sliding contact that reaches the apex released) and Newton re-run, a bounded number of
times; the corrections only propose sets, the check alone certifies.  Activity
thresholds 1e-6 .. 1e-3 (relative to s) are tried in turn; if none is certified, SLSQP is
restarted from its last point (``restarts`` times; its BFGS matrix starts afresh, which gets
it past the stalls near released contacts).  The first run uses eps = 1e-4 s (continuation:
coarse smoothing converges faster and more surely, and the next runs start from its answer).

If no answer is certified, it is SLSQP's own, with status "optimal" only when a run at the
requested eps converged and the point passes the exact-constraint check (it is then optimal
for the smoothed problem).  Otherwise a phase-1 NLP, min t s.t. every constraint violated by
at most t (convex, always feasible), decides: a converged phase 1 with t* > 1e-7 s is
reported "infeasible"; a phase 1 that stops short is no verdict, and the conic form's
Farkas ray decides (solvers/farkas.py: "infeasible" only when the ray holds); else the status
is "max_iterations" (SLSQP's iteration limit) or "numerical_error".  ``info`` carries
SLSQP's exit status and message, its iteration count (all runs), the restarts, and whether
(and at which threshold) the polish certified it.
"""

from __future__ import annotations

import math
import warnings
from typing import Any

import numpy as np
from scipy.optimize import minimize

from ..core.checks import check_int
from ..core.conic_form import ConicForm, load_scale
from ..core.grasp import null_space_basis
from ..core.problem import ForceProblem
from ..core.solution import Certificate
from ..errors import InputError
from ._ipm import ConeNLP, interior_point
from .base import MethodSolver, RawResult
from .farkas import FarkasRay
from .registry import register

__all__ = ["MAX_VARIABLES", "NonlinearSolver"]

#: The largest problem (force components m) ``nonlinear`` accepts: it works in the null space
#: of G, whose dense basis has m (m - 6) entries (1500: about 18 MB per copy, three copies).
#: ``socp`` solves the same problem in memory linear in m.
MAX_VARIABLES = 1500

_THRESHOLDS = (1e-6, 1e-5, 1e-4, 1e-3)
_COARSE = 1e-4
_ALGORITHMS = ("interior-point", "slsqp")
#: the interior-point runs' smoothings (relative to s, tried in turn while the polish cannot
#: certify) and tolerance: a run only has to find the active set, the polish then solves
#: the exact problem and the check certifies it
_IPM_EPS = (1e-3, 1e-4, 1e-5, 1e-7)
_IPM_TOL = 1e-7
_IPM_MAX_ITER = 200


def _option_float(name: str, value: object, low: float, high: float) -> float:
    try:
        x = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError) as e:
        raise InputError(f"{name} must be a number in ({low:g}, {high:g}], got {value!r}") from e
    if not math.isfinite(x) or not low < x <= high:
        raise InputError(f"{name} must be a number in ({low:g}, {high:g}], got {value!r}")
    return x


def _lu_step(K: np.ndarray, rhs: np.ndarray, equilibrated: bool = False) -> np.ndarray | None:
    """K^-1 rhs by LU when K is safely nonsingular for this right-hand side, else None.

    Safe: the step below 1e8 |rhs| (max norms) and the residual below 1e-12 |rhs|.  For an
    ``equilibrated`` K (entries O(1), see :func:`_kkt_step`) the tests are the meaningful
    ones there: the step below 1e12 |rhs| (|K^-1| ~ cond(K) <= 1e12 along rhs, so LU's step
    is right to ~1e-4 relative: a Newton step, judged by its line search) and the residual
    below 1e-12 (|rhs| + |step|), LU's backward error; a numerically singular K gives
    steps ~1e16 |rhs| and fails.
    """
    try:
        step = np.linalg.solve(K, rhs)
    except np.linalg.LinAlgError:
        return None
    if not np.all(np.isfinite(step)):
        return None
    scale = max(float(np.abs(rhs).max(initial=0.0)), 1e-300)
    size = float(np.abs(step).max(initial=0.0))
    if size > (1e12 if equilibrated else 1e8) * scale:
        return None
    bound = 1e-12 * (scale + size) if equilibrated else 1e-12 * scale
    if float(np.abs(K @ step - rhs).max(initial=0.0)) > bound:
        return None
    return step


def _equilibration(K: np.ndarray, passes: int = 3) -> tuple[np.ndarray, np.ndarray]:
    """Row and column scalings r, c with every row and column of diag(r) K diag(c) of max
    norm ~1 (Ruiz's iteration: each pass divides by the square roots of the max norms)."""
    r, c = np.ones(K.shape[0]), np.ones(K.shape[1])
    for _ in range(passes):
        A = np.abs(K) * r[:, None] * c[None, :]
        row, col = A.max(axis=1), A.max(axis=0)
        r /= np.sqrt(np.where(row > 0.0, row, 1.0))
        c /= np.sqrt(np.where(col > 0.0, col, 1.0))
    return r, c


def _kkt_step(K: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """Newton step K^-1 rhs by LU when K is safely nonsingular, else the min-norm lstsq step.

    LU is ~50x cheaper than the SVD behind lstsq at these sizes; it is kept only when its
    residual is tiny (a singular or near-singular K, degenerate active sets, falls back).
    Before that fallback, LU on the equilibrated system diag(r) K diag(c) is tried, judged
    by its backward error (and the same step bound): just inside a grasp's capacity the
    multipliers are ~1e4-1e5 (scaled units) beside O(1) constraint rows, K's condition
    number ~5e14 (measured, seed 6738 of tests/solvers/test_numerical_edges.py) but ~3e8
    equilibrated; LU's step there failed the residual test relative to the right-hand side
    alone, and the min-norm lstsq step, its singular values cut off at 5e-15 relative, drops
    exactly the direction the last residual lies in: Newton stalled at residual 8.6e-10
    (accepted, < 1e-9) with the optimum 2.1e-6 (relative) away.  (Seed 50814 at 1 - 1e-6:
    9 active constraints in 9 unknowns, cond 5e15, 4e9 equilibrated, an LU step 1.2e8 x
    the residual: 4.5e-6 above the optimum before.)
    """
    step = _lu_step(K, rhs)
    if step is not None:
        return step
    r, c = _equilibration(K)
    scaled = _lu_step(r[:, None] * K * c[None, :], r * rhs, equilibrated=True)
    if scaled is not None:
        return c * scaled
    return np.linalg.lstsq(K, rhs, rcond=None)[0]


def _multiplier_estimate(C: np.ndarray, grad: np.ndarray) -> np.ndarray:
    """The least-squares multipliers y = argmin ||C^T y - grad|| (Newton's starting guess).

    By the normal equations (C C^T) y = C grad with a Cholesky factorisation when C has
    safely full row rank (~10x cheaper than the SVD behind lstsq at these sizes), else the
    min-norm lstsq solution.
    """
    CC = C @ C.T
    try:
        L = np.linalg.cholesky(CC)
    except np.linalg.LinAlgError:
        L = None
    if L is not None:
        diag = np.diag(L)
        if diag.min(initial=np.inf) ** 2 > 1e-10 * max(float(np.diag(CC).max()), 1e-300):
            return np.linalg.solve(L.T, np.linalg.solve(L, C @ grad))
    return np.linalg.lstsq(C.T, grad, rcond=None)[0]


def _affine_part(p: ForceProblem, form: ConicForm):
    """(null-space basis (m, d), affine data or None) of the equalities on lambda.

    Without equality rows: N(G) and None.  With an actuation's equality rows E lambda = b
    (the conic form's scaled J_N^T rows): the orthonormal basis of null(M), M = [G; E], and
    (M, M^+, b), so that lambda = lambda_0 + N gamma meets both for every gamma.
    """
    eq = form.block("equality")
    if eq is None:
        return p.null_space, None
    M = np.vstack([p.G, eq.A.toarray()])
    return null_space_basis(M), (M, np.linalg.pinv(M, rcond=1e-12), eq.b.copy())


@register("nonlinear")
class NonlinearSolver(MethodSolver):
    """Eq. 12 by an interior-point NLP (or SLSQP) with the smoothed cone; see the module.

    Options: ``algorithm`` ("interior-point", default, or "slsqp": see the module docstring),
    ``smoothing`` (eps relative to the load's force scale, default 1e-8, in
    (0, 1e-2]), ``max_iter`` (SLSQP iterations, default 500), ``ftol`` (SLSQP's tolerance on
    the scaled objective, default 1e-14), ``polish`` (default True), ``restarts`` (SLSQP
    re-runs from its own last point, with a fresh quasi-Newton matrix, while the polish cannot
    certify the answer; default 3).
    """

    supports_actuation = True  # actuator rows are limit rows; equality rows join G
    farkas_fallback = True  # an undecided answer asks the conic form's alternative (base.py)

    def __init__(
        self,
        problem: ForceProblem,
        smoothing: float = 1e-8,
        max_iter: int = 500,
        ftol: float = 1e-14,
        polish: bool = True,
        restarts: int = 3,
        algorithm: str = "interior-point",
    ) -> None:
        super().__init__(
            problem,
            smoothing=smoothing,
            max_iter=max_iter,
            ftol=ftol,
            polish=polish,
            restarts=restarts,
            algorithm=algorithm,
        )
        if problem.n_vars > MAX_VARIABLES:
            raise InputError(
                f"method 'nonlinear' works in the dense null space of G and accepts at most "
                f"{MAX_VARIABLES} force components; this problem has {problem.n_vars} "
                "(use method='socp': the same optimum, memory linear in the contacts)"
            )
        self.restarts = check_int("restarts", restarts, 0)
        self.smoothing = _option_float("smoothing", smoothing, 0.0, 1e-2)
        self.max_iter = check_int("max_iter", max_iter, 1)
        self.ftol = _option_float("ftol", ftol, 0.0, 1e-2)
        if not isinstance(polish, (bool, np.bool_)):
            raise InputError(f"polish must be True or False, got {polish!r}")
        self.polish = bool(polish)
        if algorithm not in _ALGORITHMS:
            raise InputError(
                f"algorithm must be one of {', '.join(map(repr, _ALGORITHMS))}, got {algorithm!r}"
            )
        self.algorithm = algorithm
        p = problem
        self._form = form = ConicForm(p)
        # an actuation's equality rows J_N^T lambda = b join the equilibrium: gamma then
        # moves lambda in null([G; J_N^T]) (see _affine_part)
        null0, self._affine = _affine_part(p, form)
        # per-component cone scaling x = D lambda
        self._D = scale = p.cone_scaling.copy()
        # gamma's basis N of null(G): orthonormal in the cone-scaled x, not in lambda (see
        # the module docstring, "Coordinates"); gamma = 0 is still the paper's start
        if null0.shape[1]:
            _, R = np.linalg.qr(scale[:, None] * null0)
            N = np.linalg.solve(R.T, null0.T).T  # null0 @ inv(R)
        else:  # the constraints' equalities fix lambda: nothing to choose
            N = null0
        self._N = N
        self._d = N.shape[1]
        self._B = scale[:, None] * N  # x = D lambda0 + B gamma, B^T B = I
        self._B0 = scale[:, None] * null0  # phase 1 keeps the lambda-orthonormal basis
        self._ni = p.normal_index
        tan = np.ones(p.n_vars, dtype=bool)
        tan[self._ni] = False
        self._tan = tan
        owner = np.repeat(np.arange(p.n_contacts), p.sizes)
        self._agg = np.zeros((p.n_contacts, p.n_vars))
        self._agg[owner, np.arange(p.n_vars)] = 1.0
        self._owner = owner
        # objective ||W lambda||^2 = const + 2 q^T gamma + gamma^T Q gamma
        w2 = p.weights**2
        self._w2 = w2
        self._Q = N.T @ (w2[:, None] * N)
        self._NW = N.T * w2  # (d, m): q = NW @ lambda0
        # linear rows a^T lambda >= b, mapped to gamma per load: the conic form's limits
        # (torque rows scaled to unit 1-norm, f_min, f_max) as -A lambda >= -b; the
        # equality rows (first in the form) are met by lambda's affine part instead
        e = form.n_equality_rows
        self._L = -form.limit_A[e:].toarray()
        self._Lb = -form.limit_b[e:]
        self._LN = self._L @ N
        self._LN0 = self._L @ null0
        # (no NLP when the equalities fix lambda: _fixed answers)
        self._nlp = ConeNLP(self._B, self._ni, owner, self._Q, self._LN) if self._d else None
        self._farkas = FarkasRay(p)  # the infeasibility certificate, set up on first use
        if algorithm == "interior-point" and self.polish:
            from ._ipm import COMPILED

            if COMPILED.ready():  # else it compiles in the background (runs interpreted)
                from ._ipm_kernel import ensure_compiled  # numba: only when nonlinear is used

                ensure_compiled()  # set-up, not the first solve, loads the compiled loop

    # ------------------------------------------------------------------ pieces
    def _particular(self, g: np.ndarray) -> np.ndarray | None:
        """lambda_0 with G lambda_0 = -g (and J_N^T lambda_0 = b with an actuation), the
        least-norm one; None when the equalities together have no solution."""
        if self._affine is None:
            return -(self.problem.pinv @ g)
        M, M_pinv, b = self._affine
        rhs = np.concatenate([-g, b])
        lam = M_pinv @ rhs
        scale = max(float(np.abs(rhs).max()), 1e-300)
        if np.abs(M @ lam - rhs).max() > 1e-9 * scale:
            return None
        return lam

    def _fixed(self, g: np.ndarray, lam: np.ndarray) -> RawResult:
        """The equalities leave one lambda: optimal when it meets every exact constraint
        (its certificate holds), else infeasible by the conic form's Farkas ray."""
        cert = Certificate.from_primal(self.problem, g, lam)
        info: dict[str, Any] = {"formulation": "lambda fixed by the equality rows"}
        if cert.holds:
            return lam, "optimal", 0, info, cert
        info["reason"] = "the one lambda the equality rows leave breaks a cone or limit"
        return self._infeasible(g, 0, info)

    def _cone(self, x: np.ndarray, eps: float) -> tuple[np.ndarray, np.ndarray]:
        """Smoothed margins c (n_c,) and the radius r per contact for x = D lambda."""
        sq = np.where(self._tan, x * x, 0.0)
        r = np.sqrt(self._agg @ sq + eps * eps)
        return x[self._ni] - r, r

    def _cone_jac(self, x: np.ndarray, r: np.ndarray, B: np.ndarray | None = None) -> np.ndarray:
        w = np.where(self._tan, -x / r[self._owner], 1.0)
        return self._agg @ (w[:, None] * (self._B if B is None else B))

    def _solve(self, g: np.ndarray) -> RawResult:
        p = self.problem
        if load_scale(p, g) == 0.0 and self._form.zero_is_feasible():
            # zero load, no f_min: lambda = 0 exactly (the smoothed cones exclude the apex)
            lam = np.zeros(p.n_vars)
            cert = Certificate.from_multipliers(p, g, lam, np.zeros(6))
            return lam, "optimal", 0, {"formulation": "zero load"}, cert
        lam0_full = self._particular(g)
        if lam0_full is None:
            info0 = {"reason": "no contact forces meet the equilibrium and the mechanism's "
                               "equality rows together"}  # fmt: skip
            return self._infeasible(g, 0, info0)
        s = max(float(np.abs(lam0_full).max()), float(p.min_normal.max()), 0.0)
        s = s if s > 0 else 1.0
        if self._d == 0:
            return self._fixed(g, lam0_full)
        lam0 = lam0_full / s
        x0 = self._D * lam0
        B, Q = self._B, self._Q
        q = self._NW @ lam0
        lb = self._Lb / s - self._L @ lam0  # LN gamma >= lb
        eps = self.smoothing

        def fun(gm: np.ndarray) -> float:
            return float(gm @ (Q @ gm) + 2.0 * q @ gm)

        def grad(gm: np.ndarray) -> np.ndarray:
            return 2.0 * (Q @ gm + q)

        level = [eps]  # the smoothing of the current run (continuation, see below)

        def cfun(gm: np.ndarray) -> np.ndarray:
            return self._cone(x0 + B @ gm, level[0])[0]

        def cjac(gm: np.ndarray) -> np.ndarray:
            x = x0 + B @ gm
            return self._cone_jac(x, self._cone(x, level[0])[1])

        if self.algorithm == "interior-point" and self.polish:
            fast = self._interior_point(g, s, lam0, x0, q, lb)
            if fast is not None:
                return fast
        cons: list[dict[str, Any]] = [{"type": "ineq", "fun": cfun, "jac": cjac}]
        if lb.size:
            LN = self._LN
            cons.append({"type": "ineq", "fun": lambda gm: LN @ gm - lb, "jac": lambda gm: LN})
        info: dict[str, Any] = {
            "formulation": f"hyperbolic inner smoothing, eps = {eps:g} s",
            "polished": False,
            "restarts": 0,
        }
        gamma = np.zeros(self._d)
        total = 0
        # continuation: a coarse run (eps = 1e-4 s, fast and robust) warm-starts the runs
        # at the requested smoothing; only those may be called optimal without the polish
        schedule = ([_COARSE] if eps < _COARSE else []) + [eps] * (1 + self.restarts)
        for attempt, level[0] in enumerate(schedule):
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                res = minimize(
                    fun,
                    gamma,
                    jac=grad,
                    constraints=cons,
                    method="SLSQP",
                    options={"maxiter": self.max_iter, "ftol": self.ftol},
                )
            total += int(res.nit)
            info.update(
                solver_status=int(res.status), solver_message=str(res.message), restarts=attempt
            )
            if not np.all(np.isfinite(res.x)):
                break
            gamma = np.asarray(res.x, dtype=float)
            if self.polish:
                for thr in _THRESHOLDS:
                    polished = self._polish(gamma, x0, q, lb, thr)
                    if polished is not None:
                        gamma = polished
                        info.update(polished=True, polish_threshold=thr)
                        break
            if info["polished"] or (res.status in (4, 9) and level[0] == eps):
                break  # done, or SLSQP's own verdict is final (incompatible / iteration limit)
        info["nlp_iterations"] = total
        fine = level[0] == eps
        if info["polished"] or (fine and res.status == 0 and self._feasible(gamma, x0, lb)):
            status = "optimal"
        else:
            t, converged = self._phase1(x0, lb)
            info["phase1_violation"] = t
            info["phase1_converged"] = converged
            if converged and t > 1e-7:
                info["reason"] = (
                    "phase 1: no contact forces meet every constraint "
                    f"(least scaled violation {t:.3g})"
                )
                return self._infeasible(g, total, info)
            if not converged:
                # SLSQP's phase 1 stopped short (its line search, not the problem): the
                # verdict is the conic form's Farkas ray, which proves infeasibility alone
                _, cert = self._farkas(g)
                if cert is not None and cert.holds:
                    info["reason"] = "phase 1 did not converge; the conic form is infeasible"
                    info["certificate"] = "Farkas ray of the conic form (Clarabel)"
                    return None, "infeasible", total, info, cert
            status = "max_iterations" if res.status == 9 else "numerical_error"
        lam = s * (lam0 + self._N @ gamma)
        if not np.all(np.isfinite(lam)):
            return None, "numerical_error", total, info
        cert = Certificate.from_primal(p, g, lam) if status == "optimal" else None
        return lam, status, total, info, cert

    def _interior_point(
        self,
        g: np.ndarray,
        s: float,
        lam0: np.ndarray,
        x0: np.ndarray,
        q: np.ndarray,
        lb: np.ndarray,
    ) -> RawResult | None:
        """The first attempt: the interior-point NLP (solvers/_ipm.py), polish, certificate.

        One run per smoothing of ``_IPM_EPS``, each from gamma = 0.  Returns the result when
        the polish of a run's phase-2 point certifies the optimum and its certificate
        (Certificate.from_primal) holds, or "infeasible" when a run's phase 1 converges with
        least violation t* > eps + 1e-7 (+ tolerance); None when no run settles it (the
        caller then runs the SLSQP path, see the module docstring).
        """
        p = self.problem
        info: dict[str, Any] = {"algorithm": "interior-point", "restarts": 0, "polished": False}
        total = 0
        for attempt, eps in enumerate(_IPM_EPS):
            res = interior_point(self._nlp, x0, q, lb, eps, tol=_IPM_TOL, max_iter=_IPM_MAX_ITER)
            if res.kernel is not None:
                info["kernel"] = res.kernel
            total += res.iterations
            info.update(
                formulation=f"hyperbolic inner smoothing, eps = {eps:g} s",
                solver_status=0 if res.converged else 1,
                solver_message=res.message,
                nlp_iterations=total,
                restarts=attempt,
            )
            # phase 2 ran (a strictly feasible point): polish its last iterate, converged or
            # not (seed 36383 at 1 - 1e-6 of its capacity: phase 2 at eps = 1e-7 s ended in a
            # failed line search beside the optimum; the check alone certifies the polish)
            if res.converged or res.phase2:
                # multiplier above its constraint value: the constraint is active
                gm = self._polish(res.gamma, x0, q, lb, 10.0 * eps, res.z > res.s)
                if gm is None:
                    continue  # a finer smoothing sharpens the active set
                lam = s * (lam0 + self._N @ gm)
                if not np.all(np.isfinite(lam)):
                    return None
                cert = Certificate.from_primal(p, g, lam)
                if not cert.holds:
                    continue  # the next smoothing, then the SLSQP path, may still certify it
                info["polished"] = True
                return lam, "optimal", total, info, cert
            # phase 1 converged with least uniform violation t* of the eps-smoothed
            # constraints; the exact cone margin exceeds the smoothed one by at most eps
            # (sqrt(r^2 + eps^2) - r <= eps), so t* > eps + 1e-7 (+ the tolerance) proves the
            # exact problem infeasible with the SLSQP path's margin 1e-7
            if res.message == "infeasible" and res.t > eps + 1e-7 + _IPM_TOL:
                info.update(phase1_violation=res.t - eps, phase1_converged=True)
                info["reason"] = (
                    "phase 1: no contact forces meet every constraint "
                    f"(least scaled violation >= {res.t - eps:.3g})"
                )
                return self._infeasible(g, total, info)
        return None

    def _infeasible(self, g: np.ndarray, iterations: int, info: dict[str, Any]) -> RawResult:
        """Phase 1 found no feasible point: "infeasible" only with a Farkas ray that holds
        (Clarabel's, from the conic form: solvers/farkas.py), else "numerical_error"."""
        verdict, cert = self._farkas(g)
        info["farkas"] = verdict  # asked once: the base class's fallback need not ask again
        if cert is not None and cert.holds:
            info["certificate"] = "Farkas ray of the conic form (Clarabel)"
            return None, "infeasible", iterations, info, cert
        info["reason"] += f"; but the conic form is {verdict}: no infeasibility certificate"
        return None, "numerical_error", iterations, info

    def _feasible(self, gm: np.ndarray, x0: np.ndarray, lb: np.ndarray, tol: float = 1e-9) -> bool:
        """Every exact constraint within ``tol`` (scaled units)."""
        x = x0 + self._B @ gm
        tan_norm = np.sqrt(self._agg @ np.where(self._tan, x * x, 0.0))
        if np.any(x[self._ni] - tan_norm < -tol):
            return False
        return not (lb.size and np.any(self._LN @ gm - lb < -tol))

    def _phase1(self, x0: np.ndarray, lb: np.ndarray) -> tuple[float, bool]:
        """Least uniform violation t* = min t s.t. c_i + t >= 0, rows + t >= 0, t >= 0.

        A convex NLP (c_i concave), always feasible, so SLSQP's answer is its global
        optimum; t* > 0 (beyond tolerance) means the problem is infeasible.  Returns
        (violation at SLSQP's phase-1 point, whether SLSQP converged); only a converged
        phase 1 is taken as a verdict.  It has its own iteration cap (500).  It is solved in
        the problem's lambda-orthonormal basis of null(G) (measured: SLSQP's phase 1 converges
        there where it may not in the cone-scaled one that suits the main NLP).
        """
        B, d, eps = self._B0, self._d, self.smoothing
        LN = self._LN0

        def cfun(z: np.ndarray) -> np.ndarray:
            c = self._cone(x0 + B @ z[:d], eps)[0] + z[d]
            return np.concatenate([c, LN @ z[:d] - lb + z[d]]) if lb.size else c

        def cjac(z: np.ndarray) -> np.ndarray:
            x = x0 + B @ z[:d]
            jc = self._cone_jac(x, self._cone(x, eps)[1], B)
            jac = np.vstack([jc, LN]) if lb.size else jc
            return np.hstack([jac, np.ones((jac.shape[0], 1))])

        start = np.zeros(d + 1)
        start[d] = max(0.0, -float(cfun(start).min())) + 1.0
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            res = minimize(
                lambda z: z[d],
                start,
                jac=lambda z: np.eye(d + 1)[d],
                bounds=[(None, None)] * d + [(0.0, None)],
                constraints=[{"type": "ineq", "fun": cfun, "jac": cjac}],
                method="SLSQP",
                options={"maxiter": 500, "ftol": 1e-12},
            )
        # violation of the smoothed constraints at the phase-1 point (>= t*)
        return float(max(0.0, -(cfun(res.x) - res.x[d]).min())), bool(res.status == 0)

    # ------------------------------------------------------------------ polish
    def _polish(
        self,
        gamma: np.ndarray,
        x0: np.ndarray,
        q: np.ndarray,
        lb: np.ndarray,
        thr: float,
        active: np.ndarray | None = None,
    ) -> np.ndarray | None:
        """Active-set Newton on the exact problem's KKT system, starting from ``gamma``.

        The first active set is read off ``gamma`` with threshold ``thr`` (or given as
        ``active``, one flag per cone then per linear row; ``thr`` then only separates
        released from sliding contacts); then, while the
        Newton point is not certified, the set is corrected (see :meth:`_correct`) and Newton
        re-run from ``gamma``, at most ``n_contacts + 5`` times, never twice on one set.
        Returns the certified gamma, or None.
        """
        p = self.problem
        x = x0 + self._B @ gamma
        tan_norm = np.sqrt(self._agg @ np.where(self._tan, x * x, 0.0))
        xn = x[self._ni]
        size = np.maximum(np.abs(xn), tan_norm)
        if active is None:
            cone_on = xn - tan_norm <= thr
            lin_on = self._LN @ gamma - lb <= thr
        else:  # an interior-point method's guess (multiplier above its slack)
            cone_on, lin_on = active[: p.n_contacts], active[p.n_contacts :]
        released = set(np.nonzero(cone_on & (size <= thr))[0].tolist())
        sliding = set(np.nonzero(cone_on & (size > thr))[0].tolist())
        lin_active = set(np.nonzero(lin_on)[0].tolist())
        seen: set[tuple[tuple[int, ...], ...]] = set()
        for _ in range(p.n_contacts + 5):
            key = (tuple(sorted(released)), tuple(sorted(sliding)), tuple(sorted(lin_active)))
            if key in seen:
                return None
            seen.add(key)
            rel, sl, lin = (np.array(sorted(a), dtype=int) for a in key)
            out = self._newton(gamma, x0, q, lb, rel, sl, lin)
            if isinstance(out, int):  # a sliding contact reached the apex: release it
                sliding.discard(out)
                released.add(out)
                continue
            if out is None:
                return None
            gm, y = out
            if self._certified(gm, x0, lb, y, rel, sl, lin):
                return gm
            if not self._correct(gm, x0, lb, y, released, sliding, lin_active):
                return None
        return None

    def _correct(
        self,
        gm: np.ndarray,
        x0: np.ndarray,
        lb: np.ndarray,
        y: np.ndarray,
        released: set[int],
        sliding: set[int],
        lin_active: set[int],
    ) -> bool:
        """One primal-dual active-set correction at a KKT point of a wrong active set.

        Adds every violated cone (as sliding) and torque / f_min row; drops sliding contacts
        and rows with negative multipliers, and released contacts whose multiplier is
        outside the dual cone.  Changes the sets in place; False when nothing changed.
        The correction only proposes the next set: :meth:`_certified` alone decides.
        """
        p, tol = self.problem, 1e-9
        rel, sl, lin = sorted(released), sorted(sliding), sorted(lin_active)
        n_rel = int(p.sizes[rel].sum()) if rel else 0
        z, ylin, ysl = y[:n_rel], y[n_rel : n_rel + len(lin)], y[n_rel + len(lin) :]
        changed = False
        start = 0
        for i in rel:
            zi = z[start : start + p.sizes[i]]
            start += p.sizes[i]
            if zi[0] < float(np.linalg.norm(zi[1:])) - tol:
                released.discard(i)
                changed = True
        for i, yi in zip(sl, ysl):
            if yi < -tol:
                sliding.discard(i)
                changed = True
        for j, yj in zip(lin, ylin):
            if yj < -tol:
                lin_active.discard(j)
                changed = True
        x = x0 + self._B @ gm
        tan_norm = np.sqrt(self._agg @ np.where(self._tan, x * x, 0.0))
        for i in np.nonzero(x[self._ni] - tan_norm < -tol)[0].tolist():
            if i not in released and i not in sliding:
                sliding.add(i)
                changed = True
        if lb.size:
            for j in np.nonzero(self._LN @ gm - lb < -tol)[0].tolist():
                if j not in lin_active:
                    lin_active.add(j)
                    changed = True
        return changed

    def _newton(
        self,
        gamma: np.ndarray,
        x0: np.ndarray,
        q: np.ndarray,
        lb: np.ndarray,
        released: np.ndarray,
        sliding: np.ndarray,
        lin_active: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray] | int | None:
        """Newton (min-norm least-squares steps) on the KKT system of one active set.

        Returns (gamma, multipliers) at a KKT point of the equality-constrained problem
        (released contacts x_i = 0, sliding x_n = ||x_tan||, active rows at their bound), the
        index of a sliding contact whose tangential part vanished, or None.
        """
        p, B, Q = self.problem, self._B, self._Q
        rel_rows = (
            np.concatenate([np.arange(p.offsets[i], p.offsets[i + 1]) for i in released])
            if released.size
            else np.zeros(0, dtype=int)
        )
        # linear equality part: B[rel_rows] gamma = -x0[rel_rows]; LN[act] gamma = lb[act]
        E = np.vstack([B[rel_rows], self._LN[lin_active]])
        e = np.concatenate([-x0[rel_rows], lb[lin_active]])
        n_lin = E.shape[0]
        k = n_lin + sliding.size
        d = self._d
        # the sliding contacts' rows, all at once: normal rows Bn (n_s, d), tangential rows
        # Bt (n_st, d), agg (n_s, n_st) sums a contact's tangential components
        sizes = p.sizes[sliding] - 1
        t_rows = (
            np.concatenate([np.arange(p.offsets[i] + 1, p.offsets[i + 1]) for i in sliding])
            if sliding.size
            else np.zeros(0, dtype=int)
        )
        t_owner = np.repeat(np.arange(sliding.size), sizes)
        agg = np.zeros((sliding.size, t_rows.size))
        agg[t_owner, np.arange(t_rows.size)] = 1.0
        Bn, Bt = B[p.offsets[sliding]], B[t_rows]
        C0 = np.zeros((k, d))
        C0[:n_lin] = E

        def kkt(gm: np.ndarray, y: np.ndarray, estimate: bool):
            """KKT residual (rd, cval), constraint Jacobian C and Lagrangian Hessian HL."""
            x = x0 + B @ gm
            xt = x[t_rows]
            nt = np.sqrt(agg @ (xt * xt))
            if nt.size and nt.min() < 1e-12:
                return int(sliding[int(np.argmin(nt))])
            u = xt / nt[t_owner]
            V = agg @ (u[:, None] * Bt)  # (n_s, d): u_i^T B_t,i
            C = C0.copy()
            C[n_lin:] = Bn - V
            cval = np.concatenate([E @ gm - e, x[p.offsets[sliding]] - nt])
            gradf = 2.0 * (Q @ gm + q)
            if estimate and k:
                y = _multiplier_estimate(C, gradf)
            # sum_j y_j B_t,j^T (I - u_j u_j^T) B_t,j / ||x_t,j|| over the sliding contacts
            w = y[n_lin:] / nt
            HL = 2.0 * Q + (Bt * w[t_owner][:, None]).T @ Bt - (V * w[:, None]).T @ V
            rd = gradf - C.T @ y
            return np.concatenate([rd, cval]), C, HL, y

        gm = gamma.copy()
        out = kkt(gm, np.zeros(k), True)
        if isinstance(out, int):
            return out
        r, C, HL, y = out
        if k == d:  # as many active constraints as unknowns: they alone fix gamma
            out = self._vertex(kkt, gm, r, C, d)
            if isinstance(out, int):
                return out
            gm, (r, C, HL, y) = out
        norm = float(np.linalg.norm(r))
        for _ in range(20):
            if float(np.abs(r).max(initial=0.0)) < 1e-13:
                break
            K = np.block([[HL, -C.T], [C, np.zeros((k, k))]])
            step = _kkt_step(K, -r)
            t, apex = 1.0, None
            while t > 0.05:  # backtracking on the KKT residual norm
                trial = kkt(gm + t * step[:d], y + t * step[d:], False)
                if isinstance(trial, int):
                    apex = trial
                elif np.linalg.norm(trial[0]) < (1.0 - 1e-4 * t) * norm:
                    break
                t *= 0.5
            else:
                if apex is not None:
                    return apex
                # the step's multipliers are the poor part when the KKT matrix is nearly
                # singular (cond ~1e12 at an optimum pinned by as many active constraints as
                # unknowns, just inside a grasp's capacity): take the full primal step with
                # the least-squares multipliers there, if that lowers the residual
                t, trial = 1.0, kkt(gm + step[:d], y, True)
                if isinstance(trial, int) or not np.linalg.norm(trial[0]) < norm:
                    break
            gm, y = gm + t * step[:d], trial[3]
            r, C, HL = trial[0], trial[1], trial[2]
            norm = float(np.linalg.norm(r))
        if float(np.abs(r).max(initial=0.0)) > 1e-9:
            return None
        return gm, y

    @staticmethod
    def _vertex(kkt, gm: np.ndarray, r: np.ndarray, C: np.ndarray, d: int):
        """Newton on the active constraints alone, c(gamma) = 0, when they are d in d
        unknowns (a vertex), the multipliers re-estimated by least squares at each point.

        Just inside a grasp's capacity the full KKT matrix of such a set is numerically
        singular (cond ~3e16: multipliers ~1e5 beside a nearly dependent C; seed 10134 of
        tests/solvers/test_numerical_edges.py at 1 - 1e-6) and its Newton steps go nowhere,
        while C alone is far better conditioned.  Returns (gamma, kkt's tuple) at the best
        point reached (the caller's Newton loop goes on from there), or an apex index.
        """
        out = None
        for _ in range(20):
            cval = r[d:]
            size = float(np.abs(cval).max(initial=0.0))
            if size < 1e-14:
                break
            step = _kkt_step(C, -cval)
            t, norm = 1.0, float(np.linalg.norm(cval))
            while t > 0.05:
                trial = kkt(gm + t * step, None, True)
                if isinstance(trial, int):
                    return trial
                if np.linalg.norm(trial[0][d:]) < (1.0 - 1e-4 * t) * norm:
                    break
                t *= 0.5
            else:
                break
            gm, out = gm + t * step, trial
            r, C = trial[0], trial[1]
        return gm, (out if out is not None else kkt(gm, None, True))

    def _certified(
        self,
        gm: np.ndarray,
        x0: np.ndarray,
        lb: np.ndarray,
        y: np.ndarray,
        released: np.ndarray,
        sliding: np.ndarray,
        lin_active: np.ndarray,
    ) -> bool:
        """Exact primal feasibility and dual signs (scaled units, tolerance 1e-9)."""
        p, tol = self.problem, 1e-9
        x = x0 + self._B @ gm
        tan_norm = np.sqrt(self._agg @ np.where(self._tan, x * x, 0.0))
        if np.any(x[self._ni] - tan_norm < -tol):
            return False
        if lb.size and np.any(self._LN @ gm - lb < -tol):
            return False
        n_rel = int(p.sizes[released].sum()) if released.size else 0
        z = y[:n_rel]
        ylin = y[n_rel : n_rel + lin_active.size]
        yslide = y[n_rel + lin_active.size :]
        if np.any(ylin < -tol) or np.any(yslide < -tol):
            return False
        start = 0
        for i in released:
            zi = z[start : start + p.sizes[i]]
            start += p.sizes[i]
            if zi[0] < float(np.linalg.norm(zi[1:])) - tol:
                return False
        return True

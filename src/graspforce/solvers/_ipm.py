"""A primal-dual interior-point NLP method for ``nonlinear``'s eq. 12 (exact second derivatives).

The NLP, in the null-space coordinates gamma (d = m - 6 of them) and scaled units:

    minimise    f(gamma) = gamma^T Q gamma + 2 q^T gamma
    subject to  h(gamma) = [c(gamma); L gamma - l] >= 0,
                c_i = x_n,i - sqrt(||x_tan,i||^2 + eps^2),   x = x0 + B gamma

(c_i the smoothed friction cone of contact i, concave; L gamma >= l the torque / normal-force
rows).  It is convex (f convex, every h_j concave), which is why a Newton-type NLP method
converges here from any start, gamma = 0 included.

Method: the primal-dual interior-point method for convex inequality-constrained problems
(Boyd & Vandenberghe 2004, sec. 11.7; fmincon's default ``interior-point`` algorithm is of
this family), in two phases, both from gamma = 0:

  phase 1   minimise t s.t. h(gamma) + t >= 0, from (gamma, t) = (0, max(-h(0)) + 1),
            stopped as soon as t < 0 (a strictly feasible gamma) or at convergence with
            t* >= 0 (no strictly feasible point: the load is infeasible for the smoothed
            constraints, and t* is the least uniform violation)
  phase 2   minimise f s.t. h(gamma) >= 0 from phase 1's point.

Phase 1 is first run on cones smoothed with PHASE1_EPS = 0.1 (> eps): sqrt(r^2 + 0.1^2) >=
sqrt(r^2 + eps^2), so a point strictly inside those is strictly inside the eps-smoothed
ones, and on the rounder cones the Newton steps are not cut short by the curvature near
the apex (where released contacts sit).  Only when that finds no interior point does phase
1 run at eps, and only its verdict (t* >= 0) calls the load infeasible.

Each iteration takes the Newton step on the perturbed KKT system

    grad f - J^T z = 0,        z_j h_j(gamma) = sigma mu,       mu = h^T z / k

with sigma from the affine step's gap reduction (Mehrotra's rule, cubed, with a floor of
0.1 after a short step).  Eliminating dz leaves one d x d positive definite system,

    (H + J^T diag(z / h) J) dgamma = -r_d - J^T (r_c / h),

with the exact Lagrangian Hessian H = 2 Q + sum_i z_i B_t,i^T (I - u_i u_i^T) B_t,i / r_i
(u_i = x_tan,i / r_i, r_i the smoothed radius).  The step length is 0.99 of the largest
step that keeps z > 0 and every constraint h > 0 (exact for the cones: a quadratic in the
step per contact), backtracked until the KKT residual norm decreases.

The loop runs compiled (solvers/_ipm_kernel.py, numba: BLAS products, a LAPACK Cholesky
factorisation), one call per phase; this module sets it up and reads its verdict.

Stopping rule (its own): dual residual ||grad f - J^T z||_inf and gap h^T z below ``tol``
(scaled units); or ``max_iter`` iterations; or a failed line search / factorisation.  The
answer is only a candidate: ``nonlinear`` polishes it on the exact cones and certifies it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..compiling import Target

__all__ = ["COMPILED", "PHASE1_EPS", "ConeNLP", "IPMResult", "interior_point"]


def _dispatchers() -> tuple:
    from ._ipm_kernel import newton_loop  # numba: only when the loop is needed

    return (newton_loop,)


#: the compiled loop (see graspforce.compiling: while numba compiles it in the background,
#: the same loop runs interpreted, ~0.2 s per solve of the paper's cylinder grasp)
COMPILED = Target(
    "nonlinear",
    "nonlinear method's interior-point loop",
    _dispatchers,
    "graspforce.solvers._ipm_kernel:ensure_compiled",
)


def _loop():
    """(the Newton loop to run, None) when compiled (or to be compiled here); else (the same
    loop interpreted, why) while numba compiles it in the background."""
    from . import _ipm_kernel

    if COMPILED.ready():
        return _ipm_kernel.newton_loop, None
    return _ipm_kernel.interpreted_loop(), COMPILED.note() + "; the same loop ran interpreted"


#: the smoothing (scaled units) of the first phase-1 attempt: on cones this much rounder at
#: the apex phase 1 takes longer steps (measured on the paper's cylinder: 5-8 instead of
#: 14-24 iterations); an interior point of them is one of every finer smoothing
PHASE1_EPS = 0.1


@dataclass
class IPMResult:
    """The last iterate: gamma, constraint values s = h(gamma), multipliers z, the verdict.

    ``t``: phase 1's last t (NaN when gamma = 0 was strictly feasible).
    """

    gamma: np.ndarray
    s: np.ndarray
    z: np.ndarray
    iterations: int
    converged: bool
    message: str
    t: float = float("nan")
    #: phase 2 ran: ``gamma`` is strictly feasible for the smoothed constraints
    phase2: bool = False
    #: None: the compiled loop ran; else why it ran interpreted (compiling in the background)
    kernel: str | None = None


class ConeNLP:
    """The data of eq. 12 that do not depend on the load (see the module docstring).

    ``B`` (m, d): x = x0 + B gamma; ``normal`` (n_c,) the normal component's index per
    contact; ``owner`` (m,) the contact of each component; ``Q`` (d, d); ``LN`` (n_l, d).
    """

    def __init__(
        self,
        B: np.ndarray,
        normal: np.ndarray,
        owner: np.ndarray,
        Q: np.ndarray,
        LN: np.ndarray,
    ) -> None:
        m, self.d = B.shape
        self.B = np.ascontiguousarray(B, dtype=float)
        self.Q = Q
        self.Q2 = np.ascontiguousarray(2.0 * Q, dtype=float)
        self.LN = np.ascontiguousarray(LN, dtype=float).reshape(-1, self.d)
        self.nc = normal.size
        self.normal = np.ascontiguousarray(normal, dtype=np.int64)
        tan = np.ones(m, dtype=bool)
        tan[normal] = False
        self.tan_idx = np.nonzero(tan)[0].astype(np.int64)
        self.tan_owner = owner[self.tan_idx]
        # contact i's tangential rows are tan_idx[tan_ptr[i]:tan_ptr[i + 1]] (owner sorted)
        if np.any(np.diff(self.tan_owner) < 0):
            raise ValueError("ConeNLP needs the force components grouped by contact")
        counts = np.bincount(self.tan_owner, minlength=self.nc)
        self.tan_ptr = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
        self.Bt = B[self.tan_idx]  # tangential rows (n_t, d)
        self.Bn = B[normal]  # normal rows (n_c, d)
        # per-contact sums over tangential components as a small dense product (faster
        # than bincount / reduceat at these sizes, and any mix of contact sizes works)
        self.agg = np.zeros((self.nc, self.tan_idx.size))
        self.agg[self.tan_owner, np.arange(self.tan_idx.size)] = 1.0

    def radius(self, x: np.ndarray, eps: float) -> tuple[np.ndarray, np.ndarray]:
        """Tangential parts x_t (n_t,) and smoothed radii r = sqrt(||x_tan||^2 + eps^2)."""
        xt = x[self.tan_idx]
        r2 = self.agg @ (xt * xt) + eps * eps
        return xt, np.sqrt(r2)

    def h(self, gamma: np.ndarray, x0: np.ndarray, lb: np.ndarray, eps: float):
        """Constraint values h (k,), Jacobian J (k, d) and the per-contact (u, r)."""
        x = x0 + self.B @ gamma
        xt, r = self.radius(x, eps)
        u = xt / r[self.tan_owner]
        # dc_i/dgamma = B_n,i - sum_{t in i} u_t B_t
        Jc = self.Bn - self.agg @ (u[:, None] * self.Bt)
        hc = x[self.normal] - r
        if lb.size:
            return np.concatenate([hc, self.LN @ gamma - lb]), np.vstack([Jc, self.LN]), u, r
        return hc, Jc, u, r


def _newton_loop(
    nlp: ConeNLP,
    gamma: np.ndarray,
    t: float | None,
    z: np.ndarray,
    x0: np.ndarray,
    q: np.ndarray,
    lb: np.ndarray,
    eps: float,
    tol: float,
    max_iter: int,
    loop=None,
) -> tuple[np.ndarray, float | None, np.ndarray, int, str]:
    """The feasible primal-dual method (Boyd & Vandenberghe 2004, sec. 11.7) from a strictly
    feasible point, run by the compiled loop of solvers/_ipm_kernel.py (``loop``: the one
    :func:`_loop` picks; interpreted while numba compiles it in the background).

    Phase 1 (``t`` a float): minimise t s.t. h(gamma) + t >= 0, stopped as soon as t < 0
    (gamma is then strictly feasible) or at convergence (t* >= 0: no interior point).
    Phase 2 (``t`` None): minimise f s.t. h(gamma) >= 0.
    Returns (gamma, t, z, iterations, message), message "feasible" / "converged" /
    "iteration limit" / "line search failed" / "singular Newton system".
    """
    # imported here: numba loads only when method="nonlinear" runs (import graspforce stays
    # light, tests/solvers/test_registry.py)
    from ._ipm_kernel import CODES

    loop = _loop()[0] if loop is None else loop
    phase1 = t is not None
    g, t_end, z, iters, code = loop(
        nlp.B, np.ascontiguousarray(x0, dtype=float), nlp.normal, nlp.tan_ptr, nlp.tan_idx,
        nlp.LN, np.ascontiguousarray(lb, dtype=float), nlp.Q2, 2.0 * q,
        np.ascontiguousarray(gamma, dtype=float), float(t) if phase1 else 0.0, phase1,
        np.ascontiguousarray(z, dtype=float), float(eps), float(tol), int(max_iter),
    )  # fmt: skip
    return g[: nlp.d], (float(t_end) if phase1 else None), z, int(iters), CODES[code]


def _phase1(
    nlp: ConeNLP,
    x0: np.ndarray,
    q: np.ndarray,
    lb: np.ndarray,
    eps: float,
    tol: float,
    max_iter: int,
    loop=None,
) -> tuple[np.ndarray | None, float, np.ndarray, int, str]:
    """Phase 1 at smoothing ``eps`` from gamma = 0: (strictly feasible gamma or None, the
    last t, z, iterations, the verdict when None: "infeasible" or "phase 1: ...")."""
    k = nlp.nc + lb.size
    h0 = nlp.h(np.zeros(nlp.d), x0, lb, eps)[0]
    t0 = float(max(0.0, -h0.min())) + 1.0
    gamma, t_end, z, iters, msg = _newton_loop(
        nlp, np.zeros(nlp.d), t0, np.full(k, 1.0 / k), x0, q, lb, eps, tol, max_iter, loop
    )
    if msg == "feasible" or (msg == "converged" and t_end < 0.0):
        return gamma, t_end, z, iters, msg
    return None, t_end, z, iters, "infeasible" if msg == "converged" else f"phase 1: {msg}"


def interior_point(
    nlp: ConeNLP,
    x0: np.ndarray,
    q: np.ndarray,
    lb: np.ndarray,
    eps: float,
    *,
    tol: float = 1e-10,
    max_iter: int = 100,
) -> IPMResult:
    """Phase 1 from gamma = 0, then phase 2 from its strictly feasible point (see module).

    ``converged`` True with message "converged": a KKT point of the smoothed NLP (dual
    residual and gap h^T z below ``tol``); message "infeasible": phase 1 converged with
    t* > 0 (``t`` then holds t*, the least uniform violation, scaled units).  ``kernel``
    says when the loop ran interpreted (numba compiling it in the background).
    """
    loop, note = _loop()
    k = nlp.nc + lb.size
    gamma = np.zeros(nlp.d)
    iters = 0
    t_end = float("nan")
    if not np.all(nlp.h(gamma, x0, lb, eps)[0] > 0.0):
        # phase 1 on the coarser cones first (module docstring): their feasible set lies
        # inside the eps-smoothed one, so their strictly feasible point is one for eps too
        start = None
        if PHASE1_EPS > eps:
            start, t_end, _, iters, _ = _phase1(nlp, x0, q, lb, PHASE1_EPS, tol, max_iter, loop)
            if start is not None and not np.all(nlp.h(start, x0, lb, eps)[0] > 0.0):
                start = None  # (cannot happen in exact arithmetic; rounding: decide at eps)
        if start is None:  # the coarse cones hold no interior point: phase 1 at eps decides
            start, t_end, z, it1, bad = _phase1(nlp, x0, q, lb, eps, tol, max_iter, loop)
            iters += it1
            if start is None:
                return IPMResult(gamma, np.zeros(k), z, iters, False, bad, t_end, False, note)
        gamma = start
    gamma, _, z, it2, msg = _newton_loop(
        nlp, gamma, None, np.full(k, 1.0), x0, q, lb, eps, tol, max_iter, loop
    )
    hv = nlp.h(gamma, x0, lb, eps)[0]
    return IPMResult(gamma, hv, z, iters + it2, msg == "converged", msg, t_end, True, note)

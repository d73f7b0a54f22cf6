"""The compiled Newton loop of solvers/_ipm.py (numba): one call per phase, no Python per iteration.

The algorithm is the one :mod:`._ipm`'s docstring describes (Boyd & Vandenberghe 2004, sec.
11.7, Mehrotra's centring rule): this module only moves its loop into compiled code, because
at the sizes of the paper's grasps (d <= 54) a numpy iteration was ~0.2 ms of Python call
overhead around ~0.02 ms of arithmetic.  Dense products use BLAS (numba's ``np.dot``), the
factorisation the compiled code's one Cholesky (:mod:`._cholesky`).

Data layout (all float64 C-contiguous, int64 indices): ``B`` (m, d) with x = x0 + B gamma;
contact i's normal component is row ``normal[i]`` and its tangential components are rows
``tidx[tptr[i]:tptr[i+1]]``; ``LN`` (n_l, d) and ``lb`` the linear rows LN gamma >= lb; ``Q2``
= 2 Q and ``q2`` = 2 q (phase 2's gradient 2 Q gamma + 2 q).  Phase 1 (``phase1`` True) adds
the variable t as the last of n = d + 1 unknowns: h(gamma) + t >= 0, minimise t.
"""

from __future__ import annotations

import math
import sys
import threading
import types
from functools import cache

import numpy as np
from numba import njit

from .. import numba_cache
from . import _cholesky

# before the first @njit: this file's numba cache follows the files its machine code links
numba_cache.depends_on(__file__, _cholesky.__file__)

__all__ = ["CODES", "ensure_compiled", "interpreted_loop", "newton_loop"]

#: the kernel's return codes, as the messages of solvers/_ipm.py
CODES = ("converged", "feasible", "iteration limit", "line search failed", "singular Newton system")
_CONVERGED, _FEASIBLE, _LIMIT, _LINE_SEARCH, _SINGULAR = range(5)


@njit(cache=True)
def _evaluate(B, x0, normal, tptr, tidx, LN, lb, gamma, t, phase1, eps, Q2, q2, z, J, hv, u, r):
    """h (into hv), its Jacobian's cone rows (into J), u, r; returns the dual residual r_d.

    J's linear rows and phase 1's column of ones are constant and written by the caller.
    """
    nc, d = normal.size, B.shape[1]
    x = x0 + np.dot(B, gamma[:d])
    shift = t if phase1 else 0.0
    for i in range(nc):
        s = eps * eps
        for j in range(tptr[i], tptr[i + 1]):
            s += x[tidx[j]] * x[tidx[j]]
        ri = math.sqrt(s)
        r[i] = ri
        hv[i] = x[normal[i]] - ri + shift
        row = B[normal[i]]
        for c in range(d):
            J[i, c] = row[c]
        for j in range(tptr[i], tptr[i + 1]):
            uj = x[tidx[j]] / ri
            u[j] = uj
            bt = B[tidx[j]]
            for c in range(d):
                J[i, c] -= uj * bt[c]
    if lb.size:
        hl = np.dot(LN, gamma[:d]) - lb
        for j in range(lb.size):
            hv[nc + j] = hl[j] + shift
    rd = -np.dot(J.T, z)
    if phase1:
        rd[d] += 1.0
    else:
        rd += np.dot(Q2, gamma) + q2
    return rd


@njit(cache=True)
def _hessian(B, normal, tptr, tidx, zc, u, r, n, phase1, Q2):
    """sum_i z_i B_t,i^T (I - u_i u_i^T) B_t,i / r_i (+ 2 Q in phase 2), as an (n, n) array."""
    nc, d = normal.size, B.shape[1]
    nt = tidx.size
    W = np.empty((nt, d))
    V = np.zeros((nc, d))
    for i in range(nc):
        w = math.sqrt(max(zc[i], 0.0) / r[i])
        for j in range(tptr[i], tptr[i + 1]):
            bt = B[tidx[j]]
            for c in range(d):
                W[j, c] = w * bt[c]
                V[i, c] += w * u[j] * bt[c]
    H = np.zeros((n, n))
    H[:d, :d] = np.dot(W.T, W) - np.dot(V.T, V)
    if not phase1:
        H[:d, :d] += Q2
    return H


@njit(cache=True)
def _direction(L, J, hv, z, rd, target):
    """(dv, dz) for the centring target sigma mu (solvers/_ipm.py's _direction); L the factor
    of the Newton matrix in :func:`._cholesky.factor`'s storage."""
    rc = z * hv - target
    dv = -rd - np.dot(J.T, rc / hv)
    _cholesky.resolve(L, dv.size, dv, dv)
    dz = -(rc + z * np.dot(J, dv)) / hv
    return dv, dz


@njit(cache=True)
def _max_step(v, dv):
    """The largest a (capped at 1e300) with v + a dv >= 0 for v > 0."""
    a = 1e300
    for j in range(v.size):
        if dv[j] < 0.0:
            a = min(a, -v[j] / dv[j])
    return a


@njit(cache=True)
def _cone_step(B, x0, normal, tptr, tidx, gamma, dg, shift, dshift, eps):
    """The largest a keeping every smoothed cone >= 0 along gamma + a dg (exact: a quadratic
    per contact, in the cancellation-free form of solvers/_ipm.py's ConeNLP.max_step)."""
    d = B.shape[1]
    x = x0 + np.dot(B, gamma[:d])
    dx = np.dot(B, dg[:d])
    a = np.inf
    for i in range(normal.size):
        n, dn = x[normal[i]] + shift, dx[normal[i]] + dshift
        A = dn * dn
        Bc = n * dn
        C = n * n - eps * eps
        for j in range(tptr[i], tptr[i + 1]):
            w, dw = x[tidx[j]], dx[tidx[j]]
            A -= dw * dw
            Bc -= w * dw
            C -= w * w
        disc = Bc * Bc - A * C
        den = math.sqrt(max(disc, 0.0)) - Bc
        if disc >= 0.0 and den > 0.0:
            a = min(a, C / den)
    return a


@njit(cache=True)
def newton_loop(B, x0, normal, tptr, tidx, LN, lb, Q2, q2, gamma, t, phase1, z, eps, tol, max_iter):
    """The primal-dual loop of solvers/_ipm.py from a strictly feasible (gamma, t), z > 0.

    Returns (gamma (n,), t, z, iterations, code): code indexes :data:`CODES`.
    """
    nc, d = normal.size, B.shape[1]
    nl = lb.size
    k = nc + nl
    n = d + 1 if phase1 else d
    g = np.zeros(n)
    g[:d] = gamma
    if phase1:
        g[d] = t
    J = np.zeros((k, n))
    J[nc:, :d] = LN
    if phase1:
        J[:, d] = 1.0
    hv = np.empty(k)
    u = np.empty(tidx.size)
    r = np.empty(nc)
    rd = _evaluate(B, x0, normal, tptr, tidx, LN, lb, g, t, phase1, eps, Q2, q2, z, J, hv, u, r)
    Jt, hvt, ut, rt = J.copy(), np.empty(k), np.empty(tidx.size), np.empty(nc)
    a_prev = 0.0
    for it in range(1, max_iter + 1):
        if phase1 and t < 0.0:
            return g, t, z, it - 1, _FEASIBLE
        gap = np.dot(hv, z)
        if np.abs(rd).max() <= tol and gap <= tol:
            return g, t, z, it - 1, _CONVERGED
        M = _hessian(B, normal, tptr, tidx, z[:nc], u, r, n, phase1, Q2)
        Js = J * np.sqrt(z / hv).reshape(k, 1)
        M += np.dot(Js.T, Js)
        L = M  # factored in place, + 1e-12 I
        if not _cholesky.factor(L, n, 1e-12) or not np.all(np.isfinite(L)):
            return g, t, z, it - 1, _SINGULAR
        # Mehrotra's centring: sigma from the affine step's gap reduction
        dv, dz = _direction(L, J, hv, z, rd, 0.0)
        Jdv = np.dot(J, dv)
        a = min(1.0, _max_step(z, dz))
        lin = hv + a * Jdv
        a = min(a, _max_step(hv, Jdv))
        sigma = min(1.0, (max(np.dot(lin, z + a * dz), 0.0) / gap) ** 3) if gap > 0 else 0.0
        target = (max(sigma, 0.1) if a_prev < 0.5 else sigma) * gap / k
        dv, dz = _direction(L, J, hv, z, rd, target)
        Jdv = np.dot(J, dv)
        rc0 = z * hv - target
        norm0 = math.hypot(np.linalg.norm(rd), np.linalg.norm(rc0))
        shift, dshift = (t, dv[d]) if phase1 else (0.0, 0.0)
        a_h = _cone_step(B, x0, normal, tptr, tidx, g, dv, shift, dshift, eps)
        if nl:
            a_h = min(a_h, _max_step(hv[nc:], Jdv[nc:]))
        a = min(1.0, 0.99 * _max_step(z, dz), 0.99 * a_h)
        while True:  # backtracking: stay strictly feasible, then decrease the residual
            g_try = g + a * dv
            t_try = g_try[d] if phase1 else 0.0
            z_try = z + a * dz
            rd_try = _evaluate(
                B, x0, normal, tptr, tidx, LN, lb, g_try, t_try, phase1, eps, Q2, q2, z_try,
                Jt, hvt, ut, rt,
            )  # fmt: skip
            if np.all(hvt > 0.0):
                rc = z_try * hvt - target
                norm = math.hypot(np.linalg.norm(rd_try), np.linalg.norm(rc))
                if norm <= (1.0 - 0.01 * a) * norm0:
                    break
            a *= 0.5
            if a < 1e-10:
                return g, t, z, it, _LINE_SEARCH
        g, t, z, rd = g_try, t_try, z_try, rd_try
        J, Jt = Jt, J
        hv, hvt = hvt, hv
        u, ut = ut, u
        r, rt = rt, r
        a_prev = a
    return g, t, z, max_iter, _LIMIT


@cache
def interpreted_loop():
    """:func:`newton_loop` as plain Python (the same source, numpy for numba's arithmetic),
    for the time numba compiles it in the background (graspforce.compiling): ~10x slower,
    ~0.2 s per solve of the paper's cylinder grasp.  Floating-point warnings are silenced,
    as compiled code raises none (every division is guarded by the loop's own tests)."""
    scope = dict(globals())
    for name, obj in globals().items():
        py = getattr(obj, "py_func", None)  # a numba dispatcher's Python function
        if py is not None:
            scope[name] = types.FunctionType(py.__code__, scope, name, py.__defaults__)
    # the shared Cholesky interpreted: its factor by LAPACK (the same storage; the Python
    # triple loop would cost ~20 ms per iteration on the cylinder), its solve as written
    scope["_cholesky"] = types.SimpleNamespace(
        factor=_cholesky.factor_numpy, resolve=_cholesky.resolve.py_func
    )
    loop = scope["newton_loop"]

    def run(*args):
        with np.errstate(all="ignore"):
            return loop(*args)

    return run


#: seconds the first load of the compiled loop may take before a notice is printed (loading
#: numba's on-disk cache takes well under that; compiling it, after an install, ~10-30 s)
NOTICE_AFTER = 3.0
_ready = False


def ensure_compiled(stream=None) -> float:
    """Compile (or load from numba's cache) :func:`newton_loop` now; seconds taken.

    Called when a ``nonlinear`` solver is set up, so no solve pays for it (loading the
    cached compile takes ~0.3-1.2 s).  When it takes longer
    than :data:`NOTICE_AFTER` s (a compile, once per install: ``cache=True``), one line
    on stderr says so.  Runs once per process.
    """
    global _ready
    if _ready:
        return 0.0
    import time

    out = sys.stderr if stream is None else stream
    timer = threading.Timer(
        NOTICE_AFTER,
        lambda: print(
            "graspforce: compiling the nonlinear method's interior-point loop (numba, first "
            "use after an install; cached afterwards)",
            file=out,
            flush=True,
        ),
    )
    timer.daemon = True
    start = time.perf_counter()
    timer.start()
    try:
        # one contact (hard), one null-space direction, no linear rows: every phase-1 and
        # phase-2 path has the same types, so this compiles the loop for every problem
        B = np.array([[1.0], [0.5], [0.25]])
        args = (B, np.array([1.0, 0.0, 0.0]), np.array([0], dtype=np.int64),
                np.array([0, 2], dtype=np.int64), np.array([1, 2], dtype=np.int64),
                np.zeros((0, 1)), np.zeros(0), np.eye(1) * 2.0, np.zeros(1))  # fmt: skip
        newton_loop(*args, np.zeros(1), 1.0, True, np.ones(1), 1e-3, 1e-8, 50)
        newton_loop(*args, np.zeros(1), 0.0, False, np.ones(1), 1e-3, 1e-8, 50)
    finally:
        timer.cancel()
    _ready = True
    return time.perf_counter() - start

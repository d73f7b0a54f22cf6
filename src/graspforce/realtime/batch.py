"""``gf.solve_many``: many different grasps, one load each (or one for all), in compiled code.

For a list of :class:`~graspforce.Grasp` objects the whole per-grasp work runs in one numba
call, parallel over the machine's cores (``prange``): the grasp matrix G (6, m) from the
contact positions and frames (G_i = [R_i; [p_i - c]x R_i], plus the normal as the moment
column of a soft contact), its SVD (rank r, the orthonormal equilibrium rows E = V_r^T,
beta = -S_r^-1 U_r^T g, the range test U_perp^T g = 0, G^+ = V_r S_r^-1 U_r^T), the cones, and
the cold-started dual Newton solve of :mod:`graspforce.realtime.kernel` with its exact
Farkas certificates and its compiled exact-constraint check: the answer ``ForceProblem(grasp)``
gets from ``socp`` (objective ||lambda||^2, no torque limits, f_min = 0, mu as given).
A member whose fast path fails (no convergence, check failed, undecided) is solved again by
``socp`` (counted in ``fallback``).  :class:`~graspforce.ForceProblem` members (torque
limits, f_min, friction safety, torsion weights) are solved one by one by a
:class:`RealtimeSolver` (exact, but with its Python set-up per problem).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numba import njit, prange

from ..checks import check_matrix, check_vector
from ..errors import DimensionError, InputError
from ..grasp import Grasp
from ..problem import ForceProblem, Solution
from . import kernel as K
from .solver import kernel_tolerances

__all__ = ["BatchResult", "solve_many"]

_STATUS = np.array(
    ["optimal", "infeasible", "infeasible", "max_iterations", "numerical_error", "", ""],
    dtype=object,
)
_FINAL = (K.OPTIMAL, K.INFEASIBLE, K.OUTSIDE_RANGE)
#: rank cut of the SVD of G (relative to the largest singular value), as RealtimeSolver
_RANK_TOL = 1e-10
MAX_ITER = 60


@dataclass
class BatchResult:
    """Answers of :func:`solve_many`, one entry per grasp (in input order).

    status : (n,) status strings as in :class:`Solution`; objective : (n,) ||lambda||^2
    [N^2] (NaN without an answer); forces : list of (m_i,) stacked contact forces in contact
    frames [N, N m] (NaN without an answer); iterations : (n,) Newton iterations;
    fallback : (n,) True where the member was solved again by ``socp``.
    """

    status: np.ndarray
    objective: np.ndarray
    forces: list[np.ndarray]
    iterations: np.ndarray
    fallback: np.ndarray
    problems: list = field(repr=False)
    wrenches: np.ndarray = field(repr=False)

    @property
    def found(self) -> np.ndarray:
        return self.status == "optimal"

    def solutions(self) -> list[Solution]:
        """One :class:`Solution` per member (ForceProblems built here for Grasp members)."""
        out = []
        for i, item in enumerate(self.problems):
            p = item if isinstance(item, ForceProblem) else ForceProblem(item)
            lam = self.forces[i]
            out.append(
                Solution(
                    p,
                    self.wrenches[i].copy(),
                    lam.copy(),
                    str(self.status[i]),
                    "realtime",
                    objective=float(self.objective[i]),
                    iterations=int(self.iterations[i]),
                    info={"fallback": bool(self.fallback[i]), "batch": True},
                )
            )
        return out


def _wrenches(wrenches: object, n: int) -> np.ndarray:
    """(n, 6) loads from one 6-vector (for every grasp) or an (n, 6) array."""
    try:
        one = np.ndim(wrenches) == 1
    except ValueError:  # ragged nesting
        one = False
    if one:
        g = check_vector("wrench (6 numbers [N, N m])", wrenches, 6)
        return np.ascontiguousarray(np.broadcast_to(g, (n, 6)))
    gs = check_matrix("wrenches (one 6-vector, or n x 6 [N, N m])", wrenches, (None, 6))
    if gs.shape[0] != n:
        raise DimensionError(f"wrenches has {gs.shape[0]} rows for {n} grasps")
    return np.ascontiguousarray(gs)


def _gather(grasps: list[Grasp]):
    """Flat contact arrays of the grasps: positions, frames, mu, kind, torsion, starts."""
    nct = sum(len(g.contacts) for g in grasps)
    pos = np.empty((nct, 3))
    frames = np.empty((nct, 3, 3))
    mu = np.empty(nct)
    kind = np.empty(nct, dtype=np.int64)
    tors = np.zeros(nct)
    centers = np.empty((len(grasps), 3))
    start = np.empty(len(grasps) + 1, dtype=np.int64)
    j = 0
    for i, g in enumerate(grasps):
        start[i] = j
        centers[i] = g.center
        for c in g.contacts:
            pos[j] = c.position
            frames[j] = c.frame
            mu[j] = c.mu
            if c.model == "soft":
                kind[j] = 1
                tors[j] = c.torsion
            else:
                kind[j] = 0
            j += 1
    start[-1] = j
    return pos, frames, mu, kind, tors, centers, start


def _templates(kind: np.ndarray, start: np.ndarray):
    """Header templates per (nc, m, r): section bounds from :func:`kernel.layout`.

    Returns (key index per grasp and rank -> row of ``tab``, ``tab``): tab rows are the
    concatenated cf, wf, wi bounds for one (nc, m, r), so the compiled code never sizes a
    section itself.
    """
    nc = np.diff(start)
    sizes = np.add.reduceat(np.where(kind == 1, 4, 3), start[:-1]) if kind.size else nc
    keys = {}
    rows = []
    index = np.empty((nc.size, 7), dtype=np.int64)
    for i, (a, b) in enumerate(zip(nc, sizes)):
        key = (int(a), int(b))
        if key not in keys:
            keys[key] = len(rows)
            for r in range(7):
                cf, wf, wi = K.layout(key[0], key[1], max(r, 1), 0, 0)
                rows.append(np.concatenate([K.bounds(cf), K.bounds(wf), K.bounds(wi)]))
        index[i] = keys[key] + np.arange(7)
    return index, np.array(rows, dtype=np.int64), sizes


@njit(cache=True)
def _grasp_matrix(pos, frames, kind, center, lo, hi, m):
    """G (6, m) of contacts lo..hi-1 about center."""
    G = np.zeros((6, m))
    o = 0
    for c in range(lo, hi):
        R = frames[c]
        px = pos[c, 0] - center[0]
        py = pos[c, 1] - center[1]
        pz = pos[c, 2] - center[2]
        for a in range(3):
            G[0, o + a] = R[0, a]
            G[1, o + a] = R[1, a]
            G[2, o + a] = R[2, a]
            G[3, o + a] = py * R[2, a] - pz * R[1, a]  # (p - c) x R[:, a]
            G[4, o + a] = pz * R[0, a] - px * R[2, a]
            G[5, o + a] = px * R[1, a] - py * R[0, a]
        if kind[c] == 1:
            G[3, o + 3] = R[0, 0]
            G[4, o + 3] = R[1, 0]
            G[5, o + 3] = R[2, 0]
            o += 4
        else:
            o += 3
    return G


# numba caches this function with kernel.solve_one compiled into it, keyed on THIS file's
# timestamp only: after a change of kernel.py alone an existing checkout's cache
# (realtime/__pycache__/batch.*.nbi/.nbc) is stale and must be deleted (a fresh install or
# clone has none).
@njit(cache=True)
def _solve_member(i, pos, frames, mu, kind, tors, centers, start, sizes, index, tab, gs,
                  tols, maxit, lam):  # fmt: skip
    """Set up and solve member i; returns (status, iterations, objective)."""
    lo, hi = start[i], start[i + 1]
    nc, m = hi - lo, sizes[i]
    G = _grasp_matrix(pos, frames, kind, centers[i], lo, hi, m)
    u, s, vt = np.linalg.svd(G)
    r = 0
    for a in range(s.size):
        if s[a] > _RANK_TOL * max(s[0], 1e-300):
            r += 1
    bnd = tab[index[i, r]]
    ncf, nwf = K._NCF + 1, K._NWF + 1
    bc, bw, bi = bnd[:ncf], bnd[ncf : ncf + nwf], bnd[ncf + nwf :]
    ci = np.empty(K._H + 2 * nc + bnd.size, dtype=np.int64)
    ci[0], ci[1], ci[2], ci[3], ci[4], ci[5], ci[6] = nc, m, r, 0, 0, r, 0
    o = 0
    for c in range(nc):
        ci[K._H + c] = kind[lo + c]
        ci[K._H + nc + c] = o
        o += 3 + kind[lo + c]
    ci[K._H + 2 * nc :] = bnd
    cf = np.zeros(bc[-1])
    A = cf[bc[K.CF.A] : bc[K.CF.A + 1]].reshape((r, m))
    AT = cf[bc[K.CF.AT] : bc[K.CF.AT + 1]].reshape((m, r))
    S = cf[bc[K.CF.S] : bc[K.CF.S + 1]].reshape((r, 6))
    Up = cf[bc[K.CF.UP] : bc[K.CF.UP + 1]].reshape((6 - r, 6))
    P = cf[bc[K.CF.PINV] : bc[K.CF.PINV + 1]].reshape((m, 6))
    for a in range(r):
        for j in range(m):
            A[a, j] = vt[a, j]
            AT[j, a] = vt[a, j]
        for j in range(6):
            S[a, j] = u[j, a] / s[a]
    for a in range(6 - r):
        for j in range(6):
            Up[a, j] = u[j, r + a]
    for j in range(m):
        for b in range(6):
            acc = 0.0
            for a in range(r):
                acc += vt[a, j] * u[b, a] / s[a]
            P[j, b] = acc
    cf[bc[K.CF.G] : bc[K.CF.G + 1]] = G.ravel()
    cf[bc[K.CF.WINV] : bc[K.CF.WINV + 1]] = 1.0
    cf[bc[K.CF.TOLS] : bc[K.CF.TOLS + 1]] = tols
    mus = cf[bc[K.CF.MU] : bc[K.CF.MU + 1]]
    d3 = cf[bc[K.CF.D3] : bc[K.CF.D3 + 1]]
    tinv = cf[bc[K.CF.TINV] : bc[K.CF.TINV + 1]]
    for c in range(nc):
        mus[c] = mu[lo + c]
        if kind[lo + c] == 1:
            tinv[c] = 1.0 / tors[lo + c]
            d3[c] = tinv[c]  # torsion weight 1
    wf = np.zeros(bw[-1])
    wi = np.zeros(bi[-1], dtype=np.int64)
    info = np.zeros(4)
    code = K.solve_one(gs[i], cf, ci, wf, wi, lam, maxit, info)
    return code, int(info[0]), info[2]


@njit(cache=True, parallel=True)
def _solve_grasps(pos, frames, mu, kind, tors, centers, start, sizes, index, tab, gs, tols,
                  maxit, lam_start, lams, codes, iters, objs):  # fmt: skip
    """Every member, in parallel over the cores (each member's buffers are its own)."""
    for i in prange(start.size - 1):
        lam = lams[lam_start[i] : lam_start[i + 1]]
        code, it, obj = _solve_member(
            i, pos, frames, mu, kind, tors, centers, start, sizes, index, tab, gs, tols,
            maxit, lam,
        )  # fmt: skip
        codes[i] = code
        iters[i] = it
        objs[i] = obj


def solve_many(
    grasps_or_problems: object, wrenches: object, method: str = "realtime", max_iter: int = MAX_ITER
) -> BatchResult:
    """Solve one load per grasp (``wrenches`` (n, 6)) or one load for all (``(6,)``).

    ``grasps_or_problems``: a sequence of :class:`Grasp` (compiled set-up and solve, parallel)
    and/or :class:`ForceProblem` (solved one by one).  ``method="realtime"`` (the default) is
    the dual Newton kernel; any other method name solves each member with ``gf.solve``.
    """
    from ..solvers import get_solver, methods

    try:
        items = None if isinstance(grasps_or_problems, Grasp) else list(grasps_or_problems)
    except TypeError:
        items = None
    if not items:
        raise InputError("grasps_or_problems must be a non-empty sequence of Grasp/ForceProblem")
    for i, it in enumerate(items):
        if not isinstance(it, Grasp | ForceProblem):
            raise InputError(
                f"member {i} must be a graspforce.Grasp or ForceProblem, got {type(it).__name__}"
            )
    if method not in methods():
        raise InputError(f"unknown method {method!r}; available: {', '.join(methods())}")
    n = len(items)
    gs = _wrenches(wrenches, n)
    status = np.empty(n, dtype=object)
    objective = np.full(n, np.nan)
    iterations = np.zeros(n, dtype=np.int64)
    fallback = np.zeros(n, dtype=bool)
    forces: list[np.ndarray] = [None] * n  # type: ignore[list-item]
    fast = (
        [i for i, it in enumerate(items) if isinstance(it, Grasp)] if method == "realtime" else []
    )
    if fast:
        _fast_path(items, fast, gs, max_iter, status, objective, iterations, forces)
    for i in range(n):
        if status[i] is not None:
            continue
        p = items[i] if isinstance(items[i], ForceProblem) else ForceProblem(items[i])
        redo = method == "realtime" and isinstance(items[i], Grasp)
        name = "socp" if redo else method
        sol = get_solver(p, name).solve(gs[i])
        fallback[i] = redo or bool(sol.info.get("fallback", False))
        status[i] = sol.status
        objective[i] = sol.objective if sol.found else np.nan
        iterations[i] = sol.iterations
        forces[i] = sol.lam.copy() if sol.found else np.full(p.n_vars, np.nan)
    return BatchResult(status.astype(str), objective, forces, iterations, fallback, items, gs)


def _fast_path(items, fast, gs, max_iter, status, objective, iterations, forces) -> None:
    """The compiled set-up and solve of the Grasp members (status None where it failed)."""
    grasps = [items[i] for i in fast]
    pos, frames, mu, kind, tors, centers, start = _gather(grasps)
    index, tab, sizes = _templates(kind, start)
    lam_start = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
    lams = np.full(lam_start[-1], np.nan)
    k = len(grasps)
    codes = np.zeros(k, dtype=np.int64)
    its = np.zeros(k, dtype=np.int64)
    objs = np.full(k, np.nan)
    tols = kernel_tolerances()
    _solve_grasps(
        pos, frames, mu, kind, tors, centers, start, sizes.astype(np.int64), index, tab,
        np.ascontiguousarray(gs[fast]), tols, int(max_iter), lam_start, lams, codes, its, objs,
    )  # fmt: skip
    for a, i in enumerate(fast):
        code = int(codes[a])
        if code not in _FINAL:
            continue  # the socp fallback decides
        status[i] = _STATUS[code]
        iterations[i] = its[a]
        lam = lams[lam_start[a] : lam_start[a + 1]]
        if code == K.OPTIMAL:
            objective[i] = objs[a]
            forces[i] = lam.copy()
        else:
            forces[i] = np.full(lam.size, np.nan)

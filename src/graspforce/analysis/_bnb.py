"""Certified min of a support function over the unit sphere of R^6, by branch and bound.

epsilon = min_{|u|=1} h(u) with h the support function of a convex set W containing the
origin (h >= 0, convex, positively homogeneous).  The sphere is covered by the 64 orthant
cones cone{s_1 e_1, ..., s_6 e_6}; a cone spanned by unit vectors u_1..u_6 (columns of U)
has the LOWER bound

    min_{unit u in cone} h(u)  >=  min_{sigma in simplex} h(U sigma)          (*)

because every unit u in the cone is u = v/|v| with v = U sigma, |v| <= 1, and
h(u) = h(v)/|v| >= h(v).  (*) is a small convex program (an SOCP for exact cones, an LP for
polyhedral ones; Clarabel).  h at the cone's normalised centre is an UPPER bound.  Cones are
split at the normalised midpoint of their widest edge, lowest lower bound first, until
upper - min(lower bounds) <= rtol * upper.
"""

from __future__ import annotations

import heapq

import clarabel
import numpy as np
from scipy import sparse

from ..core.conic_form import settings, solve_clarabel
from .wrench_space import WrenchSpace

__all__ = ["minimise_support"]


class _SimplexBound:
    """min over sigma in the simplex of h_W(U sigma): one Clarabel program, set up once
    (every entry that depends on U kept structural) and updated per cone."""

    def __init__(self, ws: WrenchSpace):
        self.ws = ws
        nc = len(ws.blocks)
        self.n = n = 6 + (nc if ws.norm == "Linf" else 1)
        b, cones = [[1.0], np.zeros(n)], [clarabel.ZeroConeT(1), clarabel.NonnegativeConeT(n)]
        for i, Bi in enumerate(ws.blocks):
            k = ws.vertices[i].shape[1] if ws.vertices is not None else Bi.shape[1]
            b.append(np.zeros(k))
            cones.append(
                clarabel.NonnegativeConeT(k)
                if ws.vertices is not None
                else clarabel.SecondOrderConeT(k)
            )
        self.b = np.concatenate(b)
        # the U-dependent rows are S U for one constant S (contact rows stacked): precompute
        self._S = self._dense(np.eye(6))[1 + n :, :6].copy()
        self._template = self._dense(np.zeros((6, 6)))
        dense = self._dense(np.random.default_rng(0).normal(size=(6, 6)))
        self.mask = dense != 0
        A = sparse.csc_matrix(self._dense(np.ones((6, 6))) * 0 + self.mask)
        A.data[:] = dense.T[self.mask.T]
        q = np.zeros(n)
        q[6:] = 1.0
        self.solver = clarabel.DefaultSolver(
            sparse.csc_matrix((n, n)), q, A, self.b, cones, settings()
        )

    def _dense(self, U: np.ndarray) -> np.ndarray:
        ws, n = self.ws, self.n
        rows = [np.r_[np.ones(6), np.zeros(n - 6)][None, :], -np.eye(n)]
        for i, (c, Bi) in enumerate(zip(ws.contacts, ws.blocks)):
            zi = 6 + (i if ws.norm == "Linf" else 0)
            if ws.vertices is not None:  # z_i >= (G_i e_j)^T v for every edge j
                V = ws.vertices[i].T @ U
                blk = np.zeros((V.shape[0], n))
                blk[:, :6] = V
                blk[:, zi] = -1.0
                rows.append(blk)
                continue
            M = Bi.T @ U  # a_i = M sigma, (size, 6)
            d = np.full(M.shape[0] - 1, c.mu)
            if c.model.soft:
                d[2] = c.torsion
            blk = np.zeros((M.shape[0], n))  # (z_i - a_n, d * a_tan) in SOC
            blk[0, :6] = M[0]
            blk[0, zi] = -1.0
            blk[1:, :6] = -d[:, None] * M[1:]
            rows.append(blk)
        return np.vstack(rows)

    def __call__(self, U: np.ndarray) -> float:
        dense = self._template
        dense[1 + self.n :, :6] = self._S @ U
        self.solver.update(A=dense.T[self.mask.T])
        res = solve_clarabel(self.solver)
        if str(res.status).split(".")[-1] not in ("Solved", "AlmostSolved"):
            return 0.0  # no certificate: the weakest possible bound keeps the interval honest
        # the smaller of the primal and dual values: within Clarabel's gap of a dual bound
        return max(0.0, min(float(res.obj_val), float(res.obj_val_dual)))


def _centre_value(ws: WrenchSpace, U: np.ndarray) -> tuple[float, np.ndarray]:
    c = U.sum(axis=1)
    c /= np.linalg.norm(c)
    h, _ = ws.support(c[None, :])
    return float(h[0]), c


def minimise_support(
    ws: WrenchSpace, rtol: float, max_cones: int
) -> tuple[float, float, np.ndarray, int]:
    """(lower, upper, best direction, number of cones bounded) for min_{|u|=1} h_W(u)."""
    heap: list[tuple[float, int, np.ndarray]] = []
    upper, best = np.inf, np.zeros(6)
    count = 0
    bound = _SimplexBound(ws)
    for k in range(64):
        signs = np.array([1.0 if (k >> j) & 1 else -1.0 for j in range(6)])
        U = np.diag(signs)
        lb = bound(U)
        hv, c = _centre_value(ws, U)
        count += 1
        if hv < upper:
            upper, best = hv, c
        heapq.heappush(heap, (lb, count, U))
    while heap and count < max_cones:
        lb, _, U = heap[0]
        if upper - lb <= rtol * upper:
            break
        heapq.heappop(heap)
        if lb >= upper:
            continue
        gram = U.T @ U
        i, j = np.unravel_index(np.argmin(gram + 2 * np.eye(6)), gram.shape)  # widest edge
        mid = U[:, i] + U[:, j]
        mid /= np.linalg.norm(mid)
        for col in (i, j):
            child = U.copy()
            child[:, col] = mid
            clb = max(lb, bound(child))
            hv, c = _centre_value(ws, child)
            count += 1
            if hv < upper:
                upper, best = hv, c
            if clb < upper:
                heapq.heappush(heap, (clb, count, child))
    lower = heap[0][0] if heap else upper
    return min(lower, upper), upper, best, count

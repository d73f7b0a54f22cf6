"""The one dense Cholesky of the compiled code (numba): factor in place, solve, invert the factor.

Used by the real-time kernel (:mod:`graspforce.realtime.kernel`: H_FF of the Newton step and of
the certificate polish), by its batch set-up (:mod:`graspforce.realtime.batch_setup`: the 6 x 6
Gram factors of the Cholesky-QR basis) and by the nonlinear method's interior-point loop
(:mod:`._ipm_kernel`: its Newton system).  It lives in ``solvers``, the lowest layer that
compiles code, so that both ``solvers`` and ``realtime`` can call it (``core`` stays free of
numba).

Storage.  :func:`factor` overwrites the lower triangle of a square array H (n x n used, the
upper triangle untouched) with the factor L of H + delta I = L L^T, except that the diagonal
holds 1 / L_jj: the solves then multiply, where a division's latency on their serial chain had
more than doubled their cost in the real-time kernel.  :func:`resolve` and
:func:`factor_inverse` read that storage.

:func:`factor_numpy` gives :func:`factor`'s storage by LAPACK, for code that runs the compiled
functions' Python source while numba compiles them (:func:`._ipm_kernel.interpreted_loop`):
there the triple loop of :func:`factor` costs ~20 ms at n = 55 (the cylinder's interior-point
system), LAPACK 0.1 ms.

Compiled with ``_nrt=False`` (no allocation, no reference counting: see the real-time kernel's
docstring) and with :data:`FAST`.  Every function takes the used size n explicitly, so a caller
factors the leading n x n block of a preallocated buffer.

A caller in another file links this module's machine code into its own numba cache: it must be
registered with :func:`graspforce.numba_cache.depends_on`, or an edit here leaves the caller's
cache stale.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["FAST", "factor", "factor_inverse", "factor_numpy", "resolve", "solve"]

#: LLVM flags of the arithmetic-heavy loops (dot products, axpys, the Cholesky factor): sums
#: may be reordered and fused (vectorised) and divisions become reciprocal products; no
#: finite-math assumptions, so NaN and infinity tests keep their meaning
FAST = {"reassoc", "contract", "nsz", "arcp"}


@njit(cache=True, _nrt=False, fastmath=FAST)
def factor(H, n, delta):
    """H + delta I = L L^T in place (leading n x n block, lower triangle): L below the
    diagonal and 1 / L_jj on it; False if not positive definite (a pivot <= 0 or NaN)."""
    for i in range(n):
        H[i, i] += delta
    for j in range(n):
        s = H[j, j]
        for kk in range(j):
            s -= H[j, kk] * H[j, kk]
        if not s > 0.0:
            return False
        inv = 1.0 / math.sqrt(s)
        H[j, j] = inv
        for i in range(j + 1, n):
            s2 = H[i, j]
            for kk in range(j):
                s2 -= H[i, kk] * H[j, kk]
            H[i, j] = s2 * inv
    return True


@njit(cache=True, _nrt=False, fastmath=FAST)
def resolve(H, n, rhs, out):
    """out = (L L^T)^-1 rhs with the factor of :func:`factor` in H: L y = rhs by rows, then
    L^T out = y by axpys along L's rows (contiguous, where the column dot products were
    strided).  rhs and out may be the same array."""
    for i in range(n):
        s = rhs[i]
        for kk in range(i):
            s -= H[i, kk] * out[kk]
        out[i] = s * H[i, i]
    for i in range(n - 1, -1, -1):
        v = out[i] * H[i, i]
        out[i] = v
        for kk in range(i):
            out[kk] -= H[i, kk] * v


@njit(cache=True, _nrt=False)
def solve(H, n, delta, rhs, out):
    """out = (H + delta I)^-1 rhs, H factored in place (:func:`factor`); False if not PD."""
    if not factor(H, n, delta):
        return False
    resolve(H, n, rhs, out)
    return True


@njit(cache=True, _nrt=False, fastmath=FAST)
def factor_inverse(H, n, Li):
    """Li = L^-1 (n x n, zeros above the diagonal) from the factor of :func:`factor` in H, by
    forward substitution column by column: Li_jj = 1 / L_jj, Li_ij = -(sum_{j<=k<i} L_ik
    Li_kj) / L_ii."""
    for j in range(n):
        for i in range(j):
            Li[i, j] = 0.0
        Li[j, j] = H[j, j]
        for i in range(j + 1, n):
            s = 0.0
            for kk in range(j, i):
                s -= H[i, kk] * Li[kk, j]
            Li[i, j] = s * H[i, i]


def factor_numpy(H, n, delta):
    """:func:`factor` by LAPACK (``np.linalg.cholesky``), for interpreted runs: the same
    storage in H (L below the diagonal, 1 / L_jj on it, the upper triangle untouched); False
    if not positive definite."""
    A = H[:n, :n]
    try:
        L = np.linalg.cholesky(A + delta * np.eye(n))
    except np.linalg.LinAlgError:
        return False
    d = np.diag(L)
    if not np.all(d > 0.0):  # NaN: LAPACK need not raise
        return False
    low = np.tril_indices(n, -1)
    A[low] = L[low]
    A[np.diag_indices(n)] = 1.0 / d
    return True

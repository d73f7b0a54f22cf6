"""The compiled per-member set-up of ``gf.solve_many``: a grasp's kernel buffers without an SVD.

For member i (a Grasp, or a ForceProblem with its weights, f_min and torque limits) this
fills the buffers of :mod:`graspforce.realtime.kernel` exactly as :class:`RealtimeSolver`
does, except for the basis of the equilibrium rows.

Equilibrium basis by Cholesky-QR twice.  The kernel needs orthonormal rows E (r, m) spanning
range((G W^-1)^T) and S (r, 6) with  G W^-1 x = -g  <=>  E x = -S g  for g in range(G); any
such pair gives the same optimum (a rotation of E and S rotates the dual multipliers only).
With Gs = G W^-1 of full rank 6:  M = Gs Gs^T = L L^T,  E1 = L^-1 Gs (orthonormal up to
eps cond(Gs)^2), then once more  E1 E1^T = L2 L2^T,  E = L2^-1 E1 (orthonormal to round-off
while cond(Gs) < 1e8),  S = L2^-1 L^-1, and the weighted pseudoinverse used to put lambda
exactly on the equilibrium plane is  P = W^-1 E^T S  (G P = I at rank 6; the SVD's
P = W^-1 V_r S_r^-1 U_r^T is the identity on range(G) at lower rank).  Cost O(36 m)
against ~20 us for numba's SVD of a 6 x m matrix.  The first pass also bounds the condition
number: trace(M) ||L^-1||_F^2 lies in [cond^2, 36 cond^2], so when it exceeds 1e12 (cond(Gs)
may exceed 1e6) or m < 6 or a Cholesky pivot fails, the member takes the SVD (rank cut
RANK_RTOL = 1e-9 relative, as RealtimeSolver) instead: rank-deficient grasps (two hard contacts) and
ill-conditioned ones get the SVD's answer, every other grasp rank 6 (which the SVD would
also give, its cut being 1e-9).

Buffers.  One set of cf/wf/wi/ci buffers per chunk of members (sized for the largest member
of the batch), reused: every cf section and the ci header are rewritten per member, wf and
wi zeroed (a cold start) except the warm-start table, which the kernel reads only below its
entry count (wi TAB[0] = 0 here).

Start.  Each member is solved from w = 2 S g (the minimum-norm forces, see _attempt), and
once more from w = 0 when that leaves it undecided or unconverged; the caller hands what is
still open to socp.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .. import numba_cache
from ..core.tolerances import RANK_RTOL
from ..solvers import _cholesky
from . import cones
from . import kernel as K

# before the first @njit: this file's numba cache follows the files its machine code links
numba_cache.depends_on(__file__, K.__file__, cones.__file__, _cholesky.__file__)

__all__ = ["CD", "FILLED", "MF", "MI", "SETUP_FAILED", "solve_chunk"]

#: the cf sections _fill_cf writes for every member (tests compare this with kernel.CF, so a
#: section added to the kernel fails there until it is filled here)
FILLED = ("A", "AT", "BCONST", "S", "UP", "MU", "D3", "FMIN", "TINV", "WINV", "G", "PINV",
          "JT", "TL", "TU", "TOLS")  # fmt: skip

#: columns of the member int table mi (n, 12): type, contacts c0..c1-1, first variable,
#: offsets of G (6, m) in gflat and of J (m, k) in jflat (problems), first joint (rows of
#: tlim), joints k, torque rows q, the first of the member's 6 template rows (rank 1..6),
#: the offset of its q torque rows (q, m) in rflat and the first of them in rb, and 1 when
#: one of its limit rows can never hold (0 <= c < 0)
MI_TYPE, MI_C0, MI_C1, MI_V0, MI_GOFF, MI_JOFF, MI_J0, MI_K, MI_Q, MI_TBASE = range(10)
MI_ROFF, MI_R0, MI_NEVER = 10, 11, 12
MI = 13
#: columns of the member float table mf (n, 4): centre xyz [m], torsion weight
MF_CX, MF_TW = 0, 3
MF = 4
#: columns of the contact table cd (n_contacts, 15): position [m], frame R row-major, mu,
#: 1/mu_t [1/m] (0 for hard), f_min [N]
CD_POS, CD_R, CD_MU, CD_TINV, CD_FMIN = 0, 3, 12, 13, 14
CD = 15
#: member types
GRASP, PROBLEM = 0, 1
#: a member whose set-up found no equilibrium rows (G = 0): the socp fallback decides
SETUP_FAILED = -1
#: trace(M) ||L^-1||_F^2 above this: cond(Gs) may exceed 1e6, use the SVD
_COND2_MAX = 1e12
#: the SVD's rank cut relative to the largest singular value (core.tolerances), as RealtimeSolver
_RANK_TOL = RANK_RTOL
#: flat scratch per chunk: G, Gs, E (6 m each), 1/W (m), then six 6 x 6 blocks (four for
#: the Cholesky-QR, S, Up)
_SMALL = 6 * 36


@njit(cache=True, _nrt=False)
def _grasp_matrix(cd, kind, c0, c1, cx, cy, cz, G):
    """G (6, m) of contacts c0..c1-1 about (cx, cy, cz): G_i = [R_i; [p_i - c]x R_i] (+ n_i)."""
    o = 0
    for c in range(c0, c1):
        px = cd[c, CD_POS] - cx
        py = cd[c, CD_POS + 1] - cy
        pz = cd[c, CD_POS + 2] - cz
        for a in range(3):
            r0 = cd[c, CD_R + a]  # R[0, a]
            r1 = cd[c, CD_R + 3 + a]
            r2 = cd[c, CD_R + 6 + a]
            G[0, o + a] = r0
            G[1, o + a] = r1
            G[2, o + a] = r2
            G[3, o + a] = py * r2 - pz * r1  # (p - c) x R[:, a]
            G[4, o + a] = pz * r0 - px * r2
            G[5, o + a] = px * r1 - py * r0
        if kind[c] == 1:  # soft: the moment about the normal
            for a in range(3):
                G[a, o + 3] = 0.0
                G[3 + a, o + 3] = cd[c, CD_R + 3 * a]
            o += 4
        else:
            o += 3


@njit(cache=True, _nrt=False)
def _gram(X, m, M):
    """M = X X^T (6, 6) for X (6, m): each entry the kernel's four-partial-sum dot product
    (no single-accumulator latency chain over m)."""
    for a in range(6):
        for b in range(a + 1):
            acc = K._dense_dot(X, X, a, b, m)
            M[a, b] = acc
            M[b, a] = acc


@njit(cache=True, _nrt=False)
def _chol_inverse(M, L, Li):
    """M = L L^T (6 x 6) and Li = L^-1 (lower triangular, zeros above); False if not PD.
    L is scratch: the shared factor's storage (1 / L_jj on its diagonal, _cholesky.factor)."""
    for i in range(6):
        for j in range(6):
            L[i, j] = M[i, j]
    if not _cholesky.factor(L, 6, 0.0):
        return False
    _cholesky.factor_inverse(L, 6, Li)
    return True


@njit(cache=True, _nrt=False)
def _lower_times(T, X, m, out):
    """out = T X for T (6, 6) lower triangular, X (6, m) (out may not alias X)."""
    for a in range(6):
        for j in range(m):
            acc = 0.0
            for b in range(a + 1):
                acc += T[a, b] * X[b, j]
            out[a, j] = acc


@njit(cache=True, _nrt=False)
def _cholqr2(Gs, m, E, S, small):
    """E (6, m), S (6, 6) by Cholesky-QR twice (module docstring); False: use the SVD."""
    M = small[0:36].reshape((6, 6))
    L = small[36:72].reshape((6, 6))
    Li = small[72:108].reshape((6, 6))
    T = small[108:144].reshape((6, 6))
    _gram(Gs, m, M)
    if not _chol_inverse(M, L, Li):
        return False
    tr = 0.0
    fro = 0.0
    for a in range(6):
        tr += M[a, a]
        for b in range(a + 1):
            fro += Li[a, b] * Li[a, b]
    if not tr * fro <= _COND2_MAX:
        return False
    _lower_times(Li, Gs, m, E)  # E1 = L^-1 Gs
    _gram(E, m, M)
    if not _chol_inverse(M, L, T):
        return False
    for a in range(5, -1, -1):  # E = T E1 in place: row a needs rows <= a of E1
        for j in range(m):
            acc = 0.0
            for b in range(a + 1):
                acc += T[a, b] * E[b, j]
            E[a, j] = acc
    _lower_times(T, Li, 6, S)  # S = L2^-1 L^-1
    return True


@njit(cache=True)
def _svd_basis(Gs, m, E, S, Up):
    """E (r, m), S (r, 6), Up (6 - r, 6) from the SVD of Gs; returns the rank r."""
    if m >= 6:
        u, s, vt = np.linalg.svd(Gs, full_matrices=False)
    else:
        u, s, vt = np.linalg.svd(Gs)
    r = 0
    for a in range(s.size):
        if s[a] > _RANK_TOL * max(s[0], 1e-300):
            r += 1
    for a in range(r):
        for j in range(m):
            E[a, j] = vt[a, j]
        for j in range(6):
            S[a, j] = u[j, a] / s[a]
    for a in range(6 - r):
        for j in range(6):
            Up[a, j] = u[j, r + a]
    return r


@njit(cache=True, _nrt=False)
def _member_g(i, mi, mf, cd, kind, gflat, G, m):
    """The unscaled G (6, m) of member i into G."""
    if mi[i, MI_TYPE] == GRASP:
        c0, c1 = mi[i, MI_C0], mi[i, MI_C1]
        _grasp_matrix(cd, kind, c0, c1, mf[i, MF_CX], mf[i, MF_CX + 1], mf[i, MF_CX + 2], G)
    else:
        o = mi[i, MI_GOFF]
        for a in range(6):
            for j in range(m):
                G[a, j] = gflat[o + a * m + j]


@njit(cache=True, _nrt=False)
def _winv(i, mi, mf, kind, winv):
    """1/W (m,): 1 except 1/torsion_weight on soft contacts' l_m."""
    tw = mf[i, MF_TW]
    o = 0
    for c in range(mi[i, MI_C0], mi[i, MI_C1]):
        for a in range(3):
            winv[o + a] = 1.0
        if kind[c] == 1:
            winv[o + 3] = 1.0 / tw
            o += 4
        else:
            o += 3


@njit(cache=True, _nrt=False)
def _torque_rows(i, mi, rflat, rb, A, bconst, r, m):
    """Rows r.. of A and bconst: member i's q torque rows a^T x <= c as the kernel takes them
    (a, bconst = -c), built in Python by the conic form (batch_pack, with
    :func:`graspforce.core.conic_form.unit_limit_rows`); only copied here."""
    o, r0 = mi[i, MI_ROFF], mi[i, MI_R0]
    for a in range(mi[i, MI_Q]):
        for j in range(m):
            A[r + a, j] = rflat[o + a * m + j]
        bconst[r + a] = -rb[r0 + a]


@njit(cache=True, _nrt=False)
def _fill_cf(i, mi, mf, cd, jflat, tlim, rflat, rb, G, winv, E, S, Up, r, m, nc, bc, cf, tols):
    """Every cf section of member i (E, S, Up the basis)."""
    q, k = mi[i, MI_Q], mi[i, MI_K]
    nrow = r + q
    A = cf[bc[K.CF.A] : bc[K.CF.A + 1]].reshape((nrow, m))
    AT = cf[bc[K.CF.AT] : bc[K.CF.AT + 1]].reshape((m, nrow))
    bconst = cf[bc[K.CF.BCONST] : bc[K.CF.BCONST + 1]]
    for a in range(r):
        bconst[a] = 0.0
        for j in range(m):
            A[a, j] = E[a, j]
    _torque_rows(i, mi, rflat, rb, A, bconst, r, m)
    for a in range(nrow):
        for j in range(m):
            AT[j, a] = A[a, j]
    Sc = cf[bc[K.CF.S] : bc[K.CF.S + 1]].reshape((r, 6))
    Uc = cf[bc[K.CF.UP] : bc[K.CF.UP + 1]].reshape((6 - r, 6))
    for b in range(6):
        for a in range(r):
            Sc[a, b] = S[a, b]
        for a in range(6 - r):
            Uc[a, b] = Up[a, b]
    _fill_contacts(i, mi, mf, cd, nc, bc, cf)
    _copy(winv, cf, bc[K.CF.WINV], m)
    Gc = cf[bc[K.CF.G] : bc[K.CF.G + 1]].reshape((6, m))
    P = cf[bc[K.CF.PINV] : bc[K.CF.PINV + 1]].reshape((m, 6))
    for j in range(m):  # P = W^-1 E^T S: G P = Gs E^T S = I on range(G)
        for b in range(6):
            Gc[b, j] = G[b, j]
            acc = 0.0
            for a in range(r):
                acc += E[a, j] * S[a, b]
            P[j, b] = winv[j] * acc
    JT = cf[bc[K.CF.JT] : bc[K.CF.JT + 1]].reshape((k, m))
    tl = cf[bc[K.CF.TL] : bc[K.CF.TL + 1]]
    tu = cf[bc[K.CF.TU] : bc[K.CF.TU + 1]]
    joff, j0 = mi[i, MI_JOFF], mi[i, MI_J0]
    for jj in range(k):
        tl[jj] = tlim[j0 + jj, 0]
        tu[jj] = tlim[j0 + jj, 1]
        for j in range(m):
            JT[jj, j] = jflat[joff + j * k + jj]
    _copy(tols, cf, bc[K.CF.TOLS], tols.size)


@njit(cache=True, _nrt=False)
def _fill_contacts(i, mi, mf, cd, nc, bc, cf):
    """The per-contact sections MU, D3 = 1/(w mu_t), FMIN and TINV of member i."""
    c0 = mi[i, MI_C0]
    mu = cf[bc[K.CF.MU] : bc[K.CF.MU + 1]]
    d3 = cf[bc[K.CF.D3] : bc[K.CF.D3 + 1]]
    fmin = cf[bc[K.CF.FMIN] : bc[K.CF.FMIN + 1]]
    tinv = cf[bc[K.CF.TINV] : bc[K.CF.TINV + 1]]
    tw = max(mf[i, MF_TW], 1e-300)
    for c in range(nc):
        mu[c] = cd[c0 + c, CD_MU]
        tinv[c] = cd[c0 + c, CD_TINV]
        d3[c] = tinv[c] / tw
        fmin[c] = cd[c0 + c, CD_FMIN]


@njit(cache=True, _nrt=False)
def _header(ci, kind, c0, nc, m, r, q, k, never, bnd):
    """The kernel's int header ci (see kernel.header) for one member."""
    ci[0], ci[1], ci[2], ci[3], ci[4], ci[5], ci[6] = nc, m, r, q, k, r + q, 1 if never else 0
    o = 0
    for c in range(nc):
        ci[K._H + c] = kind[c0 + c]
        ci[K._H + nc + c] = o
        o += 3 + kind[c0 + c]
    base = K._H + 2 * nc
    for a in range(bnd.size):
        ci[base + a] = bnd[a]


@njit(cache=True, _nrt=False)
def _cold(wf, wi, bw, bi):
    """A cold start: wf and wi zeroed, except the warm-start table (TABB..TABT, the last
    sections: read below TAB[0] = 0 only)."""
    t0, t1 = bw[K.WF.TABB], bw[K.WF.TABT + 1]
    for a in range(t0):
        wf[a] = 0.0
    for a in range(t1, bw[bw.size - 1]):
        wf[a] = 0.0
    for a in range(bi[bi.size - 1]):
        wi[a] = 0


@njit(cache=True, _nrt=False)
def _n_vars(kind, c0, c1):
    m = 0
    for c in range(c0, c1):
        m += 3 + kind[c]
    return m


@njit(cache=True, _nrt=False)
def _copy(src, dst, o, n):
    """dst[o : o + n] = src[:n] (a loop: no temporary for a possible overlap)."""
    for a in range(n):
        dst[o + a] = src[a]


@njit(cache=True, _nrt=False, inline="always")
def _scratch(scratch, m, mmax):
    """Views of the chunk's flat scratch: G, Gs, E (6, m), 1/W (m,), the 6 x 6 blocks.

    Inlined, and only into functions with the runtime off: an array returned from a
    runtime-off function into a runtime-on one would be released there (never acquired).
    """
    G = scratch[: 6 * m].reshape((6, m))
    Gs = scratch[6 * mmax : 6 * mmax + 6 * m].reshape((6, m))
    E = scratch[12 * mmax : 12 * mmax + 6 * m].reshape((6, m))
    winv = scratch[18 * mmax : 18 * mmax + m]
    small = scratch[19 * mmax : 19 * mmax + _SMALL]
    return G, Gs, E, winv, small


@njit(cache=True, _nrt=False)
def _fast_basis(i, mi, mf, cd, kind, gflat, scratch, mmax):
    """G, 1/W, Gs = G W^-1 of member i and its Cholesky-QR basis: 6, or 0 (take the SVD)."""
    m = _n_vars(kind, mi[i, MI_C0], mi[i, MI_C1])
    G, Gs, E, winv, small = _scratch(scratch, m, mmax)
    _member_g(i, mi, mf, cd, kind, gflat, G, m)
    _winv(i, mi, mf, kind, winv)
    for a in range(6):
        for j in range(m):
            Gs[a, j] = G[a, j] * winv[j]
    S = small[144:180].reshape((6, 6))
    if m >= 6 and _cholqr2(Gs, m, E, S, small):
        return 6
    return 0


@njit(cache=True, _nrt=False)
def _fill(i, r, mi, mf, cd, kind, jflat, tlim, rflat, rb, tab, tols, cf, ci, wf, wi, scratch,
          mmax):  # fmt: skip
    """The kernel buffers of member i from its basis (rank r)."""
    c0, c1 = mi[i, MI_C0], mi[i, MI_C1]
    nc = c1 - c0
    m = _n_vars(kind, c0, c1)
    G, _, E, winv, small = _scratch(scratch, m, mmax)
    S = small[144:180].reshape((6, 6))
    Up = small[180:216].reshape((6, 6))
    bnd = tab[mi[i, MI_TBASE] + r - 1]
    bc = bnd[: K._NCF + 1]
    _fill_cf(i, mi, mf, cd, jflat, tlim, rflat, rb, G, winv, E, S, Up, r, m, nc, bc, cf, tols)
    never = mi[i, MI_NEVER] != 0
    _header(ci, kind, c0, nc, m, r, mi[i, MI_Q], mi[i, MI_K], never, bnd)
    # wf and wi: zeroed by _attempt


@njit(cache=True)
def _setup(i, mi, mf, cd, kind, gflat, jflat, tlim, rflat, rb, tab, tols, cf, ci, wf, wi, scratch,
           mmax):  # fmt: skip
    """Fill the kernel buffers for member i; returns -2 (ready) or SETUP_FAILED.

    Only the SVD (rank-deficient or ill-conditioned G) allocates; the rest runs with numba's
    runtime off (no reference counts on the ~40 views, as in the kernel).
    """
    r = _fast_basis(i, mi, mf, cd, kind, gflat, scratch, mmax)
    if r == 0:  # the same views as _scratch, made here (runtime on)
        m = _n_vars(kind, mi[i, MI_C0], mi[i, MI_C1])
        Gs = scratch[6 * mmax : 6 * mmax + 6 * m].reshape((6, m))
        E = scratch[12 * mmax : 12 * mmax + 6 * m].reshape((6, m))
        small = scratch[19 * mmax : 19 * mmax + _SMALL]
        S = small[144:180].reshape((6, 6))
        Up = small[180:216].reshape((6, 6))
        r = _svd_basis(np.ascontiguousarray(Gs), m, E, S, Up)
    if r == 0:
        return SETUP_FAILED
    _fill(i, r, mi, mf, cd, kind, jflat, tlim, rflat, rb, tab, tols, cf, ci, wf, wi, scratch, mmax)
    return -2


@njit(cache=True, _nrt=False)
def _attempt(g, cf, ci, wf, wi, lam, maxit, info, interior):
    """One kernel solve from a cold state: w = 2 S g (interior) or w = 0.

    w = 2 S g makes z = -A^T w / 2 = -G^+ g (torque multipliers 0), the minimum-norm
    equilibrium forces, the optimum whenever they lie in the cones: about one Newton
    iteration fewer than w = 0 on these batches.  The two starts take different Newton
    paths, so a member one of them leaves undecided (no exact certificate found) or
    unconverged often gets its exact answer from the other.
    """
    nc, r = ci[0], ci[2]
    o = K._H + 2 * nc
    bc = ci[o : o + K._NCF + 1]
    bw = ci[o + K._NCF + 1 : o + K._NCF + K._NWF + 2]
    bi = ci[o + K._NCF + K._NWF + 2 : o + K._NCF + K._NWF + K._NWI + 3]
    _cold(wf, wi, bw, bi)
    if interior:
        S = cf[bc[K.CF.S] : bc[K.CF.S + 1]]
        w = wf[bw[K.WF.W] : bw[K.WF.W + 1]]
        for a in range(r):
            acc = 0.0
            for j in range(6):
                acc += S[a * 6 + j] * g[j]
            w[a] = 2.0 * acc
    return K.solve_one(g, cf, ci, wf, wi, lam, maxit, info)


@njit(cache=True, nogil=True)
def solve_chunk(lo, hi, mi, mf, cd, kind, gflat, jflat, tlim, rflat, rb, tab, gs, tols, maxit,
                sizes, lams, codes, iters, objs):  # fmt: skip
    """Set up and cold-solve members lo..hi-1 with one set of buffers (the GIL released).

    sizes: (cf, wf, wi, ci, largest m) buffer sizes.  Writes lambda into lams[v0 : v0 + m],
    the kernel status (or SETUP_FAILED) into codes, the Newton iterations and ||lambda||^2.
    Chunks write disjoint entries, so threads may run chunks concurrently.
    """
    cf = np.empty(sizes[0])
    wf = np.empty(sizes[1])
    wi = np.empty(sizes[2], dtype=np.int64)
    ci = np.empty(sizes[3], dtype=np.int64)
    mmax = sizes[4]
    scratch = np.empty(19 * mmax + _SMALL)
    info = np.zeros(4)
    for i in range(lo, hi):
        code = _setup(i, mi, mf, cd, kind, gflat, jflat, tlim, rflat, rb, tab, tols, cf, ci, wf,
                      wi, scratch, mmax)  # fmt: skip
        if code == SETUP_FAILED:
            codes[i] = code
            continue
        v0 = mi[i, MI_V0]
        lam = lams[v0 : v0 + ci[1]]
        code = _attempt(gs[i], cf, ci, wf, wi, lam, maxit, info, True)
        its = int(info[0])
        if code == K.UNDECIDED or code == K.NO_CONVERGENCE or code == K.CHECK_FAILED:
            code = _attempt(gs[i], cf, ci, wf, wi, lam, maxit, info, False)  # then socp
            its += int(info[0])
        codes[i] = code
        iters[i] = its
        objs[i] = info[2]

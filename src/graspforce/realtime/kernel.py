"""The compiled per-load solve: projected semismooth Newton on the 6 (+ active torque) dual.

Problem in scaled variables x = W lambda (see :mod:`.cones`):

    minimise ||x - x0||^2  s.t.  E x = beta,  a_j^T x <= c_j (torque rows),  x_i in C_i

E = V_r^T (r = rank G orthonormal rows from the SVD of G W^-1 = U S V^T, beta = -S_r^-1 U_r^T g),
a_j the normalised columns of +/- W^-1 J for every finite torque limit.  x0 = 0 except for the
smoothed tracking objective.  For multipliers w = (y, nu), nu >= 0, the Lagrangian's minimum
over x separates per contact, x_i(w) = P_{C_i}(z_i), z = x0 - A^T w / 2, and the dual

    D(w) = b^T w + sum_i (|x_i - z_i|^2 - |z_i|^2) + |x0|^2,   b = (-beta, -c)

is concave, C^1, with grad D = b + A x(w) (primal residual) and generalized Hessian
-(A dP A^T)/2.  We maximise D by projected Newton: free rows F = equality rows plus torque rows
with nu > 0 or a violated constraint; step H_FF d = grad_F, H = A dP A^T / 2 + delta I
(delta ~ |projected gradient| keeps superlinear convergence and handles rank-deficient H);
nu clipped at 0; Armijo backtracking on D, whose second trial (after a failed full step) is
the middle of the first band of step lengths where a soft contact on its cone's boundary lies
inside the cone (:func:`_interior_band`: soft cones are thin in torsion, and full steps
crossed that band); after _FIRST_TRIALS failed trials (steps down to 1/256: the direction is
far too long, H nearly singular along it) the direction is formed again with a 1000x larger
delta and fully backtracked (a Levenberg-Marquardt retry).  In the quadratic phase the last
factor of H_FF is reused (a chord step, :func:`_chord`) when it was formed at an iterate with
the same contact cases and a gradient small enough that one chord step is expected to end the
solve (_CHORD): it saves forming and factoring H on most loads' last step.  H is formed on
the contacts each torque row touches (torque rows are sparse: :func:`_hessian_arrays`).
Converged when the projected gradient (= primal infeasibility and complementarity) is below
tol times the problem's own force scale max(|b|_inf, |x|_inf): every tolerance is relative, so
the iterates of a problem scaled by s are s times the iterates of the original.

Infeasible loads (D unbounded above).  For any multiplier v (nu >= 0) and any feasible x,
b^T v <= -(A x)^T v = 2 zeta^T x <= 2 |P_K(zeta)| |x|, zeta = -A^T v / 2 (K the pure cones).
So P_K(zeta) = 0 with b^T v > 0 is an exact Farkas certificate: no feasible x exists.  The
kernel watches candidate rays v: the iterate w (each iteration), the Newton direction d (from
the fourth step: H is nearly singular along a certificate, so d points along it long before w
does), the drifts w_it - w_(it-2) and w_it - w_(it-8) (diverging iterates drift along a
certificate; nu clipped at 0).  When a candidate's bound b^T v / (2 |P_K(zeta)|) on every
feasible |x| exceeds ``tols[TOL_BOUND]`` times the force scale, the candidate is polished by
Gauss-Newton on |P_K(zeta(v))|^2 at fixed b^T v (:func:`_polish`) until P_K(zeta) = 0 exactly
(every contact in its polar cone): then the load is INFEASIBLE, with that exact certificate.
If polishing fails the bound alone proves nothing (a feasible load may need very large forces,
e.g. at very low friction): the kernel returns UNDECIDED, after _MAX_MISSES such candidates or
at convergence after any one (relative tolerances cannot tell an answer with forces that large
from an infeasible load's near-miss), and the caller hands the load to the exact ``socp``
fallback.  Below that gate a candidate is polished speculatively when its bound exceeds
_SPEC_MULT times the largest |x| / scale of the loads solved so far (at most _SPEC_TRIES per
load, none before a load is solved): by the bound itself no candidate of a feasible load
exceeds that load's |x|, so a feasible load spends a try only when it needs 4x the forces of
every load before it, and a failure costs time only.  The last exact certificate is tried
first on the next load (P_K(zeta) does not depend on g), so a trajectory through infeasible
loads costs one dot product per step.

Buffers.  Every array is preallocated by the caller: the constant data in one float buffer cf,
the scratch in one float buffer wf and one int buffer wi, cut into the named sections of
:class:`CF`, :class:`WF` and :class:`WI`.  :func:`layout` is the one place their sizes are
written; the int header ci (:func:`header`) holds the dimensions and every section's start
and end, and :func:`views` cuts the buffers into two named tuples, so a call does no heap
allocation.

No reference counting.  Every kernel function is compiled with ``_nrt=False`` (numba's runtime
off): the kernel allocates nothing and every array it touches is a view of the caller's
buffers, alive for the whole call, so reference counts would only cost.  With them on, each
inlined helper that receives the named tuples increfs and decrefs every one of their ~60
arrays (an atomic operation each), which tripled the cost of a solve.  A kernel function must
therefore never allocate (np.empty, np.zeros, ...) nor return an array.
"""

from __future__ import annotations

import math
from collections import namedtuple
from enum import IntEnum

import numpy as np
from numba import njit

from .. import numba_cache
from ..core.status import KernelCode
from ..solvers import _cholesky

# the Cholesky of H_FF is the compiled code's one (shared with the batch set-up and the
# nonlinear method's interior-point loop), and its fastmath flags are the kernel's too
from ..solvers._cholesky import FAST as _FAST
from ..solvers._cholesky import factor as _chol_factor
from ..solvers._cholesky import resolve as _chol_resolve
from ..solvers._cholesky import solve as _chol_solve
from . import cones
from .cones import BOUNDARY, INTERIOR, RELEASED, project_contact

# before the first @njit: this file's numba cache follows the files its machine code links
numba_cache.depends_on(__file__, cones.__file__, _cholesky.__file__)

__all__ = [
    "BAD_INPUT",
    "CF",
    "CHECK_FAILED",
    "INFEASIBLE",
    "NO_CONVERGENCE",
    "OPTIMAL",
    "OUTSIDE_RANGE",
    "UNDECIDED",
    "WF",
    "WI",
    "header",
    "layout",
    "solve_many",
    "solve_one",
]

#: the status codes (plain ints, frozen into the compiled code; owned by core.status.KernelCode)
OPTIMAL = KernelCode.OPTIMAL.value
INFEASIBLE = KernelCode.INFEASIBLE.value
OUTSIDE_RANGE = KernelCode.OUTSIDE_RANGE.value
NO_CONVERGENCE = KernelCode.NO_CONVERGENCE.value
CHECK_FAILED = KernelCode.CHECK_FAILED.value
BAD_INPUT = KernelCode.BAD_INPUT.value
#: the Farkas bound says every feasible force is huge, but no exact certificate was found
UNDECIDED = KernelCode.UNDECIDED.value

#: indices into the tolerance section (CF.TOLS)
TOL_EQ, TOL_CONE, TOL_TORQUE, TOL_NEWTON, TOL_BOUND = 0, 1, 2, 3, 4
N_TOLS = 5
#: iterations of the certificate polish
_POLISH_IT = 12
#: solved loads kept as warm starts for jumps (nearest b = S g wins, see _pick_start)
N_TABLE = 256
#: exact infeasibility certificates kept and tried first on every load
N_CERTS = 8
#: line-search trials (the full step, the band, then halvings to 1/256) before the direction
#: is recomputed with a larger damping
_FIRST_TRIALS = 10
#: candidate rays that pass the bound but polish to no exact certificate before UNDECIDED
_MAX_MISSES = 8
#: the speculative gate (see _settle): a candidate whose bound exceeds _SPEC_MULT * kmax
#: times the force scale, kmax the largest |x| / scale of the loads solved so far, is
#: polished below the TOL_BOUND gate, at most _SPEC_TRIES times per load; a failure costs
#: time only (no miss, no status)
_SPEC_MULT = 4.0
_SPEC_TRIES = 2
#: _settle's code for a speculative polish that found no certificate (keep iterating)
_POLISHED = -1
#: the chord step (see _chord): the last factor of H is reused when _CHORD times the relative
#: projected gradients at that factor and now is below the Newton tolerance (a chord step
#: contracts the gradient by about the distance travelled since the factor, which the
#: quadratic phase's gradient bounds; the paper grasps' observed constant is 7-100)
_CHORD = 100.0


class CF(IntEnum):
    """Constant float sections of cf (set up once per grasp)."""

    A = 0  # (nrow, m) constraint rows: equilibrium E then torque rows
    AT = 1  # (m, nrow) its transpose (column axpys)
    BCONST = 2  # (nrow,) b of the torque rows (equilibrium part set per load)
    S = 3  # (r, 6) beta = -S g
    UP = 4  # (6 - r, 6) left null space of G: the range test
    MU = 5  # (nc,)
    D3 = 6  # (nc,) soft contacts' torsion scaling 1/(w mu_t)
    FMIN = 7  # (nc,) minimum normal forces
    TINV = 8  # (nc,) 1/mu_t (0 for hard contacts)
    WINV = 9  # (m,) 1/W
    G = 10  # (6, m)
    PINV = 11  # (m, 6) G^+
    JT = 12  # (k, m) J^T
    TL = 13  # (k,) torque lower limits
    TU = 14  # (k,) torque upper limits
    TOLS = 15  # (N_TOLS,) see TOL_*


class WF(IntEnum):
    """Scratch float sections of wf.

    The evaluation at w (x, z, Jb, grad, ax and the int cases) and at the line search's
    trial point share one section each, two halves: :func:`views` names the first x, z, ...
    and the second xt, zt, ...; :func:`_accept` copies an accepted trial point's half over
    w's.  (Swapping the names instead of copying was measured slower: the loop-carried
    tuple of views costs more than the copy of ~500 numbers.)
    """

    W = 0  # (nrow,) multipliers: the warm start in, the answer's out
    WSAVE = 1  # (nrow,) the warm start, restored when a solve fails
    B = 2  # (nrow,)
    X = 3  # (2, m) x(w) and at the trial point
    Z = 4  # (2, m) z(w), z = x0 - A^T w / 2
    JB = 5  # (2, nc, 4, 4) projection Jacobians
    GRAD = 6  # (2, nrow) grad D
    AX = 7  # (2, nrow) A x
    WT = 8  # (nrow,) trial w / candidate ray
    H = 9  # (nrow, nrow) Cholesky factor
    HF = 10  # (nrow, nrow) H_FF kept for retries
    DLT = 11  # (nrow,) Newton direction (free rows)
    RHS = 12  # (max(nrow, 6),)
    PS = 13  # (nrow,) second solve of the polish
    X0 = 14  # (m,) smoothing target (0 unless tracking with smoothness)
    X0S = 15  # (m,) the x0 of the saved state
    WOLD = 16  # (nrow,) w eight iterations ago
    WOLD1 = 17  # (nrow,) w one and two iterations ago
    WOLD2 = 18
    CERT = 19  # (N_CERTS, nrow) the last exact infeasibility certificates
    THETA = 20  # (nc,) soft contacts' cone roots at the last evaluation
    THETAS = 21  # (nc,) roots of the certificate tests
    BMAT = 22  # (nrow, m) A_F dP
    DC = 23  # (1,) the b-free part of D at the saved state
    ZERO = 24  # (m,) zeros: the x0 of the pure cones (certificate tests)
    VSAVE = 25  # (nrow,) the polish's last ray
    PREVB = 26  # (6,) b[:r] of the load the warm start w was solved for
    KMAX = 27  # (1,) the largest |x| / force scale of the loads solved (speculative gate)
    TABB = 28  # (N_TABLE, 6) a table of solved loads' b[:r] ...
    TABW = 29  # (N_TABLE, nrow) ... and their multipliers (warm starts after a jump)
    TABN = 30  # (N_TABLE,) |b_e|^2 of the entries
    TABT = 31  # (N_TABLE, nc) ... and their soft contacts' cone roots (scale-free)


class WI(IntEnum):
    """Scratch int sections of wi."""

    FREE = 0  # (nrow,) free rows
    CASES = 1  # (2, nc) projection cases at w and at the trial point (see WF)
    STATE = 2  # (1,) 1 when x, z, Jb, ax, cases, DC are those of w (reusable on the next load)
    HAS_CERT = 3  # (2,) certificates in CERT, next one to overwrite
    TAB = 4  # (3,) table entries in use, next entry to overwrite, entry nearest this load
    ROWMASK = 5  # (nrow + 1,) contacts each row touches, bit c, then 1 once made (see
    # _row_contacts; zeroed with wi, so a batch member makes its own)
    ROWCON = 6  # (nrow, nc + 1) the same as a list: count, then the contacts
    SPEC = 7  # (1,) speculative polishes left for this load (_SPEC_TRIES at its start)


_NCF, _NWF, _NWI = len(CF), len(WF), len(WI)

# ci header: nc, m, r, q, k, nrow, always_infeasible, then kinds (nc), offsets (nc), then the
# section bounds of cf, wf and wi (len(section) + 1 each)
_H = 7

Problem = namedtuple(
    "Problem",
    "nc m r nrow k kinds offs A AT bconst S Up mu d3 f tinv winv G P JT tl tu tols never",
)
Work = namedtuple(
    "Work",
    "w wsave b x xt z zt Jb Jbt grad gradt wt H Hf dlt rhs ps x0 x0s wold wold1 wold2 cert "
    "ax axt th ths B Dc zero vsave prevb kmax tabb tabw tabn tabt F cases casest state "
    "has_cert tab rowmask rowcon spec",
)


def layout(nc: int, m: int, r: int, q: int, k: int) -> tuple[dict, dict, dict]:
    """Sizes of every section of cf, wf and wi (dicts section -> size): the one place."""
    nrow = r + q
    cf = {
        CF.A: nrow * m,
        CF.AT: m * nrow,
        CF.BCONST: nrow,
        CF.S: r * 6,
        CF.UP: (6 - r) * 6,
        CF.MU: nc,
        CF.D3: nc,
        CF.FMIN: nc,
        CF.TINV: nc,
        CF.WINV: m,
        CF.G: 6 * m,
        CF.PINV: m * 6,
        CF.JT: k * m,
        CF.TL: k,
        CF.TU: k,
        CF.TOLS: N_TOLS,
    }
    v, s = nrow, nrow * nrow
    wf = {
        WF.W: v,
        WF.WSAVE: v,
        WF.B: v,
        WF.X: 2 * m,
        WF.Z: 2 * m,
        WF.JB: 2 * nc * 16,
        WF.GRAD: 2 * v,
        WF.AX: 2 * v,
        WF.WT: v,
        WF.H: s,
        WF.HF: s,
        WF.DLT: v,
        WF.RHS: max(v, 6),
        WF.PS: v,
        WF.X0: m,
        WF.X0S: m,
        WF.WOLD: v,
        WF.WOLD1: v,
        WF.WOLD2: v,
        WF.CERT: N_CERTS * v,
        WF.THETA: nc,
        WF.THETAS: nc,
        WF.BMAT: nrow * m,
        WF.DC: 1,
        WF.ZERO: m,
        WF.VSAVE: v,
        WF.PREVB: 6,
        WF.KMAX: 1,
        WF.TABB: N_TABLE * 6,
        WF.TABW: N_TABLE * v,
        WF.TABN: N_TABLE,
        WF.TABT: N_TABLE * nc,
    }
    wi = {
        WI.FREE: v,
        WI.CASES: 2 * nc,
        WI.STATE: 1,
        WI.HAS_CERT: 2,
        WI.TAB: 3,
        WI.ROWMASK: v + 1,
        WI.ROWCON: v * (nc + 1),
        WI.SPEC: 1,
    }
    for sizes, enum in ((cf, CF), (wf, WF), (wi, WI)):  # every section sized, in order
        assert list(sizes) == list(enum)
    return cf, wf, wi


def bounds(sizes: dict) -> np.ndarray:
    """Section starts and the end, (len + 1,), in the enum's order."""
    return np.cumsum([0, *[sizes[s] for s in sorted(sizes)]]).astype(np.int64)


def header(nc, m, r, q, k, kinds, offs, always_infeasible: bool = False) -> np.ndarray:
    """The int buffer ci: dimensions, flag, kinds, block offsets, then every section's bounds."""
    cf, wf, wi = layout(nc, m, r, q, k)
    dims = [nc, m, r, q, k, r + q, int(always_infeasible)]
    return np.concatenate([dims, kinds, offs, bounds(cf), bounds(wf), bounds(wi)]).astype(np.int64)


@njit(cache=True, _nrt=False, inline="always")
def views(cf, ci, wf, wi):
    """Cut the buffers into the named sections: (Problem, Work) named tuples of views.

    Each section is sliced in place (``buf[bnd[i] : bnd[i + 1]]``), not by a helper: numba
    copies and re-types an inlined helper's IR at every call site, and 56 such sites were
    ~10 s of the kernel's first compile (benchmarks/compile_time.py).
    """
    nc, m, r, k, nrow = ci[0], ci[1], ci[2], ci[4], ci[5]
    kinds = ci[_H : _H + nc]
    offs = ci[_H + nc : _H + 2 * nc]
    o = _H + 2 * nc
    bc = ci[o : o + _NCF + 1]
    o += _NCF + 1
    bw = ci[o : o + _NWF + 1]
    o += _NWF + 1
    bi = ci[o : o + _NWI + 1]
    pr = Problem(
        nc,
        m,
        r,
        nrow,
        k,
        kinds,
        offs,
        cf[bc[CF.A] : bc[CF.A + 1]].reshape((nrow, m)),
        cf[bc[CF.AT] : bc[CF.AT + 1]].reshape((m, nrow)),
        cf[bc[CF.BCONST] : bc[CF.BCONST + 1]],
        cf[bc[CF.S] : bc[CF.S + 1]].reshape((r, 6)),
        cf[bc[CF.UP] : bc[CF.UP + 1]].reshape((6 - r, 6)),
        cf[bc[CF.MU] : bc[CF.MU + 1]],
        cf[bc[CF.D3] : bc[CF.D3 + 1]],
        cf[bc[CF.FMIN] : bc[CF.FMIN + 1]],
        cf[bc[CF.TINV] : bc[CF.TINV + 1]],
        cf[bc[CF.WINV] : bc[CF.WINV + 1]],
        cf[bc[CF.G] : bc[CF.G + 1]].reshape((6, m)),
        cf[bc[CF.PINV] : bc[CF.PINV + 1]].reshape((m, 6)),
        cf[bc[CF.JT] : bc[CF.JT + 1]].reshape((k, m)),
        cf[bc[CF.TL] : bc[CF.TL + 1]],
        cf[bc[CF.TU] : bc[CF.TU + 1]],
        cf[bc[CF.TOLS] : bc[CF.TOLS + 1]],
        ci[6] != 0,
    )
    state = wi[bi[WI.STATE] : bi[WI.STATE + 1]]
    c, t = 0, 1  # the halves of w and of the trial point
    X = wf[bw[WF.X] : bw[WF.X + 1]].reshape((2, m))
    Z = wf[bw[WF.Z] : bw[WF.Z + 1]].reshape((2, m))
    JB = wf[bw[WF.JB] : bw[WF.JB + 1]].reshape((2, nc, 4, 4))
    GRAD = wf[bw[WF.GRAD] : bw[WF.GRAD + 1]].reshape((2, nrow))
    AX = wf[bw[WF.AX] : bw[WF.AX + 1]].reshape((2, nrow))
    CASES = wi[bi[WI.CASES] : bi[WI.CASES + 1]].reshape((2, nc))
    wk = Work(
        wf[bw[WF.W] : bw[WF.W + 1]],
        wf[bw[WF.WSAVE] : bw[WF.WSAVE + 1]],
        wf[bw[WF.B] : bw[WF.B + 1]],
        X[c],
        X[t],
        Z[c],
        Z[t],
        JB[c],
        JB[t],
        GRAD[c],
        GRAD[t],
        wf[bw[WF.WT] : bw[WF.WT + 1]],
        wf[bw[WF.H] : bw[WF.H + 1]].reshape((nrow, nrow)),
        wf[bw[WF.HF] : bw[WF.HF + 1]].reshape((nrow, nrow)),
        wf[bw[WF.DLT] : bw[WF.DLT + 1]],
        wf[bw[WF.RHS] : bw[WF.RHS + 1]],
        wf[bw[WF.PS] : bw[WF.PS + 1]],
        wf[bw[WF.X0] : bw[WF.X0 + 1]],
        wf[bw[WF.X0S] : bw[WF.X0S + 1]],
        wf[bw[WF.WOLD] : bw[WF.WOLD + 1]],
        wf[bw[WF.WOLD1] : bw[WF.WOLD1 + 1]],
        wf[bw[WF.WOLD2] : bw[WF.WOLD2 + 1]],
        wf[bw[WF.CERT] : bw[WF.CERT + 1]].reshape((N_CERTS, nrow)),
        AX[c],
        AX[t],
        wf[bw[WF.THETA] : bw[WF.THETA + 1]],
        wf[bw[WF.THETAS] : bw[WF.THETAS + 1]],
        wf[bw[WF.BMAT] : bw[WF.BMAT + 1]].reshape((nrow, m)),
        wf[bw[WF.DC] : bw[WF.DC + 1]],
        wf[bw[WF.ZERO] : bw[WF.ZERO + 1]],
        wf[bw[WF.VSAVE] : bw[WF.VSAVE + 1]],
        wf[bw[WF.PREVB] : bw[WF.PREVB + 1]],
        wf[bw[WF.KMAX] : bw[WF.KMAX + 1]],
        wf[bw[WF.TABB] : bw[WF.TABB + 1]].reshape((N_TABLE, 6)),
        wf[bw[WF.TABW] : bw[WF.TABW + 1]].reshape((N_TABLE, nrow)),
        wf[bw[WF.TABN] : bw[WF.TABN + 1]],
        wf[bw[WF.TABT] : bw[WF.TABT + 1]].reshape((N_TABLE, nc)),
        wi[bi[WI.FREE] : bi[WI.FREE + 1]],
        CASES[c],
        CASES[t],
        state,
        wi[bi[WI.HAS_CERT] : bi[WI.HAS_CERT + 1]],
        wi[bi[WI.TAB] : bi[WI.TAB + 1]],
        wi[bi[WI.ROWMASK] : bi[WI.ROWMASK + 1]],
        wi[bi[WI.ROWCON] : bi[WI.ROWCON + 1]].reshape((nrow, nc + 1)),
        wi[bi[WI.SPEC] : bi[WI.SPEC + 1]],
    )
    return pr, wk


# ----------------------------------------------------------------------------- the dual


@njit(cache=True, _nrt=False, inline="always")
def _evaluate(pr, w, x0, z, x, Jb, ax, th, cases, fmin, jac, want_ax=True):
    """:func:`_evaluate_arrays` on the problem's arrays, then ax = A x (:func:`_times_x`)
    unless ``want_ax`` is False (a line-search trial that is tested on D alone)."""
    Dc = _evaluate_arrays(
        pr.A, pr.nrow, pr.m, pr.nc, pr.kinds, pr.offs, pr.mu, pr.d3, pr.f,
        w, x0, z, x, Jb, th, cases, fmin, jac,
    )  # fmt: skip
    if want_ax:
        _times_x(pr.AT, pr.nrow, pr.m, x, ax)
    return Dc


@njit(cache=True, _nrt=False, fastmath=_FAST)
def _evaluate_arrays(A, nrow, m, nc, kinds, offs, mu, d3, fm, w, x0, z, x, Jb, th, cases,
                     fmin, jac):  # fmt: skip
    """x(w) = P_C(z), z = x0 - A^T w / 2, the cases; returns the b-free part of D.

    D(w) = b^T w + that part and grad D = b + ax (see :func:`_combine`): kept apart so the
    state at the previous answer serves the next load unchanged.  ``fmin`` False projects on
    the pure cones (f = 0), as the certificate tests need.
    """
    for j in range(m):
        z[j] = x0[j]
    for i in range(nrow):
        wi = w[i]
        if wi != 0.0:
            c = -0.5 * wi
            for j in range(m):
                z[j] += c * A[i, j]
    Dc = 0.0
    for c in range(nc):
        o = offs[c]
        s = 3 if kinds[c] == 0 else 4
        f = fm[c] if fmin else 0.0
        cases[c] = project_contact(
            kinds[c], z[o : o + s], mu[c], d3[c], f, x[o : o + s], Jb[c], jac, th, c
        )
        for j in range(o, o + s):
            Dc += (x[j] - z[j]) ** 2 - z[j] ** 2
    return Dc


@njit(cache=True, _nrt=False, fastmath=_FAST)
def _times_x(AT, nrow, m, x, ax):
    """ax = A x by column axpys (A^T stored): vectorised, released contacts skipped."""
    for i in range(nrow):
        ax[i] = 0.0
    for j in range(m):
        xj = x[j]
        if xj != 0.0:
            for i in range(nrow):
                ax[i] += xj * AT[j, i]


@njit(cache=True, _nrt=False, inline="always")
def _combine(b, w, ax, grad, nrow, Dc):
    """grad = b + ax and D = b^T w + Dc (returned)."""
    D = 0.0
    for i in range(nrow):
        D += b[i] * w[i]
        grad[i] = b[i] + ax[i]
    return D + Dc


@njit(cache=True, _nrt=False, inline="always")
def _proj_grad(w, grad, r, nrow):
    """inf-norm of the projected gradient: |grad| on free/positive rows, violation at nu = 0."""
    pg = 0.0
    for i in range(nrow):
        gi = grad[i]
        if i < r or w[i] > 0.0:
            v = abs(gi)
        else:
            v = gi if gi > 0.0 else 0.0
        if v > pg:
            pg = v
    return pg


@njit(cache=True, _nrt=False, inline="always")
def _hessian(pr, wk, F, nF, Jb, cases, H):
    """:func:`_hessian_arrays` on the problem's arrays."""
    _hessian_arrays(
        pr.A, pr.m, pr.nc, pr.r, pr.nrow, pr.kinds, pr.offs, F, nF, Jb, cases, H, wk.B,
        wk.rowmask, wk.rowcon,
    )  # fmt: skip


#: above this many contacts the Hessian's row masks (one bit per contact) do not fit an int64
_MASK_CONTACTS = 62


@njit(cache=True, _nrt=False, fastmath=_FAST)
def _hessian_arrays(A, m, nc, r, nrow, kinds, offs, F, nF, Jb, cases, H, B, mask, con):
    """H[:nF, :nF] = A_F dP A_F^T / 2 (dP block diagonal: the contacts' Jacobians).

    B = A_F dP (released contacts: 0, interior ones: A itself), then H's upper triangle,
    mirrored.  F lists the r equality rows first, in order (F[a] = a for a < r: they are
    always free).  Torque rows are sparse (a joint moves only the contacts on the links after
    it: 14 % of the entries on the paper's power grasp), so every row has the bit mask and
    the list of the contacts it touches (:func:`_row_contacts`, made on the first call): B of
    a torque row is formed on those contacts only, the equality rows' entries with a torque
    row are summed over its contacts (:func:`_mixed_column`), and two torque rows' entry over
    the contacts both touch.  Entries of two equality rows (dense) are contiguous dot
    products.
    """
    sparse = _row_contacts(A, nc, r, nrow, kinds, offs, mask, con)
    for c in range(nc):  # contact-outer: each Jacobian is read once, into scalars
        o = offs[c]
        cs = cases[c]
        if kinds[c] == 0:
            if cs == BOUNDARY:
                _times_jacobian3(A, F, nF, o, Jb[c], B, mask, c, sparse)
            else:
                _copy_or_zero(A, F, nF, o, 3, cs == INTERIOR, B, mask, c, sparse)
        elif cs == BOUNDARY:
            _times_jacobian4(A, F, nF, o, Jb[c], B, mask, c, sparse)
        else:
            _copy_or_zero(A, F, nF, o, 4, cs == INTERIOR, B, mask, c, sparse)
    if not sparse:
        for a in range(nF):
            for bb in range(a, nF):
                _put(H, a, bb, 0.5 * _dense_dot(A, B, a, F[bb], m))
        return
    for a in range(r):
        for bb in range(a, r):
            _put(H, a, bb, 0.5 * _dense_dot(A, B, a, bb, m))
    for bb in range(r, nF):
        _mixed_column(A, B, r, m, nc, F[bb], bb, kinds, offs, con, H)
    for a in range(r, nF):
        ra = F[a]
        for bb in range(a, nF):
            rb = F[bb]
            if con[ra, 0] == nc and 2 * con[rb, 0] > nc:
                # B[a] is formed on every contact (random Jacobians: every joint moves every
                # contact) and row rb touches most of them: the vectorised dense dot
                v = 0.5 * _dense_dot(A, B, a, rb, m)
            elif (mask[ra] & mask[rb]) == 0:
                v = 0.0  # two joints on different fingers
            elif con[ra, 0] < con[rb, 0]:
                v = 0.5 * _listed_dot(A, B, a, rb, con[ra], mask[rb], kinds, offs)
            else:
                v = 0.5 * _listed_dot(A, B, a, rb, con[rb], mask[ra], kinds, offs)
            _put(H, a, bb, v)


@njit(cache=True, _nrt=False, inline="always")
def _put(H, a, bb, v):
    """H[a, bb] = H[bb, a] = v."""
    H[a, bb] = v
    H[bb, a] = v


@njit(cache=True, _nrt=False, inline="always")
def _mixed_column(A, B, r, m, nc, rb, bb, kinds, offs, con, H):
    """H[a, bb] (and H[bb, a]) = B[a] . A[rb] / 2 for the r equality rows a and the torque row
    rb = F[bb]: over all columns when rb touches most contacts, else contact by contact over
    rb's, each of A[rb]'s entries read once for the r rows."""
    if 2 * con[rb, 0] > nc:
        for a in range(r):
            _put(H, a, bb, 0.5 * _dense_dot(A, B, a, rb, m))
        return
    for a in range(r):
        H[a, bb] = 0.0
    for t in range(1, con[rb, 0] + 1):
        c = con[rb, t]
        o = offs[c]
        a0, a1, a2 = A[rb, o], A[rb, o + 1], A[rb, o + 2]
        if kinds[c] == 0:
            for a in range(r):
                H[a, bb] += B[a, o] * a0 + B[a, o + 1] * a1 + B[a, o + 2] * a2
        else:
            a3 = A[rb, o + 3]
            for a in range(r):
                H[a, bb] += B[a, o] * a0 + B[a, o + 1] * a1 + B[a, o + 2] * a2 + B[a, o + 3] * a3
    for a in range(r):
        _put(H, a, bb, 0.5 * H[a, bb])


@njit(cache=True, _nrt=False, inline="always")
def _row_contacts(A, nc, r, nrow, kinds, offs, mask, con):
    """Once per set-up (mask[nrow] = 1 when done): mask[i], bit c set when row i has a
    nonzero in contact c's columns (all bits for equality rows), and con[i, 1:1+n] the list
    of those contacts (n = con[i, 0]).  Returns False (every row dense) above
    _MASK_CONTACTS contacts."""
    if nc > _MASK_CONTACTS:
        return False
    if mask[nrow] == 1:
        return True
    for i in range(nrow):
        mk = 0
        n = 0
        for c in range(nc):
            o = offs[c]
            for l in range(3 if kinds[c] == 0 else 4):
                if i < r or A[i, o + l] != 0.0:
                    mk |= 1 << c
                    n += 1
                    con[i, n] = c
                    break
        mask[i] = mk
        con[i, 0] = n
    mask[nrow] = 1
    return True


@njit(cache=True, _nrt=False, inline="always")
def _touches(mask, row, c, sparse):
    return not sparse or ((mask[row] >> c) & 1) != 0


@njit(cache=True, _nrt=False, inline="always")
def _dense_dot(A, B, a, rb, m):
    """B[a] . A[rb] over all m columns (four partial sums)."""
    m4 = m - m % 4
    s0 = 0.0
    s1 = 0.0
    s2 = 0.0
    s3 = 0.0
    for j in range(0, m4, 4):
        s0 += B[a, j] * A[rb, j]
        s1 += B[a, j + 1] * A[rb, j + 1]
        s2 += B[a, j + 2] * A[rb, j + 2]
        s3 += B[a, j + 3] * A[rb, j + 3]
    for j in range(m4, m):
        s0 += B[a, j] * A[rb, j]
    return (s0 + s1) + (s2 + s3)


@njit(cache=True, _nrt=False, inline="always")
def _listed_dot(A, B, a, rb, listed, other, kinds, offs):
    """B[a] . A[rb] over the columns of the contacts in ``listed`` (count first) that are
    also in the bit set ``other``."""
    acc = 0.0
    for t in range(1, listed[0] + 1):
        c = listed[t]
        if (other >> c) & 1:
            o = offs[c]
            for l in range(3 if kinds[c] == 0 else 4):
                acc += B[a, o + l] * A[rb, o + l]
    return acc


@njit(cache=True, _nrt=False, inline="always")
def _copy_or_zero(A, F, nF, o, s, copy, B, mask, c, sparse):
    """B[a, o:o+s] = A[F[a], o:o+s] (an interior contact, J = I) or 0 (released), on the rows
    that touch contact c."""
    for a in range(nF):
        if _touches(mask, F[a], c, sparse):
            ra = F[a]
            for l in range(s):
                B[a, o + l] = A[ra, o + l] if copy else 0.0


@njit(cache=True, _nrt=False, inline="always")
def _times_jacobian3(A, F, nF, o, J, B, mask, c, sparse):
    """B[a, o:o+3] = A[F[a], o:o+3] J (J symmetric 3 x 3) on the free rows touching c."""
    j00, j01, j02 = J[0, 0], J[0, 1], J[0, 2]
    j11, j12, j22 = J[1, 1], J[1, 2], J[2, 2]
    for a in range(nF):
        if not _touches(mask, F[a], c, sparse):
            continue
        ra = F[a]
        a0, a1, a2 = A[ra, o], A[ra, o + 1], A[ra, o + 2]
        B[a, o] = a0 * j00 + a1 * j01 + a2 * j02
        B[a, o + 1] = a0 * j01 + a1 * j11 + a2 * j12
        B[a, o + 2] = a0 * j02 + a1 * j12 + a2 * j22


@njit(cache=True, _nrt=False, inline="always")
def _times_jacobian4(A, F, nF, o, J, B, mask, c, sparse):
    """B[a, o:o+4] = A[F[a], o:o+4] J (J symmetric 4 x 4) on the free rows touching c."""
    j00, j01, j02, j03 = J[0, 0], J[0, 1], J[0, 2], J[0, 3]
    j11, j12, j13 = J[1, 1], J[1, 2], J[1, 3]
    j22, j23, j33 = J[2, 2], J[2, 3], J[3, 3]
    for a in range(nF):
        if not _touches(mask, F[a], c, sparse):
            continue
        ra = F[a]
        a0, a1, a2, a3 = A[ra, o], A[ra, o + 1], A[ra, o + 2], A[ra, o + 3]
        B[a, o] = a0 * j00 + a1 * j01 + a2 * j02 + a3 * j03
        B[a, o + 1] = a0 * j01 + a1 * j11 + a2 * j12 + a3 * j13
        B[a, o + 2] = a0 * j02 + a1 * j12 + a2 * j22 + a3 * j23
        B[a, o + 3] = a0 * j03 + a1 * j13 + a2 * j23 + a3 * j33


# ------------------------------------------------------------------ infeasibility certificates


@njit(cache=True, _nrt=False, inline="always")
def _pure_cone_norm2(pr, wk, v, full):
    """|P_K(zeta)|^2, zeta = -A^T v / 2 on the pure cones, into wk.zt / xt / casest, and with
    ``full`` the Jacobians Jbt and axt = A x (a backtracking trial needs the norm only)."""
    xt = wk.xt
    Dc = _evaluate(pr, v, wk.zero, wk.zt, xt, wk.Jbt, wk.axt, wk.ths, wk.casest, False, full, full)
    acc = 0.0
    for j in range(pr.m):
        acc += xt[j] * xt[j]
    return acc, Dc


@njit(cache=True, _nrt=False, inline="always")
def _bound_level(pr, wk, v, btv, rlo, rhi, known):
    """How far v's bound on every feasible |x|, btv / (2 |P_K(zeta)|) (zeta = -A^T v / 2),
    reaches: 0 not above rlo, 1 above rlo only, 2 above rhi >= rlo.

    ``known`` >= 0 is |P_K(zeta)|^2 when the caller has it (the iterate's own x, see
    :func:`_ray_tests`); otherwise contact by contact from the stored A^T, stopping as soon
    as |P_K(zeta)| exceeds btv / (2 rlo): a candidate that fails (every candidate on a
    feasible load, whose bound cannot exceed its own |x|) usually costs one or two contacts.
    """
    if not btv > 0.0:
        return 0
    lim = btv / (2.0 * rlo) if rlo > 0.0 else math.inf
    lim2 = lim * lim
    if known >= 0.0:
        acc = known
        if acc > lim2:
            return 0
    else:
        acc = 0.0
        xs = wk.xt
        for c in range(pr.nc):
            o, s = _zeta_projection(pr, wk, v, c)
            for j in range(o, o + s):
                acc += xs[j] * xs[j]
            if acc > lim2:
                return 0
    hi = btv / (2.0 * rhi) if rhi > 0.0 else math.inf
    return 2 if acc <= hi * hi else 1


@njit(cache=True, _nrt=False, inline="always")
def _zeta_projection(pr, wk, v, c):
    """Contact c's part of zeta = -A^T v / 2 (from the stored A^T) into wk.zt and its
    projection onto the pure cone K_c into wk.xt; returns the contact's (offset, size)."""
    o = pr.offs[c]
    kind = pr.kinds[c]
    s = 3 if kind == 0 else 4
    zs, xs, AT = wk.zt, wk.xt, pr.AT
    for j in range(o, o + s):
        t = 0.0
        for i in range(pr.nrow):
            t += AT[j, i] * v[i]
        zs[j] = -0.5 * t
    project_contact(
        kind, zs[o : o + s], pr.mu[c], pr.d3[c], 0.0, xs[o : o + s], wk.Jbt[0], False, wk.ths, c
    )
    return o, s


@njit(cache=True, _nrt=False, inline="always")
def _exact(pr, wk, v):
    """b^T v > 0 beyond round-off and P_K(-A^T v / 2) = 0 exactly (every contact released)."""
    b = wk.b
    btv = 0.0
    bn = 0.0
    vn = 0.0
    for i in range(pr.nrow):
        btv += b[i] * v[i]
        bn += b[i] * b[i]
        vn += v[i] * v[i]
        if i >= pr.r and v[i] < 0.0:
            return False
    if not btv > 1e-10 * math.sqrt(bn * vn):
        return False
    # P_K(zeta) = 0 contact by contact: a feasible load usually fails at the first contact
    xs = wk.xt
    for c in range(pr.nc):
        o, s = _zeta_projection(pr, wk, v, c)
        for j in range(o, o + s):
            if xs[j] != 0.0:
                return False
    return True


@njit(cache=True, _nrt=False)
def _polish(pr, wk, v):
    """Try to turn the candidate ray v (overwritten) into an exact Farkas certificate.

    Gauss-Newton on phi(v) = |P_K(zeta(v))|^2 / 2, zeta = -A^T v / 2, along b^T dv = 0 and
    with nu >= 0 (a convex function whose zero set, on an infeasible load, is the open cone of
    certificates): grad phi = -A x / 2 (x = P_K(zeta)), Hessian ~ A dP A^T / 4 = H / 2;
    the step is dv = u - s (b^T u) / (b^T s) with (H/2) u = -grad, (H/2) s = b on the free
    rows.  It is aimed 50 % beyond the linearised zero so that the contacts land inside
    their polar cones, not on their boundary.  Returns True with an exact certificate in v.

    Each backtracking trial is evaluated in full (projections, Jacobians, A x): the accepted
    one is the next step's point, so a step costs one evaluation, and the exact test runs
    only once every projection is zero.
    """
    axt, vsave = wk.axt, wk.vsave
    r, nrow, b = pr.r, pr.nrow, wk.b
    F, H, Hf, dlt, ps, rhs = wk.F, wk.H, wk.Hf, wk.dlt, wk.ps, wk.rhs
    n2, _ = _pure_cone_norm2(pr, wk, v, True)  # xt, Jbt, casest, axt = A x at v
    for _ in range(_POLISH_IT):
        if n2 == 0.0 and _exact(pr, wk, v):
            return True
        nF = 0
        for i in range(nrow):
            if i < r or v[i] > 0.0:
                F[nF] = i
                nF += 1
        _hessian(pr, wk, F, nF, wk.Jbt, wk.casest, Hf)
        scale = 0.0
        for a in range(nF):
            scale = max(scale, Hf[a, a])
        for a in range(nF):
            for c in range(nF):
                H[a, c] = 0.5 * Hf[a, c]
        if not _chol_factor(H, nF, 1e-10 * scale + 1e-300):
            return False
        for a in range(nF):
            rhs[a] = 0.5 * axt[F[a]]  # -grad phi
        _chol_resolve(H, nF, rhs, dlt)
        for a in range(nF):
            rhs[a] = b[F[a]]
        _chol_resolve(H, nF, rhs, ps)
        bu = 0.0
        bs = 0.0
        for a in range(nF):
            bu += b[F[a]] * dlt[a]
            bs += b[F[a]] * ps[a]
        t = bu / bs if bs != 0.0 else 0.0
        if not n2 > 0.0:
            break
        for i in range(nrow):
            vsave[i] = v[i]
        step = 1.5
        for _ls in range(10):  # backtrack until |P_K(zeta)| decreases
            for a in range(nF):
                i = F[a]
                nv = vsave[i] + step * (dlt[a] - t * ps[a])
                v[i] = nv if (i < r or nv > 0.0) else 0.0
            n2t, _ = _pure_cone_norm2(pr, wk, v, True)
            if n2t < n2:
                n2 = n2t
                break
            step *= 0.5
        else:
            for i in range(nrow):
                v[i] = vsave[i]
            return False
    return _exact(pr, wk, v)


@njit(cache=True, _nrt=False, inline="always")
def _settle(pr, wk, v, btv, rmax, rspec, known=-1.0):
    """A candidate ray v (copied to wk.wt first if it is not) passed a bound test or not.

    Above rmax the candidate is polished (:func:`_polish`) and a failure is a miss.  Above
    rspec < rmax only, while the load has speculative tries left (wk.spec), it is polished
    too, and a failure just costs the try: on a feasible load no candidate's bound exceeds
    the feasible |x|, so with rspec above the forces solved so far (see solve_one) a feasible
    load rarely spends one, while an infeasible one is often certified iterations before its
    bound reaches rmax.  Returns 0 (keep iterating), _POLISHED (a speculative polish found no
    certificate: keep iterating), INFEASIBLE (exact certificate found and stored) or UNDECIDED
    (the bound says every feasible force is huge, but no exact ray).  A polish overwrites the
    Newton direction's buffers (F, dlt, H).
    """
    cert, has_cert, spec = wk.cert, wk.has_cert, wk.spec
    rlo = rspec if (spec[0] > 0 and rspec < rmax) else rmax
    level = _bound_level(pr, wk, v, btv, rlo, rmax, known)
    if level == 0:
        return 0
    if level == 1:
        spec[0] -= 1
    wt = wk.wt
    for i in range(pr.nrow):
        wt[i] = v[i]
    if _polish(pr, wk, wt):
        for i in range(pr.nrow):
            cert[has_cert[1], i] = wt[i]
        has_cert[0] = min(has_cert[0] + 1, N_CERTS)
        has_cert[1] = (has_cert[1] + 1) % N_CERTS
        return INFEASIBLE
    return _POLISHED if level == 1 else UNDECIDED


@njit(cache=True, _nrt=False, inline="always")
def _ray_tests(pr, wk, it, rmax, rspec, pure):
    """The per-iteration certificate tests on w and on the drifts: 0, _POLISHED (a
    speculative polish found nothing: H and F were overwritten) or a final status.

    ``pure``: no smoothing target and no minimum normal force, so zeta(w) = -A^T w / 2 = z
    and every contact's set is its pure cone: P_K(zeta(w)) is the iterate's own x, and the
    test on w needs no projection.
    """
    wold2, wold1, wold = wk.wold2, wk.wold1, wk.wold
    r, nrow, b, w, wt = pr.r, pr.nrow, wk.b, wk.w, wk.wt
    polished = 0
    if it >= 2:
        btw = 0.0
        for i in range(nrow):
            btw += b[i] * w[i]
        known = -1.0
        if pure and btw > 0.0:
            known = 0.0
            for j in range(pr.m):
                known += wk.x[j] * wk.x[j]
        code = _settle(pr, wk, w, btw, rmax, rspec, known)
        if code > 0:
            return code
        polished |= code
    if it >= 3:  # the drift over the last two steps (not on the first steps of every load)
        btv = 0.0
        for i in range(nrow):
            v = w[i] - wold2[i]
            if i >= r and v < 0.0:
                v = 0.0
            wt[i] = v
            btv += b[i] * v
        code = _settle(pr, wk, wt, btv, rmax, rspec)
        if code > 0:
            return code
        polished |= code
    for i in range(nrow):
        wold2[i] = wold1[i]
        wold1[i] = w[i]
    if it % 8 == 0:
        if it > 0:  # the drift over eight steps
            btv = 0.0
            for i in range(nrow):
                v = w[i] - wold[i]
                wt[i] = 0.0 if (i >= r and v < 0.0) else v
                btv += b[i] * wt[i]
            code = _settle(pr, wk, wt, btv, rmax, rspec)
            if code > 0:
                return code
            polished |= code
        for i in range(nrow):
            wold[i] = w[i]
    return polished


# ------------------------------------------------------------------------- Newton pieces


@njit(cache=True, _nrt=False, inline="always")
def _is_free(i, r, w, grad):
    """Row i is free in the Newton step: an equality row, a torque row with nu > 0, or one
    whose constraint is violated (grad > 0)."""
    return i < r or w[i] > 0.0 or grad[i] > 0.0


@njit(cache=True, _nrt=False, inline="always")
def _direction(pr, wk, delta):
    """Free rows F and the Newton direction dlt on them; returns (nF, ok).

    H_FF is built once; a Cholesky failure retries with a 100x larger delta, and a multiplier
    at 0 that the step would push negative leaves F (its row and column dropped from H_FF).
    """
    rhs, dlt = wk.rhs, wk.dlt
    r, nrow, w, grad, F, H, Hf = pr.r, pr.nrow, wk.w, wk.grad, wk.F, wk.H, wk.Hf
    nF = 0
    for i in range(nrow):
        if _is_free(i, r, w, grad):
            F[nF] = i
            nF += 1
    _hessian(pr, wk, F, nF, wk.Jb, wk.cases, Hf)
    for _attempt in range(nrow + 1):
        for a in range(nF):
            rhs[a] = grad[F[a]]
        good = False
        for _reg in range(8):
            for a in range(nF):
                for bb in range(nF):
                    H[a, bb] = Hf[a, bb]
            if _chol_solve(H, nF, delta, rhs, dlt):
                good = True
                break
            delta *= 100.0
        if not good:
            return nF, False
        drop = -1
        for a in range(nF):
            i = F[a]
            if i >= r and w[i] <= 0.0 and dlt[a] < 0.0:
                drop = a
                break
        if drop < 0:
            return nF, True
        for a in range(drop, nF - 1):
            F[a] = F[a + 1]
        for a in range(nF):  # H_FF without row and column drop
            for bb in range(drop, nF - 1):
                Hf[a, bb] = Hf[a, bb + 1]
        for a in range(drop, nF - 1):
            for bb in range(nF - 1):
                Hf[a, bb] = Hf[a + 1, bb]
        nF -= 1
    return nF, False


@njit(cache=True, _nrt=False, inline="always")
def _chord(pr, wk, nF):
    """The chord step: dlt = (H_FF + delta I)^-1 grad_F from the factor already in wk.H
    (formed at an earlier iterate with the same contact cases); False, with nothing usable,
    when the free rows are no longer F[:nF] or the step would push a multiplier at 0 below.

    Near the optimum the Hessian changes by about the distance travelled since the factor,
    so one chord step from the factor of the previous, already small, gradient ends the
    solve as the Newton step would, without forming and factoring H (a third of an
    iteration's cost).
    """
    r, nrow, w, grad, F, rhs, dlt = pr.r, pr.nrow, wk.w, wk.grad, wk.F, wk.rhs, wk.dlt
    a = 0
    for i in range(nrow):
        listed = a < nF and F[a] == i
        if _is_free(i, r, w, grad):
            if not listed:
                return False
            a += 1
        elif listed:
            return False
    if a != nF:
        return False
    for a in range(nF):
        rhs[a] = grad[F[a]]
    _chol_resolve(wk.H, nF, rhs, dlt)
    for a in range(nF):
        i = F[a]
        if i >= r and w[i] <= 0.0 and dlt[a] < 0.0:
            return False
    return True


@njit(cache=True, _nrt=False, inline="always")
def _band_root(c0, c1, c2, lo, hi):
    """The part of [lo, hi] where c0 + c1 t + c2 t^2 >= 0 nearest lo; (lo, hi), empty if lo >= hi.

    With c2 > 0 the set is two rays; the one that meets [lo, hi] first (smallest t) is kept.
    """
    if c2 == 0.0:
        if c1 > 0.0:
            lo = max(lo, -c0 / c1)
        elif c1 < 0.0:
            hi = min(hi, -c0 / c1)
        elif c0 < 0.0:
            hi = lo
        return lo, hi
    disc = c1 * c1 - 4.0 * c2 * c0
    if disc < 0.0:
        if c2 < 0.0:
            hi = lo
        return lo, hi
    sq = math.sqrt(disc)
    r1 = (-c1 - sq) / (2.0 * c2)
    r2 = (-c1 + sq) / (2.0 * c2)
    if r1 > r2:
        r1, r2 = r2, r1
    if c2 < 0.0:  # >= 0 between the roots
        return max(lo, r1), min(hi, r2)
    if r1 > lo:  # >= 0 outside the roots: the ray below r1 meets [lo, hi] first
        return lo, min(hi, r1)
    return max(lo, r2), hi


@njit(cache=True, _nrt=False, inline="always")
def _interior_band(pr, wk):
    """The first step length in (0, 1) at which a soft contact on its cone's boundary at w
    lies inside the cone along the trial's z(alpha) = z + alpha (zt - z); 0 if none.

    Returns the middle of the first such band.  Why: a soft cone is very thin in torsion
    (1/(w mu_t) ~ 340 times the tangential axes on the paper's hands), so a Newton step taken
    with a contact's torsion nearly clipped (J ~ 0 in that direction) crosses the thin
    interior band in one go and lands on the far side of it; halving the step then crawls
    towards the band from outside for several iterations.  Stepping into the band makes the
    contact interior, and the next Newton step sees its true (identity) Jacobian.  z(alpha)
    is linear in alpha except where nu is clipped at 0: the band is only a trial point, the
    Armijo test still decides.
    """
    z, zt, cases, kinds, offs = wk.z, wk.zt, wk.cases, pr.kinds, pr.offs
    best = 0.0
    for c in range(pr.nc):
        if kinds[c] != 1 or cases[c] == INTERIOR or cases[c] == RELEASED:
            continue
        o = offs[c]
        d1s = 1.0 / (pr.mu[c] * pr.mu[c])
        d3s = pr.d3[c] * pr.d3[c]
        a0 = z[o]
        da = zt[o] - a0
        # interior: a >= max(f, 0) (linear in t) and a^2 - |D b|^2 >= 0 (quadratic in t)
        lo, hi = 0.0, 1.0
        f = max(pr.f[c], 0.0)
        if da > 0.0:
            lo = max(lo, (f - a0) / da)
        elif da < 0.0:
            hi = min(hi, (f - a0) / da)
        elif a0 < f:
            continue
        c0 = a0 * a0
        c1 = 2.0 * a0 * da
        c2 = da * da
        for j in range(1, 4):
            dd = d3s if j == 3 else d1s
            zj = z[o + j]
            dz = zt[o + j] - zj
            c0 -= dd * zj * zj
            c1 -= 2.0 * dd * zj * dz
            c2 -= dd * dz * dz
        lo, hi = _band_root(c0, c1, c2, lo, hi)
        if lo < hi and hi < 1.0:
            mid = 0.5 * (lo + hi)
            if best == 0.0 or mid < best:
                best = mid
    return best


@njit(cache=True, _nrt=False, inline="always")
def _line_search(pr, wk, nF, D, pg, sc, limit):
    """Armijo backtracking on D along dlt; returns (accepted, step, D, Dc, trials): step is
    the accepted alpha (1 for a band step), which sets the damping of the next direction.

    Trials: the full step, then (if the full step fails) the first interior band of a soft
    contact (:func:`_interior_band`), then 1/2, 1/4, ...  Near the optimum D's round-off
    hides the increase, so a halved projected gradient is accepted too.
    """
    dlt, grad, b = wk.dlt, wk.grad, wk.b
    r, nrow, w, wt, F = pr.r, pr.nrow, wk.w, wk.wt, wk.F
    # far from the optimum a trial is judged on D alone: A x (half an evaluation's work on a
    # grasp with many torque rows) only for the accepted one
    near = pg <= 1e-5 * sc
    alpha = 1.0
    banded = False
    for _ls in range(limit):
        for i in range(nrow):
            wt[i] = w[i]
        for a in range(nF):
            i = F[a]
            v = w[i] + alpha * dlt[a]
            wt[i] = v if (i < r or v > 0.0) else 0.0
        Dct = _evaluate(
            pr, wt, wk.x0, wk.zt, wk.xt, wk.Jbt, wk.axt, wk.th, wk.casest, True, True, near
        )
        Dt = Dct
        slope = 0.0
        for i in range(nrow):
            Dt += b[i] * wt[i]
            slope += grad[i] * (wt[i] - w[i])
        # a band step counts as a full one for the damping (its length is the band's, not
        # a sign that the Newton model failed)
        step = 1.0 if banded else alpha
        if Dt >= D + 1e-4 * slope:
            if not near:
                _times_x(pr.AT, nrow, pr.m, wk.xt, wk.axt)
            _combine(b, wt, wk.axt, wk.gradt, nrow, Dct)
            return True, step, Dt, Dct, _ls + 1
        if near:
            _combine(b, wt, wk.axt, wk.gradt, nrow, Dct)
            if _proj_grad(wt, wk.gradt, r, nrow) <= 0.5 * pg:
                return True, step, Dt, Dct, _ls + 1
        if _ls == 0:
            band = _interior_band(pr, wk)  # zt is the full step's
            if band > 0.0:
                alpha = band
                banded = True
                continue
        if banded:
            alpha = 1.0  # the band failed too: back to plain halving, from 1/2
            banded = False
        alpha *= 0.5
    return False, alpha, D, 0.0, limit


@njit(cache=True, _nrt=False, inline="always")
def _accept(pr, wk):
    """The trial point becomes the iterate (w, and the trial halves of x, z, Jb, grad, ax,
    cases copied over w's); returns True when a contact's case changed."""
    w, wt, grad, gradt, ax, axt, x, xt = wk.w, wk.wt, wk.grad, wk.gradt, wk.ax, wk.axt, wk.x, wk.xt
    z, zt, cases, casest, Jb, Jbt = wk.z, wk.zt, wk.cases, wk.casest, wk.Jb, wk.Jbt
    for i in range(pr.nrow):
        w[i] = wt[i]
        grad[i] = gradt[i]
        ax[i] = axt[i]
    for j in range(pr.m):
        x[j] = xt[j]
        z[j] = zt[j]
    changed = False
    for c in range(pr.nc):
        changed |= cases[c] != casest[c]
        cases[c] = casest[c]
        for a in range(4):
            for bb in range(4):
                Jb[c, a, bb] = Jbt[c, a, bb]
    return changed


@njit(cache=True, _nrt=False, inline="always")
def _damping(kappa, pg, sc):
    """The Levenberg-Marquardt term delta ~ kappa |projected gradient| (relative to the force
    scale sc): superlinear near the optimum, bounded steps along H's null directions; kappa
    adapts to how the last step went."""
    return 1e-12 + kappa * min(1.0, pg / sc)


@njit(cache=True, _nrt=False)
def _newton(pr, wk, D, bmax, rmax, rspec, pure, maxit, info):
    """The Newton loop from the current iterate; returns (status, iterations, line steps).
    ``pure``: x0 = 0 and no minimum normal force (see :func:`_ray_tests`)."""
    tols, wt, F, dlt, b = pr.tols, wk.wt, wk.F, wk.dlt, wk.b
    tol = tols[TOL_NEWTON]
    kappa = 1e-4
    it = 0
    nls = 0
    misses = 0
    nF = 0
    # the relative projected gradient at the iterate whose factor of H_FF wk.H holds; inf
    # when none may serve a chord step (none yet, a polish used H, or a case changed since)
    fpg = math.inf
    while it < maxit:
        x = wk.x
        xmax = 0.0
        for j in range(pr.m):
            xmax = max(xmax, abs(x[j]))
        sc = max(bmax, xmax, 1e-300)  # the problem's own force scale (relative tolerances)
        pg = _proj_grad(wk.w, wk.grad, pr.r, pr.nrow)
        info[1] = pg
        if pg <= tol * sc:
            # a candidate showed every feasible force above rmax and polished to no exact
            # certificate: relative tolerances cannot tell such an answer from an infeasible
            # load's near-miss, so the exact socp decides (the CERTIFY_BOUND contract)
            return (UNDECIDED if misses > 0 else OPTIMAL), it, nls
        code = _ray_tests(pr, wk, it, rmax, rspec, pure)
        if code == UNDECIDED:
            misses += 1  # no exact certificate yet: the iterates may still give one
        if code == INFEASIBLE or misses >= _MAX_MISSES:
            return code, it, nls
        if code != 0:
            fpg = math.inf  # a polish used H and F
        it += 1
        delta = _damping(kappa, pg, sc)
        if not (_CHORD * fpg * (pg / sc) <= tol and _chord(pr, wk, nF)):
            nF, ok = _direction(pr, wk, delta)
            if not ok:
                return NO_CONVERGENCE, it, nls
            fpg = pg / sc
        if it >= 4:
            # the Newton direction as a dual ray: on an infeasible load H is (nearly) singular
            # along the certificate and d ~ H^-1 grad points along it long before w does
            btv = 0.0
            for i in range(pr.nrow):
                wt[i] = 0.0
            for a in range(nF):
                i = F[a]
                v = dlt[a]
                if i >= pr.r and v < 0.0:
                    v = 0.0
                wt[i] = v
                btv += b[i] * v
            code = _settle(pr, wk, wt, btv, rmax, rspec)
            if code == UNDECIDED:
                misses += 1
            if code == INFEASIBLE or misses >= _MAX_MISSES:
                return code, it, nls
            if code != 0:  # a failed polish used the direction's buffers: form it again
                nF, ok = _direction(pr, wk, delta)
                if not ok:
                    return NO_CONVERGENCE, it, nls
                fpg = pg / sc
        accepted, alpha, D, Dc, ls = _line_search(pr, wk, nF, D, pg, sc, _FIRST_TRIALS)
        nls += ls
        if not accepted:
            # the step was far too long (H nearly singular along it, e.g. along a diverging
            # ray): a Levenberg-Marquardt retry with a 1000x damping, fully backtracked
            kappa = min(kappa * 1e3, 1e2)
            nF, ok = _direction(pr, wk, _damping(kappa, pg, sc))
            if not ok:
                return NO_CONVERGENCE, it, nls
            fpg = pg / sc
            accepted, alpha, D, Dc, ls = _line_search(pr, wk, nF, D, pg, sc, 60)
            nls += ls
            if not accepted:
                return NO_CONVERGENCE, it, nls
        if alpha == 1.0:
            kappa = max(kappa * 0.1, 1e-8)
        elif alpha < 0.25:
            kappa = min(kappa * 10.0, 1e2)
        wk.Dc[0] = Dc
        if _accept(pr, wk):
            fpg = math.inf  # a contact changed case since the factor was formed
    return NO_CONVERGENCE, it, nls


# --------------------------------------------------------------------------- one load


@njit(cache=True, _nrt=False, inline="always")
def _load_vector(g, pr, wk):
    """b for load g; returns (status or -1, bmax, force scale).

    Rejects non-finite loads and loads outside range(G) (infeasible for every method, the
    same relative test as ForceProblem).  The force scale is max(|g|_inf, max f_min).
    """
    f, Up, S, b, bconst = pr.f, pr.Up, pr.S, wk.b, pr.bconst
    gmax = 0.0
    for i in range(6):
        if not math.isfinite(g[i]):
            return BAD_INPUT, 0.0, 0.0
        gmax = max(gmax, abs(g[i]))
    fmax = 0.0
    for c in range(pr.nc):
        fmax = max(fmax, f[c])
    rr = 0.0
    for i in range(6 - pr.r):
        acc = 0.0
        for j in range(6):
            acc += Up[i, j] * g[j]
        rr += acc * acc
    if math.sqrt(rr) > 1e-9 * gmax:
        return OUTSIDE_RANGE, 0.0, 0.0
    if pr.never:
        return INFEASIBLE, 0.0, 0.0  # a zero Jacobian column whose limits exclude tau = 0
    bmax = 0.0
    for i in range(pr.nrow):
        if i < pr.r:
            acc = 0.0
            for j in range(6):
                acc += S[i, j] * g[j]
            b[i] = acc
        else:
            b[i] = bconst[i]
        bmax = max(bmax, abs(b[i]))
    return -1, bmax, max(gmax, fmax)


@njit(cache=True, _nrt=False, inline="always")
def _dist2(pr, b, tb):
    acc = 0.0
    for i in range(pr.r):
        acc += (b[i] - tb[i]) ** 2
    return acc


#: weight of the unscaled distance in the table's match: among entries in the load's
#: direction the one of the nearest magnitude wins
_PAR_W = 0.05
#: a previous load within this relative distance^2 is kept without a table scan
_NEAR = 1e-4


@njit(cache=True, _nrt=False, inline="always")
def _scaled_match(bb, bt, tt):
    """(distance, s) of a stored load b_e to b, from bb = |b|^2, bt = b.b_e, tt = |b_e|^2:
    s = bt / tt >= 0 scales b_e nearest to b, distance |b - s b_e|^2 + _PAR_W |b - b_e|^2."""
    d = bb - 2.0 * bt + tt
    if not (bt > 0.0 and tt > 0.0):
        return d, 1.0
    s = bt / tt
    return max(bb - bt * s, 0.0) + _PAR_W * d, s


@njit(cache=True, _nrt=False, fastmath=_FAST)
def _scan_table(tabb, tabn, b, r, n, bb, best):
    """The table scan of :func:`_pick_start` over its n entries: (pick or -1, its scale s,
    the entry nearest b unscaled).  An entry is picked when its :func:`_scaled_match`
    distance is below half the best so far (``best`` starts at the previous load's).

    A function of its own (compiled apart, with _FAST), not inlined into the solve.
    """
    sbest = 1.0
    pick = -1
    near = -1
    dnear = math.inf
    for e in range(n):
        bt = 0.0
        for i in range(r):
            bt += b[i] * tabb[e, i]
        tt = tabn[e]
        du = bb - 2.0 * bt + tt
        if du < dnear:
            dnear = du
            near = e
        if bt > 0.0 and tt > 0.0:
            # _scaled_match's d = max(bb - bt^2 / tt, 0) + _PAR_W du < best / 2 tested without
            # its division (independent divisions, one per entry, were a third of the scan)
            room = 0.5 * best - _PAR_W * du
            if room > 0.0 and (bb - room) * tt < bt * bt:
                d, se = _scaled_match(bb, bt, tt)
                if d < 0.5 * best:
                    best = d
                    sbest = se
                    pick = e
        elif du < 0.5 * best:  # no scaling (_scaled_match's d = du, s = 1)
            best = du
            sbest = 1.0
            pick = e
    return pick, sbest, near


@njit(cache=True, _nrt=False, inline="always")
def _pick_start(pr, wk):
    """Warm start s w_e from the table entry whose scaled load s b_e is nearest b, if it is
    nearer than the previous load by half (whose w and saved evaluation are kept otherwise);
    the state is then re-evaluated.

    Without f_min and active torque limits the dual is homogeneous in g: w(s b) = s w(b)
    exactly, so an entry in the new load's direction is the answer up to its scale; with
    them s w_e is a first-order guess.  After a jump (a new direction, a set-point step) an
    entry near the new load saves most of the Newton iterations; a load within 1 % of the
    previous one (a control-rate stream) skips the scan.  Records the entry nearest b
    (unscaled) in tab[2] for :func:`_remember`.
    """
    tab, tabb, w, tabw, state = wk.tab, wk.tabb, wk.w, wk.tabw, wk.state
    tabn, b, r = wk.tabn, wk.b, pr.r
    bb = 0.0
    bt = 0.0
    tt = 0.0
    for i in range(r):
        bb += b[i] * b[i]
        bt += b[i] * wk.prevb[i]
        tt += wk.prevb[i] * wk.prevb[i]
    best = bb - 2.0 * bt + tt  # unscaled: w and its saved evaluation are reused as they are
    sbest = 1.0
    pick = -1
    near = (tab[1] - 1) % N_TABLE if tab[0] > 0 else -1  # the last entry written
    if best > _NEAR * bb:
        pick, sbest, near = _scan_table(tabb, tabn, b, r, tab[0], bb, best)
    tab[2] = near
    if pick >= 0:
        for i in range(pr.nrow):
            w[i] = sbest * tabw[pick, i]
        # the entry's cone roots: z scales with w and a projection's root does not change
        # with the scale, so they are the exact guesses at s w_e (one Newton step per root)
        for c in range(pr.nc):
            wk.th[c] = wk.tabt[pick, c]
        state[0] = 0


@njit(cache=True, _nrt=False, inline="always")
def _remember(pr, wk):
    """Keep the solved load (b, w, the cone roots) as the previous load and in the table: it
    replaces the entry :func:`_pick_start` found nearest if that is within 5 % of it (so the
    table stays spread out), else the oldest one."""
    prevb, b, tab, tabb, tabw, w = wk.prevb, wk.b, wk.tab, wk.tabb, wk.tabw, wk.w
    bn = 0.0
    for i in range(pr.r):
        prevb[i] = b[i]
        bn += b[i] ** 2
    slot = tab[2]
    if slot < 0 or _dist2(pr, b, tabb[slot]) > 0.0025 * bn:
        slot = tab[1]
        tab[1] = (slot + 1) % N_TABLE
        tab[0] = min(tab[0] + 1, N_TABLE)
    for i in range(pr.r):
        tabb[slot, i] = b[i]
    wk.tabn[slot] = bn
    for i in range(pr.nrow):
        tabw[slot, i] = w[i]
    for c in range(pr.nc):
        wk.tabt[slot, c] = wk.th[c]


@njit(cache=True, _nrt=False, inline="always")
def _start(pr, wk, scale):
    """Evaluate the warm start (or reuse the saved state); returns D at w."""
    state, x0s, Dc = wk.state, wk.x0s, wk.Dc
    w, x0 = wk.w, wk.x0
    plain0 = scale == 0.0
    for j in range(pr.m):
        if x0[j] != 0.0:
            plain0 = False
    if plain0:  # zero load, no f_min, no target: lambda = 0 exactly, start from w = 0
        for i in range(pr.nrow):
            w[i] = 0.0
        state[0] = 0
    valid = state[0] == 1
    if valid:
        for j in range(pr.m):
            if x0[j] != x0s[j]:
                valid = False
                break
    if not valid:
        Dc[0] = _evaluate(pr, w, x0, wk.z, wk.x, wk.Jb, wk.ax, wk.th, wk.cases, True, True)
    state[0] = 0
    return _combine(wk.b, w, wk.ax, wk.grad, pr.nrow, Dc[0])


@njit(cache=True, _nrt=False, inline="always")
def _finish(g, pr, wk, lam):
    """lambda = W^-1 x put exactly on the equilibrium plane (lambda -= G^+ (g + G lambda))."""
    winv, x, G, P = pr.winv, wk.x, pr.G, pr.P
    m = pr.m
    for j in range(m):
        lam[j] = winv[j] * x[j]
    rhs = wk.rhs
    for i in range(6):
        acc = g[i]
        for j in range(m):
            acc += G[i, j] * lam[j]
        rhs[i] = acc
    for j in range(m):
        acc = 0.0
        for i in range(6):
            acc += P[j, i] * rhs[i]
        lam[j] -= acc


@njit(cache=True, _nrt=False)
def solve_one(g, cf, ci, wf, wi, lam, maxit, info):
    """Solve one load g (6,) [N, N m]; write lambda (m,) and return a status code.

    ``wf`` holds the warm start w in and out; ``info`` receives (iterations, projected
    gradient, objective |lambda|^2, line-search steps).
    """
    pr, wk = views(cf, ci, wf, wi)
    wsave, w, has_cert, cert, tols, x0 = wk.wsave, wk.w, wk.has_cert, wk.cert, pr.tols, wk.x0
    state, x0s = wk.state, wk.x0s
    info[0] = 0.0
    info[1] = math.nan
    info[2] = math.nan
    info[3] = 0.0
    wk.spec[0] = _SPEC_TRIES  # here, so that every return leaves this load's count
    for j in range(pr.m):
        lam[j] = math.nan
    code, bmax, scale = _load_vector(g, pr, wk)
    if code >= 0:
        return code
    for i in range(pr.nrow):
        wsave[i] = w[i]
    for e in range(has_cert[0]):
        # a load near an earlier infeasible one is often infeasible by the same certificate
        # (P_K(zeta) does not depend on g: only b^T v > 0 is new, a dot product)
        if _exact(pr, wk, cert[e]):
            return INFEASIBLE
    rmax = tols[TOL_BOUND] * scale
    # no speculation without a solved load (a cold solve, a batch member): rspec = rmax
    rspec = _SPEC_MULT * wk.kmax[0] * scale if wk.kmax[0] > 0.0 else rmax
    plain = True  # no smoothing target: the table's entries solve the same problem
    for j in range(pr.m):
        if x0[j] != 0.0:
            plain = False
            break
    if plain:
        _pick_start(pr, wk)
    pure = plain
    for c in range(pr.nc):
        if pr.f[c] != 0.0:
            pure = False
    D = _start(pr, wk, scale)
    status, it, nls = _newton(pr, wk, D, bmax, rmax, rspec, pure, maxit, info)
    info[0] = it
    info[3] = nls
    if status != OPTIMAL:
        for i in range(pr.nrow):
            w[i] = wsave[i]  # keep the last good warm start
        return status
    state[0] = 1
    xn2 = 0.0
    for j in range(pr.m):
        x0s[j] = x0[j]
        xn2 += wk.x[j] * wk.x[j]
    if scale > 0.0:
        wk.kmax[0] = max(wk.kmax[0], math.sqrt(xn2) / scale)
    if plain:
        _remember(pr, wk)
    _finish(g, pr, wk, lam)
    return _check(g, scale, lam, pr, info)


@njit(cache=True, _nrt=False, fastmath=_FAST)
def _check(g, scale, lam, pr, info):
    """The exact-constraint check of Solution.check, compiled (relative tolerances)."""
    G, offs, kinds, tinv, f, JT, tu = pr.G, pr.offs, pr.kinds, pr.tinv, pr.f, pr.JT, pr.tu
    tl = pr.tl
    m, tols = pr.m, pr.tols
    lmax = 0.0
    obj = 0.0
    for j in range(m):
        lmax = max(lmax, abs(lam[j]))
        obj += lam[j] * lam[j]
    info[2] = obj
    scale = max(scale, lmax)
    eq = 0.0
    for i in range(6):
        acc = g[i]
        for j in range(m):
            acc += G[i, j] * lam[j]
        eq = max(eq, abs(acc))
    if eq > tols[TOL_EQ] * scale:
        return CHECK_FAILED
    ctol = tols[TOL_CONE] * scale
    for c in range(pr.nc):
        o = offs[c]
        mu = pr.mu[c]
        if kinds[c] == 0:
            margin = mu * lam[o] - math.hypot(lam[o + 1], lam[o + 2])
        else:
            margin = lam[o] - math.sqrt(
                (lam[o + 1] ** 2 + lam[o + 2] ** 2) / mu**2 + (lam[o + 3] * tinv[c]) ** 2
            )
        if margin < -ctol or lam[o] < f[c] - ctol:
            return CHECK_FAILED
    ttol = tols[TOL_TORQUE] * scale
    for jj in range(pr.k):
        acc = 0.0
        for j in range(m):
            acc += JT[jj, j] * lam[j]
        if acc > tu[jj] + ttol or acc < tl[jj] - ttol:
            return CHECK_FAILED
    return OPTIMAL


@njit(cache=True, _nrt=False)
def solve_many(gs, cf, ci, wf, wi, lams, maxit, statuses, iters, info):
    """Solve the loads gs (n, 6) in order, each warm-started from the previous answer."""
    for t in range(gs.shape[0]):
        statuses[t] = solve_one(gs[t], cf, ci, wf, wi, lams[t], maxit, info)
        iters[t] = int(info[0])
    return 0

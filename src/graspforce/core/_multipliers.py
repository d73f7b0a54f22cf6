"""Multipliers of a primal answer from its active set (behind :meth:`Certificate.from_primal`).

Stationarity of the Lagrangian of :mod:`graspforce.core.solution` at lambda reads, per contact i,

    z_i = h_i - e_n nu_f,i + e_n nu_x,i,    h = grad f + G^T y + J (nu_U - nu_L),
    z_i in K_i*,  z_i^T lambda_i = 0.

K_i* = D_i SOC (D = ``cone_scaling``), so in the cone-scaled coordinates w_i = D_i^-1 z_i the
dual cone is the unit SOC, and the dual-cone test of the certificate measures w.  Where
lambda_i sits in its cone (v = D_i lambda_i) fixes w_i by complementarity:

    interior          w_i = 0                                        (n_i rows)
    boundary          w_i = alpha_i vhat_i,  vhat_i = (v_0, -v_1:) / ||v||,  alpha_i >= 0
    apex (lambda_i=0) w_i anywhere in the SOC: the block's rows say nothing (dropped)

and an active normal-force limit (l_n at f_min or f_max) adds the free direction e_n.  The
free directions (vhat, e_n) are projected out of each block's rows, which eliminates alpha
and nu_f / nu_x exactly: what remains is ONE dense least-squares problem in y and the
binding joints' nu only, m x (6 + binding joints), columns scaled to unit norm (LAPACK's SVD
least squares); nu_f / nu_x then follow per contact in closed form.

Weights.  A primal answer from an interior-point solver is accurate in objective (gap ~1e-10)
but only to ~sqrt(gap) ~ 1e-5 s along the active faces, so the rows cannot all be met.  What
the residual costs differs by row: on a boundary block, a residual along the plane normal
v_i (the complementarity row w_i . v_i = 0) moves w_i out of the SOC (or costs gap) to
first order, one along the dual cone's boundary (the other n_i - 2 rows) only to second
order (the plane touches the SOC along vhat); an interior block's residual is first order.
So the first-order rows are weighted OMEGA = 1e4 over the boundary rows.  (Unit weights in
z, as before: the residual of such a primal landed on first-order rows at 1e-6 .. 1e-4 of
the scale, worst for soft contacts, whose torsion row of z is 1/mu_t ~ 100-1000 times the
others, and ``holds`` failed on 30-80 % of socp's answers; benchmarks/certificate.py.)

Candidates.  The active set is read with thresholds t, 10 t, 100 t, 1000 t in turn (a
socp answer may sit 6e-6 s from a torque limit whose multiplier is not zero), each with the
weights above and then uniform; when a solve gives a negative joint multiplier (dependent
binding joints: the multipliers are not unique and the minimum-norm ones need not be
feasible) it is solved again with nu >= 0 (y eliminated, then Lawson-Hanson NNLS).  A
reading that repeats an earlier active set is skipped, so rejecting a non-optimal answer
costs a few solves, not sixteen.  The caller keeps the first candidate whose certificate
holds: nothing here decides optimality, :meth:`Certificate.from_multipliers` judges every
candidate (a wrong set or sign shows as a residual).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from typing import TYPE_CHECKING

import numpy as np

from .tolerances import RANK_RTOL

if TYPE_CHECKING:
    from .problem import ForceProblem

__all__ = ["OMEGA", "THRESHOLDS", "recover"]

#: weight of each sliding contact's complementarity row (module docstring)
OMEGA = 1e4
#: activity thresholds tried in turn, in units of the set tolerance t (module docstring)
THRESHOLDS = (1.0, 10.0, 100.0, 1000.0)


def _contact_states(p: ForceProblem, lam: np.ndarray, band: float):
    """(apex, boundary, limit sign) per contact: sign -1 at f_min, +1 at f_max, 0 neither."""
    starts = p.offsets[:-1]
    apex = np.maximum.reduceat(np.abs(lam), starts) <= band
    boundary = (p.cone_margins(lam) <= band) & ~apex
    ln = lam[p.normal_index]
    sign = np.where((p.min_normal > 0) & (ln <= p.min_normal + band), -1.0, 0.0)
    fmax = getattr(p, "max_normal", None)
    if fmax is not None:
        at_max = np.isfinite(fmax) & (ln >= fmax - band)
        # one side per contact: the nearer limit (f_min = f_max is an equality, either does)
        nearer_max = ~(sign < 0) | (np.abs(fmax - ln) < np.abs(ln - p.min_normal))
        sign = np.where(at_max & nearer_max, 1.0, sign)
    return apex, boundary, sign


def _binding_joints(p: ForceProblem, lam: np.ndarray, s: float, t: float):
    """(limit-row indices, column sign): +1 at the upper limit, -1 at the lower (nearer one),
    and 0 on the equality rows (always active, their multiplier free), over the stacked
    rows of ``p.limit_rows`` (the joints alone without an actuation)."""
    rows = p.limit_rows
    if not rows.n_rows:
        return np.zeros(0, dtype=int), np.zeros(0)
    tau, band = rows.values(lam), t * s * rows.scale
    with np.errstate(invalid="ignore"):
        d_up, d_lo = np.abs(tau - rows.upper), np.abs(tau - rows.lower)
        on = (d_up <= band) | (d_lo <= band) | rows.is_equality
    joints = np.flatnonzero(on)
    sign = np.where(d_up[joints] <= d_lo[joints], 1.0, -1.0)
    return joints, np.where(rows.is_equality[joints], 0.0, sign)


def _directions(p: ForceProblem, lam: np.ndarray, boundary: np.ndarray, sign: np.ndarray):
    """Per-row unit directions (m,) of each boundary contact's block, in w coordinates:
    ``ray`` the complementary ray vhat = (v_0, -v_1:)/||v|| (its part orthogonal to e_n where a
    normal limit is active too) and ``normal`` the complementarity plane's normal v/||v||
    orthogonalised against vhat (0 where a normal limit is active: then e_n and vhat span
    it); 0 for other contacts.  And the owner of each row."""
    owner = np.repeat(np.arange(p.n_contacts), p.sizes)
    ni, starts = p.normal_index, p.offsets[:-1]
    v = p.cone_scaling * lam * boundary[owner]
    limit = (sign != 0)[owner]

    def unit(x: np.ndarray) -> np.ndarray:
        norm = np.sqrt(np.add.reduceat(x * x, starts))
        return x / np.where(norm > 0, norm, 1.0)[owner]

    ray = -v
    ray[ni] = np.where(sign != 0, 0.0, v[ni])
    ray = unit(ray)
    normal = unit(np.where(limit, 0.0, v))
    normal = unit(normal - ray * np.add.reduceat(normal * ray, starts)[owner])
    return ray, normal, owner


def _project(M: np.ndarray, r: np.ndarray, p: ForceProblem, owner: np.ndarray, by=1.0):
    """Each contact block's rows plus (by - 1) times their component along the block's unit
    r (in place): by = 0 removes that component, by = omega weighs it omega times."""
    dots = np.add.reduceat(r[:, None] * M, p.offsets[:-1], axis=0)
    M += (by - 1.0) * r[:, None] * dots[owner]
    return M


def _solve(M: np.ndarray, b: np.ndarray) -> np.ndarray:
    """argmin ||M u - b|| (columns scaled to unit norm first; minimum-norm when rank-deficient)."""
    if not M.shape[1]:
        return np.zeros(0)
    c = np.sqrt(np.einsum("ij,ij->j", M, M))
    c = np.where(c > 0, c, 1.0)
    return np.linalg.lstsq(M / c, b, rcond=None)[0] / c


def _solve_nonnegative(M: np.ndarray, b: np.ndarray, free: np.ndarray) -> np.ndarray:
    """argmin ||M u - b|| with u >= 0 where not ``free`` (bool per column: the equilibrium
    part and the equality rows' multipliers are free): the free part is eliminated by
    projecting onto the complement of its columns' range, nu found by Lawson-Hanson NNLS,
    then the free part by least squares."""
    from scipy.optimize import nnls  # only on the rare degenerate path

    My, Mn = M[:, free], M[:, ~free]
    c = np.sqrt(np.einsum("ij,ij->j", Mn, Mn))
    c = np.where(c > 0, c, 1.0)
    U, sv, _ = np.linalg.svd(My, full_matrices=False)
    U = U[:, sv > sv.max(initial=0.0) * 1e-12 * max(M.shape)]

    def perp(X: np.ndarray) -> np.ndarray:
        return X - U @ (U.T @ X)

    nu = nnls(perp(Mn / c), perp(b[:, None])[:, 0], maxiter=50 * Mn.shape[1])[0] / c
    u = np.empty(M.shape[1])
    u[free], u[~free] = _solve(My, b - Mn @ nu), nu
    return u


def _normal_limits(p, lam, h, boundary, sign, apex) -> tuple[np.ndarray, np.ndarray]:
    """nu_f, nu_x (n_c,) from the stationary h (m,).  With w_i = D_i^-1 h_i + sign beta e_n
    (beta = nu / d_n): inside the cone w_i = 0 on the normal row, beta = -sign (D^-1 h)_n; on
    its boundary w_i on the complementarity plane w_i . v_i = 0, beta = -sign (D^-1 h_i . v_i)
    / v_n; 0 at the apex (not determined)."""
    ni, d = p.normal_index, p.cone_scaling
    hw = h / d
    beta = -sign * hw[ni]
    if np.any(boundary & (sign != 0)):
        v = d * lam
        vn = np.where(v[ni] > 0, v[ni], 1.0)
        beta = np.where(boundary, -sign * np.add.reduceat(hw * v, p.offsets[:-1]) / vn, beta)
    nu = np.where(apex | (sign == 0), 0.0, beta * d[ni])  # back to z's units
    return np.where(sign < 0, nu, 0.0), np.where(sign > 0, nu, 0.0)


def _equilibrium_basis(p: ForceProblem) -> tuple[np.ndarray, np.ndarray]:
    """(Y (6, r), V (m, r)) with y = Y eta and G^T y = V eta, V orthonormal: G = U S W^T
    (thin SVD, r the numerical rank), Y = U_r S_r^-1, V = W_r.  The equilibrium columns of
    the least squares are then of unit scale, and a moment G cannot make (rank(G) < 6, two
    hard contacts) has no column at all (as G^T's rounding noise, scaled up, it was fitted:
    y = 1e17)."""
    U, sv, Wt = np.linalg.svd(p.G, full_matrices=False)
    r = sv > RANK_RTOL * sv.max(initial=0.0)
    return U[:, r] / sv[r], Wt[r].T


def _states(p: ForceProblem, lam, s, t):
    """The active set read with threshold t: (apex, boundary, sign, joints, jsign)."""
    return (*_contact_states(p, lam, t * s), *_binding_joints(p, lam, s, t))


def _system(p: ForceProblem, lam, grad, states, tangent_weight, V):
    """The weighted, projected least-squares system (M, b) in (eta, nu of the binding
    joints) for the active set ``states`` (:func:`_states`), and ``states`` to unpack its
    solution with (module docstring)."""
    apex, boundary, sign, joints, jsign = states
    ray, normal, owner = _directions(p, lam, boundary, sign)
    d = p.cone_scaling
    # an equality row's column enters with sign +1 and a free multiplier (_unpack splits it)
    cols = [V, p.limit_rows.matrix[:, joints] * np.where(jsign == 0, 1.0, jsign)]
    cols = cols if joints.size else [V]
    B = np.column_stack([*cols, -grad]) / d[:, None]  # [M | b] in w coordinates
    # free rows: the apex blocks, and the normal row where a normal limit is active
    drop = apex[owner]
    drop[p.normal_index[sign != 0]] = True
    B[drop] = 0.0
    weight = np.where(boundary[owner], tangent_weight, OMEGA)[:, None]
    before = np.sqrt(np.einsum("ij,ij->j", B[:, :-1], B[:, :-1] * weight**2))
    if boundary.any():
        _project(B, ray, p, owner, 0.0)
        _project(B, normal, p, owner, OMEGA / tangent_weight)
    B *= weight
    M = B[:, :-1]
    # a column the projections annihilate (a joint that only pushes along a free direction)
    # is zero, not rounding noise to be scaled up and fitted
    M[:, np.sqrt(np.einsum("ij,ij->j", M, M)) <= 1e-10 * before] = 0.0
    return M, B[:, -1], states


def _unpack(p: ForceProblem, lam, grad, u, states, Y) -> dict[str, np.ndarray]:
    apex, boundary, sign, joints, jsign = states
    y, nu_j = Y @ u[: Y.shape[1]], u[Y.shape[1] :]
    n = p.limit_rows.n_rows
    nu_up, nu_lo = np.zeros(n), np.zeros(n)
    signed = np.where(jsign == 0, nu_j, jsign * nu_j)  # the row's nu_U - nu_L
    # an inequality row keeps its side (a negative nu shows as a dual residual); a free
    # equality nu splits by its sign into nu_U or nu_L >= 0
    up = (jsign > 0) | ((jsign == 0) & (nu_j > 0))
    lo = (jsign < 0) | ((jsign == 0) & (nu_j < 0))
    nu_up[joints[up]] = signed[up]
    nu_lo[joints[lo]] = -signed[lo]
    h = grad + p.G.T @ y
    if joints.size:
        h = h + p.limit_rows.matrix[:, joints] @ signed
    nu_min, nu_max = _normal_limits(p, lam, h, boundary, sign, apex)
    return {"y": y, "nu_lower": nu_lo, "nu_upper": nu_up, "nu_min": nu_min, "nu_max": nu_max}


def recover(
    problem: ForceProblem,
    lam: np.ndarray,
    grad: np.ndarray,
    s: float,
    t: float,
    seen: set[bytes] | None = None,
    thresholds: tuple[float, ...] = THRESHOLDS,
    stop: Callable[[], bool] | None = None,
) -> Iterator[tuple[int, dict[str, np.ndarray]]]:
    """(reading, candidate multipliers): the index of the active-set reading, and
    from_multipliers' keyword arguments (y, nu_lower, nu_upper, nu_min, nu_max) for the
    primal answer ``lam`` (m,) with objective gradient ``grad`` (m,), scale s [N] and
    relative set tolerance t, best guess first (module docstring):
    activity thresholds t, 10 t, 100 t, 1000 t in turn and, for each, boundary rows weighted
    1 then OMEGA (repeated active sets skipped), each solved plainly and, when that gives a
    negative joint multiplier, again with nu >= 0.  The caller keeps the first that holds.
    ``seen``: the active sets an earlier call read (updated), skipped here too;
    ``thresholds``: other multiples of t to read with; ``stop``: asked before each new
    reading is solved, True ends the readings (the caller's verdict on the earlier ones)."""
    p = problem
    Y, V = _equilibrium_basis(p)
    n_y = Y.shape[1]
    seen = set() if seen is None else seen
    reading = -1
    for thr in thresholds:
        states = _states(p, lam, s, thr * t)
        for weight in (1.0, OMEGA):
            key = b"".join(np.asarray(x).tobytes() for x in states) + bytes([weight > 1])
            if key in seen:  # a larger threshold read the same active set
                continue
            if stop is not None and stop():
                return
            seen.add(key)
            M, b, _ = _system(p, lam, grad, states, weight, V)
            reading += 1
            u = _solve(M, b)
            yield reading, _unpack(p, lam, grad, u, states, Y)
            free = np.concatenate([np.ones(n_y, dtype=bool), states[4] == 0])
            if np.any(u[~free] < 0):
                yield reading, _unpack(p, lam, grad, _solve_nonnegative(M, b, free), states, Y)

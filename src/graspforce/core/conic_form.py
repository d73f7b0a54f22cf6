"""The conic form of a force problem: the ONE place that turns a ForceProblem into constraint rows.

Every consumer (the Clarabel methods ``socp``/``lmi``/``socp_sum``, ``linear``, ``nonlinear``,
the closure margin, the real-time kernel, the robustness grip criterion) takes its rows from
here: a :class:`ConicForm` of a ForceProblem, or (for data that change per sample, the grip
criterion's perturbed G', J', mu') the raw-array builders :func:`equilibrium_rows`,
:func:`torque_rows`, :func:`normal_selector`, :func:`friction_rows` and the cone lists
:func:`linear_cones`, :func:`friction_cones` the form itself uses.  The interior-point
consumers without a zero cone (the real-time kernel, ``solve_many``'s compiled set-up,
``barrier``) take the limit rows as unit inequalities: :func:`unit_rows` of the form's
blocks, or on the arrays at once :func:`unit_limit_rows` (:func:`unit_limit_rows_many` for
a batch; the same rows).
With x = lambda (m,) and Clarabel's convention A x + s = b, s in K, the blocks are, in this
order (each only when it has rows):

    equilibrium    G lambda + s = -g           s in {0}^6                   [N, N m]
    equality       J_N^T lambda + s = N^T tau_0  s in {0}  (actuation: the torques the
                                                   mechanism cannot make; joins {0}^6)
    torque_upper   J^T lambda + s = tau_U      s >= 0   (finite limits)     [N m]
    torque_lower  -J^T lambda + s = -tau_L     s >= 0
    actuator_upper J_u^T lambda + s = u_U + Q_u tau_0    s >= 0   (u <= u_U)
    actuator_lower -J_u^T lambda + s = -(u_L + Q_u tau_0) s >= 0  (u >= u_L)
    min_normal    -l_n,i + s = -f_min,i        s >= 0   (f_min,i > 0)       [N]
    max_normal     l_n,i + s = f_max,i         s >= 0   (finite f_max,i)    [N]
    friction       -D_i lambda_i + s = 0       s in SOC(3 | 4)  (exact cones; ``lmi`` swaps
                                                                 in its PSD blocks)

D = :attr:`ForceProblem.cone_scaling` ((mu, 1, 1) per hard contact, (1, 1/mu, 1/mu, 1/mu_t)
per soft one).  The equality and actuator rows come from ``problem.limit_rows``
(:class:`graspforce.core.actuation.LimitRows`: J^T lambda = A u + C eta + tau_0 reduced to
rows on lambda); without an actuation there are none.  Each linear block is written as
"row <= b" exactly as it enters the Lagrangian of :mod:`graspforce.core.solution`, so the
duals Clarabel returns for these rows ARE the certificate's multipliers (y, nu_U, nu_L,
nu_f, nu_x), up to the load scaling below.
All matrices are scipy.sparse: memory is linear in the number of contacts.

Load scaling.  A solve divides the whole right-hand side by the load's force scale
sigma = max(|g|_inf, max f_min) (:func:`load_scale`), so the solver always sees a problem of
unit size (Clarabel's tolerances are partly absolute) and lambda = sigma x.  With the
objective f homogeneous of degree p in lambda (p = 2 for ||W lambda||^2, p = 1 for sum l_n)
the multipliers scale as sigma^(p-1).  Scaling a problem (load and limits) by k therefore
scales its answer by k, from micronewtons to meganewtons.

Clarabel's settings (:func:`settings`) and its status mapping (:func:`map_status`) live here
too, once.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import clarabel
import numpy as np
from scipy import sparse

from .status import Status

if TYPE_CHECKING:
    from .actuation import LimitRows
    from .problem import ForceProblem

__all__ = [
    "LIMITS",
    "RETRY_SETTINGS",
    "ConicForm",
    "LinearLimit",
    "Rows",
    "actuator_lower",
    "actuator_upper",
    "equality",
    "equilibrium_rows",
    "friction_cones",
    "friction_rows",
    "linear_cones",
    "load_scale",
    "map_status",
    "normal_selector",
    "settings",
    "torque_rows",
    "unit_limit_rows",
    "unit_limit_rows_many",
    "unit_rows",
]


# ------------------------------------------------------------------------- constraint kinds
@dataclass(frozen=True)
class LinearLimit:
    """The rows ``A lambda <= b`` of one constraint kind, each divided by ``row_scale``.

    ``index`` names what each row limits (joint index for torque rows, contact index for
    normal-force rows); ``of`` is "joint" or "contact".  The stored rows are the original
    ones divided by ``row_scale`` (> 0): torque row j by ||J_:,j||_1, so that a joint whose
    Jacobian column is 1e-9 (a tendon in N next to joints in N m) is held to the same
    relative accuracy by the solver as every other row.  The multiplier of an original row
    is the stored row's dual divided by its ``row_scale``.
    """

    name: str
    A: sparse.csr_matrix
    b: np.ndarray
    index: np.ndarray
    of: str
    row_scale: np.ndarray

    @property
    def n_rows(self) -> int:
        return int(self.index.size)

    def dense(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(A (n_rows, m) as a dense array, b (n_rows,), row_scale (n_rows,)): the stored
        rows, for consumers that work on dense data (the real-time kernel)."""
        return self.A.toarray(), self.b, self.row_scale


# ------------------------------------------------------- the rows, on raw arrays (one place)
def equilibrium_rows(G: np.ndarray, g: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(A, b) of G lambda + s = -g, s in {0}^6: A = G (6, m), b = -g [N, N m]."""
    return G, -np.asarray(g, dtype=float)


def torque_rows(
    J: np.ndarray, limit: np.ndarray, sign: float, joints: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Dense (A (len(joints), m), b, row_scale) of sign J_:,j^T lambda <= sign tau_j [N m] for
    the given joints, each row divided by its row_scale s_j = ||J_:,j||_1 (module docstring).

    A zero column's row reads 0 <= sign tau_j: it is scaled by |tau_j| to 0 <= +-1 (or by 1
    to 0 <= 0), so a huge limit on a joint no contact moves does not dwarf the other rows.
    """
    cols = J[:, joints]
    scale = np.abs(cols).sum(axis=0)
    lim = limit[joints]
    scale = np.where(scale > 0, scale, np.maximum(np.abs(lim), 1.0 * (lim == 0)))
    return sign * cols.T / scale[:, None], sign * lim / scale, scale


def unit_rows(
    A: np.ndarray, b: np.ndarray, winv: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Rows A lambda <= b as unit rows a^T x <= c in the scaled variables x = W lambda:
    a = W^-1 A_r / n_r, c = b_r / n_r, n_r = ||W^-1 A_r||_2 (unit rows keep an interior-point
    method's Hessian well scaled).  A row with n_r = 0 reads 0 <= b_r: it is dropped (always
    true, or, when b_r < 0, never: the caller's ``live`` mask tells which).

    Returns (a (q', m), c (q',), n (q',), live (q,) bool) over the q' rows with n_r > 0.
    """
    X = np.asarray(A, dtype=float) * winv
    n = np.sqrt(np.einsum("ij,ij->i", X, X))
    live = n > 0.0
    if live.all():  # the usual case: no copies
        return X / n[:, None], b / n, n, live
    return X[live] / n[live, None], b[live] / n[live], n[live], live


def unit_limit_rows(rows: LimitRows, winv: np.ndarray) -> tuple[np.ndarray, np.ndarray, bool]:
    """Every finite side of the limit rows (:class:`graspforce.core.actuation.LimitRows`) as a
    unit inequality a^T x <= c in x = W lambda, for the interior-point consumers without a
    zero cone (``barrier``; the real-time batch through :func:`unit_limit_rows_many`).

    The rows of :func:`torque_rows` (sign R_:,j^T lambda <= sign bound_j, +1 and the upper
    bound, -1 and the lower one) scaled as :func:`unit_rows` does: a = sign W^-1 R_:,j / n_j,
    c = sign bound_j / n_j, n_j = ||W^-1 R_:,j||_2, stacked by row j (joints, then actuators,
    then equality rows), the upper side first; an equality row (lower == upper) gives both
    sides.  A row no force moves (n_j = 0) is left out; ``never`` is True when one of them
    asks for 0 <= c < 0 (every load is then infeasible).  The same rows as the blocks of
    :class:`ConicForm` taken through :func:`unit_rows` (tests/test_batch_rows.py).

    Returns (a (q, m), c (q,), never).
    """
    a, c, _, never = unit_limit_rows_many([rows], [winv])
    return a.reshape(c.size, rows.matrix.shape[0]), c, bool(never[0])


def unit_limit_rows_many(
    rows: Sequence[LimitRows], winvs: Sequence[np.ndarray]
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """:func:`unit_limit_rows` of n problems at once (a batch's set-up; no Python loop over
    the rows): (a, c, q (n,), never (n,) bool), where problem i's q_i rows are a's next
    q_i m_i entries (row-major (q_i, m_i)) and c's next q_i entries."""
    n = len(rows)
    ms = np.array([r.matrix.shape[0] for r in rows], dtype=np.intp)
    ks = np.array([r.n_rows for r in rows], dtype=np.intp)
    if not ks.sum():
        return np.zeros(0), np.zeros(0), np.zeros(n, dtype=np.intp), np.zeros(n, dtype=bool)
    sizes = ms * ks
    R = np.concatenate([r.matrix.ravel() for r in rows])  # problem i: R_i (m_i, k_i) row-major
    winv = np.concatenate([np.asarray(w, dtype=float) for w in winvs])
    off, v0, k0 = (np.concatenate([[0], np.cumsum(x)[:-1]]) for x in (sizes, ms, ks))
    owner = np.repeat(np.arange(n), sizes)  # the problem of each entry of R
    local = np.arange(R.size) - off[owner]
    col = k0[owner] + local % ks[owner]  # entry (v, j) of R_i: stacked limit row k0_i + j
    X = R * winv[v0[owner] + local // ks[owner]]  # W^-1 R
    norm = np.sqrt(np.bincount(col, X * X, minlength=int(ks.sum())))
    upper = np.concatenate([r.upper for r in rows])
    lower = np.concatenate([r.lower for r in rows])
    signed = np.column_stack([upper, -lower])  # sign x bound of each side
    j, side = np.nonzero(np.isfinite(signed))  # row-major: by row, the upper side first
    c, nj = signed[j, side], norm[j]
    problem = np.repeat(np.arange(n), ks)[j]
    live = nj > 0.0
    never = np.bincount(problem[~live & (c < 0.0)], minlength=n) > 0
    j, side, c, nj, problem = j[live], side[live], c[live], nj[live], problem[live]
    # row r of the answer: the m entries of its column in X (stride k), times sign / n_j
    width = ms[problem]
    row = np.repeat(np.arange(j.size), width)
    step = np.arange(row.size) - np.repeat(np.cumsum(width) - width, width)
    src = off[problem][row] + step * ks[problem][row] + (j - k0[problem])[row]
    a = X[src] * ((1.0 - 2.0 * side) / nj)[row]
    return a, c / nj, np.bincount(problem, minlength=n), never


def normal_selector(normal_index: np.ndarray, contacts: np.ndarray, m: int) -> sparse.csr_matrix:
    """Rows e_{n,i}^T (len(contacts), m) picking l_n of the given contacts (``normal_index``:
    each contact's l_n position in the stacked lambda of length m)."""
    k = contacts.size
    return sparse.csr_matrix((np.ones(k), (np.arange(k), normal_index[contacts])), shape=(k, m))


def friction_rows(D: np.ndarray) -> sparse.csr_matrix:
    """-D lambda + s = 0, s in SOC per contact: the diagonal rows -D (m, m) of the exact
    cones in unit form (D: :func:`graspforce.core.contact.cone_scaling`)."""
    return sparse.diags(-np.asarray(D, dtype=float), format="csr")


def linear_cones(n_limit_rows: int, n_equality: int = 0) -> list[Any]:
    """Clarabel's cones of [equilibrium; limit rows]: {0}^(6 + e) for the equilibrium and
    the first e limit rows (equality rows), then R+^(n - e) (when n > e)."""
    cones: list[Any] = [clarabel.ZeroConeT(6 + int(n_equality))]
    if n_limit_rows > n_equality:
        cones.append(clarabel.NonnegativeConeT(int(n_limit_rows - n_equality)))
    return cones


def friction_cones(sizes: Any) -> list[Any]:
    """Clarabel's second-order cone of each contact's friction rows (size 3 or 4)."""
    return [clarabel.SecondOrderConeT(int(s)) for s in sizes]


# ------------------------------------------------------------- the limits of a ForceProblem
def _normal_selector(p: ForceProblem, contacts: np.ndarray) -> sparse.csr_matrix:
    return normal_selector(p.normal_index, contacts, p.n_vars)


def _empty_limit(p: ForceProblem, name: str, of: str) -> LinearLimit:
    empty = np.zeros(0)
    return LinearLimit(name, sparse.csr_matrix((0, p.n_vars)), empty, empty.astype(int), of, empty)


def _row_limit(
    p: ForceProblem, name: str, part: slice, side: str, of: str, keep: np.ndarray | None = None
) -> LinearLimit:
    """sign R_:,j^T lambda <= sign bound_j over the rows ``part`` of ``p.limit_rows`` where
    the bound is finite (and ``keep``, a mask over the part, holds) (:func:`torque_rows`; sign
    +1 for the "upper" side, -1 "lower"); ``index`` counts within the part (joint j,
    actuator j)."""
    rows = p.limit_rows
    if not rows.n_rows or part.stop == part.start:
        return _empty_limit(p, name, of)
    bound = (rows.upper if side == "upper" else rows.lower)[part]
    idx = np.flatnonzero(np.isfinite(bound) & (True if keep is None else keep))
    A, b, scale = torque_rows(rows.matrix[:, part], bound, 1.0 if side == "upper" else -1.0, idx)
    return LinearLimit(name, sparse.csr_matrix(A), b, idx, of, scale)


def torque_upper(p: ForceProblem) -> LinearLimit:
    """J^T lambda <= tau_U on the joints with a finite upper limit."""
    return _row_limit(p, "torque_upper", p.limit_rows.joints, "upper", "joint")


def torque_lower(p: ForceProblem) -> LinearLimit:
    """-J^T lambda <= -tau_L on the joints with a finite lower limit."""
    return _row_limit(p, "torque_lower", p.limit_rows.joints, "lower", "joint")


def actuator_upper(p: ForceProblem) -> LinearLimit:
    """J_u^T lambda <= u_U + Q_u tau_0 (u <= u_U) on the actuators with a finite upper limit
    (:class:`graspforce.Actuation`; none without an actuation)."""
    return _row_limit(p, "actuator_upper", p.limit_rows.actuators, "upper", "actuator")


def actuator_lower(p: ForceProblem) -> LinearLimit:
    """-J_u^T lambda <= -(u_L + Q_u tau_0) (u >= u_L) on the actuators with a finite lower
    limit."""
    return _row_limit(p, "actuator_lower", p.limit_rows.actuators, "lower", "actuator")


def equality(p: ForceProblem) -> LinearLimit:
    """J_N^T lambda = N^T tau_0: the joint torques the mechanism cannot make stay at the
    passive ones (ZERO-cone rows, each divided by ||J_N,:,j||_1 like a torque row).  A row
    whose column is exactly zero and whose right-hand side is 0 says nothing and is left out
    (one with b != 0 stays: no force meets it, and its ray says so)."""
    rows = p.limit_rows
    part = rows.equalities
    if part.stop == part.start:
        return _empty_limit(p, "equality", "equality")
    b = rows.upper[part]
    exact = rows.is_equality[part]
    idx = np.flatnonzero(exact & ((rows.scale[part] > 0) | (b != 0)))
    A, rhs, scale = torque_rows(rows.matrix[:, part], b, 1.0, idx)
    return LinearLimit("equality", sparse.csr_matrix(A), rhs, idx, "equality", scale)


def _relaxed(p: ForceProblem) -> np.ndarray:
    """Mask over the equality part: the rows relaxed by the actuation's tolerance."""
    rows = p.limit_rows
    return ~rows.is_equality[rows.equalities]


def equality_upper(p: ForceProblem) -> LinearLimit:
    """J_N^T lambda <= N^T tau_0 + e: the unreachable torques' upper side when the actuation
    has a tolerance e > 0 (:class:`graspforce.Actuation`; none otherwise)."""
    rows = p.limit_rows
    return _row_limit(p, "equality_upper", rows.equalities, "upper", "equality", _relaxed(p))


def equality_lower(p: ForceProblem) -> LinearLimit:
    """-J_N^T lambda <= -(N^T tau_0 - e): their lower side."""
    rows = p.limit_rows
    return _row_limit(p, "equality_lower", rows.equalities, "lower", "equality", _relaxed(p))


def min_normal(p: ForceProblem) -> LinearLimit:
    """-l_n,i <= -f_min,i on the contacts with f_min,i > 0 (l_n >= 0 is the cone's own)."""
    idx = np.flatnonzero(p.min_normal > 0)
    A, b = -_normal_selector(p, idx), -p.min_normal[idx]
    return LinearLimit("min_normal", A, b, idx, "contact", np.ones(idx.size))


def max_normal(p: ForceProblem) -> LinearLimit:
    """l_n,i <= f_max,i on the contacts with a finite ``max_normal``."""
    fmax = p.max_normal
    idx = np.zeros(0, dtype=int) if fmax is None else np.flatnonzero(np.isfinite(fmax))
    b = np.zeros(0) if fmax is None else fmax[idx].astype(float)
    return LinearLimit("max_normal", _normal_selector(p, idx), b, idx, "contact", np.ones(idx.size))


#: The certificate's name of each limit's multiplier (:mod:`graspforce.core.solution`).
_MULTIPLIER = {
    "torque_upper": "nu_upper",
    "torque_lower": "nu_lower",
    "actuator_upper": "nu_upper",
    "actuator_lower": "nu_lower",
    "equality_upper": "nu_upper",
    "equality_lower": "nu_lower",
    "min_normal": "nu_min",
    "max_normal": "nu_max",
}

#: The linear constraint kinds, in row order (the equality rows first: they join the
#: equilibrium's zero cone).
LIMITS = (equality, torque_upper, torque_lower, actuator_upper, actuator_lower, equality_upper,
          equality_lower, min_normal, max_normal)  # fmt: skip


# ------------------------------------------------------------------------------ the form
@dataclass
class Rows:
    """Stacked rows A lambda + s = b with their Clarabel cones and where each block lives.

    ``blocks[name] = (row slice, index array)`` for "equilibrium" and each present linear
    limit; ``cone_rows[i]`` is contact i's slice of friction rows.  b's equilibrium part is
    0 here (set b[:6] = -g for a load).
    """

    A: sparse.csr_matrix
    b: np.ndarray
    cones: list[Any]
    blocks: dict[str, tuple[slice, np.ndarray]] = field(default_factory=dict)
    cone_rows: list[slice] = field(default_factory=list)


def load_scale(problem: ForceProblem, g: np.ndarray) -> float:
    """sigma = max(|g|_inf, max f_min) [N]: the size a solve divides its data by (0 if none)."""
    return float(max(np.abs(g).max(), np.max(problem.min_normal, initial=0.0)))


class ConicForm:
    """The blocks of one ForceProblem, built once (module docstring).

    Attributes: ``equilibrium`` (6, m) sparse G; ``limits`` the non-empty
    :class:`LinearLimit` blocks in row order; ``cone_scaling`` D (m,); ``sizes`` and
    ``offsets`` of the contact blocks.
    """

    def __init__(self, problem: ForceProblem) -> None:
        self.problem = problem
        self.m = problem.n_vars
        self.equilibrium = sparse.csr_matrix(problem.G)
        self.limits = tuple(lim for lim in (f(problem) for f in LIMITS) if lim.n_rows)
        self.cone_scaling = problem.cone_scaling
        self.sizes = problem.sizes
        self.offsets = problem.offsets
        self.n_limit_rows = int(sum(lim.n_rows for lim in self.limits))
        eq = self.block("equality")
        #: the first n_equality_rows of the limit rows are equalities (zero cone), the rest
        #: inequalities "row <= b"
        self.n_equality_rows = 0 if eq is None else eq.n_rows
        if self.limits:
            self.limit_A = sparse.vstack([lim.A for lim in self.limits], format="csr")
            self.limit_b = np.concatenate([lim.b for lim in self.limits])
        else:
            self.limit_A, self.limit_b = sparse.csr_matrix((0, self.m)), np.zeros(0)

    def block(self, name: str) -> LinearLimit | None:
        """The limit block ``name`` ("torque_upper", ...), or None when it has no rows."""
        for lim in self.limits:
            if lim.name == name:
                return lim
        return None

    def limit_offset(self, name: str) -> int:
        """Where block ``name`` starts in the stacked limit rows (``limit_A``, and the limit
        part of the duals :meth:`multipliers` reads)."""
        row = 0
        for lim in self.limits:
            if lim.name == name:
                return row
            row += lim.n_rows
        raise KeyError(f"no {name!r} rows in this problem's conic form")

    def friction_soc(self) -> tuple[sparse.csr_matrix, list[Any]]:
        """-D lambda + s = 0, s in SOC per contact (the exact cones)."""
        return friction_rows(self.cone_scaling), friction_cones(self.sizes)

    def rows(self, friction: tuple[sparse.spmatrix, list[Any]] | None = None) -> Rows:
        """Every block stacked for Clarabel; ``friction`` (A, cones) defaults to the SOC rows."""
        A_lim, b_lim = self.limit_A, self.limit_b
        F, f_cones = self.friction_soc() if friction is None else friction
        A = sparse.vstack([self.equilibrium, A_lim, F], format="csr")
        b = np.concatenate([np.zeros(6), b_lim, np.zeros(F.shape[0])])
        cones = linear_cones(self.n_limit_rows, self.n_equality_rows)
        blocks = {"equilibrium": (slice(0, 6), np.arange(6))}
        row = 6
        for lim in self.limits:
            blocks[lim.name] = (slice(row, row + lim.n_rows), lim.index)
            row += lim.n_rows
        cone_rows = [
            slice(row + int(a), row + int(b)) for a, b in zip(self.offsets[:-1], self.offsets[1:])
        ]
        return Rows(A, b, cones + list(f_cones), blocks, cone_rows)

    def objective(self, kind: str = "quadratic") -> tuple[sparse.csc_matrix, np.ndarray]:
        """(P, q) with 1/2 x^T P x + q^T x = f(x): P = 2 W^2 for "quadratic" (||W lambda||^2),
        q = e_n for "sum" (sum of normal forces)."""
        p = self.problem
        if kind == "quadratic":
            return sparse.diags(2.0 * p.weights**2, format="csc"), np.zeros(self.m)
        q = np.zeros(self.m)
        q[p.normal_index] = 1.0
        return sparse.csc_matrix((self.m, self.m)), q

    def rhs(self, g: np.ndarray, sigma: float, n_friction: int) -> np.ndarray:
        """b for the load g, divided by sigma: [-g; limits' b; 0 (friction)] / sigma."""
        return np.concatenate([-g, self.limit_b, np.zeros(n_friction)]) / sigma

    def zero_is_feasible(self) -> bool:
        """True when lambda = 0 meets every linear limit (then a zero load has lambda = 0)."""
        e = self.n_equality_rows
        return bool(np.all(self.limit_b[:e] == 0) and np.all(self.limit_b[e:] >= 0))

    def multipliers(self, duals: np.ndarray, factor: float) -> dict[str, np.ndarray]:
        """The certificate's multipliers from the duals of [equilibrium; limits] rows.

        ``factor`` undoes the load scaling (sigma^(p-1), module docstring).  Returns y (6,),
        nu_upper/nu_lower over the problem's stacked limit rows (``problem.limit_rows``: the
        joints (k,) alone without an actuation) and nu_min/nu_max (n_c,), zeros where a limit
        is absent.  An equality row's dual is free: its positive part goes to nu_upper, its
        negative part to nu_lower (nu_U - nu_L is the row's multiplier).
        """
        p = self.problem
        rows = p.limit_rows
        out = {
            "y": factor * np.asarray(duals[:6], dtype=float),
            "nu_upper": np.zeros(rows.n_rows),
            "nu_lower": np.zeros(rows.n_rows),
            "nu_min": np.zeros(p.n_contacts),
            "nu_max": np.zeros(p.n_contacts),
        }
        start = {"joint": 0, "actuator": rows.actuators.start, "equality": rows.equalities.start}
        row = 6
        for lim in self.limits:
            nu = factor * np.asarray(duals[row : row + lim.n_rows], dtype=float) / lim.row_scale
            row += lim.n_rows
            if lim.name == "equality":
                at = start["equality"] + lim.index
                out["nu_upper"][at], out["nu_lower"][at] = np.maximum(nu, 0), np.maximum(-nu, 0)
                continue
            at = lim.index + start.get(lim.of, 0)
            out[_MULTIPLIER[lim.name]][at] = nu
        return out


# ---------------------------------------------------------------------------------- Clarabel
def settings(**overrides: Any) -> clarabel.DefaultSettings:
    """Quiet Clarabel settings that allow in-place data updates, tight tolerances.

    The data are of unit size (load scaling, module docstring), so Clarabel's absolute gap
    tolerance is relative to the problem in effect.
    """
    s = clarabel.DefaultSettings()
    s.verbose = False
    s.presolve_enable = False
    s.input_sparse_dropzeros = False
    s.tol_gap_abs = 1e-10
    s.tol_gap_rel = 1e-10
    s.tol_feas = 1e-10
    s.tol_ktratio = 1e-8
    s.max_iter = 200
    for key, value in overrides.items():
        setattr(s, key, value)
    return s


#: Settings a Clarabel method retries with, in turn, when its first answer is not certified
#: (an "optimal" whose certificate does not hold, NumericalError, MaxIterations, ...).
#: Clarabel regularises its KKT matrix by a static 1e-8 and relies on iterative refinement
#: to undo it; when torque limits are a tiny fraction of the load (0.01-0.1 N m beside
#: 1e9 N: rows whose right-hand side is 1e-11 of the unit-scaled data, so the feasible set is
#: a slab that thin), refinement cannot, and the iterates stop with a cone violation of
#: ~1e-6 s (AlmostSolved) or at NumericalError.  A smaller regularisation solves those to a
#: certified optimum (tests/solvers/test_numerical_edges.py); the default stays, because a
#: rank-deficient G (two hard contacts: dependent equilibrium rows) needs it.  The last
#: retry drops Ruiz equilibration, which rescales those rows by up to 1e11.
RETRY_SETTINGS: tuple[dict[str, Any], ...] = (
    {"static_regularization_constant": 1e-10},
    {"static_regularization_constant": 1e-12},
    {"equilibrate_enable": False},
)


_CLARABEL_STATUS = {
    "Solved": Status.OPTIMAL,
    "AlmostSolved": Status.OPTIMAL,
    "PrimalInfeasible": Status.INFEASIBLE,
    "AlmostPrimalInfeasible": Status.INFEASIBLE,
    "MaxIterations": Status.MAX_ITERATIONS,
    "MaxTime": Status.MAX_ITERATIONS,
}


@dataclass
class _Panicked:
    """What :func:`solve_clarabel` returns when Clarabel's Rust code panicked: no iterate, a
    status ("Panicked") that maps to numerical_error, the panic's text in ``message``."""

    message: str
    status: str = "Panicked"
    x: list = field(default_factory=list)
    z: list = field(default_factory=list)
    s: list = field(default_factory=list)
    iterations: int = 0
    obj_val: float = float("nan")
    solve_time: float = 0.0


def solve_clarabel(solver: Any) -> Any:
    """``solver.solve()``, with a panic of Clarabel's Rust code (pyo3's PanicException, a
    BaseException: measured on an LMI retry just past a capacity, "Eigval error" in the PSD
    cone's step length) turned into a numerical_error result instead of a traceback."""
    try:
        return solver.solve()
    except (KeyboardInterrupt, SystemExit, GeneratorExit):
        raise
    except BaseException as e:  # pyo3 raises a Rust panic as a BaseException
        return _Panicked(message=f"{type(e).__name__}: {e}")


def status_name(status: Any) -> str:
    """Clarabel's SolverStatus as its bare name ("Solved", "PrimalInfeasible", ...)."""
    return str(status).split(".")[-1]


def map_status(status: Any) -> Status:
    """Clarabel's SolverStatus -> one of graspforce's statuses (before certification)."""
    return _CLARABEL_STATUS.get(status_name(status), Status.NUMERICAL_ERROR)

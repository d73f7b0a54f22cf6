"""How a hand's actuators and passive elements make its joint torques.

The joint torques the contacts need, tau = J^T lambda [N m] (k joints), come from the
hand's actuators, its rigid couplings and its passive elements:

    J^T lambda = A u + C eta + tau_0,     u_L <= u <= u_U,     eta free,

with A (k, p) the map from the p actuator forces u (in each actuator's own unit: N m for a
joint motor, N for a tendon) to joint torques (gears, tendon moment arms), C (k, r) the
directions of the r rigid couplings (a fixed tendon with a tight length range, a joint
equality: their forces eta take any value) and tau_0 (k,) the passive torques at the posture
(springs, the hand's own weight when asked) [N m].  Fully actuated joints are A = I, C empty,
tau_0 = 0: the torque limits of :class:`graspforce.ForceProblem`.

With M = [A C] of full column rank (p + r <= k), tau - tau_0 determines (u, eta) uniquely
when it lies in range(M), so the constraints on lambda are rows on J^T lambda alone:

    u_L + Q_u tau_0 <= Q_u J^T lambda <= u_U + Q_u tau_0       (p limit rows)
    N^T J^T lambda = N^T tau_0                                  (k - p - r equality rows)

where Q = M^+ ((p + r), k), Q_u its first p rows, and N (k, k - p - r) an orthonormal basis
of null(M^T): the joint torques the mechanism cannot make.  An underactuated hand has
k - p - r > 0 such rows, which may fix its grip.  Dependent columns of M (redundant
actuators, antagonistic tendons) would leave u undetermined and are refused.

A ``tolerance`` e >= 0 [N m] relaxes the equality rows to

    |(N N^T (J^T lambda - tau_0))_j| <= e        at every joint j

(the torque the mechanism cannot make, per joint, at most e): a real mechanism absorbs a
small mismatch by deflecting (a posture that came from a simulation is never exactly
symmetric, and two fingers whose mechanisms each fix the same squeeze then disagree by
micro-newton-metres).  With e = 0 (the default) they are exact.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ..errors import DimensionError, InputError
from .checks import check_matrix, check_vector
from .tolerances import RANK_RTOL


class Actuation:
    """Actuators (A, limits), rigid couplings C and passive torques tau_0 of a hand.

    Parameters
    ----------
    matrix : (k, p) A: actuator forces to joint torques (tau = A u) [N m per actuator unit].
    lower, upper : (p,) actuator force limits u_L <= u <= u_U; +/-inf for an unlimited side.
    couplings : (k, r) C, the joint-torque directions of rigid couplings (forces free), or
        ``None`` (no couplings).
    offset : (k,) tau_0, passive joint torques at the posture [N m], or ``None`` (zero).
    tolerance : e >= 0 [N m], how far the torques the mechanism cannot make may stray from
        the passive ones (module docstring; default 0: exact equality rows).

    Immutable: the arrays are read-only.
    """

    def __init__(
        self,
        matrix: ArrayLike,
        lower: ArrayLike,
        upper: ArrayLike,
        couplings: ArrayLike | None = None,
        offset: ArrayLike | None = None,
        tolerance: float = 0.0,
    ):
        A = check_matrix("actuation matrix A", matrix, (None, None))
        k, p = A.shape
        if k == 0 or p == 0:
            raise DimensionError(
                f"actuation matrix A must have at least one joint row and one actuator "
                f"column, got shape {A.shape}"
            )
        lo = check_vector("actuator lower limits [u]", lower, p, allow_inf=True)
        hi = check_vector("actuator upper limits [u]", upper, p, allow_inf=True)
        bad = np.nonzero(lo > hi)[0]
        if bad.size:
            raise InputError(
                f"actuator lower limits must not exceed the upper ones; violated at "
                f"actuator(s) {bad.tolist()}"
            )
        if np.any(lo == np.inf) or np.any(hi == -np.inf):
            raise InputError("an actuator's lower limit cannot be +inf nor its upper -inf")
        if couplings is None:
            C = np.zeros((k, 0))
        else:
            C = check_matrix("couplings C", couplings, (k, None))
        tau0 = np.zeros(k) if offset is None else check_vector("offset tau_0 [N m]", offset, k)
        self.matrix, self.lower, self.upper, self.couplings, self.offset = A, lo, hi, C, tau0
        self.tolerance = _tolerance(tolerance)
        self._solve_map, self._unreachable = _reduce(np.hstack([A, C]))
        for arr in (A, lo, hi, C, tau0, self._solve_map, self._unreachable):
            arr.setflags(write=False)

    @classmethod
    def fully_actuated(cls, lower: ArrayLike, upper: ArrayLike) -> Actuation:
        """One actuator per joint (A = I): the same rows as torque limits."""
        lo = np.atleast_1d(np.asarray(lower, dtype=float))
        return cls(np.eye(lo.size), lower, upper)

    # ----------------------------------------------------------------- sizes
    @property
    def n_joints(self) -> int:
        """k, the number of joints (rows of A)."""
        return self.matrix.shape[0]

    @property
    def n_actuators(self) -> int:
        """p, the number of actuators (columns of A)."""
        return self.matrix.shape[1]

    @property
    def n_couplings(self) -> int:
        """r, the number of rigid couplings (columns of C)."""
        return self.couplings.shape[1]

    @property
    def n_unreachable(self) -> int:
        """k - p - r: joint-torque directions the mechanism cannot make (equality rows)."""
        return self._unreachable.shape[1]

    def __repr__(self) -> str:
        return (
            f"Actuation({self.n_joints} joints, {self.n_actuators} actuators, "
            f"{self.n_couplings} couplings, {self.n_unreachable} unreachable directions"
            + (f", tolerance {self.tolerance:g} N m)" if self.tolerance else ")")
        )

    # ----------------------------------------------------------------- rows on lambda
    def limit_rows(self, jacobian: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(J_u (m, p), lo (p,), hi (p,)) with lo <= J_u^T lambda <= hi  <=>  u_L <= u <= u_U.

        J_u = J Q_u^T, lo = u_L + Q_u tau_0, hi = u_U + Q_u tau_0 (inf stays inf).
        """
        Qu = self._solve_map[: self.n_actuators]
        shift = Qu @ self.offset
        return self._checked(jacobian) @ Qu.T, self.lower + shift, self.upper + shift

    def equality_rows(self, jacobian: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(J_N (m, e), lower (e,), upper (e,)) with lower <= J_N^T lambda <= upper: tau in
        range(M) + tau_0, exactly or within the tolerance.

        Exact (tolerance 0): J_N = J N, lower = upper = N^T tau_0, e = k - p - r.  With a
        tolerance t > 0, per joint j that the unreachable torques reach (P_jj > 0, P = N N^T
        the projection onto them): J_N = J P_:,j, bounds (P tau_0)_j -/+ t, so that no joint
        sees more than t [N m] of torque the mechanism cannot make (P, unlike N, does not
        depend on the basis chosen for null(M^T)).  Empty (m, 0) when M spans every torque.
        """
        N, J = self._unreachable, self._checked(jacobian)
        if not self.tolerance:
            b = N.T @ self.offset
            return J @ N, b, b.copy()
        P = N @ N.T
        reach = np.flatnonzero(np.diag(P) > RANK_RTOL)
        b = (P @ self.offset)[reach]
        return J @ P[:, reach], b - self.tolerance, b + self.tolerance

    def actuator_forces(self, torques: np.ndarray) -> np.ndarray:
        """u = Q_u (tau - tau_0) (p,): the actuator forces that make the joint torques tau."""
        return self._solve_map[: self.n_actuators] @ (np.asarray(torques, float) - self.offset)

    def coupling_forces(self, torques: np.ndarray) -> np.ndarray:
        """eta (r,): the coupling forces that, with u, make the joint torques tau."""
        return self._solve_map[self.n_actuators :] @ (np.asarray(torques, float) - self.offset)

    def _checked(self, jacobian: np.ndarray) -> np.ndarray:
        if jacobian.shape[1] != self.n_joints:
            raise DimensionError(
                f"the actuation has {self.n_joints} joint rows but the jacobian has "
                f"{jacobian.shape[1]} joint columns"
            )
        return jacobian


def _tolerance(value: object) -> float:
    """The equality rows' tolerance e [N m]: a finite number >= 0."""
    try:
        e = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        e = float("nan")
    if isinstance(value, bool) or not (np.isfinite(e) and e >= 0):
        raise InputError(f"actuation tolerance [N m] must be a finite number >= 0, got {value!r}")
    return e


def _reduce(M: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(Q = M^+ (p + r, k), N (k, k - p - r) orthonormal basis of null(M^T)).

    Refuses an M whose columns, each scaled to unit length (units differ per actuator), are
    dependent (smallest singular value below RANK_RTOL times the largest), or that has a zero
    column (an actuator that moves no joint), naming the rank.
    """
    k, n = M.shape
    if n > k:
        raise InputError(
            f"the actuation has {n} actuators and couplings for {k} joints: more than the "
            "joints can take independently (redundant actuation is not supported)"
        )
    # the rank test on unit columns: a tendon's moment arms [m] beside a motor's gear ratio
    # (1e-2 next to 1e2) are not "nearly dependent"; M^+ = diag(1/c) (M diag(1/c))^+
    c = np.linalg.norm(M, axis=0)
    unit = M / np.where(c > 0, c, 1.0)
    u, s, vt = np.linalg.svd(unit, full_matrices=True)
    rank = int(np.sum(s > RANK_RTOL * s[0])) if s.size and s[0] > 0 else 0
    if rank < n or np.any(c == 0):
        raise InputError(
            f"the actuation's columns [A C] are dependent (rank {min(rank, int(np.sum(c > 0)))} "
            f"of {n}): redundant actuators or couplings (or a zero column) would leave the "
            "actuator forces undetermined; combine them into one column each"
        )
    Q = ((vt.T / s) @ u[:, :n].T) / c[:, None]
    return Q, u[:, n:].copy()


# ------------------------------------------------------------------ the stacked limit rows
class LimitRows:
    """Every linear row on the joint side of a problem, stacked:  lower <= R^T lambda <= upper.

    R (m, n) = [J | J_u | J_N] with n = k + p + e:

    - rows ``joints`` (0..k): tau = J^T lambda within the torque limits [tau_L, tau_U] [N m]
      (+/-inf where a side is unlimited; all infinite when only an actuation is given);
    - rows ``actuators`` (k..k+p): J_u^T lambda within u_L + Q_u tau_0 .. u_U + Q_u tau_0,
      i.e. u_L <= u <= u_U (:meth:`Actuation.limit_rows`; in each actuator's unit);
    - rows ``equalities`` (k+p..n): J_N^T lambda = N^T tau_0, lower == upper
      (:meth:`Actuation.equality_rows`; the torques the mechanism cannot make), or within
      (P tau_0)_j -/+ e, one row per joint the unreachable torques reach, when the actuation
      has a tolerance e > 0 (then ordinary two-sided rows: :attr:`is_equality` is False).

    Without an actuation n = k and the rows are exactly the torque limits, so a consumer
    that handles torque rows through this object handles actuators for free.  An equality
    row is the pair of inequalities lower <= r^T lambda <= upper with lower == upper: its
    two multipliers nu_U, nu_L >= 0 enter every Lagrangian only as nu_U - nu_L, a free
    multiplier (so the certificate is exact); solvers that cannot take a zero-width pair
    (interior-point inequality rows) must pose them as true equalities.
    ``scale`` (n,) = ||R_:,j||_1 [m]: what unit forces make on row j at most.
    """

    def __init__(self, matrix, lower, upper, n_joints: int, n_actuators: int) -> None:
        self.matrix, self.lower, self.upper = matrix, lower, upper
        self.n_joints, self.n_actuators = n_joints, n_actuators
        self.scale = np.abs(matrix).sum(axis=0)
        for arr in (matrix, lower, upper, self.scale):
            arr.setflags(write=False)

    @property
    def n_rows(self) -> int:
        return int(self.lower.size)

    @property
    def n_equalities(self) -> int:
        return self.n_rows - self.n_joints - self.n_actuators

    @property
    def joints(self) -> slice:
        return slice(0, self.n_joints)

    @property
    def actuators(self) -> slice:
        return slice(self.n_joints, self.n_joints + self.n_actuators)

    @property
    def equalities(self) -> slice:
        return slice(self.n_joints + self.n_actuators, self.n_rows)

    @property
    def is_equality(self) -> np.ndarray:
        """(n,) bool: the exact equality rows (lower == upper; none when relaxed by a
        tolerance)."""
        out = np.zeros(self.n_rows, dtype=bool)
        part = self.equalities
        out[part] = self.lower[part] == self.upper[part]
        return out

    def values(self, lam: np.ndarray) -> np.ndarray:
        """R^T lambda (n,)."""
        return self.matrix.T @ lam

    def excess(self, lam: np.ndarray) -> np.ndarray:
        """(n,) max(R^T lambda - upper, lower - R^T lambda, 0) (|residual| on equality rows)."""
        v = self.values(lam)
        with np.errstate(invalid="ignore"):
            return np.maximum.reduce([v - self.upper, self.lower - v, np.zeros(self.n_rows)])


def limit_rows(
    jacobian: np.ndarray | None,
    torque_lower: np.ndarray | None,
    torque_upper: np.ndarray | None,
    actuation: Actuation | None,
    n_vars: int,
) -> LimitRows:
    """The :class:`LimitRows` of a problem's Jacobian, torque limits and actuation (none,
    shape (n_vars, 0), without a Jacobian)."""
    if jacobian is None:
        return LimitRows(np.zeros((n_vars, 0)), np.zeros(0), np.zeros(0), 0, 0)
    k = jacobian.shape[1]
    mats, lows, ups = [jacobian], [torque_lower], [torque_upper]
    p = 0
    if actuation is not None:
        Ju, lo, hi = actuation.limit_rows(jacobian)
        JN, e_lo, e_hi = actuation.equality_rows(jacobian)
        mats += [Ju, JN]
        lows += [lo, e_lo]
        ups += [hi, e_hi]
        p = actuation.n_actuators
    return LimitRows(
        np.ascontiguousarray(np.hstack(mats)), np.concatenate(lows), np.concatenate(ups), k, p
    )

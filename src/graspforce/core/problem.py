"""The force problem (what every solver solves); its answer is in :mod:`graspforce.core.solution`.

Problem (paper eq. 9, with the friction safety factor eta and the normal force limits):

    minimise    ||W lambda||^2                      (W = 1, or torsion_weight on l_m)
    subject to  G lambda = -g                       equilibrium (eq. 1)      [N, N m]
                lambda_i in K_i(mu_i/eta, mu_t,i/eta)  exact friction cones (eqs. 6, 14)
                f_min,i <= l_n,i <= f_max,i         normal force limits       [N]
                tau_L <= J^T lambda <= tau_U        joint torques (eq. 4)     [N m]
                J^T lambda = A u + C eta + tau_0,   the actuation (optional)
                u_L <= u <= u_U, eta free           (:class:`graspforce.Actuation`)

with eta >= 1 the friction safety factor.  Because -G^+ g is orthogonal to null(G), this is
the paper's "minimise lambda_int^T lambda_int" (eqs. 10-12): a strictly convex SOCP with a
unique optimum.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..errors import DimensionError, InputError
from .actuation import Actuation, LimitRows, limit_rows
from .checks import COEFFICIENT_RANGE, check_matrix, check_number, check_vector
from .contact import cone_scaling
from .contact_model import ContactModel, block_offsets
from .contact_model import sizes as model_sizes
from .grasp import Grasp, null_space_basis, pseudo_inverse

__all__ = ["MAX_LOAD", "ForceProblem"]

#: Largest load entry accepted [N, N m]: objectives are squared forces, and 1e300 is still
#: a double (answers scale with the load over the whole range below it).
MAX_LOAD = 1e150


def _is_scalar(value: object) -> bool:
    """True for one value (a number, or what is to be refused as one: text, None, ...)."""
    return not isinstance(value, (list, tuple, np.ndarray)) or np.ndim(value) == 0


def _per_contact(name: str, value: object, n: int, *, positive: bool) -> np.ndarray:
    """A scalar (broadcast) or one value per contact, finite, > 0 (``positive``) or >= 0."""
    if _is_scalar(value):
        arr = np.full(n, check_number(name, value, "a number or one number per contact"))
    else:
        arr = check_vector(name, value, n)
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{name} must be finite, got {arr.tolist()}")
    if positive and np.any(arr <= 0):
        raise InputError(f"{name} must be > 0 for every contact, got {arr.tolist()}")
    if not positive and np.any(arr < 0):
        raise InputError(f"{name} must be >= 0 for every contact, got {arr.tolist()}")
    return arr


def _soft_torsion(value: object, models: tuple[str, ...]) -> np.ndarray:
    """mu_t per contact [m]: > 0 for soft contacts; hard contacts' entries are ignored
    (None, NaN or 0 allowed there) and stored as NaN."""
    soft = np.array([md.soft for md in models])
    if not soft.any():
        return np.full(len(models), np.nan)
    if value is None:
        raise InputError("soft-finger contacts need torsion = mu_t [m] > 0")
    if _is_scalar(value):
        t = _per_contact("torsion (mu_t) [m]", value, len(models), positive=True)
    else:
        raw = [np.nan if v is None else v for v in value]  # type: ignore[union-attr]
        t = check_vector("torsion (mu_t) [m]", raw, len(models), finite=False)
        bad = soft & ~(np.isfinite(t) & (t > 0))
        if bad.any():
            raise InputError(
                "torsion (mu_t) [m] must be a finite number > 0 for every soft contact; "
                f"got {t.tolist()} (bad at contact(s) {np.nonzero(bad)[0].tolist()})"
            )
    _in_coefficient_range("torsion (mu_t) [m]", t[soft])
    return np.where(soft, t, np.nan)


def _in_coefficient_range(name: str, values: np.ndarray) -> np.ndarray:
    """``values`` when all lie in COEFFICIENT_RANGE (else 1/mu or mu l_n overflows)."""
    low, high = COEFFICIENT_RANGE
    bad = ~((values >= low) & (values <= high))
    if bad.any():
        raise InputError(
            f"{name} must be a finite number > 0 in [{low:g}, {high:g}] for every contact; got "
            f"{values[bad][:6].tolist()} (at contact(s) {(np.flatnonzero(bad)[:6] + 1).tolist()})"
        )
    return values


def _within_max_load(name: str, values: np.ndarray) -> None:
    """Refuse finite entries beyond :data:`MAX_LOAD` (their squares leave the double range)."""
    big = np.isfinite(values) & (np.abs(values) > MAX_LOAD)
    if big.any():
        raise InputError(
            f"{name} entries must be at most {MAX_LOAD:g} in size (inf for no limit), got "
            f"{values[big][:6].tolist()} (at entry {(np.flatnonzero(big)[:6] + 1).tolist()})"
        )


def _max_normal(value: object, min_normal: np.ndarray) -> np.ndarray | None:
    """f_max per contact [N] (+inf: no limit), > 0 and >= f_min; None when not given."""
    if value is None:
        return None
    nc = min_normal.size
    name = "max_normal [N]"
    if _is_scalar(value):
        arr = np.full(nc, check_number(name, value, "a number or one per contact"))
    else:
        arr = check_vector(name, value, nc, allow_inf=True)
    bad = np.isnan(arr) | (arr <= 0) | (arr < min_normal)
    if bad.any():
        raise InputError(
            "max_normal [N] must be > 0 (inf for no limit) and >= min_normal at every contact; "
            f"got {arr.tolist()} (bad at contact(s) {(np.flatnonzero(bad) + 1).tolist()})"
        )
    return arr


def _number(name: str, value: object, low: float, allowed: str, high: float = np.inf) -> float:
    x = check_number(name, value, allowed)
    if not np.isfinite(x) or not low <= x <= high:
        raise InputError(f"{name} must be {allowed}, got {value!r}")
    return x


def _checked_actuation(actuation: object, jacobian: np.ndarray | None) -> Actuation | None:
    """The actuation, checked against the Jacobian (it needs one, with one column per joint)."""
    if actuation is None:
        return None
    if not isinstance(actuation, Actuation):
        raise InputError(
            f"actuation must be a graspforce.Actuation (or None), got {type(actuation).__name__}"
        )
    if jacobian is None:
        raise InputError(
            "an actuation needs a jacobian: its rows act on the joint torques tau = J^T lambda"
        )
    if actuation.n_joints != jacobian.shape[1]:
        raise DimensionError(
            f"the actuation has {actuation.n_joints} joint rows but the jacobian has "
            f"{jacobian.shape[1]} joint columns; they must match"
        )
    return actuation


class ForceProblem:
    """A grasp (or raw G) with its friction, torque and margin constraints.

    Parameters
    ----------
    grasp : :class:`Grasp`.
    jacobian : (m, k) hand Jacobian in contact frames (rows stacked as lambda; zero rows for
        palm contacts), or ``None``.  Joint torques are tau = J^T lambda [N m].
    torque_lower, torque_upper : (k,) [N m] limits; +/-inf for an unlimited side.  Required
        together with a Jacobian to limit torques; a Jacobian alone only reports torques.
    min_normal : [N] scalar or (n_c,) minimum normal force per contact.
    max_normal : [N] scalar or (n_c,) maximum normal force per contact (+inf: none), or
        ``None`` (no limits; the attribute is then None).
    friction_safety : eta in [1, 1e6]; plan with mu/eta and mu_t/eta.
    torsion_weight : w >= 0, objective uses (w l_m)^2 for soft contacts (1 = plain ||lambda||^2).
    actuation : :class:`graspforce.Actuation` or ``None``.  The joint torques come from the
        hand's actuators, couplings and springs: J^T lambda = A u + C eta + tau_0 with
        u_L <= u <= u_U; reduced to rows on lambda (p actuator limit rows and k - p - r
        equality rows; :attr:`limit_rows`).  Needs a Jacobian with one column per joint.
        ``None``: the joints are the actuators (only the torque limits apply).  Torque
        limits given as well are kept as extra rows: tau_L <= J^T lambda <= tau_U bounds the
        total joint torque (e.g. what a joint's structure takes) besides the actuators'.

    Problems are immutable (arrays are read-only) and hold no solver state: solvers are
    separate objects (:func:`graspforce.get_solver`).
    """

    def __init__(
        self,
        grasp: Grasp,
        jacobian: ArrayLike | None = None,
        torque_lower: ArrayLike | None = None,
        torque_upper: ArrayLike | None = None,
        min_normal: ArrayLike = 0.0,
        friction_safety: float = 1.0,
        torsion_weight: float = 1.0,
        max_normal: ArrayLike | None = None,
        actuation: Actuation | None = None,
    ):
        if not isinstance(grasp, Grasp):
            raise InputError(f"grasp must be a graspforce.Grasp, got {type(grasp).__name__}")
        contacts = grasp.contacts
        torsion = [c.torsion if c.model.soft else np.nan for c in contacts]
        self._setup(
            grasp._grasp_matrix,
            tuple(c.model for c in contacts),
            np.array([c.mu for c in contacts]),
            np.array(torsion, dtype=float),
            jacobian,
            torque_lower,
            torque_upper,
            min_normal,
            friction_safety,
            torsion_weight,
            max_normal,
            actuation,
        )
        self.grasp: Grasp | None = grasp

    @classmethod
    def from_matrices(
        cls,
        grasp_matrix: ArrayLike,
        models: str | Sequence[str],
        mu: ArrayLike,
        torsion: ArrayLike | None = None,
        jacobian: ArrayLike | None = None,
        torque_lower: ArrayLike | None = None,
        torque_upper: ArrayLike | None = None,
        min_normal: ArrayLike = 0.0,
        friction_safety: float = 1.0,
        torsion_weight: float = 1.0,
        max_normal: ArrayLike | None = None,
        actuation: Actuation | None = None,
    ) -> ForceProblem:
        """Build a problem from a raw grasp matrix G (6, m) and per-contact cone parameters.

        ``models`` is one of "hard"/"soft" for all contacts or one per contact; the column
        blocks of G follow it (3 columns per hard, 4 per soft contact, ordered n, t, o, m).
        ``mu`` and ``torsion`` [m] are scalars or per contact (torsion only needed for soft).
        """
        G = check_matrix("grasp matrix G", grasp_matrix, (6, None))
        m = G.shape[1]
        if isinstance(models, str):
            every = ContactModel.parse(models, "models")
            if m % every.size:
                raise DimensionError(
                    f"G has {m} columns, not a multiple of {every.size} for all-{every} contacts"
                )
            models = (every,) * (m // every.size)
        models = tuple(ContactModel.parse(md, "each model") for md in models)
        if not models:
            raise InputError("a problem needs at least one contact")
        expected = sum(md.size for md in models)
        if expected != m:
            raise DimensionError(
                f"G has {m} columns but the contact models need {expected} "
                "(3 per hard, 4 per soft contact)"
            )
        nc = len(models)
        mu_arr = _in_coefficient_range("mu", _per_contact("mu", mu, nc, positive=True))
        tors = _soft_torsion(torsion, models)
        self = cls.__new__(cls)
        self._setup(
            G,
            models,
            mu_arr,
            tors,
            jacobian,
            torque_lower,
            torque_upper,
            min_normal,
            friction_safety,
            torsion_weight,
            max_normal,
            actuation,
        )
        self.grasp = None
        return self

    def _setup(
        self,
        G: np.ndarray,
        models: tuple[ContactModel, ...],
        mu: np.ndarray,
        torsion: np.ndarray,
        jacobian: ArrayLike | None,
        torque_lower: ArrayLike | None,
        torque_upper: ArrayLike | None,
        min_normal: ArrayLike,
        friction_safety: float,
        torsion_weight: float,
        max_normal: ArrayLike | None = None,
        actuation: Actuation | None = None,
    ) -> None:
        nc = len(models)
        self.models = models
        self.sizes = model_sizes(models)
        self.offsets = block_offsets(self.sizes)
        self.n_contacts = nc
        self.n_vars = int(self.offsets[-1])
        self.G = np.array(G, dtype=float)
        self.mu_given = mu.copy()
        self.torsion_given = torsion.copy()
        # eta <= 1e6 keeps mu / eta inside the double range the cones need (COEFFICIENT_RANGE)
        eta = _number(
            "friction_safety (eta)", friction_safety, 1.0, "a finite number in [1, 1e6]", 1e6
        )
        self.friction_safety = eta
        self.mu = mu / eta
        self.torsion = torsion / eta
        w = _number("torsion_weight", torsion_weight, 0.0, "a finite number >= 0")
        self.torsion_weight = w
        self.min_normal = _per_contact("min_normal [N]", min_normal, nc, positive=False)
        _within_max_load("min_normal [N]", self.min_normal)
        self.max_normal = _max_normal(max_normal, self.min_normal)
        if self.max_normal is not None:
            _within_max_load("max_normal [N]", self.max_normal)
        self.jacobian: np.ndarray | None = None
        self.torque_lower: np.ndarray | None = None
        self.torque_upper: np.ndarray | None = None
        if jacobian is not None:
            J = check_matrix("jacobian", jacobian, (None, None))
            if J.shape[1] == 0:
                raise DimensionError(
                    f"jacobian has no columns (shape {J.shape}); give one column per joint, "
                    "or jacobian=None for a problem without joints"
                )
            if J.shape[0] != self.n_vars:
                raise DimensionError(
                    f"jacobian must have one row per force component ({self.n_vars} rows for "
                    f"these contacts: 3 per hard, 4 per soft), got {J.shape[0]} rows"
                )
            self.jacobian = J
            k = J.shape[1]
            lo = -np.inf * np.ones(k) if torque_lower is None else torque_lower
            hi = np.inf * np.ones(k) if torque_upper is None else torque_upper
            lo = check_vector("torque_lower [N m]", lo, k, allow_inf=True)
            hi = check_vector("torque_upper [N m]", hi, k, allow_inf=True)
            bad = np.nonzero(lo > hi)[0]
            if bad.size:
                raise InputError(
                    "torque_lower must not exceed torque_upper; violated at joint(s) "
                    f"{bad.tolist()}"
                )
            if np.any(lo == np.inf) or np.any(hi == -np.inf):
                raise InputError("torque_lower cannot be +inf and torque_upper cannot be -inf")
            _within_max_load("torque_lower [N m]", lo)
            _within_max_load("torque_upper [N m]", hi)
            self.torque_lower, self.torque_upper = lo, hi
        elif torque_lower is not None or torque_upper is not None:
            raise InputError("torque limits need a jacobian (tau = J^T lambda)")
        self.actuation = _checked_actuation(actuation, self.jacobian)
        for arr in (self.G, self.mu, self.torsion, self.min_normal, self.sizes, self.offsets):
            arr.setflags(write=False)
        for arr in (self.jacobian, self.torque_lower, self.torque_upper, self.max_normal):
            if arr is not None:
                arr.setflags(write=False)

    # ----------------------------------------------------------------- derived data
    def __repr__(self) -> str:
        kinds = {md: self.models.count(md) for md in ("hard", "soft") if md in self.models}
        tl = "with" if self.has_torque_limits else "without"
        act = "" if self.actuation is None else f", {self.actuation!r}"
        return f"ForceProblem({self.n_contacts} contacts {kinds}, {tl} torque limits{act})"

    @property
    def n_joints(self) -> int:
        return 0 if self.jacobian is None else self.jacobian.shape[1]

    @cached_property
    def limit_rows(self) -> LimitRows:
        """Every row on J^T lambda stacked: lower <= R^T lambda <= upper, R = [J | J_u | J_N]
        (torque limits, actuator limits, the mechanism's equality rows;
        :class:`graspforce.core.actuation.LimitRows`).  Without an actuation: the torque rows."""
        return limit_rows(
            self.jacobian, self.torque_lower, self.torque_upper, self.actuation, self.n_vars
        )

    @property
    def n_actuators(self) -> int:
        """p, the actuation's number of actuators (0 without one)."""
        return 0 if self.actuation is None else self.actuation.n_actuators

    @property
    def has_torque_limits(self) -> bool:
        if self.jacobian is None:
            return False
        return bool(
            np.any(np.isfinite(self.torque_lower)) or np.any(np.isfinite(self.torque_upper))
        )

    @cached_property
    def normal_index(self) -> np.ndarray:
        """(n_c,) index of each contact's l_n in the stacked lambda."""
        return self.offsets[:-1].copy()

    @cached_property
    def weights(self) -> np.ndarray:
        """(m,) objective weights: 1 except torsion_weight on soft contacts' l_m."""
        w = np.ones(self.n_vars)
        for i, md in enumerate(self.models):
            if md.soft:
                w[self.offsets[i] + 3] = self.torsion_weight
        return w

    @cached_property
    def _pinv_rank(self) -> tuple[np.ndarray, int]:
        pinv, rank = pseudo_inverse(self.G)
        pinv.setflags(write=False)
        return pinv, rank

    @property
    def pinv(self) -> np.ndarray:
        """G^+ (m, 6) (thin SVD: memory linear in the number of contacts)."""
        return self._pinv_rank[0]

    @cached_property
    def null_space(self) -> np.ndarray:
        """N(G) (m, m - rank), orthonormal.  It has m (m - rank) entries, so it is built only
        when asked for (the ``nonlinear`` method's coordinates); no other solve path uses it."""
        n = null_space_basis(self.G)
        n.setflags(write=False)
        return n

    @property
    def rank(self) -> int:
        return self._pinv_rank[1]

    @cached_property
    def cone_scaling(self) -> np.ndarray:
        """(m,) D with x = D lambda putting every exact cone in the unit form x_n >= ||x_tan||:
        (mu, 1, 1) per hard contact, (1, 1/mu, 1/mu, 1/mu_t) per soft one (planning values)."""
        d = cone_scaling(self.models, self.mu, self.torsion)
        d.setflags(write=False)
        return d

    def split(self, lam: np.ndarray) -> list[np.ndarray]:
        """Per-contact views of a stacked lambda."""
        return [lam[self.offsets[i] : self.offsets[i + 1]] for i in range(self.n_contacts)]

    def check_wrench(self, wrench: ArrayLike) -> np.ndarray:
        """The load wrench g = [f; m] as a finite float (6,) vector [N, N m], |g|_inf <=
        :data:`MAX_LOAD` (beyond it squared forces overflow double precision)."""
        g = check_vector("wrench (g = [f; m], 6 numbers [N, N m])", wrench, 6)
        if np.abs(g).max() > MAX_LOAD:
            raise InputError(
                f"wrench entries must be at most {MAX_LOAD:g} in size [N, N m], got {g.tolist()}"
            )
        return g

    def range_residual(self, wrench: np.ndarray) -> float:
        """|| (I - G G^+) g ||: the part of a load no contact force can balance [N, N m]."""
        # computed on g / |g|_inf and scaled back, so that huge loads do not overflow
        scale = float(np.abs(wrench).max())
        if scale == 0.0:
            return 0.0
        unit = wrench / scale
        return scale * float(np.linalg.norm(unit - self.G @ (self.pinv @ unit)))

    def outside_range(self, wrench: np.ndarray) -> bool:
        """True when g has a component outside range(G) beyond round-off, relative to
        |g|_inf (so the test does not depend on the load's units)."""
        return self.range_residual(wrench) > 1e-9 * float(np.abs(wrench).max())

    def cone_margins(self, lam: np.ndarray) -> np.ndarray:
        """(n_c,) signed margins [N] of each contact in its exact (planning) cone, as
        :func:`graspforce.core.contact.cone_margin`: with u = D lambda (:attr:`cone_scaling`),
        u_n - ||u_tan|| per contact (mu l_n - ||(l_t, l_o)|| hard; l_n - ||(l_t/mu, l_o/mu,
        l_m/mu_t)|| soft), vectorised over the contacts."""
        u = self.cone_scaling * np.asarray(lam, dtype=float)
        return u[self.normal_index] - self.tangential_norms(u)

    def tangential_norms(self, values: np.ndarray) -> np.ndarray:
        """(n_c,) ||values_i[1:]|| per contact block (the components after the normal one)."""
        sq = np.square(values)
        sq[self.normal_index] = 0.0
        return np.sqrt(np.add.reduceat(sq, self.offsets[:-1]))

    @cached_property
    def joint_scale(self) -> np.ndarray:
        """(k,) ||J_:,j||_1 [m]: the torque [N m] unit forces make at joint j at most
        (empty without a Jacobian)."""
        if self.jacobian is None:
            return np.zeros(0)
        out = np.abs(self.jacobian).sum(axis=0)
        out.setflags(write=False)
        return out

    def with_options(self, **changes: Any) -> ForceProblem:
        """A copy with some constructor options changed (e.g. ``friction_safety=1.2``)."""
        args = {
            "jacobian": self.jacobian,
            "torque_lower": self.torque_lower,
            "torque_upper": self.torque_upper,
            "min_normal": self.min_normal,
            "friction_safety": self.friction_safety,
            "torsion_weight": self.torsion_weight,
            "max_normal": self.max_normal,
            "actuation": self.actuation,
        }
        args.update(changes)
        if self.grasp is not None:
            return ForceProblem(self.grasp, **args)
        return ForceProblem.from_matrices(
            self.G, self.models, self.mu_given, self.torsion_given, **args
        )

"""The answer of one solve (:class:`Solution`) and its proof of optimality (:class:`Certificate`).

Scale.  Every tolerance is relative to the problem's own force scale

    s = max(|g|_inf, max_i f_min,i, |lambda|_inf)                                    [N]

(never max(1, ...)), so an answer in micronewtons is judged as strictly as one in kilonewtons,
and scaling the load by k scales every residual by k.  A torque row j is judged against its
own scale s ||J_:,j||_1 [N m] (the largest torque forces of size s can make there), so joint
torques in N m next to tendon forces in N are each held to the same relative standard.

Certificate.  The multipliers are those of the Lagrangian

    L = f(lambda) + y^T (G lambda + g) + nu_U^T (J^T lambda - tau_U) + nu_L^T (tau_L - J^T lambda)
        + nu_f^T (f_min - l_n) + nu_x^T (l_n - f_max) - z^T lambda,         z in K* (dual cones)

with f = ||W lambda||^2 ("quadratic": socp, lmi, nonlinear, realtime) or f = sum_i l_n,i
("sum": linear, socp_sum).  Given (y, nu), z is taken from stationarity,
z = grad f + G^T y + J (nu_U - nu_L) - E^T nu_f + E^T nu_x (E picks the normal components),
so the dual function equals L at lambda and the duality gap is f(lambda) - L(lambda) (the
sum of the complementarity products).  Sign of y: g enters L as +y^T g, so by the envelope
theorem y = d f*/d g [N for "quadratic" (f in N^2), 1 for "sum"], the change of the optimal
objective per unit of extra load g (not per unit of -g); where f* has a kink (a limit that
binds on one side only) y is a subgradient: f*(g + d) >= f*(g) + y^T d.
Three relative numbers decide ``holds``:

    primal_residual  max(|G lambda + g|_inf, cone violation, f_min/f_max shortfall) / s,
                     and per joint (torque-limit excess) / (s ||J_:,j||_1)
    dual_residual    (distance of z from K*, negative parts of nu) / d, d = s for "quadratic"
                     (grad f = 2 lambda [N]), d = 1 for "sum" (grad f = e_n, dimensionless)
    duality_gap      |f - L| / max(f, s^2) for "quadratic",  / max(f, s) for "sum"

each against :data:`TOLERANCES`.  The sets (0-based indices) use the relative ``set``
tolerance t: ``binding_torques`` tau_j within t s ||J_:,j||_1 of a finite limit,
``released`` l_n <= f_min + t s, ``sliding`` cone margin <= t s and not released.

Actuation (:class:`graspforce.Actuation`).  J^T lambda = A u + C eta + tau_0 becomes rows on
lambda (``problem.limit_rows``, R = [J | J_u | J_N]): u_L + Q_u tau_0 <= J_u^T lambda <=
u_U + Q_u tau_0 and J_N^T lambda = N^T tau_0.  They enter the Lagrangian exactly as the
torque rows do, nu_U^T (R^T lambda - upper) + nu_L^T (lower - R^T lambda) over all rows, so
stationarity reads z = grad f + G^T y + R (nu_U - nu_L) - ...; an equality row has lower ==
upper, and its free multiplier is nu_U - nu_L (``equality_multipliers``).  Actuator row j is
judged against s ||J_u,:,j||_1 (in the actuator's unit) and ``binding_actuators`` are the
actuators within t s ||J_u,:,j||_1 of a finite limit.
The arithmetic (violations, dual cones, gap, sets, multiplier recovery) is in
:mod:`graspforce.core._kkt`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import InputError
from ._kkt import (
    QUADRATIC,
    SUM,
    _checked,
    _gap,
    _Multipliers,
    _objective,
    _primal_relative,
    _ray_constant,
    _relative_torque,
    _sets,
    dual_cone_violation,
    limit_tolerance_scale,
    primal_violations,
    relative,
    tolerance_scale,
)
from ._multipliers import THRESHOLDS, recover
from .checks import check_vector
from .status import SOLUTION_STATUSES, Status
from .tolerances import RAY_ROUNDING

if TYPE_CHECKING:  # only for annotations: solution.py must not import problem.py
    from .problem import ForceProblem

__all__ = [
    "OBJECTIVE_KINDS",
    "STATUSES",
    "TOLERANCES",
    "Certificate",
    "Solution",
    "relative",
    "tolerance_scale",
]

STATUSES = SOLUTION_STATUSES
#: the values of :attr:`Solution.objective_kind`
OBJECTIVE_KINDS = (QUADRATIC, SUM, "barrier")

#: Relative tolerances (see the module docstring for the scale each is relative to).
#: ``equilibrium``/``cone``/``torque`` are the primal acceptance tests of :meth:`Solution.check`;
#: ``primal``/``dual``/``gap`` decide :attr:`Certificate.holds`; ``set`` builds the
#: binding/released/sliding sets.
TOLERANCES = {
    "equilibrium": 1e-8,
    "cone": 1e-7,
    "torque": 1e-7,
    "primal": 1e-7,
    "dual": 1e-6,
    "gap": 1e-6,
    "set": 1e-6,
}


#: from_primal stops after its first reading of the active set when that misses the
#: tolerances by more than this factor (see from_primal)
_HOPELESS = 1e3
#: from_primal's narrower readings, multiples of the set tolerance (see from_primal)
_NARROW = (1e-2, 1e-1)


@dataclass(frozen=True)
class Certificate:
    """The dual side of an answer: multipliers, active sets and relative residuals.

    See the module docstring for the Lagrangian (sign conventions), the scale s and the
    tolerances.  Indices are 0-based.  On an infeasible answer ``infeasibility_ray`` holds y
    (6,) of a Farkas certificate and the optimality fields are NaN / empty.
    """

    equilibrium_multipliers: np.ndarray
    torque_lower_multipliers: np.ndarray
    torque_upper_multipliers: np.ndarray
    binding_torques: np.ndarray
    released: np.ndarray
    sliding: np.ndarray
    primal_residual: float
    dual_residual: float
    duality_gap: float
    holds: bool
    infeasibility_ray: np.ndarray | None = None
    #: multipliers of l_n >= f_min and l_n <= f_max (n_c,), and the cone duals z (m,)
    normal_lower_multipliers: np.ndarray = field(default_factory=lambda: np.zeros(0))
    normal_upper_multipliers: np.ndarray = field(default_factory=lambda: np.zeros(0))
    cone_multipliers: np.ndarray = field(default_factory=lambda: np.zeros(0))
    #: the force scale s [N] the residuals are relative to
    scale: float = float("nan")
    #: with an actuation (else empty): multipliers of u >= u_L and u <= u_U (p,), the free
    #: multipliers of the equality rows (k - p - r,), and the actuators whose limit binds
    actuator_lower_multipliers: np.ndarray = field(default_factory=lambda: np.zeros(0))
    actuator_upper_multipliers: np.ndarray = field(default_factory=lambda: np.zeros(0))
    equality_multipliers: np.ndarray = field(default_factory=lambda: np.zeros(0))
    binding_actuators: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.intp))

    @classmethod
    def from_multipliers(
        cls,
        problem: ForceProblem,
        wrench: np.ndarray,
        forces: np.ndarray,
        y: Any,
        nu_lower: Any = None,
        nu_upper: Any = None,
        *,
        nu_min: Any = None,
        nu_max: Any = None,
        objective: str = QUADRATIC,
        cone_duals: np.ndarray | None = None,
        margins: np.ndarray | None = None,
        tolerances: dict[str, float] | None = None,
    ) -> Certificate:
        """The certificate of the primal answer ``forces`` (m,) for the load ``wrench`` (6,).

        y (6,), nu_lower/nu_upper (n,) over ``problem.limit_rows`` (the k joints without an
        actuation; joints, actuators, equality rows with one), nu_min/nu_max (n_c,) follow
        the module docstring's Lagrangian (None = zeros; entries of absent limits are
        ignored).  ``objective`` is
        "quadratic" (||W lambda||^2) or "sum" (sum of normal forces).  ``cone_duals``: the
        solver's own z in K* (e.g. F^T w with w >= 0 for polyhedral cones); then the dual
        residual is its distance from the stationarity z instead of the distance of that z
        from the exact K*.  ``margins`` (n_c,) [N] replace the exact cone margins for the
        sliding set and the primal check (the polyhedral cone of ``linear``).
        """
        tol = {**TOLERANCES, **(tolerances or {})}
        p = problem
        g, lam = _checked(p, wrench, forces, objective)
        s = tolerance_scale(p, g, lam)
        mult = _Multipliers.of(p, y, nu_lower, nu_upper, nu_min, nu_max)
        f, grad = _objective(p, lam, objective)
        z = mult.cone_dual(p, grad)
        if cone_duals is None:
            dual = float(np.max(dual_cone_violation(p, z), initial=0.0))
        else:
            dual = float(np.abs(z - cone_duals).max(initial=0.0))
            z = np.asarray(cone_duals, dtype=float)
        d = s if objective == QUADRATIC else 1.0
        dual_rel = relative(max(dual, mult.negative_part(p)), d)
        viol = primal_violations(p, g, lam)
        margins = p.cone_margins(lam) if margins is None else np.asarray(margins, dtype=float)
        viol["cone"] = max(0.0, -float(np.min(margins)))
        primal_rel = _primal_relative(p, viol, s)
        gap_scale = max(f, s * s) if objective == QUADRATIC else max(f, s)
        gap_rel = relative(abs(_gap(p, g, lam, mult, z)), gap_scale)
        binding, released, sliding = _sets(p, lam, s, margins, tol["set"])
        holds = primal_rel <= tol["primal"] and dual_rel <= tol["dual"] and gap_rel <= tol["gap"]
        rows, k = p.limit_rows, p.n_joints
        return cls(
            mult.y, mult.nu_lower[:k], mult.nu_upper[:k], binding[binding < k], released,
            sliding, primal_rel, dual_rel, gap_rel, bool(holds),
            normal_lower_multipliers=mult.nu_min, normal_upper_multipliers=mult.nu_max,
            cone_multipliers=z, scale=s, **_actuation_parts(rows, mult, binding),
        )  # fmt: skip

    @classmethod
    def from_primal(
        cls,
        problem: ForceProblem,
        wrench: np.ndarray,
        forces: np.ndarray,
        *,
        objective: str = QUADRATIC,
        tolerances: dict[str, float] | None = None,
    ) -> Certificate:
        """The certificate of ``forces`` with multipliers recovered from the primal alone.

        For a method without duals (``nonlinear``, ``rnn``, ``LearnedSolver``, or any answer
        a user has): the active set is read off lambda (torque rows and normal limits near
        their bound, contacts on their cone boundary, contacts at the apex) and the stationarity
        equation grad f + G^T y + J nu - E^T nu_f + E^T nu_x = z, with z restricted by
        complementarity (z_i = 0 inside the cone, z_i = alpha_i D_i (u_0, -u_1:) on its
        boundary at u = D_i lambda_i, free at the apex), is solved by weighted least squares
        in the cone-scaled coordinates D^-1 z (:mod:`graspforce.core._multipliers`).  A few
        readings of the active set are tried in turn and the first certificate that holds is
        returned, else the one nearest to holding (at once when the first reading misses the
        tolerances by more than a factor 1000: over 2800 answers of socp on the paper and
        random grasps, the one answer a later reading certified missed them by 4x on the
        first).  When none holds, the active set is read again with thresholds 1e-2 and
        1e-1 of the set tolerance (a set already read is skipped, so an answer with no face
        in between costs no more): just inside a grasp's capacity the forces sit ~1e-6 s
        from faces that are not active (a contact carrying 3e-6 N read as released, a cone
        margin or a normal force 1e-6 s from its limit read as active; seeds 12204, 40512,
        97631 at 1 - 1e-6 in tests/solvers/test_numerical_edges.py), and no usual reading
        fitted, not even for socp's answer, which its own duals certify.  Each is judged by
        :meth:`from_multipliers` like any other: a wrong set or sign shows as
        a residual.
        """
        tol = {**TOLERANCES, **(tolerances or {})}
        g, lam = _checked(problem, wrench, forces, objective)
        s = tolerance_scale(problem, g, lam)
        _, grad = _objective(problem, lam, objective)
        best, worst = None, np.inf
        seen: set[bytes] = set()  # a set the narrow band reads again is not solved again
        for thresholds in (THRESHOLDS, _NARROW):
            near: list[float] = []  # how near this pass's readings came to holding

            def hopeless(near: list[float] = near) -> bool:
                return bool(near) and min(near) > _HOPELESS  # the others will not hold either

            for _, mult in recover(problem, lam, grad, s, tol["set"], seen, thresholds,
                                   hopeless):  # fmt: skip
                cert = cls.from_multipliers(
                    problem, g, lam, objective=objective, tolerances=tolerances, **mult
                )
                if cert.holds:
                    return cert
                ratio = max(cert.primal_residual / tol["primal"],
                            cert.dual_residual / tol["dual"],
                            cert.duality_gap / tol["gap"])  # fmt: skip
                near.append(ratio)
                if best is None or ratio < worst:
                    best, worst = cert, ratio
        return best

    @classmethod
    def from_ray(
        cls,
        problem: ForceProblem,
        wrench: np.ndarray,
        y: Any,
        nu_lower: Any = None,
        nu_upper: Any = None,
        *,
        nu_min: Any = None,
        nu_max: Any = None,
        cone_duals: np.ndarray | None = None,
        tolerances: dict[str, float] | None = None,
    ) -> Certificate:
        """The certificate of an infeasible load: a Farkas ray (y, nu >= 0).

        For every feasible lambda, 0 = y^T (G lambda + g) >= y^T g - nu_U^T tau_U
        + nu_L^T tau_L + nu_f^T f_min - nu_x^T f_max when z = G^T y + J (nu_U - nu_L)
        - E^T nu_f + E^T nu_x lies in K*.  So the ray proves infeasibility when that bound
        b is > 0 and z is in K*: ``holds`` is b > 0 with the dual-cone violation of z (and
        any negative nu) below ``dual`` times b / s.  ``dual_residual`` is that violation
        over b / s (s = max(|g|_inf, max f_min), or for a zero load the limit rows' own
        force scale max_j |b_j| / ||R_:,j||_1); ``primal_residual`` and ``duality_gap`` NaN.
        ``cone_duals``: the method's own z in ITS dual cone (``linear``'s polyhedral cones,
        whose dual cone is larger than the exact one); the violation is then its distance
        from the z above (the ray proves the method's problem infeasible).
        """
        tol = {**TOLERANCES, **(tolerances or {})}
        p = problem
        g = check_vector("wrench", wrench, 6)
        mult = _Multipliers.of(p, y, nu_lower, nu_upper, nu_min, nu_max)
        z = mult.cone_dual(p, np.zeros(p.n_vars))
        bound = float(mult.y @ g) - _ray_constant(p, mult)
        s = tolerance_scale(p, g, np.full(p.n_vars, np.nan))
        if s == 0:  # a zero load the limits alone make infeasible: their own force scale
            s = limit_tolerance_scale(p)
        if cone_duals is None:
            cone_viol = float(np.max(dual_cone_violation(p, z), initial=0.0))
        else:
            cone_viol = float(np.abs(z - cone_duals).max(initial=0.0))
        viol = max(cone_viol, mult.negative_part(p))
        dual_rel = relative(viol, bound / s) if bound > 0 and s > 0 else float("inf")
        # a margin within rounding of zero proves nothing, whatever the cone check says
        size = max(np.abs(mult.y).max(initial=0.0), np.abs(z).max(initial=0.0))
        above_rounding = s > 0 and bound / s > RAY_ROUNDING * size
        empty = np.zeros(0, dtype=np.intp)
        nan = float("nan")
        k = p.n_joints
        return cls(
            mult.y, mult.nu_lower[:k], mult.nu_upper[:k], empty, empty, empty, nan, dual_rel,
            nan, bool(bound > 0 and above_rounding and dual_rel <= tol["dual"]),
            infeasibility_ray=mult.y.copy(),
            normal_lower_multipliers=mult.nu_min, normal_upper_multipliers=mult.nu_max,
            cone_multipliers=z, scale=s, **_actuation_parts(p.limit_rows, mult, empty),
        )  # fmt: skip


def _actuation_parts(rows: Any, mult: _Multipliers, binding: np.ndarray) -> dict[str, Any]:
    """The certificate's actuator fields from the stacked limit-row multipliers and binding
    rows (``problem.limit_rows``: joints, then actuators, then equality rows)."""
    a, e = rows.actuators, rows.equalities
    return {
        "actuator_lower_multipliers": mult.nu_lower[a].copy(),
        "actuator_upper_multipliers": mult.nu_upper[a].copy(),
        "equality_multipliers": mult.nu_upper[e] - mult.nu_lower[e],
        "binding_actuators": (binding[(binding >= a.start) & (binding < a.stop)] - a.start).astype(
            np.intp
        ),
    }


# ---------------------------------------------------------------------------------- Solution
_RESIDUAL_KEYS = (
    "equilibrium",
    "equilibrium_relative",
    "cone_margin",
    "torque_violation",
    "normal_violation",
)
_ACTUATION_KEYS = ("actuator_violation", "equality_residual")


@dataclass
class Solution:
    """The answer of one solve: forces, status, the residuals and (when the method gives
    one) the :class:`Certificate` that proves it.

    ``lam`` is the stacked contact force (m,) in contact frames [N, N m] (NaN when no
    answer exists).  ``objective`` (NaN without an answer) depends on the method, and
    ``objective_kind`` says which:

    ==================================================  ==============  ======================
    method                                              objective_kind  objective
    ==================================================  ==============  ======================
    socp, realtime, lmi, nonlinear, rnn, learned,       "quadratic"     ||lambda||^2 [N^2]
    capacity (analysis)
    linear, socp_sum                                    "sum"           sum_i l_n,i [N]
    barrier                                             "barrier"       Bicchi's barrier cost
                                                                        V (dimensionless)
    ==================================================  ==============  ======================

    ||lambda||^2 sums every component (a soft contact's torsion l_m in N m too), unweighted
    by the torsion weight; "sum" adds the normal forces only; ``barrier`` reports "barrier"
    when its cost V was evaluated (else "quadratic").  Compare objectives of different
    methods through ``lam`` (e.g. ``sol.lam @ sol.lam``), never directly.
    """

    problem: ForceProblem
    wrench: np.ndarray
    lam: np.ndarray
    status: str
    method: str
    objective: float = float("nan")
    solve_time: float = float("nan")
    iterations: int = 0
    info: dict[str, Any] = field(default_factory=dict)
    certificate: Certificate | None = None
    #: what ``objective`` measures: "quadratic" (||lambda||^2 [N^2]), "sum" (sum of the
    #: normal forces [N]) or "barrier" (the barrier cost V); see the table above
    objective_kind: str = QUADRATIC

    def __post_init__(self) -> None:
        if self.status not in STATUSES:
            allowed = tuple(s.value for s in STATUSES)
            raise InputError(f"status must be one of {allowed}, got {self.status!r}")
        self.status = Status(self.status)
        if self.objective_kind not in OBJECTIVE_KINDS:
            raise InputError(
                f"objective_kind must be one of {OBJECTIVE_KINDS}, got {self.objective_kind!r}"
            )

    @property
    def found(self) -> bool:
        return self.status == Status.OPTIMAL

    @property
    def forces(self) -> list[np.ndarray]:
        """Per-contact forces in contact frames: [l_n, l_t, l_o(, l_m)], in N (l_m in N m)."""
        return [f.copy() for f in self.problem.split(self.lam)]

    @property
    def object_forces(self) -> np.ndarray:
        """(n_c, 3) force vectors [N] in the grasp (object) frame."""
        p = self.problem
        return np.array(
            [
                p.G[:3, p.offsets[i] : p.offsets[i] + 3] @ f[:3]
                for i, f in enumerate(p.split(self.lam))
            ]
        )

    @property
    def normal_forces(self) -> np.ndarray:
        """(n_c,) normal force l_n of each contact [N]."""
        return self.lam[self.problem.normal_index].copy()

    @property
    def torsion(self) -> np.ndarray:
        """(n_c,) moment about each normal [N m] (0 for hard contacts)."""
        p = self.problem
        return np.array(
            [self.lam[p.offsets[i] + 3] if md.soft else 0.0 for i, md in enumerate(p.models)]
        )

    @property
    def total_normal_force(self) -> float:
        return float(np.sum(self.normal_forces))

    @property
    def joint_torques(self) -> np.ndarray | None:
        """(k,) tau = J^T lambda [N m], or None when the problem has no Jacobian."""
        J = self.problem.jacobian
        return None if J is None else J.T @ self.lam

    @property
    def actuator_forces(self) -> np.ndarray | None:
        """(p,) u = Q_u (J^T lambda - tau_0), the actuator forces that make the joint torques
        (each in its actuator's unit), or None when the problem has no actuation
        (:meth:`graspforce.Actuation.actuator_forces`)."""
        act = self.problem.actuation
        return None if act is None else act.actuator_forces(self.problem.jacobian.T @ self.lam)

    @property
    def scale(self) -> float:
        """s = max(|g|_inf, max f_min, |lambda|_inf) [N] (module docstring)."""
        return tolerance_scale(self.problem, self.wrench, self.lam)

    def residuals(self) -> dict[str, float]:
        """Residuals against the EXACT constraints (NaN when there is no answer).

        equilibrium: ||G lambda + g||_inf [N, N m]; equilibrium_relative: that over the force
        scale s (module docstring; 0 for an exact zero answer); cone_margin: the worst
        contact's signed margin [N] (>= 0 inside every exact cone); torque_violation: worst
        excess over the torque limits [N m] (0 within); normal_violation: worst shortfall
        below min_normal or excess over max_normal [N].  With an actuation also
        actuator_violation: worst excess of u over [u_L, u_U] (in the actuators' units; 0
        within) and equality_residual: ||N^T (J^T lambda - tau_0)||_inf [N m], the part of
        the joint torques the mechanism cannot make.
        """
        p, lam, g = self.problem, self.lam, self.wrench
        keys = _RESIDUAL_KEYS + (_ACTUATION_KEYS if p.actuation is not None else ())
        if not np.all(np.isfinite(lam)):
            return dict.fromkeys(keys, float("nan"))
        v = primal_violations(p, g, lam)
        rows = p.limit_rows
        out = {
            "equilibrium": v["equilibrium"],
            "equilibrium_relative": relative(v["equilibrium"], self.scale),
            "cone_margin": float(p.cone_margins(lam).min()),
            "torque_violation": float(np.max(v["torque"][rows.joints], initial=0.0)),
            "normal_violation": v["normal"],
        }
        if p.actuation is not None:
            out["actuator_violation"] = float(np.max(v["torque"][rows.actuators], initial=0.0))
            out["equality_residual"] = float(np.max(v["torque"][rows.equalities], initial=0.0))
        return out

    def check(self) -> bool:
        """True when every exact constraint holds to :data:`TOLERANCES`, relative to the
        force scale s (torque, actuator and equality rows to s ||R_:,j||_1; see the module
        docstring)."""
        p, lam = self.problem, self.lam
        if not np.all(np.isfinite(lam)):
            return False
        s = self.scale
        v = primal_violations(p, self.wrench, lam)
        torque_ok = _relative_torque(p, v["torque"], s) <= TOLERANCES["torque"]
        return bool(
            relative(v["equilibrium"], s) <= TOLERANCES["equilibrium"]
            and relative(v["cone"], s) <= TOLERANCES["cone"]
            and relative(v["normal"], s) <= TOLERANCES["cone"]
            and torque_ok
        )

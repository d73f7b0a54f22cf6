"""Capacity: how much more load a grasp can hold along a direction.

For a force problem (exact cones, f_min, torque limits, max normal forces) and a base load
g_0 (the object's weight for a scenario, zero for a bare problem), the capacity along a
direction d (a 6-vector wrench [f; m], or a 3-vector force, [N] / [N m] per unit) is

    t* = max t  s.t.  G lambda = -(g_0 + t d),  t >= 0,  lambda feasible          (1)

one SOCP in (lambda, t) with a linear objective (Clarabel).  t* = inf when the grasp can
hold any multiple of d (Clarabel certifies dual infeasibility).  The answer is in the
direction's own units: the load at the limit is g_0 + t* d.  When g_0 itself cannot be
held the status is "infeasible".  Loads outside range(G) are no exception: a direction
with a component outside range(G) (e.g. the moment about the line through two hard
contacts) has t* = 0.

Equilibrium rows are posed on range(G) (U_r^T G lambda = -U_r^T g, U_r the left singular
vectors of the r nonzero singular values), so the rows are independent for rank(G) < 6 too.
The solver is built once per (problem, base); a new direction only rewrites the t column
of A and solves again (:class:`CapacitySolver`).

What limits the grasp at t*: the constraints with a nonzero multiplier and a zero slack
(interior-point duals are close to strictly complementary): contacts ``sliding`` (on their
cone's surface), ``released`` (normal force at its minimum, 0 or f_min), ``saturated`` (at
max_normal), ``binding_torques`` (joint index, "lower" | "upper") and, with an actuation
(:class:`graspforce.Actuation`), ``binding_actuators`` (actuator index, side).  Indices are
0-based.  An actuation's equality rows (the torques the mechanism cannot make) join the
equilibrium's zero cone, as in every conic solve (:mod:`graspforce.core.conic_form`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import ArrayLike
from scipy import sparse

from ..core.checks import check_vector, unit_vector
from ..core.conic_form import solve_clarabel
from ..core.grasp import Grasp
from ..core.problem import ForceProblem
from ..core.solution import Solution
from ..errors import InputError
from ._conic import constraint_rows, map_status, new_solver, status_name
from ._types import ProblemSource

__all__ = [
    "Capacity",
    "CapacitySensitivity",
    "CapacitySolver",
    "as_problem_and_base",
    "capacity",
    "capacity_sensitivity",
    "load_direction",
]

#: slack [relative to the force scale] and multiplier [relative to the largest] thresholds
#: for "this constraint limits the capacity"
_SLACK_TOL = 1e-6
_DUAL_TOL = 1e-6


@dataclass(frozen=True)
class Capacity:
    """The capacity along one direction (see module docstring).

    scale : t* (>= 0; inf when unbounded; NaN when not found).  load : g_0 + t* d (6,) or
    None.  lam : the contact forces at the limit (m,) (one maximiser; the limit set below is
    what every maximiser shares).  status : "optimal" | "unbounded" | "infeasible" |
    "max_iterations" | "numerical_error".
    """

    problem: ForceProblem
    direction: np.ndarray
    base: np.ndarray
    scale: float
    status: str
    load: np.ndarray | None = None
    lam: np.ndarray | None = None
    sliding: tuple[int, ...] = ()
    released: tuple[int, ...] = ()
    saturated: tuple[int, ...] = ()
    binding_torques: tuple[tuple[int, str], ...] = ()
    #: with an actuation: (actuator index, "lower" | "upper") of the actuators at a limit
    binding_actuators: tuple[tuple[int, str], ...] = ()
    solve_time: float = float("nan")
    iterations: int = 0
    info: dict[str, Any] = field(default_factory=dict)

    @property
    def found(self) -> bool:
        """True when ``scale`` is a number (finite or inf) the solver certified."""
        return self.status in ("optimal", "unbounded")

    @property
    def solution(self) -> Solution | None:
        """The forces at the limit as a :class:`Solution` (residuals, torques), or None."""
        if self.lam is None or self.load is None:
            return None
        lam = self.lam
        return Solution(self.problem, self.load, lam, "optimal", "capacity", float(lam @ lam))


def load_direction(direction: ArrayLike) -> np.ndarray:
    """A 6-vector wrench direction, or a 3-vector force padded with a zero moment."""
    d = np.asarray(direction, dtype=float) if np.ndim(direction) else None
    if d is None or d.shape not in ((3,), (6,)):
        raise InputError(
            "direction must be a 6-vector wrench [f; m] or a 3-vector force, got "
            f"{np.shape(direction)}"
        )
    d = check_vector("direction", d, d.shape[0])
    if d.shape == (3,):
        d = np.concatenate([d, np.zeros(3)])
    if not np.any(d):
        raise InputError("direction must not be zero")
    return d


def as_problem_and_base(
    problem_or_scenario: ProblemSource, base: ArrayLike | None = None
) -> tuple[ForceProblem, np.ndarray]:
    """(problem, base load): a scenario's weight by default, zero for a problem or grasp."""
    obj = problem_or_scenario
    default = np.zeros(6)
    if isinstance(obj, Grasp):
        problem = ForceProblem(obj)
    elif isinstance(obj, ForceProblem):
        problem = obj
    elif isinstance(getattr(obj, "problem", None), ForceProblem) and hasattr(obj, "weight"):
        problem, default = obj.problem, np.asarray(obj.weight, dtype=float)
    else:
        raise InputError(
            "expected a ForceProblem, a Grasp or a scenario (with .problem and .weight), got "
            f"{type(obj).__name__}"
        )
    g0 = default if base is None else problem.check_wrench(base)
    return problem, np.array(g0, dtype=float)


class CapacitySolver:
    """Capacity along many directions for one (problem, base): built once, updated per
    direction (Clarabel data update of the t column)."""

    def __init__(
        self, problem_or_scenario: ProblemSource, base: ArrayLike | None = None, **options: Any
    ):
        p, g0 = as_problem_and_base(problem_or_scenario, base)
        self.problem, self.base = p, g0
        self._base_ok, self._base_reason = self._base_feasible()
        u = np.linalg.svd(p.G)[0]
        r = p.rank
        self._Ur = u[:, :r]
        rows = constraint_rows(p)
        self._rows = rows
        m = p.n_vars
        n_ineq = rows.A.shape[0] - 6 - m  # torque / normal rows before the cones
        A_eq = sparse.csr_matrix(self._Ur.T @ p.G)
        A_ineq = rows.A[6 : 6 + n_ineq]
        A_cone = rows.A[6 + n_ineq :]
        # the t column: structural entries on the r equilibrium rows (values per direction)
        # and -1 on the t >= 0 row, which closes the nonnegative block
        t_eq = sparse.csr_matrix(np.ones((r, 1)))
        A = sparse.bmat(
            [
                [A_eq, t_eq],
                [A_ineq, None],
                [sparse.csr_matrix((1, m)), sparse.csr_matrix([[-1.0]])],
                [A_cone, None],
            ],
            format="csc",
        )
        start = A.indptr[m]
        self._t_slots = start + np.arange(r)  # the t column's equilibrium entries in A.data
        assert np.array_equal(A.indices[start : start + r], np.arange(r))
        self._A_data = A.data.copy()
        b = np.concatenate([-self._Ur.T @ g0, rows.b[6 : 6 + n_ineq], [0.0], rows.b[6 + n_ineq :]])
        # load scaling (as the solvers do): the solver sees data of unit size, lambda = sigma x
        finite = np.abs(b[np.isfinite(b)])
        self._sigma = float(finite.max()) if finite.size and finite.max() > 0 else 1.0
        self._b = b / self._sigma
        self._n_ineq, self._r = n_ineq, r
        import clarabel

        # [r equilibrium rows; e equality rows] are the zero cone, the other limit rows and
        # t >= 0 the nonnegative one, then the friction cones (rows.cones after its linear)
        e = _n_equality_rows(rows)
        n_lin = 2 if n_ineq > e else 1
        cones = [
            clarabel.ZeroConeT(r + e),
            clarabel.NonnegativeConeT(n_ineq - e + 1),
            *rows.cones[n_lin:],
        ]
        q = np.zeros(m + 1)
        q[m] = -1.0
        self._solver = new_solver(
            sparse.csc_matrix((m + 1, m + 1)), q, A, self._b, cones, **options
        )

    def _base_feasible(self) -> tuple[bool, str]:
        from ..solvers import get_solver

        sol = get_solver(self.problem, "socp").solve(self.base)
        if sol.found:
            return True, ""
        return False, str(sol.info.get("reason", f"the base load is {sol.status}"))

    def solve(self, direction: ArrayLike) -> Capacity:
        """Capacity along one direction (6-vector wrench or 3-vector force)."""
        p, g0 = self.problem, self.base
        d = load_direction(direction)
        start = time.perf_counter()
        if not self._base_ok:
            return Capacity(
                p, d, g0, float("nan"), "infeasible", info={"reason": self._base_reason}
            )
        du = unit_vector("direction", d, d.shape[0])  # scaled before squaring: any size
        norm = float(d @ du)  # ||d|| without squaring d (1e200 or 1e-200 entries)
        inside = self._Ur @ (self._Ur.T @ du)
        if np.linalg.norm(du - inside) > 1e-9:
            return Capacity(
                p,
                d,
                g0,
                0.0,
                "optimal",
                g0.copy(),
                None,
                solve_time=time.perf_counter() - start,
                info={"reason": "direction has a component outside range(G): no force applies it"},
            )
        self._A_data[self._t_slots] = self._Ur.T @ du
        self._solver.update(A=self._A_data)
        res = solve_clarabel(self._solver)
        elapsed = time.perf_counter() - start
        name = status_name(res.status)
        info: dict[str, Any] = {"solver_status": name}
        if name in ("DualInfeasible", "AlmostDualInfeasible"):
            return Capacity(
                p,
                d,
                g0,
                float("inf"),
                "unbounded",
                None,
                None,
                solve_time=elapsed,
                iterations=int(res.iterations),
                info=info,
            )
        status = map_status(res.status)
        if status != "optimal":
            if status == "infeasible":  # the base was feasible: a numerical failure
                status = "numerical_error"
            return Capacity(
                p,
                d,
                g0,
                float("nan"),
                status,
                solve_time=elapsed,
                iterations=int(res.iterations),
                info=info,
            )
        x = self._sigma * np.array(res.x)
        t = max(0.0, float(x[-1]))
        load = g0 + t * du
        lam = x[:-1] - p.pinv @ (p.G @ x[:-1] + load)  # onto the equilibrium plane exactly
        out = Capacity(
            p,
            d,
            g0,
            t / norm,
            "optimal",
            load,
            lam,
            solve_time=elapsed,
            iterations=int(res.iterations),
            info=info,
        )
        z = np.array(res.z)
        # equilibrium multipliers on the original rows G lambda = -(g0 + t d), per unit of
        # direction length (for the envelope-theorem sensitivities below)
        out.info["equilibrium_dual"] = self._Ur @ z[: self._r] / norm
        out.info["cone_dual"] = z[self._r + self._n_ineq + 1 :] / norm  # stacked like lambda
        return replace(out, **self._limits(out, self._sigma * np.array(res.s), z))

    def _limits(self, out: Capacity, s: np.ndarray, z: np.ndarray) -> dict[str, tuple]:
        """sliding / released / saturated / binding_torques / binding_actuators of ``out``
        from the slacks and duals (the fields to replace)."""
        p, rows, lam = self.problem, self._rows, out.lam
        assert lam is not None
        shift = self._r - 6  # our rows start r (not 6) rows in; the t >= 0 row is after ineq
        force = max(float(np.abs(lam).max()), float(np.abs(out.load).max()), 1e-300)
        cone_base = self._r + self._n_ineq + 1
        cone_dual = [
            float(
                np.linalg.norm(
                    z[
                        cone_base + sl.start - (6 + self._n_ineq) : cone_base
                        + sl.stop
                        - (6 + self._n_ineq)
                    ]
                )
            )
            for sl in rows.cone_rows
        ]
        lin = z[self._r : self._r + self._n_ineq]
        zmax = max([1e-300, *cone_dual, *(np.abs(lin).tolist())])

        def binding(name: str) -> list[int]:
            if name not in rows.blocks:
                return []
            sl, idx = rows.blocks[name]
            rr = np.arange(sl.start, sl.stop) + shift
            hit = (s[rr] <= _SLACK_TOL * force) & (z[rr] > _DUAL_TOL * zmax)
            return idx[hit].tolist()

        up, lo = binding("torque_upper"), binding("torque_lower")
        torques = tuple(sorted([(j, "upper") for j in up] + [(j, "lower") for j in lo]))
        up, lo = binding("actuator_upper"), binding("actuator_lower")
        actuators = tuple(sorted([(j, "upper") for j in up] + [(j, "lower") for j in lo]))
        saturated = tuple(binding("max_normal"))
        floor = set(binding("min_normal"))
        margins = p.cone_margins(lam)
        fn = lam[p.normal_index]
        sliding, released = [], []
        for i in range(p.n_contacts):
            on_cone = cone_dual[i] > _DUAL_TOL * zmax and margins[i] <= _SLACK_TOL * force
            at_min = fn[i] <= p.min_normal[i] + _SLACK_TOL * force
            if i in floor or (on_cone and at_min):
                released.append(i)
            elif on_cone:
                sliding.append(i)
        return {
            "binding_torques": torques,
            "binding_actuators": actuators,
            "saturated": saturated,
            "sliding": tuple(sliding),
            "released": tuple(released),
        }


def _n_equality_rows(rows: Any) -> int:
    """The number of equality rows at the top of the conic form's limit rows (0 or the
    "equality" block's size)."""
    if "equality" not in rows.blocks:
        return 0
    sl, _ = rows.blocks["equality"]
    return sl.stop - sl.start


@dataclass(frozen=True)
class CapacitySensitivity:
    """d t* / d theta of a capacity t* (:func:`capacity_sensitivity`), the Jacobian fixed.

    Attributes
    ----------
    positions : (n_c, 3) float
        d t* / d contact position [1/m per unit of the direction's scale].
    normals : (n_c, 2) float
        d t* / d tilt of each contact normal about its frame's two tangents [per rad]
        (as in :mod:`graspforce.analysis.gradients`).
    mu : (n_c,) float
        d t* / d mu for the given friction coefficient (planning mu = mu / eta).
    """

    positions: np.ndarray
    normals: np.ndarray
    mu: np.ndarray


def capacity_sensitivity(cap: Capacity) -> CapacitySensitivity:
    """d scale / d theta at the limit, by the envelope theorem on the capacity program
    (:class:`CapacitySensitivity`: ``positions`` (n_c, 3), ``normals`` (n_c, 2), ``mu``
    (n_c,)), the Jacobian held fixed.  The friction rows are -D lambda + s = 0 with
    D = (mu, 1, 1) (HF) or (1, 1/mu, 1/mu, 1/mu_t) (SF), so d t*/d mu = -z_i^T (dA/d mu)
    lambda* likewise.

    With Clarabel's duals z of the equilibrium rows, d(-t*)/d theta = z^T (dG/d theta)
    lambda*, so d t*/d theta = -y^T (dG/d theta) lambda* (y = z in the original rows).  A
    directional derivative where the maximiser or the multipliers are not unique.
    """
    from .gradients import _dG_blocks

    if cap.status != "optimal" or cap.lam is None or "equilibrium_dual" not in cap.info:
        raise InputError(f"no finite capacity to differentiate (status {cap.status})")
    p = cap.problem
    if p.grasp is None:
        raise InputError("capacity_sensitivity needs a problem built from a Grasp")
    y, lam = cap.info["equilibrium_dual"], cap.lam
    pos = np.zeros((p.n_contacts, 3))
    tilt = np.zeros((p.n_contacts, 2))
    for i, (dpos, dtilt) in enumerate(_dG_blocks(p)):
        li = lam[p.offsets[i] : p.offsets[i + 1]]
        pos[i] = [-y @ (dG @ li) for dG in dpos]
        tilt[i] = [-y @ (dG @ li) for dG in dtilt]
    zc, eta = cap.info["cone_dual"], p.friction_safety
    dmu = np.zeros(p.n_contacts)
    for i in range(p.n_contacts):
        o = p.offsets[i]
        if not p.models[i].soft:  # A entry -mu_p on l_n: dA/dmu = -1/eta
            dmu[i] = zc[o] * lam[o] / eta
        else:  # A entries -1/mu_p on l_t, l_o: dA/dmu = 1/(mu_p^2 eta)
            dmu[i] = -(zc[o + 1] * lam[o + 1] + zc[o + 2] * lam[o + 2]) / (p.mu[i] ** 2 * eta)
    return CapacitySensitivity(positions=pos, normals=tilt, mu=dmu)


def capacity(
    problem_or_scenario: ProblemSource, direction: ArrayLike, base: ArrayLike | None = None
) -> Capacity:
    """The largest t >= 0 with base + t * direction held (see module docstring).

    ``problem_or_scenario``: a :class:`ForceProblem`, a :class:`Grasp` or a scenario
    (``.problem``, ``.weight``); ``base`` defaults to the scenario's weight, else zero.
    """
    return CapacitySolver(problem_or_scenario, base).solve(direction)

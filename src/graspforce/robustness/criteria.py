"""Failure criteria for a perturbed grasp; each gives a per-sample factor S (fail: S > kappa).

Notation: planned forces lambda* (the method's answer on the planned geometry), planned
normal forces f_i* = l*_n,i [N]; at the perturbed contacts G', J', exact cones K_i' with the
TRUE friction mu_i' (not divided by the safety factor eta), load g' (see settling below).

``grip`` (the hand squeezes with the planned normal forces times kappa):

    S_grip = min { s :  exists lambda,  G' lambda = -g',  lambda_i in K_i',
                        l_n,i <= s c_i,  tau_L <= J'^T lambda <= tau_U }

with caps c_i = max(f_i*, f_floor) and, when the problem has an actuation model
(:class:`graspforce.Actuation`), its rows on J'^T lambda as well (u_L <= u <= u_U, the
mechanism's equalities: ``core.actuation.limit_rows`` of J'; the actuation itself is held at
the planned posture, which the perturbation does not move).  The grasp holds at grip factor
kappa iff S_grip <= kappa.
A convex SOCP in (lambda, s) solved with Clarabel; its sparsity is the same for every sample,
so one solver is built per grasp and only A's values and b are updated per sample.  The rows
are conic_form's, built by its raw-array builders on each sample's G', J', mu'
(:func:`graspforce.core.conic_form.equilibrium_rows`, ``torque_rows`` (each row scaled to unit
1-norm, as for every method; only joints some active contact moves), ``normal_selector``
for the caps, ``friction_rows``), so a constraint is written in one place.  Contacts
with c_i = 0 (planned released, f_i* <= 1e-6 max_j f_j*, and no floor) may not push at all:
they are left out.  S_grip = inf when no factor suffices (e.g. torque limits, or a load the
remaining contacts cannot resist).

``replan`` (paper eq. 25, z = f_min - f_opt: the same method re-run on the perturbed grasp):

    S_replan = sum_i l'_n,i / sum_i f_i*     (l' the method's answer on G', J', mu'; the same
                                              min_normal, friction safety and torque limits)

and S_replan = inf when the method finds no solution.  Fails at kappa iff S_replan > kappa.

Settling (rank-deficient G, e.g. two hard contacts, rank 5).  The moment about the line
through the contacts cannot be resisted; the object swings about that line and settles where
the load has no moment about it.  When the planned grasp is rank deficient, each perturbed
load is settled by removing the moment component the perturbed grasp cannot resist,

    g' = g - [0; U_m (U_m^T U_m)^-1 U^T g]          (U: left null space of G', U_m its
                                                     moment rows; for two contacts on the
                                                     line e: remove e (e . m_line))

which keeps the force part and puts g' in range(G').  The removed moment [N m] and the
unresisted axis are recorded per sample.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import clarabel
import numpy as np
from scipy import sparse

from ..core.actuation import limit_rows
from ..core.checks import check_matrix, check_vector
from ..core.conic_form import (
    equilibrium_rows,
    friction_cones,
    friction_rows,
    linear_cones,
    map_status,
    normal_selector,
    settings,
    solve_clarabel,
    status_name,
    torque_rows,
)
from ..core.contact import Contact, cone_scaling
from ..core.grasp import Grasp, left_singular_vectors
from ..core.problem import ForceProblem
from ..core.solution import Solution
from ..errors import InputError
from ..solvers import solve
from .perturb import GraspModel, Sample

__all__ = ["CRITERIA", "GripCriterion", "ReplanCriterion", "settle_load"]

CRITERIA = ("grip", "replan", "rerun", "reach")  # rerun, reach: see .readings
RELEASED = 1e-6  # planned normal force below this fraction of the largest: released


def check_criteria(criteria: str | Sequence[str]) -> tuple[str, ...]:
    """A non-empty tuple of known criterion names."""
    if isinstance(criteria, str):
        criteria = (criteria,)
    try:
        crit = tuple(criteria)  # type: ignore[arg-type]
    except TypeError as e:
        raise InputError(f"criteria must be names from {CRITERIA}, got {criteria!r}") from e
    if not crit:
        raise InputError(f"give at least one criterion from {CRITERIA}")
    for c in crit:
        if c not in CRITERIA:
            raise InputError(f"unknown criterion {c!r}; allowed: {', '.join(CRITERIA)}")
    return crit


def settle_load(
    G: np.ndarray, g: np.ndarray, deficiency: int
) -> tuple[np.ndarray, float, np.ndarray]:
    """(g', removed moment norm [N m], unresisted direction (6,)) for ``deficiency`` = 6 - rank.

    ``deficiency`` 0 returns g unchanged.  See the module docstring for the formula.
    """
    if deficiency <= 0:
        return g, 0.0, np.zeros(6)
    u = left_singular_vectors(G)[:, 6 - deficiency :]  # (6, 6): no m x m factor
    um = u[3:]
    c = u.T @ g
    sv = np.linalg.svd(um, compute_uv=False)
    if sv.min() > 1e-9 * max(sv.max(), 1e-300):
        dm = um @ np.linalg.solve(um.T @ um, c)
        g2 = g.copy()
        g2[3:] -= dm
        removed = float(np.linalg.norm(dm))
    else:  # no pure-moment fix exists: drop the whole unresisted component
        g2 = g - u @ c
        removed = float(np.linalg.norm(u @ c))
    direction = u[:, 0] / np.linalg.norm(u[:, 0])
    return g2, removed, direction


class GripCriterion:
    """S_grip per sample, one Clarabel solver per grasp (see module docstring).

    Parameters: the grasp model, the planned normal forces f* (n_c,) [N], and the floor
    f_floor [N] on the caps (default 0: released contacts do not push).
    """

    name = "grip"

    def __init__(
        self, model: GraspModel, planned_normals: np.ndarray, floor: float = 0.0, **options: Any
    ) -> None:
        p = model.problem
        f = check_vector("planned normal forces [N]", planned_normals, p.n_contacts)
        try:
            floor = float(floor)
        except (TypeError, ValueError) as e:
            raise InputError(f"release floor must be a number >= 0 [N], got {floor!r}") from e
        if not np.isfinite(floor) or floor < 0:
            raise InputError(f"release floor must be finite and >= 0 [N], got {floor!r}")
        released = f <= RELEASED * max(float(f.max()), 1e-300)
        caps = np.where(released, 0.0, f)
        caps = np.maximum(caps, floor)
        self.active = np.nonzero(caps > 0)[0]
        if self.active.size == 0:
            raise InputError("the plan applies no normal force at any contact: nothing to grip")
        self.caps = caps
        self.model = model
        cols = np.concatenate([np.arange(p.offsets[i], p.offsets[i + 1]) for i in self.active])
        self.cols = cols  # positions of the active lambda entries in the full lambda
        ma = cols.size
        nx = ma + 1
        self.nx = nx
        # limit rows (core.actuation.LimitRows: torques, actuators, the mechanism's
        # equalities): the torque rows of joints some active contact moves; every finite
        # actuator and equality row (a combination of joints: its pattern is dense)
        self.rows_eq, self.rows_up, self.rows_lo, jmask = self._limit_rows(model, self.active, cols)
        n_eq, n_up, n_lo = self.rows_eq.size, self.rows_up.size, self.rows_lo.size
        na = self.active.size
        r_eq, r_up, r_lo = 6, 6 + n_eq, 6 + n_eq + n_up
        r_cap = r_lo + n_lo
        r_soc = r_cap + na
        nrows = r_soc + ma
        self._r = (r_eq, r_up, r_lo, r_cap, r_soc)
        pat = np.zeros((nrows, nx), bool)
        pat[:6, :ma] = True
        for r0, rows in ((r_eq, self.rows_eq), (r_up, self.rows_up), (r_lo, self.rows_lo)):
            pat[r0 : r0 + rows.size, :ma] = jmask[:, rows].T
        # caps: l_n,i - c_i s <= 0
        local_off = np.concatenate([[0], np.cumsum(p.sizes[self.active])])
        self.local_off = local_off
        for a in range(na):
            pat[r_cap + a, local_off[a]] = True
            pat[r_cap + a, ma] = True
        pat[r_soc + np.arange(ma), np.arange(ma)] = True
        cc, rr = np.nonzero(pat.T)  # CSC order: by column, then row
        self._ri, self._ci = rr, cc
        indptr = np.concatenate([[0], np.cumsum(np.bincount(cc, minlength=nx))])
        self._indptr = indptr
        A = np.zeros((nrows, nx))
        # caps: the rows e_n^T lambda_i <= c_i s (conic_form's normal-force selector, with the
        # bound moved into the variable s's column)
        A[r_cap:r_soc, :ma] = normal_selector(local_off[:-1], np.arange(na), ma).toarray()
        A[r_cap:r_soc, ma] = -caps[self.active]
        self._A = A
        self._b = np.zeros(nrows)  # the caps' b is 0; the other blocks are set per sample
        cones = linear_cones(n_eq + n_up + n_lo + na, n_eq)
        self._cones = cones + friction_cones(p.sizes[self.active])
        q = np.zeros(nx)
        q[-1] = 1.0
        self._q = q
        self._P = sparse.csc_matrix((nx, nx))
        opts = {"tol_gap_abs": 1e-9, "tol_gap_rel": 1e-9, "tol_feas": 1e-9, "max_iter": 100}
        opts.update(options)
        self._settings = settings(**opts)
        self._solver: Any = None

    @staticmethod
    def _limit_rows(model: GraspModel, active: np.ndarray, cols: np.ndarray):
        """(exact equality rows, upper rows, lower rows: indices into the problem's stacked
        limit rows; the (ma, n) pattern of the active lambda entries in them)."""
        p = model.problem
        lr = p.limit_rows
        none = np.zeros(0, int)
        if not lr.n_rows:
            return none, none, none, np.zeros((cols.size, 0), bool)
        jpat = np.abs(p.jacobian[cols]) > 0
        for arr in (model.jv, model.jw, model.jw_fixed):
            if arr is not None:
                per = np.any(np.abs(arr[active]) > 0, axis=1)  # (na, k)
                jpat |= np.repeat(per, p.sizes[active], axis=0)
        mask = np.ones((cols.size, lr.n_rows), bool)  # actuator and equality rows: dense
        mask[:, lr.joints] = jpat
        kept = np.zeros(lr.n_rows, bool)
        kept[lr.joints] = np.any(jpat, axis=0)  # a joint no active contact moves: no row
        kept[lr.n_joints :] = True
        exact = lr.is_equality & kept & ((lr.scale > 0) | (lr.upper != 0))
        up = np.flatnonzero(kept & ~lr.is_equality & np.isfinite(lr.upper))
        lo = np.flatnonzero(kept & ~lr.is_equality & np.isfinite(lr.lower))
        return np.flatnonzero(exact), up, lo, mask

    def _fill(
        self, G: np.ndarray, J: np.ndarray | None, mu: np.ndarray, tors: np.ndarray, g: np.ndarray
    ) -> None:
        p = self.model.problem
        A, b = self._A, self._b
        ma = self.cols.size
        r_eq, r_up, r_lo, _, r_soc = self._r
        A[:6, :ma], b[:6] = equilibrium_rows(G[:, self.cols], g)
        if J is not None and (self.rows_eq.size or self.rows_up.size or self.rows_lo.size):
            # the active contacts' rows only (the others push nothing): R = [J|J_u|J_N] is
            # row-wise in J, so the limit rows of J's active rows are R's active rows
            lr = limit_rows(J[self.cols], p.torque_lower, p.torque_upper, p.actuation, ma)
            R = lr.matrix
            for r0, rows, bound, sign in (
                (r_eq, self.rows_eq, lr.upper, 1.0),
                (r_up, self.rows_up, lr.upper, 1.0),
                (r_lo, self.rows_lo, lr.lower, -1.0),
            ):
                if rows.size:
                    A[r0 : r0 + rows.size, :ma], b[r0 : r0 + rows.size], _ = torque_rows(
                        R, bound, sign, rows
                    )
        act = self.active  # the exact cones at the true friction: -D lambda + s in SOC
        D = cone_scaling([p.models[i] for i in act], mu[act], tors[act])
        A[r_soc + np.arange(ma), np.arange(ma)] = friction_rows(D).diagonal()

    def _checked(self, G, J, mu, tors, g):
        """The sample's arrays as float64 of the problem's shapes (InputError/DimensionError
        otherwise); the sampler's own arrays pass through after a shape test."""
        p = self.model.problem
        m, nc = p.n_vars, p.n_contacts
        G = check_matrix("perturbed G (6 x m)", G, (6, m))
        if J is not None:
            J = check_matrix("perturbed jacobian (m x k)", J, (m, p.n_joints))
        mu = check_vector("perturbed friction mu", mu, nc)
        tors = check_vector("perturbed torsion mu_t [m]", tors, nc, finite=False)  # NaN: hard
        g = check_vector("load g (6 numbers [N, N m])", g, 6)
        return G, J, mu, tors, g

    def factor(
        self, G: np.ndarray, J: np.ndarray | None, mu: np.ndarray, tors: np.ndarray, g: np.ndarray
    ) -> tuple[float, str]:
        """(S_grip, Clarabel status) for one perturbed grasp: G (6, m), J (m, k) or None,
        mu (n_c,), mu_t (n_c,) [m], the load g (6,) [N, N m]."""
        G, J, mu, tors, g = self._checked(G, J, mu, tors, g)
        self._fill(G, J, mu, tors, g)
        data = self._A[self._ri, self._ci]
        if self._solver is None:
            A = sparse.csc_matrix((data, self._ri, self._indptr), shape=self._A.shape)
            self._solver = clarabel.DefaultSolver(
                self._P, self._q, A, self._b.copy(), self._cones, self._settings
            )
        else:
            self._solver.update(A=data, b=self._b)
        result = solve_clarabel(self._solver)
        st, status = status_name(result.status), map_status(result.status)
        if status == "optimal":
            return float(result.x[-1]), st
        if status == "infeasible":
            return float("inf"), st
        return float("nan"), st

    def lam(self) -> np.ndarray | None:
        """The last solve's full lambda (m,) (zeros at left-out contacts), for checks."""
        if self._solver is None:
            return None
        x = np.array(solve_clarabel(self._solver).x)  # cheap re-solve of the current data
        lam = np.zeros(self.model.problem.n_vars)
        lam[self.cols] = x[:-1]
        return lam


class ReplanCriterion:
    """S_replan per sample: re-run ``method`` on the perturbed grasp (module docstring)."""

    name = "replan"

    def __init__(self, model: GraspModel, method: str, planned: Solution, **options: Any):
        self.model = model
        self.method = method
        self.options = options
        self.planned_total = float(np.sum(planned.normal_forces))
        if not self.planned_total > 0:
            raise InputError("the plan applies no normal force: replan ratio undefined")

    def problem_at(self, sample: Sample, k: int) -> ForceProblem:
        """The perturbed ForceProblem of draw ``k`` (same limits, f_min and safety factor)."""
        p = self.model.problem
        contacts = []
        for i, c in enumerate(self.model.grasp.contacts):
            contacts.append(
                Contact(
                    sample.positions[k, i],
                    sample.frames[k, i, :, 0],
                    float(sample.mu[k, i]),
                    model=c.model,
                    torsion=float(sample.torsion[k, i]) if c.model.soft else None,
                    tangent=sample.frames[k, i, :, 1],
                )
            )
        grasp = Grasp(contacts, center=self.model.grasp.center)
        J = None if sample.J is None else sample.J[k]
        return ForceProblem(
            grasp,
            jacobian=J,
            torque_lower=p.torque_lower if J is not None else None,
            torque_upper=p.torque_upper if J is not None else None,
            actuation=p.actuation if J is not None else None,
            min_normal=p.min_normal,
            friction_safety=p.friction_safety,
            torsion_weight=p.torsion_weight,
        )

    def factor(self, sample: Sample, k: int, g: np.ndarray) -> tuple[float, str]:
        """(S_replan, solution status) for draw ``k`` under load ``g``."""
        sol = solve(self.problem_at(sample, k), g, method=self.method, **self.options)
        if not sol.found:
            return float("inf"), sol.status
        return float(np.sum(sol.normal_forces)) / self.planned_total, sol.status

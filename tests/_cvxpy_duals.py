"""cvxpy's statement of the force problem with the duals in graspforce's convention (test helper).

L = f(lambda) + y^T (G lambda + g) + nu_U^T (J^T lambda - tau_U) + nu_L^T (tau_L - J^T lambda)
    + nu_f^T (f_min - l_n)

cvxpy's duals of ``expr == 0`` and ``expr <= 0`` are the multipliers of ``+ dual^T expr`` in the
Lagrangian, so writing each constraint as (the bracket above) == / <= 0 gives our signs
directly.  f = ||W lambda||^2 ("quadratic") or sum l_n ("sum").
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import graspforce as gf
from _extras import optional

cp = optional("cvxpy")  # or a stand-in that fails on use (tests/_extras.py)


@dataclass
class Duals:
    status: str
    lam: np.ndarray | None
    value: float
    y: np.ndarray
    nu_lower: np.ndarray
    nu_upper: np.ndarray
    nu_min: np.ndarray


def cone_constraints(p: gf.ForceProblem, lam) -> list:
    """The exact friction cones of p on the cvxpy variable lam (HF circular, SF elliptic)."""
    cons = []
    for i in range(p.n_contacts):
        o = p.offsets[i]
        if p.models[i] == "hard":
            cons.append(cp.SOC(p.mu[i] * lam[o], lam[o + 1 : o + 3]))
        else:
            v = cp.hstack([lam[o + 1] / p.mu[i], lam[o + 2] / p.mu[i], lam[o + 3] / p.torsion[i]])
            cons.append(cp.SOC(lam[o], v))
    return cons


def torque_constraints(p: gf.ForceProblem, lam) -> list:
    """tau_L <= J^T lam <= tau_U on the finite limits of p (no rows without a Jacobian)."""
    if p.jacobian is None:
        return []
    tau = p.jacobian.T @ lam
    up, lo = np.isfinite(p.torque_upper), np.isfinite(p.torque_lower)
    cons = []
    if up.any():
        cons.append(tau[np.flatnonzero(up)] <= p.torque_upper[up])
    if lo.any():
        cons.append(tau[np.flatnonzero(lo)] >= p.torque_lower[lo])
    return cons


def cvxpy_duals(p: gf.ForceProblem, g: np.ndarray, objective: str = "quadratic") -> Duals:
    lam = cp.Variable(p.n_vars)
    eq = p.G @ lam + g == 0
    cons = [eq]
    cons += cone_constraints(p, lam)
    k = p.n_joints
    up_rows = lo_rows = np.zeros(0, dtype=int)
    if p.has_torque_limits:
        tau = p.jacobian.T @ lam
        up_rows = np.nonzero(np.isfinite(p.torque_upper))[0]
        lo_rows = np.nonzero(np.isfinite(p.torque_lower))[0]
    c_up = tau[up_rows] - p.torque_upper[up_rows] <= 0 if up_rows.size else None
    c_lo = p.torque_lower[lo_rows] - tau[lo_rows] <= 0 if lo_rows.size else None
    need = np.nonzero(p.min_normal > 0)[0]
    c_min = p.min_normal[need] - lam[p.normal_index[need]] <= 0 if need.size else None
    cons += [c for c in (c_up, c_lo, c_min) if c is not None]
    if objective == "quadratic":
        f = cp.sum_squares(cp.multiply(p.weights, lam))
    else:
        f = cp.sum(lam[p.normal_index])
    prob = cp.Problem(cp.Minimize(f), cons)
    prob.solve(solver=cp.CLARABEL)
    nu_u, nu_l, nu_f = np.zeros(k), np.zeros(k), np.zeros(p.n_contacts)
    if c_up is not None:
        nu_u[up_rows] = c_up.dual_value
    if c_lo is not None:
        nu_l[lo_rows] = c_lo.dual_value
    if c_min is not None:
        nu_f[need] = c_min.dual_value
    x = None if lam.value is None else np.array(lam.value)
    y = np.zeros(6) if eq.dual_value is None else np.array(eq.dual_value)
    value = float(prob.value) if x is not None else float("nan")
    return Duals(prob.status, x, value, y, nu_l, nu_u, nu_f)

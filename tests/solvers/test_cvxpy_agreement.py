"""socp against an independent cvxpy formulation of the same SOCP.

cvxpy (a test-only dependency) states the problem from its definition: minimise
||W lambda||^2 s.t. G lambda = -g, each contact in its exact cone written with cp.SOC
(HF: ||(l_t, l_o)|| <= mu l_n; SF: ||(l_t/mu, l_o/mu, l_m/mu_t)|| <= l_n) and the torque
limits as two-sided inequalities; it is solved with SCS's or Clarabel's cvxpy interface
(different code path from graspforce's own Clarabel matrices).
"""

from __future__ import annotations

import numpy as np
import pytest

import graspforce as gf
from _extras import optional
from _random_grasps import random_grasp

cp = optional("cvxpy")  # or a stand-in that fails on use (tests/_extras.py)
pytestmark = pytest.mark.cvxpy  # every test here checks against cvxpy


def cvxpy_socp(p: gf.ForceProblem, g: np.ndarray) -> tuple[str, np.ndarray | None, float]:
    lam = cp.Variable(p.n_vars)
    cons = [p.G @ lam == -g]
    for i in range(p.n_contacts):
        o = p.offsets[i]
        if p.models[i] == "hard":
            cons.append(cp.norm(lam[o + 1 : o + 3]) <= p.mu[i] * lam[o])
        else:
            v = cp.hstack([lam[o + 1] / p.mu[i], lam[o + 2] / p.mu[i], lam[o + 3] / p.torsion[i]])
            cons.append(cp.norm(v) <= lam[o])
    if p.has_torque_limits:
        tau = p.jacobian.T @ lam
        up, lo = np.isfinite(p.torque_upper), np.isfinite(p.torque_lower)
        if up.any():
            cons.append(tau[np.nonzero(up)[0]] <= p.torque_upper[up])
        if lo.any():
            cons.append(tau[np.nonzero(lo)[0]] >= p.torque_lower[lo])
    prob = cp.Problem(cp.Minimize(cp.sum_squares(cp.multiply(p.weights, lam))), cons)
    prob.solve(solver=cp.CLARABEL)
    x = None if lam.value is None else np.array(lam.value)
    return prob.status, x, float(prob.value) if x is not None else float("nan")


@pytest.mark.parametrize("binding", [False, True])
@pytest.mark.parametrize("model", ["hard", "soft"])
@pytest.mark.parametrize(("n", "seed"), [(2, 0), (3, 1), (15, 2)])
def test_socp_matches_cvxpy(n, seed, model, binding):
    rg = random_grasp(seed, n, model, binding=binding)
    sol = gf.solve(rg.problem, rg.wrench)
    status, lam, value = cvxpy_socp(rg.problem, rg.wrench)
    assert sol.found and status == "optimal"
    assert sol.objective == pytest.approx(value, rel=1e-6)
    assert np.abs(sol.lam - lam).max() <= 1e-4 * np.abs(lam).max()


def test_socp_and_cvxpy_agree_on_infeasible():
    rg = random_grasp(2, 3, "hard", binding=True)
    p = rg.problem
    k = p.n_joints
    tight = p.with_options(torque_lower=-0.01 * np.ones(k), torque_upper=0.01 * np.ones(k))
    status, _, _ = cvxpy_socp(tight, rg.wrench)
    assert status == "infeasible"
    assert gf.solve(tight, rg.wrench).status == "infeasible"

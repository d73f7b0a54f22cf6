"""socp against an independent cvxpy formulation of the same SOCP.

cvxpy (a test-only dependency) states the problem from its definition: minimise
||W lambda||^2 s.t. G lambda = -g, each contact in its exact cone written with cp.SOC
(HF: ||(l_t, l_o)|| <= mu l_n; SF: ||(l_t/mu, l_o/mu, l_m/mu_t)|| <= l_n) and the torque
limits as two-sided inequalities (tests/_cvxpy_duals.py, the statement the other cvxpy
checks share); it is solved with Clarabel through cvxpy (a different code path from
graspforce's own Clarabel matrices).
"""

from __future__ import annotations

import numpy as np
import pytest

import graspforce as gf
from _cvxpy_duals import cvxpy_duals
from _random_grasps import random_grasp

pytestmark = pytest.mark.cvxpy  # every test here checks against cvxpy


def cvxpy_socp(p: gf.ForceProblem, g: np.ndarray) -> tuple[str, np.ndarray | None, float]:
    """cvxpy's status, optimum and optimal value (tests/_cvxpy_duals.py states the problem)."""
    d = cvxpy_duals(p, g)
    return d.status, d.lam, d.value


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

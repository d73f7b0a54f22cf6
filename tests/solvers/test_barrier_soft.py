"""method="barrier" on soft fingers: the friction-angle term on the elliptic cone."""

from __future__ import annotations

import numpy as np
import pytest

from _extras import optional
from _random_grasps import random_grasp
from graspforce.solvers import get_solver

cp = optional("cvxpy")  # or a stand-in that fails on use (tests/_extras.py)


def test_soft_cost_derivatives_match_finite_differences():
    rg = random_grasp(5, 3, "soft")
    solver = get_solver(rg.problem, "barrier")
    lam = rg.problem.pinv @ -rg.wrench + rg.problem.null_space @ np.ones(
        rg.problem.null_space.shape[1]
    )
    f_max, k = 50.0, 0.05
    _, grad, H = solver.cost(lam, f_max, k)
    h = 1e-6
    eye = np.eye(len(lam))
    fd_g = np.array(
        [
            (solver.cost(lam + h * e, f_max, k)[0] - solver.cost(lam - h * e, f_max, k)[0])
            / (2 * h)
            for e in eye
        ]
    )
    fd_h = np.array(
        [
            (solver.cost(lam + h * e, f_max, k)[1] - solver.cost(lam - h * e, f_max, k)[1])
            / (2 * h)
            for e in eye
        ]
    )
    assert np.allclose(fd_g, grad, rtol=1e-5, atol=1e-6 * np.abs(grad).max())
    assert np.allclose(fd_h, H, rtol=1e-4, atol=1e-5 * np.abs(H).max())


@pytest.mark.cvxpy
@pytest.mark.parametrize("seed", [0, 1])
def test_soft_barrier_matches_cvxpy(seed):
    """The same objective in cvxpy: terms 1/(2 s^2) of l_n, f_max - ||f||, and
    l_n - cos(atan mu) ||(l_n, l_t, l_o, mu l_m / mu_t)||."""
    rg = random_grasp(seed, 3, "soft")
    p, g = rg.problem, rg.wrench
    f_max = 10 * np.abs(g).max()
    sol = get_solver(p, "barrier", k=1e-4).solve(g)
    assert sol.found, sol.info
    assert sol.residuals()["cone_margin"] > 0  # strictly inside every elliptic cone
    lam = cp.Variable(p.n_vars)
    terms = []
    for i in range(p.n_contacts):
        li = lam[4 * i : 4 * i + 4]
        c = 1 / np.sqrt(1 + p.mu[i] ** 2)
        scaled = cp.hstack([li[0], li[1], li[2], p.mu[i] / p.torsion[i] * li[3]])
        terms += [
            cp.power(li[0], -2),
            cp.power(f_max - cp.norm(li[:3]), -2),
            cp.power(li[0] - c * cp.norm(scaled), -2),
        ]
    prob = cp.Problem(cp.Minimize(0.5 * sum(terms)), [p.G @ lam == -g])
    prob.solve(solver=cp.CLARABEL)
    ref = lam.value
    assert np.abs(sol.lam - ref).max() <= 1e-5 * np.abs(ref).max()
    assert np.isclose(sol.objective, prob.value, rtol=1e-6)

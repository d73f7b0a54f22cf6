"""method="barrier": SynGrasp's SGVcost barrier against a closed form and a cvxpy model."""

from __future__ import annotations

import numpy as np
import pytest

import graspforce as gf
from _extras import optional
from _random_grasps import random_grasp
from graspforce.errors import InputError
from graspforce.solvers import get_solver
from graspforce.solvers.barrier import barrier_terms

cp = optional("cvxpy")  # or a stand-in that fails on use (tests/_extras.py)


def test_barrier_terms_are_c1():
    k = 0.3
    v, dv, _ = barrier_terms(np.array([-k - 1e-12, -k + 1e-12]), k)
    assert np.allclose(v, 1 / (2 * k**2)) and np.allclose(dv, 1 / k**3)
    s = np.linspace(-2.0, 0.5, 101)
    v, dv, d2v = barrier_terms(s, k)
    h = 1e-6
    fd = (barrier_terms(s + h, k)[0] - barrier_terms(s - h, k)[0]) / (2 * h)
    assert np.allclose(fd, dv, rtol=1e-5)
    assert np.all(dv > 0) and np.all(d2v > 0)  # increasing and convex


def test_two_fingers_closed_form():
    """Opposed fingers, no load: lambda_i = (s, 0, 0), V = 1/s^2 + 1/(f_max - s)^2
    + 1/((1 - c) s)^2 with c = cos(atan mu), so s = f_max / (1 + q), q = (1 + (1-c)^-2)^(-1/3)."""
    mu, f_max = 0.5, 10.0
    grasp = gf.Grasp(
        [gf.Contact([0, -0.02, 0], [0, 1, 0], mu), gf.Contact([0, 0.02, 0], [0, -1, 0], mu)]
    )
    sol = get_solver(gf.ForceProblem(grasp), "barrier", f_max=f_max).solve(np.zeros(6))
    c = 1 / np.sqrt(1 + mu**2)
    q = (1 + (1 - c) ** -2) ** (-1 / 3)
    s = f_max / (1 + q)
    assert sol.found, sol.info
    assert np.allclose(sol.normal_forces, s, rtol=1e-9)
    assert np.abs(sol.object_forces[:, [0, 2]]).max() <= 1e-9
    assert np.isclose(sol.objective, 1 / s**2 + 1 / (f_max - s) ** 2 + 1 / ((1 - c) * s) ** 2)


@pytest.mark.cvxpy
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_barrier_matches_cvxpy(seed):
    """Same objective in cvxpy (the pure barrier; the quadratic continuation is inactive at the
    optimum, checked), solved by a conic solver: forces agree."""
    rg = random_grasp(seed, 3, "hard")
    p, g = rg.problem, rg.wrench
    f_max = 10 * np.abs(g).max()
    sol = get_solver(p, "barrier", k=1e-4).solve(g)
    assert sol.found, sol.info
    lam = cp.Variable(p.n_vars)
    terms = []
    for i in range(p.n_contacts):
        li = lam[3 * i : 3 * i + 3]
        c = 1 / np.sqrt(1 + p.mu[i] ** 2)
        terms += [
            cp.power(li[0], -2),
            cp.power(f_max - cp.norm(li), -2),
            cp.power(li[0] - c * cp.norm(li), -2),
        ]
    prob = cp.Problem(cp.Minimize(0.5 * sum(terms)), [p.G @ lam == -g])
    prob.solve(solver=cp.CLARABEL)
    ref = lam.value
    assert np.abs(sol.lam - ref).max() <= 1e-5 * np.abs(ref).max()
    assert np.isclose(sol.objective, prob.value, rtol=1e-6)
    k = sol.info["k"]
    L = sol.lam.reshape(-1, 3)
    assert L[:, 0].min() > k  # every sigma < -k: the pure barrier region


def test_barrier_respects_torque_limits_and_differs_from_socp():
    rg = random_grasp(4, 3, "hard", binding=True)
    ref = gf.solve(rg.problem, rg.wrench)
    sol = gf.solve(rg.problem, rg.wrench, method="barrier")
    assert sol.found and sol.check()
    # strictly inside every cone and torque limit (a centred grip), while socp's optimum sits
    # on a boundary: the helper's torque limits bind there
    p = rg.problem

    def slack(lam):
        tau = p.jacobian.T @ lam
        return min(np.min(p.torque_upper - tau), np.min(tau - p.torque_lower))

    assert sol.residuals()["cone_margin"] > 1e-3 * np.abs(sol.lam).max()
    assert slack(sol.lam) > 1e-3 * np.abs(p.jacobian.T @ sol.lam).max()
    assert abs(slack(ref.lam)) < 1e-6 * np.abs(p.jacobian.T @ ref.lam).max()
    assert sol.objective == sol.info["barrier_cost"] and ref.objective < sol.lam @ sol.lam


def test_barrier_infeasible_is_not_optimal():
    sc = gf.scenarios.paper_grasp("tip", model="hard")
    top = gf.scenarios.loads("tip")[99::100]
    g = next(w for w in top if gf.solve(sc.problem, w).status == "infeasible")
    sol = gf.solve(sc.problem, g, method="barrier")
    assert not sol.found


def test_barrier_rejects_bad_options():
    rg = random_grasp(0, 2, "hard")
    with pytest.raises(InputError):
        get_solver(rg.problem, "barrier", k=0)

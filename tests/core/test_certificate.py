"""Certificate.from_multipliers / from_ray: the dual side of an answer."""

from __future__ import annotations

import numpy as np
import pytest

import graspforce as gf
from _cvxpy_duals import cvxpy_duals
from _random_grasps import inside_force, random_contacts, random_grasp

Certificate = gf.Certificate


@pytest.mark.cvxpy
@pytest.mark.parametrize("model", ["hard", "soft"])
@pytest.mark.parametrize("seed", [1, 2])
def test_cvxpy_kkt_point_holds(seed, model):
    rg = random_grasp(seed, 6, model, binding=True)
    d = cvxpy_duals(rg.problem, rg.wrench)
    assert d.status == "optimal"
    cert = Certificate.from_multipliers(
        rg.problem, rg.wrench, d.lam, d.y, d.nu_lower, d.nu_upper, tolerances={"primal": 1e-6}
    )
    assert cert.dual_residual <= 1e-5 and cert.duality_gap <= 1e-5, cert
    assert cert.holds
    assert set(cert.binding_torques) <= set(rg.limited_joints)
    assert np.all(cert.torque_upper_multipliers >= 0) and np.all(cert.torque_lower_multipliers >= 0)


@pytest.mark.cvxpy
def test_wrong_multiplier_sign_fails():
    rg = random_grasp(2, 6, "hard", binding=True)
    d = cvxpy_duals(rg.problem, rg.wrench)
    cert = Certificate.from_multipliers(rg.problem, rg.wrench, d.lam, -d.y, d.nu_lower, d.nu_upper)
    assert not cert.holds and cert.dual_residual > 1e-3


def lam0_of(seed: int, n: int, model: str) -> np.ndarray:
    """random_grasp's lambda_0: strictly inside every cone, G lambda_0 = -g (same draws)."""
    rng = np.random.default_rng(seed)
    base = gf.ForceProblem(gf.Grasp(random_contacts(rng, n, model)))
    return inside_force(rng, base)


@pytest.mark.cvxpy
def test_suboptimal_primal_fails():
    rg = random_grasp(1, 6, "hard")
    d = cvxpy_duals(rg.problem, rg.wrench)
    p = rg.problem
    lam = 0.99 * d.lam + 0.01 * lam0_of(1, 6, "hard")  # feasible (convex), not optimal
    assert p.cone_margins(lam).min() > 0
    assert not Certificate.from_multipliers(p, rg.wrench, lam, d.y).holds
    assert not Certificate.from_primal(p, rg.wrench, lam).holds


def test_outside_range_ray_holds():
    c1 = gf.Contact([0, -0.01, 0], [0, 1, 0], mu=0.6)
    c2 = gf.Contact([0, 0.01, 0], [0, -1, 0], mu=0.6)
    p = gf.ForceProblem(gf.Grasp([c1, c2]))
    g = np.array([0, 0, -1.0, 0, 0.3, 0])  # moment about the contact line: outside range(G)
    y = g - p.G @ (p.pinv @ g)
    cert = Certificate.from_ray(p, g, y)
    assert cert.holds and cert.infeasibility_ray is not None
    assert not Certificate.from_ray(p, g, -y).holds


def test_zero_problem_is_exact():
    c1 = gf.Contact([0, -0.01, 0], [0, 1, 0], mu=0.6)
    c2 = gf.Contact([0, 0.01, 0], [0, -1, 0], mu=0.6)
    p = gf.ForceProblem(gf.Grasp([c1, c2]))
    cert = Certificate.from_multipliers(p, np.zeros(6), np.zeros(6), np.zeros(6))
    assert cert.holds and cert.primal_residual == cert.dual_residual == cert.duality_gap == 0


# ------------------------------------------------------------------ the methods' certificates
def _assert_close(a, b, scale, rtol):
    assert np.abs(np.asarray(a) - np.asarray(b)).max(initial=0.0) <= rtol * scale


def _assert_multipliers_match(sol, d) -> float:
    """A found, holding certificate whose y and nu equal cvxpy's duals ``d`` to 1e-4 of their
    largest entry; returns that entry."""
    c = sol.certificate
    assert sol.found and c.holds
    big = max(np.abs(d.y).max(), np.abs(d.nu_upper).max(), np.abs(d.nu_lower).max())
    _assert_close(c.equilibrium_multipliers, d.y, big, 1e-4)
    _assert_close(c.torque_upper_multipliers, d.nu_upper, big, 1e-4)
    _assert_close(c.torque_lower_multipliers, d.nu_lower, big, 1e-4)
    return big


@pytest.mark.cvxpy
@pytest.mark.parametrize("method", ["socp", "lmi"])
@pytest.mark.parametrize(("seed", "model"), [(1, "hard"), (2, "soft"), (4, "hard")])
def test_quadratic_multipliers_match_cvxpy(method, seed, model):
    """Sign and size of y and nu against cvxpy's duals, on problems whose limits bind."""
    rg = random_grasp(seed, 6, model, binding=True)
    sol = gf.solve(rg.problem, rg.wrench, method=method)
    d = cvxpy_duals(rg.problem, rg.wrench)
    c = sol.certificate
    big = _assert_multipliers_match(sol, d)
    assert c.binding_torques.size > 0  # the limits bind, with positive multipliers
    nu = c.torque_upper_multipliers + c.torque_lower_multipliers
    assert np.all(nu[c.binding_torques] >= 0) and nu.max() > 1e-3 * big


@pytest.mark.cvxpy
def test_sum_multipliers_match_cvxpy():
    rg = random_grasp(2, 6, "hard", binding=True)
    sol = gf.solve(rg.problem, rg.wrench, method="socp_sum")
    d = cvxpy_duals(rg.problem, rg.wrench, objective="sum")
    _assert_multipliers_match(sol, d)


@pytest.mark.cvxpy
def test_min_normal_multiplier_and_released_set():
    rg = random_grasp(5, 6, "hard")
    fmin = np.full(rg.problem.n_contacts, 0.0)
    free = gf.solve(rg.problem, rg.wrench)
    low = int(np.argmin(free.normal_forces))
    fmin[low] = 1.5 * free.normal_forces[low]  # violated at the free optimum: it must bind
    p = rg.problem.with_options(min_normal=fmin)
    sol = gf.solve(p, rg.wrench)
    d = cvxpy_duals(p, rg.wrench)
    c = sol.certificate
    assert c.holds and low in c.released
    assert c.normal_lower_multipliers[low] > 0
    _assert_close(c.normal_lower_multipliers, d.nu_min, np.abs(d.nu_min).max(), 1e-4)


@pytest.mark.usefixtures("compiled_nonlinear")
@pytest.mark.parametrize("method", ["socp", "lmi", "socp_sum", "linear", "nonlinear"])
def test_sets_agree_with_the_primal(method):
    rg = random_grasp(3, 6, "soft", binding=True)
    p = rg.problem
    sol = gf.solve(p, rg.wrench, method=method)
    c = sol.certificate
    assert sol.found and c.holds, c
    s, t = c.scale, 1e-6
    tau = sol.joint_torques
    at_limit = np.flatnonzero(
        (np.abs(tau - p.torque_upper) <= t * s * np.abs(p.jacobian).sum(0))
        | (np.abs(tau - p.torque_lower) <= t * s * np.abs(p.jacobian).sum(0))
    )
    assert np.array_equal(c.binding_torques, at_limit)
    released = np.flatnonzero(sol.normal_forces <= p.min_normal + t * s)
    assert np.array_equal(c.released, released)
    if method != "linear":  # linear's sliding set is on its polyhedral cone
        margins = p.cone_margins(sol.lam)
        sliding = np.flatnonzero((margins <= t * s) & ~np.isin(np.arange(p.n_contacts), released))
        assert np.array_equal(c.sliding, sliding)
    assert set(c.binding_torques) <= set(rg.limited_joints)


@pytest.mark.usefixtures("compiled_nonlinear")
def test_nonlinear_multipliers_match_socp():
    rg = random_grasp(1, 5, "hard", binding=True)
    a = gf.solve(rg.problem, rg.wrench, method="socp").certificate
    b = gf.solve(rg.problem, rg.wrench, method="nonlinear").certificate
    assert a.holds and b.holds
    big = np.abs(a.equilibrium_multipliers).max()
    _assert_close(a.equilibrium_multipliers, b.equilibrium_multipliers, big, 1e-4)
    _assert_close(a.torque_upper_multipliers, b.torque_upper_multipliers, big, 1e-4)


@pytest.mark.parametrize("method", ["socp", "lmi", "socp_sum", "linear"])
def test_infeasible_answers_carry_a_ray(method):
    rg = random_grasp(2, 3, "hard", binding=True)
    k = rg.problem.n_joints
    tight = rg.problem.with_options(torque_lower=-0.01 * np.ones(k), torque_upper=0.01 * np.ones(k))
    sol = gf.solve(tight, rg.wrench, method=method)
    assert sol.status == "infeasible"
    ray = sol.certificate.infeasibility_ray
    assert ray is not None and ray.shape == (6,) and sol.certificate.holds


def test_a_suboptimal_answer_is_not_reported_optimal():
    """A method whose 'optimal' answer is feasible but 1 % off: the certificate rejects it."""
    from graspforce.solvers.socp import SocpSolver

    class Sloppy(SocpSolver):
        name = "sloppy"

        def _solve(self, g):
            lam, status, it, info = super()._solve(g)[:4]
            p = self.problem
            lam = 0.99 * lam + 0.01 * lam0_of(1, 6, "hard")  # feasible, 1 % towards lambda_0
            return lam, status, it, info, Certificate.from_primal(p, g, lam)

    rg = random_grasp(1, 6, "hard")
    sol = Sloppy(rg.problem).solve(rg.wrench)
    assert rg.problem.cone_margins(sol.lam).min() > 0  # feasible: only optimality is wrong
    assert sol.status == "numerical_error" and "certificate" in sol.info["reason"]


@pytest.mark.parametrize("method", ["socp_sum", "socp"])
@pytest.mark.parametrize(("name", "model"), [("tip", "hard"), ("tripod", "soft")])
def test_ill_scaled_jacobian(method, name, model):
    """Joint columns rescaled by 1e-6 .. 1e6 (tendons in N next to joints in N m; limits
    rescaled alike, so the feasible set is the same): the same statuses and optima.  Before
    the torque rows were equilibrated, socp lost 1e-7 of accuracy and reported
    numerical_error on 10 of 72 tip loads."""
    p = gf.scenarios.paper_grasp(name, model=model).problem
    c = 10.0 ** np.random.default_rng(0).uniform(-6, 6, size=p.n_joints)
    q = p.with_options(
        jacobian=p.jacobian * c, torque_lower=p.torque_lower * c, torque_upper=p.torque_upper * c
    )
    a, b = gf.get_solver(p, method), gf.get_solver(q, method)
    solved = 0
    for w in gf.scenarios.loads(name)[::25]:
        x, y = a.solve(w), b.solve(w)
        assert x.status == y.status
        if x.found:
            solved += 1
            assert y.certificate.holds
            assert y.objective == pytest.approx(x.objective, rel=1e-9)
    assert solved > 30


def _tiny_column_problem(seed: int, model: str):
    """8 contacts, one Jacobian column scale 10^U(-9, 0) per joint, a limit on every joint
    80 % of the way from lambda_0's torque to the unlimited socp_sum optimum's."""
    rng = np.random.default_rng(seed)
    grasp = gf.Grasp(random_contacts(rng, 8, model))
    base = gf.ForceProblem(grasp)
    lam0 = inside_force(rng, base)
    g = -base.G @ lam0
    k = base.n_vars // 2
    J = rng.normal(scale=0.03, size=(base.n_vars, k)) * 10.0 ** rng.uniform(-9, 0, size=k)
    free = gf.solve(gf.ForceProblem(grasp, jacobian=J), g, method="socp_sum")
    tau_opt, tau0 = J.T @ free.lam, J.T @ lam0
    bound = tau0 + 0.8 * (tau_opt - tau0)
    upper = np.where(tau_opt > tau0, bound, np.inf)
    lower = np.where(tau_opt > tau0, -np.inf, bound)
    return gf.ForceProblem(grasp, jacobian=J, torque_lower=lower, torque_upper=upper), g


@pytest.mark.cvxpy
@pytest.mark.parametrize(("seed", "model"), [(0, "hard"), (1, "soft")])
def test_socp_sum_with_tiny_jacobian_columns(seed, model):
    """Before the torque rows were equilibrated, socp_sum called answers 'optimal' that were
    0.25 % (seed 0) and 0.8 % (seed 1) off the true minimum (violating the tiny-column
    limits by 0.5 % of their own scale, hidden by an absolute tolerance)."""
    p, g = _tiny_column_problem(seed, model)
    c = np.abs(p.jacobian).sum(axis=0)
    q = p.with_options(
        jacobian=p.jacobian / c, torque_lower=p.torque_lower / c, torque_upper=p.torque_upper / c
    )
    ref = cvxpy_duals(q, g, objective="sum")  # the same problem with balanced columns
    sol = gf.solve(p, g, method="socp_sum")
    assert sol.found and sol.certificate.holds
    assert sol.objective == pytest.approx(ref.value, rel=1e-6)

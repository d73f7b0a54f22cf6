"""The exact SOCP: closed-form cases, invariants, statuses."""

import math

import numpy as np
import pytest

import graspforce as gf
from _extras import given, settings, st  # hypothesis's, or stand-ins that skip


def antipodal(model="hard", mu=0.6, mu_t=0.005, half=0.0105):
    return gf.Grasp(
        [
            gf.Contact([0, -half, 0], [0, 1, 0], mu, model=model, torsion=mu_t),
            gf.Contact([0, half, 0], [0, -1, 0], mu, model=model, torsion=mu_t),
        ]
    )


@pytest.mark.parametrize("model", ["hard", "soft"])
def test_antipodal_weight_closed_form(model):
    W, mu = 0.981, 0.6
    sol = gf.solve(antipodal(model, mu), [0, 0, -W, 0, 0, 0])
    assert sol.found and sol.status == "optimal"
    assert np.allclose(sol.normal_forces, W / (2 * mu), rtol=1e-7)
    # tangential forces carry W/2 each, upward
    assert np.allclose(sol.object_forces[:, 2], W / 2, rtol=1e-7)
    assert math.isclose(sol.objective, 2 * ((W / (2 * mu)) ** 2 + (W / 2) ** 2), rel_tol=1e-7)
    assert np.allclose(sol.torsion, 0, atol=1e-9)


def test_symmetric_three_finger_closed_form():
    W, mu, r = 9.81, 0.5, 0.02
    contacts = []
    for k in range(3):
        a = 2 * math.pi * k / 3
        p = r * np.array([math.cos(a), math.sin(a), 0])
        contacts.append(gf.Contact(p, -p, mu))
    sol = gf.solve(gf.Grasp(contacts), [0, 0, -W, 0, 0, 0])
    assert sol.found
    assert np.allclose(sol.normal_forces, W / (3 * mu), rtol=1e-7)
    assert np.allclose(sol.object_forces[:, 2], W / 3, rtol=1e-7)


def test_soft_twist_about_grasp_axis():
    M, mu_t = 0.01, 0.005
    twist = [0, 0, 0, 0, M, 0]  # moment about y, the line through both contacts
    soft = gf.solve(antipodal("soft", mu_t=mu_t), twist)
    assert soft.found
    assert np.allclose(soft.normal_forces, M / (2 * mu_t), rtol=1e-6)
    assert np.allclose(np.abs(soft.torsion), M / 2, rtol=1e-6)
    hard = gf.solve(antipodal("hard"), twist)
    assert not hard.found and hard.status == "infeasible"
    assert np.all(np.isnan(hard.lam))


def test_infeasible_when_friction_too_small_for_one_sided_push():
    # all contacts on one face: cannot hold a load pulling away from them
    contacts = [gf.Contact([x, 0, 0], [0, 0, 1], 0.5) for x in (-0.01, 0.01)]
    contacts.append(gf.Contact([0, 0.01, 0], [0, 0, 1], 0.5))
    sol = gf.solve(gf.Grasp(contacts), [0, 0, 1.0, 0, 0, 0])
    assert sol.status == "infeasible"


def test_torque_limits_respected_and_reported():
    grasp = antipodal()
    J = np.zeros((6, 2))
    J[0, 0] = 0.05  # joint 0 pushes contact 1's normal
    J[3, 1] = 0.05
    W = 0.981
    free = gf.solve(grasp, [0, 0, -W, 0, 0, 0])
    problem = gf.ForceProblem(grasp, jacobian=J, torque_lower=[-1, -1], torque_upper=[1, 1])
    sol = gf.solve(problem, [0, 0, -W, 0, 0, 0])
    assert np.allclose(sol.joint_torques, J.T @ sol.lam)
    assert np.isclose(sol.objective, free.objective)
    # a limit below the needed torque makes it infeasible
    tight = gf.ForceProblem(grasp, jacobian=J, torque_lower=[-1, -1], torque_upper=[0.01, 1])
    assert gf.solve(tight, [0, 0, -W, 0, 0, 0]).status == "infeasible"


def test_min_normal_and_friction_safety():
    W, mu = 0.981, 0.6
    p = gf.ForceProblem(antipodal(mu=mu), min_normal=1.0)
    sol = gf.solve(p, [0, 0, -W, 0, 0, 0])
    assert np.allclose(sol.normal_forces, 1.0, rtol=1e-7)
    p = gf.ForceProblem(antipodal(mu=mu), friction_safety=1.5)
    sol = gf.solve(p, [0, 0, -W, 0, 0, 0])
    assert np.allclose(sol.normal_forces, 1.5 * W / (2 * mu), rtol=1e-7)


def test_from_matrices_matches_grasp():
    grasp = antipodal("soft")
    p1 = gf.ForceProblem(grasp)
    p2 = gf.ForceProblem.from_matrices(grasp.grasp_matrix(), "soft", 0.6, torsion=0.005)
    g = [0.1, 0.2, -0.981, 0.001, 0.002, 0.0005]
    s1, s2 = gf.solve(p1, g), gf.solve(p2, g)
    assert np.allclose(s1.lam, s2.lam, atol=1e-9)
    assert np.allclose(s1.object_forces, s2.object_forces, atol=1e-9)


def test_repeated_solves_independent_of_history():
    p = gf.ForceProblem(antipodal("soft"))
    g1 = [0.1, 0.2, -0.981, 0.001, 0.002, 0.0005]
    first = gf.solve(p, g1).lam
    gf.solve(p, [3, -2, 1, 0.01, 0, 0])
    again = gf.solve(p, g1).lam
    assert np.array_equal(first, again)
    assert gf.get_solver(p, "socp") is not gf.get_solver(p, "socp")  # a new solver per call


def random_grasp(rng, nc, model):
    contacts = []
    for _ in range(nc):
        d = rng.normal(size=3)
        d /= np.linalg.norm(d)
        contacts.append(
            gf.Contact(
                0.03 * d,
                -d + 0.3 * rng.normal(size=3),
                rng.uniform(0.5, 1.5),
                model=model,
                torsion=0.005,
            )
        )
    return gf.Grasp(contacts)


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 10_000), st.sampled_from([3, 5, 15]), st.sampled_from(["hard", "soft"]))
def test_solution_satisfies_constraints(seed, nc, model):
    rng = np.random.default_rng(seed)
    grasp = random_grasp(rng, nc, model)
    g = np.concatenate([rng.normal(size=3) * 5, rng.normal(size=3) * 0.05])
    sol = gf.solve(grasp, g)
    if sol.found:
        r = sol.residuals()
        scale = max(1.0, np.abs(sol.lam).max())
        assert r["equilibrium_relative"] <= 1e-8
        assert r["cone_margin"] >= -1e-7 * scale
    else:
        assert sol.status == "infeasible"
        assert np.all(np.isnan(sol.lam))


@pytest.mark.parametrize("method", ["socp", "socp_sum"])
def test_a_load_clarabel_cannot_finish_is_decided_by_the_feasibility_problem(method):
    """Paper tripod SF sweep row 177: Clarabel stops at NumericalError on the method's own
    program; the conic form's feasibility problem proves the load infeasible (a Farkas ray
    checked from scratch here), so the answer is "infeasible" with that ray, not an error."""
    sc = gf.scenarios.paper_grasp("tripod", "soft")
    g = gf.scenarios.loads("tripod")[177]
    sol = gf.solve(sc.problem, g, method=method)
    assert sol.status == "infeasible"
    cert = sol.certificate
    assert cert is not None and cert.holds
    y, up, lo = (
        cert.infeasibility_ray,
        cert.torque_upper_multipliers,
        cert.torque_lower_multipliers,
    )
    p = sc.problem
    assert np.all(up >= 0) and np.all(lo >= 0) and not np.any(p.min_normal > 0)
    z = p.G.T @ y + p.jacobian @ (up - lo)
    fu, fl = np.isfinite(p.torque_upper), np.isfinite(p.torque_lower)
    b = y @ g - up[fu] @ p.torque_upper[fu] + lo[fl] @ p.torque_lower[fl]
    assert b > 0  # every feasible lambda would give 0 <= z^T lambda <= -b < 0
    for zi, di in zip(p.split(z), p.split(p.cone_scaling)):
        s = zi / di  # z_i in the dual cone of {x: D_i x in SOC} iff D_i^-1 z_i in SOC
        assert s[0] >= np.linalg.norm(s[1:]) - 1e-9 * np.linalg.norm(z)

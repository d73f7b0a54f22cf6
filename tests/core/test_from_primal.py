"""Certificate.from_primal: multipliers recovered from a primal answer alone.

The answers certified here come from ``socp`` (Clarabel, accurate to its 1e-10 gap, so up to
~1e-5 s along the active faces) and ``nonlinear`` (polished); the multipliers are checked
against cvxpy's duals (tests/_cvxpy_duals.py) on soft contacts with small torsional friction
mu_t and binding torque limits, where the previous recovery reached a dual residual of
1e-6 .. 1e-4 and ``holds`` failed on 30-80 % of the answers (its last figures are in
benchmarks/certificate.py's docstring).
"""

from __future__ import annotations

import numpy as np
import pytest

import graspforce as gf
from _cvxpy_duals import cvxpy_duals
from _random_grasps import random_grasp

Certificate = gf.Certificate


def _close(a, b, scale, rtol):
    assert np.abs(np.asarray(a) - np.asarray(b)).max(initial=0.0) <= rtol * scale


def _assert_matches(cert, d):
    big = max(np.abs(d.y).max(), np.abs(d.nu_upper).max(), np.abs(d.nu_lower).max())
    _close(cert.equilibrium_multipliers, d.y, big, 1e-4)
    _close(cert.torque_upper_multipliers, d.nu_upper, big, 1e-4)
    _close(cert.torque_lower_multipliers, d.nu_lower, big, 1e-4)


@pytest.mark.cvxpy
@pytest.mark.parametrize("mu_t", [0.001, 0.003, 0.01])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_soft_small_torsion_matches_cvxpy(seed, mu_t):
    rg = random_grasp(seed, 8, "soft", binding=True, torsion=mu_t)
    p = rg.problem
    d = cvxpy_duals(p, rg.wrench)
    assert d.status == "optimal"
    for k in (0.7, 1.0, 1.3):  # the limits bind harder or less
        g = k * rg.wrench
        sol = gf.solve(p, g)
        assert sol.found
        cert = Certificate.from_primal(p, g, sol.lam)
        assert cert.holds, cert
        assert cert.dual_residual <= 1e-7 and cert.duality_gap <= 1e-7
        if k == 1.0:
            assert cert.binding_torques.size > 0
            _assert_matches(cert, d)


@pytest.mark.usefixtures("compiled_nonlinear")
@pytest.mark.cvxpy
@pytest.mark.parametrize("mu_t", [0.001, 0.01])
def test_nonlinear_answer_certified_exactly(mu_t):
    rg = random_grasp(3, 6, "soft", binding=True, torsion=mu_t)
    sol = gf.solve(rg.problem, rg.wrench, method="nonlinear")
    assert sol.found
    cert = sol.certificate
    assert cert.holds and cert.dual_residual <= 1e-10, cert
    _assert_matches(cert, cvxpy_duals(rg.problem, rg.wrench))


@pytest.mark.cvxpy
def test_min_normal_multiplier_soft():
    rg = random_grasp(5, 6, "soft", torsion=0.002)
    free = gf.solve(rg.problem, rg.wrench)
    fmin = np.zeros(rg.problem.n_contacts)
    low = int(np.argmin(free.normal_forces))
    fmin[low] = 1.5 * free.normal_forces[low]
    p = rg.problem.with_options(min_normal=fmin)
    sol = gf.solve(p, rg.wrench)
    cert = Certificate.from_primal(p, rg.wrench, sol.lam)
    d = cvxpy_duals(p, rg.wrench)
    assert cert.holds and low in cert.released and cert.normal_lower_multipliers[low] > 0
    _close(cert.normal_lower_multipliers, d.nu_min, np.abs(d.nu_min).max(), 1e-4)
    _close(cert.equilibrium_multipliers, d.y, np.abs(d.y).max(), 1e-4)


def test_max_normal_multiplier_matches_socp():
    rg = random_grasp(4, 6, "soft", torsion=0.003)
    free = gf.solve(rg.problem, rg.wrench)
    top = int(np.argmax(free.normal_forces))
    fmax = np.full(rg.problem.n_contacts, np.inf)
    fmax[top] = 0.8 * free.normal_forces[top]
    p = rg.problem.with_options(max_normal=fmax)
    sol = gf.solve(p, rg.wrench)
    assert sol.found
    ref = sol.certificate  # Clarabel's duals
    cert = Certificate.from_primal(p, rg.wrench, sol.lam)
    assert cert.holds and cert.normal_upper_multipliers[top] > 0
    big = np.abs(ref.equilibrium_multipliers).max()
    _close(cert.normal_upper_multipliers, ref.normal_upper_multipliers, big, 1e-4)
    _close(cert.equilibrium_multipliers, ref.equilibrium_multipliers, big, 1e-4)


def test_dependent_binding_joints():
    """A third binding joint whose column is a signed combination c_a - 10 c_b of two binding
    ones: the multipliers are not unique and the minimum-norm ones give the new joint a
    negative multiplier; the recovery finds nonnegative ones (bounded least squares) and the
    certificate holds."""
    rg = random_grasp(1, 6, "hard", binding=True)
    p, g = rg.problem, rg.wrench
    ref = gf.solve(p, g).certificate
    nu = ref.torque_upper_multipliers + ref.torque_lower_multipliers
    on = [j for j in ref.binding_torques if nu[j] > 1e-3 * nu.max()]
    assert len(on) >= 2
    a, b = on[:2]
    sign = np.where(np.isfinite(p.torque_upper), 1.0, -1.0)
    bound = np.where(sign > 0, p.torque_upper, p.torque_lower)
    col = sign[a] * p.jacobian[:, a] - 10.0 * sign[b] * p.jacobian[:, b]
    q = p.with_options(
        jacobian=np.column_stack([p.jacobian, col]),
        torque_lower=np.append(p.torque_lower, -np.inf),
        torque_upper=np.append(p.torque_upper, sign[a] * bound[a] - 10.0 * sign[b] * bound[b]),
    )
    sol = gf.solve(q, g)
    cert = Certificate.from_primal(q, g, sol.lam)
    assert q.n_joints - 1 in cert.binding_torques
    assert cert.holds, cert
    assert np.all(cert.torque_upper_multipliers >= 0) and np.all(cert.torque_lower_multipliers >= 0)


@pytest.mark.usefixtures("compiled_nonlinear")
@pytest.mark.parametrize("model", ["hard", "soft"])
def test_two_contacts_rank_five(model):
    """Two antipodal contacts placed by angle (cos 90 deg = 6e-17): G's row for the moment
    about their line is rounding noise, not zero.  That noise must not become a multiplier
    (it did: y = 3e17, gap 0.1, the study's nonlinear tip HF answers rejected)."""
    kw = {"model": model, "torsion": 0.005 if model == "soft" else None}
    contacts = []
    for th in (np.pi / 2, 3 * np.pi / 2):
        u = np.array([np.cos(th), np.sin(th), 0.0])
        contacts.append(gf.Contact(0.02 * u, -u, 0.6, **kw))
    p = gf.ForceProblem(gf.Grasp(contacts))
    for g in ([0.0, 0.0, -0.981, 0.0, 0.0, 0.0], [0.5, 0.0, -0.981, 0.0, 0.0, 0.002]):
        g = np.array(g)
        sol = gf.solve(p, g)
        cert = Certificate.from_primal(p, g, sol.lam)
        assert cert.holds, cert
        assert np.abs(cert.equilibrium_multipliers).max() < 1e3
        assert gf.solve(p, g, method="nonlinear").found


@pytest.mark.parametrize("eps", [1e-2, 1e-4])
@pytest.mark.parametrize("mu_t", [0.001, 0.01])
def test_non_optimal_primal_rejected(eps, mu_t):
    """(1 - eps) lambda* + eps lambda_0 is feasible (a convex combination of feasible points
    for the same load) and eps (lambda_0 - lambda*) off the optimum: no multipliers exist."""
    rg = random_grasp(2, 8, "soft", binding=True, torsion=mu_t)
    p = rg.problem
    opt = gf.solve(p, rg.wrench)
    lam = (1 - eps) * opt.lam + eps * rg.inside
    assert p.cone_margins(lam).min() >= 0
    tau = p.jacobian.T @ lam
    assert np.all(tau <= p.torque_upper + 1e-12) and np.all(tau >= p.torque_lower - 1e-12)
    assert Certificate.from_primal(p, rg.wrench, opt.lam).holds
    cert = Certificate.from_primal(p, rg.wrench, lam)
    assert not cert.holds
    assert max(cert.dual_residual / 1e-6, cert.duality_gap / 1e-6) > 10

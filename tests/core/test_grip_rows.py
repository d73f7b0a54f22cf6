"""The grip criterion's rows come from conic_form; checked against cvxpy with binding torque
limits on perturbed Jacobians, and its bad input."""

from __future__ import annotations

import numpy as np
import pytest

import graspforce as gf
from _extras import optional
from graspforce.errors import DimensionError, InputError
from graspforce.robustness import GraspModel, GripCriterion, Perturbation
from graspforce.robustness.estimators import batch_rng

cp = optional("cvxpy")  # or a stand-in that fails on use (tests/_extras.py)


def _limited_cylinder(factor: float = 0.1):
    sc = gf.scenarios.paper_grasp("cylinder", model="hard")
    p = sc.problem
    q = p.with_options(torque_lower=p.torque_lower * factor, torque_upper=p.torque_upper * factor)
    return q, sc.weight


def _cvxpy_grip(crit: GripCriterion, p, G, J, mu, g, limits: bool) -> float:
    """min s: G lambda = -g, exact cones at mu, l_n,i <= s c_i, tau_L <= J^T lambda <= tau_U
    (written here from the criterion's definition; the left-out contacts push nothing)."""
    lam, s = cp.Variable(p.n_vars), cp.Variable()
    cons = [G @ lam == -g]
    for i in range(p.n_contacts):
        o = p.offsets[i]
        li = lam[o : o + 3]
        if i in crit.active:
            cons += [cp.norm(li[1:]) <= mu[i] * li[0], li[0] <= s * crit.caps[i]]
        else:
            cons.append(li == 0)
    if limits:
        lo, up = np.isfinite(p.torque_lower), np.isfinite(p.torque_upper)
        tau = J.T @ lam
        cons += [tau[up] <= p.torque_upper[up], tau[lo] >= p.torque_lower[lo]]
    pr = cp.Problem(cp.Minimize(s), cons)
    pr.solve(solver="CLARABEL")
    return float(pr.value)


@pytest.mark.cvxpy
def test_grip_factor_with_binding_torque_limits_matches_cvxpy():
    q, w = _limited_cylinder()
    model = GraspModel.from_problem(q, w)
    plan = gf.solve(q, w)
    assert plan.found and plan.certificate.binding_torques.size > 0
    crit = GripCriterion(model, plan.normal_forces)
    pert = Perturbation(sigma=0.002)
    smp = pert.apply(model, pert.draw(q.n_contacts, batch_rng(2, 0, 0), 3))
    binding = 0
    for k in range(3):
        G, J, mu = smp.G[k], smp.J[k], smp.mu[k]
        S, status = crit.factor(G, J, mu, smp.torsion[k], w)
        assert status == "Solved"
        ref = _cvxpy_grip(crit, q, G, J, mu, w, limits=True)
        assert S == pytest.approx(ref, rel=1e-6)
        free = _cvxpy_grip(crit, q, G, J, mu, w, limits=False)
        binding += ref > free * (1 + 1e-4)  # the torque rows matter in this sample
    assert binding > 0


@pytest.mark.parametrize(
    ("normals", "exc"),
    [
        (lambda n: "abc", InputError),
        (lambda n: [1.0, 2.0], DimensionError),
        (lambda n: np.full(n, np.nan), InputError),
        (lambda n: -np.ones(n), InputError),  # no contact pushes: nothing to grip
    ],
)
def test_bad_planned_normals(normals, exc):
    q, w = _limited_cylinder()
    model = GraspModel.from_problem(q, w)
    with pytest.raises(exc):
        GripCriterion(model, normals(q.n_contacts))


@pytest.mark.parametrize("floor", ["x", -1.0, np.inf, None])
def test_bad_floor(floor):
    q, w = _limited_cylinder()
    model = GraspModel.from_problem(q, w)
    with pytest.raises(InputError, match="floor"):
        GripCriterion(model, gf.solve(q, w).normal_forces, floor=floor)


@pytest.mark.parametrize(
    ("arg", "value", "exc"),
    [
        (0, np.zeros((5, 45)), DimensionError),
        (0, "G", InputError),
        (1, np.zeros((45, 3)), DimensionError),
        (2, np.ones(3), DimensionError),
        (4, [0, 0, -1.0], DimensionError),
        (4, [0, 0, np.nan, 0, 0, 0], InputError),
    ],
)
def test_bad_sample_arrays(arg, value, exc):
    q, w = _limited_cylinder()
    model = GraspModel.from_problem(q, w)
    crit = GripCriterion(model, gf.solve(q, w).normal_forces)
    args = [q.G, q.jacobian, q.mu, np.full(q.n_contacts, np.nan), w]
    args[arg] = value
    with pytest.raises(exc):
        crit.factor(*args)

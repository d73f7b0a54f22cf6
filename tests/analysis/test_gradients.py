"""Implicit-differentiation gradients of the optimal forces against finite differences."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import graspforce as gf
from _random_grasps import random_grasp
from graspforce.analysis.gradients import _frame_rotation_axes, gradients
from graspforce.errors import InputError

STEP = {"wrench": 1e-4, "positions": 1e-4, "normals": 1e-3, "mu": 5e-4}


def _rebuild(prob, i, kind, k, h):
    """The problem with contact i's position / frame tilt / mu moved by h."""
    cs = list(prob.grasp.contacts)
    c = cs[i]
    pos, R, mu = c.position.copy(), c.frame.copy(), c.mu
    if kind == "positions":
        pos[k] += h
    elif kind == "normals":
        R = Rotation.from_rotvec(h * _frame_rotation_axes(R)[k]).as_matrix() @ R
    else:
        mu += h
    cs[i] = gf.Contact(pos, R[:, 0], mu, model=c.model, torsion=c.torsion, tangent=R[:, 1])
    return gf.ForceProblem(
        gf.Grasp(cs, prob.grasp.center),
        jacobian=prob.jacobian,
        torque_lower=prob.torque_lower,
        torque_upper=prob.torque_upper,
        min_normal=prob.min_normal,
        friction_safety=prob.friction_safety,
    )


def _fd(prob, g, kind):
    h = STEP[kind]
    if kind == "wrench":
        cols = [
            (gf.solve(prob, g + h * e).lam - gf.solve(prob, g - h * e).lam) / (2 * h)
            for e in np.eye(6)
        ]
        return np.stack(cols, axis=1)
    per = {"positions": 3, "normals": 2, "mu": 1}[kind]
    cols = []
    for i in range(prob.n_contacts):
        for k in range(per):
            a = gf.solve(_rebuild(prob, i, kind, k, h), g).lam
            b = gf.solve(_rebuild(prob, i, kind, k, -h), g).lam
            cols.append((a - b) / (2 * h))
    return np.stack(cols, axis=1)


@pytest.mark.parametrize("seed,model", [(0, "hard"), (1, "soft"), (2, "hard"), (5, "soft")])
def test_against_central_differences(seed, model):
    rg = random_grasp(seed, 4, model, binding=True)
    p, g = rg.problem, rg.wrench
    res = gradients(p, g)
    assert res.differentiable
    assert res.active["linear"], "the torque limits bind (the helper makes them)"
    m = p.n_vars
    for kind in ("wrench", "positions", "normals", "mu"):
        D = res[kind].reshape(m, -1)
        fd = _fd(p, g, kind)
        assert np.abs(D - fd).max() <= 2e-3 * np.abs(fd).max(), kind
        # the objective's derivative is 2 lambda^T d lambda (W = 1)
        assert np.allclose(res.objective[kind].reshape(-1), 2 * res.solution.lam @ D)
    assert res["positions"].shape == (m, 4, 3) and res["normals"].shape == (m, 4, 2)
    assert res["mu"].shape == (m, 4) and res["wrench"].shape == (m, 6)


def test_not_differentiable_at_an_active_set_change():
    """A torque limit set exactly at the unlimited optimum's torque: zero slack and zero
    multiplier.  The two one-sided derivatives differ and match one-sided differences."""
    rg = random_grasp(3, 4, "hard")
    p0, g = rg.problem, rg.wrench
    rng = np.random.default_rng(3)
    J = rng.normal(scale=0.03, size=(p0.n_vars, 3))
    tau = J.T @ gf.solve(gf.ForceProblem(p0.grasp, jacobian=J), g).lam
    upper = np.array([tau[0], np.inf, np.inf])
    p = gf.ForceProblem(p0.grasp, jacobian=J, torque_upper=upper)
    res = gradients(p, g, wrt=("wrench",))
    assert not res.differentiable and res.degenerate == ["torque_upper 0"]
    right, left = res.one_sided["wrench"]
    assert not np.allclose(right, left)
    # one-sided differences: steps large against the interior-point answer's accuracy at a
    # weakly active constraint (~1e-6 N), small against the next active-set change
    lam0 = gf.solve(p, g).lam
    for k in range(6):
        h = 1e-2 if k < 3 else 3e-4  # [N] / [N m]: lever arms of 3 cm
        e = np.eye(6)[k]
        fr = (gf.solve(p, g + h * e).lam - lam0) / h
        fl = (lam0 - gf.solve(p, g - h * e).lam) / h
        tol = 1e-2 * max(np.abs(fr).max(), np.abs(fl).max())
        assert np.abs(right[:, k] - fr).max() <= tol and np.abs(left[:, k] - fl).max() <= tol
        if np.isnan(res["wrench"][:, k]).any():
            assert not np.allclose(right[:, k], left[:, k])


def test_bad_input():
    rg = random_grasp(0, 3, "hard")
    with pytest.raises(InputError):
        gradients(rg.problem, rg.wrench, wrt=("pressure",))
    with pytest.raises(InputError):
        gradients(rg.problem, [0, 0, 1e6, 0, 0, 0])  # 3 contacts, huge load: still solvable?
    with pytest.raises(InputError):
        gradients(rg.problem, [1, 2, 3])

"""method="barrier" with internal_basis=E: the controllable internal forces (SynGrasp's E)."""

from __future__ import annotations

import numpy as np
import pytest

import graspforce as gf
from graspforce.analysis import controllable_internal_forces
from graspforce.errors import InputError
from graspforce.solvers import get_solver

R, MU = 0.03, 0.8
LOAD = np.array([1.0, 0.5, -3.0, 0.01, -0.02, 0.005])  # [N, N m], no symmetry


def _three_fingers(J: np.ndarray) -> gf.ForceProblem:
    """Equilateral planar grasp: contacts at 0, 120, 240 deg on a circle of radius R, normals
    inward; null(G) is 3-dimensional (9 force components, G of rank 6)."""
    cs = []
    for a in np.radians([0.0, 120.0, 240.0]):
        u = np.array([np.cos(a), np.sin(a), 0.0])
        cs.append(gf.Contact(R * u, -u, MU))
    return gf.ForceProblem(gf.Grasp(cs), jacobian=J)


def _stationarity(solver, lam, basis):
    """||B^T dV/dlambda||_inf relative to the terms' own gradients (the solver's criterion)."""
    _, grad, _ = solver.cost(lam, solver._f_max_used, solver._k_used)
    return np.abs(basis.T @ grad).max() / solver._gscale


def _solve(problem, g, **options):
    solver = get_solver(problem, "barrier", **options)
    sol = solver.solve(g)
    solver._f_max_used, solver._k_used = sol.info["f_max"], sol.info["k"]
    return solver, sol


def test_one_synergy_controls_the_symmetric_squeeze():
    """One actuator pushes all three fingers along their normals equally (J = e_n1 + e_n2 +
    e_n3): by the grasp's 3-fold symmetry the only internal force it controls is the symmetric
    squeeze s (equal normals, no tangential part), so E = s / sqrt(3), r = 1 < 3."""
    J = np.zeros((9, 1))
    J[[0, 3, 6], 0] = 1.0
    p = _three_fingers(J)
    E = controllable_internal_forces(p, contact=2000.0, joint=50.0)
    s = np.zeros(9)
    s[[0, 3, 6]] = 1.0 / np.sqrt(3)
    assert p.null_space.shape[1] == 3 and E.shape == (9, 1)
    assert abs(E[:, 0] @ s) == pytest.approx(1.0, abs=1e-9)
    solver, sol = _solve(p, LOAD, internal_basis=E)
    assert sol.found, sol.info
    # lambda = -G^+ g + y s exactly: the internal part lies in span(E)
    internal = sol.lam + p.pinv @ LOAD
    assert np.linalg.norm(internal - s * (s @ internal)) <= 1e-10 * np.linalg.norm(internal)
    assert _stationarity(solver, sol.lam, E) <= 1e-7
    # hand check of stationarity: V(lambda + h s) is smallest at h = 0
    f_max, k = sol.info["f_max"], sol.info["k"]
    h = 1e-4 * np.abs(sol.lam).max()
    v0 = solver.cost(sol.lam, f_max, k)[0]
    assert v0 <= solver.cost(sol.lam + h * s, f_max, k)[0]
    assert v0 <= solver.cost(sol.lam - h * s, f_max, k)[0]
    # the full null space reaches a lower cost at another point, not stationary in it here
    full = gf.solve(p, LOAD, method="barrier")
    assert full.found and full.objective < sol.objective
    assert np.abs(full.lam - sol.lam).max() > 1e-3 * np.abs(sol.lam).max()
    assert _stationarity(solver, sol.lam, p.null_space) > 1e-3


def test_finger_with_too_few_joints():
    """Fingers 2 and 3 push along their normals (one prismatic joint each), finger 1 has no
    joint (a rigid post): rank P <= k = 2 joints < 3 = dim null(G).  (One joint per finger on
    all three would control all of null(G): the object's motion supplies the tangential
    parts.)"""
    J = np.zeros((9, 2))
    J[3, 0] = J[6, 1] = 1.0
    p = _three_fingers(J)
    E = controllable_internal_forces(p, contact=2000.0, joint=np.full(2, 5.0))
    assert E.shape == (9, 2) and p.null_space.shape[1] == 3
    assert np.allclose(p.G @ E, 0.0, atol=1e-9)
    solver, sol = _solve(p, LOAD, internal_basis=E)
    assert sol.found, sol.info
    internal = sol.lam + p.pinv @ LOAD
    assert np.linalg.norm(internal - E @ (E.T @ internal)) <= 1e-10 * np.linalg.norm(internal)
    assert _stationarity(solver, sol.lam, E) <= 1e-7
    full = gf.solve(p, LOAD, method="barrier")
    assert full.found and full.objective < sol.objective
    outside = full.lam + p.pinv @ LOAD
    outside -= E @ (E.T @ outside)  # the full answer uses the uncontrollable direction too
    assert np.linalg.norm(outside) > 1e-3 * np.linalg.norm(full.lam)
    # with the whole null space as E the answer is the default one
    same = gf.solve(p, LOAD, method="barrier", internal_basis=p.null_space)
    assert np.allclose(same.lam, full.lam, rtol=1e-7, atol=1e-9 * np.abs(full.lam).max())


def test_internal_basis_bad_input():
    J = np.zeros((9, 1))
    J[[0, 3, 6], 0] = 1.0
    p = _three_fingers(J)
    with pytest.raises(InputError, match="null space of G"):
        get_solver(p, "barrier", internal_basis=np.eye(9)[:, :2])
    with pytest.raises(InputError, match=r"\(9, r\)"):
        get_solver(p, "barrier", internal_basis=np.ones((8, 2)))
    with pytest.raises(InputError, match="finite"):
        get_solver(p, "barrier", internal_basis=np.full((9, 1), np.nan))
    with pytest.raises(InputError, match="numeric"):
        get_solver(p, "barrier", internal_basis=[["a"] * 9])

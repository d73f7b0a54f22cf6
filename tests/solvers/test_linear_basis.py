"""method="linear" starts every HiGHS run from one fixed reference basis (solvers/linear.py).

The warm start must never change an answer's status or objective against a cold start, and
the answer for a load must not depend on the loads solved before (the paper's cylinder with
soft contacts and 4 segments has degenerate LP optima: the case where a history-dependent
warm start would show).
"""

from __future__ import annotations

import numpy as np

import graspforce as gf
import graspforce.scenarios as sc


def _cold(problem, segments):
    s = gf.get_solver(problem, "linear", segments=segments)
    s._basis = None  # every run a cold start, as before the reference basis
    return s


def test_reference_basis_keeps_status_and_objective_and_ignores_history():
    problem = sc.paper_grasp("cylinder", "soft").problem
    loads = sc.loads("cylinder", n=10)[::3]
    warm, cold = gf.get_solver(problem, "linear", segments=4), _cold(problem, 4)
    assert warm._basis is not None
    forward = [warm.solve(g) for g in loads]
    backward = [warm.solve(g) for g in loads[::-1]][::-1]
    n_optimal = 0
    for a, b, g in zip(forward, backward, loads):
        np.testing.assert_array_equal(a.lam, b.lam)  # same vertex whatever came before
        c = cold.solve(g)
        assert a.status == c.status
        if c.status == "optimal":
            n_optimal += 1
            assert abs(a.objective - c.objective) <= 1e-9 * c.objective
            assert a.check() and a.certificate is not None and a.certificate.holds
    assert n_optimal >= 30


def test_no_reference_when_the_limits_exclude_it():
    """f_min above every unit normal force and torque limits too tight: a cold start."""
    problem = sc.paper_grasp("tip", "hard").problem
    n_joints = problem.jacobian.shape[1]
    tight = problem.with_options(min_normal=5.0, torque_upper=np.full(n_joints, 1e-3))
    s = gf.get_solver(tight, "linear", segments=4)
    assert s._basis is None
    ref = _cold(tight, 4)
    for g in sc.loads("tip", n=5)[::9]:
        assert s.solve(g).status == ref.solve(g).status

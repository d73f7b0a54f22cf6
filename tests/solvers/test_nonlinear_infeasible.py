"""``nonlinear``'s infeasible answers carry a Farkas ray, checked here from scratch.

A ray (y, nu_U, nu_L, nu_f, nu_x >= 0) proves a load g infeasible when
z = G^T y + J (nu_U - nu_L) - E^T nu_f + E^T nu_x lies in every contact's dual cone
(HF: z_n >= mu ||(z_t, z_o)||; SF: z_n >= ||(mu z_t, mu z_o, mu_t z_m)||) and
b = y^T g - nu_U^T tau_U + nu_L^T tau_L + nu_f^T f_min - nu_x^T f_max > 0: for a feasible
lambda, 0 <= z^T lambda <= -b.  The test writes those conditions out itself (not through
Certificate.from_ray) and asks cvxpy whether the load is infeasible.
"""

from __future__ import annotations

import numpy as np
import pytest

import graspforce as gf
from _cvxpy_duals import cone_constraints, torque_constraints
from _extras import optional
from _farkas_check import assert_ray
from _random_grasps import random_grasp

cp = optional("cvxpy")  # or a stand-in that fails on use (tests/_extras.py)

# nonlinear's loop compiles once per session, before these tests (tests/conftest.py)
pytestmark = pytest.mark.usefixtures("compiled_nonlinear")


def cvxpy_infeasible(p: gf.ForceProblem, g: np.ndarray) -> bool:
    lam = cp.Variable(p.n_vars)
    cons = [p.G @ lam + g == 0, *cone_constraints(p, lam), *torque_constraints(p, lam)]
    ln = lam[p.normal_index]
    if np.any(p.min_normal > 0):
        cons.append(ln >= p.min_normal)
    if p.max_normal is not None:
        fin = np.flatnonzero(np.isfinite(p.max_normal))
        cons.append(ln[fin] <= p.max_normal[fin])
    prob = cp.Problem(cp.Minimize(0), cons)
    prob.solve(solver=cp.CLARABEL)
    return prob.status == cp.INFEASIBLE


def _tight_torques(seed: int, model: str):
    rg = random_grasp(seed, 4, model, binding=True)
    k = rg.problem.n_joints
    lim = 0.02 * np.ones(k)
    return rg.problem.with_options(torque_lower=-lim, torque_upper=lim), rg.wrench


def _weak_pinch(model: str):
    """Two antipodal contacts, mu = 0.5, holding 1 N with f_max = 0.8 N each (1 N needs 1 N)."""
    kw = {"model": model, "torsion": 0.002 if model == "soft" else None}
    c1 = gf.Contact([0, -0.02, 0], [0, 1, 0], 0.5, **kw)
    c2 = gf.Contact([0, 0.02, 0], [0, -1, 0], 0.5, **kw)
    return gf.ForceProblem(gf.Grasp([c1, c2]), max_normal=0.8), np.array([0, 0, -1.0, 0, 0, 0])


def _cylinder_sweep(model: str):
    p = gf.scenarios.paper_grasp("cylinder", model=model).problem
    socp = gf.get_solver(p, "socp")
    loads = gf.scenarios.loads("cylinder")[::37]
    g = next(g for g in loads if socp.solve(g).status == "infeasible")
    return p, g


def _tripod_row(row: int):
    """The paper's tripod SF sweep: row 177, where Clarabel stops at NumericalError on the
    socp program, and row 1279, where it cannot decide the zero-objective one."""
    p = gf.scenarios.paper_grasp("tripod", model="soft").problem
    return p, gf.scenarios.loads("tripod")[row]


CASES = {
    "torque limits, seed 0, hard": lambda: _tight_torques(0, "hard"),
    "torque limits, seed 1, soft": lambda: _tight_torques(1, "soft"),
    "torque limits, seed 2, soft": lambda: _tight_torques(2, "soft"),
    "max normal, hard": lambda: _weak_pinch("hard"),
    "max normal, soft": lambda: _weak_pinch("soft"),
    "cylinder sweep, hard": lambda: _cylinder_sweep("hard"),
    "tripod soft row 177": lambda: _tripod_row(177),
    "tripod soft row 1279": lambda: _tripod_row(1279),
}


@pytest.mark.cvxpy
@pytest.mark.parametrize("algorithm", ["interior-point", "slsqp"])
@pytest.mark.parametrize("case", list(CASES))
def test_infeasible_answer_carries_a_farkas_ray(case, algorithm):
    p, g = CASES[case]()
    assert cvxpy_infeasible(p, g)
    sol = gf.solve(p, g, method="nonlinear", algorithm=algorithm)
    assert sol.status == "infeasible", sol.info
    assert sol.certificate is not None and sol.certificate.holds
    assert_ray(p, g, sol.certificate)


def test_feasible_load_of_the_same_grasp_is_not_infeasible():
    """The ray is asked for only on the infeasible path: the same problem with a load it can
    hold is solved (so the check above is not a constant)."""
    p, g = _weak_pinch("hard")
    sol = gf.solve(p, 0.5 * g, method="nonlinear")
    assert sol.found and sol.certificate.infeasibility_ray is None


def test_phase_1_not_confirmed_is_not_called_infeasible(monkeypatch):
    """When the conic form finds the load feasible after all, nonlinear does not say
    "infeasible" (no certificate, no claim)."""
    from graspforce.solvers import nonlinear

    p, g = _weak_pinch("hard")
    solver = nonlinear.NonlinearSolver(p)
    monkeypatch.setattr(solver, "_farkas", lambda g: ("feasible", None))
    sol = solver.solve(g)
    assert sol.status == "numerical_error" and "no infeasibility certificate" in sol.info["reason"]

"""method="rnn": the dual projection network reaches the socp optimum, or says it did not."""

from __future__ import annotations

import numpy as np
import pytest

import graspforce as gf
from _random_grasps import random_grasp
from graspforce.errors import InputError
from graspforce.solvers import get_solver

# the output layer compiles (numba) once per session, before these tests (tests/conftest.py)
pytestmark = pytest.mark.usefixtures("compiled_rnn")

CASES = [(n, model, seed) for n in (2, 3, 6) for model in ("hard", "soft") for seed in range(2)]


@pytest.mark.parametrize(("n", "model", "seed"), CASES)
def test_rnn_reaches_socp(n, model, seed):
    """Seeded random grasps with binding torque limits: the network's forces are the exact
    optimum's to 1e-6 and its objective socp's to 1e-6; socp's forces agree within the bound
    socp's own stopping rule gives.

    The forces' reference is the real-time kernel's active-set optimum (duality gap ~1e-16),
    not socp's: Clarabel stops at a relative duality gap delta ~1e-11 (of max(f, s^2)), and for
    f = ||W lambda||^2 a feasible lambda has f(lambda) - f* >= ||W (lambda - lambda*)||^2, so
    socp's forces are held only to sqrt(delta max(f, s^2)) ~ 1e-5 s. Measured: socp is up to
    1.7e-6 s from the exact optimum (6-soft-1, failing a 1e-6 s comparison), the network
    within 4.2e-10 s of it in all twelve cases (its residual stops at tol = 1e-11).
    """
    rg = random_grasp(seed, n, model, binding=True)
    ref = gf.solve(rg.problem, rg.wrench)  # Clarabel: shares no code with the network
    exact = gf.RealtimeSolver(rg.problem).solve(rg.wrench)
    sol = gf.solve(rg.problem, rg.wrench, method="rnn")
    assert ref.found and exact.found and sol.found, sol.info
    assert abs(sol.objective - ref.objective) <= 1e-6 * ref.objective
    s = np.abs(exact.lam).max()
    assert np.abs(sol.lam - exact.lam).max() <= 1e-6 * s
    cert = ref.certificate
    socp_bound = np.sqrt(cert.duality_gap * max(ref.objective, cert.scale**2))
    assert np.linalg.norm(rg.problem.weights * (sol.lam - ref.lam)) <= socp_bound + 1e-6 * s
    assert sol.info["residual"] <= 1.01e-11  # the event stops at the crossing
    # the torque neurons are >= 0 (projection onto the orthant) and some are active
    w = sol.info["multipliers"]
    r = get_solver(rg.problem, "rnn").r
    assert np.all(w[r:] >= 0.0) and np.any(w[r:] > 0.0)


@pytest.mark.parametrize("model", ["hard", "soft"])
def test_rnn_paper_grasp_matches_realtime(model):
    sc = gf.scenarios.paper_grasp("tripod", model=model)
    ref = gf.RealtimeSolver(sc.problem).solve(sc.weight)
    sol = gf.solve(sc.problem, sc.weight, method="rnn")
    assert sol.found, sol.info
    assert np.abs(sol.lam - ref.lam).max() <= 1e-6 * np.abs(ref.lam).max()


def test_rnn_stopped_early_reports_no_convergence():
    rg = random_grasp(0, 3, "hard", binding=True)
    short = get_solver(rg.problem, "rnn", t_max=2.0).solve(rg.wrench)
    assert short.status == "max_iterations" and not short.found
    assert "not at equilibrium" in short.info["reason"]
    budget = get_solver(rg.problem, "rnn", max_evals=20).solve(rg.wrench)
    assert budget.status == "max_iterations"
    assert "budget" in budget.info["reason"]


def test_rnn_infeasible_load_is_not_optimal():
    """Beyond the torque limits the dual is unbounded: no equilibrium, never 'optimal'."""
    sc = gf.scenarios.paper_grasp("tip", model="hard")
    top = gf.scenarios.loads("tip")[99::100]  # the largest load of each direction
    g = next(w for w in top if gf.solve(sc.problem, w).status == "infeasible")
    sol = gf.solve(sc.problem, g, method="rnn")
    assert sol.status == "max_iterations" and not sol.found


def test_rnn_scale_invariant():
    """Same answer (relative) for a load 1e-4x and 1e4x: tolerances follow the force scale."""
    rg = random_grasp(2, 3, "soft")
    ref = gf.RealtimeSolver(rg.problem).solve(rg.wrench).lam  # the optimum scales with g
    for s in (1e-4, 1e4):
        sol = gf.solve(rg.problem, s * rg.wrench, method="rnn")
        assert sol.found, sol.info
        assert np.abs(sol.lam / s - ref).max() <= 1e-6 * np.abs(ref).max()


@pytest.mark.parametrize(
    "opts", [{"tol": 0}, {"t_max": -1}, {"max_evals": 0}, {"integrator": "euler"}]
)
def test_rnn_bad_options(opts):
    rg = random_grasp(0, 2, "hard")
    with pytest.raises(InputError):
        get_solver(rg.problem, "rnn", **opts)


def test_rnn_in_compare_and_optional_in_study():
    from graspforce.solvers.compare import compare
    from graspforce.study.grid import StudyGrid

    rg = random_grasp(0, 3, "hard")
    table = compare(rg.problem, rg.wrench, methods=["socp", "rnn"], repeat=1)
    rnn = next(r for r in table.rows if r.method == "rnn")
    assert rnn.status == "optimal" and np.abs(rnn.percent_diff).max() < 1e-3
    assert "rnn" not in StudyGrid.build().methods
    assert StudyGrid.build(methods=["socp", "rnn"]).methods == ("socp", "rnn")

"""The real-time kernel's tail measures: the Levenberg-Marquardt retry of the line search, the
speculative certificate gate, and the direction formed again after a failed polish.

None of them may change an answer (the parity tests hold statuses and objectives to socp);
here: each is exercised, costs what it should, and the streams that showed the old behaviour
now fail on it.
"""

from __future__ import annotations

import numpy as np
import pytest
from test_realtime_certificate import assert_certifies

import graspforce as gf
import graspforce.scenarios as scenarios
from _kernel_view import KernelView
from graspforce.realtime import RealtimeSolver
from graspforce.realtime import kernel as K

# the real-time kernels compile once per session, before these tests (tests/conftest.py)
pytestmark = pytest.mark.usefixtures("compiled_realtime")


def _random_stream(name: str, model: str):
    sc = scenarios.paper_grasp(name, model)
    loads = np.random.default_rng(2026).permutation(scenarios.loads(name))
    return sc.problem, np.ascontiguousarray(loads)


def _run(rt: RealtimeSolver, loads: np.ndarray):
    """Kernel codes, iterations and line-search trials of each load, in order."""
    out = np.empty(rt.problem.n_vars)
    codes, its, trials = [], [], []
    for g in loads:
        codes.append(rt.solve_into(g, out))
        its.append(rt.last_stats.iterations)
        trials.append(rt.last_stats.line_search_trials)
    return np.array(codes), np.array(its), np.array(trials)


@pytest.mark.parametrize("model", ["soft", "hard"])
def test_line_searches_stop_crawling(model):
    """Cylinder sweep in random order: the worst load's line-search trials were 80 (SF) and 128
    (HF) with plain halving (steps of 2^-20 along a nearly singular direction); with the
    retry after _FIRST_TRIALS failed trials at 1000x the damping, 22 and 26 (measured when it
    was added).  Bound loosely: the old kernel fails it."""
    problem, loads = _random_stream("cylinder", model)
    rt = RealtimeSolver(problem)
    _, _, trials = _run(rt, loads)
    assert trials.max() <= 45
    assert rt.stats["fallback"] == 0


def test_infeasible_loads_are_certified_in_few_iterations():
    """Tripod SF in random order: every infeasible load's Newton iterations summed were 52 and
    the worst 15 before the speculative gate; 40 and 13 with it (and 185, with a socp fallback,
    while a failed polish still overwrote the Newton direction it was testing)."""
    problem, loads = _random_stream("tripod", "soft")
    rt = RealtimeSolver(problem)
    codes, its, _ = _run(rt, loads)
    infeasible = codes == K.INFEASIBLE
    assert infeasible.sum() > 20
    assert its[infeasible].sum() <= 46
    assert rt.stats["fallback"] == 0


def test_the_gate_follows_the_forces_solved():
    """kmax is the largest |x| / force scale of the optimal loads; a fresh or reset solver has
    none, and then nothing is speculative (the budget of a load stays whole).  White-box: kmax
    is kernel state, read through tests/_kernel_view.py."""
    problem, loads = _random_stream("cylinder", "soft")
    rt = RealtimeSolver(problem)
    kmax = KernelView(rt).wf(K.WF.KMAX)  # a live view of the kernel's buffer
    assert kmax[0] == 0.0
    rt.solve(loads[0])
    assert rt.last_stats.speculative_polishes == 0  # no solved load before it
    sol = rt.solve(loads[1])
    assert sol.found
    scale = max(np.abs(loads[1]).max(), problem.min_normal.max())
    assert kmax[0] >= np.linalg.norm(problem.weights * sol.lam) / scale * (1 - 1e-12)
    rt.reset()
    assert kmax[0] == 0.0


def _pinch(mu: float) -> gf.ForceProblem:
    """Three hard fingers at low friction: loads along a normal need forces of about the load,
    tangential ones about 1/mu times it, so the first loads set a gate the later ones pass."""
    contacts = [
        gf.Contact(np.array([0.03, 0.0, 0.0]), np.array([-1.0, 0.0, 0.0]), mu=mu, model="hard"),
        gf.Contact(np.array([-0.03, 0.0, 0.0]), np.array([1.0, 0.0, 0.0]), mu=mu, model="hard"),
        gf.Contact(np.array([0.0, 0.03, 0.0]), np.array([0.0, -1.0, 0.0]), mu=mu, model="hard"),
    ]
    return gf.ForceProblem(gf.Grasp(contacts))


def test_a_failed_speculation_costs_time_only():
    """Feasible loads whose forces exceed the gate set by earlier ones: the speculative polish
    runs, finds nothing (no certificate exists), and the load is still solved exactly as socp
    solves it, with no fallback."""
    problem = _pinch(0.05)
    rt = RealtimeSolver(problem)
    socp = gf.get_solver(problem, "socp")
    rng = np.random.default_rng(1)
    loads = [np.array([0.0, 1.0, 0.0, 0.0, 0.0, 0.0])]
    loads += [np.r_[rng.normal(size=3) * [0.2, 1.0, 2.0], 0.0, 0.0, 0.0] for _ in range(200)]
    used = 0
    for g in loads:
        got, want = rt.solve(g), socp.solve(g)
        used += rt.last_stats.speculative_polishes
        assert rt.last_stats.speculative_polishes <= K._SPEC_TRIES
        assert got.status == want.status == "optimal"
        assert got.objective == pytest.approx(want.objective, rel=1e-6)
    assert used >= 1  # the path was taken
    assert rt.stats["fallback"] == 0


def test_infeasible_solution_fields():
    """The infeasible answer is built without the dataclass __init__: the same fields and a
    valid certificate."""
    problem, loads = _random_stream("cylinder", "soft")
    rt = RealtimeSolver(problem)
    for g in loads:
        sol = rt.solve(g)
        if sol.status == "infeasible":
            break
    else:  # pragma: no cover - the stream has 66 infeasible loads
        pytest.fail("no infeasible load")
    assert sol.method == "realtime" and np.isnan(sol.objective)
    assert np.isnan(sol.lam).all() and sol.lam.shape == (problem.n_vars,)
    assert sol.info == {"fallback": False, "reason": sol.info["reason"]}
    assert not sol.found
    assert_certifies(problem, g, sol.certificate)

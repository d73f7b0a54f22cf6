"""The real-time solver: the exact socp optimum, fast, warm-started, with clear errors."""

from __future__ import annotations

import numpy as np
import pytest

import graspforce as gf
from _rt_grasps import random_loads, rt_problem
from graspforce.errors import DimensionError, InputError
from graspforce.realtime import RealtimeSolver, track

# the real-time kernels compile once per session, before these tests (tests/conftest.py)
pytestmark = pytest.mark.usefixtures("compiled_realtime")

N_LOADS = 1000
CASES = [(nc, model) for nc in (2, 3, 15) for model in ("hard", "soft")]


def _loads(problem, n, seed):
    gs = random_loads(n, seed)
    if problem.rank < 6:  # keep rank-deficient grasps' loads in range(G) (tested separately)
        gs = (problem.G @ (problem.pinv @ gs.T)).T
    return gs


def _carried_loads(mass, acc, gravity=(0.0, 0.0, -9.81)):
    """(T, 6) loads on an object of ``mass`` [kg] whose COM accelerates by ``acc`` (T, 3):
    f = m (g - a), no moment (the translation-only part of gf.manipulation.loads)."""
    out = np.zeros((len(acc), 6))
    out[:, :3] = mass * (np.asarray(gravity) - acc)
    return out


def _rel(a, b):
    return abs(a - b) / max(1.0, abs(b))


def _compare(problem, loads, solver=None):
    """Solve every load with realtime and socp; return the agreement figures."""
    rt = solver or RealtimeSolver(problem)
    socp = gf.get_solver(problem, "socp")
    worst, active, feasible = 0.0, 0, 0
    for g in loads:
        a, b = rt.solve(g), socp.solve(g)
        assert a.status == b.status, (g, a.status, b.status, a.info)
        if not a.found:
            assert np.all(np.isnan(a.lam))
            continue
        feasible += 1
        assert a.check(), a.residuals()
        worst = max(worst, _rel(a.objective, b.objective))
        tau = a.joint_torques
        if problem.jacobian is not None:
            assert tau is not None and tau.shape == (problem.n_joints,)
            hit = np.isclose(tau, problem.torque_upper, rtol=0, atol=1e-6) | np.isclose(
                tau, problem.torque_lower, rtol=0, atol=1e-6
            )
            active += bool(hit.any())
    return rt, worst, active, feasible


@pytest.mark.parametrize(("nc", "model"), CASES)
def test_agrees_with_socp_on_random_loads(nc, model):
    problem = rt_problem(nc, model, seed=10 * nc + (model == "soft"))
    loads = _loads(problem, N_LOADS, seed=nc)
    rt, worst, active, feasible = _compare(problem, loads)
    assert worst <= 1e-6
    assert feasible >= 0.1 * N_LOADS  # the grasp holds a good share of the loads
    assert active > 0  # torque limits bind in some solves
    assert rt.stats["fallback"] <= 0.1 * N_LOADS


@pytest.mark.parametrize("model", ["hard", "soft"])
def test_agrees_without_limits_and_with_torsion_weight(model):
    problem = rt_problem(15, model, seed=7, torque_limits=False, torsion_weight=3.0)
    _, worst, _, feasible = _compare(problem, _loads(problem, 300, seed=8))
    assert feasible == 300
    assert worst <= 1e-6


def test_method_registry_matches_socp():
    problem = rt_problem(3, "soft", seed=3)
    assert "realtime" in gf.methods()
    for g in _loads(problem, 50, seed=4):
        a = gf.solve(problem, g, method="realtime")
        b = gf.solve(problem, g, method="socp")
        assert a.status == b.status
        if a.found:
            assert a.method == "realtime"
            assert _rel(a.objective, b.objective) <= 1e-6


def test_warm_start_never_changes_the_answer():
    problem = rt_problem(15, "soft", seed=5)
    loads = _loads(problem, 200, seed=6)
    warm = RealtimeSolver(problem)
    cold = RealtimeSolver(problem)
    for g in loads:
        a = warm.solve(g)
        cold.reset()
        b = cold.solve(g)
        assert a.status == b.status
        if a.found:
            scale = max(1.0, np.abs(b.lam).max())
            assert np.abs(a.lam - b.lam).max() <= 1e-7 * scale
    # a fresh solver per load agrees too
    for g in loads[:10]:
        a = warm.solve(g)
        b = RealtimeSolver(problem).solve(g)
        assert a.status == b.status
        if a.found:
            assert np.allclose(a.lam, b.lam, rtol=0, atol=1e-7 * max(1.0, np.abs(b.lam).max()))


def test_batch_matches_single_solves():
    problem = rt_problem(3, "hard", seed=11)
    loads = _loads(problem, 100, seed=12)
    batch = RealtimeSolver(problem).solve_batch(loads)
    single = RealtimeSolver(problem)
    assert len(batch) == len(loads)
    assert batch.forces.shape == (len(loads), problem.n_vars)
    assert batch.joint_torques.shape == (len(loads), problem.n_joints)
    for i, (g, a) in enumerate(zip(loads, batch.solutions())):
        b = single.solve(g)
        assert a.status == b.status == batch.status[i]
        if a.found:
            assert a.check()
            assert np.allclose(a.lam, b.lam, atol=1e-7 * max(1.0, np.abs(b.lam).max()))
            np.testing.assert_array_equal(batch.forces[i], a.lam)
            np.testing.assert_allclose(batch.joint_torques[i], a.joint_torques)
            assert batch.objective[i] == a.objective
        else:
            assert np.all(np.isnan(batch.forces[i])) and np.isnan(batch.objective[i])


def test_solve_into_writes_the_same_forces():
    problem = rt_problem(15, "hard", seed=13)
    rt = RealtimeSolver(problem)
    out = np.empty(problem.n_vars)
    for g in _loads(problem, 20, seed=14):
        code = rt.solve_into(g, out)
        sol = gf.get_solver(problem, "socp").solve(g)
        assert (code == 0) == sol.found
        if code == 0:
            assert abs(out @ out - sol.objective) <= 1e-6 * max(1.0, sol.objective)


def test_last_stats_count_the_kernel_work_of_the_last_load():
    """last_stats: zero before the first load and after reset, the answer's iteration count
    after solve and after solve_into (which returns no Solution), read-only."""
    import dataclasses

    problem = rt_problem(6, "soft", seed=15)
    rt = RealtimeSolver(problem)
    assert rt.last_stats == gf.realtime.KernelStats(0, 0, 0)
    out = np.empty(problem.n_vars)
    seen = 0
    for g in _loads(problem, 20, seed=16):
        rt.reset()
        sol = rt.solve(g)
        stats = rt.last_stats
        assert stats.iterations == sol.iterations
        assert stats.line_search_trials >= (1 if sol.iterations else 0)
        assert 0 <= stats.speculative_polishes <= 2
        rt.reset()
        rt.solve_into(g, out)  # the same cold solve: the same work, no Solution
        assert rt.last_stats == stats
        seen += stats.iterations > 0
    assert seen > 0
    with pytest.raises(dataclasses.FrozenInstanceError):
        stats.iterations = 0  # type: ignore[misc]
    rt.reset()
    assert rt.last_stats == gf.realtime.KernelStats(0, 0, 0)


def test_trajectory_crosses_into_infeasible_and_back():
    """A carried object accelerates upward so hard the joints give out, then slows down."""
    problem = rt_problem(3, "soft", seed=22)
    T = 600
    t = np.linspace(0.0, 1.0, T)
    acc = np.zeros((T, 3))
    acc[:, 2] = 400.0 * np.sin(np.pi * t) ** 2  # [m/s^2] peak far beyond the torque limits
    loads = _carried_loads(0.5, acc)
    res = track(problem, loads)
    socp = gf.get_solver(problem, "socp")
    statuses = [socp.solve(g).status for g in loads]
    assert list(res.status) == statuses
    assert res.found[0] and res.found[-1]
    assert res.found.sum() < T - 100  # it did cross into infeasible loads
    assert res.fallback.sum() <= 0.05 * T
    assert res.forces.shape == (T, problem.n_vars)
    assert res.joint_torques.shape == (T, problem.n_joints)
    assert np.all(np.isnan(res.forces[~res.found]))
    assert np.all(res.latency > 0) and res.smoothness == 0.0
    np.testing.assert_array_equal(res.solve_time, res.latency)
    assert res.solution(0).certificate.holds  # s = 0: each step certified from its forces
    # back on the feasible side the answers are the cold optimum again
    cold = RealtimeSolver(problem)
    for k in np.nonzero(res.found)[0][-20:]:
        sol = cold.solve(loads[k])
        assert np.allclose(res.forces[k], sol.lam, atol=1e-7 * max(1.0, np.abs(sol.lam).max()))
        assert _rel(res.objective[k], socp.solve(loads[k]).objective) <= 1e-6


def test_infeasible_loads_are_reported_fast():
    """Within the Newton iteration bound and without falling back: no hang, no socp detour.
    (A bound on work, not a timing: timings are the benchmark's job.)"""
    problem = rt_problem(3, "hard", seed=31)
    rt = RealtimeSolver(problem)
    socp = gf.get_solver(problem, "socp")
    big = _loads(problem, 200, seed=32) * 50.0
    for g in big:
        sol = rt.solve(g)
        assert sol.status == socp.solve(g).status
        assert sol.iterations <= rt.max_iter
    assert rt.stats["infeasible"] > 0
    assert rt.stats["fallback"] == 0


def test_sweep_infeasible_loads_are_certified_in_few_iterations():
    """The soft cylinder sweep's first infeasible load of each direction (no certificate
    to reuse yet) is certified within a few Newton steps (it took up to 24 before the
    Newton-direction and two-step drift tests), with the statuses of socp."""
    import graspforce.scenarios as scenarios

    sc = scenarios.paper_grasp("cylinder", "soft")
    loads = scenarios.loads("cylinder")
    rt = RealtimeSolver(sc.problem)
    socp = gf.get_solver(sc.problem, "socp")
    its = []
    for g in loads:
        sol = rt.solve(g)
        if sol.status == "infeasible":
            assert socp.solve(g).status == "infeasible"
            its.append(sol.iterations)
    assert len(its) > 0
    assert max(its) <= 16
    assert rt.stats["fallback"] == 0


def test_load_outside_range_is_infeasible():
    c1 = gf.Contact([0, -0.01, 0], [0, 1, 0], mu=0.6)
    c2 = gf.Contact([0, 0.01, 0], [0, -1, 0], mu=0.6)
    problem = gf.ForceProblem(gf.Grasp([c1, c2]))
    rt = RealtimeSolver(problem)
    sol = rt.solve([0, 0, -1.0, 0, 0.05, 0])  # a moment about the line through the contacts
    assert sol.status == "infeasible"
    assert "range" in sol.info["reason"]
    assert rt.solve([0, 0, -1.0, 0, 0, 0]).found


def test_smoothness_trades_optimality_for_continuity():
    problem = rt_problem(15, "hard", seed=41, torque_limits=False)
    T = 200
    rng = np.random.default_rng(42)
    acc = np.cumsum(rng.normal(scale=2.0, size=(T, 3)), axis=0)
    loads = _carried_loads(0.3, acc)
    plain = track(problem, loads)
    smooth = track(problem, loads, smoothness=5.0)
    assert plain.found.all() and smooth.found.all()
    for k in range(T):
        sol = smooth.solution(k)  # the step's forces, without a certificate: not the optimum
        assert sol.check() and sol.certificate is None and sol.info["smoothness"] == 5.0
        np.testing.assert_array_equal(sol.lam, smooth.forces[k])
    jump = lambda r: np.abs(np.diff(r.forces, axis=0)).sum()  # noqa: E731
    assert jump(smooth) < jump(plain)
    assert np.all(smooth.objective >= plain.objective - 1e-9 * np.maximum(1, plain.objective))
    socp = gf.get_solver(problem, "socp")
    for k in (0, T // 2, T - 1):
        assert _rel(plain.objective[k], socp.solve(loads[k]).objective) <= 1e-6


# ------------------------------------------------------------------------ bad input
@pytest.fixture(scope="module")
def small():
    problem = rt_problem(3, "soft", seed=51)
    return problem, RealtimeSolver(problem)


@pytest.mark.parametrize("bad", [np.zeros(5), np.zeros((6, 1)), np.zeros(7), "abc"])
def test_wrong_wrench_shape(small, bad):
    _, rt = small
    with pytest.raises(InputError):
        rt.solve(bad)


@pytest.mark.parametrize("value", [np.nan, np.inf])
def test_non_finite_wrench(small, value):
    problem, rt = small
    g = np.zeros(6)
    g[2] = value
    with pytest.raises(InputError):
        rt.solve(g)
    with pytest.raises(InputError):
        rt.solve_into(g, np.empty(problem.n_vars))
    with pytest.raises(InputError):
        rt.solve_batch(np.vstack([np.zeros(6), g]))
    with pytest.raises(InputError):
        track(problem, np.vstack([np.zeros(6), g]), solver=rt)
    assert rt.solve(np.array([0, 0, -1.0, 0, 0, 0])).status in ("optimal", "infeasible")


def test_bad_batch_and_out(small):
    problem, rt = small
    with pytest.raises(DimensionError):
        rt.solve_batch(np.zeros((4, 5)))
    with pytest.raises(DimensionError):
        rt.solve_into(np.zeros(6), np.empty(problem.n_vars + 1))
    with pytest.raises(InputError):
        track(problem, np.zeros((3, 6)), smoothness=-1.0, solver=rt)


def test_problem_changed_after_setup():
    problem = rt_problem(3, "hard", seed=61)
    rt = RealtimeSolver(problem)
    g = np.array([0.0, 0.0, -1.0, 0.0, 0.0, 0.0])
    rt.solve(g)
    problem.G.setflags(write=True)  # allowed on an owning array, but it voids the set-up
    rt.solve(g)  # unchanged contents still solve
    problem.G[0, 0] += 0.1
    with pytest.raises(InputError, match="changed"):
        rt.solve(g)
    problem2 = rt_problem(3, "hard", seed=62)
    rt2 = RealtimeSolver(problem2)
    problem2.torque_upper = problem2.torque_upper * 2.0  # rebinding an attribute
    with pytest.raises(InputError, match="changed"):
        rt2.solve(g)


def test_rejects_zero_torsion_weight_and_bad_options():
    problem = rt_problem(2, "soft", seed=71, torque_limits=False, torsion_weight=0.0)
    with pytest.raises(InputError, match="torsion_weight"):
        RealtimeSolver(problem)
    with pytest.raises(InputError):
        RealtimeSolver(rt_problem(2, "hard", seed=72, torque_limits=False), max_iter=0)
    with pytest.raises(InputError):
        RealtimeSolver("not a problem")  # type: ignore[arg-type]


# ---------------------------------------------------------------- paper scenarios
@pytest.mark.parametrize("name", ["tip", "tripod", "cylinder"])
@pytest.mark.parametrize("model", ["hard", "soft"])
def test_paper_scenarios(name, model):
    import graspforce.scenarios as scenarios

    sc = scenarios.paper_grasp(name, model)
    loads = scenarios.loads(name)
    rt = RealtimeSolver(sc.problem)
    for g in loads:  # the whole sweep, warm-started in order
        rt.solve(g)
    _, worst, _, feasible = _compare(sc.problem, loads[::6], solver=rt)
    assert feasible > 0
    assert worst <= 1e-6
    assert rt.stats["fallback"] <= 0.02 * rt.stats["solves"]
    assert rt.solve(sc.weight).found


def _soft_projection_reference(z, mu, d3, f):
    """P_C(z) for a soft contact by bracketing root finds (brentq) on the KKT equations."""
    from scipy.optimize import brentq

    a, b = z[0], z[1:]
    d2 = np.array([1 / mu**2, 1 / mu**2, d3**2])
    dvn = lambda t: np.linalg.norm(np.sqrt(d2) * b / (1 + t * d2))  # noqa: E731
    if dvn(0.0) <= a:
        x = z.copy()
    elif np.linalg.norm(b / np.sqrt(d2)) <= -a:
        x = np.zeros(4)
    else:
        psi = lambda t: (1 - t) * dvn(t) - a  # noqa: E731
        if a > 0:
            lo, hi = 0.0, 1.0
        else:
            lo, hi = 1.0, 2.0
            while psi(hi) > 0:
                lo, hi = hi, 2 * hi
        t = brentq(psi, lo, hi, xtol=1e-300, rtol=1e-15, maxiter=2000) if a != 0 else 1.0
        x = np.concatenate([[dvn(t)], b / (1 + t * d2)])
    if x[0] >= f:
        return x
    if dvn(0.0) <= f:
        return np.concatenate([[f], b])
    hi = 1.0
    while dvn(hi) > f:
        hi *= 2
    t = brentq(lambda t: dvn(t) - f, 0.0, hi, xtol=1e-300, rtol=1e-15, maxiter=2000)
    return np.concatenate([[f], b / (1 + t * d2)])


@pytest.mark.parametrize("ratio", [1.0, 0.3, 1 / 30, 1 / 300, 1 / 3000])
def test_soft_cone_projection_matches_brute_force(ratio):
    """The compiled elliptic-cone projection (cold, warm, badly warm) against brentq roots."""
    from graspforce.realtime.cones import project_contact

    rng = np.random.default_rng(int(1 / ratio))
    x, J, th = np.empty(4), np.empty((4, 4)), np.zeros(1)
    worst = 0.0
    for k in range(400):
        mu = rng.uniform(0.2, 1.5)
        d3 = 1.0 / (ratio * mu * rng.uniform(0.5, 2.0))  # 1/(w mu_t), mu_t/mu ~ ratio
        scale = 10.0 ** rng.uniform(-3, 3)
        z = scale * rng.standard_normal(4) * np.array([1.0, 1.0, 1.0, 10.0 ** rng.uniform(-3, 1)])
        f = 0.0 if k % 3 else scale * rng.uniform(0, 1)
        ref = _soft_projection_reference(z, mu, d3, f)
        for guess in (0.0, th[0], th[0] * (1 + 1e-3), th[0] * 3.0):
            th[0] = guess
            project_contact(1, z, mu, d3, f, x, J, True, th, 0)
            err = np.abs(x - ref).max() / np.linalg.norm(z)
            worst = max(worst, err)
            assert err <= 1e-13, (k, z, mu, d3, f, guess, x, ref)
    assert worst <= 1e-13

"""realtime gives socp's status on every load, at every scale, with clear input errors."""

from __future__ import annotations

import numpy as np
import pytest

import graspforce as gf
from _rt_grasps import random_loads, rt_problem
from graspforce.core.contact import fibonacci_sphere
from graspforce.errors import DimensionError, GraspForceError, InputError
from graspforce.realtime import RealtimeSolver, track

# the real-time kernels compile once per session, before these tests (tests/conftest.py)
pytestmark = pytest.mark.usefixtures("compiled_realtime")


def _low_friction_problem(mu: float, seed: int) -> gf.ForceProblem:
    rng = np.random.default_rng(seed)
    d = fibonacci_sphere(6) + 0.2 * rng.normal(size=(6, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    return gf.ForceProblem(gf.Grasp([gf.Contact(0.03 * x, -x, mu=mu) for x in d]))


@pytest.mark.parametrize("seed", [1, 2])
def test_very_low_friction_statuses_match_socp(seed):
    """mu = 0.002: feasible loads need forces ~1000-2000 |g|; realtime once called two of
    these 'infeasible' (a heuristic force limit); now it proves infeasibility exactly or
    hands the load to the exact fallback (counted)."""
    p = _low_friction_problem(0.002, seed)
    rt, socp = RealtimeSolver(p), gf.get_solver(p, "socp")
    big = 0
    for g in random_loads(50, seed):
        a, b = rt.solve(g), socp.solve(g)
        assert a.status == b.status
        if b.found:
            assert abs(a.objective - b.objective) <= 1e-6 * b.objective
            big += np.sqrt(b.objective) > 1000 * np.abs(g).max()
        if a.status == "infeasible":
            assert "exact Farkas certificate" in a.info.get("reason", "") or a.info["fallback"]
    assert big > 0  # the case that used to fail is in the sample
    assert rt.stats["fallback"] <= 5


def test_undecided_without_fallback_is_not_called_infeasible():
    p = _low_friction_problem(0.002, 1)
    rt, socp = RealtimeSolver(p, fallback=False), gf.get_solver(p, "socp")
    for g in random_loads(50, 1):
        a = rt.solve(g)
        if a.status == "infeasible":
            assert socp.solve(g).status == "infeasible"
        elif not a.found:
            assert a.status == "numerical_error" and "undecided" in a.info["reason"]


@pytest.mark.parametrize("model", ["hard", "soft"])
@pytest.mark.parametrize("s", [1e-6, 1e-3, 1e3, 1e6])
def test_answers_scale_with_the_problem(model, s):
    """g, f_min and torque limits times s: the same statuses, forces times s (rel 1e-9)."""
    p = rt_problem(15, model, seed=41)
    ps = gf.ForceProblem(
        p.grasp,
        jacobian=p.jacobian,
        torque_lower=p.torque_lower * s,
        torque_upper=p.torque_upper * s,
        min_normal=p.min_normal * s,
    )
    a_rt, b_rt = RealtimeSolver(p), RealtimeSolver(ps)
    n_opt = 0
    for g in random_loads(60, 42):
        a, b = a_rt.solve(g), b_rt.solve(g * s)
        assert a.status == b.status
        if a.found:
            n_opt += 1
            np.testing.assert_allclose(
                b.lam, a.lam * s, rtol=0, atol=1e-9 * s * np.abs(a.lam).max()
            )
    assert n_opt > 10
    assert a_rt.stats["fallback"] == b_rt.stats["fallback"] == 0


def test_zero_load_gives_zero_forces():
    p = rt_problem(4, "hard", seed=3, min_normal=False)
    rt = RealtimeSolver(p)
    rt.solve(random_loads(1, 3)[0] * 1e-3)  # a warm start that is not zero
    sol = rt.solve(np.zeros(6))
    assert sol.found and np.all(sol.lam == 0.0)


def test_warm_start_never_changes_the_answer():
    """The same loads in random order, warm (stream) and cold (reset before each load)."""
    sc = gf.scenarios.paper_grasp("cylinder", "soft")
    loads = gf.scenarios.loads("cylinder")[np.random.default_rng(5).permutation(1800)[:150]]
    warm, cold = RealtimeSolver(sc.problem), RealtimeSolver(sc.problem)
    for g in loads:
        cold.reset()
        a, b = warm.solve(g), cold.solve(g)
        assert a.status == b.status
        if a.found:
            assert abs(a.objective - b.objective) <= 1e-9 * b.objective
            np.testing.assert_allclose(a.lam, b.lam, rtol=0, atol=1e-6 * np.abs(b.lam).max())


@pytest.mark.parametrize(
    "bad",
    ["abc", [[1, 2, 3, 4, 5, 6], [1, 2]], [[1, 2, 3]], [["a"] * 6], [[np.nan] * 6], None],
)
def test_solve_batch_and_track_reject_bad_loads(bad):
    p = rt_problem(3, "hard", seed=1)
    rt = RealtimeSolver(p)
    with pytest.raises((InputError, DimensionError)):
        rt.solve_batch(bad)
    with pytest.raises((InputError, DimensionError)):
        track(p, bad, solver=rt)


@pytest.mark.parametrize("smoothness", [None, "1", -1.0, np.inf, True, [1.0]])
def test_track_rejects_bad_smoothness(smoothness):
    p = rt_problem(3, "hard", seed=1)
    with pytest.raises(InputError, match="smoothness"):
        track(p, random_loads(3, 1), smoothness=smoothness)


def test_errors_are_graspforce_errors():
    assert issubclass(InputError, GraspForceError) and issubclass(DimensionError, GraspForceError)


@pytest.mark.parametrize("model", ["hard", "soft"])
def test_certificate_from_the_kernel_duals(model):
    """The lazily built certificate holds and its multipliers are socp's (binding limits)."""
    p = rt_problem(15, model, seed=13, min_normal=False)
    rt, socp = RealtimeSolver(p), gf.get_solver(p, "socp")
    checked = binding = 0
    for g in random_loads(40, 14):
        a, b = rt.solve(g), socp.solve(g)
        if not a.found:
            continue
        c, d = a.certificate, b.certificate
        assert c is not None and c.holds, (c.primal_residual, c.dual_residual, c.duality_gap)
        if d is not None and d.holds:
            s = max(1.0, np.abs(d.equilibrium_multipliers).max())
            np.testing.assert_allclose(c.equilibrium_multipliers, d.equilibrium_multipliers,
                                       atol=1e-4 * s)  # fmt: skip
            np.testing.assert_allclose(c.torque_upper_multipliers, d.torque_upper_multipliers,
                                       atol=1e-4 * s)  # fmt: skip
            checked += 1
            binding += len(c.binding_torques) > 0
    assert checked > 5 and binding > 0
    batch = rt.solve_batch(random_loads(5, 15))
    assert all(s.certificate.holds for s in batch if s.found)


def test_max_normal_is_refused_not_ignored():
    p = rt_problem(3, "hard", seed=1, torque_limits=False)
    q = gf.ForceProblem(p.grasp, max_normal=5.0)
    with pytest.raises(InputError, match="max_normal"):
        RealtimeSolver(q)

"""Scale invariance: scaling a problem's load and limits by k scales its answer by
k, from micronewtons to meganewtons, for every method this package's conic form serves; and
memory linear in the number of contacts on the solve path."""

from __future__ import annotations

import tracemalloc

import numpy as np
import pytest

import graspforce as gf
from _random_grasps import inside_force, random_contacts, random_grasp

SCALES = (1e-6, 1e-3, 1e3, 1e6)
METHODS = ("socp", "lmi", "socp_sum", "linear", "nonlinear")


def scaled(p: gf.ForceProblem, k: float, fmin: np.ndarray) -> gf.ForceProblem:
    lo = None if p.torque_lower is None else p.torque_lower * k
    hi = None if p.torque_upper is None else p.torque_upper * k
    return p.with_options(torque_lower=lo, torque_upper=hi, min_normal=fmin * k)


@pytest.mark.usefixtures("compiled_nonlinear")
@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize(("seed", "model"), [(1, "hard"), (2, "soft")])
def test_answer_scales_with_the_problem(method, seed, model):
    rg = random_grasp(seed, 4, model, binding=True)
    fmin = np.zeros(rg.problem.n_contacts)
    fmin[0] = 0.5  # [N] one minimum normal force, scaled too
    base = scaled(rg.problem, 1.0, fmin)
    ref = gf.solve(base, rg.wrench, method=method)
    assert ref.status == "optimal", ref.info
    assert ref.certificate is not None and ref.certificate.holds
    for k in SCALES:
        sol = gf.solve(scaled(rg.problem, k, fmin), k * rg.wrench, method=method)
        assert sol.status == "optimal", (k, sol.info)
        err = np.abs(sol.lam / k - ref.lam).max() / np.abs(ref.lam).max()
        assert err <= 1e-6, (k, err)
        assert sol.certificate.holds, (k, sol.certificate)
        degree = 1 if method in ("linear", "socp_sum") else 2
        assert sol.objective == pytest.approx(ref.objective * k**degree, rel=1e-6)


@pytest.mark.usefixtures("compiled_nonlinear")
@pytest.mark.parametrize("method", METHODS)
def test_zero_load_gives_zero_forces_exactly(method):
    rg = random_grasp(3, 3, "soft", binding=True)
    k = rg.problem.n_joints  # limits that admit tau = 0 (random_grasp's may exclude it)
    p = rg.problem.with_options(torque_lower=-np.ones(k), torque_upper=np.ones(k))
    sol = gf.solve(p, np.zeros(6), method=method)
    assert sol.status == "optimal"
    assert np.array_equal(sol.lam, np.zeros(p.n_vars))
    assert sol.certificate.holds


def test_tiny_load_judged_as_strictly_as_a_large_one():
    """A micronewton answer 1 % off its optimum is not 'optimal' (no absolute floor)."""
    rg = random_grasp(1, 4, "hard")
    p = rg.problem
    g = 1e-6 * rg.wrench
    good = gf.solve(p, g)
    lam = good.lam + 0.01 * np.abs(good.lam).max() * p.null_space[:, 0]
    cert = gf.Certificate.from_primal(p, g, lam)
    assert not cert.holds


def _big_problem(n: int) -> tuple[gf.ForceProblem, np.ndarray]:
    rng = np.random.default_rng(0)
    p = gf.ForceProblem(gf.Grasp(random_contacts(rng, n, "hard")))
    return p, -p.G @ inside_force(rng, p)


@pytest.mark.parametrize(("method", "n"), [("socp", 3000), ("socp_sum", 1000), ("lmi", 1000),
                                           ("linear", 400)])  # fmt: skip
def test_memory_linear_in_contacts(method, n):
    """No m x m array on the solve path: 3000 hard contacts (m = 9000) would need 648 MB for
    one; the traced numpy/Python peak of set-up + solve + certificate stays below 60 MB."""
    p, g = _big_problem(n)
    tracemalloc.start()
    try:
        sol = gf.get_solver(p, method).solve(g)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert sol.status == "optimal" and sol.certificate.holds
    assert peak < 60e6, f"peak {peak / 1e6:.0f} MB"


def test_nonlinear_refuses_problems_beyond_its_size_limit():
    from graspforce.solvers.nonlinear import MAX_VARIABLES

    p, g = _big_problem(MAX_VARIABLES // 3 + 1)
    with pytest.raises(gf.errors.InputError, match="socp"):
        gf.solve(p, g, method="nonlinear")

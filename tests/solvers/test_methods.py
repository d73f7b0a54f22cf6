"""The paper's three methods (nonlinear, lmi, linear) against the exact socp, and compare()."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

import graspforce as gf
from _extras import given, settings, st  # hypothesis's, or stand-ins that skip
from _random_grasps import random_grasp
from graspforce.core.contact import lmi_block, polyhedral_faces
from graspforce.errors import InputError
from graspforce.solvers.compare import compare

CASES = [(n, model, seed) for n in (2, 3, 15) for model in ("hard", "soft") for seed in range(3)]


def _gravity(n: int) -> np.ndarray:
    """A weight of ~1 kg plus a small moment [N, N m]."""
    return np.array([0.0, 0.0, -10.0, 0.01, 0.02, 0.0])


@pytest.mark.usefixtures("compiled_nonlinear")
@pytest.mark.parametrize("method", ["nonlinear", "lmi"])
@pytest.mark.parametrize(("n", "model", "seed"), CASES)
def test_quadratic_methods_reach_socp(method, n, model, seed):
    rg = random_grasp(seed, n, model, binding=True)
    ref = gf.solve(rg.problem, rg.wrench)
    sol = gf.solve(rg.problem, rg.wrench, method=method)
    assert ref.found and sol.found, sol.info
    assert abs(sol.objective - ref.objective) <= 1e-5 * ref.objective
    assert np.abs(sol.lam - ref.lam).max() <= 1e-4 * np.abs(ref.lam).max()
    assert sol.check()


def test_random_limits_bind():
    """The helper's torque limits are active at the socp optimum (so they are tested)."""
    for n, model, seed in CASES:
        rg = random_grasp(seed, n, model, binding=True)
        p = rg.problem
        sol = gf.solve(p, rg.wrench)
        tau = p.jacobian.T @ sol.lam
        gap = np.minimum(np.abs(tau - p.torque_upper), np.abs(tau - p.torque_lower))
        assert gap[rg.limited_joints].min() <= 1e-6 * max(1.0, np.abs(tau).max())


@pytest.mark.usefixtures("compiled_nonlinear")
@pytest.mark.parametrize("model", ["hard", "soft"])
@pytest.mark.parametrize("seed", range(4))
def test_nonlinear_with_released_contacts(model, seed):
    """Weight-like loads on 15 contacts release several contacts (cone apex)."""
    rg = random_grasp(seed, 15, model, binding=bool(seed % 2))
    g = _gravity(15)
    ref = gf.solve(rg.problem, g)
    released = np.sum(ref.normal_forces < 1e-6 * ref.normal_forces.max())
    sol = gf.solve(rg.problem, g, method="nonlinear")
    assert sol.found, sol.info
    assert abs(sol.objective - ref.objective) <= 1e-5 * ref.objective
    assert np.abs(sol.lam - ref.lam).max() <= 1e-4 * np.abs(ref.lam).max()
    if (model, seed) != ("hard", 1):
        assert released >= 1  # these seeds release 1-5 contacts at the optimum


@pytest.mark.usefixtures("compiled_nonlinear")
def test_nonlinear_reports_solver_status_and_iterations():
    rg = random_grasp(0, 3, "hard", binding=True)
    sol = gf.solve(rg.problem, rg.wrench, method="nonlinear")
    assert sol.iterations > 0
    for key in ("solver_status", "solver_message", "nlp_iterations", "polished"):
        assert key in sol.info
    raw = gf.solve(rg.problem, rg.wrench, method="nonlinear", polish=False)
    assert raw.info["polished"] is False
    # unpolished SLSQP either passes the exact check or says it did not
    assert raw.status in ("optimal", "numerical_error", "max_iterations")


@pytest.mark.usefixtures("compiled_nonlinear")
def test_nonlinear_iteration_limit_is_reported():
    rg = random_grasp(1, 15, "soft", binding=True)
    sol = gf.solve(rg.problem, rg.wrench, method="nonlinear", max_iter=2, polish=False, restarts=0)
    assert sol.status in ("max_iterations", "numerical_error")
    assert not sol.found


# --------------------------------------------------------------------------- linear
@pytest.mark.parametrize(("n", "model", "seed"), CASES)
@pytest.mark.parametrize("segments", [4, 10, 20])
def test_linear_inside_its_cone_and_the_exact_cone(n, model, seed, segments):
    rg = random_grasp(seed, n, model, binding=True)
    p = rg.problem
    sol = gf.solve(p, rg.wrench, method="linear", segments=segments)
    if not sol.found:
        # an inner cone may be too small for binding limits: then it must say infeasible
        assert sol.status == "infeasible"
        return
    scale = np.abs(sol.lam).max()
    for i, f in enumerate(sol.forces):
        tors = None if p.models[i] == "hard" else p.torsion[i]
        F = polyhedral_faces(segments, p.mu[i], tors, model=p.models[i])
        assert (F @ f).min() >= -1e-8 * scale
    r = sol.residuals()
    assert r["cone_margin"] >= -1e-8 * scale
    assert r["equilibrium_relative"] <= 1e-8
    assert r["torque_violation"] <= 1e-7 * scale
    assert sol.objective == pytest.approx(sol.total_normal_force)


@pytest.mark.parametrize("segments", [3, 4, 6, 10, 20])
@pytest.mark.parametrize("turn", [0.0, 0.37, 0.5, 1.0])
def test_linear_antipodal_closed_form(segments, turn):
    """Two contacts facing along y hold W along -z: W/mu <= sum l_n <= W/(mu cos(pi/n_s)).

    ``turn`` rotates the tangent frames by turn * pi / n_s (0: an edge along z, the lower
    bound; 1: z half-way between two edges, the upper bound).
    """
    mu, W = 0.8, 2.0
    a = turn * math.pi / segments
    t1 = [math.cos(a), 0.0, math.sin(a)]
    c1 = gf.Contact([0, -0.02, 0], [0, 1, 0], mu, tangent=t1)
    c2 = gf.Contact([0, 0.02, 0], [0, -1, 0], mu, tangent=t1)
    sol = gf.solve(gf.Grasp([c1, c2]), [0, 0, -W, 0, 0, 0], method="linear", segments=segments)
    assert sol.found
    total = sol.total_normal_force
    upper = W / (mu * math.cos(math.pi / segments))
    assert W / mu - 1e-9 <= total <= upper + 1e-9
    if turn == 0.0 and segments % 4 == 0:
        assert total == pytest.approx(W / mu, rel=1e-9)


def _exact_min_normal_sum(p: gf.ForceProblem, g: np.ndarray) -> float:
    import cvxpy as cp

    from _cvxpy_duals import cone_constraints

    lam = cp.Variable(p.n_vars)
    cons = [p.G @ lam == -g]
    cons += cone_constraints(p, lam)
    if p.has_torque_limits:
        JT = p.jacobian.T
        up, lo = np.isfinite(p.torque_upper), np.isfinite(p.torque_lower)
        if up.any():
            cons.append(JT[up] @ lam <= p.torque_upper[up])
        if lo.any():
            cons.append(JT[lo] @ lam >= p.torque_lower[lo])
    prob = cp.Problem(cp.Minimize(cp.sum(lam[p.normal_index])), cons)
    prob.solve(solver=cp.CLARABEL)
    assert prob.status == "optimal"
    return float(prob.value)


@pytest.mark.cvxpy
@pytest.mark.parametrize(("n", "seed"), [(2, 0), (3, 1), (3, 2), (15, 0), (15, 1)])
def test_linear_excess_never_grows_along_nested_segments(n, seed):
    rg = random_grasp(seed, n, "hard", binding=bool(seed % 2))
    exact = _exact_min_normal_sum(rg.problem, rg.wrench)
    excess = []
    for ns in (4, 8, 16, 32):
        sol = gf.solve(rg.problem, rg.wrench, method="linear", segments=ns)
        assert sol.found
        excess.append(sol.objective - exact)
    tol = 1e-7 * exact
    assert min(excess) >= -tol  # inner approximation: never below the exact optimum
    assert all(b <= a + tol for a, b in itertools.pairwise(excess))


def test_linear_independent_of_history():
    rg = random_grasp(3, 15, "hard", binding=True)
    p = rg.problem
    rng = np.random.default_rng(7)
    loads = [rg.wrench * rng.uniform(0.5, 1.5) for _ in range(6)]
    used = gf.get_solver(p, "linear", segments=10)
    for g in loads + loads[::-1]:
        fresh = gf.get_solver(p.with_options(), "linear", segments=10).solve(g)
        again = used.solve(g)
        assert again.status == fresh.status == "optimal"
        np.testing.assert_array_equal(again.lam, fresh.lam)


def test_linear_bad_segments():
    rg = random_grasp(0, 3, "hard")
    for bad in (2, 0, -4, 3.5, "10", True):
        with pytest.raises(InputError, match="segments"):
            gf.solve(rg.problem, rg.wrench, method="linear", segments=bad)
    soft = random_grasp(0, 3, "soft")
    with pytest.raises(InputError, match="segments"):
        gf.solve(soft.problem, soft.wrench, method="linear", segments=3)


def test_bad_method_options():
    rg = random_grasp(0, 3, "hard")
    for opts in ({"smoothing": 0.0}, {"smoothing": 1.0}, {"max_iter": 0}, {"polish": "yes"}):
        with pytest.raises(InputError):
            gf.solve(rg.problem, rg.wrench, method="nonlinear", **opts)
    with pytest.raises(InputError, match="route"):
        gf.solve(rg.problem, rg.wrench, method="lmi", route="nlp")


# --------------------------------------------------------------------------- infeasible
ALL = [
    ("socp", {}),
    ("nonlinear", {}),
    ("lmi", {}),
    ("linear", {"segments": 4}),
    ("linear", {"segments": 20}),
]


@pytest.mark.usefixtures("compiled_nonlinear")
@pytest.mark.parametrize(("method", "opts"), ALL)
def test_moment_about_contact_line_is_infeasible(method, opts):
    c1 = gf.Contact([0, -0.02, 0], [0, 1, 0], 1.0)
    c2 = gf.Contact([0, 0.02, 0], [0, -1, 0], 1.0)
    sol = gf.solve(gf.Grasp([c1, c2]), [0, 0, -1.0, 0, 0.05, 0.0], method=method, **opts)
    assert sol.status == "infeasible"
    assert not np.any(np.isfinite(sol.lam))


@pytest.mark.usefixtures("compiled_nonlinear")
@pytest.mark.parametrize(("method", "opts"), ALL)
@pytest.mark.parametrize("model", ["hard", "soft"])
def test_load_too_big_for_torque_limits_is_infeasible(method, opts, model):
    rg = random_grasp(2, 3, model, binding=True)
    p = rg.problem
    k = p.n_joints
    tight = p.with_options(torque_lower=-0.01 * np.ones(k), torque_upper=0.01 * np.ones(k))
    assert gf.solve(tight, rg.wrench).status == "infeasible"
    sol = gf.solve(tight, rg.wrench, method=method, **opts)
    assert sol.status == "infeasible", sol.info


# --------------------------------------------------------------------------- LMI property
finite = st.floats(-10.0, 10.0, allow_nan=False)


@settings(max_examples=300, deadline=None)
@given(
    # rounded to 1e-9 N: LAPACK's eigvalsh loses accuracy on entries like 1e-159 (not a force)
    force=st.lists(finite.map(lambda x: round(x, 9)), min_size=4, max_size=4),
    mu=st.floats(0.1, 3.0),
    torsion=st.floats(1e-3, 0.05),
    soft=st.booleans(),
)
def test_lmi_block_psd_iff_inside_exact_cone(force, mu, torsion, soft):
    f = np.array(force if soft else force[:3])
    tors = torsion if soft else None
    margin = gf.core.contact.cone_margin(f, mu, tors)
    eig = np.linalg.eigvalsh(lmi_block(f, mu, tors))
    # the smallest eigenvalue is the (scaled) margin: mu * margin_HF-in-l_n units for HF
    band = 1e-9 * max(1.0, np.abs(f).max() * max(mu, 1.0 / torsion if soft else 1.0))
    if margin > band:
        assert eig.min() >= -band
    elif margin < -band:
        assert eig.min() < 0.0
    assert eig.min() == pytest.approx(margin, abs=band * 10)


# --------------------------------------------------------------------------- compare
@pytest.mark.usefixtures("compiled_nonlinear")
def test_compare_table():
    rg = random_grasp(1, 3, "soft", binding=True)
    table = compare(rg.problem, rg.wrench, segments=(4, 10))
    labels = table.labels
    assert labels[:3] == ["socp", "nonlinear", "lmi"]
    assert "linear-4" in labels and "linear-10" in labels
    ref = table.row("socp")
    assert ref.max_percent_diff == 0.0
    assert table.row("lmi").max_percent_diff < 1.0
    for r in table.rows:
        assert np.isfinite(r.objective_quadratic) and np.isfinite(r.objective_normal)
        assert r.time > 0
    text = table.format_text()
    for lb in labels:
        assert lb in text
    assert "Percent difference from socp" in text
    assert len(table.records()) == len(labels)


def test_compare_bad_input():
    rg = random_grasp(0, 3, "hard")
    with pytest.raises(InputError):
        compare(rg.problem, rg.wrench, methods=["nope"])
    with pytest.raises(InputError):
        compare(rg.problem, rg.wrench, segments=["x"])
    with pytest.raises(InputError):
        compare(rg.problem, rg.wrench, repeat=0)
    with pytest.raises(InputError):
        compare(rg.problem, [1, 2, 3])

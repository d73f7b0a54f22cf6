"""Robustness: estimators on known answers, criteria properties, grip factor vs bisection."""

from __future__ import annotations

import importlib
import math
from statistics import NormalDist

import numpy as np
import pytest

import graspforce as gf
from graspforce.errors import InputError
from graspforce.robustness import (
    GraspModel,
    GripCriterion,
    Perturbation,
    factor_quantile,
    failure_curve,
    robustness,
    score_sensitivities,
    settle_load,
    wilson_interval,
)
from graspforce.robustness.estimators import batch_rng, first_stop

PHI = NormalDist()
G_LOAD = np.array([0.0, 0.0, -0.981, 0.0, 0.0, 0.0])


def tripod(model: str = "hard", r: float = 0.02, mu: float = 0.6) -> gf.ForceProblem:
    ang = np.deg2rad([90.0, 210.0, 330.0])
    tors = 0.002 if model == "soft" else None
    cs = [
        gf.Contact([r * np.cos(a), r * np.sin(a), 0], [-np.cos(a), -np.sin(a), 0], mu, model, tors)
        for a in ang
    ]
    return gf.ForceProblem(gf.Grasp(cs))


def antipodal() -> gf.ForceProblem:
    c1 = gf.Contact([0, -0.01, 0.0], [0, 1, 0], 0.6)
    c2 = gf.Contact([0, 0.01, 0.0], [0, -1, 0], 0.6)
    return gf.ForceProblem(gf.Grasp([c1, c2]))


# ------------------------------------------------------------------ synthetic limit state
def synthetic(x: np.ndarray, a: float, s0: float) -> np.ndarray:
    """S = 1 + a x / s0: with x ~ N(0, s0^2), p_f(kappa) = Phi(-(kappa - 1)/a)."""
    return 1.0 + a * x / s0


def test_wilson_covers_truth_at_stated_rate():
    a, s0, kappa, n, reps = 0.5, 0.002, 1.5, 400, 200
    truth = PHI.cdf(-(kappa - 1) / a)
    covered = 0
    q_cov = 0
    k_true = 1 + a * PHI.inv_cdf(0.9)  # kappa with p_f = 10 %
    for rep in range(reps):
        x = batch_rng(rep, 0, 0).normal(0.0, s0, n)
        cur = failure_curve(synthetic(x, a, s0), [kappa])
        covered += bool(cur.lower[0] <= truth <= cur.upper[0])
        fq = factor_quantile(synthetic(x, a, s0), 0.10)
        q_cov += bool(fq.lower <= k_true <= fq.upper)
    # 95 % nominal: binomial(200, 0.95) has mean 190, sd 3.1; allow 3 sd below
    assert covered >= 180, covered
    assert q_cov >= 180, q_cov


def test_curve_matches_closed_form_and_is_monotone():
    a, s0 = 0.3, 0.002
    x = batch_rng(7, 0, 0).normal(0.0, s0, 40_000)
    kap = np.linspace(1.0, 2.0, 21)
    cur = failure_curve(synthetic(x, a, s0), kap)
    truth = np.array([PHI.cdf(-(k - 1) / a) for k in kap])
    assert np.all(np.diff(cur.p_f) <= 0)
    assert np.all((cur.lower - 1e-3 <= truth) & (truth <= cur.upper + 1e-3))


def test_score_sensitivities_match_closed_form():
    # S = 1 + a x / s0 is a fixed function of x; x ~ N(m, s^2) at m = 0, s = s0:
    # p_f = Phi((m - c)/s), c = (kappa - 1) s0 / a, beta = (kappa - 1)/a
    # dp/dm = phi(beta)/s0, dp/ds = beta phi(beta)/s0,
    # alpha_mu = phi(beta)/Phi(-beta), alpha_sigma = beta phi(beta)/Phi(-beta)
    a, s0, kappa, n = 0.5, 0.002, 1.5, 60_000
    beta = (kappa - 1) / a
    pdf, pf = PHI.pdf(beta), PHI.cdf(-beta)
    rng = batch_rng(3, 0, 0)
    x = rng.normal(0.0, s0, (n, 2))  # the second variable is irrelevant: sensitivities 0
    failed = synthetic(x[:, 0], a, s0) > kappa
    sens = score_sensitivities(failed, x, [0.0, 0.0], [s0, s0])
    expect = {
        "dp_dm": (sens.dp_dm, sens.se_dm, [pdf / s0, 0.0]),
        "dp_ds": (sens.dp_ds, sens.se_ds, [beta * pdf / s0, 0.0]),
        "alpha_mu": (sens.alpha_mu, sens.se_alpha_mu, [pdf / pf, 0.0]),
        "alpha_sigma": (sens.alpha_sigma, sens.se_alpha_sigma, [beta * pdf / pf, 0.0]),
    }
    for name, (est, se, truth) in expect.items():
        assert np.all(np.abs(est - truth) <= 4 * se), (name, est, se, truth)
        assert np.all(se > 0)


def test_sequential_rule_and_seeding():
    # per-batch failures/counts; the rule needs failures and a small relative half-width
    fails = np.array([0, 1, 30, 30, 30])
    counts = np.array([100, 100, 100, 100, 100])
    # cumulative 61/400: rel. half-width 0.23; 91/500: 0.19 -> stops after batch index 4
    assert first_stop(fails, counts, 0.2) == 4
    assert first_stop(fails, counts, 0.01) is None
    a = batch_rng(5, 1, 3).standard_normal(4)
    b = batch_rng(5, 1, 3).standard_normal(4)
    c = batch_rng(5, 1, 4).standard_normal(4)
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    lo, hi = wilson_interval(0, 10)
    assert lo == 0.0 and 0 < hi < 0.35


def test_factor_quantile_is_order_statistic():
    s = np.arange(1, 1001) / 1000.0 + 1.0  # 1.001 ... 2.0
    fq = factor_quantile(s, 0.01)
    assert fq.kappa == pytest.approx(1.990)
    assert np.mean(s > fq.kappa) <= 0.01
    assert fq.lower <= fq.kappa <= fq.upper


# ------------------------------------------------------------------ criteria on real grasps
@pytest.mark.parametrize("make", [lambda: tripod("hard"), lambda: tripod("soft"), antipodal])
def test_zero_uncertainty_never_fails(make):
    res = robustness((make(), G_LOAD), sigma=0.0, samples=20, kappas=(1.0001, 1.1, 2.0))
    stated = res.curves[res.curves.stated & (res.curves.kappa > 1)]
    assert len(stated) == 6
    assert np.all(stated.p_f == 0)
    assert np.all(res.samples.grip_factor <= 1 + 1e-6)
    assert np.allclose(res.samples.replan_factor, 1.0, atol=1e-6)


def test_pf_non_increasing_and_grows_with_sigma():
    src = (tripod(), G_LOAD)
    lo = robustness(src, sigma=0.001, samples=400, seed=11, criteria=("grip",), kappas=(1.1,))
    hi = robustness(src, sigma=0.003, samples=400, seed=11, criteria=("grip",), kappas=(1.1,))
    for res in (lo, hi):
        p = res.curves.sort_values("kappa").p_f.to_numpy()
        assert np.all(np.diff(p) <= 0)
    p_lo = lo.table10  # noqa: F841 (API smoke)
    c_lo = lo.curves[lo.curves.stated].p_f.iloc[0]
    c_hi = hi.curves[hi.curves.stated].p_f.iloc[0]
    assert c_hi > c_lo
    # the same seed gives the same draws scaled by sigma (common random numbers)
    x_lo = lo.samples.filter(like="x_").to_numpy()
    x_hi = hi.samples.filter(like="x_").to_numpy()
    assert np.allclose(x_hi, 3 * x_lo)


def test_friction_uncertainty_draws_and_effect():
    """mu' = mu exp(y), y ~ N(-b^2/2, b^2), b^2 = ln(1 + CV^2): mean mu, CV as asked; with the
    locations known exactly, only friction can fail the plan, and a plan on the exact
    optimum fails about as often as friction drops below the planned value."""
    from graspforce.robustness import Perturbation

    pert = Perturbation(sigma=0.0, mu_cv=0.2)
    names, _, kind, _, _ = pert.variables(3)
    assert kind[-3:] == ["mu"] * 3 and names[-1] == "c3_mu"
    y = pert.draw(3, np.random.default_rng(0), 40_000)[:, -3:]
    f = np.exp(y)
    assert abs(f.mean() - 1.0) < 0.01 and abs(f.std() / f.mean() - 0.2) < 0.01
    res = robustness((tripod(), G_LOAD), sigma=0.0, mu_cv=0.2, samples=600, seed=3,
                     criteria=("grip",), kappas=(1.0001, 1.5, 3.0))  # fmt: skip
    p = res.curves.sort_values("kappa").p_f.to_numpy()
    assert np.all(np.diff(p) <= 0) and p[0] > 0.2  # friction below plan: the optimum slips
    known = robustness((tripod(), G_LOAD), sigma=0.0, mu_cv=0.0, samples=50, seed=3,
                       criteria=("grip",), kappas=(1.0001,))  # fmt: skip
    assert known.curves.p_f.max() == 0


@pytest.mark.cvxpy
def test_grip_factor_agrees_with_bisection():
    import cvxpy as cp

    prob = tripod("hard")
    model = GraspModel.from_problem(prob, G_LOAD)
    plan = gf.solve(prob, G_LOAD)
    crit = GripCriterion(model, plan.normal_forces)
    pert = Perturbation(sigma=0.003)
    x = pert.draw(3, batch_rng(1, 0, 0), 3)
    smp = pert.apply(model, x)
    for k in range(3):
        S, status = crit.factor(smp.G[k], None, smp.mu[k], smp.torsion[k], G_LOAD)
        assert status == "Solved"

        def feasible(s, k=k):
            # always-feasible SOCP: the total excess of the normal forces over s f*,
            # zero exactly when the capped problem is feasible (independent of GripCriterion)
            lam = cp.Variable(9)
            cons = [smp.G[k] @ lam == -G_LOAD]
            excess = []
            for i in range(3):
                li = lam[3 * i : 3 * i + 3]
                cons.append(cp.norm(li[1:]) <= smp.mu[k, i] * li[0])
                excess.append(cp.pos(li[0] - s * plan.normal_forces[i]))
            pr = cp.Problem(cp.Minimize(cp.sum(cp.hstack(excess))), cons)
            pr.solve(solver="CLARABEL")
            return pr.value <= 1e-7

        lo, hi = 0.5, 5.0
        assert feasible(hi) and not feasible(lo)
        for _ in range(25):
            mid = 0.5 * (lo + hi)
            lo, hi = (lo, mid) if feasible(mid) else (mid, hi)
        assert S == pytest.approx(0.5 * (lo + hi), abs=2e-5)


def test_settle_load_removes_moment_about_contact_line():
    prob = antipodal()
    # contacts on the y axis: the moment about y is unresisted and removed, the rest kept
    g = np.array([0.0, 0.0, -1.0, 0.003, 0.0, 0.0])
    g2, removed, u = settle_load(prob.G, np.array([0, 0, -1.0, 0.003, 0.004, 0]), 1)
    assert np.allclose(g2, g) and removed == pytest.approx(0.004)
    assert np.allclose(np.abs(u), [0, 0, 0, 0, 1, 0], atol=1e-12)
    assert not prob.outside_range(g2)
    assert np.allclose(settle_load(prob.G, g, 0)[0], g)


@pytest.mark.slow
def test_worker_count_does_not_change_result():
    src = (tripod(), G_LOAD)
    kw = dict(
        sigma=0.002,
        rel_halfwidth=0.3,
        max_samples=2000,
        batch_size=50,
        seed=4,
        criteria=("grip",),
        kappas=(1.3,),
    )
    one = robustness(src, workers=1, **kw)
    two = robustness(src, workers=2, **kw)
    assert len(one.samples) == len(two.samples) < 2000
    x1, x2 = one.samples.filter(like="x_"), two.samples.filter(like="x_")
    assert np.array_equal(x1.to_numpy(), x2.to_numpy())  # identical draws
    # factors agree to solver tolerance (a fresh vs an updated Clarabel solver)
    assert np.allclose(one.samples.grip_factor, two.samples.grip_factor, rtol=1e-7)


# ------------------------------------------------------------------ bad input
@pytest.mark.parametrize(
    "kwargs, words",
    [
        ({"sigma": -0.001}, "sigma"),
        ({"criteria": ("grip", "slip")}, "unknown criterion"),
        ({"samples": 0}, "samples"),
        ({"kappas": (0.9,)}, "kappas"),
        ({"method": "linear:x"}, "segments"),
        ({"rel_halfwidth": 2.0}, "rel_halfwidth"),
    ],
)
def test_bad_input(kwargs, words):
    with pytest.raises(InputError, match=words):
        robustness((tripod(), G_LOAD), **kwargs)


def test_bad_sources():
    with pytest.raises(InputError, match="robustness source"):
        robustness(42)
    G = tripod().G
    raw = gf.ForceProblem.from_matrices(G, "hard", 0.6)
    with pytest.raises(InputError, match="contact positions"):
        robustness((raw, G_LOAD))
    with pytest.raises(InputError, match="target"):
        factor_quantile([1.0, 2.0], 1.5)


# ------------------------------------------------------------------ paper scenarios
import graspforce.scenarios as scenarios  # noqa: E402


def test_scenario_follow_jacobian_equals_hand_jacobian_at_moved_point():
    importlib.import_module("graspforce.scenarios")
    sc = scenarios.paper_grasp("tripod", model="hard")
    from graspforce.robustness import model_from_scenario

    model = model_from_scenario(sc, "tripod")
    assert model.can_follow, model.notes
    pert = Perturbation(sigma=0.002, jacobian="follow")
    smp = pert.apply(model, pert.draw(model.n_contacts, batch_rng(0, 0, 0), 2))
    hand, q = sc.hand, sc.q
    for k in range(2):
        for i, (digit, seg) in enumerate(sc.contact_links):
            if digit == "palm":
                continue
            link = hand.segment(digit, seg).link
            T = hand.fingers[digit].frames(hand.digit_q(q, digit))[link]
            p_local = T[:3, :3].T @ (smp.positions[k, i] - T[:3, 3])
            jv = hand.jacobian(q, digit, link, p_local)[:3]
            o = sc.problem.offsets[i]
            assert np.allclose(smp.J[k, o : o + 3], smp.frames[k, i].T @ jv, atol=1e-12)
            # the moved point stays on the object's surface
            assert abs(sc.object.signed_distance(smp.positions[k, i])) < 1e-9


@pytest.mark.parametrize("name", ["tip:hard", "tripod:soft"])
def test_scenario_zero_uncertainty(name):
    res = robustness(name, sigma=0.0, samples=5, kappas=(1.001, 1.5))
    assert len(res.samples) == 5
    assert np.all(res.curves[res.curves.stated].p_f == 0)


def test_cli_robustness(tmp_path):
    from graspforce.cli import main

    out = tmp_path / "rob"
    code = main(["robustness", "tip", "--method", "socp", "--samples", "30", "--out", str(out)])
    assert code == 0
    for f in ("robustness.parquet", "robustness.md", "robustness_pf_socp.png"):
        assert (out / f).exists()
    import pandas as pd

    rows = pd.read_parquet(out / "robustness.parquet")
    assert len(rows) == 30 and {"grip_factor", "replan_factor"} <= set(rows.columns)
    assert main(["robustness", "tip", "--sigma-mm", "-1", "--out", str(out)]) == 2
    assert not math.isnan(rows.grip_factor.iloc[0])

"""gf.LearnedSolver: predictions are never 'optimal' without a certificate; polish is exact."""

from __future__ import annotations

import builtins

import numpy as np
import pytest

import graspforce as gf
from _extras import require
from _random_grasps import random_grasp
from graspforce.errors import InputError, MissingExtraError
from graspforce.solvers.learned import sample_loads

# the real-time kernels compile once per session, before these tests (tests/conftest.py)
pytestmark = pytest.mark.usefixtures("compiled_realtime")


@pytest.fixture(scope="module")
def fitted():
    require("sklearn")  # every test of the fitted network needs scikit-learn
    rg = random_grasp(3, 3, "soft", binding=True)
    center = rg.wrench
    # symmetric torque limits 1.5x the optimum's torques: loads 2x the center are infeasible
    tau = rg.problem.jacobian.T @ gf.solve(rg.problem, center).lam
    lim = 1.5 * np.abs(tau) + 0.01 * np.abs(tau).max()
    rg.problem = rg.problem.with_options(torque_lower=-lim, torque_upper=lim)
    train = sample_loads(center, 0.5 * np.abs(center[:3]).max(), n=300, seed=0)
    ls = gf.LearnedSolver(rg.problem, hidden=(32,), max_iter=300).fit(train)
    return rg, ls, center


def test_fit_labels_with_exact_optimum(fitted):
    rg, ls, center = fitted
    assert ls.n_train + ls.n_dropped == 300 and ls.n_train >= 10
    # the output layer at the exact multipliers reproduces the exact forces (same dual rows)
    rt = gf.RealtimeSolver(rg.problem)
    sol = rt.solve(center)
    assert np.abs(ls.forces(rt.multipliers) - sol.lam).max() <= 1e-8 * np.abs(sol.lam).max()
    # the numpy forward pass is sklearn's predict
    X = sample_loads(center, 1.0, n=5, seed=3)
    raw = ls.model.predict((X - ls._xm) / ls._xs) * ls._ys + ls._ym
    raw[:, ls.realtime.rank :] = np.maximum(raw[:, ls.realtime.rank :], 0.0)
    assert np.allclose(ls.predict_batch(X), raw, rtol=1e-12, atol=1e-12)


def test_polish_reaches_socp(fitted):
    rg, ls, center = fitted
    cold = gf.RealtimeSolver(rg.problem)
    for g in sample_loads(center, 0.3 * np.abs(center[:3]).max(), n=10, seed=7):
        ref = gf.solve(rg.problem, g)
        sol = ls.solve(g)
        assert sol.status == ref.status
        if ref.found:
            assert sol.method == "learned" and sol.info["polished"]
            # socp's interior point stops ~1e-6 short with active torque limits; the objective
            # is within 1e-7 of it and the forces equal the kernel's cold-started optimum
            assert sol.objective <= ref.objective * (1 + 1e-7)
            assert np.abs(sol.lam - ref.lam).max() <= 1e-5 * np.abs(ref.lam).max()
            cold.reset()
            exact = cold.solve(g)
            assert np.abs(sol.lam - exact.lam).max() <= 1e-8 * np.abs(exact.lam).max()


def test_prediction_never_optimal_without_certificate(fitted):
    _rg, ls, center = fitted
    for g in sample_loads(center, 0.3 * np.abs(center[:3]).max(), n=10, seed=8):
        raw = ls.solve(g, polish=False)
        assert not raw.info["polished"]
        if raw.status == "optimal":  # allowed only with the exact check and the certificate
            assert raw.check() and raw.certificate is not None and raw.certificate.holds
        else:
            assert raw.status == "max_iterations" and "not certified" in raw.info["reason"]
        # the raw forces lie in every cone (the output layer projects onto them)
        assert raw.problem.cone_margins(raw.lam).min() >= -1e-9 * np.abs(raw.lam).max()


def test_certificate_accepts_exact_multipliers(fitted):
    """The predict-only certificate says optimal when the prediction is the true dual."""
    rg, ls, center = fitted
    rt = gf.RealtimeSolver(rg.problem)
    rt.solve(center)
    sol = ls._certify(center, ls.forces(rt.multipliers), rt.multipliers, 0.0)
    assert sol.status == "optimal"
    bad = rt.multipliers * 1.01
    assert ls._certify(center, ls.forces(bad), bad, 0.0).status == "max_iterations"


def test_infeasible_loads_are_not_optimal(fitted):
    rg, ls, center = fitted
    g = 5 * center  # beyond the torque limits
    assert gf.solve(rg.problem, g).status == "infeasible"
    assert ls.solve(g).status == "infeasible"
    assert ls.solve(g, polish=False).status != "optimal"


def test_bad_input_and_missing_extra(fitted, monkeypatch):
    rg, ls, _ = fitted
    with pytest.raises(InputError):
        gf.LearnedSolver(rg.problem).predict(np.zeros(6))  # not fitted
    with pytest.raises(InputError):
        ls.solve([1.0, 2.0])
    with pytest.raises(InputError):
        gf.LearnedSolver(rg.problem).fit(np.zeros((5, 5)))
    real_import = builtins.__import__

    def no_sklearn(name, *args, **kwargs):
        if name.startswith("sklearn"):
            raise ImportError("no sklearn")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_sklearn)
    with pytest.raises(MissingExtraError, match=r"graspforce\[learn\]"):
        gf.LearnedSolver(rg.problem)


def test_warm_start_hook_checks_shape():
    rg = random_grasp(0, 2, "hard")
    rt = gf.RealtimeSolver(rg.problem)
    with pytest.raises(InputError):
        rt.warm_start(np.zeros(99))
    sol = rt.solve(rg.wrench)
    w = rt.multipliers
    rt.warm_start(w)
    again = rt.solve(rg.wrench)
    assert again.found and again.iterations <= 1
    assert np.allclose(again.lam, sol.lam)

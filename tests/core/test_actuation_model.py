"""Actuation: J^T lambda = A u + C eta + tau_0 reduced to rows on lambda."""

from __future__ import annotations

import numpy as np
import pytest

from graspforce.core.actuation import Actuation
from graspforce.errors import DimensionError, InputError


def _random_case(rng, k, p, r):
    A = rng.normal(size=(k, p))
    C = rng.normal(size=(k, r))
    tau0 = rng.normal(size=k)
    J = rng.normal(size=(3 * 4, k))
    return A, C, tau0, J


@pytest.mark.parametrize("k,p,r", [(4, 4, 0), (5, 3, 1), (6, 2, 0), (3, 1, 2)])
def test_rows_hold_exactly_when_the_mechanism_makes_the_torques(k, p, r):
    rng = np.random.default_rng(k * 100 + p * 10 + r)
    A, C, tau0, J = _random_case(rng, k, p, r)
    act = Actuation(A, -np.ones(p), np.ones(p), couplings=C, offset=tau0)
    # torques the mechanism makes: tau = A u + C eta + tau0 with u inside the box
    u = rng.uniform(-0.9, 0.9, p)
    eta = rng.normal(size=r)
    tau = A @ u + C @ eta + tau0
    lam = np.linalg.lstsq(J.T, tau, rcond=None)[0]  # J^T lam = tau (J^T has full row rank)
    Ju, lo, hi = act.limit_rows(J)
    JN, b, b_hi = act.equality_rows(J)
    np.testing.assert_array_equal(b, b_hi)  # exact rows: lower == upper
    np.testing.assert_allclose(Ju.T @ lam - (lo + hi) / 2, u, atol=1e-9)
    np.testing.assert_allclose(JN.T @ lam, b, atol=1e-9)
    np.testing.assert_allclose(act.actuator_forces(tau), u, atol=1e-10)
    np.testing.assert_allclose(act.coupling_forces(tau), eta, atol=1e-10)
    assert act.n_unreachable == k - p - r
    # a torque off range(M) + tau0 breaks the equality rows (when there are any)
    if k > p + r:
        off = tau + act._unreachable[:, 0]
        lam2 = np.linalg.lstsq(J.T, off, rcond=None)[0]
        assert np.abs(JN.T @ lam2 - b).max() > 0.5
        # with a tolerance: one row per reached joint, lam inside, lam2 outside a small one
        loose = Actuation(A, -np.ones(p), np.ones(p), couplings=C, offset=tau0, tolerance=0.1)
        JP, lo_t, hi_t = loose.equality_rows(J)
        assert JP.shape[1] == k
        np.testing.assert_allclose(hi_t - lo_t, 0.2, rtol=1e-12)
        assert np.all((lo_t <= JP.T @ lam) & (JP.T @ lam <= hi_t))
        assert not np.all((lo_t <= JP.T @ lam2) & (JP.T @ lam2 <= hi_t))


def test_fully_actuated_is_the_torque_limits():
    act = Actuation.fully_actuated([-1.0, -2.0], [3.0, np.inf])
    J = np.arange(12.0).reshape(6, 2)
    Ju, lo, hi = act.limit_rows(J)
    np.testing.assert_allclose(Ju, J)
    np.testing.assert_array_equal(lo, [-1.0, -2.0])
    np.testing.assert_array_equal(hi, [3.0, np.inf])
    assert act.equality_rows(J)[0].shape == (6, 0)


def test_arrays_are_read_only():
    act = Actuation(np.eye(2), [-1, -1], [1, 1])
    with pytest.raises(ValueError):
        act.matrix[0, 0] = 2.0


@pytest.mark.parametrize(
    "args,match",
    [
        ((np.eye(2), [1, -1], [0, 1]), "must not exceed"),
        ((np.eye(2), [np.inf, -1], [np.inf, 1]), "cannot be"),
        ((np.ones((2, 2)), [-1, -1], [1, 1]), "dependent"),
        ((np.ones((2, 3)), [-1] * 3, [1] * 3), "redundant"),
        ((np.eye(2), [np.nan, -1], [1, 1]), "actuator lower"),
    ],
)
def test_bad_actuation_is_refused_with_a_reason(args, match):
    with pytest.raises(InputError, match=match):
        Actuation(*args)


def test_jacobian_of_the_wrong_width_is_refused():
    act = Actuation(np.eye(3), [-1] * 3, [1] * 3)
    with pytest.raises(DimensionError, match="3 joint rows"):
        act.limit_rows(np.ones((6, 2)))


def test_columns_of_very_different_units_are_not_dependent():
    # a tendon's moment arm [m] beside a motor's gear ratio: 1e-6 next to 1e6 is a unit choice
    A = np.diag([1e-6, 1e6])
    act = Actuation(A, [-1, -1], [1, 1])
    tau = np.array([3e-6, 5e6])
    np.testing.assert_allclose(act.actuator_forces(tau), [3.0, 5.0], rtol=1e-12)
    with pytest.raises(InputError, match="zero column"):
        Actuation(np.array([[1.0, 0.0], [0.0, 0.0], [0.0, 0.0]]), [-1, -1], [1, 1])

"""The compiled code's one Cholesky (graspforce.solvers._cholesky) against numpy: the factor
that keeps 1 / L_jj on its diagonal, its solve and the inverse of the factor.

The real-time kernel, its batch set-up and the nonlinear method's interior-point loop all
factor with it, so each property here holds for all three.
"""

from __future__ import annotations

import numpy as np
import pytest

from graspforce.solvers import _cholesky as C


def _spd(n: int, pad: int, seed: int) -> np.ndarray:
    """A symmetric positive definite n x n block in a larger zero buffer (the callers'
    buffers are larger than the block they factor)."""
    rng = np.random.default_rng(seed)
    M = rng.normal(size=(n, n))
    H = np.zeros((n + pad, n + pad))
    H[:n, :n] = M @ M.T + 0.1 * np.eye(n)
    return H


def _factor_of(H: np.ndarray, n: int) -> np.ndarray:
    """L from the factor's storage (1 / L_jj on the diagonal)."""
    return np.tril(H[:n, :n], -1) + np.diag(1.0 / np.diag(H[:n, :n]))


@pytest.mark.parametrize("n", [1, 2, 5, 13, 40])
def test_factor_and_resolve_solve_what_numpy_solves(n):
    H = _spd(n, 3, n)
    want_matrix = H[:n, :n] + 1e-3 * np.eye(n)
    upper = np.triu(H, 1).copy()
    rhs = np.random.default_rng(n + 100).normal(size=n + 3)
    out = np.zeros(n + 3)
    assert C.factor(H, n, 1e-3)
    C.resolve(H, n, rhs, out)
    want = np.linalg.solve(want_matrix, rhs[:n])
    np.testing.assert_allclose(out[:n], want, rtol=1e-9, atol=1e-12 * np.abs(want).max())
    assert not out[n:].any()  # nothing written beyond the block
    L = _factor_of(H, n)
    np.testing.assert_allclose(L @ L.T, want_matrix, rtol=1e-10, atol=1e-12)
    np.testing.assert_array_equal(np.triu(H, 1), upper)  # the upper triangle untouched


def test_resolve_may_overwrite_its_right_hand_side():
    n = 7
    H = _spd(n, 0, 1)
    want = np.linalg.solve(H, np.arange(1.0, n + 1))
    v = np.arange(1.0, n + 1)
    assert C.solve(H, n, 0.0, v, v)
    np.testing.assert_allclose(v, want, rtol=1e-10)


@pytest.mark.parametrize("n", [1, 3, 6])
def test_factor_inverse_is_the_inverse_of_the_factor(n):
    H = _spd(n, 2, 10 + n)
    assert C.factor(H, n, 0.0)
    Li = np.full((n + 2, n + 2), 7.0)  # stale values above the diagonal must be cleared
    C.factor_inverse(H, n, Li)
    np.testing.assert_array_equal(np.triu(Li[:n, :n], 1), 0.0)
    np.testing.assert_allclose(Li[:n, :n] @ _factor_of(H, n), np.eye(n), atol=1e-12)


@pytest.mark.parametrize(
    "H", [[[1.0, 2.0], [2.0, 1.0]], [[0.0, 0.0], [0.0, 1.0]], [[np.nan, 0.0], [0.0, 1.0]]]
)
def test_factor_refuses_what_is_not_positive_definite(H):
    assert not C.factor(np.array(H), 2, 0.0)


@pytest.mark.parametrize("n", [1, 5, 40])
def test_factor_numpy_gives_the_compiled_factors_storage(n):
    """The LAPACK twin (interpreted runs of the nonlinear loop) writes what factor writes."""
    H = _spd(n, 3, 20 + n)
    H[:n, :n][np.triu_indices(n, 1)] = 5.0  # the upper triangle must be left alone
    want = H.copy()
    assert C.factor(want, n, 1e-3)
    got = H.copy()
    assert C.factor_numpy(got, n, 1e-3)
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize(
    "H", [[[1.0, 2.0], [2.0, 1.0]], [[0.0, 0.0], [0.0, 1.0]], [[np.nan, 0.0], [0.0, 1.0]]]
)
def test_factor_numpy_refuses_what_factor_refuses(H):
    assert not C.factor_numpy(np.array(H), 2, 0.0)

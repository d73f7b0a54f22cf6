"""DH chains: forward kinematics and Jacobians against finite differences."""

import numpy as np
import pytest

from graspforce.errors import DimensionError, InputError
from graspforce.hand import DHChain, DHJoint, default_hand, dh_transform

HAND = default_hand()


def _vee(m):
    return np.array([m[2, 1], m[0, 2], m[1, 0]])


def test_dh_transform_is_rigid_and_matches_definition():
    t = dh_transform(0.3, 0.02, 0.05, -0.7)
    r = t[:3, :3]
    assert np.allclose(r.T @ r, np.eye(3))
    assert np.isclose(np.linalg.det(r), 1.0)
    # Rz(theta) Tz(d) Tx(a) Rx(alpha): origin at (a cos th, a sin th, d)
    assert np.allclose(t[:3, 3], [0.05 * np.cos(0.3), 0.05 * np.sin(0.3), 0.02])


def test_planar_two_link_closed_form():
    chain = DHChain([DHJoint("j1", a=0.3), DHJoint("j2", a=0.2)])
    q = np.array([0.4, -0.9])
    tip = chain.point(q, 2)
    assert np.allclose(tip[:2], [0.3 * np.cos(0.4) + 0.2 * np.cos(-0.5),
                                 0.3 * np.sin(0.4) + 0.2 * np.sin(-0.5)])  # fmt: skip
    jac = chain.jacobian(q, 2)
    assert np.allclose(jac[3:], [[0, 0], [0, 0], [1, 1]])


@pytest.mark.parametrize("digit", list(HAND.fingers))
def test_jacobian_matches_finite_differences(digit):
    chain = HAND.fingers[digit]
    rng = np.random.default_rng(abs(hash(digit)) % 2**32)
    h = 1e-6
    for _ in range(5):
        q = rng.uniform(chain.lower, chain.upper)
        for link in range(chain.dof + 1):
            p = rng.normal(scale=0.01, size=3)
            jac = chain.jacobian(q, link, p)
            rot = chain.frames(q)[link][:3, :3]
            for j in range(chain.dof):
                e = np.zeros(chain.dof)
                e[j] = h
                dv = (chain.point(q + e, link, p) - chain.point(q - e, link, p)) / (2 * h)
                assert np.allclose(jac[:3, j], dv, atol=1e-7), (digit, link, j)
                dr = (chain.frames(q + e)[link][:3, :3] - chain.frames(q - e)[link][:3, :3]) / (
                    2 * h
                )
                w = _vee(dr @ rot.T)
                assert np.allclose(jac[3:, j], w, atol=1e-7), (digit, link, j)


def test_hand_jacobian_places_digit_columns():
    q = HAND.neutral()
    jac = HAND.jacobian(q, "ring", 5, [0.0, 0.01, 0.0])
    sl = HAND.slices["ring"]
    assert jac.shape == (6, 25)
    assert np.all(jac[:, : sl.start] == 0) and np.all(jac[:, sl.stop :] == 0)
    assert np.any(jac[:, sl] != 0)


def test_limits_and_bad_input():
    chain = HAND.fingers["index"]
    assert chain.within_limits(np.zeros(4) + 0.1)
    assert not chain.within_limits(np.array([0.0, -0.5, 0.0, 0.0]))
    with pytest.raises(DimensionError):
        chain.frames(np.zeros(3))
    with pytest.raises(InputError):
        chain.frames([0.0, np.nan, 0.0, 0.0])
    with pytest.raises(InputError):
        chain.point(np.zeros(4), 7)
    with pytest.raises(InputError):
        DHJoint("bad", lower=1.0, upper=0.0)
    with pytest.raises(InputError):
        DHChain([DHJoint("j")], base=np.diag([1.0, 1.0, -1.0, 1.0]))

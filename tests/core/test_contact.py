"""Contacts, frames and cones: closed forms and properties."""

import math

import numpy as np
import pytest

import graspforce as gf
from _extras import given, settings, st  # hypothesis's, or stand-ins that skip
from graspforce.core.contact import (
    cone_margin,
    contact_frame,
    lmi_block,
    polyhedral_edges,
    polyhedral_faces,
)
from graspforce.errors import InputError

vec3 = st.lists(st.floats(-10, 10, allow_nan=False), min_size=3, max_size=3).filter(
    lambda v: np.linalg.norm(v) > 1e-3
)


@given(vec3)
def test_frame_orthonormal_right_handed(n):
    R = contact_frame(np.array(n))
    assert np.allclose(R.T @ R, np.eye(3), atol=1e-12)
    assert np.isclose(np.linalg.det(R), 1.0)
    assert np.allclose(R[:, 0], np.array(n) / np.linalg.norm(n))
    # t x o = n
    assert np.allclose(np.cross(R[:, 1], R[:, 2]), R[:, 0])


def test_frame_rule_is_documented_and_deterministic():
    R = contact_frame(np.array([0.0, 0.0, 2.0]))
    # least aligned axis with z is x (lowest index on ties) -> t = x, o = z x x = y
    assert np.allclose(R, np.column_stack([[0, 0, 1], [1, 0, 0], [0, 1, 0]]))


def test_given_tangent_is_projected():
    R = contact_frame(np.array([0.0, 0.0, 1.0]), np.array([1.0, 1.0, 5.0]))
    assert np.allclose(R[:, 1], np.array([1.0, 1.0, 0.0]) / math.sqrt(2))


@settings(max_examples=60)
@given(
    vec3,
    st.floats(0, 2 * math.pi),
    st.floats(0.1, 2.0),
    st.floats(0.001, 0.02),
    st.lists(st.floats(-5, 5), min_size=4, max_size=4),
)
def test_margin_invariant_to_tangent_rotation(n, angle, mu, mu_t, f):
    """The same physical force has the same margin whichever tangent the frame uses."""
    c1 = gf.Contact([0, 0, 0], n, mu, model="soft", torsion=mu_t)
    R1 = c1.frame
    t2 = math.cos(angle) * R1[:, 1] + math.sin(angle) * R1[:, 2]
    c2 = gf.Contact([0, 0, 0], n, mu, model="soft", torsion=mu_t, tangent=t2)
    force_world = R1 @ np.array(f[:3])
    f2 = c2.frame.T @ force_world
    lam1 = np.array(f)
    lam2 = np.array([*f2, f[3]])
    assert math.isclose(cone_margin(lam1, mu, mu_t), cone_margin(lam2, mu, mu_t), abs_tol=1e-9)
    assert math.isclose(cone_margin(lam1[:3], mu), cone_margin(lam2[:3], mu), abs_tol=1e-9)


def test_margins_closed_form():
    assert math.isclose(cone_margin(np.array([1.0, 0.3, 0.4]), 0.6), 0.6 - 0.5)
    # soft: sqrt((0.09+0.16)/0.25 + (0.001/0.005)^2) = sqrt(1 + 0.04)
    assert math.isclose(
        cone_margin(np.array([2.0, 0.3, 0.4, 0.001]), 0.5, 0.005), 2.0 - math.sqrt(1.04)
    )


@settings(max_examples=300)
@given(
    st.lists(st.floats(-3, 3), min_size=4, max_size=4), st.floats(0.2, 2), st.floats(0.002, 0.02)
)
def test_lmi_block_psd_iff_inside(f, mu, mu_t):
    # scale the tangential parts by mu and the torsion by mu_t so that about half the draws
    # are inside each cone (unscaled, a soft force would almost never be)
    f = [f[0], mu * f[1] / 3, mu * f[2] / 3, mu_t * f[3] / 3]
    for lam in (np.array(f[:3]), np.array(f)):
        margin = cone_margin(lam, mu, mu_t)
        eig = np.linalg.eigvalsh(lmi_block(lam, mu, mu_t)).min()
        if margin > 1e-9:
            assert eig >= -1e-12
        if margin < -1e-6:
            assert eig < 0


@pytest.mark.parametrize("ns", [3, 4, 10, 20])
def test_hard_polyhedral_edges_on_cone_and_faces_agree(ns):
    T = polyhedral_edges(ns, 0.6)
    F = polyhedral_faces(ns, 0.6)
    assert T.shape == (3, ns) and F.shape == (ns, 3)
    for col in T.T:
        assert abs(cone_margin(col, 0.6)) < 1e-12  # edges on the exact surface
    assert np.all(F @ T >= -1e-12)  # every edge satisfies every face
    # each face is tight on exactly two edges
    assert np.all(np.sum(np.abs(F @ T) < 1e-12, axis=1) == 2)
    rng = np.random.default_rng(0)
    for _ in range(200):  # span-form points are inside the face form and the exact cone
        lam = T @ rng.random(ns)
        assert np.all(F @ lam >= -1e-12) and cone_margin(lam, 0.6) >= -1e-12


@pytest.mark.parametrize("ns", [4, 8, 20])
def test_soft_polyhedral_inner(ns):
    T = polyhedral_edges(ns, 0.8, 0.005, model="soft")
    F = polyhedral_faces(ns, 0.8, 0.005, model="soft")
    assert T.shape == (4, ns)
    assert np.all(F @ T >= -1e-10)
    rng = np.random.default_rng(1)
    inside = 0
    for _ in range(300):  # face-form points lie inside the exact cone
        u = rng.normal(size=3)
        u *= rng.uniform(0, 1.2) / np.linalg.norm(u)  # about half inside the unit ball
        lam = np.array([1.0, 0.8 * u[0], 0.8 * u[1], 0.005 * u[2]])
        if np.all(F @ lam >= 0):
            inside += 1
            assert cone_margin(lam, 0.8, 0.005) >= -1e-12
    assert inside > 30  # the check above really ran
    for sigma in rng.random((100, ns)):  # span-form points satisfy the face form
        assert np.all(F @ (T @ sigma) >= -1e-10)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"position": [0, 0, np.nan], "normal": [0, 0, 1], "mu": 0.5}, "finite"),
        ({"position": [0, 0, 0], "normal": [0, 0, 0], "mu": 0.5}, "non-zero"),
        ({"position": [0, 0, 0], "normal": [0, 0, 1], "mu": 0.0}, "> 0"),
        ({"position": [0, 0, 0], "normal": [0, 0, 1], "mu": -1}, "> 0"),
        ({"position": [0, 0, 0], "normal": [0, 0, 1], "mu": 0.5, "model": "soft"}, "torsion"),
        ({"position": [0, 0], "normal": [0, 0, 1], "mu": 0.5}, "length 3"),
        ({"position": [0, 0, 0], "normal": [0, 0, 1], "mu": 0.5, "model": "sticky"}, "hard"),
        ({"position": [0, 0, 0], "normal": [0, 0, 1], "mu": 0.5, "tangent": [0, 0, 2]}, "parallel"),
    ],
)
def test_contact_bad_input(kwargs, match):
    with pytest.raises(gf.GraspForceError, match=match) as err:
        gf.Contact(**kwargs)
    assert isinstance(err.value, ValueError)


def test_bad_segments():
    with pytest.raises(InputError, match="segments"):
        polyhedral_edges(2, 0.5)
    with pytest.raises(InputError, match="segments"):
        polyhedral_faces(3, 0.5, 0.01, model="soft")

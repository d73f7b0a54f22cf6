"""Grasp stiffness and controllable internal forces against a hand-derived pinch."""

from __future__ import annotations

import numpy as np
import pytest

import graspforce as gf
from graspforce.analysis.compliance import (
    compliance,
    contact_stiffness,
    controllable_internal_forces,
    grasp_stiffness,
)
from graspforce.errors import InputError

D, KN, KT, KQ = 0.02, 2000.0, 800.0, 500.0


def _pinch(joints=2):
    """Contacts at y = -/+D, normals +/-y; finger i is one prismatic joint along its normal
    (J column i = contact i's l_n row), so tau_i = l_n,i."""
    cs = [gf.Contact([0, -D, 0], [0, 1, 0], 0.5), gf.Contact([0, D, 0], [0, -1, 0], 0.5)]
    J = np.zeros((6, joints))
    J[0, 0] = 1.0
    J[3, joints - 1] = 1.0
    return gf.ForceProblem(gf.Grasp(cs), jacobian=J)


def test_pinch_stiffness_by_hand():
    """Springs in series along the normals: k_s = k_n k_q / (k_n + k_q); translations
    along y load the normals, along x and z the tangents; rotations about x and z the
    tangents at lever arm D; no stiffness about the line through the contacts (y)."""
    p = _pinch()
    KG = grasp_stiffness(p, contact_stiffness(p, KN, KT), KQ)
    ks = KN * KQ / (KN + KQ)
    expected = np.diag([2 * KT, 2 * ks, 2 * KT, 2 * KT * D**2, 0.0, 2 * KT * D**2])
    assert np.allclose(KG, expected, rtol=1e-12, atol=1e-9)


def test_pinch_controllable_squeeze():
    p = _pinch()
    c = compliance(p, contact_stiffness(p, KN, KT), KQ)
    squeeze = np.array([1, 0, 0, 1, 0, 0]) / np.sqrt(2)
    assert c.controllable.shape == (6, 1) and c.internal.shape == (6, 1)
    assert abs(c.controllable[:, 0] @ squeeze) == pytest.approx(1.0, rel=1e-12)
    ks = KN * KQ / (KN + KQ)
    # both fingers in by 1 mm: each normal force grows by k_s * 1 mm; opposite motions
    # move the object and change no force
    assert np.allclose(c.P @ [1e-3, 1e-3], ks * 1e-3 * np.sqrt(2) * squeeze)
    assert np.allclose(c.P @ [1e-3, -1e-3], 0.0, atol=1e-12)
    assert np.allclose(p.G @ c.P, 0.0, atol=1e-9)  # internal forces only


def _three_contacts(rng, angles, tilt) -> gf.Grasp:
    """Three hard contacts on a 30 mm sphere at the given azimuths [rad], each tilted out of
    the plane by tilt x a normal draw, normals inward, mu 0.8."""
    cs = []
    for a in angles:
        u = np.array([np.cos(a), np.sin(a), tilt * rng.normal()])
        u /= np.linalg.norm(u)
        cs.append(gf.Contact(0.03 * u, -u, 0.8))
    return gf.Grasp(cs)


def test_fewer_joints_control_fewer_internal_forces():
    """Three hard contacts: null(G) is 3-dimensional; one joint per finger pushing along the
    normal controls a 3-dim subspace only if independent; two joints control at most 2."""
    rng = np.random.default_rng(0)
    grasp = _three_contacts(rng, (0.0, 2.1, 4.2), 0.1)
    J = rng.normal(scale=0.03, size=(9, 2))
    p = gf.ForceProblem(grasp, jacobian=J)
    E = controllable_internal_forces(p, 1000.0, 2.0)
    assert p.null_space.shape[1] == 3 and E.shape[1] == 2
    # the controllable subspace lies inside null(G)
    assert np.allclose(p.G @ E, 0.0, atol=1e-9)


def test_bad_input():
    p = _pinch()
    with pytest.raises(InputError):
        compliance(p, -1.0, KQ)
    with pytest.raises(InputError):
        compliance(p, KN, np.array([[1.0, 2.0], [2.0, 1.0]]))  # not positive definite
    with pytest.raises(InputError):
        compliance(gf.ForceProblem(p.grasp), KN, KQ)  # no Jacobian


def test_indeterminate_squeeze_by_hand():
    """The pinch's one internal force is the squeeze (l_n1 = l_n2).  One prismatic joint per
    finger along its normal feels it (tau_i = l_n,i): determinate.  A jaw whose one joint
    slides along x (both contacts' tangent rows) does not: D is the squeeze itself.  Two
    normal joints driven by one actuator on their difference, their sum a rigid coupling:
    the squeeze loads only the coupling, D the squeeze again."""
    from graspforce.analysis import indeterminate_contacts, indeterminate_forces

    assert indeterminate_forces(_pinch()).shape == (6, 0)
    cs = _pinch().grasp.contacts
    jaw = np.zeros((6, 1))
    jaw[1, 0] = jaw[4, 0] = 1.0  # contact frames: rows (n, t, o); t along x here
    for c in cs:
        assert np.allclose(c.frame[:, 1], [1, 0, 0]) or np.allclose(c.frame[:, 1], [-1, 0, 0])
    jaw[4, 0] = cs[0].frame[0, 1] * cs[1].frame[0, 1]  # the same world direction x
    squeeze = np.array([1, 0, 0, 1, 0, 0]) / np.sqrt(2)
    for problem in (
        gf.ForceProblem(gf.Grasp(cs), jacobian=jaw),
        gf.ForceProblem(
            gf.Grasp(cs),
            jacobian=np.eye(6)[:, [0, 3]],
            actuation=gf.Actuation([[1.0], [-1.0]], [-5], [5], couplings=[[1.0], [1.0]]),
        ),
    ):
        D = indeterminate_forces(problem)
        assert D.shape == (6, 1)
        assert np.allclose(np.abs(D[:, 0]), squeeze, atol=1e-12)
        assert indeterminate_contacts(problem, D) == [0, 1]


def test_indeterminate_needs_a_jacobian():
    from graspforce.analysis import indeterminate_forces

    with pytest.raises(InputError, match="Jacobian"):
        indeterminate_forces(gf.ForceProblem(_pinch().grasp))


def test_rigid_couplings_are_the_limit_of_a_stiff_coupling_spring():
    """A rigid coupling C^T delta q = 0 (free force eta) is the limit of a joint spring
    kappa C C^T as kappa grows: the same contact and grasp stiffness and the same
    controllable internal forces, to 1e-6 at kappa = 1e9 x K_q."""
    rng = np.random.default_rng(3)
    grasp = _three_contacts(rng, (0.0, 2.0, 4.1), 0.2)
    k = 6
    J = rng.normal(scale=0.03, size=(9, k))
    A = rng.normal(size=(k, 3))
    C = rng.normal(size=(k, 1))
    Kq = np.diag(rng.uniform(1.0, 10.0, k))
    Ks = contact_stiffness(gf.ForceProblem(grasp, jacobian=J), 2000.0, 800.0)
    coupled = gf.ForceProblem(
        grasp, jacobian=J, actuation=gf.Actuation(A, -np.ones(3), np.ones(3), couplings=C)
    )
    springy = gf.ForceProblem(grasp, jacobian=J, actuation=gf.Actuation(A, -np.ones(3), np.ones(3)))
    rigid = compliance(coupled, Ks, Kq)
    stiff = compliance(springy, Ks, Kq + 1e9 * 10.0 * C @ C.T)
    np.testing.assert_allclose(rigid.contact, stiff.contact, rtol=1e-6, atol=1e-6 * KN)
    np.testing.assert_allclose(rigid.grasp, stiff.grasp, rtol=1e-6, atol=1e-6 * KN)
    proj = [E @ E.T for E in (rigid.controllable, stiff.controllable)]
    assert rigid.controllable.shape == stiff.controllable.shape
    np.testing.assert_allclose(proj[0], proj[1], atol=1e-6)
    # the coupling matters: without it (or its spring) the stiffness is another
    free = compliance(springy, Ks, Kq)
    assert np.abs(free.contact - rigid.contact).max() > 1e-3 * np.abs(rigid.contact).max()
    # a reference motion along the coupling's forbidden direction changes no force
    forbidden = np.linalg.solve(Kq, C[:, 0])  # K_q^-1 C: Pi removes it entirely
    np.testing.assert_allclose(rigid.P @ forbidden, 0.0, atol=1e-9)

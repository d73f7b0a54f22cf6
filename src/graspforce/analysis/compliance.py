"""Grasp compliance: stiffness of the grasped object and the internal forces the joints control.

Linearised quasi-static model of Bicchi (1994), Prattichizzo, Malvezzi, Gabiccini & Bicchi
(2012, "On the manipulability ellipsoids of underactuated robotic hands with compliance",
Robot. Auton. Syst. 60:337-346), as SynGrasp implements it (``SGquasistatic``,
``SGgraspStiffness``; Malvezzi et al. 2015, IEEE RAM 22(4):70-81).  Around a grasp, with
contact-frame quantities stacked like lambda:

    delta lambda = K_c (J delta q_r - G^T delta u)          (contact forces [N, N m])
    K_c = (K_s^-1 + J K_q^-1 J^T)^-1                          (contact and joint springs in series)

with J (m, k) the hand Jacobian in contact frames (delta q_r joint reference motions [rad]),
G^T (m, 6) mapping an object twist delta u = [delta x [m]; delta theta [rad]] about the
grasp centre to contact displacements, K_s the contact stiffness and K_q the joint stiffness.

* Grasp stiffness (joint references fixed): the object wrench for a displacement delta u is
  -K_G delta u with  K_G = G K_c G^T  (6, 6) [N/m, N, N m/rad blocks].
* Controllable internal forces (the object in equilibrium, G delta lambda = 0): solving for
  delta u gives delta lambda = P delta q_r,

      P = (I - K_c G^T (G K_c G^T)^+ G) K_c J                 (m, k)

  and range(P) (inside null(G)) is the subspace of internal forces the joints can change;
  the full null space of G is generally larger (``controllable_internal_forces``).  With an
  actuation (:class:`graspforce.Actuation`, tau = A u + tau_0) the actuators move the joint
  references by delta q_r = K_q^-1 A delta u, and the controllable internal forces are
  range(P K_q^-1 A): fewer for an underactuated hand (SynGrasp: P S for synergies S).
* Rigid couplings (the actuation's C, k x r: fixed tendons, joint equalities) hold
  C^T delta q = 0 with free forces delta eta.  The joint balance J^T delta lambda =
  K_q (delta q_r - delta q) + C delta eta then gives delta q = Pi delta q_r - S J^T delta
  lambda with

      W = (C^T K_q^-1 C)^-1,   Pi = I - K_q^-1 C W C^T,   S = K_q^-1 - K_q^-1 C W C^T K_q^-1,

  so every formula above holds with J K_q^-1 J^T -> J S J^T (the joints' compliance on the
  motions the couplings allow) and J -> J Pi in P (the part of a reference motion the
  couplings let through).  Without couplings W is empty, Pi = I and S = K_q^-1.

Parametrisation of the stiffnesses (:func:`contact_stiffness`): per contact a normal k_n
[N/m], a tangential k_t [N/m] (both tangent axes) and, for soft contacts, a torsional
k_m [N m/rad], diagonal in the contact frame; joint stiffness k_q [N m/rad] per joint
(diagonal).  Full matrices can be passed instead.

Static indeterminacy (:func:`indeterminate_forces`): the contact forces lambda a hand can
command are fixed by its controls only up to the internal forces no control row sees,

    D = null(G) ∩ null(R_c^T),

with R_c the rows the controls fix (:class:`graspforce.core.actuation.LimitRows`): with an
actuation its actuator rows J_u and the mechanism's equality rows J_N (a force in D changes
neither u nor the unreachable torques, only the free coupling forces eta); without one, the
joint rows J (the joints are the actuators).  A direction of D is a self-balanced force
pattern that loads no actuator (two palm contacts squeezing against each other through the
wrist, a finger pressing along its own links): which multiple of it the hand actually
applies is decided by the compliance of contacts and links, not by the plan.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..core.checks import check_matrix
from ..core.problem import ForceProblem
from ..core.tolerances import RANK_RTOL
from ..errors import InputError

__all__ = [
    "Compliance",
    "compliance",
    "contact_stiffness",
    "controllable_internal_forces",
    "grasp_stiffness",
    "indeterminate_contacts",
    "indeterminate_forces",
]


def _per(name: str, value: ArrayLike, n: int) -> np.ndarray:
    arr = np.full(n, float(value)) if np.ndim(value) == 0 else np.asarray(value, dtype=float)
    if arr.shape != (n,) or not np.all(np.isfinite(arr)) or np.any(arr <= 0):
        raise InputError(f"{name} must be a finite number > 0 or one per item ({n}), got {value!r}")
    return arr


def contact_stiffness(
    problem: ForceProblem,
    k_n: ArrayLike,
    k_t: ArrayLike | None = None,
    k_m: ArrayLike | None = None,
) -> np.ndarray:
    """K_s (m, m), diagonal: (k_n, k_t, k_t[, k_m]) per contact [N/m, N/m, N m/rad];
    k_t defaults to k_n, k_m (soft contacts) to k_t * mu_t^2 (a stiffness of the torsional
    friction patch of the same size as the tangential one)."""
    nc = problem.n_contacts
    kn = _per("k_n [N/m]", k_n, nc)
    kt = kn.copy() if k_t is None else _per("k_t [N/m]", k_t, nc)
    mut = np.where(np.isnan(problem.torsion_given), 0.0, problem.torsion_given)
    km = kt * mut**2 if k_m is None else _per("k_m [N m/rad]", k_m, nc)
    d = []
    for i, md in enumerate(problem.models):
        d += [kn[i], kt[i], kt[i]] + ([km[i]] if md.soft else [])
    return np.diag(d)


def _matrix(name: str, value: ArrayLike, n: int, diagonal_name: str) -> np.ndarray:
    if np.ndim(value) == 2:
        M = check_matrix(name, value, (n, n))
        if not np.allclose(M, M.T) or np.linalg.eigvalsh(0.5 * (M + M.T)).min() <= 0:
            raise InputError(f"{name} must be symmetric positive definite")
        return M
    return np.diag(_per(diagonal_name, value, n))


@dataclass(frozen=True)
class Compliance:
    """K_c (m, m), K_G (6, 6), P (m, k), ``controllable`` (m, r) orthonormal basis of
    range(P), ``internal`` (m, m - rank G) orthonormal basis of null(G)."""

    contact: np.ndarray
    grasp: np.ndarray
    P: np.ndarray
    controllable: np.ndarray
    internal: np.ndarray


def compliance(problem: ForceProblem, contact: ArrayLike, joint: ArrayLike) -> Compliance:
    """The model of the module docstring.  ``contact``: K_s (m, m) or a k_n scalar / per
    contact (then k_t = k_n); ``joint``: K_q (k, k) or k_q scalar / per joint [N m/rad]."""
    p = problem
    if p.jacobian is None:
        raise InputError("compliance needs the hand Jacobian (ForceProblem(jacobian=...))")
    J = p.jacobian
    m, k = J.shape
    Ks = (
        check_matrix("contact stiffness K_s", contact, (m, m))
        if np.ndim(contact) == 2
        else contact_stiffness(p, contact)
    )
    Kq = _matrix("joint stiffness K_q", joint, k, "k_q [N m/rad]")
    Pi, S = _coupled(p, Kq)
    Kc = np.linalg.inv(np.linalg.inv(Ks) + J @ S @ J.T)
    Kc = 0.5 * (Kc + Kc.T)
    G = p.G
    KG = G @ Kc @ G.T
    P = (np.eye(m) - Kc @ G.T @ np.linalg.pinv(KG, rcond=1e-10, hermitian=True) @ G) @ Kc @ J @ Pi
    return Compliance(Kc, 0.5 * (KG + KG.T), P, _range(_commanded(p, P, Kq)), p.null_space.copy())


def _coupled(p: ForceProblem, Kq: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(Pi (k, k), S (k, k)) of the module docstring for the actuation's rigid couplings C:
    the reference motions they let through and the joints' compliance on the motions they
    allow (Pi = I, S = K_q^-1 without couplings)."""
    k = Kq.shape[0]
    Kinv = np.linalg.inv(Kq)
    act = p.actuation
    if act is None or not act.n_couplings:
        return np.eye(k), Kinv
    C = act.couplings
    KC = Kinv @ C
    W = np.linalg.inv(C.T @ KC)  # (r, r): C has full column rank (Actuation checks [A C])
    return np.eye(k) - KC @ W @ C.T, Kinv - KC @ W @ KC.T


def _commanded(p: ForceProblem, P: np.ndarray, Kq: np.ndarray) -> np.ndarray:
    """The map from what the hand commands to delta lambda: P (m, k) for joint references,
    or with an actuation P K_q^-1 A (m, p): an actuator force change delta u moves the joint
    references by K_q^-1 A delta u, so an underactuated hand (p < k) controls fewer internal
    forces (SynGrasp's synergies: P S); P already carries the couplings' Pi."""
    act = p.actuation
    if act is None:
        return P
    return P @ np.linalg.solve(Kq, act.matrix)


def _range(P: np.ndarray) -> np.ndarray:
    """Orthonormal basis of range(P) (singular values above 1e-9 of the largest)."""
    if P.size == 0:
        return np.zeros((P.shape[0], 0))
    u, s, _ = np.linalg.svd(P, full_matrices=False)
    r = int(np.sum(s > 1e-9 * max(s[0], 1e-300)))
    return u[:, :r].copy()


def grasp_stiffness(problem: ForceProblem, contact: ArrayLike, joint: ArrayLike) -> np.ndarray:
    """K_G = G K_c G^T (6, 6) (module docstring)."""
    return compliance(problem, contact, joint).grasp


def controllable_internal_forces(
    problem: ForceProblem, contact: ArrayLike, joint: ArrayLike
) -> np.ndarray:
    """Orthonormal basis (m, r) of the internal forces the joints can control, range(P)."""
    return compliance(problem, contact, joint).controllable


def indeterminate_forces(problem: ForceProblem) -> np.ndarray:
    """Orthonormal basis (m, d) of D = null(G) ∩ null(R_c^T) (module docstring): the internal
    forces the hand's controls cannot see.  d = 0: the controls determine lambda for a given
    load.  Rows are scaled to unit length first (G mixes N and N m rows; a null space does not
    depend on row scale), and a singular value counts when above RANK_RTOL of the largest.

    Raises InputError without a Jacobian (there are no control rows to compare with)."""
    p = problem
    if p.jacobian is None:
        raise InputError(
            "indeterminacy needs the hand Jacobian (ForceProblem(jacobian=...)): without it "
            "nothing says which forces the hand controls"
        )
    rows = p.limit_rows
    if p.actuation is None:
        controlled = rows.matrix[:, rows.joints]
    else:
        controlled = rows.matrix[:, rows.n_joints :]  # actuator and equality rows
    stacked = np.vstack([p.G, controlled.T])
    norms = np.linalg.norm(stacked, axis=1)
    stacked = stacked[norms > 0] / norms[norms > 0, None]
    _, s, vt = np.linalg.svd(stacked, full_matrices=True)
    rank = int(np.sum(s > RANK_RTOL * s[0])) if s.size and s[0] > 0 else 0
    return vt[rank:].T.copy()


def indeterminate_contacts(problem: ForceProblem, basis: np.ndarray | None = None) -> list[int]:
    """The contacts (0-based) whose forces a direction of D = :func:`indeterminate_forces`
    moves (a block of D's rows with norm above 1e-9): where the plan's lambda is not what
    the controls fix."""
    D = indeterminate_forces(problem) if basis is None else basis
    if D.shape[1] == 0:
        return []
    return [
        i
        for i in range(problem.n_contacts)
        if np.linalg.norm(D[problem.offsets[i] : problem.offsets[i + 1]]) > 1e-9
    ]

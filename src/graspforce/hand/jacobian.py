"""The hand Jacobian in contact frames, and a contact's bone-axis tangent.

For contact i on link L of a digit, with contact frame R_i = [n_i t_i o_i] (columns) and the
link's geometric Jacobian [Jv(p_i); Jw] at the contact point (6, 25), the rows are

    [R_iᵀ Jv(p_i)]      (3 rows: force along n, t, o)
    [n_iᵀ Jw]           (1 row, soft contacts only: moment about n)

so joint torques are ``τ = Jᵀ λ`` [N·m] with λ the force the hand applies to the object.
A palm contact has zero rows: the palm is fixed in the palm frame (the arm carries it).
"""

from __future__ import annotations

import numpy as np

from graspforce.hand.human import HumanHand

__all__ = ["bone_tangent", "hand_jacobian"]


def bone_tangent(hand: HumanHand, q, cp) -> np.ndarray:
    """Unit direction (3,) of contact ``cp``'s bone toward its distal end (palm: +x)."""
    if cp.digit == "palm":
        return np.array([1.0, 0.0, 0.0])
    seg = hand.segment(cp.digit, cp.segment)
    t = hand.fingers[cp.digit].frames(hand.digit_q(q, cp.digit))[seg.link]
    return t[:3, :3] @ seg.axis


def hand_jacobian(hand: HumanHand, q, points, contacts) -> np.ndarray:
    """Hand Jacobian in contact frames, shape (Σ rows, hand.dof) (module docstring).

    Args:
        hand: the hand; q: its posture (25,) [rad].
        points: the :class:`~graspforce.hand.ik.ContactPoint` of each contact (its link and
            point in the link frame).
        contacts: the matching :class:`graspforce.Contact` (frames and models).
    """
    rows = []
    for cp, c in zip(points, contacts):
        r = c.frame
        if cp.digit == "palm":
            jv = np.zeros((3, hand.dof))
            jw = np.zeros((3, hand.dof))
        else:
            jac = hand.jacobian(q, cp.digit, cp.link, cp.p_local)
            jv, jw = jac[:3], jac[3:]
        rows.append(r.T @ jv)
        if c.model.soft:
            rows.append((r[:, 0] @ jw)[None, :])
    return np.vstack(rows)

"""Serial kinematic chains described by Denavit–Hartenberg parameters.

Standard (distal) DH convention [Denavit & Hartenberg 1955, ASME J. Appl. Mech. 22:215–221;
Craig's "standard" form as in Spong, Hutchinson & Vidyasagar, Robot Modeling and Control,
2006, ch. 3]. Joint ``i`` (1-based) rotates about the z axis of frame ``i-1``; the homogeneous
transform from frame ``i-1`` to frame ``i`` is

    A_i(q_i) = Rz(q_i + offset_i) · Tz(d_i) · Tx(a_i) · Rx(alpha_i).

Frame 0 is the chain's base, given as a fixed transform ``base`` from the parent frame (for a
hand: the palm frame). Frame ``i`` is rigidly attached to link ``i``; link 0 is the base
itself. All frames and points are returned in the parent frame.

Jacobian of a point ``p`` fixed on link ``k`` (revolute joints only), column ``j`` (1-based):

    Jv_j = z_{j-1} × (p − o_{j-1}),   Jw_j = z_{j-1}      for j ≤ k,
    Jv_j = Jw_j = 0                                        for j > k,

so that the point's velocity is ``Jv q̇`` [m/s] and the link's angular velocity ``Jw q̇``
[rad/s]. Angles in [rad], lengths in [m].
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from graspforce.core.checks import check_int
from graspforce.errors import DimensionError, InputError

__all__ = ["DHChain", "DHJoint", "dh_transform"]


def dh_transform(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    """Homogeneous transform ``Rz(theta) Tz(d) Tx(a) Rx(alpha)``, shape (4, 4)."""
    ct, st = np.cos(theta), np.sin(theta)
    ca, sa = np.cos(alpha), np.sin(alpha)
    return np.array(
        [
            [ct, -st * ca, st * sa, a * ct],
            [st, ct * ca, -ct * sa, a * st],
            [0.0, sa, ca, d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


@dataclass(frozen=True)
class DHJoint:
    """One revolute joint and the link after it.

    Attributes:
        name: joint name, e.g. ``"index_mcp_flex"``.
        a: link length along x_i [m].
        alpha: link twist about x_i [rad].
        d: link offset along z_{i-1} [m].
        offset: constant added to the joint angle [rad].
        lower, upper: joint limits [rad], ``lower <= upper``.
    """

    name: str
    a: float = 0.0
    alpha: float = 0.0
    d: float = 0.0
    offset: float = 0.0
    lower: float = -np.pi
    upper: float = np.pi

    def __post_init__(self) -> None:
        vals = (self.a, self.alpha, self.d, self.offset, self.lower, self.upper)
        if not all(np.isfinite(v) for v in vals):
            raise InputError(f"joint {self.name!r}: DH parameters and limits must be finite")
        if self.lower > self.upper:
            raise InputError(
                f"joint {self.name!r}: lower limit {self.lower} > upper limit {self.upper}"
            )


class DHChain:
    """A serial chain of revolute joints in standard DH form.

    Args:
        joints: the joints from the base outwards.
        base: transform from the parent frame to frame 0, shape (4, 4); identity if None.
        name: a label.
    """

    def __init__(
        self, joints: Sequence[DHJoint], base: np.ndarray | None = None, name: str = "chain"
    ) -> None:
        self.joints = tuple(joints)
        if not all(isinstance(j, DHJoint) for j in self.joints):
            raise InputError("joints must be DHJoint instances")
        if base is None:
            base = np.eye(4)
        base = np.asarray(base, dtype=float)
        if base.shape != (4, 4):
            raise DimensionError(f"base must have shape (4, 4), got {base.shape}")
        r = base[:3, :3]
        if not np.allclose(r.T @ r, np.eye(3), atol=1e-9) or np.linalg.det(r) <= 0:
            raise InputError("base rotation must be a proper rotation matrix")
        self.base = base
        self.name = name
        self._a = np.array([j.a for j in self.joints])
        self._alpha = np.array([j.alpha for j in self.joints])
        self._d = np.array([j.d for j in self.joints])
        self._offset = np.array([j.offset for j in self.joints])

    @property
    def dof(self) -> int:
        """Number of joints."""
        return len(self.joints)

    @property
    def joint_names(self) -> list[str]:
        return [j.name for j in self.joints]

    @property
    def lower(self) -> np.ndarray:
        """Lower joint limits [rad], shape (dof,)."""
        return np.array([j.lower for j in self.joints])

    @property
    def upper(self) -> np.ndarray:
        """Upper joint limits [rad], shape (dof,)."""
        return np.array([j.upper for j in self.joints])

    def check_q(self, q) -> np.ndarray:
        """Coerce ``q`` to a finite float64 vector of length ``dof``."""
        q = np.asarray(q, dtype=float).reshape(-1)
        if q.shape != (self.dof,):
            raise DimensionError(f"{self.name}: q must have {self.dof} entries, got {q.size}")
        if not np.all(np.isfinite(q)):
            raise InputError(f"{self.name}: q must be finite")
        return q

    def within_limits(self, q, tol: float = 1e-9) -> bool:
        """True when ``lower - tol <= q <= upper + tol`` for every joint."""
        q = self.check_q(q)
        return bool(np.all(q >= self.lower - tol) and np.all(q <= self.upper + tol))

    def frames(self, q) -> np.ndarray:
        """Every link frame in the parent frame, shape (dof + 1, 4, 4); index 0 is the base."""
        q = self.check_q(q)
        out = np.empty((self.dof + 1, 4, 4))
        t = self.base
        out[0] = t
        for i in range(self.dof):
            t = t @ dh_transform(q[i] + self._offset[i], self._d[i], self._a[i], self._alpha[i])
            out[i + 1] = t
        return out

    def _check_link(self, link: int) -> int:
        return check_int(f"{self.name}: link", link, 0, self.dof)

    def point(self, q, link: int, p_local=(0.0, 0.0, 0.0)) -> np.ndarray:
        """Position [m], in the parent frame, of the point ``p_local`` fixed in link ``link``."""
        link = self._check_link(link)
        t = self.frames(q)[link]
        return t[:3, :3] @ np.asarray(p_local, dtype=float) + t[:3, 3]

    def jacobian(self, q, link: int, p_local=(0.0, 0.0, 0.0), frames=None) -> np.ndarray:
        """Jacobian of the point ``p_local`` on link ``link``, shape (6, dof).

        Rows 0–2: linear part Jv [m/rad]; rows 3–5: angular part Jw [1]; both in the parent
        frame. ``frames`` may pass a precomputed ``self.frames(q)``.
        """
        link = self._check_link(link)
        f = self.frames(q) if frames is None else frames
        p = f[link][:3, :3] @ np.asarray(p_local, dtype=float) + f[link][:3, 3]
        jac = np.zeros((6, self.dof))
        for j in range(link):
            z = f[j][:3, 2]
            jac[:3, j] = np.cross(z, p - f[j][:3, 3])
            jac[3:, j] = z
        return jac

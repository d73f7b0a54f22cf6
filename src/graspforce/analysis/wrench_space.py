"""Grasp wrench spaces by their support functions (the oracles behind epsilon).

Wrenches are scaled to one unit: w = [f; m / s] with s the torque scale [m], so a moment of
s newton-metres counts like a newton.  Contact i with its cone K_i contributes the set

    S_i = { Lambda G_i lambda_i : lambda_i in K_i, l_n,i = 1 },   Lambda = diag(1,1,1,1/s,1/s,1/s)

(the wrenches of a unit normal force).  Ferrari & Canny (1992) grasp wrench spaces:

    L1:    W = conv(0 u S_1 u ... u S_nc)           (total normal force <= 1)
    Linf:  W = conv(0 u S_1) + ... + conv(0 u S_nc)  (each normal force <= 1; Minkowski sum)

Support functions h_W(u) = max_{w in W} u^T w, with a_i = (Lambda G_i)^T u:

    exact HF:  h_i(u) = a_n + mu ||(a_t, a_o)||
    exact SF:  h_i(u) = a_n + ||(mu a_t, mu a_o, mu_t a_m)||      (elliptic cone)
    polyhedral: h_i(u) = max_j a^T e_j  over the cone's edges e_j at l_n = 1
    L1: h_W = max(0, max_i h_i);   Linf: h_W = sum_i max(0, h_i)

Each oracle returns h_W(u) for a batch of directions and a maximising point of W per
direction (a point of W's boundary), which is what the sandwich in :mod:`.quality` needs.
"""

from __future__ import annotations

import numpy as np

from ..core.contact import polyhedral_edges
from ..core.grasp import Grasp
from ..errors import InputError

__all__ = ["WrenchSpace", "default_torque_scale"]


def default_torque_scale(grasp: Grasp) -> float:
    """The largest contact distance from the grasp centre [m] (Ferrari & Canny's lambda;
    Dex-Net and GraspIt! use an object-size length the same way)."""
    d = max(float(np.linalg.norm(c.position - grasp.center)) for c in grasp.contacts)
    if d <= 0:
        raise InputError("every contact is at the grasp centre: pass torque_scale [m] > 0")
    return d


def _circumscribe(edges: np.ndarray, model: str, segments: int) -> np.ndarray:
    """Scale the tangential part of inscribed edges so their cone contains the exact one."""
    if model == "hard":
        factor = 1.0 / np.cos(np.pi / segments)
    else:  # lattice on the unit sphere: divide by the hull's inradius
        from scipy.spatial import ConvexHull

        from ..core.contact import fibonacci_sphere

        factor = 1.0 / float(np.min(-ConvexHull(fibonacci_sphere(segments)).equations[:, -1]))
    out = edges.copy()
    out[1:] *= factor
    return out


class WrenchSpace:
    """The L1 or Linf wrench space of a grasp, exact or polyhedral (see module docstring).

    ``edges=None``: exact cones; ``edges=n``: n-edge polyhedral cones, ``cone`` "inscribed"
    (edges on the exact cone, the paper's and GraspIt!'s) or "circumscribed" (tangent faces).
    """

    def __init__(
        self,
        grasp: Grasp,
        norm: str = "L1",
        torque_scale: float | None = None,
        edges: int | None = None,
        cone: str = "inscribed",
    ):
        if norm not in ("L1", "Linf"):
            raise InputError(f"norm must be 'L1' or 'Linf', got {norm!r}")
        if cone not in ("inscribed", "circumscribed"):
            raise InputError(f"cone must be 'inscribed' or 'circumscribed', got {cone!r}")
        if torque_scale is None:
            torque_scale = default_torque_scale(grasp)
        try:
            s = float(torque_scale)
        except (TypeError, ValueError) as e:
            raise InputError(f"torque_scale must be a number [m] > 0, got {torque_scale!r}") from e
        if not np.isfinite(s) or s <= 0:
            raise InputError(f"torque_scale must be a finite number [m] > 0, got {torque_scale!r}")
        self.grasp, self.norm, self.torque_scale, self.edges = grasp, norm, s, edges
        scale = np.array([1, 1, 1, 1 / s, 1 / s, 1 / s])
        G = grasp._grasp_matrix * scale[:, None]
        off = np.concatenate([[0], np.cumsum(grasp.sizes)])
        self.blocks = [G[:, off[i] : off[i + 1]] for i in range(grasp.n_contacts)]
        self.contacts = grasp.contacts
        # vectorised exact supports: all contacts' columns at once
        self._B = G
        self._starts = off[:-1]
        self._owner = np.repeat(np.arange(grasp.n_contacts), grasp.sizes)
        d = np.zeros(G.shape[1])
        for i, c in enumerate(grasp.contacts):
            d[off[i] + 1 : off[i] + 3] = c.mu
            if c.model.soft:
                d[off[i] + 3] = c.torsion
        self._d = d
        self.vertices: list[np.ndarray] | None = None  # per contact (6, n) for polyhedral
        if edges is not None:
            self.vertices = []
            for c, Gi in zip(self.contacts, self.blocks):
                E = polyhedral_edges(edges, c.mu, c.torsion, c.model)
                if cone == "circumscribed":
                    E = _circumscribe(E, c.model, edges)
                self.vertices.append(Gi @ E)

    def contact_support(self, U: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """h_i(u) for every contact and direction, (n_c, k), and maximisers (n_c, k, 6)."""
        k = U.shape[0]
        if self.vertices is None:
            a = U @ self._B  # (k, m)
            v = a * self._d  # D^-1 a on tangential columns, 0 on normal ones
            nv = np.sqrt(np.add.reduceat(v * v, self._starts, axis=1))  # (k, n_c)
            h = (a[:, self._starts] + nv).T
            per_col = nv[:, self._owner]
            lam = np.divide(v * self._d, per_col, out=np.zeros_like(v), where=per_col > 0)
            lam[:, self._starts] = 1.0  # the maximiser at l_n = 1
            # points: sum over each contact's columns of lam_j G_j  -> (n_c, k, 6)
            prod = lam[:, None, :] * self._B[None, :, :]  # (k, 6, m)
            pts = np.add.reduceat(prod, self._starts, axis=2).transpose(2, 0, 1)
            return h, pts
        h = np.empty((len(self.blocks), k))
        pts = np.empty((len(self.blocks), k, 6))
        for i, (c, Gi) in enumerate(zip(self.contacts, self.blocks)):
            if self.vertices is not None:
                vals = U @ self.vertices[i]  # (k, n_edges)
                j = np.argmax(vals, axis=1)
                h[i] = vals[np.arange(k), j]
                pts[i] = self.vertices[i][:, j].T
                continue
            a = U @ Gi  # (k, size)
            d = np.full(Gi.shape[1] - 1, c.mu)
            if c.model.soft:
                d[2] = c.torsion
            v = a[:, 1:] * d  # (k, size-1): D^-1 a
            nv = np.linalg.norm(v, axis=1)
            h[i] = a[:, 0] + nv
            unit = np.divide(v, nv[:, None], out=np.zeros_like(v), where=nv[:, None] > 0)
            lam = np.column_stack([np.ones(k), unit * d])  # the maximiser at l_n = 1
            pts[i] = lam @ Gi.T
        return h, pts

    def support(self, U: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """h_W(u) (k,) and one maximising point of W per direction (k, 6)."""
        U = np.atleast_2d(U)
        h, pts = self.contact_support(U)
        k = U.shape[0]
        if self.norm == "L1":
            i = np.argmax(h, axis=0)
            best = h[i, np.arange(k)]
            point = pts[i, np.arange(k)]
            neg = best <= 0
            point[neg] = 0.0
            return np.maximum(best, 0.0), point
        pos = h > 0
        return np.sum(np.where(pos, h, 0.0), axis=0), np.einsum("ik,ikj->kj", pos, pts)

    def all_vertices(self) -> np.ndarray:
        """Polyhedral L1 only: every edge wrench (n, 6), W = conv(0 u these)."""
        if self.vertices is None:
            raise InputError("vertices exist only for a polyhedral wrench space (edges=n)")
        return np.hstack(self.vertices).T

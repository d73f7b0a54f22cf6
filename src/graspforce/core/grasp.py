"""A grasp: contacts on an object, its grasp matrix and the force decomposition.

Grasp matrix (paper eq. 1, Table 1).  For contact i at p_i with frame R_i = [n t o] and
reference point c (the object's centre of mass unless given), the wrench on the object from
lambda_i is G_i lambda_i with

    G_i = [[ R_i,              0   ],
           [ [p_i - c]_x R_i,  n_i ]]        (6 x 4, SF; HF drops the last column)

and G = [G_1 ... G_nc].  Equilibrium with an external wrench g is G lambda = -g.

Decomposition (eqs. 10-11): lambda = -G^+ g + N(G) gamma, with G^+ the Moore-Penrose
pseudoinverse and N(G) an orthonormal basis of null(G) (internal forces).
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import cached_property

import numpy as np
import scipy.linalg

from ..errors import InputError
from .checks import check_coordinates
from .contact import Contact
from .contact_model import block_offsets
from .tolerances import RANK_RTOL

__all__ = [
    "Grasp",
    "decompose",
    "left_singular_vectors",
    "null_space_basis",
    "pseudo_inverse",
    "skew",
]


def skew(v: np.ndarray) -> np.ndarray:
    """Cross-product matrix [v]_x (3, 3), so that [v]_x w = v x w."""
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def _thin_svd(G: np.ndarray, rtol: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """(U (6, r0), s (r0,), V^T (r0, m), rank) with r0 = min(6, m): O(m) memory."""
    u, s, vt = np.linalg.svd(G, full_matrices=False)
    rank = int(np.sum(s > rtol * max(s[0] if s.size else 0.0, 1e-300)))
    return u, s, vt, rank


def pseudo_inverse(grasp_matrix: np.ndarray, rtol: float = RANK_RTOL) -> tuple[np.ndarray, int]:
    """(G^+ (m, 6), rank) from a thin SVD of G (6, m): memory linear in m.

    Singular values below ``rtol`` times the largest count as zero, so a rank-deficient G
    (two hard contacts: rank 5) gets the right pseudoinverse.
    """
    u, s, vt, rank = _thin_svd(grasp_matrix, rtol)
    return (vt[:rank].T / s[:rank]) @ u[:, :rank].T, rank


def null_space_basis(grasp_matrix: np.ndarray, rtol: float = RANK_RTOL) -> np.ndarray:
    """Orthonormal basis N (m, m - rank) of null(G), without any m x m intermediate.

    With V_r (m, r) the right singular vectors of the nonzero singular values, the columns
    (I - V_r V_r^T) e_j over the m - r coordinates j left out by a pivoted QR of V_r^T (the
    r coordinates it picks make the rest independent modulo range(V_r)) span null(G); a
    reduced QR makes them orthonormal.  Memory: O(m (m - r)), what the basis itself needs.
    """
    _, _, vt, rank = _thin_svd(grasp_matrix, rtol)
    m = grasp_matrix.shape[1]
    vr = vt[:rank]  # (r, m)
    if rank == 0:
        return np.eye(m)
    picked = scipy.linalg.qr(vr, pivoting=True, mode="r")[1][:rank]
    rest = np.setdiff1d(np.arange(m), picked)
    basis = -vr.T @ vr[:, rest]  # (m, m - r): -(V_r V_r^T) e_j ...
    basis[rest, np.arange(rest.size)] += 1.0  # ... + e_j
    return np.linalg.qr(basis, mode="reduced")[0]


def left_singular_vectors(grasp_matrix: np.ndarray) -> np.ndarray:
    """U (6, 6) of G's SVD, in decreasing singular value order (completed when m < 6)."""
    u = np.linalg.svd(grasp_matrix, full_matrices=False)[0]
    if u.shape[1] < 6:
        u = np.hstack([u, scipy.linalg.null_space(u.T)])
    return u


def decompose(
    grasp_matrix: np.ndarray, rtol: float = RANK_RTOL
) -> tuple[np.ndarray, np.ndarray, int]:
    """(G^+, N(G), rank): :func:`pseudo_inverse` and :func:`null_space_basis` together.

    N(G) has m (m - rank) entries; callers that need only G^+ should use
    :func:`pseudo_inverse` (linear memory).
    """
    pinv, rank = pseudo_inverse(grasp_matrix, rtol)
    return pinv, null_space_basis(grasp_matrix, rtol), rank


class Grasp:
    """Contacts on one object, with the reference point the wrenches are taken about.

    Parameters
    ----------
    contacts : sequence of :class:`Contact` (hard and soft may be mixed).
    center : (3,) [m] reference point of wrenches, usually the object's centre of mass.
    """

    def __init__(self, contacts: Sequence[Contact], center: Sequence[float] = (0.0, 0.0, 0.0)):
        contacts = tuple(contacts)
        if not contacts:
            raise InputError("a grasp needs at least one contact")
        for i, c in enumerate(contacts):
            if not isinstance(c, Contact):
                raise InputError(
                    f"contact {i + 1} (counting from 1) must be a graspforce.Contact, "
                    f"got {type(c).__name__}"
                )
        self.contacts: tuple[Contact, ...] = contacts
        self.center = check_coordinates("grasp center [m]", center)
        self.center.setflags(write=False)

    def __repr__(self) -> str:
        models = ", ".join(c.model for c in self.contacts)
        return f"Grasp({len(self.contacts)} contacts: {models})"

    @property
    def n_contacts(self) -> int:
        return len(self.contacts)

    @cached_property
    def frames(self) -> np.ndarray:
        """(n_c, 3, 3) contact frames, columns n, t, o."""
        return np.stack([c.frame for c in self.contacts])

    @cached_property
    def sizes(self) -> np.ndarray:
        """(n_c,) number of force components per contact (3 or 4)."""
        return np.array([c.size for c in self.contacts], dtype=int)

    def grasp_matrix(self) -> np.ndarray:
        """G (6, sum of sizes): object wrench about ``center`` per contact force component."""
        return self._grasp_matrix.copy()

    @cached_property
    def _grasp_matrix(self) -> np.ndarray:
        # vectorised over the contacts (a grasp file may hold 10^5 of them): column j of
        # contact i is [R_i e_j; (p_i - c) x R_i e_j], and a soft contact's 4th is [0; n_i]
        frames = self.frames  # (n_c, 3, 3)
        arm = np.array([c.position for c in self.contacts]) - self.center  # (n_c, 3)
        moments = np.cross(arm[:, :, None], frames, axis=1)  # (n_c, 3, 3)
        starts = block_offsets(self.sizes)[:-1]
        out = np.zeros((6, int(self.sizes.sum())))
        for j in range(3):
            out[:3, starts + j] = frames[:, :, j].T
            out[3:, starts + j] = moments[:, :, j].T
        soft = self.sizes == 4
        out[3:, starts[soft] + 3] = frames[soft, :, 0].T
        out.setflags(write=False)
        return out

    @cached_property
    def _pinv_rank(self) -> tuple[np.ndarray, int]:
        return pseudo_inverse(self._grasp_matrix)

    def pseudoinverse(self) -> np.ndarray:
        """G^+ (m, 6)."""
        return self._pinv_rank[0].copy()

    def null_space(self) -> np.ndarray:
        """N(G) (m, m - rank): orthonormal basis of the internal forces (m (m - rank) entries:
        built on request, never kept)."""
        return null_space_basis(self._grasp_matrix)

    @property
    def rank(self) -> int:
        """rank(G); 6 for a grasp that can resist every wrench direction."""
        return self._pinv_rank[1]

    def unresisted_directions(self) -> np.ndarray:
        """(6, 6 - rank) orthonormal wrenches outside range(G): no contact force can apply them.

        For two hard contacts this is the moment about the line through them.
        """
        return left_singular_vectors(self._grasp_matrix)[:, self.rank :].copy()

"""Contact models, contact frames and friction cones.

A contact i has a position p_i [m], a frame R_i = [n_i t_i o_i] (columns; n_i is the unit normal
pointing INTO the object, the direction the finger pushes; t_i x o_i = n_i), a friction
coefficient mu_i and, for a soft finger, a torsional coefficient mu_t,i [m].

Force components in the contact frame: lambda_i = [l_n, l_t, l_o] (hard finger, HF) or
[l_n, l_t, l_o, l_m] (soft finger, SF), with l_m [N m] the moment about n_i.

Exact cones (the models):

- HF, Coulomb (paper eq. 6):   sqrt(l_t^2 + l_o^2) <= mu l_n
- SF, elliptic:                 sqrt((l_t^2 + l_o^2) / mu^2 + l_m^2 / mu_t^2) <= l_n

The paper's printed eq. 7 is garbled (misplaced root and squares); the elliptic form above is
the one its LMI (eq. 14) encodes, and the one used everywhere here.

Frame rule (deterministic): without a given tangent, t is the unit projection onto the plane
normal to n of the coordinate axis least aligned with n (lowest index on ties), and o = n x t.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import Literal

import numpy as np

from ..errors import InputError
from .checks import (
    SMALLEST_NORMAL,
    check_coefficient,
    check_coordinates,
    check_int,
    check_positive,
    check_vector,
    unit_vector,
)
from .contact_model import ContactModel

__all__ = [
    "Contact",
    "ContactModel",
    "cone_margin",
    "cone_scaling",
    "contact_frame",
    "contact_frames",
    "fibonacci_sphere",
    "lmi_block",
    "polyhedral_edges",
    "polyhedral_faces",
]

Model = Literal["hard", "soft"]
#: "hard"/"soft" -> the ContactModel (a dict look-up: the grasp-file loader builds 10^5 contacts)
_MODEL_NAMED = {m.value: m for m in ContactModel}


def contact_frame(normal: np.ndarray, tangent: np.ndarray | None = None) -> np.ndarray:
    """Right-handed contact frame R = [n t o] (3, 3) from a normal and an optional tangent.

    The normal is normalised (neither need be unit: both are scaled by their largest entry
    before squaring, so 1e200 or 1e-200 entries give the same frame as 1); a given tangent is
    projected onto the plane normal to n.  Raises :class:`InputError` for a zero (or
    all-subnormal) normal or a tangent (nearly) parallel to it.
    """
    n = check_vector("normal", normal, 3)
    unit_vector("normal", n)  # its checks and messages; the frame is computed below
    t = None if tangent is None else check_vector("tangent", tangent, 3)
    if t is not None:
        unit_vector("tangent", t)
    # the same arithmetic as a whole file's contacts, so both give bit-identical frames
    frames, bad = contact_frames(n[None], None if t is None else t[None])
    if bad[0]:
        raise InputError("tangent must not be parallel to the normal")
    return frames[0]


def _unit_rows(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(rows of ``v`` (k, 3) made unit, max |v_ij| per row): each row is divided by its largest
    entry before it is squared, so no row overflows (1e200) or underflows (1e-200).  Rows
    whose largest entry is 0 or subnormal come out as NaN; the second array tells them."""
    scale = np.abs(v).max(axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        u = v / np.where(scale >= SMALLEST_NORMAL, scale, np.nan)[:, None]
        return u / np.sqrt(np.einsum("ij,ij->i", u, u))[:, None], scale


def contact_frames(
    normals: np.ndarray, tangents: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Frames (k, 3, 3) of :func:`contact_frame` for k finite normals (k, 3) at once, and a
    (k,) mask of the rows that have none (zero or all-subnormal normal, or a tangent within
    1e-9 rad of the normal).  ``tangents`` (k, 3): NaN rows mean "no tangent given".

    t = e_a - n_a n for a = argmin |n_i| (the axis least aligned with n, lowest index on
    ties), or the given tangent minus its n component, then made unit; o = n x t.
    """
    n, n_scale = _unit_rows(np.asarray(normals, dtype=np.float64))
    bad = ~(n_scale >= SMALLEST_NORMAL)
    rows = np.arange(n.shape[0])
    axis = np.argmin(np.abs(np.nan_to_num(n)), axis=1)
    t = -n[rows, axis][:, None] * n
    t[rows, axis] += 1.0
    if tangents is not None:
        tangents = np.asarray(tangents, dtype=np.float64)
        given = ~np.isnan(tangents).any(axis=1)
        tu, t_scale = _unit_rows(tangents[given])
        tu -= np.einsum("ij,ij->i", tu, n[given])[:, None] * n[given]
        with np.errstate(invalid="ignore"):
            parallel = ~(np.sqrt(np.einsum("ij,ij->i", tu, tu)) >= 1e-9)
        bad[given] |= parallel | ~(t_scale >= SMALLEST_NORMAL)
        t[given] = tu
    with np.errstate(divide="ignore", invalid="ignore"):
        t /= np.sqrt(np.einsum("ij,ij->i", t, t))[:, None]
    o = np.empty_like(n)
    o[:, 0] = n[:, 1] * t[:, 2] - n[:, 2] * t[:, 1]
    o[:, 1] = n[:, 2] * t[:, 0] - n[:, 0] * t[:, 2]
    o[:, 2] = n[:, 0] * t[:, 1] - n[:, 1] * t[:, 0]
    return np.stack([n, t, o], axis=2), bad


@dataclass(frozen=True, eq=False)
class Contact:
    """A point contact between the hand and the object.

    Parameters
    ----------
    position : (3,) [m] contact point, in the grasp's frame.
    normal : (3,) unit (or normalisable) normal pointing into the object.
    mu : friction coefficient, in :data:`graspforce.core.checks.COEFFICIENT_RANGE` ([1e-6, 1e6]).
    model : ``"hard"`` (point contact with friction) or ``"soft"`` (adds torsion); stored as
        the :class:`ContactModel`, which equals these strings.
    torsion : mu_t [m], torsional friction coefficient; required for ``"soft"``.
    tangent : optional (3,) direction for the frame's t axis.
    """

    position: np.ndarray
    normal: np.ndarray
    mu: float
    model: Model | ContactModel = ContactModel.HARD
    torsion: float | None = None
    tangent: np.ndarray | None = None
    frame: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        position = check_coordinates("contact position [m]", self.position)
        model = ContactModel.parse(self.model)
        mu = check_coefficient("friction coefficient mu", self.mu)
        torsion = self.torsion
        if model.soft:
            if torsion is None:
                raise InputError(
                    "a soft-finger contact needs torsion = mu_t [m] > 0 (torsional friction)"
                )
            torsion = check_coefficient("torsion (mu_t) [m]", torsion)
        elif torsion is not None:
            torsion = check_coefficient("torsion (mu_t) [m]", torsion)
        frame = contact_frame(self.normal, self.tangent)
        for arr in (position, frame):
            arr.setflags(write=False)
        object.__setattr__(self, "model", model)
        object.__setattr__(self, "position", position)
        object.__setattr__(self, "normal", frame[:, 0].copy())
        self.normal.setflags(write=False)
        object.__setattr__(self, "mu", mu)
        object.__setattr__(self, "torsion", torsion)
        object.__setattr__(self, "frame", frame)

    @classmethod
    def _checked(
        cls,
        position: np.ndarray,
        frame: np.ndarray,
        mu: float,
        model: Model,
        torsion: float | None,
        tangent: np.ndarray | None,
    ) -> Contact:
        """A contact from values :meth:`__post_init__` would accept unchanged (position (3,),
        frame (3, 3) of :func:`contact_frames`, mu and torsion in range): the grasp-file
        loader checks a whole file at once, vectorised, then builds its contacts here."""
        self = cls.__new__(cls)
        position.setflags(write=False)
        frame.setflags(write=False)
        normal = frame[:, 0]  # a read-only view, as the frame is
        setattr_ = object.__setattr__
        setattr_(self, "position", position)
        setattr_(self, "normal", normal)
        setattr_(self, "mu", mu)
        setattr_(self, "model", _MODEL_NAMED[model])
        setattr_(self, "torsion", torsion)
        setattr_(self, "tangent", tangent)
        setattr_(self, "frame", frame)
        return self

    @property
    def size(self) -> int:
        """Number of force components: 3 (hard) or 4 (soft)."""
        return self.model.size

    @cached_property
    def wrench_basis(self) -> np.ndarray:
        """G_i (6, size): object wrench about the frame origin per unit force component.

        Columns: force along n, t, o and (soft) moment about n.  The moment rows here are
        about the contact point; :class:`graspforce.Grasp` shifts them to its centre.
        """
        basis = np.zeros((6, self.size))
        basis[:3, :3] = self.frame
        if self.model.soft:
            basis[3:, 3] = self.frame[:, 0]
        return basis


def cone_scaling(models: Sequence[str], mu: np.ndarray, torsion: np.ndarray) -> np.ndarray:
    """D (sum of sizes,) with x = D lambda putting every exact cone in the unit form
    x_n >= ||x_tan||: (mu, 1, 1) per hard contact, (1, 1/mu, 1/mu, 1/mu_t) per soft one."""
    soft = np.array([md == "soft" for md in models], dtype=bool)
    mu = np.asarray(mu, dtype=float)
    torsion = np.asarray(torsion, dtype=float)
    if soft.size != mu.size or soft.size != torsion.size:
        raise ValueError("models, mu and torsion must have one entry per contact")
    size = np.where(soft, ContactModel.SOFT.size, ContactModel.HARD.size)
    starts = np.concatenate([[0], np.cumsum(size)])
    out = np.ones(int(starts[-1]))
    starts = starts[:-1]
    hard = ~soft
    out[starts[hard]] = mu[hard]  # (mu, 1, 1) per hard contact, vectorised (10^5 contacts)
    s = starts[soft]
    out[s + 1] = out[s + 2] = 1.0 / mu[soft]  # (1, 1/mu, 1/mu, 1/mu_t) per soft one
    out[s + 3] = 1.0 / torsion[soft]
    return out


def cone_margin(force: np.ndarray, mu: float, torsion: float | None = None) -> float:
    """Signed margin [N] of one contact force in its exact cone (>= 0 inside).

    HF: mu l_n - ||(l_t, l_o)||.  SF: l_n - sqrt((l_t^2 + l_o^2)/mu^2 + l_m^2/mu_t^2).
    The model is told by the length of ``force`` (3 or 4).
    """
    f = np.asarray(force, dtype=float)
    if f.shape == (3,):
        return float(mu * f[0] - math.hypot(f[1], f[2]))
    if f.shape == (4,):
        if torsion is None:
            raise InputError("a soft-finger force (length 4) needs torsion = mu_t")
        return float(f[0] - math.sqrt((f[1] ** 2 + f[2] ** 2) / mu**2 + (f[3] / torsion) ** 2))
    raise InputError(f"a contact force has 3 (hard) or 4 (soft) components, got {f.shape}")


def lmi_block(force: np.ndarray, mu: float, torsion: float | None = None) -> np.ndarray:
    """The paper's LMI block P_i(lambda_i): eq. 13 (HF, 3x3) or eq. 14 (SF, 4x4).

    P_i is positive semidefinite exactly when lambda_i lies in its exact cone.
    """
    f = np.asarray(force, dtype=float)
    if f.shape == (3,):
        a = mu * f[0]
        return np.array([[a, 0.0, f[1]], [0.0, a, f[2]], [f[1], f[2], a]])
    if f.shape == (4,):
        if torsion is None:
            raise InputError("a soft-finger force (length 4) needs torsion = mu_t")
        n = f[0]
        v = np.array([f[1] / mu, f[2] / mu, f[3] / torsion])
        block = n * np.eye(4)
        block[:3, 3] = v
        block[3, :3] = v
        return block
    raise InputError(f"a contact force has 3 (hard) or 4 (soft) components, got {f.shape}")


def _check_segments(segments: int, model: str) -> int:
    low = ContactModel.parse(model).size  # a cone with an interior in R^size has >= size edges
    return check_int(
        "segments (number of cone edges)", segments, low, hint=f" for a {model} contact"
    )


def fibonacci_sphere(count: int) -> np.ndarray:
    """``count`` points (count, 3) spread evenly on the unit sphere (Fibonacci lattice).

    z_k = 1 - (2k + 1)/count, azimuth k * golden angle, k = 0..count-1.
    """
    k = np.arange(count)
    z = 1.0 - (2.0 * k + 1.0) / count
    r = np.sqrt(np.maximum(0.0, 1.0 - z**2))
    phi = k * math.pi * (3.0 - math.sqrt(5.0))
    return np.column_stack([r * np.cos(phi), r * np.sin(phi), z])


def polyhedral_edges(
    segments: int, mu: float, torsion: float | None = None, model: Model = "hard"
) -> np.ndarray:
    """Span form of the inner polyhedral cone: T_i with lambda_i = T_i sigma_i, sigma_i >= 0.

    HF (paper eq. 21): columns (1, mu cos(2 pi l/n_s), mu sin(2 pi l/n_s)), l = 1..n_s, shape
    (3, n_s).  SF: columns (1, mu u_t, mu u_o, mu_t u_m) for u the n_s points of a Fibonacci
    lattice on the unit sphere of (t/mu, o/mu, m/mu_t), shape (4, n_s).  Every edge lies on the
    exact cone's surface, so the polyhedral cone is inside the exact one.
    """
    segments = _check_segments(segments, model)
    mu = check_positive("mu", mu)
    if not ContactModel(model).soft:
        angle = 2.0 * np.pi * np.arange(1, segments + 1) / segments
        return np.vstack([np.ones(segments), mu * np.cos(angle), mu * np.sin(angle)])
    if torsion is None:
        raise InputError("a soft-finger polyhedral cone needs torsion = mu_t")
    u = fibonacci_sphere(segments)
    return np.vstack([np.ones(segments), mu * u[:, 0], mu * u[:, 1], torsion * u[:, 2]])


def polyhedral_faces(
    segments: int, mu: float, torsion: float | None = None, model: Model = "hard"
) -> np.ndarray:
    """Face (dual) form F_i of the same cone: lambda_i inside iff F_i lambda_i >= 0.

    HF: row l is (mu cos(pi/n_s), -cos(theta_l + pi/n_s), -sin(theta_l + pi/n_s)), the plane
    through edges l and l+1 (theta_l = 2 pi l/n_s), so F_i has shape (n_s, 3).
    SF: one row per facet of the convex hull of the lattice points (scaled back to
    (t, o, m)), shape (n_facets, 4); the hull must contain the origin (n_s >= 4 suffices for
    the lattice used here, which is checked).
    """
    segments = _check_segments(segments, model)
    mu = check_positive("mu", mu)
    if not ContactModel(model).soft:
        theta = 2.0 * np.pi * np.arange(1, segments + 1) / segments + np.pi / segments
        c = math.cos(np.pi / segments)
        return np.column_stack([np.full(segments, mu * c), -np.cos(theta), -np.sin(theta)])
    if torsion is None:
        raise InputError("a soft-finger polyhedral cone needs torsion = mu_t")
    from scipy.spatial import ConvexHull

    hull = ConvexHull(fibonacci_sphere(segments))
    # hull.equations rows (a, b): a . u + b <= 0 inside, with |a| = 1; origin inside iff b < 0.
    a, b = hull.equations[:, :3], hull.equations[:, 3]
    if np.any(b >= -1e-12):
        raise InputError(f"{segments} lattice points do not surround the cone axis")
    # a . (t/mu, o/mu, m/mu_t) <= -b l_n  <=>  -b l_n - a_t t/mu - a_o o/mu - a_m m/mu_t >= 0
    faces = np.column_stack([-b, -a[:, 0] / mu, -a[:, 1] / mu, -a[:, 2] / torsion])
    return faces / np.linalg.norm(faces, axis=1, keepdims=True)

"""The perturbation model: where the contacts really land, and what that does to G and J.

Random variables (independent normals; means m and standard deviations s, called so to keep
mu for friction):

- location: for every contact i two arc-length offsets (u_i, v_i) [m] along two surface
  directions, u_i ~ N(m_u,i, s_u,i^2), v_i ~ N(m_v,i, s_v,i^2).  Default m = 0 and
  s = 2 mm (:data:`DEFAULT_SIGMA`), about a tenth of a fingertip pad's width, the size of the
  placement error of a position-controlled hand.
- friction (optional, ``mu_cv > 0``): mu_i' = mu_i exp(y_i), y_i ~ N(-b^2/2, b^2),
  b^2 = ln(1 + CV^2): lognormal with mean mu_i and coefficient of variation CV.  A soft
  contact's torsional coefficient scales with it (mu_t,i' = mu_t,i exp(y_i)).

Surface models (how an offset moves a contact):

- :class:`ObjectSurface` (the object's geometry is known, e.g. a paper scenario): the contact
  moves on the object's surface (:meth:`graspforce.objects.Shape.offset`: along the face's
  tangents, clipped at its edges, wrapping around a cylinder) and its normal follows the
  surface (on a cylinder's side, a move v around the axis turns the normal by v / r).
- :class:`TangentPlane` (fallback for a grasp file without geometry): p_i' = p_i + u_i t_i +
  v_i o_i in the contact's tangent plane, the normal held fixed.  Exact for flat faces; on a
  curved surface it misses the turn of the normal (an error of order (offset / radius)).

Hand Jacobian at a moved contact (``jacobian=``):

- ``"follow"`` (default when the hand is known): the contact stays on the same link, so the
  moved point's velocity Jacobian is that of a point of the same rigid body,
  Jv_i' = Jv_i - [d_i]_x Jw_i with d_i = p_i' - p_i (no inverse kinematics re-solve), and
  the rows in the moved contact frame are R_i'^T Jv_i' (and n_i'^T Jw_i for a soft contact).
- ``"fixed"``: the planned point Jacobians Jv_i, Jw_i are kept and only re-expressed in the
  moved contact frame (R_i'^T Jv_i, n_i'^T Jw_i).  This is what a grasp file allows (its J
  gives Jv_i = R_i J_i[:3] but not the link's angular Jacobian).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..core.grasp import Grasp
from ..core.problem import ForceProblem
from ..errors import InputError

__all__ = [
    "DEFAULT_SIGMA",
    "GraspModel",
    "ObjectSurface",
    "Perturbation",
    "Sample",
    "TangentPlane",
]

#: Default standard deviation of each contact-location offset [m].
DEFAULT_SIGMA = 0.002

_ON_SURFACE_TOL = 1e-3  # [m] a contact farther than this from the object is not "on" it


class TangentPlane:
    """Fallback surface: move in the contact's tangent plane, normal held fixed."""

    name = "tangent plane (normal held fixed)"

    def __init__(self, positions: np.ndarray, frames: np.ndarray) -> None:
        self.positions = np.asarray(positions, float)
        self.frames = np.asarray(frames, float)

    def directions(self) -> np.ndarray:
        """(n_c, 2, 3) the two unit offset directions at the planned contacts."""
        return np.stack([self.frames[:, :, 1], self.frames[:, :, 2]], axis=1)

    def move(self, offsets: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """offsets (n, n_c, 2) [m] -> positions (n, n_c, 3), normals (n, n_c, 3)."""
        d = self.directions()
        pos = self.positions[None] + np.einsum("skj,kjx->skx", offsets, d)
        nrm = np.broadcast_to(self.frames[:, :, 0], pos.shape).copy()
        return pos, nrm


class ObjectSurface:
    """Move contacts on an object's surface (:class:`graspforce.objects.Shape`).

    Contacts farther than 1 mm from the surface (none in the paper's scenarios) fall back
    to the tangent plane; :attr:`fallback` lists them.
    """

    name = "object surface (normal follows the surface)"

    def __init__(self, shape: Any, positions: np.ndarray, frames: np.ndarray) -> None:
        self.shape = shape
        self.plane = TangentPlane(positions, frames)
        self.points: list[Any] = []
        self.fallback: list[int] = []
        for i, p in enumerate(np.asarray(positions, float)):
            sp = shape.closest_point(p)
            if np.linalg.norm(sp.position - p) > _ON_SURFACE_TOL:
                self.fallback.append(i)
                sp = None
            self.points.append(sp)

    def directions(self) -> np.ndarray:
        d = self.plane.directions()
        for i, sp in enumerate(self.points):
            if sp is not None:
                d[i] = np.stack([sp.tangent_u, sp.tangent_v])
        return d

    def move(self, offsets: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        pos, nrm = self.plane.move(offsets)
        for i, sp in enumerate(self.points):
            if sp is None:
                continue
            for k in range(offsets.shape[0]):
                du, dv = offsets[k, i]
                q = self.shape.offset(sp, du, dv)
                pos[k, i] = q.position
                nrm[k, i] = q.normal
        return pos, nrm


@dataclass
class GraspModel:
    """What the perturbation needs to know about one planned grasp.

    ``problem`` must carry its :class:`~graspforce.Grasp` (contact positions and frames);
    ``jv``, ``jw`` (n_c, 3, k) are the planned contacts' point Jacobians [m/rad], [1] in the
    grasp frame (``None`` without a hand; ``jw`` may be ``None`` when only ``jv`` is known).
    """

    name: str
    problem: ForceProblem
    wrench: np.ndarray
    surface: Any
    jv: np.ndarray | None = None
    jw: np.ndarray | None = None
    notes: list[str] = field(default_factory=list)
    jw_fixed: np.ndarray | None = None
    hand_pose: Any = None  # readings.HandPose of a scenario (criterion "reach"), else None

    def __post_init__(self) -> None:
        if self.problem.grasp is None:
            raise InputError(
                "robustness needs contact positions: build the problem from a graspforce.Grasp "
                "(a problem made from a raw grasp matrix cannot be perturbed)"
            )
        if self.problem.actuation is not None:
            # the contacts move on the object, the hand's posture does not: the actuation
            # (moment arms, servo bounds, springs, all functions of the posture) stays
            self.notes.append("actuation held at the planned posture")
        self.wrench = self.problem.check_wrench(self.wrench)

    # picklable for worker processes: drop the problem's cached solvers
    def __getstate__(self) -> dict[str, Any]:
        state = dict(self.__dict__)
        state["problem"] = self.problem.with_options()
        return state

    @property
    def grasp(self) -> Grasp:
        return self.problem.grasp  # type: ignore[return-value]

    @property
    def n_contacts(self) -> int:
        return self.problem.n_contacts

    @property
    def can_follow(self) -> bool:
        return self.jv is not None and self.jw is not None

    @classmethod
    def from_problem(
        cls, problem: ForceProblem, wrench: ArrayLike, name: str = "grasp", shape: Any = None
    ) -> GraspModel:
        """A model from a problem (e.g. a grasp file): tangent-plane surface unless ``shape``.

        With a Jacobian, the point Jacobians are recovered as Jv_i = R_i J_i[:3] and, for a
        soft contact, Jw_i ~ n_i (J_i[3]) (only its normal component is known), so only
        ``jacobian="fixed"`` is available.
        """
        grasp = problem.grasp
        if grasp is None:
            raise InputError(
                "robustness needs contact positions: build the problem from a graspforce.Grasp"
            )
        pos = np.array([c.position for c in grasp.contacts])
        frames = grasp.frames
        surface = TangentPlane(pos, frames) if shape is None else ObjectSurface(shape, pos, frames)
        jv = jw = None
        notes = []
        if problem.jacobian is not None:
            J = problem.jacobian
            k = J.shape[1]
            jv = np.zeros((problem.n_contacts, 3, k))
            jw = np.zeros((problem.n_contacts, 3, k))
            for i in range(problem.n_contacts):
                o = problem.offsets[i]
                jv[i] = frames[i] @ J[o : o + 3]
                if problem.models[i].soft:
                    jw[i] = np.outer(frames[i][:, 0], J[o + 3])
            notes.append("hand Jacobian held fixed (no link information): jacobian='fixed'")
        model = cls(name, problem, wrench, surface, jv, None, notes, jw_fixed=jw)
        if shape is None:
            model.notes.append(
                "no object geometry: contacts move in their tangent planes, normals fixed"
            )
        return model

    def fixed_jw(self) -> np.ndarray | None:
        """The angular Jacobian used to re-express soft rows in ``"fixed"`` mode."""
        return self.jw if self.jw is not None else self.jw_fixed


@dataclass(frozen=True)
class Perturbation:
    """Distribution of the contact offsets and (optionally) friction; see module docstring.

    sigma, mean : [m] scalar, (n_c,) per contact or (n_c, 2) per contact and direction.
    jacobian : ``"follow"``, ``"fixed"`` or ``"auto"`` (follow when the hand's link
        Jacobians are known, else fixed).
    mu_cv : coefficient of variation of each contact's friction (0 = friction known).
    """

    sigma: ArrayLike = DEFAULT_SIGMA
    mean: ArrayLike = 0.0
    jacobian: str = "auto"
    mu_cv: float = 0.0

    def __post_init__(self) -> None:
        s = np.asarray(self.sigma, dtype=float)
        if not np.all(np.isfinite(s)) or np.any(s < 0):
            raise InputError(
                f"sigma (SD of contact offsets) must be finite and >= 0 [m], got {self.sigma!r}"
            )
        m = np.asarray(self.mean, dtype=float)
        if not np.all(np.isfinite(m)):
            raise InputError(f"mean offsets must be finite [m], got {self.mean!r}")
        if self.jacobian not in ("follow", "fixed", "auto"):
            raise InputError(f"jacobian must be 'follow', 'fixed' or 'auto', got {self.jacobian!r}")
        cv = float(self.mu_cv)
        if not np.isfinite(cv) or cv < 0:
            raise InputError(f"mu_cv (friction CV) must be finite and >= 0, got {self.mu_cv!r}")

    @staticmethod
    def _per_offset(name: str, value: object, nc: int) -> np.ndarray:
        a = np.asarray(value, dtype=float)
        if a.ndim == 0:
            return np.full((nc, 2), float(a))
        if a.shape == (nc,):
            return np.repeat(a[:, None], 2, axis=1)
        if a.shape == (nc, 2):
            return a.copy()
        raise InputError(
            f"{name} must be a scalar, one value per contact ({nc},) or per contact and "
            f"direction ({nc}, 2), got shape {a.shape}"
        )

    def variables(self, nc: int) -> tuple[list[str], np.ndarray, list[str], np.ndarray, np.ndarray]:
        """(names, contact index (d,), kind, means (d,), SDs (d,)) of the random variables.

        Order: u_1, v_1, ..., u_nc, v_nc, then (mu_cv > 0) y_1, ..., y_nc.
        """
        s = self._per_offset("sigma", self.sigma, nc).ravel()
        m = self._per_offset("mean", self.mean, nc).ravel()
        names = [f"c{i + 1}_{d}" for i in range(nc) for d in ("u", "v")]
        kind = [d for _ in range(nc) for d in ("u", "v")]
        contact = np.repeat(np.arange(nc), 2)
        if self.mu_cv > 0:
            b2 = np.log1p(self.mu_cv**2)
            names += [f"c{i + 1}_mu" for i in range(nc)]
            kind += ["mu"] * nc
            contact = np.concatenate([contact, np.arange(nc)])
            m = np.concatenate([m, np.full(nc, -b2 / 2.0)])
            s = np.concatenate([s, np.full(nc, np.sqrt(b2))])
        return names, contact, kind, m, s

    def draw(self, nc: int, rng: np.random.Generator, n: int) -> np.ndarray:
        """x (n, d): n independent draws of every variable."""
        _, _, _, m, s = self.variables(nc)
        return m + s * rng.standard_normal((n, m.size))

    def apply(self, model: GraspModel, x: np.ndarray) -> Sample:
        """The perturbed grasps of the draws ``x`` (n, d) (see :class:`Sample`)."""
        return Sample.build(model, self, np.atleast_2d(x))


def _frames(normals: np.ndarray, t_ref: np.ndarray) -> np.ndarray:
    """(n, nc, 3, 3) frames [n t o]: t = planned t projected onto the new tangent plane."""
    n = normals / np.linalg.norm(normals, axis=-1, keepdims=True)
    t = t_ref[None] - np.sum(t_ref[None] * n, axis=-1, keepdims=True) * n
    t /= np.linalg.norm(t, axis=-1, keepdims=True)
    o = np.cross(n, t)
    return np.stack([n, t, o], axis=-1)


@dataclass
class Sample:
    """A batch of perturbed grasps: everything the criteria need, per draw.

    positions (n, nc, 3) [m], frames (n, nc, 3, 3), mu (n, nc) and torsion (n, nc) [m] (true,
    not divided by the friction safety factor), G (n, 6, m), J (n, m, k) or None.
    """

    x: np.ndarray
    positions: np.ndarray
    frames: np.ndarray
    mu: np.ndarray
    torsion: np.ndarray
    G: np.ndarray
    J: np.ndarray | None

    @classmethod
    def build(cls, model: GraspModel, pert: Perturbation, x: np.ndarray) -> Sample:
        p = model.problem
        nc = p.n_contacts
        n = x.shape[0]
        offsets = x[:, : 2 * nc].reshape(n, nc, 2)
        pos, nrm = model.surface.move(offsets)
        t_ref = model.grasp.frames[:, :, 1]
        R = _frames(nrm, t_ref)
        mu = np.broadcast_to(p.mu_given, (n, nc)).copy()
        tors = np.broadcast_to(p.torsion_given, (n, nc)).copy()
        if pert.mu_cv > 0:
            f = np.exp(x[:, 2 * nc : 3 * nc])
            mu *= f
            tors *= f
        G = np.zeros((n, 6, p.n_vars))
        r = pos - model.grasp.center
        for i in range(nc):
            o = p.offsets[i]
            Ri = R[:, i]
            G[:, :3, o : o + 3] = Ri
            G[:, 3:, o : o + 3] = np.cross(r[:, i, :, None], Ri, axis=1)
            if p.models[i].soft:
                G[:, 3:, o + 3] = Ri[:, :, 0]
        J = None
        if p.jacobian is not None:
            follow = pert.jacobian == "follow" or (pert.jacobian == "auto" and model.can_follow)
            if follow and not model.can_follow:
                raise InputError(
                    f"{model.name}: jacobian='follow' needs the hand's link Jacobians; "
                    "this grasp has none (use jacobian='fixed')"
                )
            jv = model.jv
            jw = model.jw if follow else model.fixed_jw()
            k = p.jacobian.shape[1]
            J = np.zeros((n, p.n_vars, k))
            d = pos - np.array([c.position for c in model.grasp.contacts])[None]
            for i in range(nc):
                o = p.offsets[i]
                jvi = np.broadcast_to(jv[i], (n, 3, k))
                if follow:  # Jv' = Jv - [d]_x Jw = Jv - d x Jw (column-wise)
                    jvi = jvi - np.cross(d[:, i, :, None], jw[i][None], axis=1)
                J[:, o : o + 3] = np.einsum("sxa,sxk->sak", R[:, i], jvi)
                if p.models[i].soft and jw is not None:
                    J[:, o + 3] = np.einsum("sx,xk->sk", R[:, i, :, 0], jw[i])
        return cls(x, pos, R, mu, tors, G, J)

    def __len__(self) -> int:
        return self.x.shape[0]

"""A hand described in MJCF or URDF, read through MuJoCo: joints, torque limits, Jacobians.

Joints: every hinge or slide joint of the model is the hand's, in the model's order (MuJoCo
numbers joints depth first through the body tree); free joints belong to objects and are
left out; ball joints are refused. ``q`` [rad or m] holds one value per hand joint.

Torque limits (joint space, ``actuation == "joint"``): an actuator whose transmission is one
hand joint adds ``gear · [f_lo, f_hi]`` to that joint, where the actuator force range is the
intersection of

* ``gain · ctrlrange`` for a motor (fixed gain, no bias) with ``ctrllimited``, and
* ``forcerange`` when ``forcelimited``;

a position/velocity servo without ``forcerange`` is unbounded (±inf). Several actuators on one
joint add up; a joint's own ``actuatorfrcrange`` (``actuatorfrclimited``) then clips the sum.
In a model with actuators, a joint no actuator reaches is passive: limits [0, 0]. A model
without any actuator has unlimited torques (``actuation == "none"``).

Coupled actuation (``actuation == "coupled"``: a tendon, site, slider-crank or body
transmission, or an actuator on a joint of the hand through ``jointinparent``): generalised
joint forces are ``τ = Mᵀ f`` with ``M`` (n_u, n) the actuator moment matrix (MuJoCo's
``actuator_moment``, gear included) and ``f`` the actuator forces, whose limits are the ones
above without the gear. With a square, invertible ``M`` the problem's "Jacobian" becomes the
actuator Jacobian ``J_a = J M⁻¹`` so that ``J_aᵀ λ = f`` and the limits act on ``f``. A hand
with fewer actuators than joints (underactuated) is refused: its statics need the equality
``Jᵀλ = Mᵀ f`` with free ``f``, which :class:`graspforce.ForceProblem` cannot state.

Contact Jacobian (graspforce's convention, :mod:`graspforce.scenarios`): for contact i at the
world point p_i on body b_i with frame R_i = [n t o] (n into the object),
rows ``R_iᵀ Jv(p_i)`` and, for a soft contact, ``n_iᵀ Jw``; ``Jv``, ``Jw`` are MuJoCo's
``mj_jac`` restricted to the hand's degrees of freedom, so ``τ = Jᵀ λ`` [N·m] is the joint
torque that presses with λ.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field

import numpy as np

from graspforce.errors import DimensionError, InputError

from ._require import mujoco

__all__ = ["MujocoHand", "load_hand"]


@dataclass
class MujocoHand:
    """A hand read from a MuJoCo model (see the module docstring).

    Attributes:
        model: the ``mujoco.MjModel``.
        joint_names, joint_ids, qpos_adr, dof_adr: the hand joints in model order.
        kinds: ``"hinge"`` or ``"slide"`` per joint.
        lower, upper: joint limits [rad or m] (±inf when not limited).
        actuation: ``"joint"``, ``"coupled"`` or ``"none"``.
        torque_lower, torque_upper: per joint (joint, none) or per actuator (coupled)
            [N·m or N].
        actuator_names: the actuators, model order.
        base_body: id of the hand's root body (its frame is the "hand base").
        bodies: ids of the bodies that belong to the hand.
        source: the file it came from (or ``"<MjModel>"``).
    """

    model: object
    joint_names: list[str]
    joint_ids: np.ndarray
    qpos_adr: np.ndarray
    dof_adr: np.ndarray
    kinds: list[str]
    lower: np.ndarray
    upper: np.ndarray
    actuation: str
    torque_lower: np.ndarray
    torque_upper: np.ndarray
    actuator_names: list[str]
    base_body: int
    bodies: frozenset[int] = field(repr=False)
    source: str = "<MjModel>"
    xml: str | None = field(default=None, repr=False)  # MJCF text when not from a file
    chosen: tuple = field(default=(None, None), repr=False)  # (joints, base) as given

    @property
    def dof(self) -> int:
        return len(self.joint_names)

    def check_q(self, q) -> np.ndarray:
        """``q`` as a finite float64 vector with one entry per hand joint."""
        try:
            arr = np.asarray(q, dtype=float).reshape(-1)
        except (TypeError, ValueError) as e:
            raise InputError(f"posture q must be numbers, got {q!r}") from e
        if arr.shape != (self.dof,):
            raise DimensionError(
                f"posture q must have {self.dof} entries (the hand joints "
                f"{', '.join(self.joint_names)}), got {arr.size}"
            )
        if not np.all(np.isfinite(arr)):
            raise InputError("posture q must be finite")
        return arr

    def body_id(self, name: str) -> int:
        """Id of the body ``name``; InputError listing the bodies when there is none."""
        mj = mujoco()
        if not isinstance(name, str):
            raise InputError(f"body name must be a string, got {name!r}")
        i = mj.mj_name2id(self.model, mj.mjtObj.mjOBJ_BODY, name)
        if i < 0:
            names = [self.model.body(k).name for k in range(self.model.nbody)]
            raise InputError(f"no body named {name!r}; the model's bodies: {', '.join(names)}")
        return int(i)

    def data(self, q, qpos0=None):
        """A ``mujoco.MjData`` at posture ``q`` (other coordinates from ``qpos0``), forwarded."""
        mj = mujoco()
        q = self.check_q(q)
        d = mj.MjData(self.model)
        d.qpos[:] = self.model.qpos0 if qpos0 is None else qpos0
        d.qpos[self.qpos_adr] = q
        mj.mj_forward(self.model, d)
        return d

    def point_jacobian(self, d, body: int, point) -> tuple[np.ndarray, np.ndarray]:
        """(Jv, Jw), each (3, dof), of the world point ``point`` [m] moving with ``body``."""
        mj = mujoco()
        jp = np.zeros((3, self.model.nv))
        jr = np.zeros((3, self.model.nv))
        mj.mj_jac(self.model, d, jp, jr, np.asarray(point, dtype=float), int(body))
        return jp[:, self.dof_adr], jr[:, self.dof_adr]

    def contact_jacobian(self, d, bodies, points, frames, models) -> np.ndarray:
        """Joint-space hand Jacobian in contact frames, shape (Σ rows, dof)."""
        rows = []
        for b, p, r, md in zip(bodies, points, frames, models):
            jv, jw = self.point_jacobian(d, b, p)
            rows.append(np.asarray(r).T @ jv)
            if md == "soft":
                rows.append((np.asarray(r)[:, 0] @ jw)[None, :])
        return np.vstack(rows)

    def moment_matrix(self, d) -> np.ndarray:
        """Actuator moment matrix M (n_u, dof) at ``d`` (gear included): τ = Mᵀ f."""
        mj = mujoco()
        m = self.model
        dense = np.zeros((m.nu, m.nv))
        if m.nu:
            mj.mju_sparse2dense(
                dense, d.actuator_moment, d.moment_rownnz, d.moment_rowadr, d.moment_colind
            )
        return dense[:, self.dof_adr]

    def problem_jacobian(self, d, jac: np.ndarray) -> np.ndarray:
        """The Jacobian the force problem uses: ``J`` (joint) or ``J M⁻¹`` (coupled)."""
        if self.actuation != "coupled":
            return jac
        mom = self.moment_matrix(d)
        if np.linalg.matrix_rank(mom) < self.dof:
            raise InputError(
                "the actuator moment matrix is singular at this posture; coupled torque "
                "limits cannot be mapped"
            )
        return np.linalg.solve(mom.T, jac.T).T

    def describe(self) -> str:
        lines = [
            f"hand from {self.source}: {self.dof} joints, actuation {self.actuation}, "
            f"{len(self.actuator_names)} actuators"
        ]
        for i, n in enumerate(self.joint_names):
            unit = "deg" if self.kinds[i] == "hinge" else "mm"
            s = np.degrees(1.0) if unit == "deg" else 1e3
            lines.append(
                f"  {n:20s} {self.kinds[i]:6s} [{self.lower[i] * s:8.2f}, "
                f"{self.upper[i] * s:8.2f}] {unit}"
            )
        space = "joint" if self.actuation != "coupled" else "actuator"
        names = self.joint_names if self.actuation != "coupled" else self.actuator_names
        for n, lo, hi in zip(names, self.torque_lower, self.torque_upper):
            lines.append(f"  {space} {n:20s} force/torque [{lo:.4g}, {hi:.4g}]")
        return "\n".join(lines)


def _load_model(path_or_model):
    mj = mujoco()
    if isinstance(path_or_model, mj.MjModel):
        return path_or_model, "<MjModel>"
    if not isinstance(path_or_model, str | os.PathLike):
        raise InputError(
            f"a hand is an MJCF or URDF file path or a mujoco.MjModel, got "
            f"{type(path_or_model).__name__}"
        )
    path = os.fspath(path_or_model)
    if not os.path.isfile(path):
        raise InputError(f"hand model file {path!r} does not exist")
    try:
        return mj.MjModel.from_xml_path(path), path
    except ValueError as e:  # MuJoCo's parser and compiler errors
        msg = " ".join(str(e).split())
        raise InputError(f"{path}: not a valid MJCF/URDF model: {msg}") from e


def _actuator_range(m, a: int) -> tuple[float, float]:
    """Actuator force bounds [N or N·m] before the gear (module docstring)."""
    mj = mujoco()
    lo, hi = -np.inf, np.inf
    motor = (
        m.actuator_gaintype[a] == mj.mjtGain.mjGAIN_FIXED
        and m.actuator_biastype[a] == mj.mjtBias.mjBIAS_NONE
        and m.actuator_dyntype[a] == mj.mjtDyn.mjDYN_NONE
    )
    if motor and m.actuator_ctrllimited[a]:
        c = m.actuator_gainprm[a, 0] * m.actuator_ctrlrange[a]
        lo, hi = float(min(c)), float(max(c))
    if m.actuator_forcelimited[a]:
        lo = max(lo, float(m.actuator_forcerange[a, 0]))
        hi = min(hi, float(m.actuator_forcerange[a, 1]))
    return lo, hi


def _joint_limits(m, jids, has_act: bool):
    """Joint torque limits in joint space [N·m or N] (module docstring)."""
    mj = mujoco()
    index = {int(j): k for k, j in enumerate(jids)}
    lo = np.zeros(len(jids)) if has_act else np.full(len(jids), -np.inf)
    hi = np.zeros(len(jids)) if has_act else np.full(len(jids), np.inf)
    for a in range(m.nu):
        if m.actuator_trntype[a] != mj.mjtTrn.mjTRN_JOINT:
            continue
        k = index.get(int(m.actuator_trnid[a, 0]))
        if k is None:
            continue
        flo, fhi = _actuator_range(m, a)
        g = float(m.actuator_gear[a, 0])
        t = (g * flo, g * fhi) if g >= 0 else (g * fhi, g * flo)
        lo[k] += t[0]
        hi[k] += t[1]
    for k, j in enumerate(jids):
        if m.jnt_actfrclimited[j]:
            lo[k] = max(lo[k], float(m.jnt_actfrcrange[j, 0]))
            hi[k] = min(hi[k], float(m.jnt_actfrcrange[j, 1]))
    return lo, hi


_HINGE_SLIDE = ("hinge", "slide")


def _kind(m, j: int) -> str:
    mj = mujoco()
    t = int(m.jnt_type[j])
    return {int(mj.mjtJoint.mjJNT_HINGE): "hinge", int(mj.mjtJoint.mjJNT_SLIDE): "slide",
            int(mj.mjtJoint.mjJNT_BALL): "ball"}.get(t, "free")  # fmt: skip


def _actuated_bodies(m) -> set[int]:
    """Bodies whose joints some actuator moves at ``qpos0`` (nonzero moment), and the bodies
    of site transmissions: where the hand is."""
    mj = mujoco()
    if not m.nu:
        return set()
    d = mj.MjData(m)
    mj.mj_fwdPosition(m, d)
    dense = np.zeros((m.nu, m.nv))
    mj.mju_sparse2dense(dense, d.actuator_moment, d.moment_rownnz, d.moment_rowadr,
                        d.moment_colind)  # fmt: skip
    out = {int(m.dof_bodyid[v]) for v in np.nonzero(np.any(dense != 0, axis=0))[0]}
    for a in range(m.nu):
        if m.actuator_trntype[a] == mj.mjtTrn.mjTRN_SITE:
            out.add(int(m.site_bodyid[m.actuator_trnid[a, 0]]))
    return out


def _named_joints(m, joints) -> list[int]:
    mj = mujoco()
    if isinstance(joints, str) or not hasattr(joints, "__iter__"):
        raise InputError(f"joints= must be a list of joint names, got {joints!r}")
    out = []
    for name in joints:
        j = mj.mj_name2id(m, mj.mjtObj.mjOBJ_JOINT, str(name))
        if j < 0:
            names = [m.joint(k).name for k in range(m.njnt)]
            raise InputError(f"no joint named {name!r}; the model's joints: {', '.join(names)}")
        if _kind(m, j) not in _HINGE_SLIDE:
            raise InputError(
                f"joint {name!r} is a {_kind(m, j)} joint; hand joints are hinges or slides"
            )
        out.append(int(j))
    if not out:
        raise InputError("joints= is empty: name at least one hand joint")
    return sorted(set(out))


def _hand_joints(m, joints=None, base: int | None = None, exclude=frozenset()):
    """The hand's joint ids and kinds (module docstring): ``joints`` by name, else the hinge
    and slide joints of the body trees that hold an actuated joint (every tree without a
    free root when the model has no actuator), inside ``base``'s subtree below ``base``
    when given, never on a body of ``exclude`` (the object)."""
    if joints is not None:
        jids = _named_joints(m, joints)
    else:
        trees = {_root(m, b) for b in _actuated_bodies(m)}
        if not trees:  # no actuator: every tree that is not a free object
            trees = {_root(m, int(m.jnt_bodyid[j])) for j in range(m.njnt)
                     if _kind(m, j) in _HINGE_SLIDE}  # fmt: skip
            trees = {r for r in trees if _free_root(m, r) is None or m.nu}
        bodies = frozenset().union(*(_subtree(m, r) for r in trees)) if trees else frozenset()
        jids = [j for j in range(m.njnt)
                if _kind(m, j) in _HINGE_SLIDE and int(m.jnt_bodyid[j]) in bodies]  # fmt: skip
        for j in range(m.njnt):
            if _kind(m, j) == "ball" and int(m.jnt_bodyid[j]) in bodies:
                raise InputError(
                    f"joint {m.joint(j).name!r} is a ball joint; hands must use hinge or "
                    "slide joints (or name the hand joints with joints=)"
                )
    if base is not None:
        below = _subtree(m, base) - {base}
        jids = [j for j in jids if int(m.jnt_bodyid[j]) in below]
    jids = [j for j in jids if int(m.jnt_bodyid[j]) not in exclude]
    if not jids:
        raise InputError(
            "the model has no hinge or slide joint for the hand: it has no hand to load"
        )
    return np.array(jids, dtype=int), [_kind(m, j) for j in jids]


def _free_root(m, root: int):
    mj = mujoco()
    for j in range(m.njnt):
        if m.jnt_bodyid[j] == root and m.jnt_type[j] == mj.mjtJoint.mjJNT_FREE:
            return j
    return None


def _root(m, body: int) -> int:
    while m.body_parentid[body] != 0:
        body = int(m.body_parentid[body])
    return body


def _subtree(m, root: int) -> frozenset[int]:
    out = {root}
    for b in range(root + 1, m.nbody):
        if int(m.body_parentid[b]) in out:
            out.add(b)
    return frozenset(out)


def load_hand(
    path_or_model, joints=None, base=None, *, xml: str | None = None, exclude=frozenset()
) -> MujocoHand:
    """Load a hand from an MJCF or URDF file or a ``mujoco.MjModel`` (module docstring).

    Args:
        path_or_model: the model file or a compiled ``mujoco.MjModel``.
        joints: optional hand joint names (hinge or slide); default: the hinge and slide
            joints of the body trees holding an actuated joint.
        base: optional body name: the hand's root; its joints and every joint above it (an
            arm) are fixed, its frame is the hand base.
        exclude: body ids never part of the hand (:func:`grasp_at` passes the object's).

    Raises:
        InputError: a missing or invalid file, a ball joint, no hand joint, an unknown joint
            or base, or a hand root with a free joint.
        MissingExtraError: MuJoCo is not installed.
    """
    m, source = _load_model(path_or_model)
    base_id = None
    if base is not None:
        base_id = _body_named(m, base)
    jids, kinds = _hand_joints(m, joints, base_id, frozenset(exclude))
    roots = sorted({_root(m, int(m.jnt_bodyid[j])) for j in jids})
    free_roots = [b for b in roots if _free_root(m, b) is not None]
    if free_roots and base_id is None:
        raise InputError(
            f"the hand's root body {m.body(free_roots[0]).name!r} has a free joint; fix the "
            "hand base to the world (objects carry free joints, hands do not) or give base="
        )
    if base_id is not None:
        base_body, bodies = base_id, _subtree(m, base_id)
    else:
        # the hand base is its root body when that body is welded to the world, else the world
        moving_root = any(int(m.jnt_bodyid[j]) in roots for j in jids)
        base_body = roots[0] if len(roots) == 1 and not moving_root else 0
        bodies = frozenset().union(*(_subtree(m, r) for r in roots))
    bodies = frozenset(bodies) - frozenset(exclude)
    limited = m.jnt_limited[jids].astype(bool)
    lower = np.where(limited, m.jnt_range[jids, 0], -np.inf)
    upper = np.where(limited, m.jnt_range[jids, 1], np.inf)
    mj = mujoco()
    coupled = any(m.actuator_trntype[a] != mj.mjtTrn.mjTRN_JOINT for a in range(m.nu))
    if coupled:
        rng = np.array([_actuator_range(m, a) for a in range(m.nu)]).reshape(-1, 2)
        tl, tu, actuation = rng[:, 0], rng[:, 1], "coupled"
    else:
        tl, tu = _joint_limits(m, jids, m.nu > 0)
        limited = m.nu > 0 or bool(np.any(np.isfinite(tl)) or np.any(np.isfinite(tu)))
        actuation = "joint" if limited else "none"
    return MujocoHand(
        model=m,
        joint_names=[m.joint(int(j)).name or f"joint{j}" for j in jids],
        joint_ids=jids,
        qpos_adr=m.jnt_qposadr[jids].astype(int),
        dof_adr=m.jnt_dofadr[jids].astype(int),
        kinds=kinds,
        lower=lower,
        upper=upper,
        actuation=actuation,
        torque_lower=tl,
        torque_upper=tu,
        actuator_names=[m.actuator(a).name or f"actuator{a}" for a in range(m.nu)],
        base_body=base_body,
        bodies=bodies,
        source=source,
        xml=xml,
        chosen=(None if joints is None else tuple(joints), base),
    )


def _body_named(m, name) -> int:
    mj = mujoco()
    i = mj.mj_name2id(m, mj.mjtObj.mjOBJ_BODY, str(name))
    if i < 0:
        names = [m.body(k).name for k in range(m.nbody)]
        raise InputError(f"no body named {name!r}; the model's bodies: {', '.join(names)}")
    return int(i)

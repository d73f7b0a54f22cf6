"""Contacts of a MuJoCo hand with an object at a posture, and the force problem they make.

:func:`grasp_at` poses the model (``qpos0``, or a keyframe, the hand posture ``q`` and
optionally ``object_pose``), runs MuJoCo's collision detection and keeps every contact between
a geom of the object's body subtree and a geom of the hand:

* position: MuJoCo's contact point (midway between the two surfaces) [m];
* normal: MuJoCo's contact normal, turned to point INTO the object;
* tangent t: MuJoCo's first contact tangent (so o = n × t);
* μ = the pair's sliding friction (``friction[0]``); condim 4 or 6 makes a soft-finger contact
  with μ_t = the pair's torsional friction (``friction[2]``) [m]; condim 1 (frictionless) is
  refused (graspforce needs μ > 0).

Geoms within ``tolerance`` [m] of the object count as touching (MuJoCo's geom margin is
raised to it for the detection only, on a copy of the model). Contacts may instead be given
as ``(body, local point, local normal)`` in the body's own frame (normal out of the finger,
i.e. into the object).

Frame: everything (positions, normals, the load) is in MuJoCo's world frame; the grasp's
centre is the object's centre of mass (``subtree_com``), its mass ``body_subtreemass``, its
weight ``[m·g_model; 0]`` with ``g_model = opt.gravity``.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field

import numpy as np

from graspforce.core.contact import Contact
from graspforce.core.contact_model import ContactModel
from graspforce.core.grasp import Grasp
from graspforce.core.problem import ForceProblem
from graspforce.errors import DimensionError, InputError

from ._require import mujoco
from .hand import MujocoHand, _subtree, load_hand

__all__ = ["MujocoScenario", "grasp_at"]


@dataclass(frozen=True)
class MujocoScenario:
    """A grasp of a MuJoCo hand at a posture (world frame, SI units); like ``paper_grasp``'s."""

    name: str
    model: str  # "hard", "soft" or "mixed"
    problem: ForceProblem
    weight: np.ndarray  # (6,) gravity wrench on the object about its COM [N, N·m]
    gravity: np.ndarray  # (3,) gravity vector of the model [m/s²]
    q: np.ndarray  # (dof,) hand posture
    hand: MujocoHand
    object_body: int
    object_name: str
    mass: float  # [kg]
    contacts: list[Contact]
    grasp: Grasp
    contact_bodies: list[int]  # hand body per contact
    contact_local: list[np.ndarray]  # contact point in that body's frame [m]
    qpos: np.ndarray = field(repr=False)  # the full MuJoCo qpos of the posture
    joint_jacobian: np.ndarray = field(repr=False)  # (rows, dof) joint-space J (τ = Jᵀλ)

    def describe(self) -> str:
        m = self.hand.model
        lines = [
            f"{self.name}: object {self.object_name!r}, mass {self.mass:.4g} kg, "
            f"{len(self.contacts)} contacts ({self.model}), hand {self.hand.dof} joints"
        ]
        for i, (c, b) in enumerate(zip(self.contacts, self.contact_bodies), start=1):
            extra = f", mu_t {c.torsion * 1e3:.2f} mm" if c.model.soft else ""
            lines.append(
                f"  {i:2d} {m.body(b).name:16s} p = {np.round(c.position, 4)} "
                f"n = {np.round(c.normal, 3)} mu {c.mu:.3g}{extra}"
            )
        return "\n".join(lines)


def _free_joint(m, body: int):
    mj = mujoco()
    for j in range(m.njnt):
        if m.jnt_bodyid[j] == body and m.jnt_type[j] == mj.mjtJoint.mjJNT_FREE:
            return j
    return None


def _start_qpos(hand: MujocoHand, q, keyframe):
    m = hand.model
    if keyframe is None:
        qpos = m.qpos0.copy()
    else:
        mj = mujoco()
        k = keyframe
        if isinstance(keyframe, str):
            k = mj.mj_name2id(m, mj.mjtObj.mjOBJ_KEY, keyframe)
            if k < 0:
                names = [m.key(i).name for i in range(m.nkey)]
                raise InputError(f"no keyframe named {keyframe!r}; the model has {names}")
        if not (isinstance(k, int | np.integer) and 0 <= k < m.nkey):
            raise InputError(f"keyframe must be a name or an index in 0..{m.nkey - 1}")
        qpos = m.key_qpos[int(k)].copy()
    q = hand.check_q(q)
    bad = np.nonzero((q < hand.lower - 1e-9) | (q > hand.upper + 1e-9))[0]
    if bad.size:
        i = int(bad[0])
        raise InputError(
            f"posture: joint {hand.joint_names[i]!r} = {q[i]:.6g} outside its limits "
            f"[{hand.lower[i]:.6g}, {hand.upper[i]:.6g}]"
        )
    qpos[hand.qpos_adr] = q
    return qpos, q


def _set_object_pose(m, qpos, obj: int, object_pose):
    if object_pose is None:
        return
    j = _free_joint(m, obj)
    if j is None:
        raise InputError("object_pose needs an object with a free joint")
    try:
        pose = np.asarray(object_pose, dtype=float).reshape(-1)
    except (TypeError, ValueError) as e:
        raise InputError("object_pose must be 7 numbers: position [m] and quaternion wxyz") from e
    if pose.shape != (7,) or not np.all(np.isfinite(pose)):
        raise DimensionError("object_pose must be 7 finite numbers: x y z [m], qw qx qy qz")
    nq = np.linalg.norm(pose[3:])
    if nq < 1e-12:
        raise InputError("object_pose: the quaternion must not be zero")
    pose[3:] /= nq
    a = int(m.jnt_qposadr[j])
    qpos[a : a + 7] = pose


def _object_geoms(m, obj: int) -> set[int]:
    bodies = _subtree(m, obj)
    return {g for g in range(m.ngeom) if int(m.geom_bodyid[g]) in bodies}


def _detected(hand: MujocoHand, qpos, obj: int, tolerance: float):
    """MuJoCo's contacts hand-object: (body, point, normal into object, tangent, mu, mu_t)."""
    mj = mujoco()
    m = copy.deepcopy(hand.model)
    ogeoms = _object_geoms(m, obj)
    for g in ogeoms:
        m.geom_margin[g] = max(m.geom_margin[g], tolerance)
    d = mj.MjData(m)
    d.qpos[:] = qpos
    mj.mj_forward(m, d)
    found = []
    for i in range(d.ncon):
        c = d.contact[i]
        g1, g2 = int(c.geom1), int(c.geom2)
        if g1 in ogeoms and g2 not in ogeoms:
            hand_geom, sign = g2, -1.0
        elif g2 in ogeoms and g1 not in ogeoms:
            hand_geom, sign = g1, 1.0
        else:
            continue
        body = int(m.geom_bodyid[hand_geom])
        if body not in hand.bodies or c.dist > tolerance:
            continue
        frame = np.asarray(c.frame).reshape(3, 3)
        if int(c.dim) == 1:
            raise InputError(
                f"the contact of {m.body(body).name!r} with the object is frictionless "
                "(condim 1); graspforce needs friction (condim 3, 4 or 6)"
            )
        mu_t = float(c.friction[2]) if int(c.dim) >= 4 else None
        found.append((body, np.array(c.pos), sign * frame[0], frame[1], float(c.friction[0]), mu_t))
    return found


def _pair_friction(m, obj: int):
    """(μ, μ_t or None) of the object's first geom: the default for given contacts."""
    g = sorted(_object_geoms(m, obj))
    if not g:
        return 1.0, None
    soft = int(m.geom_condim[g[0]]) >= 4
    return float(m.geom_friction[g[0], 0]), float(m.geom_friction[g[0], 1]) if soft else None


def _given(hand: MujocoHand, d, contacts, obj: int):
    m = hand.model
    mu0, mut0 = _pair_friction(m, obj)
    out = []
    for k, item in enumerate(contacts, start=1):
        try:
            body, lp, ln = item
        except (TypeError, ValueError) as e:
            raise InputError(f"contact {k}: expected (body, local point, local normal)") from e
        b = hand.body_id(body) if isinstance(body, str) else int(body)
        if b not in hand.bodies:
            raise InputError(f"contact {k}: body {m.body(b).name!r} is not part of the hand")
        lp = np.asarray(lp, dtype=float).reshape(-1)
        ln = np.asarray(ln, dtype=float).reshape(-1)
        if lp.shape != (3,) or ln.shape != (3,):
            raise DimensionError(f"contact {k}: local point and normal must be 3-vectors")
        rot = np.asarray(d.xmat[b]).reshape(3, 3)
        p = np.asarray(d.xpos[b]) + rot @ lp
        n = rot @ ln
        out.append((b, p, n, None, mu0, mut0))
    return out


def _sites(hand: MujocoHand, d, obj: int):
    """Contacts from sites ``contact_1``, ``contact_2``, ... (x axis n, y axis t), as export
    writes them."""
    mj = mujoco()
    m = hand.model
    mu0, mut0 = _pair_friction(m, obj)
    out = []
    while True:
        s = mj.mj_name2id(m, mj.mjtObj.mjOBJ_SITE, f"contact_{len(out) + 1}")
        if s < 0:
            break
        b = int(m.site_bodyid[s])
        if b not in hand.bodies:
            raise InputError(f"site contact_{len(out) + 1} is not on a hand body")
        r = np.asarray(d.site_xmat[s]).reshape(3, 3)
        out.append((b, np.array(d.site_xpos[s]), r[:, 0], r[:, 1], mu0, mut0))
    if not out:
        raise InputError("contacts='sites' needs sites named contact_1, contact_2, ...")
    return out


def _with_object(hand: MujocoHand, shape, name: str, mu, torsion, model) -> MujocoHand:
    """The hand's model plus ``shape`` (a graspforce Box or Cylinder, world frame) as a free
    body ``name`` with μ (default 1), condim 4 and μ_t for soft contacts."""
    import os

    from scipy.spatial.transform import Rotation

    from graspforce.objects import Box, Cylinder

    mj = mujoco()
    if not isinstance(shape, Box | Cylinder):
        raise InputError(f"object= must be a graspforce Box or Cylinder, got {shape!r}")
    if hand.xml is not None:
        spec = mj.MjSpec.from_string(hand.xml)
    elif os.path.isfile(hand.source):
        spec = mj.MjSpec.from_file(hand.source)
    else:
        raise InputError("object= needs a hand loaded from a file (its model is rebuilt)")
    if spec.body(name) is not None:
        raise InputError(f"the model already has a body named {name!r}")
    body = spec.worldbody.add_body()
    body.name = name
    body.pos = shape.position
    x, y, z, w = Rotation.from_matrix(shape.rotation).as_quat()
    body.quat = [w, x, y, z]
    body.add_freejoint()
    g = body.add_geom()
    if isinstance(shape, Box):
        g.type, g.size = mj.mjtGeom.mjGEOM_BOX, shape.half
    else:
        g.type, g.size = mj.mjtGeom.mjGEOM_CYLINDER, [shape.radius, shape.length / 2, 0.0]
    g.mass = shape.mass
    kind = ContactModel.parse(model or "hard")
    g.friction = [1.0 if mu is None else float(mu), (torsion or 0.005) if kind.soft else 0.0, 1e-4]
    g.condim = kind.size  # MuJoCo's condim: the force components, 3 HF, 4 SF
    g.priority = 1
    try:
        m = spec.compile()
    except ValueError as e:
        raise InputError(f"cannot add the object to the model: {e}") from e
    return load_hand(m, xml=spec.to_xml())


def _contact(item, model, mu, torsion, k):
    _, p, n, t, mu_pair, mut_pair = item
    md = model if model is not None else ("soft" if mut_pair is not None else "hard")
    m_u = float(mu) if mu is not None else mu_pair
    if md == "soft":
        mt = torsion if torsion is not None else mut_pair
        if mt is None or not mt > 0:
            raise InputError(
                f"contact {k} is soft but has no torsional friction: give torsion= [m] or "
                "condim 4 with friction[1] > 0"
            )
    else:
        mt = None
    if t is not None and abs(np.dot(t, n)) > 0.9 * np.linalg.norm(t) * np.linalg.norm(n):
        t = None
    return Contact(p, n, m_u, model=md, torsion=mt, tangent=t)


def grasp_at(
    hand,
    q,
    object_body: str,
    *,
    contacts=None,
    object=None,
    object_pose=None,
    keyframe=None,
    model: str | None = None,
    mu: float | None = None,
    torsion: float | None = None,
    tolerance: float = 5e-4,
    name: str | None = None,
) -> MujocoScenario:
    """The grasp of ``object_body`` by ``hand`` at posture ``q`` (module docstring).

    Args:
        hand: a :class:`MujocoHand` or anything :func:`load_hand` takes.
        q: (dof,) hand joint values in the model's joint order [rad or m].
        object_body: the object's body name (its subtree is the object).
        object: optional graspforce ``Box`` or ``Cylinder`` (world frame) added to the model
            as the free body ``object_body`` (for a hand file without its object, e.g. a
            URDF); μ from ``mu`` (default 1), soft when ``model="soft"``.
        contacts: optional list of ``(body name, local point [m], local normal)``, or
            ``"sites"`` for sites ``contact_1``, ``contact_2``, ... (x axis = normal, y axis =
            tangent; :func:`graspforce.mujoco.export` writes them); default: MuJoCo's
            collision detection.
        object_pose: optional ``(x, y, z, qw, qx, qy, qz)`` for the object's free joint.
        keyframe: optional keyframe name or index to start from instead of ``qpos0``.
        model: ``"hard"`` or ``"soft"`` for every contact (default: from condim).
        mu, torsion: override μ and μ_t [m] for every contact.
        tolerance: gap [m] under which geoms count as touching.
        name: a label (default: the object's name).

    Raises:
        InputError: a missing body, a posture of the wrong length or outside the limits,
            an object without mass, no contact, a frictionless contact.
    """
    if not isinstance(hand, MujocoHand):
        hand = load_hand(hand)
    if model not in (None, "hard", "soft"):
        raise InputError(f"model must be 'hard', 'soft' or None, got {model!r}")
    if object is not None:
        q = hand.check_q(q)
        hand = _with_object(hand, object, object_body, mu, torsion, model)
    if not (np.isfinite(tolerance) and tolerance >= 0):
        raise InputError(f"tolerance must be a finite gap >= 0 [m], got {tolerance!r}")
    m = hand.model
    obj = hand.body_id(object_body)
    if obj in hand.bodies or obj == 0:
        raise InputError(f"body {object_body!r} is part of the hand (or the world), not an object")
    mass = float(m.body_subtreemass[obj])
    if not mass > 0:
        raise InputError(
            f"object {object_body!r} has no mass: give its geoms a density or its body an "
            "inertial with mass > 0"
        )
    qpos, q = _start_qpos(hand, q, keyframe)
    _set_object_pose(m, qpos, obj, object_pose)
    d = hand.data(q, qpos0=qpos)
    if contacts is None:
        items = _detected(hand, qpos, obj, float(tolerance))
        if not items:
            raise InputError(
                f"no contact between the hand and {object_body!r} at this posture (within "
                f"{tolerance * 1e3:.3g} mm); move the fingers onto it or give contacts="
            )
    elif isinstance(contacts, str) and contacts == "sites":
        items = _sites(hand, d, obj)
    else:
        items = _given(hand, d, contacts, obj)
        if not items:
            raise InputError("contacts= is empty")
    cs = [_contact(it, model, mu, torsion, k) for k, it in enumerate(items, start=1)]
    bodies = [it[0] for it in items]
    com = np.array(d.subtree_com[obj])
    grasp = Grasp(cs, center=com)
    jac = hand.contact_jacobian(
        d, bodies, [c.position for c in cs], [c.frame for c in cs], [c.model for c in cs]
    )
    problem = ForceProblem(
        grasp,
        jacobian=hand.problem_jacobian(d, jac),
        torque_lower=hand.torque_lower,
        torque_upper=hand.torque_upper,
    )
    gvec = np.array(m.opt.gravity, dtype=float)
    local = []
    for b, c in zip(bodies, cs):
        rot = np.asarray(d.xmat[b]).reshape(3, 3)
        local.append(rot.T @ (c.position - np.asarray(d.xpos[b])))
    models = {c.model for c in cs}
    return MujocoScenario(
        name=name or object_body,
        model=models.pop() if len(models) == 1 else "mixed",
        problem=problem,
        weight=np.concatenate([mass * gvec, np.zeros(3)]),
        gravity=gvec,
        q=q,
        hand=hand,
        object_body=obj,
        object_name=object_body,
        mass=mass,
        contacts=cs,
        grasp=grasp,
        contact_bodies=bodies,
        contact_local=local,
        qpos=qpos,
        joint_jacobian=jac,
    )

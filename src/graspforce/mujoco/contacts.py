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
from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np

from graspforce.core.checks import check_vector
from graspforce.core.contact import Contact
from graspforce.core.contact_model import ContactModel
from graspforce.core.grasp import Grasp
from graspforce.core.problem import ForceProblem
from graspforce.errors import DimensionError, InputError, NoContactError

from ._require import mujoco
from .actuators import HandActuation, read_actuation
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
    hand_actuation: HandActuation | None = field(default=None, repr=False)
    contact_geoms: list = field(default_factory=list, repr=False)  # (hand, object, dist, condim)
    source: str = "collision"  # where the contacts came from

    @cached_property
    def indeterminate(self) -> np.ndarray:
        """Orthonormal basis (m, d) of the internal forces no control sees, null(G) ∩
        null(R_c^T) (:func:`graspforce.analysis.indeterminate_forces`).  d > 0: the grasp is
        statically indeterminate and the plan's λ is not determined by ``controls``: the hand
        applies λ + D c for some c that MuJoCo's contact compliance picks."""
        from graspforce.analysis.compliance import indeterminate_forces

        return indeterminate_forces(self.problem)

    def indeterminacy_note(self) -> str:
        """One line on :attr:`indeterminate` ("" when the controls determine λ)."""
        from graspforce.analysis.compliance import indeterminate_contacts

        D = self.indeterminate
        if D.shape[1] == 0:
            return ""
        m = self.hand.model
        who = ", ".join(
            f"{i + 1} {m.body(self.contact_bodies[i]).name}"
            for i in indeterminate_contacts(self.problem, D)
        )
        return (
            f"statically indeterminate: {D.shape[1]} internal-force direction(s) no actuator "
            f"sees (contacts {who}); the controls fix Jᵀλ, not λ there, so the hand may apply "
            "other forces than the plan's (scenario.indeterminate)"
        )

    @property
    def actuation(self):
        """The :class:`graspforce.Actuation` at the posture (None: torques unlimited)."""
        return None if self.hand_actuation is None else self.hand_actuation.actuation

    def joint_torques(self, sol) -> np.ndarray:
        """τ = Jᵀ λ (dof,) [N·m or N]: the joint torques the contacts of ``sol`` need."""
        return self.joint_jacobian.T @ np.asarray(sol.lam, dtype=float)

    def actuator_forces(self, sol) -> np.ndarray:
        """u (one per actuation channel) that makes ``sol``'s contact forces at the posture."""
        act = self.actuation
        if act is None:
            raise InputError("this hand has no actuation model (its torques are unlimited)")
        return act.actuator_forces(self.joint_torques(sol))

    def controls(self, sol, *, clip: bool = False) -> np.ndarray:
        """``data.ctrl`` with which the hand's own actuators make ``sol`` at the posture
        (:mod:`graspforce.mujoco.actuators`); InputError for a control beyond ctrlrange."""
        ha = self.hand_actuation
        if ha is None or self.hand.model.nu == 0:
            raise InputError("the model has no actuators: there are no controls to compute")
        if not getattr(sol, "found", False):
            raise InputError(f"the solution has status {getattr(sol, 'status', sol)!r}: no forces")
        return ha.controls(self.actuator_forces(sol), clip=clip)

    def describe(self) -> str:
        m = self.hand.model
        lines = [
            f"{self.name}: object {self.object_name!r}, mass {self.mass:.4g} kg, "
            f"{len(self.contacts)} contacts ({self.model}, from {self.source}), "
            f"hand {self.hand.dof} joints"
        ]
        for i, (c, b) in enumerate(zip(self.contacts, self.contact_bodies), start=1):
            extra = f", mu_t {c.torsion * 1e3:.2f} mm" if c.model.soft else ""
            seen = ""
            if i <= len(self.contact_geoms):
                h, o, dist, dim = self.contact_geoms[i - 1]
                seen = (
                    f"  [MuJoCo: {m.geom(h).name or h} - {m.geom(o).name or o}, "
                    f"dist {dist * 1e3:.3g} mm, condim {dim}]"
                )
            lines.append(
                f"  {i:2d} {m.body(b).name:16s} p = {np.round(c.position, 4)} "
                f"n = {np.round(c.normal, 3)} mu {c.mu:.3g}{extra}{seen}"
            )
        if self.hand_actuation is not None:
            lines.append(self.hand_actuation.describe())
        note = self.indeterminacy_note()
        if note:
            lines.append(note)
        return "\n".join(lines)


def _free_joint(m, body: int):
    mj = mujoco()
    for j in range(m.njnt):
        if m.jnt_bodyid[j] == body and m.jnt_type[j] == mj.mjtJoint.mjJNT_FREE:
            return j
    return None


def _start_qpos(hand: MujocoHand, q, keyframe, limit_tolerance: float = 0.0, state=None):
    m = hand.model
    if state is not None:
        if keyframe is not None:
            raise InputError("give qpos= or keyframe=, not both: each is a whole state")
        qpos = check_vector("qpos (the model's whole state, data.qpos)", state, int(m.nq))
    elif keyframe is None:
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
    q = hand.check_q(qpos[hand.qpos_adr] if q is None else q)
    width = np.where(np.isfinite(hand.upper - hand.lower), hand.upper - hand.lower, 0.0)
    slack = 1e-9 + limit_tolerance * width
    bad = np.nonzero((q < hand.lower - slack) | (q > hand.upper + slack))[0]
    if bad.size:
        i = int(bad[0])
        raise InputError(
            f"posture: joint {hand.joint_names[i]!r} = {q[i]:.6g} outside its limits "
            f"[{hand.lower[i]:.6g}, {hand.upper[i]:.6g}] (beyond limit_tolerance = "
            f"{limit_tolerance:g} of its range)"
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


#: [m] surfaces this close count as touching even where the model has no margin (MuJoCo
#: reports a contact only for a distance below the pair's margin, and exactly touching
#: geoms are 0 apart)
TOUCH = 1e-6


def _detected(hand: MujocoHand, qpos, obj: int, tolerance: float | None, info: list):
    """MuJoCo's contacts hand-object: (body, point, normal into object, tangent, mu, mu_t);
    ``info`` receives (hand geom, object geom, distance [m], condim) per contact.
    ``tolerance`` None: the model's own margins (exactly what MuJoCo's collision reports)."""
    mj = mujoco()
    m = hand.model
    ogeoms = _object_geoms(m, obj)
    gap = TOUCH if tolerance is None else max(float(tolerance), TOUCH)
    if any(m.geom_margin[g] < gap for g in ogeoms):
        m = copy.deepcopy(m)
        for g in ogeoms:
            m.geom_margin[g] = max(m.geom_margin[g], gap)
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
        if body not in hand.bodies or (tolerance is not None and c.dist > max(tolerance, TOUCH)):
            continue
        frame = np.asarray(c.frame).reshape(3, 3)
        if int(c.dim) == 1:
            raise InputError(
                f"the contact of {m.body(body).name!r} with the object is frictionless "
                "(condim 1); graspforce needs friction (condim 3, 4 or 6)"
            )
        mu_t = float(c.friction[2]) if int(c.dim) >= 4 else None
        found.append((body, np.array(c.pos), sign * frame[0], frame[1], float(c.friction[0]), mu_t))
        obj_geom = g1 if hand_geom == g2 else g2
        info.append((hand_geom, obj_geom, float(c.dist), int(c.dim)))
    return found


def _may_collide(m, g1: int, g2: int) -> bool:
    return bool(
        (m.geom_contype[g1] & m.geom_conaffinity[g2])
        or (m.geom_contype[g2] & m.geom_conaffinity[g1])
    )


def _nearby(hand: MujocoHand, qpos, obj: int, distance: float, info: list):
    """The distance-query fallback: every hand-object geom pair that may collide, is not in
    ``info`` yet and is at most ``distance`` [m] apart (``mj_geomDistance``) gives a contact at
    the midpoint of the closest points, its normal from the hand's point to the object's,
    the pair's friction and condim as MuJoCo mixes them (the larger)."""
    mj = mujoco()
    m = hand.model
    d = mj.MjData(m)
    d.qpos[:] = qpos
    mj.mj_forward(m, d)
    ogeoms = _object_geoms(m, obj)
    touching = {(h, o) for h, o, _, _ in info}
    found = []
    fromto = np.zeros(6)
    for h in range(m.ngeom):
        if int(m.geom_bodyid[h]) not in hand.bodies:
            continue
        for o in sorted(ogeoms):
            if (h, o) in touching or not _may_collide(m, h, o):
                continue
            dist = mj.mj_geomDistance(m, d, h, o, distance, fromto)
            if dist > distance:
                continue
            a, b = fromto[:3].copy(), fromto[3:].copy()
            n = b - a
            if np.linalg.norm(n) < 1e-12:
                continue  # touching exactly: the collision would have reported it
            condim = max(int(m.geom_condim[h]), int(m.geom_condim[o]))
            fr = np.maximum(m.geom_friction[h], m.geom_friction[o])
            mu_t = float(fr[1]) if condim >= 4 else None
            found.append((int(m.geom_bodyid[h]), 0.5 * (a + b), n / np.linalg.norm(n), None,
                          float(fr[0]), mu_t))  # fmt: skip
            info.append((h, o, float(dist), condim))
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
    return load_hand(m, xml=_exact_object(spec.to_xml(), name, body, g))


def _exact_object(xml: str, name: str, body, g) -> str:
    """``xml`` with the added object's numbers written exactly: MjSpec.to_xml keeps six
    significant digits (a pose from a simulation would move by up to 1e-7 m in the text the
    pads check rebuilds from); the rest of the model is written as MuJoCo wrote it."""
    import xml.etree.ElementTree as ET

    from .builder import num

    root = ET.fromstring(xml)
    el = next(b for b in root.iter("body") if b.get("name") == name)
    el.set("pos", num(body.pos))
    el.set("quat", num(body.quat))
    geom_el = el.find("geom")
    n_size = 3 if g.type == mujoco().mjtGeom.mjGEOM_BOX else 2  # a cylinder: radius, half length
    geom_el.set("size", num(np.asarray(g.size)[:n_size]))
    geom_el.set("mass", num(g.mass))
    return ET.tostring(root, encoding="unicode")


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


def _force_problem(grasp, jac, act):
    """The force problem on the hand's joint Jacobian (τ = Jᵀλ, so ``sol.joint_torques`` are
    joint torques) with the hand's actuation (``actuation=``; None: torques unlimited)."""
    return ForceProblem(grasp, jacobian=jac, actuation=act)


def _own_object(hand: MujocoHand, obj: int) -> MujocoHand:
    """The hand without the object's subtree: an object never lends the hand its joints
    (Adroit's ball moves on six slide and hinge joints). Refused when an actuator moves a
    joint of that subtree: then the body is part of the hand."""
    m = hand.model
    sub = _subtree(m, obj)
    if not any(int(m.jnt_bodyid[j]) in sub for j in hand.joint_ids) and obj not in hand.bodies:
        return hand
    from .hand import _actuated_bodies

    if obj in hand.bodies and (_actuated_bodies(m) & sub or hand.chosen[0] is not None):
        raise InputError(
            f"body {m.body(obj).name!r} is part of the hand (an actuator moves it), not an object"
        )
    joints, base = hand.chosen
    new = load_hand(m, joints, base, xml=hand.xml, exclude=sub)
    return replace(new, source=hand.source)


def grasp_at(
    hand,
    q,
    object_body: str,
    *,
    contacts=None,
    object=None,
    object_pose=None,
    keyframe=None,
    qpos=None,
    model: str | None = None,
    mu: float | None = None,
    torsion: float | None = None,
    tolerance: float | None = None,
    distance: float | None = None,
    limit_tolerance: float = 0.05,
    mechanism_tolerance: float = 0.0,
    gravity=None,
    hand_weight: bool = True,
    name: str | None = None,
) -> MujocoScenario:
    """The grasp of ``object_body`` by ``hand`` at posture ``q`` (module docstring).

    Args:
        hand: a :class:`MujocoHand` or anything :func:`load_hand` takes.
        q: (dof,) hand joint values in the model's joint order [rad or m]; None: the
            keyframe's (or ``qpos0``'s).
        object_body: the object's body name (its subtree is the object; its joints are
            never the hand's).
        object: optional graspforce ``Box`` or ``Cylinder`` (world frame) added to the model
            as the free body ``object_body`` (for a hand file without its object, e.g. a
            URDF); μ from ``mu`` (default 1), soft when ``model="soft"``.
        contacts: optional list of ``(body name, local point [m], local normal)``, or
            ``"sites"`` for sites ``contact_1``, ``contact_2``, ... (x axis = normal, y axis =
            tangent; :func:`graspforce.mujoco.export` writes them); default: exactly the
            hand-object contacts of MuJoCo's collision detection at the posture.
        object_pose: optional ``(x, y, z, qw, qx, qy, qz)`` for the object's free joint.
        keyframe: optional keyframe name or index to start from instead of ``qpos0``.
        qpos: optional (nq,) whole state to start from instead, e.g. ``data.qpos`` after a
            simulation: the hand's joints (unless ``q`` is given), the object's pose (unless
            ``object_pose`` is) and every other joint (an arm, other bodies) from it.
        model: ``"hard"`` or ``"soft"`` for every contact (default: from condim).
        mu, torsion: override μ and μ_t [m] for every contact.
        tolerance: optional gap [m]: object geoms' margins raised to it for the detection
            (default None: the model's own margins, as MuJoCo sees it).
        distance: optional distance-query fallback [m] for geoms the collision misses
            (meshes): hand-object geom pairs at most this far apart (``mj_geomDistance``)
            add a contact at the midpoint of their closest points.
        limit_tolerance: a posture may pass a joint limit by this fraction of the joint's
            range (MuJoCo's soft limits let a servo pass a limit slightly; default 0.05).
        mechanism_tolerance: [N m] per joint, how much torque the mechanism cannot make
            (an underactuated hand's equality rows) the plan may leave for the hand's
            compliance to absorb (:class:`graspforce.Actuation` ``tolerance``; default 0:
            exact). A posture that came from a simulation is never exactly symmetric: two
            fingers whose mechanisms each fix the squeeze then disagree slightly, and the
            exact rows admit no force at all.
        gravity: optional (3,) gravity [m/s²] replacing the scene's (the object's weight,
            the hand's own weight in τ_0 and :func:`verify` follow it).
        hand_weight: count the hand's own weight in the passive torques τ_0.
        name: a label (default: the object's name).

    Raises:
        InputError: a missing body, a posture of the wrong length or outside the limits,
            an object without mass, no contact, a frictionless contact, an unsupported
            actuator (muscle, user dynamics).
    """
    if not isinstance(hand, MujocoHand):
        hand = load_hand(hand)
    if model not in (None, "hard", "soft"):
        raise InputError(f"model must be 'hard', 'soft' or None, got {model!r}")
    if object is not None:
        if qpos is not None:
            raise InputError(
                "qpos= is a state of the model as loaded, without the object= body it adds: "
                "give q (and the object's pose in object=) instead"
            )
        q = hand.check_q(q)
        hand = _with_object(hand, object, object_body, mu, torsion, model)
    for label, val in (("tolerance", tolerance), ("distance", distance)):
        if val is not None and not (np.isfinite(val) and val >= 0):
            raise InputError(f"{label} must be a finite gap >= 0 [m] or None, got {val!r}")
    if not (np.isfinite(limit_tolerance) and 0 <= limit_tolerance <= 1):
        raise InputError(f"limit_tolerance must be a fraction in [0, 1], got {limit_tolerance!r}")
    obj = hand.body_id(object_body)
    if obj == 0:
        raise InputError(f"body {object_body!r} is part of the hand (or the world), not an object")
    hand = _own_object(hand, obj)
    if gravity is not None:
        hand = _with_gravity(hand, gravity)
    m = hand.model
    mass = float(m.body_subtreemass[obj])
    if not mass > 0:
        raise InputError(
            f"object {object_body!r} has no mass: give its geoms a density or its body an "
            "inertial with mass > 0"
        )
    qpos, q = _start_qpos(hand, q, keyframe, float(limit_tolerance), state=qpos)
    _set_object_pose(m, qpos, obj, object_pose)
    d = hand.data(q, qpos0=qpos)
    info: list = []
    source = "collision"
    if contacts is None:
        items = _detected(hand, qpos, obj, None if tolerance is None else float(tolerance), info)
        if distance is not None:
            more = _nearby(hand, qpos, obj, float(distance), info)
            items += more
            if more:
                source = "collision + distance"
        if not items:
            raise NoContactError(
                f"no contact between the hand and {object_body!r} at this posture; move the "
                "fingers onto it, give contacts=, or a distance= fallback for meshes"
            )
    elif isinstance(contacts, str) and contacts == "sites":
        items, source = _sites(hand, d, obj), "sites"
    else:
        items, source = _given(hand, d, contacts, obj), "given"
        if not items:
            raise InputError("contacts= is empty")
    cs = [_contact(it, model, mu, torsion, k) for k, it in enumerate(items, start=1)]
    bodies = [it[0] for it in items]
    com = np.array(d.subtree_com[obj])
    grasp = Grasp(cs, center=com)
    jac = hand.contact_jacobian(
        d, bodies, [c.position for c in cs], [c.frame for c in cs], [c.model for c in cs]
    )
    ha = read_actuation(hand, d, hand_weight=hand_weight, tolerance=mechanism_tolerance)
    problem = _force_problem(grasp, jac, ha.actuation)
    gvec = np.array(m.opt.gravity, dtype=float)
    local = []
    for b, c in zip(bodies, cs):
        rot = np.asarray(d.xmat[b]).reshape(3, 3)
        local.append(rot.T @ (c.position - np.asarray(d.xpos[b])))
    models = {c.model for c in cs}
    sc = MujocoScenario(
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
        hand_actuation=ha,
        contact_geoms=info,
        source=source,
    )
    return sc


def _with_gravity(hand: MujocoHand, gravity) -> MujocoHand:
    try:
        g = np.asarray(gravity, dtype=float).reshape(-1)
    except (TypeError, ValueError) as e:
        raise InputError(f"gravity must be 3 numbers [m/s^2], got {gravity!r}") from e
    if g.shape != (3,) or not np.all(np.isfinite(g)):
        raise InputError(f"gravity must be 3 finite numbers [m/s^2], got {gravity!r}")
    m = copy.deepcopy(hand.model)
    m.opt.gravity[:] = g
    return replace(hand, model=m)

"""A physical referee: simulate a grasp in MuJoCo with the computed forces; held or not.

Set-up (every run):

* The object is a free body. The whole load ``g`` of the solution (its weight included) is
  applied at its centre of mass as an external wrench (``xfrc_applied``) and MuJoCo's gravity
  is switched off, so the hand's own weight is compensated exactly.
* Hand-model grasps (a :class:`~graspforce.mujoco.contacts.MujocoScenario`, or a
  :func:`graspforce.scenarios.paper_grasp` scenario exported to MJCF on the fly): the hand is
  driven by the joint torques ``τ = Jᵀ λ_k`` applied as generalised forces (the model's own
  actuators are disabled: their forces are what τ stands for). Joint limits are not simulated
  (a limit would add a torque the plan did not count). A weak posture servo
  ``K (q* − q)`` (``servo_stiffness`` K, default 0.5 N·m/rad) holds the planned posture: it is
  zero at the plan, so the contact forces are the plan's, but it removes the zero-stiffness
  self-motions of a redundant torque-driven hand (without it a three-finger grasp of the
  human hand rolls away even with forces that pads hold). ``servo_torque`` reports its
  largest torque at the end: small against ``Jᵀλ`` means the plan, not the servo, holds.
  ``servo_hz`` f (default 0) adds ``a (2π f)²`` per joint (a its armature, below): at 10 Hz
  every paper grasp holds for every k ≥ 1.05, but the power grasp then also "holds" at
  k = 0.5 — the stiff servo cages the object — so the default keeps the servo weak.
  Joint inertia: each joint gets the armature ``m · max_i |Jv_ij|²`` (the object's mass m at
  its farthest contact; a floor ``armature``) and the damping ``damping`` (10/s) times it, so
  that fingers and object have comparable inertia: with the bare link inertias the light
  fingertips chatter on the object and the contacts come and go. None of this changes the
  statics. Where the joint torques do not determine the contact forces (more contact rows
  on a finger than it has joints, palm contacts), MuJoCo's forces are one of the many that
  balance them and can differ from the plan's (the paper's 15-contact cylinder grasp).
* Bare grasps (a :class:`~graspforce.ForceProblem` without a hand, or ``pads=True``): one
  spherical pad (radius 5 mm) per contact on a slide joint along the normal, pushed with the
  prescribed normal force; tangential forces and torsion come from friction alone. The object
  is a body at the grasp centre with a thin plate at each contact; its mass is ``mass`` (default
  |f|/9.81, at least 0.01 kg), its inertia a solid sphere's through the farthest contact.
* Contacts: elliptic friction cones, condim 3 (hard) or 4 (soft, torsional coefficient μ_t),
  the planned μ (not μ/η), the hand's (pads') geom parameters win (priority). Creep is
  suppressed with MuJoCo's no-slip solver (``noslip_iterations``, default 50) on top of the
  Newton solver; contacts are stiff (``solref = (2 dt, 1)``, ``solimp = (0.99, 0.999, 1 mm)``).
  Only hand–object contacts exist (hand–hand and everything else disabled): the scene is
  edited on the model's MjSpec and compiled, and the model's explicit ``<pair>`` contacts
  are left out unless ``model_pairs=True``.

"Held": after ``settle`` s (default 0.05 s, the contacts take up their load), the object's
centre moves less than ``max_drift_mm`` (default 2 mm) and turns less than
``max_rotation_deg`` (default 3°) relative to the hand base until ``duration`` (default 0.4 s),
with a time step ``timestep`` (default 0.5 ms).

Hold factor: the forces simulated are ``λ_k = λ_p + k (λ* − λ_p)`` with ``λ_p = −G⁺ g`` the
particular (minimum-norm) part, so every k keeps equilibrium and k scales the internal
(squeezing) forces only; ``squeeze`` = k of the reported run (default 1.05, "a 5 % margin").
``hold_factor`` is the smallest k that holds: k = 0, 0.25, 0.5, 0.75, 1, 1.5, 2, 3, 4, 6, 8
(and ``squeeze``) in ascending order, the first that holds refined by bisection (to
``hold_tolerance``, 0.01) against the one below it; ``0`` when λ_p alone holds, ``inf`` when
nothing up to ``max_factor`` (8) does. Holding need not be monotone in k (a hard squeeze can
make a torque-driven hand lose the object), hence the ascending scan. Torque limits are not
enforced in the simulation (k > 1 may exceed them; the plan's own check is
``Solution.residuals``).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field

import numpy as np

from graspforce.core.problem import ForceProblem
from graspforce.core.solution import Solution
from graspforce.errors import InputError

from ._require import mujoco
from .hand import _subtree

__all__ = ["DEFAULTS", "ContactCheck", "VerifyResult", "verify"]

#: Default simulation settings (module docstring).
DEFAULTS = {
    "duration": 0.4,  # [s]
    "settle": 0.05,  # [s]
    "timestep": 5e-4,  # [s]
    "max_drift_mm": 2.0,
    "max_rotation_deg": 3.0,
    "noslip_iterations": 50,
    "pad_radius": 0.005,  # [m]
    "servo_stiffness": 0.5,  # [N·m/rad] (N/m for slides) posture servo, hand mode
    "servo_hz": 0.0,  # [Hz] extra servo stiffness a (2π f)² per joint armature a
    "armature": 1e-5,  # [kg·m²] least joint armature, hand mode (see _armature)
    "damping": 10.0,  # [1/s] joint damping per unit armature, hand mode
}


_MAY_BE_ZERO = ("servo_stiffness", "servo_hz", "armature", "damping")


@dataclass(frozen=True)
class ContactCheck:
    """Contact ``index`` (0-based): force prescribed and produced by MuJoCo, both in the
    planned contact frame [λ_n, λ_t, λ_o(, λ_m)] [N, N·m]: at the end of a held run, at the
    most loaded moment before the settle time of a slipping one."""

    index: int
    prescribed: np.ndarray
    simulated: np.ndarray


@dataclass(frozen=True)
class VerifyResult:
    """The outcome (module docstring); ``drift_mm``/``rotation_deg`` are the run's maxima."""

    held: bool
    drift_mm: float
    rotation_deg: float
    hold_factor: float | None
    contacts: list[ContactCheck]
    squeeze: float
    mode: str  # "hand" or "pads"
    unplanned_force: float = 0.0  # [N] total normal force at contacts not in the plan
    servo_torque: float = 0.0  # [N·m] largest posture-servo torque at the end (hand mode)
    settings: dict = field(default_factory=dict)
    #: directions of internal force no control sees (own mode; 0: the controls fix λ, so
    #: MuJoCo's forces should approach the plan's; > 0: they may differ along those)
    indeterminate: int = 0

    def summary(self) -> str:
        word = "held" if self.held else "SLIPS"
        hf = "not searched" if self.hold_factor is None else f"{self.hold_factor:.3g}"
        lines = [
            f"{word} at squeeze k = {self.squeeze:g} ({self.mode}): drift {self.drift_mm:.3g} mm, "
            f"rotation {self.rotation_deg:.3g} deg over {self.settings.get('duration')} s; "
            f"hold factor {hf}",
            "  contact  prescribed [N]                    MuJoCo [N]",
        ]
        for c in self.contacts:
            lines.append(
                f"  {c.index + 1:3d}      {np.array2string(c.prescribed, precision=3)}   "
                f"{np.array2string(c.simulated, precision=3)}"
            )
        if self.mode == "hand":
            lines.append(f"  posture servo torque at the end: {self.servo_torque:.3g} N·m")
        if self.unplanned_force > 0:
            lines.append(f"  unplanned contacts carry {self.unplanned_force:.3g} N (normal)")
        if self.indeterminate:
            lines.append(
                f"  statically indeterminate: {self.indeterminate} internal-force direction(s) "
                "no actuator sees; MuJoCo's contact compliance, not the plan, sets λ along them"
            )
        return "\n".join(lines)


@dataclass
class _Sim:
    """A ready model: what to push with and what to watch."""

    model: object
    qpos: np.ndarray
    obj: int  # object body
    base: int  # hand base body (world = 0)
    drive: np.ndarray  # dof addresses driven
    push: object  # lam -> generalised forces on ``drive``
    pushers: list[int]  # body carrying each planned contact
    center: np.ndarray  # grasp centre (object COM) at the start [m]
    mode: str  # "hand" or "pads"
    hold_q: np.ndarray | None = None  # qpos addresses the posture servo holds (hand mode)
    servo_gain: np.ndarray | float = 0.0  # [N·m/rad] per held joint
    geometry: str = "pads"  # what touches the object: "pads" or the "model"'s own geoms
    center_local: np.ndarray | None = None  # the centre in the object body's frame [m]


# -- building the simulation ------------------------------------------------------------
# The scene is edited on an MjSpec and compiled afterwards, never by writing into a compiled
# model's arrays: a compiled model also holds derived data (MuJoCo 4 keeps per-body collision
# masks, body_contype/body_conaffinity, computed from the geoms' at compile time), which a
# write into geom_contype leaves stale: then no hand-object contact is ever made.
def _settings(m, opts):
    """The run-time options of the check (MuJoCo reads ``m.opt`` at every step)."""
    mj = mujoco()
    m.opt.timestep = opts["timestep"]
    m.opt.cone = mj.mjtCone.mjCONE_ELLIPTIC
    m.opt.solver = mj.mjtSolver.mjSOL_NEWTON
    m.opt.iterations = 200
    m.opt.tolerance = 1e-12
    m.opt.noslip_iterations = int(opts["noslip_iterations"])
    m.opt.noslip_tolerance = 1e-12
    m.opt.integrator = mj.mjtIntegrator.mjINT_IMPLICITFAST
    m.opt.disableflags |= (
        mj.mjtDisableBit.mjDSBL_GRAVITY
        | mj.mjtDisableBit.mjDSBL_ACTUATION
        | mj.mjtDisableBit.mjDSBL_LIMIT
    )


def _friction(c) -> np.ndarray:
    return np.array([c.mu, c.torsion if c.model.soft else 0.0, 1e-4])


def _geom_roles(m, hand_geoms, obj_bodies) -> np.ndarray:
    """Per compiled geom: 1 touches the object (a hand geom), 2 the object's, 0 neither."""
    role = np.zeros(m.ngeom, dtype=int)
    for g in range(m.ngeom):
        if int(m.geom_bodyid[g]) in obj_bodies:
            role[g] = 2
        elif g in hand_geoms:
            role[g] = 1
    return role


def _contact_parameters(m, role, contacts, pushers, opts):
    """Per compiled geom the collision parameters of the check: (contype, conaffinity,
    priority, friction, condim) by role, and the stiff contact (solref, solimp) of the module
    docstring. Only hand-object contacts exist (bits 2/0 against 0/2); the pushing geoms
    carry the planned friction and win (priority)."""
    by_body = {}
    for c, b in zip(contacts, pushers):
        if b not in by_body or c.mu < by_body[b].mu:
            by_body[b] = c
    fallback = min(contacts, key=lambda c: c.mu)
    solref = (2 * opts["timestep"], 1.0)
    solimp = (0.99, 0.999, 0.001, 0.5, 2.0)
    for g in range(m.ngeom):
        bits, priority, friction, condim = (0, 0), 0, None, None
        if role[g] == 2:
            bits = (0, 2)
        elif role[g] == 1:
            c = by_body.get(int(m.geom_bodyid[g]), fallback)
            bits, priority = (2, 0), 5
            friction, condim = _friction(c), c.size  # MuJoCo's condim: 3 HF, 4 SF
        yield g, bits, priority, friction, condim, solref, solimp


def _compile_scene(spec, hand_geoms, obj_bodies, contacts, pushers, opts, model_pairs=False):
    """The check's model compiled from ``spec`` (edited in place): geoms by role
    (:func:`_contact_parameters`), no margins, and the model's explicit ``<pair>`` contacts
    left out unless ``model_pairs`` (they bypass the contype filter: a Shadow hand's
    finger-finger pairs would act in a hand-object check). ``hand_geoms`` holds compiled
    geom ids of the first compile of ``spec``."""
    m0 = spec.compile()
    role = _geom_roles(m0, hand_geoms, obj_bodies)
    by_id = {int(g.id): g for g in spec.geoms}
    for g, bits, priority, friction, condim, solref, solimp in _contact_parameters(
        m0, role, contacts, pushers, opts
    ):
        el = by_id[g]
        el.contype, el.conaffinity = bits
        el.priority = priority
        if friction is not None:
            el.friction, el.condim = friction, condim
        el.solref, el.solimp = solref, solimp
        el.margin = el.gap = 0.0
    if not model_pairs:
        for pair in list(spec.pairs):
            spec.delete(pair)
    m = spec.compile()
    _settings(m, opts)
    return m


def _edit_compiled(m, hand_geoms, obj_bodies, contacts, pushers, opts, model_pairs=False):
    """The same scene for a hand given as a bare MjModel (no MJCF to edit): the geom
    arrays are written and the per-body masks MuJoCo derives from them recomputed."""
    if m.npair and not model_pairs:
        raise InputError(
            f"the model has {m.npair} explicit <pair> contacts, which a compiled MjModel "
            "cannot leave out of the check: load the hand from its MJCF file or text"
        )
    role = _geom_roles(m, hand_geoms, obj_bodies)
    for g, bits, priority, friction, condim, solref, solimp in _contact_parameters(
        m, role, contacts, pushers, opts
    ):
        m.geom_contype[g], m.geom_conaffinity[g] = bits
        m.geom_priority[g] = priority
        if friction is not None:
            m.geom_friction[g], m.geom_condim[g] = friction, condim
        m.geom_solref[g], m.geom_solimp[g] = solref, solimp
    m.geom_margin[:] = 0.0
    m.geom_gap[:] = 0.0
    if hasattr(m, "body_contype"):  # MuJoCo >= 3.x keeps the OR of its geoms' bits per body
        m.body_contype[:] = 0
        m.body_conaffinity[:] = 0
        for g in range(m.ngeom):
            b = int(m.geom_bodyid[g])
            m.body_contype[b] |= m.geom_contype[g]
            m.body_conaffinity[b] |= m.geom_conaffinity[g]
    _settings(m, opts)
    return m


def _add_pads(spec, sc, radius: float) -> list[str]:
    """One sphere pad per planned contact on its hand body of ``spec``: centre ``p - ρ n``
    so that it touches the object at the planned point with the planned normal; returns the
    pads' geom names."""
    mj = mujoco()
    m0 = sc.hand.model
    d0 = sc.hand.data(sc.q, qpos0=sc.qpos)
    names = []
    for i, (b, lp, c) in enumerate(zip(sc.contact_bodies, sc.contact_local, sc.contacts)):
        rot = np.asarray(d0.xmat[b]).reshape(3, 3)
        body = spec.body(m0.body(b).name)
        if body is None:
            raise InputError(f"cannot place a pad on body {m0.body(b).name!r}")
        g = body.add_geom()
        g.name = f"graspforce_pad_{i + 1}"
        g.type = mj.mjtGeom.mjGEOM_SPHERE
        g.size = [radius, 0.0, 0.0]
        g.pos = lp - radius * (rot.T @ c.normal)
        g.density = 0.0
        names.append(g.name)
    return names


def _hand_model(sc, opts, spec, geometry: str, model_pairs: bool):
    """The check's model of a MujocoScenario: from ``spec`` (a fresh MjSpec of the hand's
    model) when there is one, with pads when ``geometry == "pads"``; else the compiled
    model edited (``"model"`` geometry only). Returns (model, geometry used)."""
    mj = mujoco()
    hand = sc.hand
    obj_bodies = _subtree(hand.model, sc.object_body)
    args = (obj_bodies, sc.contacts, sc.contact_bodies, opts, model_pairs)
    if spec is None:
        m = copy.deepcopy(hand.model)
        hand_geoms = {g for g in range(m.ngeom) if int(m.geom_bodyid[g]) in hand.bodies}
        return _edit_compiled(m, hand_geoms, *args), "model"
    if geometry == "pads":
        names = _add_pads(spec, sc, opts["pad_radius"])
        m0 = spec.compile()
        hand_geoms = {mj.mj_name2id(m0, mj.mjtObj.mjOBJ_GEOM, n) for n in names}
    else:
        m0 = hand.model
        hand_geoms = {g for g in range(m0.ngeom) if int(m0.geom_bodyid[g]) in hand.bodies}
    return _compile_scene(spec, hand_geoms, *args), geometry


def _hand_sim(sc, jac, opts, spec=None, geometry="pads", model_pairs=False) -> _Sim:
    """From a MujocoScenario: its model as :func:`_hand_model` builds it, its joint-space
    Jacobian ``jac``."""
    mj = mujoco()
    hand = sc.hand
    obj = sc.object_body
    m0 = hand.model
    if not any(
        m0.jnt_bodyid[j] == obj and m0.jnt_type[j] == mj.mjtJoint.mjJNT_FREE for j in range(m0.njnt)
    ):
        raise InputError(f"verify needs the object {sc.object_name!r} to have a free joint")
    m, used = _hand_model(sc, opts, spec, geometry, model_pairs)
    # Armature and damping are read at every step (the mass matrix, the passive forces), so
    # they are set on the compiled model: at compile time they would also enter MuJoCo's
    # constraint regularisation (dof_invweight0), which would then stand for the added
    # inertia instead of the model's links and soften the contacts differently.
    arm = _armature(jac, [c.model for c in sc.contacts], sc.mass, opts)
    m.dof_armature[hand.dof_adr] = np.maximum(m.dof_armature[hand.dof_adr], arm)
    m.dof_damping[hand.dof_adr] = np.maximum(m.dof_damping[hand.dof_adr], arm * opts["damping"])
    return _Sim(
        model=m,
        qpos=sc.qpos.copy(),
        obj=obj,
        base=hand.base_body,
        drive=hand.dof_adr,
        push=lambda lam: jac.T @ lam,
        pushers=list(sc.contact_bodies),
        center=np.asarray(sc.grasp.center, dtype=float),
        mode="hand",
        hold_q=hand.qpos_adr,
        servo_gain=opts["servo_stiffness"] + arm * (2 * np.pi * opts["servo_hz"]) ** 2,
        geometry=used,
    )


def _armature(jac, models, mass: float, opts) -> np.ndarray:
    """Joint armature [kg·m²] giving each joint the object's mass at its farthest contact:
    ``a_j = max(floor, m · max_i |Jv_ij|²)`` (|Jv_ij|: the lever of joint j at contact i), so
    that fingers and object have comparable inertia (lighter fingers chatter on the object,
    heavier ones lag behind it)."""
    rows = np.asarray(jac)
    lever2 = np.zeros(rows.shape[1])
    i = 0
    for md in models:
        lever2 = np.maximum(lever2, np.sum(rows[i : i + 3] ** 2, axis=0))
        i += md.size
    return np.maximum(opts["armature"], mass * lever2)


def _spec_of(hand):
    """A fresh MjSpec of the hand's model file, or None (a model given as MjModel)."""
    import os

    mj = mujoco()
    if hand.xml is not None:
        return mj.MjSpec.from_string(hand.xml)
    if hand.source != "<MjModel>" and os.path.isfile(hand.source):
        return mj.MjSpec.from_file(hand.source)
    return None


def _paper_sim(sc, opts, geometry: str) -> _Sim:
    """A graspforce human-hand scenario, exported to MJCF on the fly."""
    mj = mujoco()
    from .contacts import grasp_at
    from .hand import load_hand
    from .mjcf import to_mjcf

    xml = to_mjcf(sc)
    hand = load_hand(mj.MjModel.from_xml_string(xml), xml=xml)
    msc = grasp_at(hand, sc.q, "object", contacts="sites", keyframe="grasp", mu=sc.mu)
    return _hand_sim(msc, np.asarray(sc.problem.jacobian), opts, _spec_of(hand), geometry)


def _pad_xml(problem: ForceProblem, mass: float, r: float) -> str:
    """Pads on slide joints along the normals; the object a body with one plate per contact."""
    from .builder import Mjcf, box, freejoint, inertial, slide, sphere

    grasp = problem.grasp
    c0 = np.asarray(grasp.center, dtype=float)
    far = max(0.01, max(np.linalg.norm(c.position - c0) for c in grasp.contacts))
    doc = Mjcf("graspforce_pads")
    pads = doc.body(doc.worldbody, "pads")
    obj = doc.body(doc.worldbody, "object", pos=c0)
    freejoint(obj)
    inertial(obj, mass, [0.4 * mass * far**2] * 3)
    for i, c in enumerate(grasp.contacts, start=1):
        n, t, o = c.frame[:, 0], c.frame[:, 1], c.frame[:, 2]
        pad = doc.body(pads, f"pad_{i}", pos=c.position - r * n)
        slide(pad, f"pad_{i}", n, damping="0.01")
        sphere(pad, r, mass="0.01")
        # plate 1 mm thick, its outer face through the contact point, its z axis along n
        box(obj, [4 * r, 4 * r, 0.0005], name=f"plate_{i}", pos=c.position - c0 + 0.0005 * n,
            xyaxes=np.concatenate([t, o]))  # fmt: skip
    return doc.to_xml()


def _pad_sim(problem: ForceProblem, wrench, mass, opts) -> _Sim:
    mj = mujoco()
    if problem.grasp is None:
        raise InputError("verify with pads needs a problem built from a Grasp (positions)")
    if mass is None:
        mass = max(0.01, float(np.linalg.norm(wrench[:3])) / 9.81)
    if not (np.isfinite(mass) and mass > 0):
        raise InputError(f"mass must be finite and > 0 [kg], got {mass!r}")
    spec = mj.MjSpec.from_string(_pad_xml(problem, float(mass), opts["pad_radius"]))
    m0 = spec.compile()
    nc = len(problem.grasp.contacts)
    pad_bodies = [mj.mj_name2id(m0, mj.mjtObj.mjOBJ_BODY, f"pad_{i}") for i in range(1, nc + 1)]
    obj = mj.mj_name2id(m0, mj.mjtObj.mjOBJ_BODY, "object")
    pad_geoms = {g for g in range(m0.ngeom) if int(m0.geom_bodyid[g]) in set(pad_bodies)}
    m = _compile_scene(spec, pad_geoms, {obj}, problem.grasp.contacts, pad_bodies, opts)
    normal = problem.normal_index
    return _Sim(
        model=m,
        qpos=m.qpos0.copy(),
        obj=obj,
        base=0,
        drive=np.arange(nc),
        push=lambda lam: np.maximum(lam[normal], 0.0),
        pushers=pad_bodies,
        center=np.asarray(problem.grasp.center, dtype=float),
        mode="pads",
    )


# -- running it -------------------------------------------------------------------------
def _apply_load(d, sim, wrench) -> None:
    """Apply the load wrench [N, N m], taken about the grasp centre, to the object: MuJoCo's
    xfrc_applied acts at the body's centre of mass, so the moment is moved there."""
    com = np.asarray(d.xipos[sim.obj])
    rot_o = np.asarray(d.xmat[sim.obj]).reshape(3, 3)
    centre = np.asarray(d.xpos[sim.obj]) + rot_o @ sim.center_local
    d.xfrc_applied[sim.obj, :3] = wrench[:3]
    d.xfrc_applied[sim.obj, 3:] = wrench[3:] + np.cross(centre - com, wrench[:3])


def _pose_in_base(d, sim):
    rb = np.asarray(d.xmat[sim.base]).reshape(3, 3)
    ro = np.asarray(d.xmat[sim.obj]).reshape(3, 3)
    return rb.T @ (np.asarray(d.xpos[sim.obj]) - np.asarray(d.xpos[sim.base])), rb.T @ ro


def _drift_rotation(d, sim, p0, r0) -> tuple[float, float]:
    """The object's drift [mm] and rotation angle [deg] relative to the hand base since the
    pose (p0, r0) (the rotation angle of r0^T r, from its trace)."""
    p, r = _pose_in_base(d, sim)
    c = np.clip((np.trace(r0.T @ r) - 1.0) / 2.0, -1.0, 1.0)
    return float(np.linalg.norm(p - p0)) * 1e3, float(np.degrees(np.arccos(c)))


def _step(mj, d, sim, gen, q_ref, wrench) -> float:
    """One simulation step: the drive forces ``gen``, the posture servo toward ``q_ref``
    (module docstring; None: none) and the load; returns the servo's largest force [N m]."""
    d.qfrc_applied[:] = 0.0
    d.qfrc_applied[sim.drive] = gen
    servo = 0.0
    if q_ref is not None:
        corr = sim.servo_gain * (q_ref - d.qpos[sim.hold_q])
        d.qfrc_applied[sim.drive] += corr
        servo = float(np.max(np.abs(corr)))
    _apply_load(d, sim, wrench)
    mj.mj_step(sim.model, d)
    return servo


class _DriftWatch:
    """The object's largest drift [mm] and rotation [deg] relative to the hand base, from
    the settle step on: the verdict of :func:`verify` and ``verify_plan``."""

    def __init__(self, sim, settle: int, max_drift_mm: float) -> None:
        self.sim, self.settle, self.gone = sim, settle, 50 * max_drift_mm
        self.p0 = self.r0 = None
        self.drift = self.rot = 0.0

    def after(self, d, s: int) -> bool:
        """Update after step s; True once the object is long gone (drift over 50 times the
        bound: no need to watch it fall)."""
        if s + 1 == self.settle:
            self.p0, self.r0 = _pose_in_base(d, self.sim)
        elif s + 1 > self.settle:
            dr, ro = _drift_rotation(d, self.sim, self.p0, self.r0)
            self.drift, self.rot = max(self.drift, dr), max(self.rot, ro)
        return self.drift > self.gone


def _contact_forces(m, d, sim, problem):
    """Per planned contact, the force MuJoCo's contacts apply to the object, in its frame."""
    mj = mujoco()
    contacts = problem.grasp.contacts
    out = [np.zeros(c.size) for c in contacts]
    unplanned = 0.0
    f6 = np.zeros(6)
    for i in range(d.ncon):
        con = d.contact[i]
        b1, b2 = int(m.geom_bodyid[con.geom1]), int(m.geom_bodyid[con.geom2])
        if sim.obj not in (b1, b2) or con.efc_address < 0:
            continue
        other = b2 if b1 == sim.obj else b1
        mj.mj_contactForce(m, d, i, f6)
        fr = np.asarray(con.frame).reshape(3, 3)
        force = fr.T @ f6[:3]  # on geom2, world
        torque = fr.T @ f6[3:]
        if b1 == sim.obj:
            force, torque = -force, -torque
        cand = [k for k, b in enumerate(sim.pushers) if b == other]
        if not cand:
            unplanned += abs(f6[0])
            continue
        k = min(cand, key=lambda k: np.linalg.norm(contacts[k].position - np.asarray(con.pos)))
        r = contacts[k].frame
        out[k][:3] += r.T @ force
        if contacts[k].model.soft:
            out[k][3] += r[:, 0] @ torque
    return out, unplanned


def _run(sim: _Sim, lam, wrench, problem, opts):
    """Simulate once: (held, drift [mm], rotation [deg], contact forces, unplanned [N])."""
    mj = mujoco()
    m = sim.model
    d = mj.MjData(m)
    d.qpos[:] = sim.qpos
    mj.mj_forward(m, d)
    gen = sim.push(lam)
    steps = round(opts["duration"] / opts["timestep"])
    settle = round(opts["settle"] / opts["timestep"])
    settled, settled_load = None, 0.0
    watch = _DriftWatch(sim, settle, opts["max_drift_mm"])
    servo = 0.0
    q_ref = None if sim.hold_q is None else sim.qpos[sim.hold_q].copy()
    for s in range(steps):
        servo = _step(mj, d, sim, gen, q_ref, wrench)  # the servo is zero at the plan
        if not np.all(np.isfinite(d.qpos)):
            return False, float("inf"), float("inf"), None, 0.0, servo
        if s < settle:  # the most loaded moment before the settle time (for slipping runs)
            snap = _contact_forces(m, d, sim, problem)
            load = sum(float(f[0]) for f in snap[0])
            if settled is None or load > settled_load:
                settled, settled_load = snap, load
        if watch.after(d, s):
            break
    drift, rot = watch.drift, watch.rot
    held = drift < opts["max_drift_mm"] and rot < opts["max_rotation_deg"]
    # a held grasp reports its final contact forces, a slipping one its most loaded moment
    # before the settle time
    forces, unplanned = _contact_forces(m, d, sim, problem) if held else settled
    return held, drift, rot, forces, unplanned, servo


def _scaled(problem: ForceProblem, lam_star, wrench, k: float) -> np.ndarray:
    lam_p = -problem.pinv @ wrench
    return lam_p + k * (lam_star - lam_p)


def _source(obj, solution, pads, mass, opts, geometry, model_pairs=False):
    """(problem, simulation) for a scenario or a problem (module docstring)."""
    from graspforce.hand.human import HumanHand

    from .contacts import MujocoScenario

    if isinstance(obj, ForceProblem):
        return obj, _pad_sim(obj, solution.wrench, mass, opts)
    problem = getattr(obj, "problem", None)
    if not isinstance(problem, ForceProblem):
        raise InputError(
            "verify takes a ForceProblem or a scenario (paper_grasp, grasp_at), got "
            f"{type(obj).__name__}"
        )
    if pads:
        return problem, _pad_sim(problem, solution.wrench, mass, opts)
    if isinstance(obj, MujocoScenario):
        spec = _spec_of(obj.hand)
        return problem, _hand_sim(obj, obj.joint_jacobian, opts, spec, geometry, model_pairs)
    if isinstance(getattr(obj, "hand", None), HumanHand):
        return problem, _paper_sim(obj, opts, geometry)
    return problem, _pad_sim(problem, solution.wrench, mass, opts)


def _check_solution(solution):
    if not isinstance(solution, Solution):
        raise InputError(f"solution must be a graspforce Solution, got {type(solution).__name__}")
    if not solution.found:
        raise InputError(f"the solution has status {solution.status!r}: no forces to verify")


def _check(problem, solution):
    if solution.lam.shape != (problem.G.shape[1],):
        raise InputError(
            f"the solution has {solution.lam.size} force components, the problem "
            f"{problem.G.shape[1]}: not a solution of this problem"
        )


def verify(
    problem_or_scenario,
    solution,
    *,
    squeeze: float | None = None,
    hold_factor: bool = True,
    pads: bool = False,
    geometry: str = "pads",
    mass: float | None = None,
    model_pairs: bool = False,
    max_factor: float = 8.0,
    hold_tolerance: float = 0.01,
    mode: str | None = None,
    **settings,
) -> VerifyResult:
    """Simulate the grasp with ``solution``'s forces in MuJoCo (module docstring).

    ``mode``: ``"own"`` (the default for a :func:`graspforce.mujoco.grasp_at` scenario) runs
    the user's own model driven by its actuators (:mod:`graspforce.mujoco.own`; squeeze
    default 1); ``"torques"`` the torque-driven check of this module's docstring (the
    default for the built-in hand's scenarios); ``"pads"`` the force-controlled pads (the
    default for a bare ForceProblem; ``pads=True`` is the same).

    Args:
        problem_or_scenario: a scenario (``paper_grasp``, ``grasp_at``) or a ForceProblem.
        solution: a found :class:`graspforce.Solution` of that problem (its ``wrench`` is
            the load simulated).
        squeeze: k of the reported run (default 1.05; 1 in the own-model check).
        hold_factor: also search the smallest k that holds (about 10 more runs).
        pads: simulate force-controlled pads even for a hand-model scenario.
        geometry: hand-model grasps only: ``"pads"`` touches the object with one small
            sphere per planned contact fixed to its finger body (exactly the planned points
            and normals; other hand geoms do not collide); ``"model"`` lets every hand geom
            of the model collide (unplanned contacts then show in ``unplanned_force``). A
            hand given as a bare ``MjModel`` (no MJCF file or text to add pads to) always
            uses ``"model"``; ``settings["geometry"]`` of the result says which was used.
        mass: object mass [kg] for pads (default |f| / 9.81).
        model_pairs: keep the model's explicit ``<pair>`` contacts (default: left out, so
            that only hand-object contacts act, finger-finger pairs included).
        max_factor, hold_tolerance: the hold-factor search range and precision.
        settings: overrides of :data:`DEFAULTS` (duration, settle, timestep, max_drift_mm,
            max_rotation_deg, noslip_iterations, pad_radius).

    Raises:
        InputError: a solution that was not found or does not fit the problem, a bad
            setting, an object without a free joint.
        MissingExtraError: MuJoCo is not installed.
    """
    mujoco()
    from .contacts import MujocoScenario

    if mode not in (None, "own", "torques", "pads"):
        raise InputError(f"mode must be 'own', 'torques' or 'pads', got {mode!r}")
    if mode == "pads":
        pads = True
    own = isinstance(problem_or_scenario, MujocoScenario) and not pads and mode != "torques"
    if mode == "own" and not isinstance(problem_or_scenario, MujocoScenario):
        raise InputError("mode='own' needs a scenario of graspforce.mujoco.grasp_at")
    if own:
        # own.py builds on this module's result types and helpers; it is looked up at call
        # time so that the import graph stays one-way (own -> physics)
        import importlib

        verify_own = importlib.import_module(f"{__package__}.own").verify_own
        _check_solution(solution)
        _check(problem_or_scenario.problem, solution)
        return verify_own(
            problem_or_scenario,
            solution,
            squeeze=_number("squeeze", 1.0 if squeeze is None else squeeze, 0.0, 1e3),
            hold_factor=hold_factor,
            max_factor=_number("max_factor", max_factor, 1.0, 1e3),
            hold_tolerance=_number("hold_tolerance", hold_tolerance, 1e-4, 1.0),
            **settings,
        )
    squeeze = 1.05 if squeeze is None else squeeze
    opts = _options(settings)
    squeeze = _number("squeeze", squeeze, 0.0, 1e3)
    max_factor = _number("max_factor", max_factor, 1.0, 1e3)
    hold_tolerance = _number("hold_tolerance", hold_tolerance, 1e-4, 1.0)
    if geometry not in ("pads", "model"):
        raise InputError(f"geometry must be 'pads' or 'model', got {geometry!r}")
    _check_solution(solution)
    problem, sim = _source(
        problem_or_scenario, solution, pads, mass, opts, geometry, bool(model_pairs)
    )
    _check(problem, solution)
    sim.center_local = _center_local(sim)
    wrench = np.asarray(solution.wrench, dtype=float)
    lam = np.asarray(solution.lam, dtype=float)

    def run(k):
        return _run(sim, _scaled(problem, lam, wrench, k), wrench, problem, opts)

    held, drift, rot, forces, unplanned, servo = run(squeeze)
    checks = contact_checks(problem, _scaled(problem, lam, wrench, squeeze), forces)
    hf = _hold_factor(run, squeeze, bool(held), max_factor, hold_tolerance) if hold_factor else None
    return VerifyResult(
        held=bool(held),
        drift_mm=drift,
        rotation_deg=rot,
        hold_factor=hf,
        contacts=checks,
        squeeze=squeeze,
        mode=sim.mode,
        unplanned_force=float(unplanned),
        servo_torque=servo,
        settings={**opts, "geometry": sim.geometry},
    )


#: Most simulation steps one run may take (bounded time).
MAX_STEPS = 200_000


def _number(name: str, value, low: float, high: float) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError) as e:
        raise InputError(f"{name} must be a number, got {value!r}") from e
    if not (np.isfinite(x) and low <= x <= high):
        raise InputError(f"{name} must be finite and in [{low:g}, {high:g}], got {value!r}")
    return x


def _options(settings: dict) -> dict:
    """DEFAULTS overridden by ``settings``, checked (names, finite, signs, bounded steps)."""
    unknown = set(settings) - set(DEFAULTS)
    if unknown:
        raise InputError(f"unknown verify settings {sorted(unknown)}; allowed: {sorted(DEFAULTS)}")
    opts = dict(DEFAULTS)
    for k, v in settings.items():
        try:
            opts[k] = float(v)
        except (TypeError, ValueError) as e:
            raise InputError(f"verify setting {k} must be a number, got {v!r}") from e
    for k, v in opts.items():
        low_ok = v >= 0 if k in _MAY_BE_ZERO else v > 0
        if not (np.isfinite(v) and low_ok):
            allowed = ">= 0" if k in _MAY_BE_ZERO else "> 0"
            raise InputError(f"verify setting {k} must be finite and {allowed}, got {v!r}")
    if opts["settle"] >= opts["duration"]:
        raise InputError("settle must be shorter than duration")
    if opts["duration"] / opts["timestep"] > MAX_STEPS:
        raise InputError(
            f"duration / timestep = {opts['duration'] / opts['timestep']:.3g} steps; at most "
            f"{MAX_STEPS} per run"
        )
    return opts


def _center_local(sim) -> np.ndarray:
    """The grasp centre in the object body's frame at the start [m]."""
    mj = mujoco()
    d = mj.MjData(sim.model)
    d.qpos[:] = sim.qpos
    mj.mj_kinematics(sim.model, d)
    rot = np.asarray(d.xmat[sim.obj]).reshape(3, 3)
    return rot.T @ (sim.center - np.asarray(d.xpos[sim.obj]))


#: k values tried in ascending order before the bisection (module docstring).
_K_GRID = (0.0, 0.25, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0, 4.0, 6.0, 8.0)


def contact_checks(problem, lam: np.ndarray, forces) -> list[ContactCheck]:
    """Per contact, the prescribed forces lam (split per contact) beside MuJoCo's (NaN when
    the simulation measured none)."""
    prescribed = problem.split(lam)
    return [
        ContactCheck(
            i,
            prescribed[i].copy(),
            np.full_like(prescribed[i], np.nan) if forces is None else forces[i],
        )
        for i in range(len(prescribed))
    ]


def _hold_factor(run, squeeze: float, held: bool, max_factor: float, tol: float) -> float:
    """Smallest k in [0, max_factor] that holds (module docstring).

    Holding need not be monotone in k (a hard squeeze can make a torque-driven hand lose the
    object), so the k of :data:`_K_GRID` (and ``squeeze``, already run) are tried in
    ascending order; the first that holds is refined by bisection against the grid point
    below it."""
    grid = sorted({k for k in _K_GRID if k <= max_factor} | {squeeze})
    known = {squeeze: held}
    below = None
    for k in grid:
        ok = known[k] if k in known else run(k)[0]
        if ok:
            break
        below = k
    else:
        return float("inf")
    if below is None:
        return float(k)
    lo, hi = below, k
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if run(mid)[0] else (mid, hi)
    return hi

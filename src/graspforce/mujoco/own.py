"""The user's own hand, checked as it is: simulate the MuJoCo model driven by ``controls``.

:func:`verify_own` (``gf.verify(scenario, sol)`` for a scenario of :func:`grasp_at`) runs
the model exactly as the user wrote it (its geoms, contacts and ``<pair>`` s, solver
options, time step, joint limits, damping, couplings, springs), with gravity as the scene
has it (or as ``grasp_at(gravity=)`` set it), from the scenario's posture at rest:

* the hand's actuators get ``data.ctrl = scenario.controls(λ_k)`` (clipped to ctrlrange:
  ``settings["clipped"]`` names any actuator that had to be), actuators the hand does not
  use hold their place; filter activations start at their control;
* a hand without actuators gets its joint torques as generalised forces
  (``qfrc_applied = A u``, or ``Jᵀλ - τ_0`` when its torques are unlimited);
* a load other than the object's weight (``sol.wrench - scenario.weight``) is applied at the
  object's centre of mass (``xfrc_applied``).

λ_k = λ_p + k (λ* - λ_p) as in :mod:`graspforce.mujoco.physics` (``squeeze`` k; the hold
factor is the smallest k that holds). ``indeterminate`` counts the internal-force directions
no control sees (:attr:`graspforce.mujoco.MujocoScenario.indeterminate`): along them the
forces MuJoCo settles to are its compliance's choice, not the plan's. "Held": after
``settle`` the object moves less than ``max_drift_mm`` and turns less than
``max_rotation_deg`` relative to the hand base until ``duration``. The contact forces
MuJoCo applies are reported beside the plan's, matched by the geom pair MuJoCo reported at
the posture (else the nearest planned contact on the body).
"""

from __future__ import annotations

import copy
from types import SimpleNamespace

import numpy as np

from graspforce.errors import InputError

from ._require import mujoco
from .physics import (
    VerifyResult,
    _contact_forces,
    _DriftWatch,
    _hold_factor,
    _scaled,
    contact_checks,
)

__all__ = ["OWN_DEFAULTS", "verify_own"]

#: Simulation settings of the own-model check (None: the model's time step)
OWN_DEFAULTS = {
    "duration": 0.4,  # [s]
    "settle": 0.05,  # [s]
    "timestep": None,  # [s]
    "max_drift_mm": 2.0,
    "max_rotation_deg": 3.0,
}


def _options(settings: dict) -> dict:
    unknown = set(settings) - set(OWN_DEFAULTS)
    if unknown:
        raise InputError(
            f"unknown verify settings {sorted(unknown)} for the own-model check; allowed: "
            f"{sorted(OWN_DEFAULTS)}"
        )
    opts = dict(OWN_DEFAULTS)
    for k, v in settings.items():
        if k == "timestep" and v is None:
            continue
        try:
            opts[k] = float(v)
        except (TypeError, ValueError) as e:
            raise InputError(f"verify setting {k} must be a number, got {v!r}") from e
        if not (np.isfinite(opts[k]) and opts[k] > 0):
            raise InputError(f"verify setting {k} must be finite and > 0, got {v!r}")
    if opts["settle"] >= opts["duration"]:
        raise InputError("settle must be shorter than duration")
    return opts


class _Own:
    """The user's model ready to run from the scenario's posture."""

    def __init__(self, sc, opts):
        self.sc = sc
        self.model = copy.deepcopy(sc.hand.model)
        self.model.opt.gravity[:] = sc.gravity
        if opts["timestep"] is not None:
            self.model.opt.timestep = opts["timestep"]
        self.steps = max(1, round(opts["duration"] / self.model.opt.timestep))
        self.settle = max(1, round(opts["settle"] / self.model.opt.timestep))
        self.extra = np.asarray(sc.weight, dtype=float)  # replaced per run by the load
        # the attributes the drift watch and the contact-force matcher of physics read
        self.obj, self.base = sc.object_body, sc.hand.base_body
        self.pushers = list(sc.contact_bodies)

    def drive(self, lam):
        """(ctrl or None, generalised forces on the hand dofs or None, clipped names)."""
        sc = self.sc
        ha = sc.hand_actuation
        tau = sc.joint_jacobian.T @ lam
        if ha is None or ha.actuation is None:
            tau0 = 0.0 if ha is None else ha.spring + ha.weight
            return None, tau - tau0, []
        u = ha.actuation.actuator_forces(tau)
        if self.model.nu == 0:  # implicit joint channels: the joint torques themselves
            return None, ha.actuation.matrix @ u, []
        ctrl = ha.controls(u, clip=True)
        try:
            ha.controls(u)
            clipped = []
        except InputError:
            clipped = _beyond(ha, u) or ["(a control beyond its ctrlrange)"]
        return ctrl, None, clipped

    def run(self, lam, wrench):
        mj = mujoco()
        m, sc = self.model, self.sc
        d = mj.MjData(m)
        d.qpos[:] = sc.qpos
        d.qvel[:] = 0.0
        ctrl, gen, clipped = self.drive(lam)
        if ctrl is not None:
            d.ctrl[:] = ctrl
            for a in range(m.nu):  # filter dynamics start settled
                adr = int(m.actuator_actadr[a])
                if adr >= 0 and m.actuator_dyntype[a] != mj.mjtDyn.mjDYN_INTEGRATOR:
                    d.act[adr] = ctrl[a]
        if gen is not None:
            d.qfrc_applied[sc.hand.dof_adr] = gen
        load = np.asarray(wrench, dtype=float) - np.asarray(sc.weight, dtype=float)
        d.xfrc_applied[sc.object_body] = load
        mj.mj_forward(m, d)
        watch = _DriftWatch(self, self.settle, self.max_drift)
        problem = SimpleNamespace(grasp=sc.grasp)
        snap = None
        for s in range(self.steps):
            mj.mj_step(m, d)
            if not np.all(np.isfinite(d.qpos)):
                return False, float("inf"), float("inf"), snap, 0.0, clipped
            if s + 1 == self.settle:
                snap = _contact_forces(m, d, self, problem)
            if watch.after(d, s):
                break
        held = watch.drift < self.max_drift and watch.rot < self.max_rot
        forces, unplanned = _contact_forces(m, d, self, problem) if held else (snap or (None, 0))
        return held, watch.drift, watch.rot, forces, unplanned, clipped


def _beyond(ha, u) -> list[str]:
    """Actuators whose channel force is outside its bounds (their controls get clipped)."""
    act = ha.actuation
    slack = 1e-9 * (1 + np.abs(u))
    out = []
    for c, members in enumerate(ha.members):
        if u[c] < act.lower[c] - slack[c] or u[c] > act.upper[c] + slack[c]:
            out.extend(ha._names[a] for a in members)
    return out


def verify_own(
    sc,
    solution,
    *,
    squeeze: float = 1.0,
    hold_factor: bool = True,
    max_factor: float = 8.0,
    hold_tolerance: float = 0.01,
    **settings,
):
    """Simulate ``sc``'s own MuJoCo model with ``solution`` made by its actuators (module
    docstring); a :class:`graspforce.mujoco.physics.VerifyResult` with ``mode == "own"``."""
    opts = _options(settings)
    sim = _Own(sc, opts)
    sim.max_drift, sim.max_rot = opts["max_drift_mm"], opts["max_rotation_deg"]
    problem = sc.problem
    lam = np.asarray(solution.lam, dtype=float)
    wrench = np.asarray(solution.wrench, dtype=float)

    def run(k):
        return sim.run(_scaled(problem, lam, wrench, k), wrench)

    held, drift, rot, forces, unplanned, clipped = run(squeeze)
    checks = contact_checks(problem, _scaled(problem, lam, wrench, squeeze), forces)
    hf = _hold_factor(run, squeeze, bool(held), max_factor, hold_tolerance) if hold_factor else None
    return VerifyResult(
        held=bool(held),
        drift_mm=float(drift),
        rotation_deg=float(rot),
        hold_factor=hf,
        contacts=checks,
        squeeze=float(squeeze),
        mode="own",
        unplanned_force=float(unplanned),
        indeterminate=int(sc.indeterminate.shape[1]),
        settings={
            **opts,
            "timestep": sim.model.opt.timestep,
            "clipped": clipped,
            "geometry": "model",
        },
    )

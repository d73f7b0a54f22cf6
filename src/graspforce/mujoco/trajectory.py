"""Held the whole way: simulate a manipulation plan in MuJoCo, in the hand's frame.

:func:`graspforce.manipulation.plan` gives, at samples t_i of a 6-DOF trajectory, the load
g(t_i) in the palm frame (gravity turned with the hand, plus the inertial terms
-m a_b and -(I alpha + omega x I omega)) and the optimal forces lambda(t_i).  This module
simulates the object with the hand held FIXED and the time-varying wrench g(t) applied at the
object (as :func:`graspforce.mujoco.physics.verify` applies the static load), the hand
driven by tau(t) = J^T lambda_k(t) (or force pads), both interpolated linearly between
samples at every simulation step.

Why a fixed hand is the honest hand-frame simulation: in the (accelerating, rotating) palm
frame the object obeys Newton-Euler with the fictitious forces of the frame's motion added,
and for an object at rest in that frame those are exactly -m a_b (translation, with the
Euler and centrifugal parts of a rotating frame folded in, since a_b is the COM's
acceleration) and -(I alpha + omega x I omega) (rotation): the inertial part of g(t).  What
it leaves out: the Coriolis force -2 m omega x v_rel and the corresponding rotational terms
on the object's motion RELATIVE to the hand (v_rel, its drift rate), and the change of the
centrifugal/Euler forces with the drift's displacement; both are first order in the drift
(second order in "drift x hand rate") and vanish for a held object, which is what is being
tested.  The fingers' own inertial loads are not simulated either (the hand's torques are
the plan's, as in ``verify``).

Timeline: ``settle`` s at the first sample's load and forces (the contacts take up their
load), then the trajectory from t_0 to t_{n-1}.  "Held the whole way": from the end of the
settle time to the end, the object's centre moves less than ``max_drift_mm`` and turns less
than ``max_rotation_deg`` relative to the hand (the verify defaults).  Samples the plan could
not hold have no forces (NaN): there the hand keeps the last held command (a controller that
rejects infeasible commands), so a plan run beyond its feasible speed-up is simulated with
forces that no longer balance its load.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from graspforce.errors import InputError

from ._require import mujoco
from .physics import (
    _center_local,
    _DriftWatch,
    _number,
    _options,
    _scaled,
    _source,
    _step,
)

__all__ = ["PlanVerifyResult", "verify_plan"]


@dataclass(frozen=True)
class PlanVerifyResult:
    """Outcome of :func:`verify_plan`.  ``drift_mm``/``rotation_deg`` (n,) the largest drift
    and rotation up to each sample's time; ``first_failure`` the first sample (0-based) by whose
    time a bound was broken (None when held the whole way)."""

    held: bool
    max_drift_mm: float
    max_rotation_deg: float
    first_failure: int | None
    drift_mm: np.ndarray
    rotation_deg: np.ndarray
    squeeze: float
    mode: str
    held_samples_planned: int  # samples the plan itself held (the others reuse the last)
    settings: dict = field(default_factory=dict)

    def summary(self) -> str:
        word = "held the whole way" if self.held else "NOT held"
        where = (
            ""
            if self.first_failure is None
            else f"; fails first at sample {self.first_failure + 1} of {len(self.drift_mm)}"
        )
        n = len(self.drift_mm)
        gaps = (
            ""
            if self.held_samples_planned == n
            else f" (the plan holds {self.held_samples_planned}/{n} samples; the others "
            "reuse the last held forces)"
        )
        return (
            f"{word} at squeeze k = {self.squeeze:g} ({self.mode}): max drift "
            f"{self.max_drift_mm:.3g} mm, max rotation {self.max_rotation_deg:.3g} deg"
            f"{where}{gaps}"
        )


class _Load:
    """Stand-in for a Solution where the simulation set-up needs a wrench (pads' mass)."""

    def __init__(self, wrench: np.ndarray) -> None:
        self.wrench = wrench


def _filled(forces: np.ndarray) -> tuple[np.ndarray, int]:
    """Forces with each unheld (NaN) row replaced by the last held one (module docstring)."""
    ok = np.all(np.isfinite(forces), axis=1)
    if not ok[0]:
        raise InputError("the plan does not hold its first sample: nothing to start from")
    out = forces.copy()
    for i in range(1, len(out)):
        if not ok[i]:
            out[i] = out[i - 1]
    return out, int(ok.sum())


def _check_plan(plan, problem) -> None:
    for name in ("times", "loads", "forces"):
        if not hasattr(plan, name):
            raise InputError(f"verify_plan needs a manipulation Plan, got {type(plan).__name__}")
    n = len(plan.times)
    if plan.loads.shape != (n, 6) or plan.forces.shape != (n, problem.G.shape[1]):
        raise InputError(
            f"the plan's loads {plan.loads.shape} / forces {plan.forces.shape} do not fit "
            f"{n} samples of this problem ({problem.G.shape[1]} force components)"
        )


def verify_plan(
    scenario,
    plan,
    *,
    squeeze: float = 1.05,
    pads: bool = False,
    geometry: str = "pads",
    mass: float | None = None,
    **settings,
) -> PlanVerifyResult:
    """Simulate ``plan`` (a :class:`graspforce.manipulation.Plan` of ``scenario``) in the hand
    frame (module docstring): held the whole way or not.

    Args:
        scenario: the scenario the plan was made for (``paper_grasp``, ``grasp_at``).
        plan: its :class:`~graspforce.manipulation.Plan`.
        squeeze: the hold factor k of every sample, lambda_k = lambda_p + k (lambda* -
            lambda_p) with lambda_p = -G^+ g(t) (as in ``verify``: k scales only the squeeze).
        pads, geometry, mass: as :func:`graspforce.mujoco.physics.verify`.
        settings: ``settle``, ``timestep``, ``max_drift_mm``, ``max_rotation_deg``,
            ``noslip_iterations``, ... of :data:`~graspforce.mujoco.physics.DEFAULTS`
            (``duration`` is the settle time plus the plan's length and is not accepted).
    """
    mujoco()
    if "duration" in settings:
        raise InputError("verify_plan: the duration is the plan's; set settle/timestep only")
    squeeze = _number("squeeze", squeeze, 0.0, 1e3)
    if geometry not in ("pads", "model"):
        raise InputError(f"geometry must be 'pads' or 'model', got {geometry!r}")
    problem = getattr(scenario, "problem", scenario)
    _check_plan(plan, problem)
    times = np.asarray(plan.times, dtype=float) - float(plan.times[0])
    settle = float(settings.get("settle", 0.05))
    opts = _options({**settings, "duration": settle + times[-1] + 1e-12})
    loads = np.asarray(plan.loads, dtype=float)
    forces, planned = _filled(np.asarray(plan.forces, dtype=float))
    lam = np.array([_scaled(problem, f, g, squeeze) for f, g in zip(forces, loads)])
    if mass is None and hasattr(scenario, "object"):
        mass = scenario.object.mass
    problem, sim = _source(scenario, _Load(loads[0]), pads, mass, opts, geometry)
    sim.center_local = _center_local(sim)
    drift, rot = _simulate(sim, times, lam, loads, opts)
    bad = (drift >= opts["max_drift_mm"]) | (rot >= opts["max_rotation_deg"])
    first = int(np.argmax(bad)) if bad.any() else None
    return PlanVerifyResult(
        held=first is None,
        max_drift_mm=float(drift.max()),
        max_rotation_deg=float(rot.max()),
        first_failure=first,
        drift_mm=drift,
        rotation_deg=rot,
        squeeze=squeeze,
        mode=sim.mode,
        held_samples_planned=planned,
        settings={**opts, "geometry": sim.geometry},
    )


def _at(times: np.ndarray, values: np.ndarray, t: float) -> np.ndarray:
    """Linear interpolation of the rows of ``values`` at time t (clamped to the ends)."""
    i = int(np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 2))
    w = float(np.clip((t - times[i]) / (times[i + 1] - times[i]), 0.0, 1.0))
    return (1.0 - w) * values[i] + w * values[i + 1]


def _simulate(sim, times, lam, loads, opts) -> tuple[np.ndarray, np.ndarray]:
    """Run settle + trajectory; (n,) running max of drift [mm] and rotation [deg] by each
    sample's time (inf from the step the state blew up)."""
    mj = mujoco()
    m = sim.model
    d = mj.MjData(m)
    d.qpos[:] = sim.qpos
    mj.mj_forward(m, d)
    dt = opts["timestep"]
    settle = round(opts["settle"] / dt)
    steps = settle + int(np.ceil(times[-1] / dt))
    q_ref = None if sim.hold_q is None else sim.qpos[sim.hold_q].copy()
    n = len(times)
    drift_at, rot_at = np.zeros(n), np.zeros(n)
    watch = _DriftWatch(sim, settle, opts["max_drift_mm"])
    k = 0  # next sample whose time has not been reached
    for s in range(steps):
        t = max(0.0, (s - settle) * dt)
        _step(mj, d, sim, sim.push(_at(times, lam, t)), q_ref, _at(times, loads, t))
        if not np.all(np.isfinite(d.qpos)):
            watch.drift = watch.rot = float("inf")
            break
        if watch.after(d, s):
            break  # long gone: its running max stands for every later sample
        t_done = (s + 1 - settle) * dt
        while k < n and times[k] <= t_done + 1e-12:
            drift_at[k], rot_at[k] = watch.drift, watch.rot
            k += 1
    drift_at[k:], rot_at[k:] = watch.drift, watch.rot
    return drift_at, rot_at

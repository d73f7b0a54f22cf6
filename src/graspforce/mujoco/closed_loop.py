"""The closed loop: :class:`graspforce.RealtimeSolver` at the control rate, the user's own
MuJoCo hand holding its object while the load changes.

:func:`hold` runs the scenario's model as :func:`graspforce.mujoco.own.verify_own` does (its
geoms, actuators, couplings, springs, gravity as the scene has it), from the scenario's
posture at rest.  Every control period T = 1 / ``rate``:

1. the load at t = i T, g_i = weight + w(t_i) [N, N m] (``load``: w a callable of t [s], or
   an (n, 6) trajectory whose row i holds during period i, its last row after its end);
2. ``RealtimeSolver(scenario.problem).solve(g_i)``: the contact forces λ_i the grasp needs
   (warm-started by the previous period), hence the actuator forces u_i (``sol.actuator_forces``);
3. the controls that make u_i at the *current* posture: c = (u - b(L)) / g(L) per actuator
   from its gain g and bias b at its current length L (a position servo: c = L + u / kp), so
   the servos act as force sources and do not lose force as the fingers move;
4. the extra load w(t_i) on the object's centre of mass (``xfrc_applied``) and T of steps.

A period whose load has no answer (``infeasible``) keeps the previous controls.  With
``feedback=False`` the controls of the first period are kept for the whole run (the
open-loop baseline).  "Held" at a period: the object has moved less than ``max_drift_mm``
and turned less than ``max_rotation_deg`` relative to the hand base since ``settle``.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, replace

import numpy as np

from graspforce.errors import DimensionError, InputError

from ._require import mujoco
from .actuators import _static_force_model
from .physics import _drift_rotation, _pose_in_base

__all__ = ["HoldRecord", "hold"]


@dataclass(frozen=True)
class HoldRecord:
    """Per control period i (rows): what the loop asked for and what MuJoCo did.

    Attributes:
        times: (n,) t_i [s] at the start of the period.
        wrenches: (n, 6) the load g_i the solver was given (weight included) [N, N m].
        status: (n,) the solver's status per period ("optimal", "infeasible", ...).
        forces: (n, m) the planned contact forces λ_i (NaN where no answer) [N, N m].
        controls: (n, nu) ``data.ctrl`` during the period.
        clipped: (n,) number of controls clipped to their ctrlrange.
        drift_mm, rotation_deg: (n,) the object's drift and rotation relative to the hand
            base at the end of the period (0 before ``settle``).
        held: (n,) bool, drift and rotation within bounds up to the end of the period.
        feedback: whether the solver ran every period (False: open loop).
    """

    times: np.ndarray
    wrenches: np.ndarray
    status: list
    forces: np.ndarray
    controls: np.ndarray
    clipped: np.ndarray
    drift_mm: np.ndarray
    rotation_deg: np.ndarray
    held: np.ndarray
    feedback: bool

    @property
    def held_all(self) -> bool:
        """True when the object was held through every period."""
        return bool(self.held.size and self.held[-1])

    def summary(self) -> str:
        n = len(self.times)
        lost = int(np.argmin(self.held)) if not self.held_all else None
        loop = "closed loop" if self.feedback else "open loop"
        if lost is None:
            verdict = f"held for {n} periods ({self.times[-1] + self._period:.3g} s)"
        else:
            verdict = f"lost at t = {self.times[lost]:.3g} s (period {lost + 1} of {n})"
        return (
            f"{loop}: {verdict}; max drift {np.max(self.drift_mm):.3g} mm, max rotation "
            f"{np.max(self.rotation_deg):.3g} deg, {sum(s != 'optimal' for s in self.status)} "
            f"periods without an answer, {int(np.sum(self.clipped))} clipped controls"
        )

    @property
    def _period(self) -> float:
        return float(self.times[1] - self.times[0]) if len(self.times) > 1 else 0.0


def _load_fn(load, n: int):
    """w(i, t) (6,) from None, a callable of t, or an (n, 6) trajectory."""
    if load is None:
        zero = np.zeros(6)
        return lambda i, t: zero
    if callable(load):

        def call(i, t):
            w = np.asarray(load(t), dtype=float).reshape(-1)
            if w.shape != (6,) or not np.all(np.isfinite(w)):
                raise InputError(f"load({t:.6g}) must return 6 finite numbers [N, N m]")
            return w

        return call
    try:
        arr = np.asarray(load, dtype=float)
    except (TypeError, ValueError) as e:
        raise InputError("load must be None, a callable of time or an (n, 6) array") from e
    if arr.ndim != 2 or arr.shape[1] != 6 or arr.shape[0] == 0:
        raise DimensionError(f"a load trajectory must have shape (n, 6), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InputError("the load trajectory must contain only finite numbers")
    return lambda i, t: arr[min(i, arr.shape[0] - 1)]


def _controls_now(ha, m, d, u) -> tuple[np.ndarray, int]:
    """(ctrl, number clipped): the controls that make channel forces u at the current
    posture of ``d`` (gains and biases at the actuators' current lengths)."""
    gains, biases = ha.gains.copy(), ha.biases.copy()
    for a in range(m.nu):
        gains[a], biases[a], _, _ = _static_force_model(m, d, a)
    now = replace(ha, gains=gains, biases=biases)
    raw = [(a, (f - biases[a]) / gains[a]) for a, f in _member_forces(now, u) if gains[a]]
    beyond = sum(not (ha.ctrl_lower[a] <= c <= ha.ctrl_upper[a]) for a, c in raw)
    return now.controls(u, clip=True), int(beyond)


def _member_forces(ha, u):
    for c, members in enumerate(ha.members):
        if members:
            yield from zip(members, ha._split(c, members, u[c]))


def _checked(scenario, seconds, rate):
    from .contacts import MujocoScenario

    if not isinstance(scenario, MujocoScenario):
        raise InputError("hold needs a MuJoCo scenario (graspforce.mujoco.grasp_at)")
    ha = scenario.hand_actuation
    if ha is None or ha.actuation is None or scenario.hand.model.nu == 0:
        raise InputError("hold drives the hand's own actuators: this model has none")
    if ha.integrator:
        raise InputError("hold cannot set the force of integrator actuators")
    m = scenario.hand.model
    rate = 1.0 / (10 * m.opt.timestep) if rate is None else float(rate)
    seconds = float(seconds)
    if not (np.isfinite(seconds) and seconds > 0):
        raise InputError(f"seconds must be finite and > 0, got {seconds!r}")
    if not (np.isfinite(rate) and 0 < rate <= 1.0 / m.opt.timestep):
        raise InputError(
            f"rate must be in (0, {1.0 / m.opt.timestep:g}] Hz (at most one period per "
            f"time step of {m.opt.timestep:g} s), got {rate!r}"
        )
    return rate, seconds


def hold(
    scenario,
    seconds: float,
    load=None,
    *,
    rate: float | None = None,
    feedback: bool = True,
    settle: float = 0.05,
    max_drift_mm: float = 2.0,
    max_rotation_deg: float = 3.0,
) -> HoldRecord:
    """Hold ``scenario``'s object for ``seconds`` [s] with the solver in the loop (module
    docstring).  ``rate`` [Hz]: the control rate (default: every 10 time steps of the
    model); ``load``: the extra wrench on the object's centre of mass, world frame [N, N m]
    (None, a callable of t [s], or an (n, 6) trajectory, one row per control period)."""
    from graspforce.realtime.solver import RealtimeSolver

    rate, seconds = _checked(scenario, seconds, rate)
    mj = mujoco()
    ha = scenario.hand_actuation
    m = copy.deepcopy(scenario.hand.model)
    m.opt.gravity[:] = scenario.gravity
    d = mj.MjData(m)
    d.qpos[:] = scenario.qpos
    mj.mj_forward(m, d)
    per = max(1, round(1.0 / (rate * m.opt.timestep)))
    n = max(1, round(seconds / (per * m.opt.timestep)))
    settle_period = min(n - 1, int(settle / (per * m.opt.timestep)))
    w_of = _load_fn(load, n)
    rts = RealtimeSolver(scenario.problem)
    watch = _Watch(scenario)
    weight = np.asarray(scenario.weight, dtype=float)
    rows = {k: [] for k in ("t", "g", "status", "lam", "ctrl", "clip", "drift", "rot")}
    ctrl, clip, lam = ha._hold(), 0, np.full(scenario.problem.n_vars, np.nan)
    for i in range(n):
        t = i * per * m.opt.timestep
        w = w_of(i, t)
        g = weight + w
        if feedback or i == 0:
            sol = rts.solve(g)
            status = sol.status
            if sol.found:
                lam = np.asarray(sol.lam, dtype=float).copy()
                ctrl, clip = _controls_now(ha, m, d, sol.actuator_forces)
        d.ctrl[:] = ctrl
        d.xfrc_applied[scenario.object_body] = w
        for _ in range(per):
            mj.mj_step(m, d)
        if i == settle_period:
            watch.start(d)
        drift, rot = watch.now(d) if i > settle_period else (0.0, 0.0)
        for k, v in zip(rows, (t, g, status, lam.copy(), ctrl.copy(), clip, drift, rot)):
            rows[k].append(v)
    drift, rot = np.array(rows["drift"]), np.array(rows["rot"])
    ok = (drift < max_drift_mm) & (rot < max_rotation_deg) & np.all(np.isfinite(d.qpos))
    return HoldRecord(
        times=np.array(rows["t"]),
        wrenches=np.array(rows["g"]),
        status=rows["status"],
        forces=np.array(rows["lam"]),
        controls=np.array(rows["ctrl"]),
        clipped=np.array(rows["clip"]),
        drift_mm=drift,
        rotation_deg=rot,
        held=np.logical_and.accumulate(ok),
        feedback=bool(feedback),
    )


class _Watch:
    """The object's pose relative to the hand base from the settle period on."""

    def __init__(self, sc) -> None:
        self.obj, self.base = sc.object_body, sc.hand.base_body
        self.p0 = self.r0 = None

    def start(self, d) -> None:
        self.p0, self.r0 = _pose_in_base(d, self)

    def now(self, d) -> tuple[float, float]:
        return _drift_rotation(d, self, self.p0, self.r0)

"""Forces while manipulating: Newton-Euler loads along a 6-DOF trajectory, and a plan over it.

The hand holds the object with a fixed grasp and moves it.  The object's pose over time is
given by samples: ``times`` (n,) [s], ``positions`` (n, 3) [m] of its centre of mass in a
world (inertial) frame, and ``rotations`` (a scipy ``Rotation`` of length n) mapping a
body frame rigidly attached to the object (for a hand-held object: the palm frame) to the
world.  Derivatives come from splines through the samples:

- position: ``scipy.interpolate.CubicSpline`` (not-a-knot ends, exact for cubic motion),
  a = p''(t) in the world frame, then a_b = R^T a in the body frame;
- orientation: ``scipy.spatial.transform.RotationSpline`` (cubic rotation vectors, continuous
  angular rate and acceleration), whose rates omega and alpha = d omega / dt are in the BODY
  frame (checked against a known spin in the tests).

Newton-Euler about the centre of mass, in the body frame (I the body-frame inertia tensor
[kg m^2], constant there), gives the external load the contacts must cancel
(graspforce's convention G lambda = -g):

    g = [ m (R^T g_vec - a_b) ;  -(I alpha + omega x I omega) ]        [N, N m]

(the object's weight minus its inertial force; the moment the contacts must supply is
I alpha + omega x I omega, so the load is its negative).  As the hand turns, gravity turns
in the body frame: that is how a pouring motion loads the grasp.

:func:`plan` tracks the optimal forces along the loads with the real-time solver, marks the
samples the grasp cannot hold (and which constraint stops it) and finds the largest speed-up
of the trajectory that stays feasible.  :func:`verify_plan` simulates a plan in MuJoCo (in the
hand frame, :mod:`graspforce.mujoco.trajectory`): held the whole way or not.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike
from scipy.interpolate import CubicSpline
from scipy.spatial.transform import Rotation, RotationSpline

from .core.checks import check_positive, check_vector
from .errors import DimensionError, InputError

__all__ = ["Plan", "Trajectory", "inertia", "loads", "plan", "verify_plan"]


@dataclass
class Trajectory:
    """Samples of a motion: times (n,) [s], COM positions (n, 3) [m] in the world frame,
    rotations (n,) body (palm) frame -> world."""

    times: np.ndarray
    positions: np.ndarray
    rotations: Rotation

    def scaled(self, speed: float) -> Trajectory:
        """The same path run ``speed`` times faster (times / speed)."""
        return Trajectory(self.times / speed, self.positions, self.rotations)


def _check_samples(times: object, positions: object, rotations: object):
    t = np.asarray(times, dtype=float)
    if t.ndim != 1 or t.size < 4:
        raise DimensionError(f"times must be (n,) with n >= 4 samples, got shape {t.shape}")
    if not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
        raise InputError("times must be finite and strictly increasing [s]")
    p = np.asarray(positions, dtype=float)
    if p.shape != (t.size, 3) or not np.all(np.isfinite(p)):
        raise DimensionError(f"positions must be finite, shape ({t.size}, 3), got {p.shape}")
    if not isinstance(rotations, Rotation) or rotations.single or len(rotations) != t.size:
        raise InputError(
            f"rotations must be a scipy Rotation sequence of {t.size} orientations (body -> world)"
        )
    return t, p


def loads(
    mass: float,
    inertia: ArrayLike,
    times: ArrayLike,
    positions: ArrayLike,
    rotations: Rotation,
    gravity: ArrayLike = (0.0, 0.0, -9.81),
    frame: str = "body",
) -> np.ndarray:
    """(n, 6) external load on the object at each sample (see the module docstring).

    mass [kg]; inertia (3, 3) body-frame tensor about the COM [kg m^2]; gravity (3,) [m/s^2]
    in the world frame.  ``frame="body"`` (default: the frame a fixed grasp lives in) or
    ``"world"`` (both force and moment rotated by R).
    """
    m = check_positive("mass [kg]", mass)
    inertia_b = np.asarray(inertia, dtype=float)
    if inertia_b.shape != (3, 3) or not np.all(np.isfinite(inertia_b)):
        raise DimensionError(f"inertia must be a finite (3, 3) tensor, got {inertia_b.shape}")
    if not np.allclose(inertia_b, inertia_b.T) or np.linalg.eigvalsh(inertia_b).min() < 0:
        raise InputError("inertia must be symmetric positive semidefinite [kg m^2]")
    if frame not in ("body", "world"):
        raise InputError(f"frame must be 'body' or 'world', got {frame!r}")
    gv = check_vector("gravity [m/s^2]", gravity, 3)
    t, p = _check_samples(times, positions, rotations)
    a_w = CubicSpline(t, p, axis=0)(t, 2)
    spline = RotationSpline(t, rotations)
    omega, alpha = spline(t, 1), spline(t, 2)  # body frame
    inv = rotations.inv()
    force = m * inv.apply(gv - a_w)
    moment = -(alpha @ inertia_b.T + np.cross(omega, omega @ inertia_b.T))
    if frame == "world":
        force, moment = rotations.apply(force), rotations.apply(moment)
    return np.hstack([force, moment])


def inertia(shape: Any) -> np.ndarray:
    """Inertia tensor [kg m^2] about the COM of a homogeneous Box or Cylinder, in the frame
    its ``rotation`` maps to (the palm frame for the paper's scenarios)."""
    m = shape.mass
    if hasattr(shape, "size"):  # Box: edges along its own axes
        a, b, c = shape.size
        local = m / 12.0 * np.diag([b * b + c * c, a * a + c * c, a * a + b * b])
    elif hasattr(shape, "radius"):  # Cylinder: axis z
        r, h = shape.radius, shape.length
        side = m * (3 * r * r + h * h) / 12.0
        local = np.diag([side, side, m * r * r / 2.0])
    else:
        raise InputError(f"no inertia formula for {type(shape).__name__}")
    R = shape.rotation
    return R @ local @ R.T


@dataclass
class Plan:
    """Forces along a trajectory.

    times (n,) [s]; loads (n, 6) in the palm frame; forces (n, m) [N, N m] (NaN where not
    held); joint_torques (n, k) or None; status (n,); held (n,) bool; limit (n,) the
    constraint that stops an unheld sample ("" where held; "torque limits", "actuation"
    (the problem's actuators, couplings or springs), "friction" (no torques would help),
    "range" (no contact forces can produce it)); torque_use (n,) max_j tau_j / its limit
    (1 = at a limit; with an actuation, of the actuator forces); speedup: the largest factor
    s (time / s) for which every sample is held (0 if even the static loads fail).
    """

    times: np.ndarray
    loads: np.ndarray
    forces: np.ndarray
    joint_torques: np.ndarray | None
    status: np.ndarray
    held: np.ndarray
    limit: np.ndarray
    torque_use: np.ndarray
    speedup: float
    latency: np.ndarray


def _torque_use(problem: Any, torques: np.ndarray | None) -> np.ndarray:
    """(n,) max_j of tau_j / tau_U,j (tau_U > 0) and tau_j / tau_L,j (tau_L < 0): 1 at a limit.

    With an actuation the same of the actuator forces u = Q_u (tau - tau_0) against their
    limits (:meth:`graspforce.Actuation.actuator_forces`)."""
    if torques is None or problem.torque_upper is None:
        return np.full(0 if torques is None else len(torques), np.nan)
    act = getattr(problem, "actuation", None)
    if act is not None:
        torques = np.array([act.actuator_forces(t) for t in np.asarray(torques)])
        tu, tl = act.upper, act.lower
    else:
        tu, tl = problem.torque_upper, problem.torque_lower
    up_ok, lo_ok = np.isfinite(tu) & (tu > 0), np.isfinite(tl) & (tl < 0)
    up = np.where(up_ok, torques / np.where(up_ok, tu, 1.0), 0.0)
    lo = np.where(lo_ok, torques / np.where(lo_ok, tl, 1.0), 0.0)
    return np.max(np.maximum(up, lo), axis=1)


def _limits(problem: Any, wrenches: np.ndarray, held: np.ndarray) -> np.ndarray:
    """Which constraint stops each unheld sample (exact solves on relaxed problems)."""
    from .solvers import solve

    out = np.array([""] * len(wrenches), dtype=object)
    actuated = getattr(problem, "actuation", None) is not None
    relaxed = (
        problem.with_options(torque_lower=None, torque_upper=None, actuation=None)
        if problem.has_torque_limits or actuated
        else None
    )
    for i in np.nonzero(~held)[0]:
        g = wrenches[i]
        if problem.outside_range(g):
            out[i] = "range"
        elif relaxed is not None and solve(relaxed, g).found:
            out[i] = "actuation" if actuated else "torque limits"
        else:
            out[i] = "friction"
    return out


def _all_held(solver: Any, problem: Any, wrenches: np.ndarray) -> bool:
    from .realtime import track

    return bool(track(problem, wrenches, solver=solver).found.all())


def plan(
    scenario: Any,
    trajectory: Trajectory,
    gravity: ArrayLike = (0.0, 0.0, -9.81),
    max_speedup: float = 100.0,
) -> Plan:
    """Track optimal forces along ``trajectory``: ``rotations`` the palm frame's orientation
    (palm -> world), ``positions`` the held object's COM in the world frame [m].

    ``scenario`` has ``.problem`` (its grasp in the palm frame, wrench about the object's
    COM) and ``.object`` (mass, shape for the inertia).  The loads are
    :func:`loads` in the palm (body) frame.  The speed-up is found by a geometric scan of
    s in (0, max_speedup] (factor 1.25) and bisection (relative 1e-3) at the first failure;
    loads grow as s^2 (a, alpha, omega^2), gravity stays.
    """
    from .realtime import RealtimeSolver, track

    problem = scenario.problem
    mass, I = scenario.object.mass, inertia(scenario.object)
    w = loads(mass, I, trajectory.times, trajectory.positions, trajectory.rotations, gravity)
    solver = RealtimeSolver(problem)
    res = track(problem, w, solver=solver)
    held = res.found
    speed = _speedup(
        lambda s: _all_held(solver, problem, _scaled_loads(mass, I, trajectory, gravity, s)),
        max_speedup,
    )
    return Plan(
        times=trajectory.times.copy(),
        loads=w,
        forces=res.forces,
        joint_torques=res.joint_torques,
        status=res.status,
        held=held,
        limit=_limits(problem, w, held),
        torque_use=_torque_use(problem, res.joint_torques),
        speedup=speed,
        latency=res.latency,
    )


def _scaled_loads(mass, I, traj: Trajectory, gravity, s: float) -> np.ndarray:
    if s == 0.0:  # the static limit: only gravity, in each sample's orientation
        gv = check_vector("gravity [m/s^2]", gravity, 3)
        f = mass * traj.rotations.inv().apply(np.tile(gv, (len(traj.times), 1)))
        return np.hstack([f, np.zeros_like(f)])
    t = traj.scaled(s)
    return loads(mass, I, t.times, t.positions, t.rotations, gravity)


def _speedup(ok: Any, hi: float) -> float:
    """Largest s with ok(s) on a geometric grid up to ``hi``, refined by bisection."""
    if not ok(0.0):
        return 0.0
    lo, s = 0.0, 1e-2
    while s <= hi:
        if not ok(s):
            break
        lo, s = s, s * 1.25
    else:
        return lo
    a, b = lo, s
    while b - a > 1e-3 * b:
        mid = 0.5 * (a + b)
        a, b = (mid, b) if ok(mid) else (a, mid)
    return a


def verify_plan(scenario: Any, plan_result: Plan, **options: Any):
    """Simulate ``plan_result`` (:func:`plan` of ``scenario``) in MuJoCo with the hand frame's
    time-varying load g(t) and the plan's forces lambda(t): held the whole way or not.

    See :func:`graspforce.mujoco.trajectory.verify_plan` (options ``squeeze``, ``pads``,
    ``geometry``, ``settle``, ``timestep``, ``max_drift_mm``, ``max_rotation_deg``, ...) and
    its module docstring for why a fixed hand with g(t) applied is the hand-frame simulation
    and what it leaves out.  Needs the ``mujoco`` extra.
    """
    from .mujoco.trajectory import verify_plan as _verify_plan

    return _verify_plan(scenario, plan_result, **options)

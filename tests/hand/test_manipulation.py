"""gf.manipulation: Newton-Euler loads against hand-derived values; plan over a trajectory."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import graspforce as gf
from graspforce.errors import DimensionError, InputError
from graspforce.manipulation import Trajectory, inertia, loads, plan

BOX = np.diag([0.01, 0.02, 0.03]) + 0.002 * np.ones((3, 3))  # not principal axes [kg m^2]
R0 = Rotation.from_euler("xyz", [20, -30, 50], degrees=True)
T = np.linspace(0.0, 1.0, 101)


def test_spinning_box_gyroscopic_moment():
    """Constant body rate w: alpha = 0, the contacts must supply w x I w (Euler's equations)."""
    w = np.array([3.0, -2.0, 5.0])
    rots = R0 * Rotation.from_rotvec(np.outer(T, w))
    out = loads(2.0, BOX, T, np.zeros((101, 3)), rots, gravity=(0, 0, -9.81))
    expected = -np.cross(w, BOX @ w)
    assert np.abs(out[:, 3:] - expected).max() <= 1e-9 * np.abs(expected).max()
    # gravity turns in the body frame: m R^T g
    assert np.allclose(out[:, :3], 2.0 * rots.inv().apply([0, 0, -9.81]), atol=1e-12)


def test_accelerating_spin():
    """theta = a t^2 / 2 about a fixed body axis u: moment -(I a u + w x I w), w = a t u.
    RotationSpline's end conditions perturb the first and last samples; interior ones match."""
    a, u = 4.0, np.array([1.0, 2.0, -1.0]) / np.sqrt(6)
    rots = R0 * Rotation.from_rotvec(np.outer(0.5 * a * T**2, u))
    out = loads(1.0, BOX, T, np.zeros((101, 3)), rots, gravity=(0, 0, 0))
    w = np.outer(a * T, u)
    expected = -(BOX @ (a * u) + np.cross(w, w @ BOX.T))
    inner = slice(20, 81)  # the end error decays by ~3.7x per sample
    assert np.abs(out[inner, 3:] - expected[inner]).max() <= 1e-9
    assert np.abs(out[:, :3]).max() == 0.0


def test_translating_box():
    """Cubic motion (exact for the not-a-knot spline), tilted fixed orientation: m R^T (g - a)."""
    p0, v, acc, jerk = np.array([0.1, 0.0, 0.2]), np.array([0.5, -0.2, 0.1]), [1, 2, -3], [4, 0, 6]
    p = p0 + np.outer(T, v) + 0.5 * np.outer(T**2, acc) + np.outer(T**3, jerk) / 6
    a_true = np.asarray(acc) + np.outer(T, jerk)
    rots = Rotation.from_quat(np.tile(R0.as_quat(), (101, 1)))
    g = np.array([0.0, 0.0, -9.81])
    out = loads(3.0, BOX, T, p, rots, gravity=g)
    assert np.allclose(out[:, :3], 3.0 * R0.inv().apply(g - a_true), atol=1e-9)
    assert np.abs(out[:, 3:]).max() <= 1e-12
    world = loads(3.0, BOX, T, p, rots, gravity=g, frame="world")
    assert np.allclose(world[:, :3], 3.0 * (g - a_true), atol=1e-9)


def test_inertia_of_shapes():
    from graspforce.objects import Box

    box = Box([0.1, 0.2, 0.3], 2.0)
    assert np.allclose(np.diag(inertia(box)), 2.0 / 12 * np.array([0.13, 0.1, 0.05]))
    cyl = gf.scenarios.paper_grasp("cylinder").object  # axis along palm y
    Ic = inertia(cyl)
    assert np.isclose(Ic[1, 1], 10 * 0.036**2 / 2) and np.isclose(Ic[0, 0], Ic[2, 2])


@pytest.mark.parametrize(
    "bad",
    [
        {"mass": -1},
        {"inertia": np.eye(2)},
        {"inertia": -np.eye(3)},
        {"times": T[::-1]},
        {"positions": np.zeros((5, 3))},
        {"rotations": Rotation.identity()},
        {"frame": "palm"},
    ],
)
def test_loads_bad_input(bad):
    args = {
        "mass": 1.0,
        "inertia": BOX,
        "times": T,
        "positions": np.zeros((101, 3)),
        "rotations": Rotation.from_quat(np.tile([0, 0, 0, 1.0], (101, 1))),
    }
    args.update(bad)
    with pytest.raises((InputError, DimensionError)):
        loads(**args)


def _shake(amplitude: np.ndarray, freq: float = 4.0) -> Trajectory:
    """Palm down (gravity +z in the palm frame), shaken along world x."""
    t = np.linspace(0.0, 1.0, len(amplitude))
    pos = np.zeros((t.size, 3))
    pos[:, 0] = amplitude * np.sin(2 * np.pi * freq * t)
    down = Rotation.from_euler("x", 180, degrees=True).as_quat()
    rots = Rotation.from_quat(np.tile(down, (t.size, 1)))
    return Trajectory(t, pos, rots)


def test_plan_finds_the_infeasible_samples():
    """A shake whose amplitude grows past what the tripod's torque limits allow."""
    sc = gf.scenarios.paper_grasp("tripod", model="hard")
    traj = _shake(np.linspace(0.0, 0.4, 201))  # up to 0.4 m at 4 Hz: ~250 m/s^2
    result = plan(sc, traj)
    exact = np.array([gf.solve(sc.problem, w).found for w in result.loads])
    assert exact[:20].all() and not exact.all()  # built to exceed capacity late
    assert np.array_equal(result.held, exact)
    assert all(lim for lim in result.limit[~result.held])
    assert not any(result.limit[result.held])
    assert set(result.limit[~result.held]) <= {"torque limits", "friction"}
    assert result.speedup < 1.0
    # static loads hold, and nothing fails at the reported speed-up
    held = [gf.solve(sc.problem, w).found for w in plan(sc, traj.scaled(result.speedup)).loads]
    assert all(held)
    faster = plan(sc, traj.scaled(result.speedup * 1.01)).loads  # just past the boundary
    assert not all(gf.solve(sc.problem, w).found for w in faster)
    assert np.all(result.torque_use[result.held] <= 1 + 1e-6)


def test_plan_gentle_motion_has_headroom():
    sc = gf.scenarios.paper_grasp("tripod", model="hard")
    result = plan(sc, _shake(np.full(101, 0.005)))
    assert result.held.all() and result.speedup > 1.0

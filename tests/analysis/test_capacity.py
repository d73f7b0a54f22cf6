"""Capacity: against bisection on feasibility (independent socp solves) and closed forms."""

from __future__ import annotations

import numpy as np
import pytest

import graspforce as gf
from graspforce.analysis import CapacitySolver, capacity, capacity_map, plot_capacity_map, sphere
from graspforce.errors import InputError


def _pinch(mu=0.5, f_max=None, model="hard"):
    """Two antipodal contacts at y = -/+1 cm, normals along +/-y; a normal-force limit f_max
    [N] posed as a 'joint' per contact (J column = the contact's l_n)."""
    tors = 0.004 if model == "soft" else None
    cs = [
        gf.Contact([0, -0.01, 0], [0, 1, 0], mu, model=model, torsion=tors),
        gf.Contact([0, 0.01, 0], [0, -1, 0], mu, model=model, torsion=tors),
    ]
    grasp = gf.Grasp(cs)
    if f_max is None:
        return gf.ForceProblem(grasp)
    size = cs[0].size
    J = np.zeros((2 * size, 2))
    J[0, 0] = J[size, 1] = 1.0
    return gf.ForceProblem(grasp, jacobian=J, torque_upper=[f_max, f_max])


def _bisect(problem, base, d, hi=1e4, iters=60):
    """Largest t with base + t d feasible, by bisection on gf.solve (independent check)."""
    ok = lambda t: gf.solve(problem, base + t * d).found  # noqa: E731
    if not ok(0.0):
        return float("nan")
    if ok(hi):
        return float("inf")
    lo = 0.0
    for _ in range(iters):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if ok(mid) else (lo, mid)
    return 0.5 * (lo + hi)


@pytest.mark.parametrize("model", ["hard", "soft"])
def test_antipodal_pinch_closed_form(model):
    """Load along the face (z): each contact gives at most mu f_max tangentially, so
    t* = 2 mu f_max; both contacts slide and both normal limits bind."""
    mu, f_max = 0.5, 3.0
    r = capacity(_pinch(mu, f_max, model), [0, 0, 1])
    assert r.status == "optimal"
    assert r.scale == pytest.approx(2 * mu * f_max, rel=1e-6)
    assert r.sliding == (0, 1)
    assert r.binding_torques == ((0, "upper"), (1, "upper"))
    assert r.solution.check()
    # in units of the direction: a direction twice as long has half the scale
    assert capacity(_pinch(mu, f_max, model), [0, 0, 2]).scale == pytest.approx(
        mu * f_max, rel=1e-6
    )


@pytest.mark.parametrize("model", ["hard", "soft"])
def test_pinch_with_max_normal(model):
    """The same closed form with ForceProblem(max_normal=f_max): t* = 2 mu f_max, both
    contacts sliding and saturated; and it scales with f_max from 1e-6 to 1e6 N."""
    mu = 0.5
    for f_max in (1e-6, 3.0, 1e6):
        p = gf.ForceProblem(_pinch(mu, None, model).grasp, max_normal=f_max)
        r = capacity(p, [0, 0, 1])
        assert r.scale == pytest.approx(2 * mu * f_max, rel=1e-6)
        assert r.sliding == (0, 1) and r.saturated == (0, 1)
        assert gf.solve(p, r.load * (1 - 1e-6)).found
        assert not gf.solve(p, r.load * (1 + 1e-5)).found


def test_pinch_squeeze_direction_and_unbounded():
    """Pushing along +y (toward contact 2) is held until contact 2 reaches f_max while
    contact 1 releases: t* = f_max; without a limit the pinch holds any face load."""
    r = capacity(_pinch(0.5, 3.0), [0, 1, 0])
    assert r.scale == pytest.approx(3.0, rel=1e-6)
    assert r.released == (1,) or r.released == (0,)
    assert capacity(_pinch(0.5), [0, 0, 1]).status == "unbounded"
    assert capacity(_pinch(0.5), [0, 0, 1]).scale == np.inf


def test_outside_range_and_infeasible_base():
    p = _pinch(0.5, 3.0)
    # moment about the line through two hard contacts: no force applies it
    r = capacity(p, [0, 0, 0, 0, 1, 0])
    assert r.status == "optimal" and r.scale == 0.0
    bad = capacity(p, [0, 0, 1], base=[0, 0, 0, 0, 1, 0])
    assert bad.status == "infeasible" and np.isnan(bad.scale)
    too_heavy = capacity(p, [1, 0, 0], base=[0, 0, 10.0, 0, 0, 0])  # needs 10 > 2 mu f_max
    assert too_heavy.status == "infeasible"


@pytest.mark.parametrize("name,model", [("tip", "hard"), ("tripod", "soft"), ("cylinder", "hard")])
def test_paper_grasps_against_bisection(name, model):
    sc = gf.scenarios.paper_grasp(name, model=model)
    solver = CapacitySolver(sc)
    rng = np.random.default_rng(7)
    dirs = gf.scenarios.directions()[rng.choice(18, 3, replace=False)]
    for u in dirs:
        r = solver.solve(u)
        ref = _bisect(sc.problem, sc.weight, np.concatenate([u, np.zeros(3)]))
        assert r.status == "optimal"
        assert r.scale == pytest.approx(ref, rel=1e-5, abs=1e-6)
        # just inside is held, just outside is not (independent solves)
        d = np.concatenate([u, np.zeros(3)])
        assert gf.solve(sc.problem, sc.weight + r.scale * (1 - 1e-6) * d).found
        assert not gf.solve(sc.problem, sc.weight + (r.scale * (1 + 1e-4) + 1e-9) * d).found
        assert r.binding_torques or r.sliding or r.released  # something limits it


def test_random_wrench_directions_with_torque_limits():
    """Seeded random grasps with two-sided torque limits, 6-D directions, HF and SF."""
    for seed, model in ((1, "hard"), (2, "soft")):
        rng = np.random.default_rng(seed)
        cs = []
        for _ in range(4):
            u = rng.normal(size=3)
            u /= np.linalg.norm(u)
            cs.append(
                gf.Contact(
                    0.03 * u,
                    -u,
                    rng.uniform(0.5, 1.2),
                    model=model,
                    torsion=0.005 if model == "soft" else None,
                )
            )
        grasp = gf.Grasp(cs)
        m = grasp.grasp_matrix().shape[1]
        J = rng.normal(scale=0.03, size=(m, 5))
        p = gf.ForceProblem(
            grasp, jacobian=J, torque_lower=-0.2 * np.ones(5), torque_upper=0.2 * np.ones(5)
        )
        solver = CapacitySolver(p)
        for _ in range(3):
            d = rng.normal(size=6) * np.array([1, 1, 1, 0.03, 0.03, 0.03])
            r = solver.solve(d)
            ref = _bisect(p, np.zeros(6), d)
            assert r.status == "optimal"
            assert r.scale == pytest.approx(ref, rel=1e-5)
            assert r.binding_torques  # the joints are what limits an unbounded-cone grasp


def _drawn_figures(monkeypatch) -> list:
    """What plot_capacity_map draws, read from each figure as it is saved: per figure a list
    of panels, ("bars", heights, colours, y label) or ("map", (az, el) offsets of the capacity
    scatter, its colour values, title)."""
    import graspforce.io.atomic as atomic

    drawn, seen, save = [], [], atomic.save_figure

    def recording_save(fig, path, **kwargs):
        if fig in seen:  # save_figure(close=True) calls itself once more
            return save(fig, path, **kwargs)
        seen.append(fig)
        panels = []
        for ax in fig.axes:
            if ax.patches:  # a bar panel
                heights = [b.get_height() for b in ax.patches]
                colours = [b.get_facecolor() for b in ax.patches]
                panels.append(("bars", np.array(heights), colours, ax.get_ylabel()))
            elif ax.get_title():  # a map panel (its colour bar has no title)
                pts = ax.collections[0]  # the capacities; then the unbounded, the zero ones
                panels.append(("map", pts.get_offsets().data, pts.get_array().data, ax.get_title()))
        drawn.append(panels)
        return save(fig, path, **kwargs)

    monkeypatch.setattr(atomic, "save_figure", recording_save)
    return drawn


def test_capacity_map_and_picture(tmp_path, monkeypatch):
    import dataclasses

    from matplotlib.colors import to_rgba
    from matplotlib.image import imread

    sc = gf.scenarios.paper_grasp("tripod")
    m = capacity_map(sc, gf.scenarios.directions())
    assert m.force.shape == (18,) and m.moment.shape == (18,)
    one = capacity(sc, gf.scenarios.directions()[4])
    assert m.force[4] == pytest.approx(one.scale, rel=1e-7)
    assert np.all(m.force > 0) and np.all(np.isfinite(m.force))
    drawn = _drawn_figures(monkeypatch)
    out = plot_capacity_map(m, tmp_path / "cap.png")
    force, moment = drawn[0]
    # one bar per direction, its height the capacity; the units in the labels
    np.testing.assert_array_equal(force[1], m.force)
    np.testing.assert_array_equal(moment[1], m.moment)
    assert "[N]" in force[3] and "[N m]" in moment[3]
    assert imread(out).shape[:2] == (660, 990)  # the 9 x 6 in figure at 110 dpi, as saved
    # an unbounded direction: a grey bar 10 % above the largest finite one
    unbounded = dataclasses.replace(m, force=np.where(np.arange(18) == 2, np.inf, m.force))
    plot_capacity_map(unbounded, tmp_path / "inf.png")
    heights, colours = drawn[-1][0][1], drawn[-1][0][2]
    assert heights[2] == pytest.approx(1.1 * np.delete(m.force, 2).max())
    assert colours[2] == to_rgba("tab:gray") and colours[0] == to_rgba("tab:blue")
    # many directions: a map over azimuth and elevation, coloured by the capacity
    u = sphere(60)
    dense = capacity_map(sc, u)
    assert np.all(np.isfinite(dense.force) & (dense.force > 0))  # every point coloured
    plot_capacity_map(dense, tmp_path / "dense.png")
    f_map, m_map = drawn[-1]
    az = np.degrees(np.arctan2(u[:, 1], u[:, 0]))
    el = np.degrees(np.arcsin(u[:, 2]))
    np.testing.assert_allclose(f_map[1], np.column_stack([az, el]), atol=1e-12)
    np.testing.assert_array_equal(f_map[2], dense.force)
    np.testing.assert_array_equal(m_map[2], dense.moment)
    assert f_map[3] == "force capacity over 60 directions"


def test_bad_input():
    p = _pinch()
    for bad in ([0, 0, 0], [1, 2], "x", [np.nan, 0, 1], None):
        with pytest.raises(InputError):
            capacity(p, bad)
    with pytest.raises(InputError):
        capacity("tip", [0, 0, 1])
    with pytest.raises(InputError):
        capacity_map(p, np.ones((3, 4)))
    with pytest.raises(InputError):
        sphere(0)


def test_capacity_sensitivity_against_central_differences():
    from scipy.spatial.transform import Rotation

    from graspforce.analysis.capacity import capacity_sensitivity
    from graspforce.analysis.gradients import _frame_rotation_axes

    rng = np.random.default_rng(1)
    cs = []
    for a in (0.0, 2.1, 4.2):
        u = np.array([np.cos(a), np.sin(a), 0.3 * rng.normal()])
        u /= np.linalg.norm(u)
        cs.append(gf.Contact(0.03 * u, -u, 0.7, tangent=np.cross(u, [0, 0, 1.0])))

    def scale(contacts):
        return capacity(gf.ForceProblem(gf.Grasp(contacts), max_normal=5.0), d).scale

    def moved(i, pos, R):
        out = list(cs)
        out[i] = gf.Contact(pos, R[:, 0], 0.7, tangent=R[:, 1])
        return out

    d = np.array([0.3, 0.2, -1, 0, 0, 0])
    S = capacity_sensitivity(capacity(gf.ForceProblem(gf.Grasp(cs), max_normal=5.0), d))
    h = 1e-6
    for i, c in enumerate(cs):
        for k in range(3):
            e = h * np.eye(3)[k]
            fd = (
                scale(moved(i, c.position + e, c.frame)) - scale(moved(i, c.position - e, c.frame))
            ) / (2 * h)
            assert S["positions"][i, k] == pytest.approx(fd, rel=1e-4, abs=1e-3)
        for k in range(2):
            rot = [
                Rotation.from_rotvec(sg * h * _frame_rotation_axes(c.frame)[k]).as_matrix()
                for sg in (1, -1)
            ]
            fd = (
                scale(moved(i, c.position, rot[0] @ c.frame))
                - scale(moved(i, c.position, rot[1] @ c.frame))
            ) / (2 * h)
            assert S["normals"][i, k] == pytest.approx(fd, rel=1e-4, abs=1e-4)


@pytest.mark.parametrize("model", ["hard", "soft"])
def test_capacity_mu_sensitivity(model):
    from graspforce.analysis.capacity import capacity_sensitivity

    def problem(mus):
        cs = []
        for a, mu in zip((0.0, 2.1, 4.2), mus):
            u = np.array([np.cos(a), np.sin(a), 0.3 * np.sin(3 * a + 1)])
            u /= np.linalg.norm(u)
            tors = 0.004 if model == "soft" else None
            cs.append(gf.Contact(0.03 * u, -u, mu, model=model, torsion=tors))
        return gf.ForceProblem(gf.Grasp(cs), max_normal=5.0, friction_safety=1.3)

    mus, d, h = np.array([0.7, 0.8, 0.9]), np.array([0.3, 0.2, -1, 0, 0, 0]), 1e-6
    S = capacity_sensitivity(capacity(problem(mus), d))
    for i, e in enumerate(np.eye(3)):
        fd = (capacity(problem(mus + h * e), d).scale - capacity(problem(mus - h * e), d).scale) / (
            2 * h
        )
        assert S["mu"][i] == pytest.approx(fd, rel=1e-4, abs=1e-4)


def test_capacity_map_wrench_directions_and_infeasible_base():
    p = _pinch(0.5, 3.0)
    W = np.array([[0, 0, 1, 0, 0, 0], [1, 0, 0, 0, 0, 0], [0, 0, 0, 0, 1, 0.0]])
    m = capacity_map(p, W)
    assert m.moment is None
    assert m.force[0] == pytest.approx(3.0, rel=1e-6) and m.force[2] == 0.0
    with pytest.raises(InputError):
        plot_capacity_map(m, "never-written.png")
    bad = capacity_map(p, W, base=[0, 0, 10.0, 0, 0, 0])
    assert all(r.status == "infeasible" for r in bad.force_results)
    assert np.all(np.isnan(bad.force))


@pytest.mark.parametrize("name", ["tip", "tripod"])
def test_capacity_predicts_the_study_sweep(name):
    """The sweep's load k along direction j (magnitude f_max k/(n-1)) is infeasible exactly
    when its magnitude exceeds that direction's capacity: capacity decides the whole sweep
    from 18 solves (independent check: 18 x 20 socp solves)."""
    n = 20
    cap = capacity_map(gf.scenarios.paper_grasp(name), gf.scenarios.directions()).force
    mags = gf.scenarios.magnitudes(name, n)
    predicted = np.concatenate([mags > c for c in cap])
    observed = gf.scenarios.infeasible_loads(name, "hard", n)
    near = np.concatenate([np.abs(mags - c) < 1e-6 * c for c in cap])
    assert np.array_equal(predicted[~near], observed[~near])
    assert observed.any() and not observed.all()

"""Epsilon (certified interval), its polyhedral versions, G indices and the task margin."""

from __future__ import annotations

import numpy as np
import pytest

import graspforce as gf
from _extras import optional
from graspforce.analysis import (
    WrenchSpace,
    box_vertices,
    capacity,
    epsilon,
    grasp_indices,
    task_margin,
)
from graspforce.errors import InputError

cp = optional("cvxpy")  # or a stand-in that fails on use (tests/_extras.py)


@pytest.fixture(scope="module")
def tripod():
    return gf.scenarios.paper_grasp("tripod")


def _cvxpy_support(grasp, u, norm, s):
    """h_W(u) by a generic cvxpy model (independent of the closed forms)."""
    lam = [cp.Variable(c.size) for c in grasp.contacts]
    G = grasp.grasp_matrix() * np.r_[1, 1, 1, 1 / s, 1 / s, 1 / s][:, None]
    off = np.r_[0, np.cumsum(grasp.sizes)]
    w = sum(G[:, off[i] : off[i + 1]] @ lam[i] for i in range(len(lam)))
    cons = []
    for c, x in zip(grasp.contacts, lam):
        if c.model == "hard":
            cons.append(cp.norm(x[1:]) <= c.mu * x[0])
        else:
            cons.append(cp.norm(cp.hstack([x[1] / c.mu, x[2] / c.mu, x[3] / c.torsion])) <= x[0])
    if norm == "L1":
        cons.append(sum(x[0] for x in lam) <= 1)
    else:
        cons += [x[0] <= 1 for x in lam]
    return cp.Problem(cp.Maximize(u @ w), cons).solve(solver=cp.CLARABEL)


@pytest.mark.cvxpy
@pytest.mark.parametrize("model", ["hard", "soft"])
@pytest.mark.parametrize("norm", ["L1", "Linf"])
def test_support_function_against_cvxpy(model, norm):
    sc = gf.scenarios.paper_grasp("tripod", model=model)
    ws = WrenchSpace(sc.grasp, norm)
    rng = np.random.default_rng(3)
    U = rng.normal(size=(4, 6))
    U /= np.linalg.norm(U, axis=1, keepdims=True)
    h, pts = ws.support(U)
    for k in range(4):
        ref = _cvxpy_support(sc.grasp, U[k], norm, ws.torque_scale)
        assert h[k] == pytest.approx(ref, rel=1e-6, abs=1e-9)
        assert U[k] @ pts[k] == pytest.approx(h[k], rel=1e-12, abs=1e-12)  # a maximiser


@pytest.mark.parametrize("norm", ["L1", "Linf"])
def test_epsilon_interval_is_certified(tripod, norm):
    e = epsilon(tripod, norm, rtol=2e-2)
    assert e.force_closure and 0 < e.lower <= e.upper <= e.lower * 1.02 + 1e-12
    assert e.value == pytest.approx(0.5 * (e.lower + e.upper))
    ws = WrenchSpace(tripod.grasp, norm)
    # upper is attained: h at the reported direction
    assert ws.support(e.direction)[0][0] == pytest.approx(e.upper, rel=1e-9)
    # lower is below h everywhere we look (dense random directions)
    U = np.random.default_rng(0).normal(size=(20000, 6))
    h = ws.support(U / np.linalg.norm(U, axis=1, keepdims=True))[0]
    assert e.lower <= h.min() + 1e-12
    # a ball of radius lower lies inside W: every direction's support is >= lower


def test_polyhedral_brackets_and_converges(tripod):
    """inscribed <= exact <= circumscribed, and both approach the exact value as edges grow."""
    exact = epsilon(tripod, rtol=1e-2)
    gaps = []
    for n in (4, 16):
        ins = epsilon(tripod, edges=n, rtol=1e-2)
        out = epsilon(tripod, edges=n, cone="circumscribed", rtol=1e-2)
        assert ins.lower <= exact.upper and exact.lower <= out.upper
        gaps.append((exact.value - ins.value, out.value - exact.value))
    assert gaps[1][0] < gaps[0][0] / 3 and gaps[1][1] < gaps[0][1] / 3
    assert max(gaps[1]) < 0.03 * exact.value


def test_not_force_closure_is_zero():
    tip = gf.scenarios.paper_grasp("tip")  # two hard contacts: rank 5
    e = epsilon(tip)
    assert not e.force_closure and e.value == e.lower == e.upper == 0.0
    assert epsilon(tip, edges=6).value == 0.0


def test_unit_invariance(tripod):
    """Scaling the grasp's lengths (and the torque scale with them) leaves epsilon alone."""
    k = 1000.0
    cs = [
        gf.Contact(c.position * k, c.normal, c.mu, tangent=c.frame[:, 1]) for c in tripod.contacts
    ]
    big = gf.Grasp(cs, center=tripod.grasp.center * k)
    a, b = epsilon(tripod, rtol=2e-2), epsilon(big, rtol=2e-2)
    assert b.torque_scale == pytest.approx(k * a.torque_scale)
    assert b.lower == pytest.approx(a.lower, rel=1e-6) and b.upper == pytest.approx(
        a.upper, rel=1e-6
    )


def test_grasp_indices_against_definitions(tripod):
    ind = grasp_indices(tripod, torque_scale=0.02)
    G = tripod.grasp.grasp_matrix() * np.r_[1, 1, 1, 50, 50, 50][:, None]
    sv = np.linalg.svd(G, compute_uv=False)
    assert ind["min_singular_value"] == pytest.approx(sv[-1])
    assert ind["isotropy"] == pytest.approx(sv[-1] / sv[0])
    assert ind["ellipsoid_volume"] == pytest.approx(np.sqrt(np.linalg.det(G @ G.T)), rel=1e-9)
    tip = grasp_indices(gf.scenarios.paper_grasp("tip"))
    assert tip["min_singular_value"] == 0.0 and tip["ellipsoid_volume"] == 0.0


def test_task_margin_box(tripod):
    half = np.array([1.0, 1.0, 1.0, 0.01, 0.01, 0.01])
    tm = task_margin(tripod, half)
    assert tm.vertices.shape == (64, 6)
    v = tm.vertices[tm.weakest]
    assert tm.scale == pytest.approx(capacity(tripod, v).scale, rel=1e-9)
    # every scaled corner is held, and a slightly larger box is not (independent solves)
    for corner in box_vertices(half):
        assert gf.solve(tripod.problem, tripod.weight + 0.999 * tm.scale * corner).found
    assert not gf.solve(tripod.problem, tripod.weight + 1.001 * tm.scale * v).found


def test_bad_input(tripod):
    with pytest.raises(InputError):
        epsilon(tripod, norm="L2")
    with pytest.raises(InputError):
        epsilon(tripod, torque_scale=-1)
    with pytest.raises(InputError):
        epsilon(tripod, edges=2)
    with pytest.raises(InputError):
        epsilon("tripod")
    with pytest.raises(InputError):
        box_vertices([0, 0, 0, 0, 0, 0])
    with pytest.raises(InputError):
        task_margin(tripod, np.ones((3, 5)))


@pytest.mark.parametrize("norm", ["L1", "Linf"])
def test_polyhedral_interval_contains_the_exact_polytope_value(tripod, norm):
    """GraspIt!'s computation on a small case: the convex hull (Qhull) of the edge wrenches
    (L1) or of all sums of one edge-or-zero per contact (Linf, the Minkowski sum) has an
    exact smallest facet distance; the certified interval must contain it."""
    import itertools

    from scipy.spatial import ConvexHull

    ws = WrenchSpace(tripod.grasp, norm, edges=4)
    if norm == "L1":
        pts = ws.all_vertices()
    else:
        sets = [np.vstack([np.zeros(6), v.T]) for v in ws.vertices]
        pts = np.array([sum(c) for c in itertools.product(*sets)])
    exact = float((-ConvexHull(pts).equations[:, -1]).min())
    e = epsilon(tripod, norm, edges=4, rtol=5e-3)
    assert e.lower - 1e-12 <= exact <= e.upper + 1e-12
    assert e.gap <= 5e-3 * e.upper


def test_work_bound_keeps_the_interval_honest(tripod):
    """Stopping early (max_cones) widens the interval but never breaks it."""
    full = epsilon(tripod, rtol=2e-2)
    short = epsilon(tripod, rtol=1e-6, max_cones=200)
    assert short.cones <= 200 + 2
    assert short.lower <= full.upper and full.lower <= short.upper
    assert short.gap > full.gap
    with pytest.raises(InputError):
        epsilon(tripod, max_cones=10)

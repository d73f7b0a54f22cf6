"""gf.solve_many: per-grasp answers equal to socp's (statuses, objectives, forces)."""

from __future__ import annotations

import numpy as np
import pytest

import graspforce as gf
from _rt_grasps import rt_problem
from graspforce.core.contact import fibonacci_sphere
from graspforce.errors import DimensionError, InputError

# the real-time kernels compile once per session, before these tests (tests/conftest.py)
pytestmark = pytest.mark.usefixtures("compiled_realtime")


def _grasps(n, models, seed):
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        nc = int(rng.integers(2, 7))
        d = fibonacci_sphere(nc) + 0.4 * rng.normal(size=(nc, 3))
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        cs = []
        for x in d:
            model = str(rng.choice(models))
            tors = float(rng.uniform(0.002, 0.01)) if model == "soft" else None
            cs.append(gf.Contact(0.03 * x, -x, mu=float(rng.uniform(0.2, 1.0)), model=model,
                                 torsion=tors))  # fmt: skip
        out.append(gf.Grasp(cs, center=0.002 * rng.normal(size=3)))
    return out


def _agree(items, res, gs):
    for i, it in enumerate(items):
        p = it if isinstance(it, gf.ForceProblem) else gf.ForceProblem(it)
        b = gf.solve(p, gs[i])
        assert res.status[i] == b.status, (i, res.status[i], b.status)
        if b.found:
            assert abs(res.objective[i] - b.objective) <= 1e-6 * b.objective
            np.testing.assert_allclose(res.forces[i], b.lam, atol=1e-4 * np.abs(b.lam).max())
        else:
            assert np.all(np.isnan(res.forces[i]))


@pytest.mark.parametrize("models", [("hard",), ("soft",), ("hard", "soft")])
def test_batch_equals_socp_per_grasp(models):
    grasps = _grasps(60, models, seed=len(models) + 3 * ("soft" in models))
    gs = np.random.default_rng(1).normal(size=(60, 6)) * [5, 5, 5, 0.1, 0.1, 0.1]
    res = gf.solve_many(grasps, gs)
    assert set(res.status) >= {"optimal", "infeasible"}  # infeasible members included
    _agree(grasps, res, gs)
    sols = res.solutions()
    assert [s.status for s in sols] == list(res.status)
    assert all(s.check() for s in sols if s.found)
    optimal = [s for s in sols if s.found][:8]
    assert optimal and all(s.certificate is not None and s.certificate.holds for s in optimal)
    infeasible = [s for s in sols if s.status == "infeasible"][:8]
    assert infeasible  # each carries a Farkas ray that holds, built on access
    for s in infeasible:
        cert = s.certificate
        assert cert is not None and cert.holds and cert.infeasibility_ray.shape == (6,)
        assert cert.infeasibility_ray @ s.wrench > 0  # y^T g > 0 (no limits here)
    assert all(s.certificate is None for s in sols if s.status not in ("optimal", "infeasible"))


def test_one_wrench_for_all_and_problems_with_torque_limits():
    items = [rt_problem(3, "soft", seed=5), *_grasps(5, ("hard",), 9), rt_problem(15, "hard", 6)]
    w = [0.0, 0.0, -3.0, 0.0, 0.01, 0.0]
    res = gf.solve_many(items, w)
    _agree(items, res, np.tile(w, (len(items), 1)))


@pytest.mark.parametrize(
    ("items", "w", "err"),
    [
        ([], [0] * 6, InputError),
        (["grasp"], [0] * 6, InputError),
        (None, [0] * 6, InputError),
    ],
)
def test_bad_members(items, w, err):
    with pytest.raises(err):
        gf.solve_many(items, w)


@pytest.mark.parametrize("w", [[1, 2, 3], [[0] * 6] * 3, "abc", [[0] * 6, [1]]])
def test_bad_wrenches(w):
    with pytest.raises((InputError, DimensionError)):
        gf.solve_many(_grasps(2, ("hard",), 1), w)


def _problems(n, seed):
    """Seeded ForceProblems: HF/SF, torque limits (one- and two-sided), f_min, weights, eta."""
    rng = np.random.default_rng(seed)
    out = []
    for t in range(n):
        model = ("hard", "soft")[t % 2]
        w = (1.0, 0.5, 2.0)[t % 3]
        p = rt_problem(int(rng.integers(2, 7)), model, seed=seed + t, torsion_weight=w,
                       torque_limits=t % 4 != 3)  # fmt: skip
        out.append(p.with_options(friction_safety=1.3) if t % 5 == 0 else p)
    return out


def test_problems_with_torque_limits_in_the_compiled_batch():
    items = _problems(24, seed=40)
    items[3:3] = _grasps(6, ("hard", "soft"), 41)  # Grasps and ForceProblems mixed
    gs = np.random.default_rng(2).normal(size=(len(items), 6)) * [5, 5, 5, 0.1, 0.1, 0.1]
    res = gf.solve_many(items, gs)
    assert set(res.status) >= {"optimal", "infeasible"}
    _agree(items, res, gs)
    # the problems went through the compiled path, not the socp fallback one by one
    assert res.fallback.sum() <= 2, res.fallback
    sols = res.solutions()
    assert all(s.problem is it for s, it in zip(sols, items) if isinstance(it, gf.ForceProblem))
    assert [s.status for s in sols] == list(res.status)
    rays = [s.certificate for s in sols if s.status == "infeasible"]
    assert rays and all(c is not None and c.holds for c in rays)  # with binding torque rows


def test_zero_jacobian_column():
    """A joint no contact loads: tau = 0 always, infeasible for every load when 0 is outside
    its limits (as RealtimeSolver), ignored when 0 is inside."""
    base = _grasps(1, ("hard",), 3)[0]
    m = gf.ForceProblem(base).n_vars
    J = np.zeros((m, 2))
    J[:, 0] = np.random.default_rng(0).normal(size=m) * 0.05
    items = [
        gf.ForceProblem(base, jacobian=J, torque_lower=[-1, 0.1], torque_upper=[1, 1]),
        gf.ForceProblem(base, jacobian=J, torque_lower=[-1, -1], torque_upper=[1, 1]),
    ]
    w = [0.0, 0.0, -1.0, 0.0, 0.0, 0.0]
    res = gf.solve_many(items, w)
    assert list(res.status) == ["infeasible", gf.solve(items[1], w).status]
    _agree(items, res, np.tile(w, (2, 1)))


def test_rank_deficient_and_ill_conditioned_grasps():
    """Two hard contacts (rank 5: loads outside range(G) are infeasible) and nearly coincident
    contacts (cond(G) > 1e6) take the SVD; a batch of them agrees with socp."""
    rng = np.random.default_rng(7)
    items = []
    for _ in range(12):
        d = rng.normal(size=3)
        d /= np.linalg.norm(d)
        two = [gf.Contact(0.03 * d, -d, mu=0.8), gf.Contact(-0.03 * d, d, mu=0.6)]
        items.append(gf.Grasp(two))
        e = 1e-7 * rng.normal(size=(3, 3))
        near = [gf.Contact(0.03 * d + e[0], -d, mu=0.7), gf.Contact(-0.03 * d, d, mu=0.7),
                gf.Contact(-0.03 * d + e[1], d + e[2], mu=0.7)]  # fmt: skip
        items.append(gf.Grasp(near))
    gs = rng.normal(size=(len(items), 6)) * [5, 5, 5, 0.1, 0.1, 0.1]
    for i in range(0, len(items), 4):  # in range(G) for the two-contact grasps
        G = items[i].grasp_matrix()
        gs[i] = G @ (np.linalg.pinv(G) @ gs[i])
    assert min(np.linalg.cond(g.grasp_matrix()) for g in items[1::2]) > 1e6
    res = gf.solve_many(items, gs)
    assert "optimal" in set(res.status) and "infeasible" in set(res.status)
    _agree(items, res, gs)


def test_cholesky_qr_basis():
    """E orthonormal, S Gs = E (so Gs x = -g <=> E x = -S g); refused when cond(Gs) > ~1e6."""
    from graspforce.realtime.batch_setup import _cholqr2

    rng = np.random.default_rng(3)
    for cond in (1.0, 1e3, 1e5):
        u = np.linalg.qr(rng.normal(size=(6, 6)))[0]
        v = np.linalg.qr(rng.normal(size=(20, 6)))[0]
        Gs = u @ np.diag(np.geomspace(1.0, 1.0 / cond, 6)) @ v.T
        E, S, small = np.zeros((6, 20)), np.zeros((6, 6)), np.zeros(216)
        assert _cholqr2(Gs, 20, E, S, small)
        np.testing.assert_allclose(E @ E.T, np.eye(6), atol=1e-13)
        np.testing.assert_allclose(S @ Gs, E, atol=1e-12 * cond)
    Gs[5] = Gs[4] + 1e-8 * rng.normal(size=20)
    assert not _cholqr2(Gs, 20, E, S, small)


def test_every_kernel_section_is_filled():
    from graspforce.realtime import kernel as K
    from graspforce.realtime.batch_setup import FILLED

    assert set(FILLED) == {s.name for s in K.CF}


def test_batches_of_every_size_and_repeats():
    """1 member, fewer members than a chunk, several chunks: the same answers each time."""
    grasps = _grasps(150, ("hard", "soft"), 11)
    gs = np.random.default_rng(4).normal(size=(150, 6)) * [5, 5, 5, 0.1, 0.1, 0.1]
    full = gf.solve_many(grasps, gs)
    for k in (1, 7, 150):
        res = gf.solve_many(grasps[:k], gs[:k])
        assert list(res.status) == list(full.status[:k])
        np.testing.assert_array_equal(res.objective, full.objective[:k])
    _agree(grasps[:40], full, gs)


def test_refused_problems():
    g = _grasps(1, ("soft",), 5)[0]
    with pytest.raises(InputError, match="max_normal"):
        gf.solve_many([g, gf.ForceProblem(g, max_normal=5.0)], [0, 0, -1, 0, 0, 0])
    with pytest.raises(InputError, match="torsion_weight"):
        gf.solve_many([gf.ForceProblem(g, torsion_weight=0.0)], [0, 0, -1, 0, 0, 0])
    with pytest.raises(InputError):
        gf.solve_many([g], [0, 0, np.nan, 0, 0, 0])


def test_few_iterations_retry_and_fallback_keep_the_answers():
    """With max_iter = 3 many solves stop early: the second start (w = 0) or the socp
    fallback answers them, with socp's answers."""
    grasps = _grasps(40, ("hard", "soft"), 12)
    gs = np.random.default_rng(5).normal(size=(40, 6)) * [5, 5, 5, 0.1, 0.1, 0.1]
    res = gf.solve_many(grasps, gs, max_iter=3)
    assert 0 < res.fallback.sum() < 40
    _agree(grasps, res, gs)


def _statuses_in_child(n):
    grasps = _grasps(n, ("hard",), 13)
    return list(gf.solve_many(grasps, [0, 0, -2.0, 0, 0, 0.01]).status)


def test_a_forked_child_gets_its_own_thread_pool():
    """A child forked after a batch (study workers) inherits the pool object without its
    threads: its batches must still run (not hang)."""
    import multiprocessing as mp

    expected = _statuses_in_child(200)  # the parent's pool now exists
    with mp.get_context("fork").Pool(1) as pool:
        assert pool.apply_async(_statuses_in_child, (200,)).get(timeout=120) == expected


def test_raw_matrix_problems_and_single_contacts():
    """ForceProblem.from_matrices members and one-contact grasps (m < 6: the SVD, rank 3-4,
    most loads outside range(G)) agree with socp."""
    rng = np.random.default_rng(21)
    items = [
        gf.Grasp([gf.Contact([0, 0, -0.03], [0, 0, 1], mu=0.5)]),
        gf.Grasp([gf.Contact([0, 0, -0.03], [0, 0, 1], mu=0.5, model="soft", torsion=0.01)]),
    ]
    for t in range(4):
        G = gf.ForceProblem(_grasps(1, ("hard", "soft"), 30 + t)[0])
        items.append(gf.ForceProblem.from_matrices(G.G, G.models, G.mu, np.where(
            np.isnan(G.torsion), 0.01, G.torsion), min_normal=0.2 * (t % 2)))  # fmt: skip
    gs = rng.normal(size=(len(items), 6)) * [5, 5, 5, 0.1, 0.1, 0.1]
    gs[0] = [0, 0, -3.0, 0, 0, 0]  # in range(G) of the single contacts
    gs[1] = [0, 0, -3.0, 0, 0, 0.01]
    res = gf.solve_many(items, gs)
    assert res.status[0] == res.status[1] == "optimal"
    _agree(items, res, gs)


def test_other_methods_member_by_member():
    grasps = _grasps(4, ("hard", "soft"), 17)
    w = [0.0, 0.0, -3.0, 0.0, 0.01, 0.0]
    res = gf.solve_many(grasps, w, method="socp")
    _agree(grasps, res, np.tile(w, (4, 1)))
    assert not res.fallback.any()
    with pytest.raises(InputError, match="unknown method"):
        gf.solve_many(grasps, w, method="nope")

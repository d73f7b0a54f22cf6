"""The real-time kernel's small compiled pieces against plain references: the division-free
warm-start table scan and the chord step that reuses the last factor of H (the factor itself,
shared with the other compiled code, is tested in tests/solvers/test_cholesky.py).

Each is a speed change that must not change a result: the scan picks the entry the rule picks,
and a stream with chord steps gives socp's answers.
"""

from __future__ import annotations

import numpy as np
import pytest

import graspforce as gf
import graspforce.scenarios as scenarios
from graspforce.realtime import RealtimeSolver
from graspforce.realtime import kernel as K

# the real-time kernels compile once per session, before these tests (tests/conftest.py)
pytestmark = pytest.mark.usefixtures("compiled_realtime")


def _scan_reference(tabb, tabn, b, r, n, bb, best):
    """kernel._scan_table's rule written plainly: an entry is picked when its
    _scaled_match distance is below half the best so far."""
    sbest, pick, near, dnear = 1.0, -1, -1, np.inf
    for e in range(n):
        bt = float(b[:r] @ tabb[e, :r])
        d, s = K._scaled_match(bb, bt, tabn[e])
        du = bb - 2.0 * bt + tabn[e]
        if du < dnear:
            dnear, near = du, e
        if d < 0.5 * best:
            best, sbest, pick = d, s, e
    return pick, sbest, near


@pytest.mark.parametrize("seed", range(4))
def test_table_scan_picks_what_the_rule_picks(seed):
    """Random tables with entries opposite to the load (b . b_e <= 0), zero entries and
    near-multiples of the load, and every starting bound from tight to loose."""
    rng = np.random.default_rng(seed)
    r, n = 6, K.N_TABLE
    tabb = rng.normal(size=(n, 6))
    tabb[::17] = 0.0
    b = rng.normal(size=6)
    tabb[5::23] = b * rng.uniform(0.2, 3.0, size=(len(tabb[5::23]), 1))
    tabb[7::29] += 1e-3 * b
    tabn = (tabb[:, :r] ** 2).sum(axis=1)
    bb = float(b @ b)
    for best in bb * np.array([1e-6, 0.01, 0.3, 1.0, 4.0, np.inf]):
        for m in (0, 1, 50, n):
            got = K._scan_table(tabb, tabn, b, r, m, bb, best)
            want = _scan_reference(tabb, tabn, b, r, m, bb, best)
            assert got[0] == want[0] and got[2] == want[2], (best, m)
            assert got[1] == pytest.approx(want[1], rel=1e-15)


def test_chord_steps_keep_socps_answers():
    """The tripod's sweep ends most loads with a chord step: every answer still equals socp's."""
    sc = scenarios.paper_grasp("tripod", "soft")
    loads = np.ascontiguousarray(scenarios.loads("tripod")[::4])
    rt = RealtimeSolver(sc.problem)
    socp = gf.get_solver(sc.problem, "socp")
    for g in loads:
        a, b = rt.solve(g), socp.solve(g)
        assert a.status == b.status, g
        if b.found:
            assert abs(a.objective - b.objective) <= 1e-6 * max(1.0, b.objective), g
            assert a.check()
    assert rt.stats["fallback"] == 0


def test_the_iterates_own_x_is_its_rays_cone_projection():
    """kernel._ray_tests takes |P_K(zeta(w))|^2 for the iterate w as |x(w)|^2 when there is no
    smoothing target and no minimum normal force: zeta(w) = -A^T w / 2 is then the iterate's
    z, and every contact's set is its pure cone K.  Checked on solved states of the cylinder's
    random order against the pure-cone projections (f = 0) of -A^T w / 2."""
    from _kernel_view import KernelView
    from graspforce.realtime.cones import project_contact

    sc = scenarios.paper_grasp("cylinder", "soft")
    assert not np.any(sc.problem.min_normal)
    loads = np.random.default_rng(2026).permutation(scenarios.loads("cylinder"))[:40]
    rt = RealtimeSolver(sc.problem)
    kv = KernelView(rt)
    checked = 0
    for g in np.ascontiguousarray(loads):
        rt.solve(g)
        if int(kv.wi(K.WI.STATE)[0]) != 1:
            continue  # x, z are not the iterate's (e.g. an infeasible load's certificate)
        w, x = kv.wf(K.WF.W), kv.wf(K.WF.X)[: kv.m]
        zeta = -0.5 * (kv.A.T @ w)
        px = np.zeros(kv.m)
        J = np.zeros((4, 4))
        th = np.zeros(kv.nc)
        for c in range(kv.nc):
            o, s = kv.offs[c], kv.size(c)
            project_contact(kv.kinds[c], zeta[o : o + s], kv.mu[c], kv.d3[c], 0.0,
                            px[o : o + s], J, False, th, c)  # fmt: skip
        np.testing.assert_allclose(px, x, rtol=1e-9, atol=1e-9 * np.abs(x).max())
        checked += 1
    assert checked > 20

"""The line search's interior-band trial (realtime/kernel._interior_band).

The band is only a trial point (the Armijo test decides), so answers are covered by the parity
tests; here: the quadratic-set arithmetic it rests on, and that the trial keeps soft grasps'
line searches short where plain halving crawled.
"""

from __future__ import annotations

import numpy as np
import pytest

import graspforce.scenarios as scenarios
from graspforce.realtime import RealtimeSolver
from graspforce.realtime.kernel import _band_root

# the real-time kernels compile once per session, before these tests (tests/conftest.py)
pytestmark = pytest.mark.usefixtures("compiled_realtime")


def _brute(c0, c1, c2, lo, hi, n=200001):
    """The first connected part of {t in [lo, hi]: c0 + c1 t + c2 t^2 >= 0} on a fine grid."""
    t = np.linspace(lo, hi, n)
    ok = c0 + c1 * t + c2 * t * t >= 0
    if not ok.any():
        return None
    i = int(np.argmax(ok))
    j = i + int(np.argmax(~ok[i:])) if (~ok[i:]).any() else n
    return t[i], t[j - 1]


@pytest.mark.parametrize("seed", range(40))
def test_band_root_matches_a_grid(seed):
    rng = np.random.default_rng(seed)
    c0, c1, c2 = rng.normal(size=3) * 10.0 ** rng.integers(-3, 3, size=3)
    if seed % 5 == 0:
        c2 = 0.0  # linear
    lo, hi = 0.0, 1.0
    got = _band_root(c0, c1, c2, lo, hi)
    want = _brute(c0, c1, c2, lo, hi)
    if want is None:
        assert got[0] >= got[1]
        return
    assert got[0] < got[1] or np.isclose(want[0], want[1], atol=1e-4)
    assert got[0] == pytest.approx(want[0], abs=2e-5)
    assert got[1] == pytest.approx(want[1], abs=2e-5)


def test_band_root_edge_cases():
    assert _band_root(1.0, 0.0, 0.0, 0.0, 1.0) == (0.0, 1.0)  # always >= 0
    lo, hi = _band_root(-1.0, 0.0, 0.0, 0.0, 1.0)  # never
    assert lo >= hi
    lo, hi = _band_root(-1.0, 0.0, -1.0, 0.0, 1.0)  # negative definite: empty
    assert lo >= hi
    assert _band_root(-0.25, 0.0, 1.0, 0.0, 1.0) == pytest.approx((0.5, 1.0))  # t >= 1/2
    # >= 0 between 0.2 and 0.6
    assert _band_root(-0.12, 0.8, -1.0, 0.0, 1.0) == pytest.approx((0.2, 0.6))


def test_soft_sweep_line_searches_stay_short():
    """The tripod SF sweep in a seeded random order: with plain halving the 99th percentile of
    line-search trials per load was 41 (worst 76); with the band trial 9 (worst 41), measured
    when it was added.  Bound loosely: a regression to crawling fails it."""
    sc = scenarios.paper_grasp("tripod", "soft")
    loads = np.random.default_rng(2026).permutation(scenarios.loads("tripod"))
    rt = RealtimeSolver(sc.problem)
    out = np.empty(sc.problem.n_vars)
    trials = []
    for g in np.ascontiguousarray(loads):
        rt.solve_into(g, out)
        trials.append(rt.last_stats.line_search_trials)
    assert np.percentile(trials, 99) <= 20

"""benchmarks/kernel_profile.py instruments a copy of the real-time kernel with cycle counters:
every anchor must still be found, the instrumented kernel must take the production kernel's
path (same codes and iteration counts), and its phases must add up to the loop they split."""

from __future__ import annotations

import sys

import numpy as np
import pytest

import graspforce.scenarios as scenarios
from _paths import BENCHMARKS
from graspforce.realtime import RealtimeSolver
from graspforce.realtime import kernel as K

sys.path.insert(0, str(BENCHMARKS))
import kernel_profile as KP

# the real-time kernels compile once per session, before these tests (tests/conftest.py)
pytestmark = pytest.mark.usefixtures("compiled_realtime")


def test_every_anchor_is_found_once():
    KP.instrumented_source(KP.KERNEL.read_text())  # raises on a moved anchor


def test_a_moved_anchor_is_a_clear_error():
    source = KP.KERNEL.read_text().replace("    if plain:\n        _pick_start(pr, wk)\n", "")
    with pytest.raises(RuntimeError, match=r"update benchmarks/kernel_profile\.py ANCHORS"):
        KP.instrumented_source(source)


@pytest.mark.slow
def test_the_profiled_kernel_takes_the_production_path():
    sc = scenarios.paper_grasp("tripod", "soft")
    loads = np.random.default_rng(2026).permutation(scenarios.loads("tripod"))[:150]
    loads = np.ascontiguousarray(loads)
    kern = KP.load_profiled_kernel()
    _, rows, codes = KP.profile(kern, sc.problem, loads, repeat=1)
    rt = RealtimeSolver(sc.problem)
    cf, ci, wf, wi = rt._kargs
    lam, info = np.empty(sc.problem.n_vars), np.zeros(4)
    want = []
    for g in loads:  # the production kernel on its own buffers, in the same order
        want.append((K.solve_one(g, cf, ci, wf, wi, lam, rt.max_iter, info), int(info[0])))
    assert [(int(c), int(i)) for c, i in zip(codes, rows[:, 0])] == want
    assert rows[:, 0].sum() > 200  # Newton steps were taken, not only reuses
    inner = rows[:, [8, 9, 11, 12, 13]].sum()
    newton = rows[:, 17].sum()
    assert 0.7 * newton <= inner <= newton  # the loop's phases are contiguous timers
    assert np.all(rows[:, list(KP.PHASES)] >= 0.0)
    assert KP.cycles_per_us(kern) > 100.0  # a GHz-class counter

"""The real-time solver's warm starts (previous load, scaled table entries) never change an
answer: warm and cold solves agree load by load on streams that exercise every start."""

from __future__ import annotations

import numpy as np
import pytest

from _kernel_view import KernelView
from _rt_grasps import rt_problem
from graspforce.realtime import RealtimeSolver
from graspforce.realtime import kernel as K

# the real-time kernels compile once per session, before these tests (tests/conftest.py)
pytestmark = pytest.mark.usefixtures("compiled_realtime")


def _jump_stream(problem, n_dirs, n_mags, seed):
    """Loads in n_dirs directions times n_mags magnitudes, in a seeded random order (each
    load a jump, many of them multiples of an earlier load: the scaled table start)."""
    rng = np.random.default_rng(seed)
    dirs = rng.normal(size=(n_dirs, 6)) * np.array([5.0, 5.0, 5.0, 0.1, 0.1, 0.1])
    mags = np.geomspace(0.2, 3.0, n_mags)
    loads = (mags[None, :, None] * dirs[:, None, :]).reshape(-1, 6)
    return loads[rng.permutation(len(loads))]


def _same(a, b):
    assert a.status == b.status
    if a.found:
        scale = max(1.0, np.abs(b.lam).max())
        assert np.abs(a.lam - b.lam).max() <= 1e-7 * scale


@pytest.mark.parametrize(
    "model, limits", [("soft", True), ("soft", False), ("hard", True), ("hard", False)]
)
def test_table_start_never_changes_the_answer(model, limits):
    problem = rt_problem(8, model, seed=21, torque_limits=limits, min_normal=limits)
    warm, cold = RealtimeSolver(problem), RealtimeSolver(problem)
    for g in _jump_stream(problem, 6, 8, seed=22):
        a = warm.solve(g)
        cold.reset()
        _same(a, cold.solve(g))
    assert warm.stats["fallback"] == cold.stats["fallback"] == 0


def test_a_multiple_of_a_solved_load_starts_at_its_answer():
    """Without f_min and torque limits the dual is homogeneous: the scaled table entry is
    the optimum of s g, so the solve needs no Newton step."""
    problem = rt_problem(8, "soft", seed=23, torque_limits=False, min_normal=False)
    rt = RealtimeSolver(problem)
    g = np.array([1.0, -2.0, -6.0, 0.02, 0.01, -0.03])
    first = rt.solve(g)
    assert first.found
    rt.solve(np.array([0.0, 4.0, -1.0, -0.05, 0.0, 0.02]))  # another direction in between
    again = rt.solve(3.7 * g)
    assert again.found and again.iterations == 0
    assert np.allclose(again.lam, 3.7 * first.lam, rtol=0, atol=1e-9 * np.abs(again.lam).max())
    cold = RealtimeSolver(problem).solve(3.7 * g)
    _same(again, cold)


def test_table_keeps_its_size_and_resets():
    """White-box (tests/_kernel_view.py): the table's counters in the kernel's int buffer."""
    problem = rt_problem(4, "hard", seed=24, torque_limits=False, min_normal=False)
    rt = RealtimeSolver(problem)
    rng = np.random.default_rng(25)
    for g in rng.normal(size=(K.N_TABLE + 40, 6)) * [5, 5, 5, 0.1, 0.1, 0.1]:
        rt.solve(g)
    tab = KernelView(rt).wi(K.WI.TAB)  # entries in use, next to overwrite (a live view)
    assert tab[0] <= K.N_TABLE and 0 <= tab[1] < K.N_TABLE
    rt.reset()
    assert tab[0] == 0 and not np.any(rt.multipliers)

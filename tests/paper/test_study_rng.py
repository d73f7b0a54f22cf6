"""The study never reseeds NumPy's global random state per solve."""

from __future__ import annotations

import numpy as np

from graspforce.study import run
from graspforce.study.grid import StudyGrid


def test_solve_chunk_leaves_the_global_random_state_alone():
    grid = StudyGrid(grasps=("tip",), methods=("socp",), n_magnitudes=3, directions=(1,))
    chunk = run.build_chunks(grid)[0]
    np.random.seed(123)  # noqa: NPY002
    before = np.random.get_state()[1].copy()  # noqa: NPY002
    cols = run.solve_chunk(chunk)
    assert len(cols["status"]) == 3
    assert np.array_equal(np.random.get_state()[1], before)  # noqa: NPY002

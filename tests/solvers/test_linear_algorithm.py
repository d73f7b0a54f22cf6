"""The linear method's HiGHS algorithm option (docs/fidelity.md, "The LP readings")."""

import numpy as np
import pytest

import graspforce as gf
from graspforce.errors import InputError


def _table():
    """A plate on four hard contacts at the corners of a square (normals up, mu = 0.5)."""
    corners = [(0.01, 0.01), (-0.01, 0.01), (-0.01, -0.01), (0.01, -0.01)]
    c = [gf.Contact([x, y, 0], [0, 0, 1], 0.5) for x, y in corners]
    return gf.ForceProblem(gf.Grasp(c, center=(0, 0, 0)))


def test_ipm_without_crossover_returns_an_interior_point_of_the_optimal_face():
    """Weight 1 N at the centre: sum l_n = 1 N and the two moment rows leave one free
    direction (l_1 + l_3 = l_2 + l_4 = 1/2), so the optimum is not unique (with
    6 edges per cone).
    The simplex ends at a vertex (two diagonal contacts carry it all), the interior point
    without crossover inside the face (all four share it)."""
    p, w = _table(), np.array([0, 0, -1.0, 0, 0, 0])
    vertex = gf.solve(p, w, method="linear", segments=6)
    inner = gf.solve(p, w, method="linear", segments=6, algorithm="ipm")
    assert vertex.status == inner.status == "optimal"
    assert inner.info["algorithm"] == "ipm"
    assert sum(vertex.normal_forces) == pytest.approx(1.0, abs=1e-7)
    assert sum(inner.normal_forces) == pytest.approx(1.0, abs=1e-6)
    assert np.sort(vertex.normal_forces)[:2] == pytest.approx([0, 0], abs=1e-7)
    assert min(inner.normal_forces) > 0.05  # inside the face: all four hold part of it


def test_ipm_agrees_where_the_optimum_is_unique_and_bad_algorithm_is_an_input_error():
    c = [
        gf.Contact([0.01 * np.cos(a), 0.01 * np.sin(a), 0], [-np.cos(a), -np.sin(a), 0], 0.5)
        for a in (0.0, 2.1, 4.2)
    ]
    p = gf.ForceProblem(gf.Grasp(c, center=(0, 0, 0)))
    w = np.array([0.3, -0.2, 1.0, 0, 0, 0])
    a = gf.solve(p, w, method="linear", segments=10)
    b = gf.solve(p, w, method="linear", segments=10, algorithm="ipm")
    assert b.found and sum(b.normal_forces) == pytest.approx(sum(a.normal_forces), rel=1e-6)
    with pytest.raises(InputError, match="algorithm"):
        gf.solve(p, w, method="linear", algorithm="dual simplex")

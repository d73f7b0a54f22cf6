"""socp_sum: the LP's objective over the exact cones, the limit of the linear method."""

import itertools
import math

import numpy as np
import pytest

import graspforce as gf
from _random_grasps import random_grasp


def test_antipodal_closed_form():
    W, mu = 0.981, 0.6
    grasp = gf.Grasp(
        [gf.Contact([0, -0.01, 0], [0, 1, 0], mu), gf.Contact([0, 0.01, 0], [0, -1, 0], mu)]
    )
    sol = gf.solve(grasp, [0, 0, -W, 0, 0, 0], method="socp_sum")
    assert sol.found and math.isclose(sol.objective, W / mu, rel_tol=1e-7)
    assert math.isclose(sol.objective, sol.normal_forces.sum())


@pytest.mark.parametrize("model", ["hard", "soft"])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_bounds_linear_from_below_and_is_approached(model, seed):
    """Every inscribed polyhedral LP needs at least the exact minimum; nested ones approach it."""
    rg = random_grasp(seed, 6, model, binding=True)
    exact = gf.solve(rg.problem, rg.wrench, method="socp_sum")
    quad = gf.solve(rg.problem, rg.wrench, method="socp")
    assert exact.found and quad.found
    assert exact.objective <= quad.total_normal_force * (1 + 1e-7)
    excess = []
    for ns in (4, 8, 16, 32, 64):
        lin = gf.solve(rg.problem, rg.wrench, method="linear", segments=ns)
        if lin.found:
            assert lin.objective >= exact.objective * (1 - 1e-7)
            excess.append(lin.objective - exact.objective)
    if model == "hard":  # nested polygons: the excess never grows and ends small
        assert all(b <= a + 1e-7 for a, b in itertools.pairwise(excess))
        assert excess[-1] <= 0.01 * exact.objective


def test_infeasible_reported():
    grasp = gf.Grasp(
        [gf.Contact([0, -0.01, 0], [0, 1, 0], 0.6), gf.Contact([0, 0.01, 0], [0, -1, 0], 0.6)]
    )
    sol = gf.solve(grasp, [0, 0, 0, 0, 0.01, 0], method="socp_sum")
    assert sol.status == "infeasible" and np.all(np.isnan(sol.lam))

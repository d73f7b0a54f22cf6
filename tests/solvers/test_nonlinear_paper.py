"""method="nonlinear" on the paper's cylinder grasp with soft contacts (torsion-scaled cones).

These loads once stopped SLSQP short (line-search failure or iteration limit, iterates
outside the cone) in lambda-orthonormal coordinates, so nonlinear said "numerical_error"
where socp finds the optimum; the cone-scaled basis and the active-set polish fix them.
"""

from __future__ import annotations

import numpy as np
import pytest

import graspforce as gf
import graspforce.scenarios as sc

# nonlinear's loop compiles once per session, before these tests (tests/conftest.py)
pytestmark = pytest.mark.usefixtures("compiled_nonlinear")

# (n of scenarios.loads, row): the n = 10 sweep's failures and benchmarks/methods.py's one
# loads that failed before the cone-scaled coordinates (rows 88 and 128 of that sweep are
# beyond the torque limits since the cylinder posture was made collision-free: their
# feasible neighbours 87 and 127 stand in for them)
FORMER_FAILURES = [(10, 13), (10, 34), (10, 87), (10, 127), (10, 139), (100, 396)]


@pytest.fixture(scope="module")
def cylinder_soft():
    s = sc.paper_grasp("cylinder", model="soft")
    return gf.get_solver(s.problem, "socp"), gf.get_solver(s.problem, "nonlinear")


@pytest.mark.parametrize(("n", "row"), FORMER_FAILURES)
def test_cylinder_soft_nonlinear_reaches_socp(cylinder_soft, n, row):
    socp, nonlinear = cylinder_soft
    g = sc.loads("cylinder", n=n)[row]
    ref = socp.solve(g)
    sol = nonlinear.solve(g)
    assert ref.found
    assert sol.status == "optimal", sol.info
    assert sol.info["polished"]
    assert abs(sol.objective - ref.objective) <= 1e-5 * ref.objective
    assert np.abs(sol.lam - ref.lam).max() <= 1e-2 * np.abs(ref.lam).max()
    assert sol.check()


def test_cylinder_soft_sweep_every_feasible_load_solved(cylinder_soft):
    """A third of the 10-magnitude sweep: nonlinear certifies the optimum wherever socp has one."""
    socp, nonlinear = cylinder_soft
    for g in sc.loads("cylinder", n=10)[::3]:
        ref = socp.solve(g)
        if ref.found:
            sol = nonlinear.solve(g)
            assert sol.status == "optimal", sol.info
            assert abs(sol.objective - ref.objective) <= 1e-5 * ref.objective

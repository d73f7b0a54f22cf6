"""socp_sum and socp with Jacobian columns 1e-4 .. 1e4 apart and binding limits.

The issue reported socp_sum "optimal" 1-2 % above the true minimum for such Jacobians (joint
torques in N m next to tendon forces in N). A 0.8 % case was fixed by scaling the torque rows
(tests/core/test_certificate.py::test_socp_sum_with_tiny_jacobian_columns). A seeded search over
1920 more problems, both objectives (``python benchmarks/ill_scaled.py``: random grasps with
columns 10^U(-4, 4) and 10^U(-6, 6), limits 30-99.9 % of the way to the unlimited optimum, 3-15
contacts, and the paper's grasps with rescaled columns, against cvxpy + Clarabel at 1e-10 on
the balanced problem) found no "optimal" answer above the minimum by more than 9.5e-10 relative
and no status disagreement (no correct answer rejected). This is a small slice of that search,
plus the certificate's side of it: an answer 1 % of the way towards an interior point must be
rejected.
"""

from __future__ import annotations

import pytest

import graspforce as gf
from _ill_scaled import ill_scaled, reference

pytestmark = pytest.mark.cvxpy  # every test here checks against cvxpy

METHOD = {"sum": "socp_sum", "quadratic": "socp"}


@pytest.mark.parametrize("objective", ["sum", "quadratic"])
def test_ill_scaled_optima_are_exact_and_certified(objective):
    worst = 0.0
    for seed in range(30):
        case = ill_scaled(seed, objective)
        assert case.column_range > 10.0  # the columns do differ by orders of magnitude
        status, ref = reference(case.balanced, case.wrench, objective)
        assert status in ("optimal", "optimal_inaccurate")
        sol = gf.solve(case.problem, case.wrench, method=METHOD[objective])
        # nothing rejected wrongly: the exact answer is found and its certificate holds
        assert sol.found, (seed, sol.info)
        assert sol.certificate.holds
        worst = max(worst, (sol.objective - ref) / ref)
    assert worst <= 1e-7


@pytest.mark.parametrize("objective", ["sum", "quadratic"])
def test_one_percent_off_is_rejected(objective):
    """(0.99 lambda* + 0.01 lambda_0) is feasible and about 1 % off the minimum: neither the
    solver's own multipliers nor any recovered from the primal certify it."""
    for seed in range(10):
        case = ill_scaled(seed, objective)
        p, g = case.problem, case.wrench
        sol = gf.solve(p, g, method=METHOD[objective])
        off = 0.99 * sol.lam + 0.01 * case.inside
        assert p.cone_margins(off).min() >= 0
        c = sol.certificate
        own = gf.Certificate.from_multipliers(
            p, g, off, c.equilibrium_multipliers, c.torque_lower_multipliers,
            c.torque_upper_multipliers, objective=objective,
        )  # fmt: skip
        assert not own.holds
        assert not gf.Certificate.from_primal(p, g, off, objective=objective).holds
        assert gf.Certificate.from_primal(p, g, sol.lam, objective=objective).holds

"""method="nonlinear" (interior-point NLP, polish, certificate) against socp on the paper's sweeps.

A fast subsample: 2 seeded magnitudes per direction (36 loads) of each paper grasp and contact
model; the full sweep is benchmarks/nonlinear_sweep.py.  nonlinear must certify the socp
optimum wherever socp has one, and must never call a load optimal that socp proves infeasible.
"""

from __future__ import annotations

import numpy as np
import pytest

import graspforce as gf
import graspforce.scenarios as sc
from graspforce.errors import InputError

# nonlinear's loop compiles once per session, before these tests (tests/conftest.py)
pytestmark = pytest.mark.usefixtures("compiled_nonlinear")


def _subsample(name: str, n: int = 100, per_direction: int = 2) -> np.ndarray:
    rng = np.random.default_rng(15)
    loads = sc.loads(name, n=n)
    rows = [d * n + k for d in range(18) for k in rng.choice(n, per_direction, replace=False)]
    return loads[rows]


@pytest.mark.parametrize("model", ["hard", "soft"])
@pytest.mark.parametrize("name", ["tip", "tripod", "cylinder"])
def test_nonlinear_reaches_socp_on_the_sweep_subsample(name, model):
    problem = sc.paper_grasp(name, model).problem
    socp, nl = gf.get_solver(problem, "socp"), gf.get_solver(problem, "nonlinear")
    feasible = 0
    for g in _subsample(name):
        ref, sol = socp.solve(g), nl.solve(g)
        if ref.status == "optimal":
            feasible += 1
            assert sol.status == "optimal", sol.info
            assert sol.certificate is not None and sol.certificate.holds
            assert abs(sol.objective - ref.objective) <= 1e-5 * ref.objective
            assert sol.check()
        else:
            # never "optimal" where socp proves the load infeasible
            assert sol.status != "optimal", (ref.status, sol.info)
    assert feasible >= 18  # the subsample is mostly feasible: the test has teeth


def test_interior_point_and_slsqp_agree():
    """Both algorithms certify the same optimum (cylinder, soft: the hard case for SLSQP)."""
    problem = sc.paper_grasp("cylinder", "soft").problem
    g = sc.loads("cylinder", n=10)[34]
    a = gf.solve(problem, g, method="nonlinear")
    b = gf.solve(problem, g, method="nonlinear", algorithm="slsqp")
    assert a.info["algorithm"] == "interior-point"
    assert "algorithm" not in b.info
    assert a.status == b.status == "optimal"
    assert abs(a.objective - b.objective) <= 1e-7 * b.objective


def test_infeasible_load_is_decided_by_the_interior_point_phase_1():
    problem = sc.paper_grasp("cylinder", "hard").problem
    socp = gf.get_solver(problem, "socp")
    loads = sc.loads("cylinder")
    g = next(g for g in loads[::37] if socp.solve(g).status == "infeasible")
    sol = gf.solve(problem, g, method="nonlinear")
    assert sol.status == "infeasible"
    assert sol.info["phase1_violation"] > 1e-7
    assert not sol.found


def test_unknown_algorithm_is_refused():
    problem = sc.paper_grasp("tip", "hard").problem
    with pytest.raises(InputError, match="algorithm must be one of"):
        gf.get_solver(problem, "nonlinear", algorithm="newton")


def test_compiled_loop_is_ready_after_set_up_and_announced_when_slow(monkeypatch):
    """A nonlinear solver's set-up loads the compiled loop (no solve pays for it); a load
    slower than NOTICE_AFTER prints one line."""
    import io

    from graspforce.solvers import _ipm_kernel as K

    gf.get_solver(sc.paper_grasp("tip", "hard").problem, "nonlinear")
    assert K._ready and K.ensure_compiled() == 0.0
    monkeypatch.setattr(K, "_ready", False)
    monkeypatch.setattr(K, "NOTICE_AFTER", 0.0)
    out = io.StringIO()
    real = K.newton_loop

    def slow(*a):  # a stand-in for a compile: the timer fires while it runs
        import time

        time.sleep(0.2)
        return real(*a)

    monkeypatch.setattr(K, "newton_loop", slow)
    K.ensure_compiled(out)
    assert out.getvalue().count("\n") == 1 and "compiling" in out.getvalue()


def test_coarse_phase_1_changes_no_answer(monkeypatch):
    """Phase 1 on the rounder cones (PHASE1_EPS) first, or at eps only: the same answers."""
    from graspforce.solvers import _ipm

    problem = sc.paper_grasp("cylinder", "soft").problem
    loads = sc.loads("cylinder", n=10)[::9]
    nl = gf.get_solver(problem, "nonlinear")
    coarse = [nl.solve(g) for g in loads]
    monkeypatch.setattr(_ipm, "PHASE1_EPS", 0.0)
    fine = [nl.solve(g) for g in loads]
    assert sum(a.status == "optimal" for a in coarse) >= 15
    for a, b in zip(coarse, fine):
        assert a.status == b.status
        if a.found:
            assert abs(a.objective - b.objective) <= 1e-9 * b.objective
    # the coarse phase 1 takes fewer interior-point iterations in all
    assert sum(a.iterations for a in coarse) < sum(b.iterations for b in fine)

"""Cost and accuracy of ``Certificate.from_primal`` (multipliers recovered from a primal answer).

Run:  OPENBLAS_NUM_THREADS=1 python benchmarks/certificate.py [--loads N] [--grasps K]
      [--source socp|nonlinear]

For each case, the primal answers of ``--source`` (default socp: Clarabel's answers, accurate to
its 1e-10 gap, i.e. ~1e-5 s along the active faces, the hardest realistic input; nonlinear's
are polished to ~1e-13) are certified by from_primal.  Per case: median / p99 wall time [ms]
and thread CPU time median [ms], the dual residual's median / p99 / max, and how many
certificates hold.  Cases: the paper's grasps (hard and soft, N loads from
``scenarios.loads``) and K random 15-contact grasps with binding torque limits
(tests/_random_grasps.py), hard and soft with mu_t = 1, 3, 10 mm, N loads each scaled from the
feasible one; and last, 1 %-off answers of those grasps (0.99 lambda* + 0.01 lambda_0,
feasible), which must be rejected ("holds" should read 0), for the cost of a rejection.
Prints the machine's load average.  A timing is a figure, not a test.

The previous recovery (least squares in z with unit weights and explicit cone columns) was
timed beside it here until the weighted one had replaced it; that copy was dropped (it read
the private active-set helper of core._kkt and had to follow its every change).  Its last
run (``--loads 20 --grasps 2``, load average 3.9): dual residual median 4e-7 .. 1e-6 and max
up to 6e-5 on every case but the tip, ``holds`` on 7/18 (tripod SF) to 28/40 (random 15 HF)
of the answers, 3-11x the wall time of the weighted recovery, which held on all of them.
The accuracy is tested against cvxpy's duals in tests/core/test_from_primal.py.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np
from _common import random_grasp

import graspforce as gf

# time the compiled kernels: wait for numba here rather than let socp answer meanwhile
# (graspforce.compiling)
os.environ.setdefault("GRASPFORCE_COMPILE", "sync")


# ------------------------------------------------------------------------------ the figures
def _measure(fn, answers):
    wall, cpu, dual, held = [], [], [], 0
    for p, g, lam in answers:
        t0, c0 = time.perf_counter(), time.thread_time_ns()
        cert = fn(p, g, lam)
        cpu.append((time.thread_time_ns() - c0) * 1e-6)
        wall.append((time.perf_counter() - t0) * 1e3)
        dual.append(cert.dual_residual)
        held += bool(cert.holds)
    return np.array(wall), np.array(cpu), np.array(dual), held


def run_case(label: str, answers: list) -> None:
    wall, cpu, dual, held = _measure(gf.Certificate.from_primal, answers)
    n = len(answers)
    print(
        f"{label:28s} n={n:4d} | {np.median(wall):.2f}/{np.percentile(wall, 99):.2f} ms "
        f"(cpu {np.median(cpu):.2f}/{np.percentile(cpu, 99):.2f}) dual {np.median(dual):.0e}/"
        f"{np.percentile(dual, 99):.0e}/{dual.max():.0e} holds {held}/{n}"
    )


def answers_of(cases, method: str) -> list:
    out = []
    for p, loads in cases:
        solver = gf.get_solver(p, method)
        for g in loads:
            sol = solver.solve(g)
            if sol.found:
                out.append((p, g, sol.lam))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--loads", type=int, default=60)
    ap.add_argument("--grasps", type=int, default=4)
    ap.add_argument("--source", default="socp", choices=("socp", "nonlinear"))
    a = ap.parse_args()
    print(f"load average {os.getloadavg()[0]:.2f}; primal answers from {a.source}")
    print("per case: median/p99 wall ms (thread cpu median/p99), dual residual median/p99/max")
    for name in ("tip", "tripod", "cylinder"):
        for model in ("hard", "soft"):
            p = gf.scenarios.paper_grasp(name, model=model).problem
            sweep = gf.scenarios.loads(name)
            loads = sweep[np.linspace(0, len(sweep) - 1, a.loads).astype(int)]
            run_case(f"{name} {model}", answers_of([(p, loads)], a.source))
    scales = np.linspace(0.5, 1.5, a.loads)
    rejected: list = []
    for model, mu_t in (("hard", None), ("soft", 0.001), ("soft", 0.003), ("soft", 0.01)):
        cases = []
        for seed in range(a.grasps):
            kw = {"torsion": mu_t} if mu_t else {}
            rg = random_grasp(seed, 15, model, binding=True, **kw)
            cases.append((rg.problem, [k * rg.wrench for k in scales]))
        label = f"random 15 {model}" + (f" mu_t {1e3 * mu_t:g} mm" if mu_t else "")
        run_case(label, answers_of(cases, a.source))
        rejected.extend(_off_optimum(model, mu_t, a.grasps))
    run_case("non-optimal (rejected)", rejected)


def _off_optimum(model: str, mu_t: float | None, grasps: int) -> list:
    """(problem, load, 0.99 lambda* + 0.01 lambda_0): feasible, 1 % off the optimum."""
    out = []
    for seed in range(grasps):
        kw = {"torsion": mu_t} if mu_t else {}
        rg = random_grasp(seed, 15, model, binding=True, **kw)
        sol = gf.solve(rg.problem, rg.wrench)
        if sol.found:
            out.append((rg.problem, rg.wrench, 0.99 * sol.lam + 0.01 * rg.inside))
    return out


if __name__ == "__main__":
    main()

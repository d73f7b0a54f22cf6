"""Solve time of every method, side by side in one process (the paper's Table 3 question).

Run:  python benchmarks/methods.py [--loads N] [--grasps K] [--no-scenarios] [--only NAME]

Methods: socp, nonlinear (its default interior-point NLP, and ``algorithm="slsqp"``, the
SLSQP path it had before, as nonlinear-slsqp), lmi, linear with n_s = 4, 10, 20.
``--only cylinder`` runs only that paper grasp (hard and soft), no random grasps;
``--grasps 0`` only the three paper grasps.
Cases: K random 15-contact grasps (tests/_random_grasps.py, binding torque limits, N loads
each scaled from the feasible load) and, when graspforce.scenarios is available, the
paper's tip / tripod / cylinder grasps with N loads evenly picked from
``scenarios.loads(name)``, hard and soft.
Per case and method (set-up excluded: solvers are built and solve one load, untimed, before
timing): median and p99 per solve [ms] (Solution.solve_time, wall), the median thread CPU
time of the whole ``solve()`` call [ms] (robust to a shared machine's descheduling; it also
counts the answer's check), both as ratios to socp, how many loads were solved ("optimal"),
and for the quadratic methods the worst relative objective gap to socp over loads both solved.
A timing is a figure, not a test: nothing here asserts.
"""

from __future__ import annotations

import argparse
import importlib
import os
import time

import numpy as np
from _common import latency_stats, random_grasp

import graspforce as gf

# time the compiled kernels: wait for numba here rather than let socp answer meanwhile
# (graspforce.compiling)
os.environ.setdefault("GRASPFORCE_COMPILE", "sync")

METHODS = [
    ("socp", "socp", {}),
    ("nonlinear", "nonlinear", {}),
    ("nonlinear-slsqp", "nonlinear", {"algorithm": "slsqp"}),
    ("lmi", "lmi", {}),
    ("linear-4", "linear", {"segments": 4}),
    ("linear-10", "linear", {"segments": 10}),
    ("linear-20", "linear", {"segments": 20}),
]


QUADRATIC = ("nonlinear", "nonlinear-slsqp", "lmi")


def run_case(name: str, cases: list[tuple[gf.ForceProblem, np.ndarray]]) -> None:
    """Time every method on (problem, loads) pairs; print one block."""
    times: dict[str, list[float]] = {lb: [] for lb, _, _ in METHODS}
    cpu: dict[str, list[float]] = {lb: [] for lb, _, _ in METHODS}
    found = dict.fromkeys(times, 0)
    gaps = dict.fromkeys(times, 0.0)
    total = 0
    for problem, loads in cases:
        solvers = {lb: gf.get_solver(problem, m, **o) for lb, m, o in METHODS}
        for s in solvers.values():  # untimed first solve: lazy imports and caches load
            s.solve(loads[0])
        for g in loads:
            total += 1
            ref = None
            for lb, _, _ in METHODS:
                c0 = time.thread_time_ns()
                sol = solvers[lb].solve(g)
                cpu[lb].append((time.thread_time_ns() - c0) * 1e-9)
                times[lb].append(sol.solve_time)
                found[lb] += sol.found
                if lb == "socp":
                    ref = sol
                elif sol.found and ref is not None and ref.found and lb in QUADRATIC:
                    gap = abs(sol.objective - ref.objective) / max(ref.objective, 1e-300)
                    gaps[lb] = max(gaps[lb], gap)
    base, base_cpu = np.median(times["socp"]), np.median(cpu["socp"])
    print(f"\n{name}: {total} loads (load average {os.getloadavg()[0]:.2f})")
    print(
        f"  {'method':<16}{'median ms':>10}{'p99 ms':>10}{'x socp':>8}{'cpu ms':>8}{'x socp':>8}"
        f"{'solved':>9}{'max gap':>10}"
    )
    for lb, _, _ in METHODS:
        st = latency_stats(np.array(times[lb]))
        gap = f"{gaps[lb]:.1e}" if lb in QUADRATIC else "—"
        c = np.median(cpu[lb])
        print(
            f"  {lb:<16}{st['median_ms']:>10.3f}{st['p99_ms']:>10.3f}"
            f"{np.median(times[lb]) / base:>8.1f}{c * 1e3:>8.3f}{c / base_cpu:>8.1f}"
            f"{found[lb]:>5}/{total:<4}{gap:>9}"
        )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--loads", type=int, default=60, help="loads per grasp")
    ap.add_argument("--grasps", type=int, default=5, help="random 15-contact grasps")
    ap.add_argument("--no-scenarios", action="store_true")
    ap.add_argument("--only", choices=("tip", "tripod", "cylinder"), help="one paper grasp")
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    for model in ("hard", "soft") if args.only is None and args.grasps > 0 else ():
        cases = []
        for seed in range(args.grasps):
            rg = random_grasp(seed, 15, model, binding=True)
            loads = [rg.wrench * rng.uniform(0.5, 1.0) for _ in range(args.loads)]
            cases.append((rg.problem, loads))
        run_case(f"random 15 contacts, {model}, binding torque limits", cases)
    if args.no_scenarios:
        return
    try:
        scenarios = importlib.import_module("graspforce.scenarios")
    except ImportError as e:
        print(f"\n(paper scenarios skipped: {e})")
        return
    for name in ("tip", "tripod", "cylinder") if args.only is None else (args.only,):
        for model in ("hard", "soft"):
            sc = scenarios.paper_grasp(name, model)
            all_loads = scenarios.loads(name)
            pick = np.linspace(0, len(all_loads) - 1, args.loads).round().astype(int)
            run_case(f"paper {name} grasp, {model}", [(sc.problem, all_loads[pick])])


if __name__ == "__main__":
    main()

"""Does ``nonlinear`` reach the socp optimum on every feasible load of the paper's sweeps?

Run:  python benchmarks/nonlinear_sweep.py [--n 100] [--grasps tip,tripod,cylinder]

For each paper grasp (tip, tripod, cylinder), hard and soft, and every load of
``scenarios.loads(name, n)`` (18 directions x n magnitudes): socp and nonlinear side by side.
Counts per case: loads socp solves ("optimal"), of those the ones nonlinear certifies
optimal with objective within 1e-5 (relative) of socp, the ones where it stops short (any
other status: reported honestly, listed), status disagreements on socp-infeasible loads, how
many solves needed the SLSQP fallback (``info["algorithm"]`` not "interior-point"), the
worst relative objective gap, and the median / p99 solve time of each [ms].
A check and a figure, not a test: nothing here asserts; the suite has a subsample
(tests/solvers/test_nonlinear_ipm.py).
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

import graspforce as gf
from graspforce import scenarios

# time the compiled kernels: wait for numba here rather than let socp answer meanwhile
# (graspforce.compiling)
os.environ.setdefault("GRASPFORCE_COMPILE", "sync")


def run_case(name: str, model: str, n: int) -> dict[str, object]:
    """One grasp and contact model over the whole sweep; returns the counts."""
    problem = scenarios.paper_grasp(name, model).problem
    socp, nl = gf.get_solver(problem, "socp"), gf.get_solver(problem, "nonlinear")
    counts = dict(loads=0, feasible=0, reached=0, short=[], wrong_infeasible=[], fallback=0)
    gap, t_socp, t_nl = 0.0, [], []
    for row, g in enumerate(scenarios.loads(name, n=n)):
        counts["loads"] += 1
        ref = socp.solve(g)
        t0 = time.perf_counter()
        sol = nl.solve(g)
        t_nl.append(time.perf_counter() - t0)
        t_socp.append(ref.solve_time)
        counts["fallback"] += sol.info.get("algorithm") != "interior-point"
        if ref.status == "optimal":
            counts["feasible"] += 1
            rel = abs(sol.objective - ref.objective) / ref.objective if sol.found else np.inf
            if sol.status == "optimal" and rel <= 1e-5:
                counts["reached"] += 1
                gap = max(gap, rel)
            else:
                counts["short"].append((row, sol.status, rel))
        elif sol.status == "optimal":
            counts["wrong_infeasible"].append((row, ref.status))
    counts["max_gap"] = gap
    counts["socp_ms"] = (np.median(t_socp) * 1e3, np.percentile(t_socp, 99) * 1e3)
    counts["nonlinear_ms"] = (np.median(t_nl) * 1e3, np.percentile(t_nl, 99) * 1e3)
    return counts


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=100, help="magnitudes per direction")
    ap.add_argument("--grasps", default="tip,tripod,cylinder")
    args = ap.parse_args()
    print(
        f"{'case':<16}{'loads':>6}{'feas':>6}{'reached':>8}{'short':>6}{'fallbk':>7}"
        f"{'max gap':>10}{'socp med/p99 ms':>17}{'nl med/p99 ms':>16}"
    )
    for name in args.grasps.split(","):
        for model in ("hard", "soft"):
            c = run_case(name, model, args.n)
            s, m = c["socp_ms"], c["nonlinear_ms"]
            print(
                f"{name + ' ' + model:<16}{c['loads']:>6}{c['feasible']:>6}{c['reached']:>8}"
                f"{len(c['short']):>6}{c['fallback']:>7}{c['max_gap']:>10.1e}"
                f"{s[0]:>9.2f}/{s[1]:<7.1f}{m[0]:>8.2f}/{m[1]:<7.1f}"
            )
            for row, status, rel in c["short"]:
                print(f"    short: row {row} status {status} gap {rel:.2e}")
            for row, status in c["wrong_infeasible"]:
                print(f"    nonlinear optimal where socp says {status}: row {row}")


if __name__ == "__main__":
    main()

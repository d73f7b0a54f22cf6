"""Every method on random actuated problems against an independent cvxpy formulation.

Run:  OPENBLAS_NUM_THREADS=1 python benchmarks/actuation_agreement.py [--seeds N]

Cases (tests/solvers/test_actuation.py's ``_synergy_case``): A = S (k, p) synergies with r rigid
couplings C and springs tau_0, built around a force inside the cones, for (k, p, r, model) =
(6, 2, 0, hard), (7, 3, 1, hard), (5, 1, 2, soft), (6, 6, 0, hard), each at its feasible load
and at 3x it (often infeasible).  cvxpy states min ||W lambda||^2 with the actuator forces u
and coupling forces eta as variables; each quadratic method must agree on the status, on the
objective to 1e-5, and certify it (optimal: certificate holds; infeasible: a ray that holds);
socp_sum must agree with socp on the status, linear be optimal only where socp is, both
certified.  Prints the disagreements and their count.  A sweep, not a test (minutes).
"""

from __future__ import annotations

import argparse
import os
import sys
import warnings
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "solvers"))

from test_actuation import _cvxpy_actuated, _synergy_case

import graspforce as gf

# time the compiled kernels: wait for numba here rather than let socp answer meanwhile
# (graspforce.compiling)
os.environ.setdefault("GRASPFORCE_COMPILE", "sync")

CASES = ((6, 2, 0, "hard"), (7, 3, 1, "hard"), (5, 1, 2, "soft"), (6, 6, 0, "hard"))


def _holds(sol) -> bool:
    return sol.certificate is not None and sol.certificate.holds


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=30)
    args = ap.parse_args(argv)
    warnings.simplefilter("ignore")
    bad = total = 0
    for seed in range(args.seeds):
        for k, p, r, model in CASES:
            prob, g0 = _synergy_case(100 + seed, k=k, p=p, couplings=r, model=model)
            for factor in (1.0, 3.0):
                g = factor * g0
                status, _, _, value = _cvxpy_actuated(prob, g)
                ref = gf.solve(prob, g)
                for method in ("socp", "realtime", "nonlinear", "lmi", "socp_sum", "linear"):
                    sol = gf.solve(prob, g, method=method)
                    total += 1
                    if method in ("socp_sum", "linear"):
                        same = sol.status == ref.status or (
                            method == "linear" and sol.status == "infeasible"
                        )
                        ok = same and _holds(sol)
                    elif (sol.status == "optimal") != (status == "optimal"):
                        ok = False
                    elif sol.found:
                        ok = abs(sol.objective - value) <= 1e-5 * value and _holds(sol)
                    else:
                        ok = sol.status == "infeasible" and _holds(sol)
                    if not ok:
                        bad += 1
                        why = sol.info.get("reason", "")
                        print(f"seed {seed} {(k, p, r, model)} x{factor} {method}: "
                              f"{sol.status} (cvxpy {status}) {why}")  # fmt: skip
    print(f"{bad} disagreements of {total} answers")
    return 1 if bad else 0


if __name__ == "__main__":
    raise SystemExit(main())

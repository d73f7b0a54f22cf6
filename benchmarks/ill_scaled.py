"""Search for wrong "optimal" answers of socp_sum and socp on ill-scaled Jacobians (issue 10).

Run:  python benchmarks/ill_scaled.py [--problems N]

Families (tests/_ill_scaled.py): (a) random grasps, 3-8 contacts, Jacobian columns scaled by
10^U(-4, 4), limits 30-95 % of the way from a strictly feasible torque to the unlimited
optimum's; (b) 3-15 contacts, columns 10^U(-6, 6), limits 90-99.9 % of the way; (c) the
paper's tip / tripod / cylinder grasps (hard and soft) with columns and limits rescaled by
10^U(-4, 4), 15 sweep loads for each of 4 rescalings.  Each problem is solved by graspforce
on the ill-scaled problem and by cvxpy + Clarabel at 1e-10 tolerances on the same problem
with balanced columns (the same feasible set).  Prints, per family and objective: problems,
both optimal, status disagreements (a correct answer rejected, or a wrong one accepted), the
relative excess (gf - ref) / ref (max and min), and how many "optimal" answers exceed the
minimum by more than 1e-6.
"""

from __future__ import annotations

import argparse
import time
import warnings

import numpy as np
from _common import random_grasp  # noqa: F401  (puts tests/ on sys.path)

import graspforce as gf
from _ill_scaled import ill_scaled, reference

METHOD = {"sum": "socp_sum", "quadratic": "socp"}


def _random_family(objective, n, seed0, **kw):
    for seed in range(seed0, seed0 + n):
        c = ill_scaled(seed, objective, **kw)
        yield c.problem, c.balanced, c.wrench


def _paper_family(objective, loads_per=15, rescalings=4):
    for name in ("tip", "tripod", "cylinder"):
        for model in ("hard", "soft"):
            p = gf.scenarios.paper_grasp(name, model=model).problem
            sweep = gf.scenarios.loads(name)
            for r in range(rescalings):
                rng = np.random.default_rng(100 * r + len(name))
                c = 10.0 ** rng.uniform(-4, 4, size=p.n_joints)
                q = p.with_options(
                    jacobian=p.jacobian * c,
                    torque_lower=p.torque_lower * c,
                    torque_upper=p.torque_upper * c,
                )
                for g in sweep[rng.choice(len(sweep), loads_per, replace=False)]:
                    yield q, p, g


def run(label, objective, family) -> None:
    t0 = time.time()
    rel, disagree, over, n = [], [], 0, 0
    for prob, balanced, g in family:
        n += 1
        status, ref = reference(balanced, g, objective)
        sol = gf.solve(prob, g, method=METHOD[objective])
        ok = status in ("optimal", "optimal_inaccurate")
        if ok != sol.found:
            disagree.append((status, sol.status, sol.info.get("reason", "")))
            continue
        if ok:
            rel.append((sol.objective - ref) / ref)
            over += rel[-1] > 1e-6
    rel = np.array(rel)
    print(
        f"{label:34s} {METHOD[objective]:8s} problems {n:4d}, both optimal {rel.size:4d}, "
        f"status disagreements {len(disagree)}, excess max {rel.max():+.1e} min {rel.min():+.1e},"
        f" above 1e-6: {over}  ({time.time() - t0:.0f} s)"
    )
    for d in disagree[:5]:
        print("   disagreement:", d)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problems", type=int, default=300, help="per random family and objective")
    a = ap.parse_args()
    warnings.simplefilter("ignore")  # cvxpy's "may be inaccurate" at 1e-10 tolerances
    for objective in ("sum", "quadratic"):
        run("(a) columns 1e-4..1e4", objective, _random_family(objective, a.problems, 0))
        fam_b = _random_family(
            objective, a.problems, 1000, decades=6.0, frac=(0.9, 0.999), contacts=(3, 16)
        )
        run("(b) columns 1e-6..1e6, tight limits", objective, fam_b)
        run("(c) paper grasps, columns 1e-4..1e4", objective, _paper_family(objective))


if __name__ == "__main__":
    main()

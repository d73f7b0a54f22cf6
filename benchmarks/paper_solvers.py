"""The paper's own formulations under general NLP solvers, timed beside graspforce's methods.

Cloutier & Yang solve eq. 12 (nonlinear friction constraints) and eq. 19 (the LMI
P(lambda) >= 0) with MATLAB's fmincon, a general NLP solver, for both.  Their Table 3 then
finds the nonlinear method faster than the LMI everywhere; ours (a conic interior point for
lmi, a custom NLP for nonlinear) finds the reverse.  This script asks whether the paper's
ordering is a property of the formulations or of the solver: both formulations are written
as the paper states them and run through scipy's SLSQP and trust-constr (general NLP
solvers, as fmincon is), in one process beside graspforce's ``nonlinear``, ``lmi`` and
``linear-20``.

Formulations (HF contacts; decision variable gamma, eq. 11, lambda = -G^+ g + N gamma with
N an orthonormal basis of null(G), start gamma = 0 as the paper's):

    eq. 12: min |N gamma|^2 s.t. mu l_n,i - sqrt(l_t,i^2 + l_o,i^2) >= 0, l_n,i >= 0,
            tau_L <= J^T lambda <= tau_U
    eq. 19: the same with the friction rows replaced by the smallest eigenvalue of
            P_i(lambda) (eq. 13) >= 0 (numpy eigvalsh; the constraint's gradient by finite
            differences, as fmincon does without a user gradient)

Cells: median and 90th percentile [ms] over the loads, the number of loads answered
(status ok and the answer within 1e-6 N of the cone and limits), the median ratio to eq. 12
under the same solver, and the median objective's relative gap to graspforce's ``socp``.

Run: PYTHONPATH=src python benchmarks/paper_solvers.py [--loads 12] [--grasps tip tripod]
(about two minutes with the defaults on this machine; the cylinder's 15 contacts make
trust-constr slow, add ``cylinder`` to --grasps for it.)
"""

from __future__ import annotations

import argparse
import os
import time
import warnings

import numpy as np
from scipy.optimize import NonlinearConstraint, minimize

import graspforce as gf
import graspforce.scenarios as S

# time the compiled kernels: wait for numba here rather than let socp answer meanwhile
# (graspforce.compiling)
os.environ.setdefault("GRASPFORCE_COMPILE", "sync")

TOL = 1e-6  # [N] admissible violation of a cone or limit row in an answer


def _pieces(problem, g):
    """(lambda_man, N, limit rows (A, lo, hi) of J^T lambda in gamma, normal index)."""
    lam_man = -problem.pinv @ g
    N = problem.null_space
    if problem.jacobian is not None:
        JT = problem.jacobian.T
        A = JT @ N
        off = JT @ lam_man
        lo, hi = problem.torque_lower - off, problem.torque_upper - off
    else:
        A = lo = hi = None
    return lam_man, N, (A, lo, hi)


def _cone_rows(lam, mu):
    """mu l_n - |(l_t, l_o)| per contact (eq. 6 as an inequality), HF."""
    f = lam.reshape(-1, 3)
    return mu * f[:, 0] - np.hypot(f[:, 1], f[:, 2])


def _lmi_rows(lam, mu):
    """Smallest eigenvalue of each P_i(lambda) (eq. 13), HF."""
    f = lam.reshape(-1, 3)
    out = np.empty(len(f))
    for i, (n, t, o) in enumerate(f):
        m = mu[i] * n
        P = np.array([[m, 0.0, t], [0.0, m, o], [t, o, m]])
        out[i] = np.linalg.eigvalsh(P)[0]
    return out


def paper_solve(problem, g, formulation, solver):
    """Eq. 12 or eq. 19 (``formulation`` "eq12" | "eq19") under ``solver`` ("SLSQP" |
    "trust-constr"); returns (lambda or None, seconds)."""
    mu = np.asarray(problem.mu)
    t0 = time.perf_counter()
    lam_man, N, (A, lo, hi) = _pieces(problem, g)
    rows = _cone_rows if formulation == "eq12" else _lmi_rows
    ni = problem.normal_index

    def lam(x):
        return lam_man + N @ x

    def f(x):
        return float(x @ x)  # |N gamma|^2 with N orthonormal

    def df(x):
        return 2.0 * x

    cons_fun = [lambda x: rows(lam(x), mu), lambda x: lam(x)[ni]]
    if A is not None:
        fin_hi, fin_lo = np.isfinite(hi), np.isfinite(lo)
        cons_fun.append(lambda x: hi[fin_hi] - A[fin_hi] @ x)
        cons_fun.append(lambda x: A[fin_lo] @ x - lo[fin_lo])
    x0 = np.zeros(N.shape[1])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        if solver == "SLSQP":
            cons = [{"type": "ineq", "fun": c} for c in cons_fun]
            r = minimize(f, x0, jac=df, constraints=cons, method="SLSQP",
                         options={"maxiter": 500, "ftol": 1e-10})  # fmt: skip
        else:
            cons = [NonlinearConstraint(c, 0.0, np.inf) for c in cons_fun]
            r = minimize(f, x0, jac=df, constraints=cons, method="trust-constr",
                         options={"maxiter": 2000, "gtol": 1e-9, "xtol": 1e-10})  # fmt: skip
    dt = time.perf_counter() - t0
    x = lam(r.x)
    ok = all(np.min(c(r.x)) >= -TOL for c in cons_fun)
    return (x if ok else None), dt


def ours(problem, g, method):
    m, _, s = method.partition("-")
    t0 = time.perf_counter()
    sol = gf.solve(problem, g, method=m, **({"segments": int(s)} if s else {}))
    return (np.concatenate(sol.forces) if sol.found else None), time.perf_counter() - t0


def run(grasp, n_loads, rng):
    sc = S.paper_grasp(grasp, "hard")
    p = sc.problem
    loads = S.loads(grasp)
    loads = loads[rng.choice(len(loads), n_loads, replace=False)]
    cases = [("ours", m) for m in ("nonlinear", "lmi", "socp", "linear-20")]
    cases += [(s, fm) for s in ("SLSQP", "trust-constr") for fm in ("eq12", "eq19")]
    for m in ("nonlinear", "lmi", "socp", "linear-20"):  # set-up (model build) out of the timing
        ours(p, loads[0], m)
    times = {c: [] for c in cases}
    obj = {c: [] for c in cases}
    for g in loads:
        ref = ours(p, g, "socp")[0]
        if ref is None:
            continue
        for c in cases:
            lam, dt = ours(p, g, c[1]) if c[0] == "ours" else paper_solve(p, g, c[1], c[0])
            times[c].append(dt)
            obj[c].append(np.nan if lam is None else (lam @ lam) / (ref @ ref) - 1.0)
    return cases, times, obj


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--loads", type=int, default=12, help="loads per grasp (random, seed 0)")
    ap.add_argument("--grasps", nargs="+", default=["tip", "tripod"],
                    choices=("tip", "tripod", "cylinder"))  # fmt: skip
    a = ap.parse_args()
    rng = np.random.default_rng(0)
    print(
        "| grasp | solver | formulation | median [ms] | p90 [ms] | answered | "
        "ratio to eq. 12 (same solver) | median ||lambda||^2 gap to socp |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for grasp in a.grasps:
        cases, times, obj = run(grasp, a.loads, rng)
        for c in cases:
            t = 1e3 * np.array(times[c])
            o = np.array(obj[c])
            base = (c[0], "eq12") if c[0] != "ours" else ("ours", "nonlinear")
            ratio = np.median(np.array(times[c]) / np.array(times[base]))
            gap = np.nanmedian(o) if np.isfinite(o).any() else np.nan
            print(f"| {grasp} | {c[0]} | {c[1]} | {np.median(t):.3g} | "
                  f"{np.percentile(t, 90):.3g} | {np.isfinite(o).sum()}/{len(o)} | "
                  f"{ratio:.2f} | {gap:.1e} |")  # fmt: skip


if __name__ == "__main__":
    main()

"""The paper's comparison with a neural network, done honestly: rnn, learned, realtime, socp.

Run:  python benchmarks/neural.py [--train N] [--test N] [--rnn N] [--models hard soft]

Per paper grasp (tip, tripod, cylinder) and contact model, on the same held-out loads (drawn
in random order from ``gf.scenarios.loads(name)``, the paper's sweep, infeasible tops
included):

- ``socp``: the reference (Clarabel, exact);
- ``realtime``: the semismooth Newton kernel, warm-started from the previous held-out load;
- ``learned predict``: ``LearnedSolver.solve(g, polish=False)`` (MLP forward pass + the
  dual's output layer), trained on N loads sampled uniformly in the ball of the sweep's
  force range about the weight (``graspforce.solvers.learned.sample_loads``), labelled by the exact
  solver; ``learned polish``: the same prediction as the Newton's starting point;
- ``rnn``: the dual projection network integrated to its convergence event (fewer loads:
  it is slow).

Reported: median and p99 latency [us], worst relative force error against socp over loads
both found (max_j |lambda_j - lambda_socp,j| / max |lambda_socp|), for the raw prediction its
median and p90 error, the fraction already within the acceptance tolerances (status optimal,
i.e. certified) and within 1 %, and on infeasible loads what each method answered.
A timing is a figure, not a test: nothing here asserts.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

import graspforce as gf
from graspforce.solvers.learned import sample_loads
from graspforce.threads import limit_blas_threads

# time the compiled kernels: wait for numba here rather than let socp answer meanwhile
# (graspforce.compiling)
os.environ.setdefault("GRASPFORCE_COMPILE", "sync")


def _err(lam: np.ndarray, ref: np.ndarray) -> float:
    return float(np.abs(lam - ref).max() / max(np.abs(ref).max(), 1e-300))


def _timed(fn, loads):
    sols, secs = [], []
    for g in loads:
        t0 = time.perf_counter()
        sols.append(fn(g))
        secs.append(time.perf_counter() - t0)
    return sols, np.array(secs)


def _row(label, sols, secs, ref):
    us = 1e6 * secs
    both = [i for i, s in enumerate(sols) if s.found and ref[i].found]
    worst = max((_err(sols[i].lam, ref[i].lam) for i in both), default=float("nan"))
    infeasible = [i for i, r in enumerate(ref) if r.status == "infeasible"]
    answers = sorted({sols[i].status for i in infeasible})
    return (
        f"| {label} | {np.median(us):.0f} | {np.percentile(us, 99):.0f} | "
        f"{sum(s.found for s in sols)}/{len(sols)} | {worst:.1e} | "
        f"{len(infeasible)}: {', '.join(answers) or '-'} |"
    )


def case(name: str, model: str, n_train: int, n_test: int, n_rnn: int) -> list[str]:
    sc = gf.scenarios.paper_grasp(name, model=model)
    sweep = gf.scenarios.loads(name)
    rng = np.random.default_rng(0)
    test = sweep[rng.choice(len(sweep), n_test, replace=False)]
    radius = float(np.abs(sweep[:, :3] - sc.weight[:3]).max())
    t0 = time.perf_counter()
    learned = gf.LearnedSolver(sc.problem).fit(sample_loads(sc.weight, radius, n=n_train))
    fit_s = time.perf_counter() - t0
    socp = gf.get_solver(sc.problem, "socp")
    ref, t_socp = _timed(socp.solve, test)
    rt = gf.RealtimeSolver(sc.problem)
    rt.solve(test[-1])
    s_rt, t_rt = _timed(rt.solve, test)
    s_pred, t_pred = _timed(lambda g: learned.solve(g, polish=False), test)
    s_pol, t_pol = _timed(learned.solve, test)
    rnn = gf.get_solver(sc.problem, "rnn")
    s_rnn, t_rnn = _timed(rnn.solve, test[:n_rnn])
    feas = [i for i, r in enumerate(ref) if r.found]
    raw = np.array([_err(s_pred[i].lam, ref[i].lam) for i in feas])
    lines = [
        f"### {name} {model}: {len(test)} held-out loads ({len(test) - len(feas)} infeasible); "
        f"trained on {learned.n_train} certified loads ({learned.n_dropped} dropped) in "
        f"{fit_s:.1f} s",
        "",
        "| method | median [us] | p99 [us] | optimal | worst force error vs socp | "
        "infeasible loads: answers |",
        "|---|---|---|---|---|---|",
        _row("socp", ref, t_socp, ref),
        _row("realtime (warm)", s_rt, t_rt, ref),
        _row("learned predict", s_pred, t_pred, ref),
        _row("learned predict+polish", s_pol, t_pol, ref),
        _row(f"rnn ({n_rnn} loads)", s_rnn, t_rnn, ref[:n_rnn]),
        "",
        f"raw prediction error (feasible loads): median {np.median(raw):.1e}, "
        f"p90 {np.quantile(raw, 0.9):.1e}; certified as is: "
        f"{np.mean([s_pred[i].found for i in feas]):.0%}; within 1 %: {np.mean(raw < 1e-2):.0%}",
        "",
    ]
    return lines


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--train", type=int, default=2000, help="training loads per grasp")
    ap.add_argument("--test", type=int, default=300, help="held-out loads per grasp")
    ap.add_argument("--rnn", type=int, default=40, help="held-out loads solved by rnn")
    ap.add_argument("--models", nargs="+", default=["hard", "soft"])
    ap.add_argument("--grasps", nargs="+", default=["tip", "tripod", "cylinder"])
    args = ap.parse_args()
    limit_blas_threads(1)
    for name in args.grasps:
        for model in args.models:
            print("\n".join(case(name, model, args.train, args.test, args.rnn)), flush=True)


if __name__ == "__main__":
    main()

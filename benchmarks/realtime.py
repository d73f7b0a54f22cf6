"""Latency of the real-time solver against prebuilt ``socp`` and a parametrised cvxpy model.

Run:  python benchmarks/realtime.py [--cvxpy N] [--random N] [--no-paper] [--repeat K]

In ONE process and on the same loads (in sweep order, so the real-time solver warm-starts
from the previous load as in a control loop), times per call:

- ``rt.solve``       RealtimeSolver.solve -> Solution
- ``rt.into``        RealtimeSolver.solve_into (no Solution object; the control-loop call)
- ``socp``           gf.get_solver(problem, "socp").solve (Clarabel, matrices prebuilt)
- ``cvxpy``          a cvxpy model of the same problem, cp.Parameter for the wrench, CLARABEL
                     (on the first N loads only: it is slow)

for the paper's tip, tripod and cylinder grasps (hard and soft, their load sweeps, and a
2 s carry trajectory sampled at 1 kHz: the object shaken and tilted, load m (g(t) - a(t)),
see :func:`carry_loads`; and the same sweep in a seeded random order: each load a different
Table 2 direction and magnitude, as after contact events or set-point jumps) and for random
15-contact grasps with torque limits.  The sweeps
jump from the largest load of one direction to the smallest of the next 17 times; a
trajectory is what a controller sees.  Prints median, p99 and max [ms], the median
ratios, fallbacks to socp, infeasible counts and agreement with socp (status mismatches, worst
relative objective difference).  The garbage collector is off while timing (as in a control
loop).  ``--repeat K`` times every stream K times (the real-time solver reset before each
pass, so every pass sees the same warm starts) and keeps each load's best: on a shared machine
a single pass's p99 moves by up to 2x between runs with the machine's other load (measured:
64-128 us for the same stream), the best of 3 by a few percent.  A timing is a figure, not a
test: nothing here asserts.
"""

from __future__ import annotations

import argparse
import gc
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

import graspforce as gf
from _rt_grasps import random_loads, rt_problem
from graspforce.realtime import RealtimeSolver

# time the compiled kernels: wait for numba here rather than let socp answer meanwhile
# (graspforce.compiling)
os.environ.setdefault("GRASPFORCE_COMPILE", "sync")


def cvxpy_model(p: gf.ForceProblem):
    """The socp problem in cvxpy with the wrench as a Parameter; returns (solve(g) -> x)."""
    import cvxpy as cp

    x = cp.Variable(p.n_vars)
    g = cp.Parameter(6)
    cons = [p.G @ x == -g]
    for i, md in enumerate(p.models):
        o = int(p.offsets[i])
        if md == "hard":
            cons.append(cp.SOC(p.mu[i] * x[o], x[o + 1 : o + 3]))
        else:
            cons.append(
                cp.SOC(
                    x[o],
                    cp.hstack([x[o + 1] / p.mu[i], x[o + 2] / p.mu[i], x[o + 3] / p.torsion[i]]),
                )
            )
        if p.min_normal[i] > 0:
            cons.append(x[o] >= p.min_normal[i])
    if p.jacobian is not None:
        up, lo = np.isfinite(p.torque_upper), np.isfinite(p.torque_lower)
        if up.any():
            cons.append(p.jacobian.T[up] @ x <= p.torque_upper[up])
        if lo.any():
            cons.append(p.jacobian.T[lo] @ x >= p.torque_lower[lo])
    prob = cp.Problem(cp.Minimize(cp.sum_squares(cp.multiply(p.weights, x))), cons)

    def solve(w: np.ndarray):
        g.value = w
        prob.solve(solver="CLARABEL")
        return x.value

    return solve


def carry_loads(sc, seconds: float = 2.0, rate: float = 1000.0) -> np.ndarray:
    """Loads (T, 6) on a carried, shaken and tilted object, sampled at ``rate`` [Hz].

    The hand shakes the object at 2 and 5 Hz (accelerations up to about 0.4 g along palm x
    and y) while tilting it +/- 17 degrees about palm x at 0.5 Hz; the load is
    m (g(t) - a(t)) with g(t) the default gravity rotated by the tilt.
    """
    t = np.arange(0.0, seconds, 1.0 / rate)
    accel = np.zeros((t.size, 3))
    accel[:, 0] = 4.0 * np.sin(2 * np.pi * 2.0 * t)
    accel[:, 1] = 2.0 * np.sin(2 * np.pi * 5.0 * t + 0.3)
    tilt = 0.3 * np.sin(2 * np.pi * 0.5 * t)
    g0 = 9.81 * np.asarray(sc.gravity, dtype=float)
    c, s_ = np.cos(tilt), np.sin(tilt)
    grav = np.column_stack([np.full_like(t, g0[0]), c * g0[1] - s_ * g0[2], s_ * g0[1] + c * g0[2]])
    mass = float(np.linalg.norm(sc.weight[:3])) / 9.81
    loads = np.zeros((t.size, 6))  # translational Newton-Euler (gf.manipulation.loads in full)
    loads[:, :3] = mass * (grav - accel)
    return loads


def timed(fn, loads) -> tuple[np.ndarray, np.ndarray]:
    """Wall-clock and thread-CPU seconds per call.

    The CPU time leaves out the time the thread was descheduled, which on a shared 2-core
    machine is what dominates the wall-clock tail.
    """
    wall = np.empty(len(loads))
    cpu = np.empty(len(loads))
    for k, g in enumerate(loads):
        c0 = time.thread_time_ns()
        t0 = time.perf_counter()
        fn(g)
        wall[k] = time.perf_counter() - t0
        cpu[k] = 1e-9 * (time.thread_time_ns() - c0)
    return wall, cpu


def stats(seconds: np.ndarray) -> tuple[float, float, float]:
    ms = 1e3 * seconds
    return float(np.median(ms)), float(np.percentile(ms, 99)), float(ms.max())


def best_of(repeat: int, rt, fn, loads) -> tuple[np.ndarray, np.ndarray]:
    """Per-load minimum over ``repeat`` timed passes (wall, CPU), each pass from a reset
    solver (the same warm starts every pass: the real-time solver is deterministic), so a
    load's figure is its own cost, not a moment when the machine was busy elsewhere."""
    wall = cpu = None
    for _ in range(repeat):
        if rt is not None:
            rt.reset()
            rt.stats.update(solves=0, fallback=0, infeasible=0)
        w, c = timed(fn, loads)
        wall = w if wall is None else np.minimum(wall, w)
        cpu = c if cpu is None else np.minimum(cpu, c)
    return wall, cpu


def bench(
    label: str, p: gf.ForceProblem, loads: np.ndarray, n_cvxpy: int, repeat: int = 1
) -> dict:
    loads = np.ascontiguousarray(loads, dtype=float)
    t0 = time.perf_counter()
    rt = RealtimeSolver(p)
    setup = time.perf_counter() - t0
    socp = gf.get_solver(p, "socp")
    out = np.empty(p.n_vars)
    # agreement first (one pass each, in order), then the timed passes
    rt_sols = [rt.solve(g) for g in loads]
    socp_sols = [socp.solve(g) for g in loads]
    mism = sum(a.status != b.status for a, b in zip(rt_sols, socp_sols))
    rel = [
        abs(a.objective - b.objective) / max(1.0, b.objective)
        for a, b in zip(rt_sols, socp_sols)
        if a.found and b.found
    ]
    unverified = sum(a.found and not a.check() for a in rt_sols)
    its = np.array([a.iterations for a in rt_sols if not a.info.get("fallback")], dtype=int)
    gc.disable()
    try:
        t_into, c_into = best_of(repeat, rt, lambda g: rt.solve_into(g, out), loads)
        fallback_into, infeasible = rt.stats["fallback"], rt.stats["infeasible"]
        t_solve, c_solve = best_of(repeat, rt, rt.solve, loads)
        t_socp, c_socp = best_of(repeat, None, socp.solve, loads)
        t_cvx = None
        if n_cvxpy > 0:
            solve_cvx = cvxpy_model(p)
            solve_cvx(loads[0])  # compile the parametrised problem once
            t_cvx, _ = timed(solve_cvx, loads[:n_cvxpy])
    finally:
        gc.enable()
    row = {
        "label": label,
        "n": len(loads),
        "setup_ms": 1e3 * setup,
        "solve": stats(t_solve),
        "into": stats(t_into),
        "socp": stats(t_socp),
        "into_cpu": stats(c_into),
        "solve_cpu": stats(c_solve),
        "socp_cpu": stats(c_socp),
        "cvxpy": None if t_cvx is None else stats(t_cvx),
        "fallback": fallback_into,
        "infeasible": infeasible,
        "mismatch": mism,
        "worst_rel": max(rel, default=0.0),
        "unverified": unverified,
        "iters": its,
    }
    fmt = lambda s: "      -      " if s is None else f"{s[0]:.4f}/{s[1]:.4f}/{s[2]:.3f}"  # noqa: E731
    ratio = row["socp"][0] / row["into"][0]
    ratio_cvx = "-" if t_cvx is None else f"{row['cvxpy'][0] / row['into'][0]:.0f}x"
    print(
        f"{label:<20} {len(loads):>5} {fmt(row['into']):>22} {fmt(row['solve']):>22} "
        f"{fmt(row['socp']):>22} {fmt(row['cvxpy']):>22} {ratio:>6.0f}x {ratio_cvx:>6} "
        f"{fallback_into:>4} {infeasible:>5} {mism:>4} {row['worst_rel']:>9.1e}   "
        f"cpu: {fmt(row['into_cpu'])} {fmt(row['solve_cpu'])} {fmt(row['socp_cpu'])}   "
        f"newton it: {np.median(its):.0f}/{np.percentile(its, 99):.0f}/{its.max()}",
        flush=True,
    )
    return row


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cvxpy", type=int, default=200, help="loads timed with cvxpy (0: skip)")
    ap.add_argument("--random", type=int, default=1000, help="loads per random grasp")
    ap.add_argument("--no-paper", action="store_true", help="skip the paper's scenarios")
    ap.add_argument(
        "--grasps", default="tip,tripod,cylinder", help="paper grasps (comma-separated)"
    )
    ap.add_argument("--models", default="hard,soft", help="contact models (comma-separated)")
    ap.add_argument("--no-random-grasps", action="store_true", help="skip random 15-contact")
    ap.add_argument(
        "--repeat",
        type=int,
        default=1,
        help="timed passes per stream; each load's best is kept (default 1: one pass)",
    )
    args = ap.parse_args()
    if args.repeat < 1:
        ap.error(f"--repeat must be a positive number of passes, got {args.repeat}")
    print(
        "latency [ms] median/p99/max; ratios at the median vs rt.into; fb = fallbacks to "
        "socp; mism = status mismatches vs socp; rel = worst relative objective difference"
    )
    print(
        f"{'grasp':<20} {'loads':>5} {'rt.into':>22} {'rt.solve':>22} {'socp prebuilt':>22} "
        f"{'cvxpy param':>22} {'socp/':>7} {'cvx/':>6} {'fb':>4} {'infs':>5} {'mism':>4} "
        f"{'rel':>9}   cpu: {'rt.into':>22} {'rt.solve':>22} {'socp':>22}   "
        "newton it: med/p99/max"
    )
    print(f"load average at start (1/5/15 min): {os.getloadavg()}")
    rows = []
    if not args.no_paper:
        try:
            import graspforce.scenarios as scenarios
        except ImportError:
            scenarios = None
            print("(graspforce.scenarios not available: paper grasps skipped)")
        if scenarios is not None:
            for name in args.grasps.split(","):
                for model in args.models.split(","):
                    sc = scenarios.paper_grasp(name, model)
                    rows.append(
                        bench(
                            f"{name} {model[0].upper()}F",
                            sc.problem,
                            scenarios.loads(name),
                            args.cvxpy,
                            args.repeat,
                        )
                    )
                    rng = np.random.default_rng(2026)
                    rows.append(
                        bench(
                            f"{name} {model[0].upper()}F random",
                            sc.problem,
                            rng.permutation(scenarios.loads(name)),
                            args.cvxpy,
                            args.repeat,
                        )
                    )
                    rows.append(
                        bench(
                            f"{name} {model[0].upper()}F 1kHz",
                            sc.problem,
                            carry_loads(sc),
                            args.cvxpy,
                            args.repeat,
                        )
                    )
    for model in () if args.no_random_grasps else ("hard", "soft"):
        for seed in (1, 2):
            p = rt_problem(15, model, seed=1000 + seed)
            rows.append(
                bench(
                    f"random15 {model[0].upper()}F #{seed}",
                    p,
                    random_loads(args.random, seed),
                    args.cvxpy,
                    args.repeat,
                )
            )
    total = sum(r["n"] for r in rows)
    fb = sum(r["fallback"] for r in rows)
    print(
        f"\nfallbacks: {fb}/{total} ({100 * fb / max(total, 1):.2f}%); status mismatches: "
        f"{sum(r['mismatch'] for r in rows)}; answers failing check(): "
        f"{sum(r['unverified'] for r in rows)}; worst relative objective difference: "
        f"{max(r['worst_rel'] for r in rows):.1e}"
    )
    print(f"load average at end (1/5/15 min): {os.getloadavg()}")
    print("\nNewton iterations per load (realtime, sweep order; count: loads):")
    for r in rows:
        h = np.bincount(r["iters"])
        print(f"  {r['label']:<20} " + " ".join(f"{i}:{c}" for i, c in enumerate(h) if c))


if __name__ == "__main__":
    main()

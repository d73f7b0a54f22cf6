"""Throughput of gf.solve_many against a loop of gf.solve(gf.ForceProblem(grasp), w).

Run:  python benchmarks/batch.py [--n N] [--profile]

In ONE process: N new random grasps (4 hard contacts; 15 soft contacts) built as Grasp
objects first (not timed; every 10th on a cap), one load each (some infeasible),
then timed: the whole
``gf.solve_many(grasps, wrenches)`` call (set-up included; a new list of Grasp objects for
each of the 3 repeats, best wall time kept, with the process CPU time of that call summed
over its threads) and, on the first 300, a loop of ``gf.solve(gf.ForceProblem(grasp), w)``
(socp).  Prints grasps per second, CPU microseconds per grasp, the ratio, status mismatches,
the worst relative objective difference and the load average (the machine may be shared:
wall figures then drop, CPU figures much less).  A figure, not a test.
"""

from __future__ import annotations

import argparse
import os
import time

import numba
import numpy as np

import graspforce as gf
from graspforce.core.contact import fibonacci_sphere
from graspforce.realtime.batch_pack import pack
from graspforce.realtime.batch_setup import _SMALL, _setup, solve_chunk
from graspforce.realtime.solver import kernel_tolerances

# time the compiled kernels: wait for numba here rather than let socp answer meanwhile
# (graspforce.compiling)
os.environ.setdefault("GRASPFORCE_COMPILE", "sync")


def grasps(n: int, nc: int, model: str, seed: int) -> list[gf.Grasp]:
    """n random grasps of a sphere (radius 3 cm); every 10th has its contacts on a cap round
    the bottom only (normals at least ~45 degrees up: loads lifting the object are infeasible
    for it)."""
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n):
        d = fibonacci_sphere(nc) + 0.4 * rng.normal(size=(nc, 3))
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        if i % 10 == 9:
            d[:, :2] *= 0.7 / np.linalg.norm(d[:, :2], axis=1, keepdims=True)
            d[:, 2] = -0.7
            d /= np.linalg.norm(d, axis=1, keepdims=True)
        tors = 0.005 if model == "soft" else None
        mu = rng.uniform(0.3, 1.0, size=nc)
        cs = [
            gf.Contact(0.03 * x, -x, mu=float(u), model=model, torsion=tors) for x, u in zip(d, mu)
        ]
        out.append(gf.Grasp(cs))
    return out


@numba.njit(cache=True)
def _setup_only(n, mi, mf, cd, kind, gflat, jflat, tlim, rflat, rb, tab, tols, sizes):
    """batch_setup._setup of every member (buffers filled, nothing solved)."""
    cf, wf = np.empty(sizes[0]), np.empty(sizes[1])
    wi, ci = np.empty(sizes[2], dtype=np.int64), np.empty(sizes[3], dtype=np.int64)
    scratch = np.empty(19 * sizes[4] + _SMALL)
    for i in range(n):
        _setup(i, mi, mf, cd, kind, gflat, jflat, tlim, rflat, rb, tab, tols, cf, ci, wf, wi,
               scratch, sizes[4])  # fmt: skip


def profile(gr: list[gf.Grasp], gs: np.ndarray) -> str:
    """Thread CPU us per grasp of the three parts, in this thread: packing the Grasp objects
    (Python), the compiled set-up alone and set-up + solve (solve_chunk)."""
    n, tols, out = len(gr), kernel_tolerances(), []
    t0 = time.thread_time()
    pk = pack(gr)
    out.append(time.thread_time() - t0)
    data = (pk.mi, pk.mf, pk.cd, pk.kind, pk.gflat, pk.jflat, pk.tlim, pk.rflat, pk.rb, pk.tab)
    _setup_only(1, *data, tols, pk.sizes)  # compile (or load) first
    t0 = time.thread_time()
    _setup_only(n, *data, tols, pk.sizes)
    out.append(time.thread_time() - t0)
    lams = np.full(pk.vstart[-1], np.nan)
    res = (np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.int64), np.zeros(n))
    t0 = time.thread_time()
    solve_chunk(0, n, *data, gs, tols, 60, pk.sizes, lams, *res)
    out.append(time.thread_time() - t0)
    pack_t, setup_t, both_t = (1e6 * t / n for t in out)
    return (
        f"profile (thread CPU us/grasp, one thread): pack {pack_t:.1f}, compiled set-up "
        f"{setup_t:.1f}, Newton solve {both_t - setup_t:.1f}"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=20000)
    ap.add_argument("--profile", action="store_true", help="also print the time split")
    args = ap.parse_args()
    gf.solve_many(grasps(4, 4, "hard", 0), np.zeros(6))  # compile / load the cache
    for nc, model in ((4, "hard"), (15, "soft")):
        gs = np.random.default_rng(1).normal(size=(args.n, 6)) * [5, 5, 5, 0.1, 0.1, 0.1]
        best, cpu = np.inf, np.nan
        for rep in range(3):
            gr = grasps(args.n, nc, model, seed=nc + 100 * rep)  # new Grasp objects each time
            c0, t0 = time.process_time(), time.perf_counter()
            res = gf.solve_many(gr, gs)
            wall = time.perf_counter() - t0
            if wall < best:
                best, cpu = wall, time.process_time() - c0
        k = min(300, args.n)
        t0 = time.perf_counter()
        ref = [gf.solve(gf.ForceProblem(g), w) for g, w in zip(gr[:k], gs[:k])]
        t_loop = (time.perf_counter() - t0) / k
        mism = sum(a.status != b for a, b in zip(ref, res.status[:k]))
        rel = max(
            (abs(a.objective - b) / a.objective for a, b in zip(ref, res.objective[:k]) if a.found),
            default=0.0,
        )
        rate = args.n / best
        print(
            f"{nc:>2} {model}: solve_many {rate:,.0f} grasps/s (best of 3, {args.n} grasps, "
            f"{100 * np.mean(res.status == 'infeasible'):.1f}% infeasible, "
            f"{int(res.fallback.sum())} socp fallbacks; CPU {1e6 * cpu / args.n:.1f} us/grasp "
            f"on {numba.get_num_threads()} threads); loop of gf.solve {1 / t_loop:,.0f}/s; "
            f"ratio {rate * t_loop:.0f}x; mismatches {mism}/{k}; worst rel objective {rel:.1e}; "
            f"load average {os.getloadavg()[0]:.1f}",
            flush=True,
        )
        if args.profile:
            print("   ", profile(grasps(args.n, nc, model, seed=nc + 1000), gs), flush=True)


if __name__ == "__main__":
    main()

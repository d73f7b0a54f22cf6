"""Same-process A/B of the real-time kernel: this checkout's against an older commit's.

Run:  OPENBLAS_NUM_THREADS=1 python benchmarks/kernel_ab.py [--old d59e0e5] [--n 400]

The old ``graspforce/realtime`` package is extracted with ``git show <rev>:...`` into a
temporary directory and imported as ``_rt_old`` (its ``..`` imports rewritten to this
checkout's ``graspforce``), so both kernels run on the same problems and loads in ONE process:

- ``hf4 cold``    seeded random 4-contact hard grasps (tests/_rt_grasps.py), one random load
                  each, solver reset before every load (no warm start);
- ``cyl sweep``   the paper's cylinder grasp, soft contacts, its load sweep in order;
- ``cyl random``  the same loads in a seeded random order;
- ``cyl carry``   the 1 kHz carry trajectory of ``benchmarks/realtime.py``.

For each: median and p99 [us] of the bare kernel call (``solve_one`` on the solver's buffers),
of ``RealtimeSolver.solve`` wall time and of its thread CPU time (best of the repeats per
load), median / p99 / max Newton iterations and line-search evaluations, and status agreement
between old and new.  The garbage collector is off while timing.  A figure, not a test.
"""

from __future__ import annotations

import argparse
import gc
import importlib
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "benchmarks"))

import graspforce as gf  # noqa: E402
from _rt_grasps import random_loads, rt_problem  # noqa: E402
from graspforce.realtime import kernel as K_new  # noqa: E402
from graspforce.realtime.solver import RealtimeSolver as New  # noqa: E402

# time the compiled kernels: wait for numba here rather than let socp answer meanwhile
# (graspforce.compiling)
os.environ.setdefault("GRASPFORCE_COMPILE", "sync")


def load_old(rev: str):
    """Import ``rev``'s realtime package as ``_rt_old``; returns (RealtimeSolver, kernel)."""
    tmp = Path(tempfile.mkdtemp(prefix="kernel_ab_")) / "_rt_old"
    tmp.mkdir()
    files = subprocess.run(
        ["git", "ls-tree", "--name-only", f"{rev}:src/graspforce/realtime/"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
    ).stdout.split()
    for f in (f for f in files if f.endswith(".py")):
        src = subprocess.run(
            ["git", "show", f"{rev}:src/graspforce/realtime/{f}"],
            cwd=ROOT,
            capture_output=True,
            text=True,
            check=True,
        ).stdout
        src = re.sub(r"from \.\.([\w.]*) import", lambda m: f"from graspforce.{m[1]} import", src)
        (tmp / f).write_text(src.replace("from graspforce. import", "from graspforce import"))
    sys.path.insert(0, str(tmp.parent))
    pkg = importlib.import_module("_rt_old")
    return pkg.RealtimeSolver, importlib.import_module("_rt_old.kernel")


def time_kernel(rt, kern, loads, cold: bool):
    """Bare kernel call per load [s] and the iteration counts and status codes."""
    lam = np.empty(rt.problem.n_vars)
    cf, ci, wf, wi = rt._cf, rt._ci, rt._wf, rt._wi
    out = np.empty(len(loads))
    its = np.empty((2, len(loads)), dtype=int)
    codes = np.empty(len(loads), dtype=int)
    rt.reset()
    for t, g in enumerate(loads):
        if cold:
            rt.reset()
        t0 = time.perf_counter()
        codes[t] = kern.solve_one(g, cf, ci, wf, wi, lam, rt.max_iter, rt._info)
        out[t] = time.perf_counter() - t0
        its[:, t] = rt._info[0], rt._info[3]  # iterations, line-search evaluations
    return out, its, codes


def time_solve(rt, loads, cold: bool):
    """RealtimeSolver.solve wall and thread CPU time per load [s] and the statuses."""
    out = np.empty(len(loads))
    cpu = np.empty(len(loads))
    st = []
    rt.reset()
    for t, g in enumerate(loads):
        if cold:
            rt.reset()
        c0 = time.thread_time_ns()
        t0 = time.perf_counter()
        s = rt.solve(g)
        out[t] = time.perf_counter() - t0
        cpu[t] = 1e-9 * (time.thread_time_ns() - c0)
        st.append(s.status)
    return out, cpu, st


def best(runs, n: int, repeat: int) -> np.ndarray:
    """The best of the repeats, load by load."""
    return np.min(np.concatenate(runs).reshape(repeat, n), axis=0)


def us(a):
    return f"{1e6 * np.median(a):7.1f} {1e6 * np.percentile(a, 99):7.1f}"


def streams(n: int):
    """(name, [(problem, loads)], cold) for the three streams."""
    hf = []
    for seed in range(n // 20):
        p = rt_problem(4, "hard", seed, torque_limits=False, min_normal=False)
        hf.append((p, random_loads(20, seed)))
    sc = gf.scenarios.paper_grasp("cylinder", model="soft")
    p = sc.problem
    sweep = np.ascontiguousarray(gf.scenarios.loads("cylinder"), dtype=float)
    rnd = sweep[np.random.default_rng(2026).permutation(len(sweep))]
    from realtime import carry_loads  # benchmarks/realtime.py

    return [
        ("hf4 cold", hf, True),
        ("cyl sweep", [(p, sweep)], False),
        ("cyl random", [(p, rnd)], False),
        ("cyl carry", [(p, np.ascontiguousarray(carry_loads(sc)))], False),
    ]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--old", default="d59e0e5")
    ap.add_argument("--n", type=int, default=400, help="hf4 loads (20 per grasp)")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    Old, K_old = load_old(args.old)
    print(f"kernel A/B: old = {args.old}, new = this checkout  (times in us: median p99)")
    print(
        f"{'stream':11s} {'impl':4s} {'kernel call':>15s} {'rt.solve':>15s} "
        f"{'rt.solve cpu':>15s} {'iters med/p99/max':>18s} {'line evals':>12s}"
    )
    impls = (("old", Old, K_old), ("new", New, K_new))
    for name, cases, cold in streams(args.n):
        nl = sum(len(lo) for _, lo in cases)
        solvers = {impl: [(cls(p), loads) for p, loads in cases] for impl, cls, _ in impls}
        # per impl: kernel times, solve times, solve cpu, iterations, codes
        runs = {impl: ([], [], [], [], []) for impl, _, _ in impls}
        gc.disable()
        for _ in range(args.repeat):  # old and new interleaved: the same machine load
            for impl, _, kern in impls:
                kt, st, sc, its, codes = runs[impl]
                for rt, loads in solvers[impl]:
                    a, i, c = time_kernel(rt, kern, loads, cold)
                    kt.append(a)
                    its.append(i)
                    codes.append(c)
                    b, bc, _ = time_solve(rt, loads, cold)
                    st.append(b)
                    sc.append(bc)
        gc.enable()
        res = {}
        for impl, _, _ in impls:
            kt, st, sc, its, codes = runs[impl]
            it = np.concatenate(its, axis=1)[:, :nl]
            res[impl] = np.concatenate(codes)[:nl]
            q = lambda a: f"{np.median(a):.0f}/{np.percentile(a, 99):.0f}/{a.max()}"  # noqa: E731
            times = " ".join(us(best(x, nl, args.repeat)) for x in (kt, st, sc))
            print(f"{name:11s} {impl:4s} {times} {q(it[0]):>18s} {q(it[1]):>12s}", flush=True)
        same = int(np.sum((res["old"] == 0) == (res["new"] == 0)))
        print(f"{'':11s} optimal-or-not agreement old/new: {same}/{len(res['new'])}")


if __name__ == "__main__":
    main()

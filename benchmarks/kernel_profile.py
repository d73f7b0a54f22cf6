"""Where the real-time kernel's time goes, phase by phase, by the CPU's cycle counter.

Run:  OPENBLAS_NUM_THREADS=1 python benchmarks/kernel_profile.py [--grasp cylinder]
          [--model soft] [--order random] [--repeat 3] [--top 15]

Inlined kernel helpers cannot be timed from outside (a harness that calls one from a new loop
compiles it differently), so this module instruments a copy of ``graspforce/realtime/
kernel.py``: text anchors in the Newton loop and in the per-load solve get reads of
``llvm.readcyclecounter`` (a numba intrinsic), and the cycles of each phase are summed into
the kernel's ``info`` array past its four entries.  Every anchor must match exactly once, so a
kernel change that moves one fails loudly here (and in ``tests/realtime/test_kernel_profile.py``)
instead of profiling the wrong lines.  The copy is compiled without numba's cache (about a
minute).

For each load of the stream (best of ``--repeat`` passes, each from a reset solver, so every
pass takes the same path) it prints the mean microseconds per phase over all loads, the
slowest loads and the slowest optimal loads, and the slowest loads one by one.  Phases:
``ray tests`` (the certificate tests at the top of an iteration, their polishes included),
``direction`` (free rows, Hessian, Cholesky, drops; a chord step's resolve), ``dir ray``
(the Newton direction tested as a ray), ``line search``, ``accept``, and per load ``load``
(the load vector and the stored certificates), ``pick`` (the table scan), ``start`` (the
warm start's evaluation), ``finish`` (lambda and the exact check).  A figure, not a test.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import add_stream_arguments, paper_stream

# time the compiled kernels: wait for numba here rather than let socp answer meanwhile
# (graspforce.compiling)
os.environ.setdefault("GRASPFORCE_COMPILE", "sync")

ROOT = Path(__file__).resolve().parents[1]
KERNEL = ROOT / "src" / "graspforce" / "realtime" / "kernel.py"

#: info slots of the phases (the kernel itself uses info[0:4])
PHASES = {
    8: "ray tests",
    9: "direction",
    11: "dir ray",
    12: "line search",
    13: "accept",
    14: "load",
    15: "pick",
    16: "start",
    17: "newton",
    18: "finish",
}
#: info slots of counts: chord steps, free rows summed over the directions
CHORDS, FREE = 22, 20
N_INFO = 32

_INTRINSIC = """
from numba.extending import intrinsic as _intrinsic
from numba.core import types as _types, cgutils as _cgutils
from llvmlite import ir as _ir


@_intrinsic
def _tsc(typingctx):
    def codegen(context, builder, sig, args):
        fnty = _ir.FunctionType(_ir.IntType(64), [])
        fn = _cgutils.get_or_insert_function(builder.module, fnty, "llvm.readcyclecounter")
        return builder.call(fn, [])

    return _types.uint64(), codegen
"""

#: (anchor, replacement): the Newton loop's phases, then the per-load solve's
ANCHORS = [
    (
        "        pg = _proj_grad(wk.w, wk.grad, pr.r, pr.nrow)\n        info[1] = pg\n",
        "        t0 = _tsc()\n        pg = _proj_grad(wk.w, wk.grad, pr.r, pr.nrow)\n"
        "        info[1] = pg\n",
    ),
    (
        "        code = _ray_tests(pr, wk, it, rmax, rspec, pure)\n",
        "        code = _ray_tests(pr, wk, it, rmax, rspec, pure)\n"
        "        t1 = _tsc(); info[8] += t1 - t0; t0 = t1\n",
    ),
    (
        "            fpg = pg / sc\n        if it >= 4:\n",
        "            fpg = pg / sc\n        else:\n"
        "            info[22] += 1\n"
        "        t1 = _tsc(); info[9] += t1 - t0; t0 = t1; info[20] += nF\n        if it >= 4:\n",
    ),
    (  # the direction's ray test: timed before its return on a certificate
        "            code = _settle(pr, wk, wt, btv, rmax, rspec)\n"
        "            if code == UNDECIDED:\n",
        "            code = _settle(pr, wk, wt, btv, rmax, rspec)\n"
        "            t1 = _tsc(); info[11] += t1 - t0; t0 = t1\n"
        "            if code == UNDECIDED:\n",
    ),
    (
        "        accepted, alpha, D, Dc, ls = _line_search(pr, wk, nF, D, pg, sc, _FIRST_TRIALS)\n",
        "        t1 = _tsc(); info[11] += t1 - t0; t0 = t1\n"
        "        accepted, alpha, D, Dc, ls = _line_search(pr, wk, nF, D, pg, sc, _FIRST_TRIALS)\n",
    ),
    (
        "        if alpha == 1.0:\n            kappa = max(kappa * 0.1, 1e-8)\n",
        "        t1 = _tsc(); info[12] += t1 - t0; t0 = t1\n"
        "        if alpha == 1.0:\n            kappa = max(kappa * 0.1, 1e-8)\n",
    ),
    (
        "        if _accept(pr, wk):\n"
        "            fpg = math.inf  # a contact changed case since the factor was formed\n",
        "        if _accept(pr, wk):\n            fpg = math.inf\n"
        "        t1 = _tsc(); info[13] += t1 - t0; t0 = t1\n",
    ),
    (
        "    code, bmax, scale = _load_vector(g, pr, wk)\n    if code >= 0:\n        return code\n",
        "    T0 = _tsc()\n    code, bmax, scale = _load_vector(g, pr, wk)\n"
        "    if code >= 0:\n        return code\n",
    ),
    (
        "    if plain:\n        _pick_start(pr, wk)\n",
        "    T1 = _tsc(); info[14] += T1 - T0; T0 = T1\n"
        "    if plain:\n        _pick_start(pr, wk)\n"
        "    T1 = _tsc(); info[15] += T1 - T0; T0 = T1\n",
    ),
    (
        "    D = _start(pr, wk, scale)\n"
        "    status, it, nls = _newton(pr, wk, D, bmax, rmax, rspec, pure, maxit, info)\n",
        "    D = _start(pr, wk, scale)\n    T1 = _tsc(); info[16] += T1 - T0; T0 = T1\n"
        "    status, it, nls = _newton(pr, wk, D, bmax, rmax, rspec, pure, maxit, info)\n"
        "    T1 = _tsc(); info[17] += T1 - T0; T0 = T1\n",
    ),
    (
        "    _finish(g, pr, wk, lam)\n    return _check(g, scale, lam, pr, info)\n",
        "    _finish(g, pr, wk, lam)\n    code = _check(g, scale, lam, pr, info)\n"
        "    info[18] += _tsc() - T0\n    return code\n",
    ),
]


def instrumented_source(source: str) -> str:
    """The kernel's source with the cycle counters in; raises when an anchor is not found
    exactly once (the kernel changed: update ANCHORS)."""
    for anchor, replacement in ANCHORS:
        n = source.count(anchor)
        if n != 1:
            first = anchor.strip().splitlines()[0]
            raise RuntimeError(
                f"kernel_profile: anchor {first!r} found {n} times in {KERNEL.name} "
                "(expected once): update benchmarks/kernel_profile.py ANCHORS"
            )
        source = source.replace(anchor, replacement)
    # the copy is a module of its own: its relative imports become absolute
    source = source.replace("from ..", "from graspforce.").replace(
        "from .", "from graspforce.realtime."
    )
    source = source.replace("from numba import njit\n", "from numba import njit\n" + _INTRINSIC)
    return source.replace("cache=True", "cache=False")


def load_profiled_kernel():
    """Import the instrumented copy of the kernel as a module of its own."""
    path = Path(tempfile.mkdtemp(prefix="kernel_profile_")) / "_kernel_profiled.py"
    path.write_text(instrumented_source(KERNEL.read_text()))
    spec = importlib.util.spec_from_file_location("_kernel_profiled", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules["_kernel_profiled"] = module
    spec.loader.exec_module(module)
    return module


def cycles_per_us(kern) -> float:
    """The cycle counter's rate, from a 0.2 s wall interval."""
    from numba import njit

    tsc = kern._tsc

    @njit
    def read():
        return tsc()

    read()
    t0, c0 = time.perf_counter(), read()
    time.sleep(0.2)
    t1, c1 = time.perf_counter(), read()
    return (c1 - c0) / ((t1 - t0) * 1e6)


def profile(kern, problem, loads, repeat: int):
    """Per load: the best pass's wall time [s], its info row and the kernel's code."""
    from graspforce.realtime import RealtimeSolver

    rt = RealtimeSolver(problem)
    cf, ci, wf, wi = rt._kargs
    lam = np.empty(problem.n_vars)
    info = np.zeros(N_INFO)
    best_t = np.full(len(loads), np.inf)
    rows = np.zeros((len(loads), N_INFO))
    codes = np.zeros(len(loads), dtype=int)
    kern.solve_one(loads[0], cf, ci, wf, wi, lam, rt.max_iter, info)  # compile
    for _ in range(repeat):
        rt.reset()
        for k, g in enumerate(loads):
            info[:] = 0.0
            t0 = time.perf_counter()
            code = kern.solve_one(g, cf, ci, wf, wi, lam, rt.max_iter, info)
            dt = time.perf_counter() - t0
            if dt < best_t[k]:
                best_t[k], rows[k], codes[k] = dt, info, code
    return best_t, rows, codes


def report(best_t, rows, codes, rate: float, top: int) -> None:
    us = rows / rate
    order = np.argsort(-best_t)
    groups = [
        ("all loads", np.arange(len(best_t))),
        (f"{top} slowest", order[:top]),
        (f"{top} slowest optimal", np.array([k for k in order if codes[k] == 0][:top], int)),
    ]
    for name, sel in groups:
        if sel.size == 0:
            continue
        its = rows[sel, 0].mean()
        print(
            f"{name}: wall {1e6 * best_t[sel].mean():.1f} us, {its:.1f} Newton iterations, "
            f"{rows[sel, FREE].sum() / max(rows[sel, 0].sum(), 1):.1f} free rows, "
            f"{rows[sel, CHORDS].mean():.2f} chord steps per load"
        )
        print("   " + "  ".join(f"{PHASES[i]} {us[sel, i].mean():.2f}" for i in PHASES))
    print("\nslowest loads [us]: load wall code iterations | " + " | ".join(PHASES.values()))
    for k in order[:top]:
        cells = " ".join(f"{us[k, i]:7.2f}" for i in PHASES)
        print(f"{k:5d} {1e6 * best_t[k]:7.1f} {codes[k]:2d} {rows[k, 0]:3.0f} | {cells}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_stream_arguments(ap)
    ap.add_argument("--repeat", type=int, default=3, help="passes; each load's best is kept")
    ap.add_argument("--top", type=int, default=15, help="slowest loads shown")
    args = ap.parse_args()
    if args.repeat < 1 or args.top < 1:
        ap.error(f"--repeat and --top must be positive, got {args.repeat} and {args.top}")
    problem, loads = paper_stream(args.grasp, args.model, args.order)
    print("compiling the instrumented kernel (about a minute) ...", flush=True)
    kern = load_profiled_kernel()
    best_t, rows, codes = profile(kern, problem, loads, args.repeat)
    rate = cycles_per_us(kern)
    print(f"{args.grasp} {args.model} {args.order}: {len(loads)} loads, best of "
          f"{args.repeat}; cycle counter {rate:.0f} per us\n")  # fmt: skip
    report(best_t, rows, codes, rate, args.top)


if __name__ == "__main__":
    main()

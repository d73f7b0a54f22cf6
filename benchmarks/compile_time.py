"""First-use (numba compile) and cached-load time of graspforce's compiled entry points.

Run:  python benchmarks/compile_time.py [--repeat K] [--entries a,b,...] [--kernels N]
                                         [--compile background|sync|off]

Every entry point runs in a fresh subprocess with ``NUMBA_CACHE_DIR`` set to a new, empty
temporary directory ("cold": what the first call after an install costs), then in a second
fresh process on the cache the first one filled ("warm": what every later process costs).
``--compile`` sets ``GRASPFORCE_COMPILE`` for both (graspforce.compiling): "background"
(the default, what a user gets) answers the cold call without the compiled kernel while one
detached process compiles it; the benchmark then waits for that process ("ready after":
seconds from the cold process's start until the cache holds the kernel) before the warm
run.  "sync" compiles inside the cold call (the behaviour before graspforce.compiling).
"answered by" says whether the cold call's answer came from the compiled code ("kernel")
or, while it compiled, from socp / the interpreted loop (the answer's ``info["kernel"]``).
Per run it records the wall time of the call itself (set-up such as ``import graspforce`` and
building the scenario excluded, and timed apart), the whole process's time, the number of
numba compilations (numba's event API, ``numba:compile``) and whether numba was imported at
all.  ``--kernels N`` also lists, for the cold runs, the N compiled functions that took
longest to compile (exclusive of the functions they compiled in turn; CPU seconds, which
the machine's other load stretches less than wall time).  Prints the machine (CPU, cores,
load average) and the median over ``--repeat`` runs of each figure.  A timing is
a figure, not a test: nothing here asserts.

Entry points (the paper's cylinder power grasp with soft contacts unless said otherwise):

- ``socp``        ``gf.solve(p, w)`` on the README's two-finger problem (default method)
- ``nonlinear``   ``gf.solve(sc.problem, sc.weight, method="nonlinear")``
- ``realtime``    ``gf.RealtimeSolver(sc.problem).solve(sc.weight)``
- ``solve_many``  ``gf.solve_many([sc.problem, tip grasp], sc.weight)``
- ``rnn``         ``gf.solve(p, w, method="rnn")`` on the README's two-finger problem
- ``readme``      the README's first Python block, whole (its call time includes the imports)
- ``warmup``      ``graspforce.realtime.warmup.warmup()`` (what ``graspforce warmup`` runs)
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

_SRC = str(Path(__file__).resolve().parents[1] / "src")

#: code run before the timed call (imports, the problem): timed as "setup"
_README_PROBLEM = """
import graspforce as gf
thumb = gf.Contact([0, -0.0105, 0], [0, 1, 0], mu=0.6)
index = gf.Contact([0, 0.0105, 0], [0, -1, 0], mu=0.6, model="soft", torsion=0.005)
p = gf.ForceProblem(gf.Grasp([thumb, index]), min_normal=0.1, friction_safety=1.2)
w = [0, 0, -0.981, 0, 0, 0]
"""
_CYLINDER = """
import graspforce as gf
sc = gf.scenarios.paper_grasp("cylinder", model="soft")
"""
_README_BLOCK = """
import graspforce as gf
thumb = gf.Contact([0, -0.0105, 0], [0, 1, 0], mu=0.6)
index = gf.Contact([0, 0.0105, 0], [0, -1, 0], mu=0.6, model="soft", torsion=0.005)
problem = gf.ForceProblem(gf.Grasp([thumb, index]), min_normal=0.1, friction_safety=1.2)
sol = gf.solve(problem, [0, 0, -0.981, 0, 0, 0])
print(sol.status, sol.normal_forces, sol.object_forces, sol.residuals())
print(sol.certificate.sliding, sol.certificate.binding_torques)
sc = gf.scenarios.paper_grasp("cylinder", model="soft")
sol = gf.solve(sc.problem, sc.weight, method="nonlinear")
rt = gf.RealtimeSolver(sc.problem)
sol = rt.solve(sc.weight)
print(sol.status, sol.normal_forces.sum())
"""

#: entry -> (setup code, timed call code)
ENTRIES: dict[str, tuple[str, str]] = {
    "socp": (_README_PROBLEM, "gf.solve(p, w, method='socp')"),
    "nonlinear": (_CYLINDER, "gf.solve(sc.problem, sc.weight, method='nonlinear')"),
    "realtime": (_CYLINDER, "gf.RealtimeSolver(sc.problem).solve(sc.weight)"),
    "solve_many": (
        _CYLINDER + "tip = gf.scenarios.paper_grasp('tip', model='hard')\n",
        "gf.solve_many([sc.problem, tip.problem], sc.weight)",
    ),
    "rnn": (_README_PROBLEM, "gf.solve(p, w, method='rnn')"),
    "readme": ("", _README_BLOCK),
    "warmup": ("import graspforce.realtime.warmup as wu\n", "wu.warmup()"),
}


def _compile_clock():
    """A numba event listener: numba:compile events -> per-function exclusive compile seconds
    (nested compiles are charged to the function being compiled, not to its caller)."""
    from numba.core import event

    class CompileClock(event.Listener):
        def __init__(self):
            self.stack: list[list] = []  # [name, start, child seconds]
            self.seconds: dict[str, float] = {}
            self.count = 0

        def on_start(self, ev) -> None:
            disp = ev.data["dispatcher"]
            name = f"{disp.py_func.__module__}.{disp.py_func.__qualname__}"
            self.stack.append([name, time.process_time(), 0.0])

        def on_end(self, ev) -> None:
            name, start, child = self.stack.pop()
            total = time.process_time() - start
            self.seconds[name] = self.seconds.get(name, 0.0) + total - child
            self.count += 1
            if self.stack:
                self.stack[-1][2] += total

    clock = CompileClock()
    event.register("numba:compile", clock)
    return clock


def _child(entry: str) -> None:
    """Run one entry point in this (fresh) process; print a JSON record on the last line."""
    t0 = time.perf_counter()
    setup, call = ENTRIES[entry]
    scope: dict = {}
    exec(setup, scope)
    t1 = time.perf_counter()
    clock = None
    if entry != "socp" or "numba" in sys.modules:  # socp: numba must not be needed at all
        clock = _compile_clock()
    c1 = time.process_time()
    try:
        result = eval(call, scope)  # an expression: its value is the answer
    except SyntaxError:
        exec(call, scope)  # a block (the README's): its last ``sol``
        result = scope.get("sol")
    t2 = time.perf_counter()
    c2 = time.process_time()
    info = getattr(result, "info", None)
    note = info.get("kernel") if isinstance(info, dict) else getattr(result, "kernel", None)
    record = {
        "setup_s": t1 - t0,
        "call_s": t2 - t1,
        "call_cpu_s": c2 - c1,
        "numba_imported": "numba" in sys.modules,
        # -1: numba came with the call itself, its compiles unseen (the cache files tell)
        "compiles": clock.count if clock is not None else (-1 if "numba" in sys.modules else 0),
        "kernels": {} if clock is None else clock.seconds,
        "answered_by": "kernel" if note is None else note.split(";")[-1].strip(),
    }
    print(json.dumps(record))


def _children_cpu() -> float:
    """CPU seconds (user + system) of this process's finished children."""
    import resource

    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime


def _background_done(cache: str, start: float, timeout: float = 1800.0) -> float:
    """Wait until no background compile holds a lock in ``cache`` (graspforce.compiling);
    the seconds from ``start`` (perf_counter) to then (0 when none ran)."""
    sys.path.insert(0, _SRC)
    from graspforce.compiling import _holder

    locks = [os.path.join(d, f) for d, _, fs in os.walk(cache) for f in fs if f.endswith(".lock")]
    if not locks:
        return 0.0
    end = time.perf_counter() + timeout
    while any(_holder(lock) is not None for lock in locks) and time.perf_counter() < end:
        time.sleep(0.25)
    return time.perf_counter() - start


def _run(entry: str, cache: str, compile_mode: str, wait: bool = False) -> dict:
    env = dict(os.environ, NUMBA_CACHE_DIR=cache, PYTHONPATH=_SRC, GRASPFORCE_COMPILE=compile_mode)
    start = time.perf_counter()
    cpu0 = _children_cpu()
    out = subprocess.run(
        [sys.executable, __file__, "--child", entry],
        env=env,
        capture_output=True,
        text=True,
        check=False,
    )
    wall = time.perf_counter() - start
    cpu = _children_cpu() - cpu0
    if out.returncode != 0:
        raise SystemExit(f"{entry} failed:\n{out.stderr}")
    record = json.loads(out.stdout.strip().splitlines()[-1])
    record["process_s"] = wall
    record["process_cpu_s"] = cpu
    record["ready_s"] = _background_done(cache, start) if wait else 0.0
    record["cache_files"] = sum(len(files) for _, _, files in os.walk(cache))
    return record


def _machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import numba

    load = os.getloadavg()
    return (
        f"{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}, numba "
        f"{numba.__version__}, load average {load[0]:.2f}/{load[1]:.2f}/{load[2]:.2f}"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=1, help="cold+warm runs per entry (median)")
    ap.add_argument("--entries", default=",".join(ENTRIES), help="comma-separated entry points")
    ap.add_argument("--kernels", type=int, default=0, help="list the N slowest compiles")
    ap.add_argument("--json", help="also write the records to this file")
    ap.add_argument("--compile", default="background", choices=("background", "sync", "off"),
                    help="GRASPFORCE_COMPILE for the runs (default background)")  # fmt: skip
    ap.add_argument("--child", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        _child(args.child)
        return
    entries = [e.strip() for e in args.entries.split(",") if e.strip()]
    for e in entries:
        if e not in ENTRIES:
            raise SystemExit(f"unknown entry {e!r}; available: {', '.join(ENTRIES)}")
    print(f"machine: {_machine()}")
    print(f"GRASPFORCE_COMPILE={args.compile}; median of {args.repeat} run(s); call = the "
          "entry's own call, process = whole process")  # fmt: skip
    print("wall [s] (cpu [s]): the machine's other load stretches wall time, CPU time less so")
    head = (f"{'entry':<11} {'cold call':>14} {'cold process':>14} {'compiles':>8} "
            f"{'warm call':>12} {'warm process':>14} {'numba':>5} {'cache files':>11} "
            f"{'ready after':>11}  answered by (cold)")  # fmt: skip
    print(head)
    records = {}
    for e in entries:
        runs = []
        for _ in range(args.repeat):
            with tempfile.TemporaryDirectory(prefix="gf-numba-") as cache:
                cold = _run(e, cache, args.compile, wait=True)
                runs.append((cold, _run(e, cache, args.compile)))
        records[e] = runs

        def med(key, which, runs=runs):
            return statistics.median(r[which][key] for r in runs)

        def pair(key, which):
            return f"{med(key + '_s', which):.2f} ({med(key + '_cpu_s', which):.2f})"

        print(
            f"{e:<11} {pair('call', 0):>14} {pair('process', 0):>14} {med('compiles', 0):8.0f} "
            f"{pair('call', 1):>12} {pair('process', 1):>14} "
            f"{'yes' if runs[0][0]['numba_imported'] else 'no':>5} {med('cache_files', 0):11.0f} "
            f"{med('ready_s', 0):11.1f}  {runs[0][0]['answered_by']}",
            flush=True,
        )
    if args.kernels:
        print(
            "\nslowest compiles (cold, exclusive CPU seconds, median over runs), "
            f"top {args.kernels}"
        )
        for e in entries:
            names = {k for cold, _ in records[e] for k in cold["kernels"]}
            secs = {k: statistics.median(c["kernels"].get(k, 0.0) for c, _ in records[e])
                    for k in names}  # fmt: skip
            top = sorted(secs.items(), key=lambda kv: -kv[1])[: args.kernels]
            if top:
                print(f"  {e}: " + ", ".join(f"{k.removeprefix('graspforce.')} {v:.1f}"
                                             for k, v in top))  # fmt: skip
    if args.json:
        Path(args.json).write_text(json.dumps(records, indent=1))


if __name__ == "__main__":
    main()

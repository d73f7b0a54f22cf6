"""A grasp file of 10^5 contacts through ``graspforce solve`` and through the API.

Run:  python benchmarks/large_grasp.py [--contacts 60000 150000] [--feasible]

Issue 27, item 7: a 150 000-contact grasp file (12 MB of JSON, inside the 16 MiB limit) took
27-30 s and 1.1-1.2 GB before it answered "load outside range(G)".  The file here is the same
kind: hard contacts on the x axis, pinching in y (rank(G) = 5: no moment about the axis) and
a load with such a moment, so the answer is ``infeasible`` (exit 1).  ``--feasible`` adds a
load the contacts can hold (a full socp solve of that size: Clarabel's time, not the loader's).
The files are written to a temporary directory.

Rows: ``cli`` runs ``python -m graspforce solve FILE`` in a fresh process (wall time, its
user+sys CPU time, and its peak resident memory from resource.getrusage, interpreter start and
imports included); ``api`` times load_grasp_file + gf.solve in this process, untraced, then
repeats them under tracemalloc for the peak of Python/numpy memory (Clarabel's own
allocations are not traced).  The
machine's load average is printed: on a shared machine wall time is the CPU time times the
contention.  Figures, not tests.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

import numpy as np

import graspforce as gf
from graspforce.io.gripfile import load_grasp_file
from graspforce.solvers import clear_cache

ROOT = Path(__file__).resolve().parents[1]


def write_line_grasp(path: Path, n: int, feasible: bool) -> None:
    """n hard contacts at x in [-5, 5] cm on the x axis, normals alternating +y / -y."""
    x = np.round(np.linspace(-0.05, 0.05, n), 6)
    contacts = [
        {"position": [float(v), 0.0, 0.0], "normal": [0.0, 1.0 if i % 2 else -1.0, 0.0], "mu": 0.6}
        for i, v in enumerate(x)
    ]
    wrench = [0, 0, -1, 0, 0, 0] if feasible else [0, 0, -1, 1, 0, 0]  # [N, N m]
    path.write_text(json.dumps({"contacts": contacts, "wrench": wrench, "name": f"line {n}"}))


def cli_row(path: Path) -> dict:
    """``graspforce solve`` in a child process: its wall time, CPU time and peak RSS."""
    probe = (
        "import resource, sys\n"
        "from graspforce.cli import main\n"
        "code = main(['solve', sys.argv[1]])\n"
        "ru = resource.getrusage(resource.RUSAGE_SELF)\n"
        "print('RUSAGE', ru.ru_utime + ru.ru_stime, ru.ru_maxrss, file=sys.stderr)\n"
        "sys.exit(code)\n"
    )
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    t0 = time.perf_counter()
    r = subprocess.run([sys.executable, "-c", probe, str(path)], capture_output=True, text=True,
                       env=env, timeout=600)  # fmt: skip
    wall = time.perf_counter() - t0
    cpu, rss_kb = next(
        line.split()[1:] for line in r.stderr.splitlines() if line.startswith("RUSAGE")
    )
    status = next(
        (ln.split("status:")[1].strip() for ln in r.stdout.splitlines() if "status:" in ln), "?"
    )
    peak_mb = int(rss_kb) / 1024
    return {"wall_s": wall, "cpu_s": float(cpu), "peak_mb": peak_mb, "status": status}


def api_row(path: Path) -> dict:
    """load_grasp_file + gf.solve in this process: timed untraced, then traced once more for
    tracemalloc's peak (tracing slows the allocation-heavy JSON parse several times)."""
    t0, c0 = time.perf_counter(), time.process_time()
    gfile = load_grasp_file(path)
    t1 = time.perf_counter()
    sol = gf.solve(gfile.problem, gfile.wrench)
    t2, c2 = time.perf_counter(), time.process_time()
    del gfile
    clear_cache()
    tracemalloc.start()
    traced = load_grasp_file(path)
    gf.solve(traced.problem, traced.wrench)
    peak = tracemalloc.get_traced_memory()[1] / 2**20
    tracemalloc.stop()
    del traced
    clear_cache()
    return {"wall_s": t2 - t0, "cpu_s": c2 - c0, "peak_mb": peak, "load_s": t1 - t0,
            "solve_s": t2 - t1, "status": sol.status}  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--contacts", type=int, nargs="+", default=[60_000, 150_000])
    ap.add_argument("--feasible", action="store_true", help="also a load inside range(G)")
    args = ap.parse_args()
    print(f"load average: {' '.join(f'{v:.1f}' for v in os.getloadavg())} on {os.cpu_count()} CPUs")
    print(f"{'path':<4} {'load':<10} {'contacts':>8} {'MB file':>7} {'wall s':>7} {'cpu s':>6} "
          f"{'peak MB':>8} {'load s':>7} {'solve s':>7}  status")  # fmt: skip
    kinds = ["outside", "feasible"] if args.feasible else ["outside"]
    with tempfile.TemporaryDirectory() as d:
        for kind in kinds:
            for n in args.contacts:
                path = Path(d) / f"line_{kind}_{n}.json"
                write_line_grasp(path, n, feasible=kind == "feasible")
                size = path.stat().st_size / 1e6
                for name, row in (("cli", cli_row(path)), ("api", api_row(path))):
                    extra = (f"{row['load_s']:>7.2f} {row['solve_s']:>7.2f}" if name == "api"
                             else f"{'':>7} {'':>7}")  # fmt: skip
                    print(f"{name:<4} {kind:<10} {n:>8} {size:>7.1f} {row['wall_s']:>7.2f} "
                          f"{row['cpu_s']:>6.2f} {row['peak_mb']:>8.0f} {extra}  {row['status']}",
                          flush=True)  # fmt: skip
    ru = resource.getrusage(resource.RUSAGE_SELF)
    print(f"this process (api rows): max resident size {ru.ru_maxrss / 1024:.0f} MB")


if __name__ == "__main__":
    main()

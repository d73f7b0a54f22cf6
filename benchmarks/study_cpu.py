"""The full default study's CPU time, estimated in one process from a subset of its chunks.

Run:  python benchmarks/study_cpu.py [--directions 1,10]

Solves every (grasp, model, variant) chunk of the full default study (100 magnitudes each,
exactly as ``graspforce study`` does) for the given Table 2 directions, in this process, and
times each chunk by thread CPU time (time.thread_time: robust to a shared machine's
descheduling, unlike wall time).  Prints CPU ms per row per cell, the CPU seconds per method
scaled to all 18 directions, and the total: the study's wall time on W idle cores is about
total / W plus the set-up (scenarios once per run, printed) and the pool's start-up.  A
figure, not a test: nothing here asserts.
"""

from __future__ import annotations

import argparse
import os
import time
from dataclasses import replace

from graspforce.study.grid import N_DIRECTIONS, full_grid
from graspforce.study.run import build_chunks, solve_chunk


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--directions", default="1,10", help="Table 2 directions to run")
    args = ap.parse_args()
    dirs = [int(x) for x in args.directions.split(",")]
    grid = full_grid(directions=dirs)
    chunks = build_chunks(grid)
    print(f"load average {os.getloadavg()}, {len(chunks)} chunks, directions {dirs}")
    c0 = time.thread_time()
    seen = set()
    for c in chunks:  # the scenarios' set-up, once (not part of the per-row figures)
        if (c.grasp, c.model) not in seen:
            seen.add((c.grasp, c.model))
            solve_chunk(replace(c, magnitudes=()))
    print(f"set-up CPU (scenarios, once per process): {time.thread_time() - c0:.2f} s")
    cells: dict[tuple[str, str, str], list[float]] = {}
    for c in chunks:
        t0 = time.thread_time()
        n = len(solve_chunk(c)["solve_time"])
        e = cells.setdefault((c.grasp, c.model, c.variant.label), [0.0, 0])
        e[0] += time.thread_time() - t0
        e[1] += n
    scale = N_DIRECTIONS / len(dirs)
    total = sum(e[0] for e in cells.values())
    print(f"{'cell':<28}{'cpu ms/row':>11}")
    for key, (ct, n) in sorted(cells.items()):
        print(f"{' '.join(key):<28}{ct / n * 1e3:>11.3f}")
    by: dict[str, float] = {}
    for (_, _, v), (ct, _) in cells.items():
        by[v] = by.get(v, 0.0) + ct * scale
    order = sorted(by.items(), key=lambda kv: -kv[1])
    shares = ", ".join(f"{k} {v:.1f} ({v / (total * scale):.0%})" for k, v in order)
    print(f"CPU s per method, full study: {shares}")
    print(f"full default study: {total * scale:.1f} s CPU; / 2 workers = {total * scale / 2:.1f} s")
    print(f"load average {os.getloadavg()}")


if __name__ == "__main__":
    main()

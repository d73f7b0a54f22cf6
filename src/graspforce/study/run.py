"""Running a study grid: chunks of solves, executed in process, on processes or on Dask.

Work is cut into chunks of one (grasp, model, variant, direction) each, i.e. n_magnitudes
solves that share one set-up solver: large enough that scheduling costs stay small (the
full study has 648 chunks of 100 solves).  :func:`solve_chunk` is a top-level, picklable
function: it builds the scenario inside the worker (cached per worker thread, so the
expensive inverse kinematics and solver set-up run once per worker) and solves each load.

Independence: a row depends only on its own (grasp, model, variant, direction, magnitude,
seed), never on the solves that ran before it in the same worker.  The solvers are set up
once per problem and only the load data changes between solves (the methods guarantee that
no warm start or basis carries over).  No global random state is touched (every method is
deterministic; one that drew random numbers would own a seeded numpy Generator, never
reseed the global state per solve).  Rows come back in grid order whatever the executor, so equal
settings give equal rows (``solve_time`` aside).
"""

from __future__ import annotations

import contextlib
import functools
import importlib
import os
import platform
import sys
import tempfile
import threading
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from .. import __version__
from ..errors import GraspForceError, InputError
from ..io.atomic import ensure_writable_dir
from ..parallel import WARMUP_LABEL, check_workers, map_chunks
from .grid import (
    DEFAULT_MAGNITUDES,
    GRASPS,
    METHODS,
    MODELS,
    N_DIRECTIONS,
    SEGMENTS,
    StudyGrid,
    Variant,
)
from .rows import empty_columns, to_table, write_parquet
from .share import shared

__all__ = [
    "Chunk",
    "StudyResult",
    "build_chunks",
    "estimate_full_time",
    "load_provider",
    "run_study",
    "solve_chunk",
    "warm_up",
]

RESULTS_FILE = "results.parquet"


@dataclass(frozen=True)
class Chunk:
    """One unit of work: the magnitudes of one (grasp, model, variant, direction).

    ``magnitudes`` lists the indices into the ``n_magnitudes`` sweep to solve, in that
    order; the rows it returns are always sorted by magnitude index.
    """

    scenarios: str
    grasp: str
    model: str
    variant: Variant
    direction: int
    n_magnitudes: int
    seed: int
    study_id: str
    magnitudes: tuple[int, ...]
    #: a directory the local workers share their scenario set-up through (study/share.py)
    share_dir: str | None = None


# ------------------------------------------------------------------ worker-side caches
_local = threading.local()


def _cache() -> dict[Any, Any]:
    """This thread's cache (Dask may run several tasks in threads of one process: solvers
    are not thread-safe, so every thread gets its own scenarios and solvers)."""
    c = getattr(_local, "cache", None)
    if c is None:
        c = _local.cache = {}
    return c


def load_provider(path: str) -> Any:
    """The scenario provider named by an import path ``"pkg.module"`` or ``"pkg.mod:attr"``.

    It must offer ``paper_grasp(name, model)`` (with ``.problem`` and ``.weight``),
    ``loads(name, n)`` -> (18 n, 6) and ``directions()`` -> (18, 3).
    """
    key = ("provider", path)
    cache = _cache()
    if key in cache:
        return cache[key]
    mod_name, _, attr = path.partition(":")
    try:
        obj: Any = importlib.import_module(mod_name)
        for part in filter(None, attr.split(".")):
            obj = getattr(obj, part)
    except (ImportError, AttributeError) as e:
        raise InputError(f"cannot load the scenario provider {path!r}: {e}") from e
    for name in ("paper_grasp", "loads", "directions"):
        if not callable(getattr(obj, name, None)):
            raise InputError(f"scenario provider {path!r} has no {name}() function")
    cache[key] = obj
    return obj


def _setup(path: str, grasp: str, model: str, n: int, share_dir: str | None) -> tuple[Any, Any]:
    """(scenario, the provider's raw ``loads(grasp, n)``), cached per worker thread.

    With ``share_dir`` they are set up once for all local workers (study/share.py): the
    grasp's every contact model and its loads together, since they share the expensive
    geometry (inverse kinematics) that only the process that computed it holds.
    """
    key = ("setup", path, grasp, model, n)
    cache = _cache()
    if key not in cache:
        prov = load_provider(path)
        if share_dir is None:
            cache[key] = (prov.paper_grasp(grasp, model=model), prov.loads(grasp, n))
        else:
            models = (model, *(m for m in MODELS if m != model))
            built = shared(
                share_dir,
                ("setup", path, grasp, n),
                lambda: (
                    {m: prov.paper_grasp(grasp, model=m) for m in models},
                    prov.loads(grasp, n),
                ),
            )
            for m, sc in built[0].items():
                cache[("setup", path, grasp, m, n)] = (sc, built[1])
    return cache[key]


def _problem(path: str, grasp: str, model: str, n: int, share_dir: str | None = None) -> Any:
    """The scenario's problem.  Problems hold no solver state (``get_solver`` builds a new
    solver per chunk), so threads share it without a copy."""
    return _setup(path, grasp, model, n, share_dir)[0].problem


def _loads(
    path: str, grasp: str, model: str, n: int, share_dir: str | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """(18, n, 6) wrenches and (18, n) applied-force magnitudes [N] of the sweep.

    The provider's ``loads(name, n)`` rows are direction-major (row (d-1) n + k is direction
    d, magnitude k).  The magnitude is |f_applied| with f_applied = g[:3] - weight[:3]; its
    direction is checked against Table 2's so a different ordering is caught, not misread.
    """
    key = ("loads", path, grasp, model, n)
    cache = _cache()
    if key in cache:
        return cache[key]
    prov = load_provider(path)
    sc, raw = _setup(path, grasp, model, n, share_dir)
    W = np.asarray(raw, dtype=float)
    if W.shape != (N_DIRECTIONS * n, 6):
        raise InputError(
            f"scenario provider loads({grasp!r}, {n}) returned shape {W.shape}, "
            f"expected ({N_DIRECTIONS * n}, 6)"
        )
    W = W.reshape(N_DIRECTIONS, n, 6)
    applied = W[:, :, :3] - np.asarray(sc.weight, dtype=float)[:3]
    mags = np.linalg.norm(applied, axis=2)
    dirs = np.asarray(prov.directions(), dtype=float)
    nz = mags > 1e-12
    cos = np.einsum("dkj,dj->dk", applied, dirs) / np.where(nz, mags, 1.0)
    if np.any(nz & (cos < 1 - 1e-6)):
        raise InputError(
            f"scenario provider loads({grasp!r}, {n}) is not direction-major along Table 2's "
            "directions (row (d-1) n + k must be weight + magnitude_k * direction_d)"
        )
    cache[key] = (W, mags)
    return W, mags


def solve_chunk(chunk: Chunk) -> dict[str, list[Any]]:
    """Solve every load of ``chunk``; returns one column dict (see :mod:`.rows`)."""
    from ..solvers import get_solver

    share = chunk.share_dir
    W, mags = _loads(chunk.scenarios, chunk.grasp, chunk.model, chunk.n_magnitudes, share)
    problem = _problem(chunk.scenarios, chunk.grasp, chunk.model, chunk.n_magnitudes, share)
    v = chunk.variant
    solver = get_solver(problem, v.method, **v.options)
    d = chunk.direction
    found_rows: dict[int, dict[str, Any]] = {}
    for k in chunk.magnitudes:
        g = W[d - 1, k]
        row: dict[str, Any] = {
            "study_id": chunk.study_id,
            "seed": chunk.seed,
            "graspforce_version": __version__,
            "grasp": chunk.grasp,
            "model": chunk.model,
            "method": v.method,
            "segments": v.segments,
            "variant": v.label,
            "direction": d,
            "magnitude_index": int(k),
            "magnitude": float(mags[d - 1, k]),
            "wrench": np.asarray(g, dtype=float).tolist(),
            "n_contacts": int(problem.n_contacts),
        }
        try:
            sol = solver.solve(g)
        except GraspForceError as e:  # a backend failure on this load: a row, not a crash
            nan = float("nan")
            row.update(
                found=False,
                status="numerical_error",
                reason=f"{type(e).__name__}: {e}",
                solve_time=nan,
                iterations=0,
                objective=nan,
                forces=[nan] * int(problem.n_vars),
                total_normal_force=nan,
                equilibrium_error=nan,
                equilibrium_relative=nan,
                cone_margin=nan,
                torque_violation=nan,
                normal_violation=nan,
            )
        else:
            r = sol.residuals()
            row.update(
                found=bool(sol.found),
                status=sol.status,
                reason=str(sol.info.get("reason", "")),
                solve_time=float(sol.solve_time),
                iterations=int(sol.iterations),
                objective=float(sol.objective),
                forces=np.asarray(sol.lam, dtype=float).tolist(),
                total_normal_force=float(np.sum(sol.normal_forces)),
                equilibrium_error=r["equilibrium"],
                equilibrium_relative=r["equilibrium_relative"],
                cone_margin=r["cone_margin"],
                torque_violation=r["torque_violation"],
                normal_violation=r["normal_violation"],
            )
        found_rows[int(k)] = row
    cols = empty_columns()
    for k in sorted(found_rows):
        for c, val in found_rows[k].items():
            cols[c].append(val)
    return cols


def warm_up(variants: tuple[Variant, ...], setups: tuple[tuple[Any, ...], ...] = ()) -> float:
    """Set up and run every method variant once on a small grasp, and set up the study's
    scenarios ``setups`` ((provider, grasp, model, n_magnitudes, share_dir) each: inverse
    kinematics and loads, cached for this thread's chunks); returns the seconds taken.

    Each study worker runs this before its first chunk (:meth:`graspforce.parallel.Executor.map`'s
    ``warmup``): a method that numba compiles on first use (``nonlinear``'s interior-point
    loop: ~70 s after an install, then a cache load) compiles here, under the progress bar's
    "compiling" phase, instead of inside a chunk whose time the bar's estimate would
    extrapolate.  Two hard contacts and one soft one (the types every grasp uses), a torque
    row, a load it holds.  The methods' own one-line compile notices are silenced (the bar
    says it).  A failure here is left to the chunks, which report it as rows.  Local workers
    share their set-ups (study/share.py: one builds a grasp, the others wait for it and load
    it), so each starts at another place of the list (its pid decides): they build
    different grasps at the same time.
    """
    import io

    from ..compiling import forced
    from ..core.contact import Contact
    from ..core.grasp import Grasp
    from ..core.problem import ForceProblem
    from ..solvers import get_solver

    start = time.perf_counter()
    contacts = [
        Contact([0.0, -0.02, 0.0], [0.0, 1.0, 0.0], mu=0.8),
        Contact([0.0, 0.02, 0.0], [0.0, -1.0, 0.0], mu=0.8, model="soft", torsion=0.005),
        Contact([0.02, 0.0, 0.0], [-1.0, 0.0, 0.0], mu=0.8),
    ]
    jac = np.eye(10)[:, :3]
    problem = ForceProblem(
        Grasp(contacts), jacobian=jac, torque_lower=-5 * np.ones(3), torque_upper=5 * np.ones(3)
    )
    # compile here, waiting (not in the background, graspforce.compiling): the study's rows
    # time every method, so a kernel must run compiled from the first chunk on
    with contextlib.redirect_stderr(io.StringIO()), forced("sync"):
        for v in variants:
            with contextlib.suppress(GraspForceError):
                get_solver(problem, v.method, **v.options).solve([0, 0, -1.0, 0, 0, 0])
    first = os.getpid() % len(setups) if setups else 0
    for setup in setups[first:] + setups[:first]:
        with contextlib.suppress(GraspForceError):
            _loads(*setup)
    return time.perf_counter() - start


# ------------------------------------------------------------------ driver
def build_chunks(grid: StudyGrid) -> list[Chunk]:
    """The grid's chunks in grid order (grasp, model, variant, direction)."""
    sid = grid.study_id()
    out = []
    for g in grid.grasps:
        dirs, mags = grid.loads_of(g)
        out += [
            Chunk(grid.scenarios, g, m, v, d, grid.n_magnitudes, grid.seed, sid, mags)
            for m in grid.models
            for v in grid.variants()
            for d in dirs
        ]
    return out


def _cost(c: Chunk) -> float:
    """A rough relative cost, to start the heaviest chunks first (better load balance)."""
    # measured mean solve times, relative (the compiled interior-point nonlinear: ~5-10x socp)
    size = {"tip": 1.0, "tripod": 1.5, "cylinder": 4.0}.get(c.grasp, 1.0)
    method = {"nonlinear": 8.0, "lmi": 3.0}.get(c.variant.method, 1.0)
    scale = len(c.magnitudes) * (2.0 if c.model == "soft" else 1.0)
    return size * method * scale * (1 + c.variant.segments / 10)


def _share_dir(local: bool) -> Any:
    """A temporary directory for the local workers' shared set-up, or None (Dask workers
    may be on other machines; one process needs none; no writable temporary directory)."""
    if local:
        try:
            return tempfile.TemporaryDirectory(prefix="graspforce-study-")
        except OSError:
            pass
    return contextlib.nullcontext(None)


def _schedule(work: list[Chunk]) -> list[int]:
    """The order to submit chunks in: heaviest first (load balance), except that each
    grasp's heaviest chunk goes first, so the workers start on different grasps and set
    them up in parallel (a worker that needs a grasp another is setting up waits for it:
    study/share.py).  Results are put back in grid order whatever the order."""
    perm = sorted(range(len(work)), key=lambda i: -_cost(work[i]))
    first: dict[str, int] = {}
    for i in perm:
        first.setdefault(work[i].grasp, i)
    lead = set(first.values())
    return list(first.values()) + [i for i in perm if i not in lead]


@dataclass
class StudyResult:
    """What :func:`run_study` produced: the rows, where they went, and how long it took."""

    table: Any  # pyarrow.Table
    path: Path | None
    wall_time: float
    workers: int
    executor: str
    metadata: dict[str, Any] = field(default_factory=dict)

    @property
    def n_rows(self) -> int:
        return int(self.table.num_rows)

    @property
    def rows_per_second(self) -> float:
        return self.n_rows / self.wall_time if self.wall_time > 0 else float("inf")

    def to_pandas(self):
        return self.table.to_pandas()


def estimate_full_time(table: Any, wall_time: float, workers: int) -> dict[str, float]:
    """Estimate the full default study's wall time [s] from a (partial) run's rows.

    For every (grasp, model, variant) cell present, the mean solve time t_c [s] is scaled to
    the full study's 18 x 100 solves; the run's overhead factor
    phi = wall_time * workers / sum(solve_time) (set-up, residuals, Python, scheduling)
    carries over:  T_full ~= phi * sum_c 1800 t_c / workers.  Cells not in the run are not
    counted (``cells`` says how many were).
    """
    df = table.select(["grasp", "model", "variant", "solve_time"]).to_pandas()
    t = df["solve_time"].fillna(0.0)
    total = float(t.sum())
    if total <= 0 or wall_time <= 0:
        return {"seconds": float("nan"), "overhead": float("nan"), "cells": 0}
    phi = wall_time * workers / total
    means = df.assign(solve_time=t).groupby(["grasp", "model", "variant"])["solve_time"].mean()
    full = float(means.sum()) * N_DIRECTIONS * DEFAULT_MAGNITUDES
    return {"seconds": phi * full / workers, "overhead": phi, "cells": len(means)}


def run_study(
    grid: StudyGrid,
    out: str | Path | None = None,
    *,
    workers: int = 1,
    scheduler: str | None = None,
    progress: bool = True,
    chunks: list[Chunk] | None = None,
    scheduler_timeout: float = 10.0,
) -> StudyResult:
    """Solve every load of ``grid`` and (when ``out`` is a directory) write
    ``out/results.parquet`` atomically.

    ``workers`` local processes (1 = in this process) or a Dask ``scheduler`` address
    (``scheduler_timeout`` [s] bounds the wait for it to answer).
    The output directory is checked for writability and the scenario provider is imported
    before any solve, so bad input fails fast and leaves no file behind.
    """
    if not isinstance(grid, StudyGrid):
        raise InputError(f"grid must be a StudyGrid, got {type(grid).__name__}")
    if scheduler is not None:
        if not isinstance(scheduler, str) or "://" not in scheduler:
            raise InputError(
                f"scheduler must be an address like tcp://host:8786, got {scheduler!r}"
            )
        executor, n_workers = f"dask {scheduler}", 0
    else:
        n_workers = check_workers(workers)
        executor = "in-process" if n_workers == 1 else f"{n_workers} local processes"
    out_dir = ensure_writable_dir(out) if out is not None else None
    load_provider(grid.scenarios)
    work = build_chunks(grid) if chunks is None else list(chunks)
    perm = _schedule(work)
    load_start = _load_average()
    t0 = time.perf_counter()
    variants = tuple({c.variant: None for c in work})  # once each, in grid order
    with _share_dir(scheduler is None and n_workers > 1) as share:
        # local processes set each grasp up once between them (study/share.py)
        todo = [replace(work[i], share_dir=share) for i in perm]
        # Dask workers may be on other machines, each would build every grasp: they set up
        # in their chunks
        setups = () if scheduler is not None else tuple(
            {(c.scenarios, c.grasp, c.model, c.n_magnitudes, share): None for c in work}
        )  # fmt: skip
        label = WARMUP_LABEL + (", setting up the grasps" if setups else "")
        parts_perm = map_chunks(
            solve_chunk,
            todo,
            workers=max(n_workers, 1),
            scheduler=scheduler,
            desc="study",
            progress=progress,
            timeout=scheduler_timeout,
            weights=[_cost(work[i]) for i in perm],  # the bar's time estimate follows the cost
            warmup=functools.partial(warm_up, variants, setups),
            warmup_label=label,
        )
    wall = time.perf_counter() - t0
    parts: list[Any] = [None] * len(work)
    for j, i in enumerate(perm):
        parts[i] = parts_perm[j]
    if scheduler is not None:
        n_workers = _dask_workers(scheduler)
    meta = {
        "settings": grid.settings(),
        "study_id": grid.study_id(),
        "wall_time_s": wall,
        "executor": executor,
        "workers": n_workers,
        "host": platform.node(),
        "python": sys.version.split()[0],
        "graspforce_version": __version__,
        "started_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime(time.time() - wall)),
    }
    table = to_table(parts)
    meta["rows"] = table.num_rows
    meta["solve_time_by_variant_s"] = solve_time_by_variant(table)
    meta["load_average"] = {"start": load_start, "end": _load_average()}
    meta["rows_per_second"] = table.num_rows / wall if wall > 0 else None
    meta["estimate_full"] = estimate_full_time(table, wall, max(n_workers, 1))
    table = to_table(parts, meta)
    path = write_parquet(table, out_dir / RESULTS_FILE) if out_dir is not None else None
    return StudyResult(table, path, wall, max(n_workers, 1), executor, meta)


def _load_average() -> list[float] | None:
    """The machine's 1, 5 and 15 minute load averages (None where the OS has none): a
    timing on a shared machine means little without it."""
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except (OSError, AttributeError):
        return None


def solve_time_by_variant(table: Any) -> dict[str, float]:
    """Total ``solve_time`` [s] per method variant over the rows (summed over workers),
    largest first."""
    df = table.select(["variant", "solve_time"]).to_pandas()
    sums = df.groupby("variant")["solve_time"].sum().sort_values(ascending=False)
    return {str(k): float(v) for k, v in sums.items()}


def _dask_workers(scheduler: str) -> int:
    """Number of threads the Dask cluster had (for the time estimate); 1 if unknown."""
    try:
        from distributed import Client

        with Client(scheduler, timeout=5, set_as_default=False) as c:
            return max(1, sum(c.nthreads().values()))
    except Exception:  # only informative: never fail a finished study over it
        return 1


#: A run smaller than this share of the full study prints no estimate of the full study.
MIN_ESTIMATE_SHARE = 0.25


def summary(result: StudyResult) -> str:
    """The benchmark lines printed at the end of every study run."""
    est = result.metadata.get("estimate_full", {})
    lines = [
        f"study: {result.n_rows} rows in {result.wall_time:.1f} s wall "
        f"({result.rows_per_second:.1f} rows/s, {result.executor})",
    ]
    by_variant = result.metadata.get("solve_time_by_variant_s") or {}
    total = sum(by_variant.values())
    if total > 0:
        lines.append(
            f"solve time by method ({total:.1f} s summed over workers): "
            + ", ".join(f"{k} {v:.1f} s ({v / total:.0%})" for k, v in by_variant.items())
        )
    load = (result.metadata.get("load_average") or {}).get("start")
    if load:
        lines.append("machine load average at the start (1/5/15 min): " + " ".join(map(str, load)))
    if result.path is not None:
        lines.append(f"rows written to {result.path}")
    secs = est.get("seconds", float("nan"))
    n_variants = len(METHODS) - 1 + len(SEGMENTS)
    n_full = len(GRASPS) * len(MODELS) * n_variants * N_DIRECTIONS * DEFAULT_MAGNITUDES
    if secs == secs and result.n_rows < MIN_ESTIMATE_SHARE * n_full:
        # a small run's loads are not the full sweep's (the quick preset takes 2 of the 100
        # magnitudes), and its fixed set-up cost is scaled up with it: extrapolating gave
        # 7-29 min for a study that takes ~2.5 min on 2 workers. Say so instead of guessing.
        lines.append(
            f"full default study ({n_full} solves): not estimated from {result.n_rows} solves "
            f"(fewer than {MIN_ESTIMATE_SHARE:.0%} of it); README.md gives its measured time"
        )
    elif secs == secs:  # not NaN
        cells = int(est["cells"])
        n_variants = len(METHODS) - 1 + len(SEGMENTS)
        full = len(GRASPS) * len(MODELS) * n_variants
        missing = (
            ""
            if cells >= full
            else f"; only {cells} of its {full} (grasp, model, variant) cells were run, "
            "the others are not counted"
        )
        lines.append(
            f"estimated full default study ({len(GRASPS)} grasps x {len(MODELS)} models x "
            f"{n_variants} variants x {N_DIRECTIONS} x {DEFAULT_MAGNITUDES} = "
            f"{full * N_DIRECTIONS * DEFAULT_MAGNITUDES} solves) on {result.workers} "
            f"worker(s): at most ~{secs / 60:.1f} min "
            f"(from this run's mean solve time per cell, overhead factor "
            f"{est['overhead']:.2f}{missing})"
        )
    return "\n".join(lines)

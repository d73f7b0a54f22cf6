"""Running independent chunks of work: in process, on local worker processes, or on Dask.

Studies and Monte Carlo runs are embarrassingly parallel.  They cut their work into chunks
(each large enough that scheduling costs stay small), and an :class:`Executor` runs a
top-level, picklable function on every chunk, returning the results in chunk order, so the
result never depends on which executor ran it or in which order chunks finished.

- ``workers=1`` (default): in this process.
- ``workers=N > 1``: N local processes (``concurrent.futures``, "spawn" start method, so no
  solver state or thread is inherited from the parent; each worker uses one BLAS thread).
- ``scheduler="tcp://host:port"``: a running Dask distributed scheduler (extra ``dask``).

An :class:`Executor` used as a context manager keeps its pool (or Dask client) for several
rounds of :meth:`Executor.map` (a sequential Monte Carlo stopping rule); :func:`map_chunks`
is the one-round shorthand.

A ``warmup`` callable runs once in every worker process before its first chunk: numba
compiles a kernel on its first use after an install (a minute or more), and a first chunk
that paid for it made the progress bar's time estimate hours long (``study --quick`` sat at
"1 %" with an estimate of 2.5 h).  Local workers run it as their pool initializer, so no
worker can take a chunk before it; the bar shows it as its own phase ("compiling", workers
ready out of n) and its time estimate starts when every worker is ready.
"""

from __future__ import annotations

import os
import threading
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from typing import Any, TypeVar

from .core.checks import check_int
from .errors import InputError

__all__ = ["Executor", "check_workers", "map_chunks"]

C = TypeVar("C")
R = TypeVar("R")


def check_workers(workers: object) -> int:
    """A worker count >= 1 (``0`` or ``None`` means all cores)."""
    if workers in (None, 0):
        return os.cpu_count() or 1
    return check_int("workers", workers, 1)


def _progress(total: float, desc: str | None, enabled: bool, weighted: bool = False):
    """A progress bar over ``total`` chunks, or over their summed weights (``weighted``: the
    bar and its time estimate then follow the expected work done, not the chunk count; with
    the heaviest chunks first a chunk count overestimates the remaining time many times)."""
    from tqdm.auto import tqdm

    if weighted:
        fmt = "{desc}: {percentage:3.0f}% of the expected work|{bar}| [{elapsed}<{remaining}]"
        return tqdm(total=total, desc=desc, bar_format=fmt, disable=not enabled, leave=False)
    return tqdm(total=total, desc=desc, unit="chunk", disable=not enabled, leave=False)


def _weights(weights: Sequence[float] | None, n: int) -> list[float]:
    if weights is None:
        return [1.0] * n
    w = [float(x) for x in weights]
    if len(w) != n or not all(x >= 0 for x in w):
        raise InputError(f"weights must be {n} numbers >= 0, one per chunk")
    return w


#: the progress line while the workers warm up (numba compiles, or loads its on-disk cache)
WARMUP_FORMAT = "{desc}: {n}/{total} workers ready [{elapsed}]"


#: what the warm-up phase says it does, unless the caller says better
WARMUP_LABEL = "compiling (numba; cached after the first run)"


def _warmup_bar(total: int, desc: str | None, enabled: bool, label: str = WARMUP_LABEL):
    from tqdm.auto import tqdm

    return tqdm(total=total, desc=f"{desc or 'work'}: {label}", bar_format=WARMUP_FORMAT,
                disable=not enabled, leave=False)  # fmt: skip


@contextmanager
def _ticking(bar, every: float = 1.0) -> Iterator[None]:
    """Redraw ``bar`` every ``every`` seconds meanwhile, so that its elapsed time runs while
    nothing finishes (a compile of a minute)."""
    stop = threading.Event()

    def tick() -> None:
        while not stop.wait(every):
            bar.refresh()

    thread = threading.Thread(target=tick, daemon=True)
    thread.start()
    try:
        yield
    finally:
        stop.set()
        thread.join()


def _run_warmup(warmup: Callable[[], Any] | None) -> None:
    """``warmup()``, its failures ignored: it only moves work ahead (a compile), and the
    chunks meet and report any real error themselves."""
    if warmup is not None:
        try:
            warmup()
        except Exception:  # never break a pool over a warm-up
            pass


def _worker_init(warmup: Callable[[], Any] | None = None, ready: Any = None) -> None:
    """A local worker's start: one BLAS thread, the warm-up, then its pid on ``ready``."""
    from .threads import limit_blas_threads

    limit_blas_threads(1)
    _run_warmup(warmup)
    if ready is not None:
        ready.put(os.getpid())


class Executor:
    """Where chunks run: this process, ``workers`` local processes, or a Dask ``scheduler``.

    ``timeout`` [s] bounds the wait for a Dask scheduler to answer.  ``warmup``: a picklable
    callable without arguments every worker runs once before its first chunk (module
    docstring); ``warmup_label`` says on the bar what it does.  Use as a context manager to
    keep the pool or client across rounds; without one, each :meth:`map` starts and stops
    its own.
    """

    def __init__(
        self,
        workers: int = 1,
        scheduler: str | None = None,
        timeout: float = 10.0,
        warmup: Callable[[], Any] | None = None,
        warmup_label: str = WARMUP_LABEL,
    ) -> None:
        self.scheduler = scheduler
        self.workers = 1 if scheduler is not None else check_workers(workers)
        self.timeout = timeout
        self.warmup = warmup
        self.warmup_label = warmup_label
        self._pool: Any = None
        self._ready: Any = None  # the pool's queue of "warmed up" pids
        self._n_ready = 0  # how many of the kept pool's workers have said so
        self._client: Any = None
        self._warmed = False  # this process (in-process runs) or the Dask workers

    @property
    def description(self) -> str:
        if self.scheduler is not None:
            return f"Dask scheduler {self.scheduler}"
        if self.workers == 1:
            return "in process"
        return f"{self.workers} local processes"

    def __enter__(self) -> Executor:
        if self.scheduler is not None:
            self._client = self._connect()
        elif self.workers > 1:
            self._pool, self._ready = self._start_pool(self.workers, self.warmup)
        return self

    def __exit__(self, *exc: object) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = self._ready = None
            self._n_ready = 0
        if self._client is not None:
            self._client.close()
            self._client = None

    @staticmethod
    def _start_pool(workers: int, warmup: Callable[[], Any] | None = None):
        """A pool of ``workers`` spawned processes and the queue their warm-ups report on."""
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor

        ctx = mp.get_context("spawn")
        ready = ctx.Queue() if warmup is not None else None
        pool = ProcessPoolExecutor(
            max_workers=workers, mp_context=ctx, initializer=_worker_init,
            initargs=(warmup, ready),
        )  # fmt: skip
        return pool, ready

    def _connect(self):
        try:
            from distributed import Client
        except ImportError as e:
            raise InputError(
                "--scheduler needs Dask distributed: pip install 'graspforce[dask]'"
            ) from e
        try:
            return Client(self.scheduler, timeout=self.timeout, set_as_default=False)
        except (OSError, TimeoutError) as e:
            raise InputError(f"cannot reach the Dask scheduler at {self.scheduler!r}: {e}") from e

    def map(
        self,
        fn: Callable[[C], R],
        chunks: Sequence[C],
        *,
        desc: str | None = None,
        progress: bool = True,
        weights: Sequence[float] | None = None,
    ) -> list[R]:
        """``[fn(c) for c in chunks]``, computed here, in chunk order. ``weights``: the
        expected relative cost of each chunk, for the progress bar and its time estimate
        (made when the chunks start, after the warm-up)."""
        chunks = list(chunks)
        w = _weights(weights, len(chunks))

        def bar():
            return _progress(sum(w) if weights is not None else len(chunks), desc, progress,
                             weighted=weights is not None)  # fmt: skip

        if self.scheduler is not None:
            if self._client is not None:
                return self._map_dask(self._client, fn, chunks, bar, w, desc, progress)
            with self:
                return self._map_dask(self._client, fn, chunks, bar, w, desc, progress)
        if self.workers == 1 or len(chunks) <= 1:
            self._warm_here(desc, progress)
            out = []
            with bar() as b:
                for c, wc in zip(chunks, w):
                    out.append(fn(c))
                    b.update(wc)
            return out
        if self._pool is not None:
            return self._map_pool(
                self._pool, self._ready, self.workers, fn, chunks, bar, w, desc, progress
            )
        n = min(self.workers, len(chunks))
        pool, ready = self._start_pool(n, self.warmup)
        try:
            with pool:
                return self._map_pool(pool, ready, n, fn, chunks, bar, w, desc, progress)
        finally:
            self._n_ready = 0  # this pool's workers are gone

    def _warm_here(self, desc: str | None, progress: bool) -> None:
        """The warm-up in this process, once per executor, under the "compiling" bar."""
        if self.warmup is None or self._warmed:
            return
        with _warmup_bar(1, desc, progress, self.warmup_label) as b, _ticking(b):
            _run_warmup(self.warmup)
            b.update(1)
            b.refresh()  # "1/1 ready" is drawn, however fast (update redraws at most every 0.1 s)
        self._warmed = True

    def _wait_ready(self, ready, n: int, futures, desc: str | None, progress: bool) -> None:
        """Under the "compiling" bar, until ``n`` workers have warmed up (each puts its pid on
        ``ready`` once; submitting the chunks spawns them), or every chunk is done, or one
        has failed (a broken pool: its error is raised when the results are collected)."""
        import queue

        if self._n_ready >= n:
            return  # a kept pool's workers warmed up in an earlier round
        with _warmup_bar(n, desc, progress, self.warmup_label) as b, _ticking(b):
            b.update(self._n_ready)
            while self._n_ready < n:
                try:
                    ready.get(timeout=0.5)
                except queue.Empty:
                    if all(f.done() for f in futures) or any(
                        f.done() and f.exception() is not None for f in futures
                    ):
                        return
                    continue
                self._n_ready += 1
                b.update(1)
                b.refresh()

    def _map_pool(self, pool, ready, n, fn, chunks, bar, w, desc, progress) -> list[Any]:
        """The chunks on ``pool`` (``n`` workers), the warm-up phase first (``ready``)."""
        from concurrent.futures import as_completed

        results: list[Any] = [None] * len(chunks)
        futures = {pool.submit(fn, c): i for i, c in enumerate(chunks)}
        if ready is not None:
            # the pool spawns one worker per chunk submitted, up to its size
            self._wait_ready(ready, min(n, len(chunks)), futures, desc, progress)
        with bar() as b:
            for fut in as_completed(futures):
                results[futures[fut]] = fut.result()
                b.update(w[futures[fut]])
        return results

    def _map_dask(self, client, fn, chunks, bar, w, desc, progress) -> list[Any]:
        from distributed import as_completed

        if self.warmup is not None and not self._warmed:
            # client.run: once in every worker process the cluster has now
            n = max(1, len(client.scheduler_info().get("workers", {})))
            with _warmup_bar(n, desc, progress, self.warmup_label) as b, _ticking(b):
                client.run(_run_warmup, self.warmup)
                b.update(n)
                b.refresh()
            self._warmed = True
        results: list[Any] = [None] * len(chunks)
        with bar() as b:
            futures = client.map(fn, chunks, pure=False)
            index = {f.key: i for i, f in enumerate(futures)}
            # the client is not the default one: tell as_completed which loop to use
            for fut in as_completed(futures, loop=client.loop):
                results[index[fut.key]] = fut.result()
                b.update(w[index[fut.key]])
        return results


def map_chunks(
    fn: Callable[[C], R],
    chunks: Sequence[C],
    *,
    workers: int = 1,
    scheduler: str | None = None,
    desc: str | None = None,
    progress: bool = True,
    timeout: float = 10.0,
    weights: Sequence[float] | None = None,
    warmup: Callable[[], Any] | None = None,
    warmup_label: str = WARMUP_LABEL,
) -> list[R]:
    """One round: ``[fn(c) for c in chunks]`` on a fresh :class:`Executor`, in chunk order
    (``weights``: see :meth:`Executor.map`; ``warmup``, ``warmup_label``: see
    :class:`Executor`)."""
    return Executor(workers, scheduler, timeout, warmup, warmup_label).map(
        fn, chunks, desc=desc, progress=progress, weights=weights
    )

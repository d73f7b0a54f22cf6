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
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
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


def _worker_init() -> None:
    from .threads import limit_blas_threads

    limit_blas_threads(1)


class Executor:
    """Where chunks run: this process, ``workers`` local processes, or a Dask ``scheduler``.

    ``timeout`` [s] bounds the wait for a Dask scheduler to answer.  Use as a context
    manager to keep the pool or client across rounds; without one, each :meth:`map` starts
    and stops its own.
    """

    def __init__(
        self, workers: int = 1, scheduler: str | None = None, timeout: float = 10.0
    ) -> None:
        self.scheduler = scheduler
        self.workers = 1 if scheduler is not None else check_workers(workers)
        self.timeout = timeout
        self._pool: Any = None
        self._client: Any = None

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
            self._pool = self._start_pool(self.workers)
        return self

    def __exit__(self, *exc: object) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None
        if self._client is not None:
            self._client.close()
            self._client = None

    @staticmethod
    def _start_pool(workers: int):
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor

        ctx = mp.get_context("spawn")
        return ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=_worker_init)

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
        expected relative cost of each chunk, for the progress bar and its time estimate."""
        chunks = list(chunks)
        w = _weights(weights, len(chunks))
        bar = _progress(sum(w) if weights is not None else len(chunks), desc, progress,
                        weighted=weights is not None)  # fmt: skip
        with bar:
            if self.scheduler is not None:
                if self._client is not None:
                    return self._map_dask(self._client, fn, chunks, bar, w)
                with self:
                    return self._map_dask(self._client, fn, chunks, bar, w)
            if self.workers == 1 or len(chunks) <= 1:
                out = []
                for c, wc in zip(chunks, w):
                    out.append(fn(c))
                    bar.update(wc)
                return out
            if self._pool is not None:
                return self._map_pool(self._pool, fn, chunks, bar, w)
            with self._start_pool(min(self.workers, len(chunks))) as pool:
                return self._map_pool(pool, fn, chunks, bar, w)

    @staticmethod
    def _map_pool(pool, fn, chunks, bar, w) -> list[Any]:
        from concurrent.futures import as_completed

        results: list[Any] = [None] * len(chunks)
        futures = {pool.submit(fn, c): i for i, c in enumerate(chunks)}
        for fut in as_completed(futures):
            results[futures[fut]] = fut.result()
            bar.update(w[futures[fut]])
        return results

    @staticmethod
    def _map_dask(client, fn, chunks, bar, w) -> list[Any]:
        from distributed import as_completed

        futures = client.map(fn, chunks, pure=False)
        index = {f.key: i for i, f in enumerate(futures)}
        results: list[Any] = [None] * len(chunks)
        # the client is not the default one: tell as_completed which loop to use
        for fut in as_completed(futures, loop=client.loop):
            results[index[fut.key]] = fut.result()
            bar.update(w[index[fut.key]])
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
) -> list[R]:
    """One round: ``[fn(c) for c in chunks]`` on a fresh :class:`Executor`, in chunk order
    (``weights``: see :meth:`Executor.map`)."""
    return Executor(workers, scheduler, timeout).map(
        fn, chunks, desc=desc, progress=progress, weights=weights
    )

"""First use without waiting on numba: compile in a background process, answer now.

numba compiles graspforce's kernels on their first call after an install (a minute or more
of CPU for the real-time kernel, see docs/performance.md) and keeps the machine code in its
on-disk cache, from which every later process loads it in about a second.  A
:class:`Target` is one such set of compiled functions.  When a compiled path is first
needed and the cache does not hold it yet (:mod:`graspforce.numba_cache`), ``ready()``
says False and starts ONE detached process (``python -m graspforce.compiling ...``) that
compiles it into the cache; the caller answers now another way (the real-time paths with
``socp``, which has the same optimum; ``nonlinear`` with the same loop interpreted) and
asks again: every :data:`CHECK_EVERY` seconds at most, it looks whether that process has
finished, and once the cache holds the kernel it says True and the caller loads it.

The process that starts the compile takes an exclusive lock (``graspforce-<target>.lock``
next to numba's cache files) that the background process inherits and holds until it ends,
so concurrent processes start at most one compile per target, and
it runs in its own session, so it survives the exit of the process that started it (the
next run is then warm).  Its output goes to ``graspforce-<target>.log`` in the same folder.

``GRASPFORCE_COMPILE`` chooses the behaviour:

- ``background`` (default): as above.
- ``sync``: compile in the calling process, waiting for it (the behaviour before this
  module; the test suite uses it so that its results do not depend on timing).
- ``off``: never start a process; answer the other way until the cache holds the kernel
  (e.g. after ``graspforce warmup``, which always compiles in its own process).

When the cache cannot be asked (an unexpected numba, no disk cache, no ``fcntl`` locks) or
a background compile ended without filling the cache, ``ready()`` says True: the caller
compiles in-process as before, so nothing is ever answered wrongly, only slowly.
"""

from __future__ import annotations

import importlib
import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

from . import numba_cache
from .errors import InputError

__all__ = ["ENV", "MODES", "Target", "forced", "mode"]

ENV = "GRASPFORCE_COMPILE"
MODES = ("background", "sync", "off")
#: seconds between two looks at a running background compile (a look costs ~20 us)
CHECK_EVERY = 0.5
_override: list[str] = []


def mode() -> str:
    """The compile mode: :func:`forced`'s, else ``GRASPFORCE_COMPILE``, else "background"."""
    if _override:
        return _override[-1]
    value = os.environ.get(ENV, "").strip().lower() or "background"
    if value not in MODES:
        raise InputError(f"{ENV}={os.environ[ENV]!r} is not a compile mode; use one of "
                         f"{', '.join(MODES)}")  # fmt: skip
    return value


@contextmanager
def forced(value: str) -> Iterator[None]:
    """Within the block, :func:`mode` is ``value`` (``graspforce warmup`` compiles "sync")."""
    if value not in MODES:
        raise InputError(f"compile mode {value!r}; use one of {', '.join(MODES)}")
    _override.append(value)
    try:
        yield
    finally:
        _override.pop()


def _flock(fd: int) -> bool:
    """Try to take the exclusive lock on ``fd`` without waiting (True: taken)."""
    import fcntl

    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        return False
    return True


def _holder(lock: str) -> int | None:
    """The pid of the process compiling under ``lock`` (-1 if it wrote none yet), or None."""
    fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        if _flock(fd):
            return None  # free (closing the file releases the lock)
        text = os.pread(fd, 32, 0).decode(errors="replace").strip()
        return int(text) if text.isdigit() else -1
    finally:
        os.close(fd)


class Target:
    """One set of compiled functions and how to compile them (module docstring).

    ``dispatchers``: returns the numba dispatchers whose cache entries must all exist (the
    entry points Python calls; their compiled callees are linked into them).  ``warm``:
    ``"module:function"``, a function that compiles them all when called in "sync" mode.
    """

    def __init__(self, name: str, describe: str, dispatchers: Callable[[], tuple], warm: str):
        self.name, self.describe, self.warm = name, describe, warm
        self._dispatchers = dispatchers
        self._ready = False
        self._proc: subprocess.Popen | None = None
        self._pid: int | None = None  # the background compile's pid (ours or another's)
        self._lock = self._log = ""
        self._waiting = False  # answered another way at least once
        self._next = 0.0

    # ------------------------------------------------------------------ the question
    def ready(self) -> bool:
        """True: call the compiled functions now (cached, or to be compiled in-process);
        False: answer another way (a background compile runs, or the mode is "off")."""
        if self._ready:
            return True
        now = time.monotonic()
        if self._waiting and now < self._next:
            return False
        self._next = now + CHECK_EVERY
        m = mode()
        if m != "sync" and self._pid is not None and self._running():
            return False
        cached = True if m == "sync" else self.cached()
        if cached is None or cached:
            self._ready = True  # sync, cannot tell, or cached: load (or compile) in-process
            return True
        if self._pid is not None:  # the background compile ended, the cache lacks the kernel
            self._ready = True
            print(f"graspforce: the background compile of the {self.describe} ended "
                  f"without filling numba's cache (see {self._log}); compiling it here",
                  file=sys.stderr, flush=True)  # fmt: skip
            return True
        if m == "off":
            self._waiting = True
            return False
        if not self._start():
            self._ready = True  # no lock or no process: compile in-process
            return True
        self._waiting = True
        return False

    def cached(self) -> bool | None:
        """Whether numba's cache holds every function of this target (None: cannot tell)."""
        try:
            disps = self._dispatchers()
        except Exception:  # numba missing or not a dispatcher: cannot tell
            return None
        answers = [numba_cache.is_cached(d) for d in disps]
        if any(a is None for a in answers):
            return None
        return all(answers)

    def note(self) -> str:
        """What is happening instead of the compiled call, for ``sol.info["kernel"]``."""
        if self._pid is not None:
            return f"compiling in the background (pid {self._pid}, log {self._log})"
        return f"not compiled ({ENV}=off; run 'graspforce warmup')"

    # ------------------------------------------------------------------ the process
    def _running(self) -> bool:
        """Whether the background compile still runs (it may be another process's)."""
        if self._proc is not None:
            return self._proc.poll() is None
        holder = _holder(self._lock)  # another process's compile
        if holder is None:
            return False
        if holder > 0:
            self._pid = holder
        return True

    def _start(self) -> bool:
        """Start the background compile unless one runs; False when it cannot be started."""
        try:
            import fcntl  # noqa: F401 - POSIX locks (elsewhere: compile in-process)

            disps = self._dispatchers()
        except Exception:
            return False
        folder = numba_cache.cache_dir(disps[0]) or tempfile.gettempdir()
        try:
            os.makedirs(folder, exist_ok=True)
            self._lock = os.path.join(folder, f"graspforce-{self.name}.lock")
            self._log = os.path.join(folder, f"graspforce-{self.name}.log")
            fd = os.open(self._lock, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                if not _flock(fd):  # another process compiles this target
                    text = os.pread(fd, 32, 0).decode(errors="replace").strip()
                    self._pid = int(text) if text.isdigit() else -1
                    return True
                # the child inherits the locked file: the lock lasts as long as it runs
                self._proc = _spawn(self.name, self.warm, fd, self._log)
                os.ftruncate(fd, 0)
                os.pwrite(fd, str(self._proc.pid).encode(), 0)
            finally:
                os.close(fd)
        except OSError:
            return False
        self._pid = self._proc.pid
        print(f"graspforce: compiling the {self.describe} in the background (pid {self._pid}, "
              f"numba, once per install); answering without it meanwhile ({ENV}=sync waits)",
              file=sys.stderr, flush=True)  # fmt: skip
        return True


def _spawn(name: str, warm: str, fd: int, log: str) -> subprocess.Popen:
    """``python -m graspforce.compiling NAME WARM`` in its own session, holding the locked
    file ``fd``, logging to ``log``, with this process's graspforce first on its path."""
    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    path = os.environ.get("PYTHONPATH", "")
    path = os.pathsep.join(filter(None, (here, path)))
    env = dict(os.environ, **{ENV: "sync", "PYTHONPATH": path})
    with open(log, "ab") as out:
        return subprocess.Popen(
            [sys.executable, "-m", "graspforce.compiling", name, warm],
            stdin=subprocess.DEVNULL,
            stdout=out,
            stderr=subprocess.STDOUT,
            env=env,
            start_new_session=True,  # not stopped by the caller's Ctrl-C or exit
            close_fds=True,
            pass_fds=(fd,),
        )


def _compile(name: str, warm: str) -> int:
    """The background process (it holds the lock its parent took): run ``warm``."""
    module, func = warm.split(":")
    start = time.perf_counter()
    with forced("sync"):
        fn: Any = getattr(importlib.import_module(module), func)
        fn()
    print(f"{time.strftime('%Y-%m-%d %H:%M:%S')} graspforce: compiled {name} "
          f"({time.perf_counter() - start:.1f} s)", flush=True)  # fmt: skip
    return 0  # the lock goes with the process


if __name__ == "__main__":
    sys.exit(_compile(*sys.argv[1:3]))

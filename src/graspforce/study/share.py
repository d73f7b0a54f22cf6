"""Build once, share with the other local workers: a file-locked pickle per key.

The paper's scenarios take seconds to set up (the hand's inverse kinematics: ~3 s for the
cylinder, ~2 s for the tripod, ~0.6 s for the tip on this machine), too long for every
local worker process of a study to build every scenario itself.  :func:`shared` lets the first
worker that needs a key build it while holding an exclusive lock on ``DIR/<key>.lock`` and
leave the pickled result in ``DIR/<key>.pkl``; a worker that asks for the same key meanwhile
waits on the lock (never longer than building it itself would take) and then loads the
pickle (well under a millisecond).  The pickle is written to a temporary name and renamed,
so a reader never sees half a file.  The objects are deterministic functions of their key,
so sharing changes no result.  Without ``fcntl`` (not POSIX) every worker builds its own.
"""

from __future__ import annotations

import hashlib
import os
import pickle
from collections.abc import Callable
from pathlib import Path
from typing import Any

try:
    import fcntl
except ImportError:  # pragma: no cover - not POSIX
    fcntl = None  # type: ignore[assignment]

__all__ = ["shared"]


def shared(directory: str | None, key: tuple, build: Callable[[], Any]) -> Any:
    """``build()``, computed once per ``key`` among the processes sharing ``directory``.

    ``directory`` None (or no ``fcntl``): just ``build()``.
    """
    if directory is None or fcntl is None:
        return build()
    name = hashlib.sha256(repr(key).encode()).hexdigest()[:16]
    base = Path(directory)
    pkl = base / f"{name}.pkl"
    with open(base / f"{name}.lock", "a+b") as lock:
        fcntl.flock(lock.fileno(), fcntl.LOCK_EX)
        try:
            if pkl.is_file():
                with open(pkl, "rb") as f:
                    return pickle.load(f)
            obj = build()
            tmp = base / f"{name}.{os.getpid()}.tmp"
            with open(tmp, "wb") as f:
                pickle.dump(obj, f, protocol=pickle.HIGHEST_PROTOCOL)
            os.replace(tmp, pkl)
            return obj
        finally:
            fcntl.flock(lock.fileno(), fcntl.LOCK_UN)

"""Does numba's on-disk cache hold a compiled function?  (The one place that reads numba's
private cache objects.)

numba (``cache=True``) keeps one index file per function: a stamp of the source (file
hashes: see :mod:`graspforce.realtime.cache` for the realtime modules' stamp, which covers
the files they link) and one key per compiled signature, ``(signature, the CPU's
codegen magic tuple, hashes of the function's bytecode and closure)``.  :func:`is_cached`
reads that index (a small pickle, well under a millisecond) and says whether it is fresh
and holds an entry for this CPU and this bytecode, of any signature: graspforce's kernels
take float64/int64 buffers and have one signature each.  It compiles and loads nothing.

numba has no public API for this, so everything here may break with a numba release:
every access is guarded, and an unexpected numba gives ``None`` ("cannot tell"), on which
callers do what they did before this module existed (call the function and let numba
load or compile it), never something wrong.
"""

from __future__ import annotations

import os
from typing import Any

__all__ = ["cache_dir", "is_cached"]


def is_cached(dispatcher: Any) -> bool | None:
    """True when numba's cache holds a fresh compile of ``dispatcher`` for this CPU, False
    when it does not, None when this numba cannot be asked (no disk cache, other internals)."""
    try:
        cache = dispatcher._cache
        index = cache._cache_file._load_index()  # {} when missing or stale (source stamp)
        want = cache._index_key(None, dispatcher.targetctx.codegen())[1:]
    except Exception:  # an unexpected numba: cannot tell
        return None
    if not isinstance(index, dict):
        return None
    return any(isinstance(key, tuple) and tuple(key[1:]) == tuple(want) for key in index)


def cache_dir(dispatcher: Any) -> str | None:
    """The folder numba keeps ``dispatcher``'s cache files in (None when it cannot tell)."""
    try:
        path = dispatcher._cache._cache_path
    except Exception:  # an unexpected numba or no disk cache
        return None
    return path if isinstance(path, str) and os.path.isabs(path) else None

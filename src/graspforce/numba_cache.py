"""numba's on-disk cache: does it hold a compiled function, and stamps that cover the files a
compiled module links.  (The one place that reads numba's private cache objects.)

numba (``cache=True``) keeps one index file per function: a stamp of the source (file hashes:
with :func:`depends_on`, of the files the function links too) and one key per compiled
signature, ``(signature, the CPU's codegen magic tuple, hashes of the function's bytecode and
closure)``.  :func:`is_cached` reads that index (a small pickle, well under a millisecond) and
says whether it is fresh and holds an entry for this CPU and this bytecode, of any signature:
graspforce's kernels take float64/int64 buffers and have one signature each.  It compiles and
loads nothing.

numba has no public API for this, so everything here may break with a numba release:
every access is guarded, and an unexpected numba gives ``None`` ("cannot tell"), on which
callers do what they did before this module existed (call the function and let numba
load or compile it), never something wrong.

Stamps that follow the callees.  numba keeps a compiled function with the content hash of its
own source file only, but the machine code it keeps includes every compiled callee it linked,
from any file.  So after an edit (or a git merge) that changes only the callee's file, the
caller's cache still loads, with the old callee inside: e.g. the real-time batch set-up calling
the kernel with a changed buffer layout would read the wrong sections.  :func:`depends_on`
registers such a dependency; the locators below then stamp the caller's cache with the hashes
of its file and of every dependency, so a change to any of them recompiles the caller.
Registration must happen before the caller's functions are decorated (the cache locator is
chosen when ``@njit`` runs): each compiled module that calls into another file registers
itself right after its imports.  With an unexpected numba (no such locator classes)
registration does nothing and numba's default applies.
"""

from __future__ import annotations

import os
from typing import Any

__all__ = ["cache_dir", "depends_on", "is_cached"]

#: absolute source path -> absolute paths of the files its compiled code links
_DEPS: dict[str, tuple[str, ...]] = {}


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


def _file_hash(path: str) -> bytes:
    from numba.core import caching

    st = os.stat(path)
    return caching._hash_source_file(path, st.st_mtime, st.st_size)


class _DependentStamp:
    """Mixin for numba's file-backed cache locators: the stamp covers the dependencies."""

    def get_source_stamp(self):
        own = super().get_source_stamp()  # type: ignore[misc]
        return (own, *(_file_hash(dep) for dep in _DEPS[os.path.abspath(self._py_file)]))

    @classmethod
    def from_function(cls, py_func, py_file):
        if os.path.abspath(py_file) not in _DEPS:
            return None  # any other function: numba's own locators
        return super().from_function(py_func, py_file)  # type: ignore[misc]


def _install() -> bool:
    """Put the dependent locators first in numba's list (once); False if numba differs."""
    try:
        from numba.core import caching

        bases = (
            caching.UserProvidedCacheLocator,  # NUMBA_CACHE_DIR
            caching.InTreeCacheLocator,  # __pycache__ next to the source
            caching.UserWideCacheLocator,  # a read-only install
        )
        impl = getattr(caching, "CacheImpl", None) or caching._CacheImpl  # numba >= 0.60 / older
        _ = caching._hash_source_file
    except AttributeError:
        return False
    if not any(issubclass(c, _DependentStamp) for c in impl._locator_classes):
        ours = [type(f"Dependent{b.__name__}", (_DependentStamp, b), {}) for b in bases]
        impl._locator_classes = [*ours, *impl._locator_classes]
    return True


def depends_on(module_file: str, *dependency_files: str) -> bool:
    """Stamp the numba cache of ``module_file``'s functions with ``dependency_files`` too."""
    if not _install():
        return False
    _DEPS[os.path.abspath(module_file)] = tuple(os.path.abspath(f) for f in dependency_files)
    return True

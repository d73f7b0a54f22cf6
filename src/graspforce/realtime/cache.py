"""numba's on-disk cache, stamped by a compiled module's own file AND the files it calls into.

numba (``cache=True``) keeps a compiled function with the content hash of its own source file
only, but the machine code it keeps includes every compiled callee it linked, from any file.
So after an edit (or a git merge) that changes only the callee's file, the caller's cache
still loads, with the old callee inside: e.g. :mod:`.batch_setup` calling the kernel with a
changed buffer layout would read the wrong sections.  :func:`depends_on` registers such a
dependency; the locators below then stamp the caller's cache with the hashes of its file and
of every dependency, so a change to any of them recompiles the caller.  Registration must
happen before the caller's module is imported (the cache locator is chosen when ``@njit``
runs); ``graspforce.realtime`` does it first thing.  With an unexpected numba (no such
locator classes) registration does nothing and numba's default applies.
"""

from __future__ import annotations

import os

__all__ = ["depends_on"]

#: absolute source path -> absolute paths of the files its compiled code links
_DEPS: dict[str, tuple[str, ...]] = {}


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

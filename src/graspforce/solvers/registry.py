"""The method registry, :func:`get_solver`, :func:`solve` and the one bounded solver cache.

Backends register by name with ``@register("name")`` importing only this module (never the
package face ``graspforce.solvers``).  Methods whose backend is heavy (``realtime`` compiles
with numba) are registered lazily by module name and imported on first use.

Solvers are explicit objects: :func:`get_solver` builds a NEW one every call, and data objects
(``ForceProblem``, ``Grasp``) hold no solver state.  Only :func:`solve` caches, here:

- keys are weak references to the problem (or grasp) object, never ``id()`` (which Python
  recycles); an entry is dropped when its object dies or when it is the least recently used
  of more than :data:`MAX_PROBLEMS` objects;
- per object, up to :data:`MAX_SOLVERS` solvers keyed by (method, options, thread), least
  recently used first out; a solver is never shared between threads (Clarabel and HiGHS
  objects are not thread-safe);
- a cached solver refers to its problem, so an entry keeps its problem alive until evicted
  or until :func:`clear_cache`.
"""

from __future__ import annotations

import importlib
import threading
import weakref
from collections import OrderedDict
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, TypeVar

import numpy as np
from numpy.typing import ArrayLike

from ..core.grasp import Grasp
from ..core.problem import ForceProblem
from ..errors import InputError, UnknownMethodError

if TYPE_CHECKING:
    from ..core.solution import Solution
    from .base import MethodSolver

__all__ = [
    "MAX_PROBLEMS",
    "MAX_SOLVERS",
    "as_problem",
    "clear_cache",
    "get_solver",
    "methods",
    "register",
    "register_lazy",
    "solve",
    "solver_class",
]

#: Most problem/grasp objects :func:`solve` keeps solvers for.
MAX_PROBLEMS = 32
#: Most cached solvers per object ((method, options, thread) keys).
MAX_SOLVERS = 8

_REGISTRY: dict[str, type[MethodSolver]] = {}
_LAZY: dict[str, str] = {}  # method name -> module that registers it when imported
T = TypeVar("T")


def register(name: str) -> Callable[[T], T]:
    """Class decorator: make a :class:`MethodSolver` subclass available as ``method=name``."""

    def deco(cls: T) -> T:
        cls.name = name  # type: ignore[attr-defined]
        _REGISTRY[name] = cls  # type: ignore[assignment]
        _LAZY.pop(name, None)
        return cls

    return deco


def register_lazy(name: str, module: str) -> None:
    """Announce ``method=name``, registered by importing ``module`` on first use."""
    if name not in _REGISTRY:
        _LAZY[name] = module


def methods() -> tuple[str, ...]:
    """Names of the available methods, sorted."""
    return tuple(sorted({*_REGISTRY, *_LAZY}))


def solver_class(method: str) -> type[MethodSolver]:
    """The registered class of ``method`` (importing a lazy backend on first use)."""
    if not isinstance(method, str):
        raise UnknownMethodError(
            f"method must be a name (str), got {method!r}; available methods: "
            + ", ".join(methods())
        )
    if method not in _REGISTRY and method in _LAZY:
        importlib.import_module(_LAZY[method])
    try:
        return _REGISTRY[method]
    except (KeyError, TypeError):
        raise UnknownMethodError(
            f"unknown method {method!r}; available methods: {', '.join(methods())}"
        ) from None


class _SolverCache:
    """LRU map: weakref(object) -> OrderedDict(key -> value), both bounded (module docstring)."""

    def __init__(self) -> None:
        self._lock = threading.RLock()
        self._entries: OrderedDict[weakref.ref, OrderedDict[Any, Any]] = OrderedDict()
        self._dead: list[weakref.ref] = []

    def get(self, obj: object, key: Any, build: Callable[[], Any]) -> Any:
        with self._lock:
            self._purge()
            ref = weakref.ref(obj, self._dead.append)
            inner = self._entries.get(ref)
            if inner is None:
                inner = self._entries[ref] = OrderedDict()
                while len(self._entries) > MAX_PROBLEMS:
                    self._entries.popitem(last=False)
            self._entries.move_to_end(ref)
            if key in inner:
                inner.move_to_end(key)
                return inner[key]
        value = build()  # outside the lock: building a solver can take a while
        with self._lock:
            inner[key] = value
            while len(inner) > MAX_SOLVERS:
                inner.popitem(last=False)
        return value

    def _purge(self) -> None:
        while self._dead:
            self._entries.pop(self._dead.pop(), None)

    def clear(self) -> None:
        with self._lock:
            self._entries.clear()
            self._dead.clear()

    def __len__(self) -> int:
        with self._lock:
            self._purge()
            return len(self._entries)


_CACHE = _SolverCache()


def clear_cache() -> None:
    """Forget every solver :func:`solve` has cached."""
    _CACHE.clear()


def as_problem(problem_or_grasp: ForceProblem | Grasp) -> ForceProblem:
    """A ForceProblem as given, or a grasp's default problem (no Jacobian, no margins)."""
    if isinstance(problem_or_grasp, ForceProblem):
        return problem_or_grasp
    if isinstance(problem_or_grasp, Grasp):
        return _CACHE.get(
            problem_or_grasp, "default problem", lambda: ForceProblem(problem_or_grasp)
        )
    raise InputError(
        f"expected a graspforce.ForceProblem or Grasp, got {type(problem_or_grasp).__name__}"
    )


def _hashable(value: Any) -> Any:
    """Arrays (e.g. barrier's internal_basis) by dtype, shape and bytes; the rest as given."""
    if isinstance(value, np.ndarray):
        return ("ndarray", value.dtype.str, value.shape, value.tobytes())
    return value


def _options_key(method: str, options: dict[str, Any]) -> tuple:
    try:
        items = tuple(sorted((k, _hashable(v)) for k, v in options.items()))
        key = (method, items, threading.get_ident())
        hash(key)
    except TypeError as e:
        raise InputError(f"solver options must be simple values, got {options!r}") from e
    return key


def get_solver(problem: ForceProblem | Grasp, method: str = "socp", **options: Any) -> MethodSolver:
    """A new solver for (problem, method, options), set up once and reusable for many loads.

    Each call builds a new object (keep it to solve many loads of one grasp); :func:`solve`
    is the cached shortcut.
    """
    cls = solver_class(method)
    return cls(as_problem(problem), **options)


def solve(
    problem_or_grasp: ForceProblem | Grasp, wrench: ArrayLike, method: str = "socp", **options: Any
) -> Solution:
    """Optimal contact forces for the load ``wrench`` g = [f; m] (6,) [N, N m] on the object.

    ``method`` is one of :func:`methods` (default ``"socp"``, the exact convex problem);
    ``options`` go to the method (e.g. ``segments=10`` for ``"linear"``).  The set-up solver
    is cached per (problem, method, options, thread) in a bounded weak-keyed map (module
    docstring), so repeated solves of one grasp only change the load-dependent data.
    """
    problem = as_problem(problem_or_grasp)
    cls = solver_class(method)
    key = _options_key(method, options)
    solver = _CACHE.get(problem, key, lambda: cls(problem, **options))
    return solver.solve(wrench)

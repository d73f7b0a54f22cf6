"""Compile the real-time kernels ahead of the first solve (``graspforce warmup``).

numba compiles :mod:`graspforce.realtime.kernel` on its first use after an install (tens of
seconds of CPU) and keeps the machine code in its on-disk cache (``cache=True``), so later
processes load it in about a second.  :func:`warmup` does that compile on purpose, e.g. right
after ``pip install``.  Without it, a first use whose kernel is not cached starts one
background process that runs :func:`warm_solver` or :func:`warm_batch` (see
:mod:`graspforce.compiling`) and answers with ``socp`` meanwhile; with
``GRASPFORCE_COMPILE=sync`` it compiles in-process and
:func:`graspforce.realtime.notice.compile_notice` prints one line on stderr while it does.
"""

from __future__ import annotations

import time

import numpy as np

from ..compiling import forced
from ..core.contact import Contact
from ..core.grasp import Grasp
from ..core.problem import ForceProblem
from .batch import solve_many
from .notice import compile_notice
from .solver import RealtimeSolver

__all__ = ["compile_notice", "warm_batch", "warm_solver", "warmup"]


def _problem() -> ForceProblem:
    """A small grasp with hard and soft contacts and torque limits (every kernel section)."""
    contacts = [
        Contact([0.0, -0.02, 0.0], [0.0, 1.0, 0.0], mu=0.8),
        Contact([0.0, 0.02, 0.0], [0.0, -1.0, 0.0], mu=0.8, model="soft", torsion=0.005),
        Contact([0.02, 0.0, 0.0], [-1.0, 0.0, 0.0], mu=0.8),
    ]
    jac = np.eye(10)[:, :3]
    return ForceProblem(
        Grasp(contacts), jacobian=jac, torque_lower=-5 * np.ones(3), torque_upper=5 * np.ones(3)
    )


_LOAD = [0.0, 0.0, -1.0, 0.0, 0.0, 0.0]


def warm_solver() -> float:
    """Compile (or load) what RealtimeSolver, gf.track and method="realtime" call: the
    kernel's per-load solve and the ray pick (one signature each: float64/int64 buffers,
    so one small problem compiles them for every problem).  Seconds taken."""
    start = time.perf_counter()
    with forced("sync"):
        RealtimeSolver(_problem()).solve(_LOAD)
    return time.perf_counter() - start


def warm_batch() -> float:
    """Compile (or load) gf.solve_many's compiled set-up and solve; seconds taken."""
    start = time.perf_counter()
    problem = _problem()
    with forced("sync"):
        solve_many([problem.grasp, problem], _LOAD)
    return time.perf_counter() - start


def warmup() -> float:
    """Compile (or load from numba's cache) the real-time kernels; returns the seconds taken.

    :func:`warm_solver` then :func:`warm_batch`: every path the solver and
    ``gf.solve_many`` use.
    """
    return warm_solver() + warm_batch()

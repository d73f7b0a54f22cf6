"""Compile the real-time kernels ahead of the first solve (``graspforce warmup``).

numba compiles :mod:`graspforce.realtime.kernel` on its first use after an install (tens of
seconds of CPU) and keeps the machine code in its on-disk cache (``cache=True``), so later
processes load it in about a second.  :func:`warmup` does that compile on purpose, e.g. right
after ``pip install``; :func:`graspforce.realtime.notice.compile_notice` prints one line on
stderr when a first use is still compiling, so a first solve never stalls silently.
"""

from __future__ import annotations

import time

import numpy as np

from ..core.contact import Contact
from ..core.grasp import Grasp
from ..core.problem import ForceProblem
from .batch import solve_many
from .notice import compile_notice
from .solver import RealtimeSolver

__all__ = ["compile_notice", "warmup"]


def warmup() -> float:
    """Compile (or load from numba's cache) the real-time kernel; returns the seconds taken.

    Sets up a RealtimeSolver on a small grasp with hard and soft contacts and torque
    limits, then solves a Grasp and that ForceProblem with :func:`solve_many`: the kernel
    and the batch set-up have one signature each (float64/int64 buffers), so this compiles
    every path the solver and ``gf.solve_many`` use.
    """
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
    load = [0.0, 0.0, -1.0, 0.0, 0.0, 0.0]
    RealtimeSolver(problem).solve(load)
    solve_many([problem.grasp, problem], load)
    return time.perf_counter() - start

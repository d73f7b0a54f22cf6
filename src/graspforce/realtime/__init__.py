"""Real-time grasp forces: one grasp, a stream of loads, the exact ``socp`` optimum per load.

- :class:`RealtimeSolver` (``gf.RealtimeSolver``): set up once per grasp, then ``solve``,
  ``solve_batch`` or the allocation-free ``solve_into``; ``last_stats`` (:class:`KernelStats`)
  says what the kernel did on the last load.
- :func:`track` (``gf.track``): a load trajectory (T, 6) -> forces, joint torques, latencies,
  optionally smoothed (:func:`graspforce.manipulation.loads` builds the loads of a motion).
- :func:`solve_many` (``gf.solve_many``): many different grasps at once, compiled, parallel.

All three batch entry points return one :class:`BatchResult` (arrays first, a member's
:class:`~graspforce.Solution` on request).
"""

from __future__ import annotations

from .batch import solve_many
from .result import BatchResult
from .solver import KernelStats, RealtimeSolver
from .track import track

__all__ = [
    "BatchResult",
    "KernelStats",
    "RealtimeSolver",
    "solve_many",
    "track",
]

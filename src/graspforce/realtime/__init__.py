"""Real-time grasp forces: one grasp, a stream of loads, the exact ``socp`` optimum per load.

- :class:`RealtimeSolver` (``gf.RealtimeSolver``): set up once per grasp, then ``solve``,
  ``solve_batch`` or the allocation-free ``solve_into``.
- :func:`track` (``gf.track``): a load trajectory (T, 6) -> forces, joint torques, latencies,
  optionally smoothed (:func:`graspforce.manipulation.loads` builds the loads of a motion).
- :func:`solve_many` (``gf.solve_many``): many different grasps at once, compiled, parallel.

All three batch entry points return one :class:`BatchResult` (arrays first, a member's
:class:`~graspforce.Solution` on request).
"""

from __future__ import annotations

import os as _os

from .cache import depends_on as _depends_on

# before any compiled module is imported: their numba caches follow the files they link
_here = _os.path.dirname(__file__)
_depends_on(_os.path.join(_here, "kernel.py"), _os.path.join(_here, "cones.py"))
_depends_on(
    _os.path.join(_here, "batch_setup.py"),
    _os.path.join(_here, "kernel.py"),
    _os.path.join(_here, "cones.py"),
)

from .batch import solve_many  # noqa: E402
from .result import BatchResult  # noqa: E402
from .solver import RealtimeSolver  # noqa: E402
from .track import track  # noqa: E402

__all__ = [
    "BatchResult",
    "RealtimeSolver",
    "solve_many",
    "track",
]

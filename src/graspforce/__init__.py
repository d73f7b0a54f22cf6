"""graspforce: grasping force optimization for multi-fingered, anthropomorphic hands.

The core (contacts, grasp, problem, solvers) knows nothing of hands, files or plots::

    import graspforce as gf
    c1 = gf.Contact([0, -0.01, 0], [0, 1, 0], mu=0.6)
    c2 = gf.Contact([0, 0.01, 0], [0, -1, 0], mu=0.6)
    sol = gf.solve(gf.Grasp([c1, c2]), [0, 0, -0.981, 0, 0, 0])
"""

from __future__ import annotations

from . import errors
from .core.actuation import Actuation
from .core.contact import Contact
from .core.grasp import Grasp
from .core.problem import ForceProblem
from .core.solution import Certificate, Solution
from .errors import GraspForceError
from .solvers import get_solver, methods, solve

__version__ = "0.1.0"

__all__ = [  # the lazily imported names (see __getattr__) included
    "Actuation",
    "Certificate",
    "Contact",
    "ForceProblem",
    "Grasp",
    "GraspForceError",
    "LearnedSolver",
    "RealtimeSolver",
    "Solution",
    "__version__",
    "errors",
    "get_solver",
    "manipulation",
    "methods",
    "scenarios",
    "solve",
    "solve_many",
    "track",
    "verify",
]


_LAZY_MODULES = ("scenarios", "robustness", "study", "report", "viz", "analysis", "manipulation")


def __getattr__(name: str):  # lazy: scenarios pull in the hand model, realtime pulls numba
    import importlib

    if name in _LAZY_MODULES:
        return importlib.import_module(f"{__name__}.{name}")
    if name in ("RealtimeSolver", "solve_many", "track"):
        return getattr(importlib.import_module(f"{__name__}.realtime"), name)
    if name == "verify":  # MuJoCo physics check; imports mujoco only when called
        return importlib.import_module(f"{__name__}.mujoco.physics").verify
    if name == "LearnedSolver":
        return importlib.import_module(f"{__name__}.solvers.learned").LearnedSolver
    raise AttributeError(f"module 'graspforce' has no attribute {name!r}")

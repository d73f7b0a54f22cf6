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
from .core.contact_model import ContactModel
from .core.grasp import Grasp
from .core.problem import ForceProblem
from .core.solution import Certificate, Solution
from .core.status import Status
from .errors import GraspForceError
from .solvers import get_solver, methods, solve

__version__ = "0.1.0"

#: subpackages imported on first access (scenarios pull in the hand model, analysis scipy's
#: optimisers, mujoco nothing until a function needs MuJoCo)
_LAZY_MODULES = (
    "analysis",
    "io",
    "manipulation",
    "mujoco",
    "report",
    "robustness",
    "scenarios",
    "study",
    "viz",
)
#: names imported on first access -> their module (realtime pulls in numba)
_LAZY_NAMES = {
    "LearnedSolver": "solvers.learned",
    "RealtimeSolver": "realtime",
    "solve_many": "realtime",
    "track": "realtime",
    "verify": "mujoco.physics",  # the MuJoCo physics check; imports mujoco only when called
}

__all__ = [  # the lazily imported names included (test_imports checks the two lists agree)
    "Actuation",
    "Certificate",
    "Contact",
    "ContactModel",
    "ForceProblem",
    "Grasp",
    "GraspForceError",
    "LearnedSolver",
    "RealtimeSolver",
    "Solution",
    "Status",
    "__version__",
    "analysis",
    "errors",
    "get_solver",
    "io",
    "manipulation",
    "methods",
    "mujoco",
    "report",
    "robustness",
    "scenarios",
    "solve",
    "solve_many",
    "study",
    "track",
    "verify",
    "viz",
]


def __getattr__(name: str):
    import importlib

    if name in _LAZY_MODULES:
        return importlib.import_module(f"{__name__}.{name}")
    if name in _LAZY_NAMES:
        return getattr(importlib.import_module(f"{__name__}.{_LAZY_NAMES[name]}"), name)
    raise AttributeError(f"module 'graspforce' has no attribute {name!r}")


def __dir__() -> list[str]:
    """The module's names with the lazily imported ones (before their first access)."""
    return sorted(set(globals()) | set(__all__))

"""A synthetic scenario provider: the study pipeline without the hand model.

It has the interface of :mod:`graspforce.scenarios` (``paper_grasp``, ``loads``,
``directions``) with simple, fixed grasps on a sphere of radius 20 mm, named like the
paper's: ``tip`` (2 antipodal contacts, mu = 0.6, 0.1 kg), ``tripod`` (3 contacts 120 deg
apart, mu = 2, 1 kg) and ``cylinder`` (5 contacts, mu = 1, 1 kg; lighter than the paper's
10 kg so that it stays cheap).  Soft contacts have mu_t = 5 mm.  No Jacobian, no torque
limits.  Use it to test or demonstrate the study (``StudyGrid(scenarios=
"graspforce.study.synthetic")``); its numbers are not the paper's.

Loads: g = weight + a_k d_j with d_j Table 2's direction j (diagonals normalised) and
a_k = 2 m g0 (k + 1) / n [N], k = 0..n-1 (g0 = 9.81 m/s^2), direction-major.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np

from ..core.checks import check_int
from ..core.contact import Contact
from ..core.grasp import Grasp
from ..core.problem import ForceProblem
from ..errors import InputError

__all__ = ["SyntheticScenario", "directions", "loads", "paper_grasp"]

G0 = 9.81  # [m/s^2]
RADIUS = 0.02  # [m]
_SPEC = {  # name: (contact angles about z [deg], mu, mass [kg])
    "tip": ((90.0, 270.0), 0.6, 0.1),
    "tripod": ((90.0, 210.0, 330.0), 2.0, 1.0),
    "cylinder": ((0.0, 72.0, 144.0, 216.0, 288.0), 1.0, 1.0),
}
_TABLE2 = [  # Table 2: signs of (g_x, g_y, g_z)
    (1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1),
    (1, 1, 0), (1, -1, 0), (-1, 1, 0), (-1, -1, 0),
    (1, 0, 1), (1, 0, -1), (-1, 0, 1), (-1, 0, -1),
    (0, 1, 1), (0, 1, -1), (0, -1, 1), (0, -1, -1),
]  # fmt: skip


@dataclass(frozen=True)
class SyntheticScenario:
    """``problem`` (ForceProblem), ``weight`` (6,) [N, N m], ``mass`` [kg]."""

    name: str
    model: str
    problem: ForceProblem
    weight: np.ndarray
    mass: float


def directions() -> np.ndarray:
    """(18, 3) unit vectors in Table 2's order."""
    d = np.array(_TABLE2, dtype=float)
    return d / np.linalg.norm(d, axis=1, keepdims=True)


def _check(name: str, model: str = "hard") -> None:
    if name not in _SPEC:
        raise InputError(f"unknown grasp {name!r}; allowed: {', '.join(_SPEC)}")
    if model not in ("hard", "soft"):
        raise InputError(f"contact model must be 'hard' or 'soft', got {model!r}")


@cache
def paper_grasp(name: str, model: str = "hard") -> SyntheticScenario:
    """The synthetic grasp ``name`` with ``model`` contacts (see the module docstring)."""
    _check(name, model)
    angles, mu, mass = _SPEC[name]
    contacts = []
    for i, a in enumerate(np.radians(angles)):
        # [m] off the equator for 3+ contacts (non-planar); tip stays antipodal (rank 5)
        z = 0.004 * ((i % 3) - 1) if len(angles) > 2 else 0.0
        p = np.array([RADIUS * np.cos(a), RADIUS * np.sin(a), z])
        n = -p / np.linalg.norm(p)
        torsion = 0.005 if model == "soft" else None
        contacts.append(Contact(p, n, mu, model=model, torsion=torsion))
    weight = np.array([0.0, 0.0, -mass * G0, 0.0, 0.0, 0.0])
    weight.setflags(write=False)
    return SyntheticScenario(name, model, ForceProblem(Grasp(contacts)), weight, mass)


def loads(name: str, n: int = 100) -> np.ndarray:
    """(18 n, 6) wrenches [N, N m]: weight + a_k d_j, direction-major."""
    _check(name)
    check_int("n (magnitudes per direction)", n, 1)
    mass = _SPEC[name][2]
    mags = 2.0 * mass * G0 * np.arange(1, n + 1) / n
    out = np.zeros((18, n, 6))
    out[:, :, 2] = -mass * G0
    out[:, :, :3] += mags[None, :, None] * directions()[:, None, :]
    return out.reshape(18 * n, 6)

"""Grasp quality: Ferrari-Canny epsilon on the exact cones, with a certified interval.

epsilon = the radius of the largest ball about the origin inside the grasp wrench space W
(:mod:`.wrench_space`; wrenches [f; m/s], s the torque scale [m], default the largest
contact distance from the centre), i.e. the smallest wrench norm [N per unit normal force]
the grasp may fail to resist:

    epsilon = min_{|u| = 1} h_W(u)            (0 when the grasp is not force closure)

Ferrari & Canny (1992), "Planning optimal grasps", ICRA; Roa & Suarez (2015), "Grasp quality
measures: review and performance", Auton. Robots 38:65-88, Sec. 3.1.2 (Q_MIN / epsilon).

Certified interval: branch and bound over the sphere (:mod:`._bnb`): each cone of directions
gets a lower bound from one small convex program (exact SOC cones, no polyhedral
approximation) and an upper bound h_W(centre); cones are split until
(upper - lower) <= rtol * upper.  ``value`` is the midpoint.  ``edges=n`` runs the same on
n-edge polyhedral cones (the GraspIt! / Dex-Net computation), inscribed in the exact cones
(the paper's linear method's edges) or circumscribed (tangent faces), so
inscribed <= exact <= circumscribed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.grasp import Grasp
from ..core.problem import ForceProblem
from ..errors import InputError
from ._bnb import minimise_support
from ._types import ProblemSource
from .wrench_space import WrenchSpace

__all__ = ["Epsilon", "epsilon"]


@dataclass(frozen=True)
class Epsilon:
    """Ferrari-Canny epsilon: ``lower`` <= epsilon <= ``upper`` (certified), ``value`` the
    midpoint, ``gap`` = upper - lower; ``direction`` (6,) the unit scaled wrench direction
    of the smallest support found (the weakest direction); ``force_closure``; ``cones``:
    how many direction cones the branch and bound bounded."""

    lower: float
    upper: float
    norm: str
    torque_scale: float
    edges: int | None
    force_closure: bool
    direction: np.ndarray
    cones: int

    @property
    def value(self) -> float:
        return 0.5 * (self.lower + self.upper)

    @property
    def gap(self) -> float:
        return self.upper - self.lower


def _grasp(obj: ProblemSource) -> Grasp:
    if isinstance(obj, Grasp):
        return obj
    if isinstance(obj, ForceProblem) and obj.grasp is not None:
        return obj.grasp
    g = getattr(obj, "grasp", None)
    if isinstance(g, Grasp):
        return g
    raise InputError(
        f"epsilon needs a Grasp (or a problem/scenario built from one), got {type(obj).__name__}"
    )


def _polyhedral_closed(V: np.ndarray) -> bool:
    """Origin inside conv(V) (V (k, 6)): rank 6 and V^T sigma = 0 for some sigma > 0
    (LP: max s, V^T sigma = 0, sum sigma = 1, sigma >= s)."""
    from scipy.optimize import linprog

    if np.linalg.matrix_rank(V) < 6:
        return False
    k = V.shape[0]
    A_eq = np.vstack([np.hstack([V.T, np.zeros((6, 1))]), np.hstack([np.ones(k), [0.0]])])
    A_ub = np.hstack([-np.eye(k), np.ones((k, 1))])
    c = np.zeros(k + 1)
    c[-1] = -1.0
    res = linprog(
        c,
        A_ub,
        np.zeros(k),
        A_eq,
        np.r_[np.zeros(6), 1.0],
        bounds=[(0, None)] * k + [(None, 1.0)],
        method="highs",
    )
    return bool(res.status == 0 and -res.fun > 1e-9 / k)


def _closed_zero(ws: WrenchSpace, grasp: Grasp, norm: str, edges: int | None) -> Epsilon | None:
    """epsilon = 0 (exactly) when the grasp is not force closure."""
    from .closure import force_closure_margin

    if edges is None:
        closed = grasp.rank == 6 and force_closure_margin(grasp) > 1e-9
    else:
        closed = _polyhedral_closed(ws.all_vertices())
    if closed:
        return None
    return Epsilon(0.0, 0.0, norm, ws.torque_scale, edges, False, np.zeros(6), 0)


def epsilon(
    grasp: ProblemSource,
    norm: str = "L1",
    torque_scale: float | None = None,
    edges: int | None = None,
    cone: str = "inscribed",
    rtol: float = 1e-2,
    max_cones: int = 20000,
) -> Epsilon:
    """Ferrari-Canny epsilon of ``grasp`` (see module docstring).

    norm : "L1" (convex hull of unit-normal-force contact wrenches) | "Linf" (their
        Minkowski sum).  torque_scale : s [m]; None = largest contact distance from centre.
    edges : None for the exact cones; n for n-edge polyhedral cones (``cone`` "inscribed" |
        "circumscribed").  rtol : target relative gap (default 1 %: the tripod takes ~0.5-1.5 s, the
        15-contact cylinder ~4-16 s; the work grows fast below that); max_cones bounds the
        work (the interval is then reported as reached, wider than rtol).  Uses the
        contacts' own mu and mu_t.
    """
    g = _grasp(grasp)
    if not (isinstance(rtol, float | int) and 0 < rtol < 1):
        raise InputError(f"rtol must be a number in (0, 1), got {rtol!r}")
    if isinstance(max_cones, bool) or not isinstance(max_cones, int | np.integer) or max_cones < 64:
        raise InputError(f"max_cones must be an integer >= 64 (the 64 orthants), got {max_cones!r}")
    ws = WrenchSpace(g, norm, torque_scale, edges, cone)
    zero = _closed_zero(ws, g, norm, edges)
    if zero is not None:
        return zero
    return _branch_and_bound(ws, norm, edges, rtol, max_cones)


def _branch_and_bound(
    ws: WrenchSpace, norm: str, edges: int | None, rtol: float, max_cones: int
) -> Epsilon:
    lower, upper, u, count = minimise_support(ws, rtol, max_cones)
    return Epsilon(lower, upper, norm, ws.torque_scale, edges, True, u, count)

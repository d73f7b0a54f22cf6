"""Classic grasp-matrix indices and the task-wrench margin.

Indices of G (Roa & Suarez 2015, "Grasp quality measures: review and performance", Auton.
Robots 38:65-88, Sec. 3.1.1, "measures based on algebraic properties of the grasp matrix";
the same three appear in SynGrasp's ``SGindexes`` family and GraspIt!'s quality measures),
from the singular values sigma_1 >= ... >= sigma_6 of the scaled grasp matrix
Lambda G (Lambda = diag(1, 1, 1, 1/s, 1/s, 1/s), s the torque scale [m], so that the
indices do not depend on the length unit):

    min_singular_value   Q_MSV = sigma_6                    (0 when rank G < 6)
    isotropy             Q_GII = sigma_6 / sigma_1           (in [0, 1]; 1 isotropic)
    ellipsoid_volume     Q_VEW = sqrt(det(G G^T)) = sigma_1 ... sigma_6
                         (the volume of the wrench ellipsoid {G lambda : |lambda| <= 1},
                          up to the unit ball's constant pi^3/6)

Task-wrench margin (:func:`task_margin`): the largest s >= 0 such that EVERY wrench of
s * T (T = conv of the given task wrenches, e.g. the 64 corners of a box of forces and
moments) is held on top of the base load by the force problem (exact cones, torque limits,
f_min, max normal).  The set of loads the problem holds is convex, so s * T is held iff its
vertices are: s* = min over vertices v of capacity(problem, v, base).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..core.checks import check_matrix, check_vector
from ..errors import InputError
from ._types import ProblemSource
from .capacity import Capacity, CapacitySolver
from .quality import _grasp
from .wrench_space import default_torque_scale

__all__ = ["GraspIndices", "TaskMargin", "box_vertices", "grasp_indices", "task_margin"]


@dataclass(frozen=True)
class GraspIndices:
    """The grasp-matrix indices of :func:`grasp_indices` (module docstring for the maths).

    Attributes
    ----------
    min_singular_value : float
        Q_MSV = sigma_6 of the scaled grasp matrix [N per unit force] (0 when rank G < 6).
    isotropy : float
        Q_GII = sigma_6 / sigma_1, in [0, 1] (1: isotropic).
    ellipsoid_volume : float
        Q_VEW = sigma_1 ... sigma_6, the wrench ellipsoid's volume up to pi^3 / 6.
    torque_scale : float
        The length s [m] moments were divided by.
    """

    min_singular_value: float
    isotropy: float
    ellipsoid_volume: float
    torque_scale: float


def grasp_indices(grasp: ProblemSource, torque_scale: float | None = None) -> GraspIndices:
    """The indices Q_MSV, Q_GII, Q_VEW of the scaled grasp matrix (:class:`GraspIndices`);
    ``grasp``: a Grasp (or a problem / scenario built from one); ``torque_scale`` s [m]
    (default :func:`graspforce.analysis.default_torque_scale`)."""
    g = _grasp(grasp)
    s = default_torque_scale(g) if torque_scale is None else float(torque_scale)
    if not np.isfinite(s) or s <= 0:
        raise InputError(f"torque_scale must be a finite number [m] > 0, got {torque_scale!r}")
    G = g._grasp_matrix * np.array([1, 1, 1, 1 / s, 1 / s, 1 / s])[:, None]
    sv = np.linalg.svd(G, compute_uv=False)
    sv = np.where(sv > 1e-12 * sv[0], sv, 0.0)
    return GraspIndices(
        min_singular_value=float(sv[5]),
        isotropy=float(sv[5] / sv[0]),
        ellipsoid_volume=float(np.prod(sv[:6])),
        torque_scale=s,
    )


def box_vertices(half_widths: ArrayLike) -> np.ndarray:
    """The 64 corners (64, 6) of the box |f_k| <= a_k, |m_k| <= b_k, half_widths (6,)
    [N, N m] (a zero half-width collapses that axis)."""
    a = check_vector("half_widths [N, N m]", half_widths, 6)
    if np.any(a < 0) or not np.any(a > 0):
        raise InputError(f"half_widths must be >= 0 and not all zero, got {a.tolist()}")
    corners = np.array(list(itertools.product((-1.0, 1.0), repeat=6))) * a
    return np.unique(corners, axis=0)


@dataclass(frozen=True)
class TaskMargin:
    """``scale`` s* (inf when every vertex is unbounded; NaN when the base is infeasible),
    ``weakest``: index of the vertex that limits it, ``results``: capacity per vertex."""

    scale: float
    weakest: int
    vertices: np.ndarray
    results: list[Capacity]


def task_margin(
    problem_or_scenario: ProblemSource, task: ArrayLike, base: ArrayLike | None = None
) -> TaskMargin:
    """Largest scale of a task wrench set the grasp holds (see module docstring).

    ``task``: (k, 6) task wrenches (their convex hull is the set), or (6,) box half-widths.
    """
    arr = np.asarray(task, dtype=float) if np.ndim(task) else None
    if arr is not None and arr.shape == (6,):
        V = box_vertices(arr)
    else:
        V = check_matrix("task wrenches", task, (None, 6))
    solver = CapacitySolver(problem_or_scenario, base)
    res = [solver.solve(v) if np.any(v) else None for v in V]
    kept = [(i, r) for i, r in enumerate(res) if r is not None]
    if not kept:
        raise InputError("the task set is only the zero wrench")
    if any(r.status == "infeasible" for _, r in kept):
        return TaskMargin(float("nan"), -1, V, [r for _, r in kept])
    scales = np.array([r.scale if r.found else np.nan for _, r in kept])
    if np.isnan(scales).any():
        j = int(np.flatnonzero(np.isnan(scales))[0])
        return TaskMargin(float("nan"), kept[j][0], V, [r for _, r in kept])
    j = int(np.argmin(scales))
    return TaskMargin(float(scales[j]), kept[j][0], V, [r for _, r in kept])

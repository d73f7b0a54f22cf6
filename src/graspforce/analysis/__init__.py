"""Grasp analysis on the exact force problem: force closure, capacity, quality,
sensitivities, compliance.

A plain list of re-exports (the modules hold the code and the math).
"""

from __future__ import annotations

from ._types import HasProblem, ProblemSource
from .capacity import (
    Capacity,
    CapacitySensitivity,
    CapacitySolver,
    capacity,
    capacity_sensitivity,
)
from .capacity_map import CapacityMap, capacity_map, plot_capacity_map, sphere
from .closure import Diagnostics, diagnostics, force_closure_margin
from .compliance import (
    Compliance,
    compliance,
    contact_stiffness,
    controllable_internal_forces,
    grasp_stiffness,
    indeterminate_contacts,
    indeterminate_forces,
)
from .gradients import ActiveSet, Gradients, gradients
from .indices import GraspIndices, TaskMargin, box_vertices, grasp_indices, task_margin
from .quality import Epsilon, epsilon
from .wrench_space import WrenchSpace, default_torque_scale

__all__ = [
    "ActiveSet",
    "Capacity",
    "CapacityMap",
    "CapacitySensitivity",
    "CapacitySolver",
    "Compliance",
    "Diagnostics",
    "Epsilon",
    "Gradients",
    "GraspIndices",
    "HasProblem",
    "ProblemSource",
    "TaskMargin",
    "WrenchSpace",
    "box_vertices",
    "capacity",
    "capacity_map",
    "capacity_sensitivity",
    "compliance",
    "contact_stiffness",
    "controllable_internal_forces",
    "default_torque_scale",
    "diagnostics",
    "epsilon",
    "force_closure_margin",
    "gradients",
    "grasp_indices",
    "grasp_stiffness",
    "indeterminate_contacts",
    "indeterminate_forces",
    "plot_capacity_map",
    "sphere",
    "task_margin",
]

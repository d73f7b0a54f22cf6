"""Grasp analysis on the exact force problem: force closure, capacity, quality,
sensitivities, compliance.

A plain list of re-exports (the modules hold the code and the math).
"""

from __future__ import annotations

from .capacity import Capacity, CapacitySolver, capacity, capacity_sensitivity
from .capacity_map import CapacityMap, capacity_map, plot_capacity_map, sphere
from .closure import diagnostics, force_closure_margin
from .compliance import (
    Compliance,
    compliance,
    contact_stiffness,
    controllable_internal_forces,
    grasp_stiffness,
    indeterminate_contacts,
    indeterminate_forces,
)
from .gradients import Gradients, gradients
from .indices import TaskMargin, box_vertices, grasp_indices, task_margin
from .quality import Epsilon, epsilon
from .wrench_space import WrenchSpace, default_torque_scale

__all__ = [
    "Capacity",
    "CapacityMap",
    "CapacitySolver",
    "Compliance",
    "Epsilon",
    "Gradients",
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

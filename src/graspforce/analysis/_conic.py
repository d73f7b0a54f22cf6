"""The analysis layer's one door to the constraint assembly (:mod:`graspforce.core.conic_form`).

Every analysis that poses its own conic program (capacity, task margins) takes the force
problem's rows from :func:`constraint_rows`: equilibrium, torque limits (rows scaled to unit
1-norm), min/max normal forces and the exact SOC friction cones, exactly as the solvers see
them, plus Clarabel's settings and status mapping.
"""

from __future__ import annotations

from typing import Any

import clarabel

from ..core.conic_form import ConicForm, Rows, map_status, settings, status_name
from ..core.problem import ForceProblem

__all__ = ["Rows", "constraint_rows", "map_status", "new_solver", "settings", "status_name"]


def constraint_rows(problem: ForceProblem) -> Rows:
    """All rows A lambda + s = b of the problem for a zero load (b[:6] = -g sets one)."""
    return ConicForm(problem).rows()


def new_solver(P, q, A, b, cones, **overrides: Any) -> clarabel.DefaultSolver:
    """A Clarabel solver with graspforce's settings (data updates allowed)."""
    return clarabel.DefaultSolver(P, q, A, b, cones, settings(**overrides))

"""The argument types the analysis functions share."""

from __future__ import annotations

from typing import Protocol, runtime_checkable

from ..core.grasp import Grasp
from ..core.problem import ForceProblem

__all__ = ["HasProblem", "ProblemSource"]


@runtime_checkable
class HasProblem(Protocol):
    """A scenario (:mod:`graspforce.scenarios`): anything with a ``problem`` (a
    :class:`~graspforce.ForceProblem`); its ``weight`` (6,) [N, N m], when it has one, is
    the default base load."""

    problem: ForceProblem


#: what an analysis function analyses: a problem, a bare grasp (no Jacobian, no limits) or
#: a scenario
ProblemSource = ForceProblem | Grasp | HasProblem

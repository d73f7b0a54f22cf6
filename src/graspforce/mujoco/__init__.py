"""Hands from MuJoCo models (MJCF/URDF), contacts at a posture, MJCF export, a physics check.

MuJoCo is an optional extra (``pip install 'graspforce[mujoco]'``): importing this package
does not import it; the first function that needs it does, and raises
:class:`graspforce.errors.MissingExtraError` when it is not installed.

* :func:`load_hand` (:mod:`.hand`): joints, limits, torque limits, Jacobians.
* :func:`grasp_at` (:mod:`.contacts`): contacts found at a posture -> a scenario.
* :func:`export` (:mod:`.mjcf`): any graspforce scenario as an MJCF file.
* :func:`verify` (:mod:`.physics`): simulate the grasp with the computed forces: held or not.
* :func:`verify_plan` (:mod:`.trajectory`): simulate a manipulation plan: held the whole way?
* :func:`hold` (:mod:`.closed_loop`): the realtime solver in the loop while the load changes.
"""

from __future__ import annotations

import importlib

__all__ = [
    "HoldRecord",
    "MujocoHand",
    "MujocoScenario",
    "VerifyResult",
    "export",
    "grasp_at",
    "hold",
    "load_hand",
    "to_mjcf",
    "verify",
    "verify_plan",
]

_WHERE = {
    "HoldRecord": "closed_loop",
    "hold": "closed_loop",
    "MujocoHand": "hand",
    "load_hand": "hand",
    "MujocoScenario": "contacts",
    "grasp_at": "contacts",
    "export": "mjcf",
    "to_mjcf": "mjcf",
    "VerifyResult": "physics",
    "verify": "physics",
    "verify_plan": "trajectory",
}


def __getattr__(name: str):
    if name in _WHERE:
        return getattr(importlib.import_module(f"{__name__}.{_WHERE[name]}"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

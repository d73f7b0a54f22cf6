"""Grasp files: a grasp, its load and its limits described in JSON or YAML.

Schema (keys not listed are rejected, so that a typo is not silently ignored)::

    contacts:                      # required, a list of one or more contacts
      - position: [x, y, z]        # [m]
        normal: [nx, ny, nz]       # into the object, need not be unit
        mu: 0.6                    # friction coefficient > 0
        model: hard                # "hard" (default) or "soft"
        torsion: 0.005             # mu_t [m], required for soft
        tangent: [tx, ty, tz]      # optional direction of the frame's t axis
    wrench: [fx, fy, fz, mx, my, mz]   # required: load on the object [N, N m]
    center: [x, y, z]              # optional reference point of wrenches (default origin)
    jacobian: [[...], ...]         # optional, one row per force component (3 hard, 4 soft)
    torque_lower: [...]            # optional [N m], needs jacobian; null entries = unlimited
    torque_upper: [...]
    min_normal: 0.0                # optional [N], scalar or one per contact
    friction_safety: 1.0           # optional eta >= 1
    method: socp                   # optional default method for `graspforce solve`
    name: "..."                    # optional label

Numbers must be numbers: booleans, strings ("0.6") and integers beyond the float range are
refused, as are duplicate keys and YAML aliases; files are read by
:mod:`graspforce.io.textload` (JSON up to 16 MiB, YAML up to 2 MiB, libyaml when available).
Messages number contacts from 1.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..core.contact import Contact
from ..core.grasp import Grasp
from ..core.problem import ForceProblem
from ..errors import InputError
from .textload import load_data

__all__ = ["GraspFile", "load_grasp_file", "parse_grasp"]

_TOP_KEYS = {
    "contacts",
    "wrench",
    "center",
    "jacobian",
    "torque_lower",
    "torque_upper",
    "min_normal",
    "friction_safety",
    "method",
    "name",
    "description",
}
_CONTACT_KEYS = {"position", "normal", "mu", "model", "torsion", "tangent"}


@dataclass
class GraspFile:
    """A parsed grasp file: the problem, the load and the optional defaults it names."""

    problem: ForceProblem
    wrench: np.ndarray
    method: str | None
    name: str


_NUMERIC_TOP = ("wrench", "center", "jacobian", "min_normal", "friction_safety")
_NUMERIC_CONTACT = ("position", "normal", "mu", "torsion", "tangent")


def _numbers(value: Any, where: str, allow_null: bool = False) -> Any:
    """``value`` (a number or nested lists of numbers) with every number as a float.

    Booleans and strings are not numbers here (YAML reads ``yes`` as True, and "0.6" is a
    typo more often than a number); an integer beyond the float range is an error, not an
    OverflowError. ``allow_null``: None entries stay None (unlimited torque limits).
    """
    if isinstance(value, list):
        return [_numbers(v, where, allow_null) for v in value]
    if value is None and allow_null:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        kind = "null" if value is None else type(value).__name__
        raise InputError(f"{where}: expected a number, got {kind} {value!r}"[:200])
    try:
        return float(value)
    except OverflowError:
        raise InputError(
            f"{where}: the integer {str(value)[:20]}... is beyond the float range (~1.8e308)"
        ) from None


def _limits(value: Any, sign: float, where: str) -> Any:
    if value is None:
        return None
    if not isinstance(value, list):
        raise InputError(f"{where}: torque limits must be a list of numbers (null for unlimited)")
    value = _numbers(value, where, allow_null=True)
    return [sign * np.inf if v is None else v for v in value]


def _checked_numbers(mapping: dict, keys: tuple[str, ...], where: str) -> dict:
    """A copy of ``mapping`` whose numeric ``keys`` passed :func:`_numbers`."""
    out = dict(mapping)
    for k in keys:
        if mapping.get(k) is not None:
            out[k] = _numbers(mapping[k], f"{where}: {k!r}")
    return out


def _check_keys(mapping: dict, allowed: set[str], required: tuple[str, ...], where: str) -> None:
    """Reject unknown keys (a typo must not be silently ignored) and missing required ones."""
    unknown = set(mapping) - allowed
    if unknown:
        raise InputError(f"{where}: unknown key(s) {sorted(unknown)}; allowed: {sorted(allowed)}")
    for key in required:
        if key not in mapping:
            raise InputError(f"{where}: missing required key {key!r}")


def parse_grasp(data: Any, source: str = "grasp description") -> GraspFile:
    """Build a :class:`GraspFile` from an already-loaded mapping (see module docstring)."""
    if not isinstance(data, dict):
        raise InputError(f"{source}: the top level must be a mapping with 'contacts' and 'wrench'")
    _check_keys(data, _TOP_KEYS, ("contacts", "wrench"), source)
    top = _checked_numbers(data, _NUMERIC_TOP, source)
    raw_contacts = data["contacts"]
    if not isinstance(raw_contacts, list) or not raw_contacts:
        raise InputError(f"{source}: 'contacts' must be a non-empty list")
    contacts = []
    for i, rc in enumerate(raw_contacts):
        where = f"{source}: contact {i + 1}"  # user-facing: contacts count from 1
        if not isinstance(rc, dict):
            raise InputError(f"{where} must be a mapping")
        _check_keys(rc, _CONTACT_KEYS, ("position", "normal", "mu"), where)
        rc = _checked_numbers(rc, _NUMERIC_CONTACT, where)
        try:
            contacts.append(
                Contact(
                    rc["position"],
                    rc["normal"],
                    rc["mu"],
                    model=rc.get("model", "hard"),
                    torsion=rc.get("torsion"),
                    tangent=rc.get("tangent"),
                )
            )
        except InputError as e:
            raise type(e)(f"{where}: {e}") from e
    try:
        grasp = Grasp(contacts, center=top.get("center", (0.0, 0.0, 0.0)))
        problem = ForceProblem(
            grasp,
            jacobian=top.get("jacobian"),
            torque_lower=_limits(data.get("torque_lower"), -1.0, f"{source}: 'torque_lower'"),
            torque_upper=_limits(data.get("torque_upper"), +1.0, f"{source}: 'torque_upper'"),
            min_normal=top.get("min_normal", 0.0),
            friction_safety=top.get("friction_safety", 1.0),
        )
        wrench = problem.check_wrench(top["wrench"])
    except InputError as e:
        raise type(e)(f"{source}: {e}") from e
    method = data.get("method")
    if method is not None and not isinstance(method, str):
        raise InputError(f"{source}: 'method' must be a method name")
    return GraspFile(problem, wrench, method, str(data.get("name", source)))


def load_grasp_file(path: str | Path) -> GraspFile:
    """Read a grasp file (``.json``, ``.yaml`` or ``.yml``) into a :class:`GraspFile`."""
    return parse_grasp(load_data(path, "grasp file"), source=str(path))

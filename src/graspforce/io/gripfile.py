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
    actuation:                     # optional, needs jacobian: J^T lambda = A u + C eta + tau_0
      matrix: [[...], ...]         #   A (joints x actuators)
      lower: [...]                 #   actuator limits u_L, u_U; null entries = unlimited
      upper: [...]
      couplings: [[...], ...]      #   optional C (joints x couplings), forces free
      offset: [...]                #   optional tau_0 [N m], passive torques (springs)
    min_normal: 0.0                # optional [N], scalar or one per contact
    friction_safety: 1.0           # optional eta >= 1
    method: socp                   # optional default method for `graspforce solve`
    name: "..."                    # optional label

Numbers must be numbers: booleans, strings ("0.6"; YAML 1.1 reads ``1e-3`` without a dot as a
string) and integers beyond the float range are refused by the same checks the API uses
(:mod:`graspforce.core.checks`), in the same words; so are duplicate keys, YAML aliases and merge
keys; files are read by
:mod:`graspforce.io.textload` (JSON up to 16 MiB, YAML up to 2 MiB, libyaml when available).
Messages number contacts from 1.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..core.actuation import Actuation
from ..core.checks import COEFFICIENT_RANGE, MAX_COORDINATE, describe, first_non_number
from ..core.contact import Contact, contact_frames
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
    "actuation",
    "min_normal",
    "friction_safety",
    "method",
    "name",
    "description",
}
_CONTACT_KEYS = {"position", "normal", "mu", "model", "torsion", "tangent"}
_ACTUATION_KEYS = {"matrix", "lower", "upper", "couplings", "offset"}


@dataclass
class GraspFile:
    """A parsed grasp file: the problem, the load and the optional defaults it names."""

    problem: ForceProblem
    wrench: np.ndarray
    method: str | None
    name: str


def _limits(value: Any, sign: float, where: str) -> Any:
    """Torque limits with the file's ``null`` entries as -inf / +inf (no limit); the numbers
    themselves are checked by :class:`ForceProblem`, as for any API caller."""
    if value is None:
        return None
    if not isinstance(value, list):
        raise InputError(f"{where}: limits must be a list of numbers (null for unlimited)")
    return [sign * np.inf if v is None else v for v in value]


def _actuation(raw: Any, source: str) -> Actuation | None:
    """The ``actuation`` mapping as a :class:`graspforce.Actuation` (its numbers checked by
    the class itself, as for any API caller), or None when the file has none."""
    if raw is None:
        return None
    where = f"{source}: 'actuation'"
    if not isinstance(raw, dict):
        raise InputError(f"{where} must be a mapping with 'matrix', 'lower' and 'upper'")
    _check_keys(raw, _ACTUATION_KEYS, ("matrix", "lower", "upper"), where)
    try:
        return Actuation(
            raw["matrix"],
            _limits(raw["lower"], -1.0, "'actuation.lower'"),
            _limits(raw["upper"], +1.0, "'actuation.upper'"),
            couplings=raw.get("couplings"),
            offset=raw.get("offset"),
        )
    except InputError as e:
        raise type(e)(f"{where}: {e}") from e


def _key_list(keys: Any) -> str:
    """Keys of any YAML type (1 beside 'foo' cannot be sorted together), shown by repr."""
    shown = sorted(_short_repr(k) for k in keys)
    more = f", ... ({len(shown)} in all)" if len(shown) > 10 else ""
    return "[" + ", ".join(shown[:10]) + more + "]"


def _short_repr(value: Any) -> str:
    huge = isinstance(value, int) and value.bit_length() > 1023  # repr() may refuse it
    text = describe(value) if huge else repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _check_keys(mapping: dict, allowed: set[str], required: tuple[str, ...], where: str) -> None:
    """Reject unknown keys (a typo must not be silently ignored) and missing required ones."""
    unknown = [k for k in mapping if k not in allowed]
    if unknown:
        raise InputError(
            f"{where}: unknown key(s) {_key_list(unknown)}; allowed: {_key_list(allowed)}"
        )
    for key in required:
        if key not in mapping:
            raise InputError(f"{where}: missing required key {key!r}")


def _one_contact(rc: dict, where: str) -> Contact:
    """One contact through the API's own checks, its errors prefixed with where it is."""
    try:
        return Contact(
            rc["position"],
            rc["normal"],
            rc["mu"],
            model=rc.get("model", "hard"),
            torsion=rc.get("torsion"),
            tangent=rc.get("tangent"),
        )
    except InputError as e:
        raise type(e)(f"{where}: {e}") from e


def _number_rows(rows: list, n: int) -> np.ndarray | None:
    """``rows`` as an (n, 3) finite float array, or None when any row is not 3 numbers."""
    if first_non_number(rows) is not None:
        return None
    try:
        arr = np.array(rows, dtype=np.float64)
    except (TypeError, ValueError, OverflowError):
        return None
    return arr if arr.shape == (n, 3) and np.isfinite(arr).all() else None


def _coefficients(values: list) -> np.ndarray | None:
    """Friction coefficients as floats when every one is a number in COEFFICIENT_RANGE."""
    if first_non_number(values) is not None:
        return None
    try:  # a list where one number belongs (mu: [0.5]) is for Contact to explain
        arr = np.array(values, dtype=np.float64)
    except (TypeError, ValueError, OverflowError):
        return None
    low, high = COEFFICIENT_RANGE
    ok = arr.shape == (len(values),) and ((arr >= low) & (arr <= high)).all()
    return arr if ok else None


def _contacts_at_once(raw: list[dict]) -> list[Contact] | None:
    """The contacts of a file checked as arrays (the same rules as :class:`Contact`, one
    vectorised pass: 10^5 contacts in a second rather than a minute), or None when any
    contact breaks a rule; the caller then builds them one by one, which says which and why.
    """
    n = len(raw)
    models = [rc.get("model", "hard") for rc in raw]
    if any(not isinstance(md, str) or md not in ("hard", "soft") for md in models):
        return None
    positions = _number_rows([rc["position"] for rc in raw], n)
    normals = _number_rows([rc["normal"] for rc in raw], n)
    mu = _coefficients([rc["mu"] for rc in raw])
    torsion = [rc.get("torsion") for rc in raw]
    if positions is None or normals is None or mu is None:
        return None
    if np.abs(positions).max() > MAX_COORDINATE:
        return None
    if any(t is None for t, md in zip(torsion, models) if md == "soft"):
        return None
    given = [t for t in torsion if t is not None]
    if given and _coefficients(given) is None:
        return None
    has_tangent = [rc.get("tangent") is not None for rc in raw]
    tangents = None
    if any(has_tangent):
        rows = [rc["tangent"] for rc, has in zip(raw, has_tangent) if has]
        given_rows = _number_rows(rows, len(rows))
        if given_rows is None:
            return None
        tangents = np.full((n, 3), np.nan)
        tangents[np.array(has_tangent)] = given_rows
    frames, bad = contact_frames(normals, tangents)
    if bad.any():
        return None
    return [
        Contact._checked(
            positions[i],
            frames[i],
            float(mu[i]),
            models[i],
            None if torsion[i] is None else float(torsion[i]),
            raw[i].get("tangent"),
        )
        for i in range(n)
    ]


def _contacts(raw: Any, source: str) -> list[Contact]:
    if not isinstance(raw, list) or not raw:
        raise InputError(f"{source}: 'contacts' must be a non-empty list")
    for i, rc in enumerate(raw):
        where = f"{source}: contact {i + 1}"  # user-facing: contacts count from 1
        if not isinstance(rc, dict):
            raise InputError(f"{where} must be a mapping")
        _check_keys(rc, _CONTACT_KEYS, ("position", "normal", "mu"), where)
    contacts = _contacts_at_once(raw)
    if contacts is None:
        contacts = [_one_contact(rc, f"{source}: contact {i + 1}") for i, rc in enumerate(raw)]
    return contacts


def _name(data: dict, source: str) -> str:
    name = data.get("name", source)
    if isinstance(name, str):
        return name
    if isinstance(name, (int, float)) and first_non_number(name) is None:
        return str(name)
    raise InputError(f"{source}: 'name' must be text, got {describe(name)}")


def parse_grasp(data: Any, source: str = "grasp description") -> GraspFile:
    """Build a :class:`GraspFile` from an already-loaded mapping (see module docstring).

    Every number is checked by the API's own constructors (:class:`Contact`,
    :class:`Grasp`, :class:`ForceProblem`), so a bad value is refused in the same words as
    through the API, prefixed with the file and the contact.
    """
    if not isinstance(data, dict):
        raise InputError(f"{source}: the top level must be a mapping with 'contacts' and 'wrench'")
    _check_keys(data, _TOP_KEYS, ("contacts", "wrench"), source)
    contacts = _contacts(data["contacts"], source)
    method = data.get("method")
    if method is not None and not isinstance(method, str):
        raise InputError(f"{source}: 'method' must be a method name, got {describe(method)}")
    name = _name(data, source)
    actuation = _actuation(data.get("actuation"), source)
    try:
        grasp = Grasp(contacts, center=data.get("center", (0.0, 0.0, 0.0)))
        problem = ForceProblem(
            grasp,
            jacobian=data.get("jacobian"),
            torque_lower=_limits(data.get("torque_lower"), -1.0, "'torque_lower'"),
            torque_upper=_limits(data.get("torque_upper"), +1.0, "'torque_upper'"),
            actuation=actuation,
            min_normal=data.get("min_normal", 0.0),
            friction_safety=data.get("friction_safety", 1.0),
        )
        wrench = problem.check_wrench(data["wrench"])
    except InputError as e:
        raise type(e)(f"{source}: {e}") from e
    return GraspFile(problem, wrench, method, name)


def load_grasp_file(path: str | Path) -> GraspFile:
    """Read a grasp file (``.json``, ``.yaml`` or ``.yml``) into a :class:`GraspFile`."""
    return parse_grasp(load_data(path, "grasp file"), source=str(path))

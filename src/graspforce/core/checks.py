"""Input coercion helpers: convert to float64, check shape and finiteness, explain failures.

These run at the library's edges (constructors, ``solve``) and in the grasp-file loaders,
which call them rather than checks of their own, so that one bad value gets the same words
through the API and the command line; hot loops skip them.

A number is an ``int``, a ``float`` or a numpy integer/float: booleans (YAML reads ``yes`` as
True), text (``"0.6"``; YAML 1.1 reads ``1e-3`` and ``1.0e200`` as text: it wants ``1.0e-3``,
``1.0e+200``), ``None`` and integers
beyond the float range (~1.8e308) are refused with a message naming what was found.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ..errors import DimensionError, InputError

__all__ = [
    "COEFFICIENT_RANGE",
    "MAX_COORDINATE",
    "SMALLEST_NORMAL",
    "check_coefficient",
    "check_coordinates",
    "check_finite",
    "check_int",
    "check_matrix",
    "check_number",
    "check_positive",
    "check_vector",
    "describe",
    "first_non_number",
    "unit_vector",
]

#: Friction coefficients accepted (mu, and mu_t [m]): outside this range the cone scaling
#: (mu, 1/mu, 1/mu_t) and the certificate leave the double range (1/5e-324 is inf).
COEFFICIENT_RANGE = (1e-6, 1e6)

#: Largest |coordinate| [m] of a contact position or a grasp centre: moment arms beyond it
#: square past the double range in the cone and equilibrium arithmetic (1e6 m is 1,000 km).
MAX_COORDINATE = 1e6

#: Smallest positive normal double: a direction whose entries are all below it is made of
#: subnormals, with too few significant bits to say where it points.
SMALLEST_NORMAL = float(np.finfo(np.float64).tiny)


def describe(value: object) -> str:
    """A short, terminal-safe description of a value that is not a number: its kind and
    (truncated) repr, e.g. ``str '0.6'``, ``bool True``, ``null``, ``an integer of 400 digits``."""
    if value is None:
        return "null"
    if isinstance(value, int) and not isinstance(value, bool) and value.bit_length() > 1023:
        # str() of an int over 4300 digits raises; its bit length does not
        digits = int(value.bit_length() * math.log10(2)) + 1
        return f"an integer of about {digits} digits (beyond the float range, ~1.8e308)"
    text = repr(value)
    if len(text) > 60:
        text = text[:57] + "..."
    hint = ""
    if isinstance(value, str) and _is_float_text(value):
        hint = " (numbers must not be quoted)"
        if "e" in value.lower():  # PyYAML reads 1e-3 and 1.0e200 as text: YAML 1.1's rule
            hint = " (YAML 1.1 reads an exponent as a number only with a dot and a sign: "
            hint += "write 1.0e-3, 1.0e+200)"
    return f"{type(value).__name__} {text}{hint}"


def _is_float_text(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _not_a_number(value: object) -> bool:
    """True for what is not a number here (bool, text, None, containers, huge ints)."""
    if isinstance(value, (bool, np.bool_)):
        return True
    if isinstance(value, int):
        return value.bit_length() > 1023  # beyond the float range
    return not isinstance(value, (float, np.integer, np.floating))


def _all_numbers(value: object) -> bool:
    """True when ``value`` (nested lists/tuples/arrays) holds only numbers: the fast test
    (whole lists at a time by their set of types), before any index path is built."""
    stack = [value]
    while stack:
        obj = stack.pop()
        kind = type(obj)
        if kind is float:
            continue
        if kind is list or kind is tuple:
            kinds = set(map(type, obj))  # type: ignore[arg-type]
            if kinds <= _PLAIN_NUMBERS:
                if int in kinds and any(type(v) is int and v.bit_length() > 1023 for v in obj):
                    return False
                continue
            stack.extend(obj)  # type: ignore[arg-type]
        elif kind is np.ndarray:
            if obj.dtype.kind not in "fiu":  # type: ignore[union-attr]
                stack.extend(obj)  # type: ignore[arg-type]
        elif _not_a_number(obj):
            return False
    return True


_PLAIN_NUMBERS = {float, int}


def first_non_number(value: object) -> tuple[tuple[int, ...], object] | None:
    """(index path counting from 1, leaf) of the first entry of nested lists/tuples that is
    not a number, or None.  Iterative: deep nesting cannot overflow the stack."""
    if _all_numbers(value):
        return None
    stack: list[tuple[tuple[int, ...], object]] = [((), value)]
    while stack:
        where, obj = stack.pop()
        if isinstance(obj, (list, tuple)):
            stack.extend(((*where, i + 1), v) for i, v in reversed(list(enumerate(obj))))
        elif isinstance(obj, np.ndarray):
            if obj.dtype.kind not in "fiu":
                stack.extend(((*where, i + 1), v) for i, v in reversed(list(enumerate(obj))))
        elif _not_a_number(obj):
            return where, obj
    return None


def _as_array(name: str, value: object, what: str) -> np.ndarray:
    """``value`` as a float64 array, refusing non-numbers with their position."""
    if isinstance(value, np.ndarray) and value.dtype.kind in "fiu":
        return np.array(value, dtype=np.float64)
    bad = first_non_number(value)
    if bad is not None:
        where, leaf = bad
        at = f" at entry {', '.join(map(str, where))}" if where else ""
        raise InputError(f"{name} must be {what} of numbers; got {describe(leaf)}{at}")
    try:
        return np.array(value, dtype=np.float64)
    except (TypeError, ValueError, OverflowError) as e:  # ragged nesting
        raise InputError(f"{name} must be {what} of numbers (a regular array)") from e


def check_number(name: str, value: object, allowed: str = "a number") -> float:
    """``value`` as a float (possibly inf or NaN: range checks are the caller's), refusing
    what is not a number (see the module docstring) with ``{name} must be {allowed}, got ...``."""
    if isinstance(value, np.ndarray) and value.ndim == 0:
        value = value[()]
    if _not_a_number(value):
        raise InputError(f"{name} must be {allowed}, got {describe(value)}")
    return float(value)  # type: ignore[arg-type]


def check_finite(name: str, value: np.ndarray) -> np.ndarray:
    """Raise :class:`InputError` when ``value`` holds NaN or infinity."""
    if not np.all(np.isfinite(value)):
        raise InputError(f"{name} must contain only finite numbers, got {_short(value)}")
    return value


def _short(arr: np.ndarray) -> str:
    """An array's values for a message, at most a few of them."""
    flat = np.asarray(arr).ravel()
    if flat.size <= 12:
        return repr(np.asarray(arr).tolist())
    return f"{flat[:6].tolist()!r}... ({flat.size} values)"


def check_vector(
    name: str,
    value: object,
    length: int | None = None,
    *,
    finite: bool = True,
    allow_inf: bool = False,
) -> np.ndarray:
    """Return ``value`` as a float64 vector of ``length`` (any length if ``None``).

    ``allow_inf`` admits +/-inf (used for one-sided torque limits) but never NaN.
    """
    arr = _as_array(name, value, "a vector")
    if arr.ndim != 1:
        raise DimensionError(f"{name} must be a 1-D vector, got shape {arr.shape}")
    if length is not None and arr.shape[0] != length:
        raise DimensionError(f"{name} must have length {length}, got length {arr.shape[0]}")
    if allow_inf:
        if np.any(np.isnan(arr)):
            raise InputError(f"{name} must not contain NaN, got {_short(arr)}")
    elif finite:
        check_finite(name, arr)
    return arr


def check_matrix(
    name: str, value: object, shape: Sequence[int | None], *, finite: bool = True
) -> np.ndarray:
    """Return ``value`` as a float64 2-D array; ``None`` in ``shape`` means any size."""
    arr = _as_array(name, value, "a matrix")
    if arr.ndim != 2:
        raise DimensionError(f"{name} must be a 2-D matrix, got shape {arr.shape}")
    for axis, want in enumerate(shape):
        if want is not None and arr.shape[axis] != want:
            expected = "x".join("?" if s is None else str(s) for s in shape)
            raise DimensionError(f"{name} must have shape {expected}, got {arr.shape}")
    if finite and not np.all(np.isfinite(arr)):
        raise InputError(f"{name} must contain only finite numbers")
    return arr


def check_positive(name: str, value: object) -> float:
    """Return ``value`` as a finite float > 0."""
    x = check_number(name, value, "a finite number > 0")
    if not np.isfinite(x) or x <= 0.0:
        raise InputError(f"{name} must be a finite number > 0, got {value!r}")
    return x


def check_coefficient(name: str, value: object) -> float:
    """A friction coefficient (mu, or mu_t [m]) in :data:`COEFFICIENT_RANGE`."""
    low, high = COEFFICIENT_RANGE
    allowed = f"a finite number > 0 in [{low:g}, {high:g}]"
    x = check_number(name, value, allowed)
    if not (low <= x <= high):
        raise InputError(f"{name} must be {allowed}, got {value!r}")
    return x


def unit_vector(name: str, value: object, length: int = 3) -> np.ndarray:
    """``value`` / ||value||, finite, as a float64 vector of ``length``.

    Computed as u / ||u|| with u = value / max_i |value_i|, so that neither squaring
    overflows (1e200^2 = inf) nor underflows (1e-200^2 = 0): the answer is exact to
    round-off over the whole double range.  A zero vector, or one made only of subnormals
    (every |value_i| < 2.2e-308: too few significant bits to fix a direction), is refused.
    """
    v = check_vector(name, value, length)
    scale = float(np.abs(v).max()) if v.size else 0.0
    if scale == 0.0:
        raise InputError(f"{name} must be a non-zero vector, got {v.tolist()}")
    if scale < SMALLEST_NORMAL:
        raise InputError(
            f"{name} is too small to give a direction: every entry is below {SMALLEST_NORMAL:.3g} "
            f"(subnormal), got {v.tolist()}; scale it up (it need not be unit)"
        )
    u = v / scale
    return u / np.linalg.norm(u)


def check_int(
    name: str, value: object, low: int | None = None, high: int | None = None, *, hint: str = ""
) -> int:
    """Return ``value`` as an int in [low, high] (either bound optional).

    Python and numpy integers pass; bools, floats (even 3.0), strings and None do not, so a
    count given as 2.5 or True is an error rather than silently truncated.  ``hint`` is
    appended to the allowed range in the message (e.g. " (hard) / >= 4 (soft)").
    """
    allowed = "an integer"
    if high is None and low in (0, 1):
        allowed = "a non-negative integer" if low == 0 else "a positive integer"
    elif low is not None and high is not None:
        allowed += f" in [{low}, {high}]"
    elif low is not None:
        allowed += f" >= {low}"
    elif high is not None:
        allowed += f" <= {high}"
    allowed += hint
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise InputError(f"{name} must be {allowed}, got {value!r}")
    if (low is not None and value < low) or (high is not None and value > high):
        raise InputError(f"{name} must be {allowed}, got {value!r}")
    return int(value)


def check_coordinates(name: str, value: object) -> np.ndarray:
    """A (3,) point [m] as float64, each coordinate finite and within +/-MAX_COORDINATE."""
    point = check_vector(name, value, 3)
    if np.abs(point).max() > MAX_COORDINATE:
        raise InputError(
            f"{name} must have coordinates within +/-{MAX_COORDINATE:g} m, got "
            f"{np.array2string(point, precision=3)}"
        )
    return point

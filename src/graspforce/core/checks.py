"""Input coercion helpers: convert to float64, check shape and finiteness, explain failures.

These run at the library's edges (constructors, ``solve``); hot loops skip them.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..errors import DimensionError, InputError

__all__ = ["check_finite", "check_int", "check_matrix", "check_positive", "check_vector"]


def check_finite(name: str, value: np.ndarray) -> np.ndarray:
    """Raise :class:`InputError` when ``value`` holds NaN or infinity."""
    if not np.all(np.isfinite(value)):
        raise InputError(f"{name} must contain only finite numbers, got {value.tolist()!r}")
    return value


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
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise InputError(f"{name} must be a vector of numbers, got {value!r}") from e
    if arr.ndim != 1:
        raise DimensionError(f"{name} must be a 1-D vector, got shape {arr.shape}")
    if length is not None and arr.shape[0] != length:
        raise DimensionError(f"{name} must have length {length}, got length {arr.shape[0]}")
    if allow_inf:
        if np.any(np.isnan(arr)):
            raise InputError(f"{name} must not contain NaN, got {arr.tolist()!r}")
    elif finite:
        check_finite(name, arr)
    return arr


def check_matrix(
    name: str, value: object, shape: Sequence[int | None], *, finite: bool = True
) -> np.ndarray:
    """Return ``value`` as a float64 2-D array; ``None`` in ``shape`` means any size."""
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise InputError(f"{name} must be a matrix of numbers") from e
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
    try:
        x = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError) as e:
        raise InputError(f"{name} must be a positive number, got {value!r}") from e
    if not np.isfinite(x) or x <= 0.0:
        raise InputError(f"{name} must be a finite number > 0, got {value!r}")
    return x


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

"""Exceptions raised on purpose by graspforce.

Every error the library raises deliberately derives from :class:`GraspForceError`, so a
caller (or the command line) can tell "you gave me something wrong" from a bug.
"""

from __future__ import annotations

__all__ = [
    "DimensionError",
    "GraspForceError",
    "InputError",
    "MissingExtraError",
    "NoContactError",
    "SolverError",
    "UnknownMethodError",
]


class GraspForceError(Exception):
    """Base class of every error graspforce raises on purpose."""


class InputError(GraspForceError, ValueError):
    """A value given by the user is not allowed (non-finite, out of range, wrong kind)."""


class DimensionError(InputError):
    """An array has the wrong shape or length."""


class NoContactError(InputError):
    """The hand does not touch the object at the posture given, so there is no grasp."""


class UnknownMethodError(InputError, KeyError):
    """A solver method name that is not registered."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else ""


class SolverError(GraspForceError, RuntimeError):
    """A backend solver failed in a way that is not a property of the problem."""


class MissingExtraError(GraspForceError, ImportError):
    """An optional dependency (a pip "extra", e.g. ``graspforce[mujoco]``) is not installed.

    Raise it with a message naming the extra, or build the standard message with
    :meth:`named`: ``MissingExtraError.named("viz", "graspforce.viz.html")`` reads
    graspforce.viz.html needs the optional extra 'viz': pip install "graspforce[viz]".
    """

    extra: str | None = None

    @classmethod
    def named(
        cls, extra: str, feature: str = "this feature", detail: str = ""
    ) -> MissingExtraError:
        """The error for ``feature`` missing the extra ``extra`` (``detail``: the ImportError)."""
        message = f'{feature} needs the optional extra {extra!r}: pip install "graspforce[{extra}]"'
        err = cls(f"{message} ({detail})" if detail else message)
        err.extra = extra
        return err

"""The contact models, hard finger (HF) and soft finger (SF): one owner for their shared rules.

A hard contact transmits lambda_i = [l_n, l_t, l_o] (3 components), a soft one adds the moment
l_m [N m] about the normal (4 components).  Stacked, contact i's block of lambda starts at
``offsets(models)[i]``.  :class:`ContactModel` is a ``str`` enum: it equals, prints and
serialises as the public strings ``"hard"`` and ``"soft"`` that ``model=`` takes.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from enum import StrEnum

import numpy as np

from ..errors import InputError

__all__ = ["ContactModel", "block_offsets", "offsets", "sizes"]


class ContactModel(StrEnum):
    """A contact model: ``HARD`` (point contact with friction) or ``SOFT`` (adds torsion)."""

    HARD = "hard"
    SOFT = "soft"

    @classmethod
    def parse(cls, value: object, what: str = "contact model") -> ContactModel:
        """``value`` as a ContactModel; InputError naming ``what`` unless "hard" or "soft"."""
        try:
            return cls(value)
        except ValueError:
            raise InputError(f"{what} must be 'hard' or 'soft', got {value!r}") from None

    @property
    def soft(self) -> bool:
        """True for a soft finger (a torsion component l_m)."""
        return self is ContactModel.SOFT

    @property
    def size(self) -> int:
        """Number of force components: 3 (hard: n, t, o) or 4 (soft: n, t, o, m)."""
        return 4 if self is ContactModel.SOFT else 3

    @property
    def components(self) -> tuple[str, ...]:
        """Names of the force components in order: ("n", "t", "o"(, "m"))."""
        return ("n", "t", "o", "m") if self is ContactModel.SOFT else ("n", "t", "o")

    @property
    def kind(self) -> int:
        """The compiled kernels' integer code: 0 hard, 1 soft."""
        return 1 if self is ContactModel.SOFT else 0


def sizes(models: Iterable[str]) -> np.ndarray:
    """(n_c,) force components per contact (3 hard, 4 soft) for models "hard"/"soft"."""
    return np.array([ContactModel(md).size for md in models], dtype=int)


def block_offsets(block_sizes: Sequence[int]) -> np.ndarray:
    """Start index of each contact's block in the stacked lambda, plus the total (n_c + 1,)."""
    return np.concatenate([[0], np.cumsum(block_sizes)]).astype(int)


def offsets(models: Iterable[str]) -> np.ndarray:
    """(n_c + 1,) start of each contact's block in the stacked lambda, plus the total."""
    return block_offsets(sizes(models))

"""What a grasp argument names: a paper grasp (``"tip"``, ``"tripod:soft"``) or a grasp file.

The one place where the ``NAME[:MODEL]`` spelling is parsed (the command line and
:func:`graspforce.robustness.robustness` both read it).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..errors import InputError
from ..names import PAPER_GRASPS as GRASPS

__all__ = ["GRASP_FILE_SUFFIXES", "MODELS", "PaperGraspName", "is_paper_grasp", "parse_source"]

MODELS = ("hard", "soft")
GRASP_FILE_SUFFIXES = (".json", ".yaml", ".yml")


@dataclass(frozen=True)
class PaperGraspName:
    """A paper grasp and its contact model, e.g. ``tripod:soft``."""

    name: str
    model: str

    def __str__(self) -> str:
        return f"{self.name}:{self.model}"


def is_paper_grasp(text: str) -> bool:
    """True when ``text`` reads ``NAME`` or ``NAME:MODEL`` with NAME a paper grasp."""
    return isinstance(text, str) and text.partition(":")[0] in GRASPS


def parse_source(text: str, default_model: str = "hard") -> PaperGraspName | Path:
    """``"tip"`` -> PaperGraspName("tip", default_model); ``"cylinder:soft"`` ->
    PaperGraspName("cylinder", "soft"); anything else is taken as a grasp file's path.

    A paper grasp name wins over a same-named file or directory, unless the text ends in a
    grasp-file suffix (``.json``, ``.yaml``, ``.yml``). Raises InputError for an unknown
    model (``tip:rubber``) or a text that is neither.
    """
    if not isinstance(text, str) or not text:
        raise InputError(f"a grasp is a paper grasp name or a grasp file path, got {text!r}")
    path = Path(text)
    name, sep, model = text.partition(":")
    if name in GRASPS and path.suffix.lower() not in GRASP_FILE_SUFFIXES:
        model = model if sep else default_model
        if model not in MODELS:
            raise InputError(f"contact model must be 'hard' or 'soft', got {model!r} (in {text!r})")
        return PaperGraspName(name, model)
    if path.suffix.lower() in GRASP_FILE_SUFFIXES or path.is_file():
        return path
    if path.exists():  # a directory, FIFO or device: say what it is, not "neither"
        from .textload import not_regular_kind

        raise InputError(
            f"{text!r} is {not_regular_kind(path)}, not a grasp file (.json/.yaml) nor a "
            f"paper grasp; paper grasps: {', '.join(GRASPS)} (optionally :hard or :soft)"
        )
    raise InputError(
        f"{text!r} is neither a grasp file (.json/.yaml) nor a paper grasp; "
        f"paper grasps: {', '.join(GRASPS)} (optionally :hard or :soft)"
    )

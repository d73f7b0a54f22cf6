"""Writing output files atomically: a failure never leaves a half-written file behind.

Everything is written to a temporary file in the destination's directory (same file system)
and moved into place with :func:`os.replace`, which is atomic on POSIX and Windows.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable
from pathlib import Path

from ..errors import InputError

__all__ = ["atomic_write", "ensure_writable_dir", "save_figure", "write_text"]


def ensure_writable_dir(path: str | os.PathLike[str], what: str = "output directory") -> Path:
    """Create ``path`` (and parents) if needed and prove a file can be written there.

    A probe file is created and removed (``os.access`` says yes to root whatever the
    permissions say).  Raises :class:`InputError` before any work is done when it cannot.
    """
    d = Path(path)
    try:
        if d.exists() and not d.is_dir():
            raise InputError(f"{what} {str(d)!r} exists and is not a directory")
        d.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(dir=d, prefix=".probe-", suffix=".tmp")
        os.close(fd)
        os.unlink(probe)
    except OSError as e:
        raise InputError(f"cannot write to {what} {str(d)!r}: {e.strerror or e}") from e
    return d


def _file_mode() -> int:
    """The mode ``open(path, "w")`` would give a new file: 0o666 minus the umask."""
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


def atomic_write(path: str | os.PathLike[str], write: Callable[[str], None]) -> Path:
    """Call ``write(tmp_path)`` then move the temporary file onto ``path``.

    The temporary file gets the permissions a plain ``open`` would have given (mkstemp's
    are owner-only), so results stay readable by the user's group as usual.
    """
    path = Path(path)
    ensure_writable_dir(path.parent if str(path.parent) else Path("."))
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=path.suffix)
    os.close(fd)
    try:
        write(tmp)
        os.chmod(tmp, _file_mode())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


def write_text(path: str | os.PathLike[str], text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    return atomic_write(path, lambda tmp: Path(tmp).write_text(text, encoding="utf-8"))


def save_figure(fig, path: str | os.PathLike[str], *, close: bool = False, **kwargs) -> Path:
    """``fig.savefig`` to ``path`` atomically (format from the suffix, default dpi 110);
    ``close`` closes the figure afterwards, also when saving fails."""
    kwargs.setdefault("dpi", 110)
    if close:
        import matplotlib.pyplot as plt

        try:
            return save_figure(fig, path, **kwargs)
        finally:
            plt.close(fig)
    fmt = Path(path).suffix.lstrip(".") or "png"
    return atomic_write(path, lambda tmp: fig.savefig(tmp, format=fmt, **kwargs))

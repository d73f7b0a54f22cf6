"""The ``graspforce`` command line.

Each sub-command lives in its own module of this package exposing ``add_parser(subparsers)``
and ``run(args) -> int``.  Exit codes: 0 success, 1 infeasible problem, 2 bad input,
130 interrupted, 141 when the reader of stdout went away (``graspforce solve ... | head -1``:
no BrokenPipeError traceback, as a process ended by SIGPIPE). Errors the library raises on
purpose (:class:`graspforce.GraspForceError`) are printed as one line on stderr, never as a
traceback.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from collections.abc import Sequence

from .. import __version__
from ..errors import GraspForceError
from .safe_text import terminal_safe

__all__ = ["main"]

_COMMANDS = ("solve", "compare", "show", "study", "report", "robustness", "track")
_COMMANDS += ("export", "verify", "controls")  # graspforce.mujoco
_COMMANDS += ("analyze",)  # graspforce.analysis
_COMMANDS += ("warmup",)  # realtime kernel compile


class _Parser(argparse.ArgumentParser):
    """argparse exits with 2 on bad usage already; keep its message short and ours."""


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="graspforce",
        description="Optimal grasping forces for multi-fingered hands (Cloutier & Yang 2018).",
    )
    parser.add_argument("--version", action="version", version=f"graspforce {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for name in _COMMANDS:
        try:
            module = importlib.import_module(f"{__name__}.{name}_cmd")
        except ModuleNotFoundError as e:
            if e.name == f"{__name__}.{name}_cmd":
                continue  # command not part of this build
            raise
        p = module.add_parser(sub)
        p.add_argument(
            "-q", "--quiet", action="store_true", help="no status lines on stderr while it works"
        )
        p.set_defaults(_run=module.run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    from ..threads import limit_blas_threads
    from .common import set_quiet

    set_quiet(args.quiet)

    limit_blas_threads(1)
    try:
        code = int(args._run(args))
        sys.stdout.flush()  # a closed pipe shows here, not at interpreter exit
        return code
    except GraspForceError as e:
        # one line, whatever user text the message quotes (names, paths, keys)
        print(f"graspforce {args.command}: error: {terminal_safe(e)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        _silence_stdout()
        return 141


def _silence_stdout() -> None:
    """Point stdout at /dev/null so that Python's final flush cannot raise again."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):  # no real stdout file descriptor (e.g. captured)
        pass


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

"""``graspforce warmup``: compile the real-time kernel now (once per install)."""

from __future__ import annotations

import argparse


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    return sub.add_parser(
        "warmup",
        help="compile the real-time kernel ahead of the first solve (once per install)",
        description="Compile graspforce's numba real-time kernel (or load it from numba's "
        "on-disk cache) so that the first RealtimeSolver, gf.track, gf.solve_many or "
        "method='realtime' solve does not stall. Exit 0 on success.",
    )


def run(args: argparse.Namespace) -> int:
    from ..realtime.warmup import warmup
    from .common import status

    # numba's on-disk cache makes a second run load in about a second
    status("compiling the real-time kernel (numba: about a minute after an install)")
    seconds = warmup()
    print(f"real-time kernel ready ({seconds:.1f} s)")
    from ..solvers._ipm_kernel import ensure_compiled

    status("compiling the nonlinear interior-point loop (numba: about a minute after an install)")
    print(f"nonlinear interior-point loop ready ({ensure_compiled():.1f} s)")
    return 0

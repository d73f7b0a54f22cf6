"""``graspforce warmup``: compile the real-time kernel now (once per install)."""

from __future__ import annotations

import argparse


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    return sub.add_parser(
        "warmup",
        help="compile every numba kernel now (once per install)",
        description="Compile graspforce's numba kernels (or load them from numba's on-disk "
        "cache) in this process: the real-time kernel, gf.solve_many's batch kernel and "
        "nonlinear's interior-point loop. Without it, a first use whose kernel is not cached "
        "starts one background compile and answers with socp (or the interpreted loop) "
        "meanwhile (GRASPFORCE_COMPILE=sync waits instead). Exit 0 on success.",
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

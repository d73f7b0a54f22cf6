"""The first-use compile of the real-time kernel is announced, and `graspforce warmup` runs."""

from __future__ import annotations

import io
import time

import pytest

import graspforce.realtime.notice as W
from graspforce.cli import main


def test_notice_once_when_slow_and_never_when_fast(monkeypatch):
    monkeypatch.setattr(W, "NOTICE_AFTER", 0.05)
    monkeypatch.setattr(W, "_noticed", False)
    out = io.StringIO()
    with W.compile_notice(out):
        pass  # fast: a cached kernel
    assert out.getvalue() == ""
    with W.compile_notice(out):
        time.sleep(0.3)  # slow: numba compiling
    assert out.getvalue().count("\n") == 1 and "graspforce warmup" in out.getvalue()
    with W.compile_notice(out):
        time.sleep(0.3)
    assert out.getvalue().count("\n") == 1  # once per process


def test_warmup_command(capsys):
    assert main(["warmup"]) == 0
    assert "real-time kernel ready" in capsys.readouterr().out


@pytest.mark.slow
def test_warmup_compiles_the_batch_kernel_too():
    """In a fresh process, warmup leaves both compiled entry points ready (solve_one for
    RealtimeSolver, solve_chunk for gf.solve_many), loaded from numba's cache or compiled."""
    import os
    import subprocess
    import sys

    code = (
        "from graspforce.realtime.warmup import warmup; warmup()\n"
        "from graspforce.realtime import batch_setup, kernel\n"
        "print(len(kernel.solve_one.signatures), len(batch_setup.solve_chunk.signatures))\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=os.environ, check=True
    ).stdout.split()
    assert out == ["1", "1"]

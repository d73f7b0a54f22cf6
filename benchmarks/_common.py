"""Shared helpers of the benchmark scripts: timing statistics, seeded random problems and the
paper grasps' load streams."""

from __future__ import annotations

import sys
import time
from collections.abc import Callable, Iterable
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from _random_grasps import random_grasp

__all__ = ["latency_stats", "random_grasp", "time_calls"]


def time_calls(fn: Callable[[np.ndarray], object], loads: Iterable[np.ndarray]) -> np.ndarray:
    """Wall-clock seconds of ``fn(load)`` per load (perf_counter)."""
    out = []
    for g in loads:
        t0 = time.perf_counter()
        fn(g)
        out.append(time.perf_counter() - t0)
    return np.array(out)


def latency_stats(seconds: np.ndarray) -> dict[str, float]:
    """Median, p99 and max [ms]."""
    ms = 1e3 * np.asarray(seconds)
    return {
        "median_ms": float(np.median(ms)),
        "p99_ms": float(np.percentile(ms, 99)),
        "max_ms": float(ms.max()),
    }

"""benchmarks/newton_replica.py repeats the compiled kernel's Newton loop step for step: a
change to the kernel's loop that the replica does not follow fails here, so the tool that
studies the slow loads keeps telling the truth about them."""

from __future__ import annotations

import sys

import numpy as np
import pytest

import graspforce.scenarios as scenarios
from _paths import BENCHMARKS

sys.path.insert(0, str(BENCHMARKS))
from newton_replica import replay


@pytest.mark.parametrize(
    "grasp, model, order", [("cylinder", "soft", "random"), ("tripod", "soft", "sweep"),
                            ("tip", "hard", "random")]
)  # fmt: skip
def test_replica_counts_equal_the_kernels(grasp, model, order):
    sc = scenarios.paper_grasp(grasp, model)
    loads = scenarios.loads(grasp)
    if order == "random":
        loads = np.random.default_rng(2026).permutation(loads)
    rows = [r for r in replay(sc.problem, loads[:300]) if "it" in r]
    assert len(rows) > 200
    assert sum(r["it"] > 2 for r in rows) > 50  # loads that take Newton steps, not just reuse
    # the chord step (the last factor of H reused) is exercised, so its rule is checked too
    assert sum(any(step.chord for step in r["trace"]) for r in rows) > 50
    for r in rows:
        assert (r["it"], r["trials"]) == (r["kernel_it"], r["kernel_trials"]), r["g"]

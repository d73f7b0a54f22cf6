"""Shared test set-up: one BLAS thread, a headless matplotlib, the optional extras' skips
(tests/_extras.py) and the numba kernels compiled once per session, outside any test."""

import os

# one BLAS thread for tiny matrices (see graspforce.threads); set before numpy loads it
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("MPLBACKEND", "Agg")
# compile numba kernels in-process (graspforce.compiling): no background compiles, so what a
# test sees does not depend on timing (tests/realtime/test_compiling.py tests the background mode)
os.environ.setdefault("GRASPFORCE_COMPILE", "sync")

import matplotlib
import numpy as np
import pytest

from _extras import missing
from graspforce.threads import limit_blas_threads

matplotlib.use("Agg")
limit_blas_threads(1)


def pytest_runtest_setup(item: pytest.Item) -> None:
    """Skip a test whose extra's marker (cvxpy, mujoco, browser) names a missing package."""
    for marker in item.iter_markers():
        reason = missing(marker.name)
        if reason:
            pytest.skip(reason)


# -- the numba kernels, compiled before the tests that time or sample them -------------------
# numba compiles a kernel on its first call in a process (tens of seconds after an install,
# ~1 s when its on-disk cache loads). These session fixtures make that first call, through the
# public entry points only, so no single test's time holds a compile. A test (or a module's
# pytestmark) asks for them with @pytest.mark.usefixtures("compiled_..."); a run that selects
# none of those tests compiles nothing.


def _tiny_problem():
    """Two opposed hard fingers and a soft one with torque limits: every contact kind."""
    import graspforce as gf

    contacts = [
        gf.Contact([0.0, -0.02, 0.0], [0.0, 1.0, 0.0], mu=0.8),
        gf.Contact([0.0, 0.02, 0.0], [0.0, -1.0, 0.0], mu=0.8, model="soft", torsion=0.005),
        gf.Contact([0.02, 0.0, 0.0], [-1.0, 0.0, 0.0], mu=0.8),
    ]
    limits = 5.0 * np.ones(3)
    problem = gf.ForceProblem(
        gf.Grasp(contacts), jacobian=np.eye(10)[:, :3], torque_lower=-limits, torque_upper=limits
    )
    return problem, np.array([0.0, 0.0, -1.0, 0.0, 0.0, 0.0])


@pytest.fixture(scope="session")
def compiled_realtime() -> None:
    """The real-time kernel and gf.solve_many's batch kernel (graspforce warmup)."""
    from graspforce.realtime.warmup import warmup

    warmup()


@pytest.fixture(scope="session")
def compiled_nonlinear() -> None:
    """method="nonlinear"'s interior-point loop, by one small solve."""
    import graspforce as gf

    problem, load = _tiny_problem()
    assert gf.solve(problem, load, method="nonlinear").found


@pytest.fixture(scope="session")
def compiled_rnn() -> None:
    """method="rnn"'s output layer (with the real-time cone projections it calls), by one
    solve (numba keeps no disk cache of the layer: once per process)."""
    import graspforce as gf

    problem, load = _tiny_problem()
    assert gf.solve(problem, load, method="rnn").found


@pytest.fixture(scope="session")
def compiled_kernels(compiled_realtime: None, compiled_nonlinear: None, compiled_rnn: None) -> None:
    """Every numba kernel a method of gf.methods() runs (for tests that run them all)."""

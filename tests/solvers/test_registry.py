"""The solver registry: explicit solvers, one bounded weak-keyed cache."""

from __future__ import annotations

import gc
import threading

import numpy as np
import pytest

import graspforce as gf
from graspforce.errors import MissingExtraError
from graspforce.solvers import registry


def _grasp():
    c1 = gf.Contact([0, -0.01, 0], [0, 1, 0], mu=0.6)
    c2 = gf.Contact([0, 0.01, 0], [0, -1, 0], mu=0.6)
    return gf.Grasp([c1, c2])


G_LOAD = [0, 0, -0.981, 0, 0, 0]


def test_get_solver_new_each_call_and_no_state_on_data():
    grasp = _grasp()
    p = gf.ForceProblem(grasp)
    before = (set(vars(p)), set(vars(grasp)))
    assert gf.get_solver(p, "socp") is not gf.get_solver(p, "socp")
    gf.solve(p, G_LOAD)
    gf.solve(grasp, G_LOAD)
    derived = {"normal_index", "weights", "_pinv_rank", "cone_scaling", "joint_scale", "limit_rows"}
    assert (set(vars(p)) - before[0]) <= derived  # cached_property values only
    assert not any("solver" in k or "problem" in k for k in set(vars(grasp)) - before[1])


def test_cache_is_weak_and_bounded():
    registry.clear_cache()
    problems = [gf.ForceProblem(_grasp()) for _ in range(registry.MAX_PROBLEMS + 5)]
    for p in problems:
        gf.solve(p, G_LOAD)
    assert len(registry._CACHE) == registry.MAX_PROBLEMS
    registry.clear_cache()
    p = gf.ForceProblem(_grasp())
    gf.solve(p, G_LOAD)
    assert len(registry._CACHE) == 1
    registry.clear_cache()  # the cached solver holds p: dropping the entry frees it
    del p
    gc.collect()
    assert len(registry._CACHE) == 0


def test_cached_solver_per_thread():
    p = gf.ForceProblem(_grasp())
    out = []

    def work():
        out.append(gf.solve(p, G_LOAD).lam)

    threads = [threading.Thread(target=work) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(out) == 4 and all(np.array_equal(out[0], x) for x in out)


def test_realtime_is_listed_lazily():
    """gf.methods() names realtime before its backend is imported; asking for the method
    imports the module register_lazy named, and that registers the class under the name."""
    import subprocess
    import sys

    code = (
        "import sys, graspforce as gf\n"
        "from graspforce.solvers.registry import solver_class\n"
        "backend = 'graspforce.solvers.realtime'\n"
        "listed, loaded = 'realtime' in gf.methods(), backend in sys.modules\n"
        "cls = solver_class('realtime')\n"
        "print(listed, loaded, backend in sys.modules, cls.__module__, cls.name)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == [
        "True", "False", "True", "graspforce.solvers.realtime", "realtime"
    ]  # fmt: skip


def test_unknown_method_and_bad_options():
    with pytest.raises(gf.errors.UnknownMethodError, match="available methods"):
        gf.solve(_grasp(), G_LOAD, method="nope")
    with pytest.raises(gf.errors.InputError, match="simple values"):
        gf.solve(_grasp(), G_LOAD, method="socp", max_iter=[1])


def test_solution_has_check_and_no_verify_alias():
    """``Solution.check`` is the constraint check; ``verify`` is only ``gf.verify`` (MuJoCo)."""
    sol = gf.solve(_grasp(), G_LOAD)
    assert sol.check() is True
    assert not hasattr(sol, "verify")


def test_missing_extra_error_names_the_extra():
    e = MissingExtraError.named("viz", "graspforce.viz.html")
    assert isinstance(e, ImportError) and isinstance(e, gf.GraspForceError)
    assert 'pip install "graspforce[viz]"' in str(e)


def test_old_import_paths():
    from graspforce.core.solution import TOLERANCES, Solution
    from graspforce.core.solution import Solution as S2

    assert Solution is S2 is gf.Solution and "equilibrium" in TOLERANCES


def test_solving_does_not_import_the_realtime_backend():
    """realtime is registered lazily: numba loads only when method="realtime" is used."""
    import subprocess
    import sys

    code = (
        "import sys, graspforce as gf\n"
        "c = [gf.Contact([0, -0.01, 0], [0, 1, 0], 0.6),\n"
        "     gf.Contact([0, 0.01, 0], [0, -1, 0], 0.6)]\n"
        "gf.solve(gf.Grasp(c), [0, 0, -1, 0, 0, 0])\n"
        "assert 'realtime' in gf.methods()\n"
        "print('numba' in sys.modules, 'graspforce.realtime' in sys.modules)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]

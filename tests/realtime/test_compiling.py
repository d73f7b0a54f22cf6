"""First use without waiting on numba (graspforce.compiling, graspforce.numba_cache).

The suite itself runs with GRASPFORCE_COMPILE=sync (tests/conftest.py); the background mode
is tested here: on small numba functions in fresh processes (an empty NUMBA_CACHE_DIR per
test), through fake targets in-process (the answers given while a kernel compiles), and once
end to end on the real-time kernel (slow: it compiles the kernel in the background).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

import graspforce as gf
import graspforce.compiling as C
from graspforce import numba_cache
from graspforce.errors import InputError

SRC = str(Path(gf.__file__).resolve().parents[1])
_TINY = """
from numba import njit


@njit(cache=True)
def f(x):
    return x + {step}


def warm():
    f(1.0)
"""


def _tiny_module(folder: Path, step: float = 1.0) -> None:
    (folder / "tinyk.py").write_text(_TINY.format(step=step))


def _run(code: str, folder: Path, mode: str = "background", timeout: float = 300) -> dict:
    """Run ``code`` in a fresh process with numba's cache in ``folder``/cache; the last
    stdout line is JSON."""
    env = dict(
        os.environ,
        NUMBA_CACHE_DIR=str(folder / "cache"),
        PYTHONPATH=os.pathsep.join((str(folder), SRC)),
        GRASPFORCE_COMPILE=mode,
    )
    out = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        env=env,
        capture_output=True,
        text=True,
        timeout=timeout,
        check=False,
    )
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout.strip().splitlines()[-1])


def _wait_gone(pid: int, timeout: float = 900) -> None:
    """Wait until process ``pid`` (a detached background compile) has ended."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return
        time.sleep(0.5)
    raise AssertionError(f"background compile {pid} still running after {timeout} s")


# ---------------------------------------------------------------------- the mode
def test_mode_from_the_environment_and_forced(monkeypatch):
    monkeypatch.delenv(C.ENV, raising=False)
    assert C.mode() == "background"
    monkeypatch.setenv(C.ENV, " Sync ")
    assert C.mode() == "sync"
    with C.forced("off"):
        assert C.mode() == "off"
    assert C.mode() == "sync"
    monkeypatch.setenv(C.ENV, "later")
    with pytest.raises(InputError, match="GRASPFORCE_COMPILE='later' is not a compile mode"):
        C.mode()
    with pytest.raises(InputError, match="compile mode 'fast'"):
        with C.forced("fast"):
            pass


def test_an_unknown_numba_cache_means_compile_here(monkeypatch):
    """Whatever cannot be asked gives None, and the target then compiles in-process (as
    before graspforce.compiling) instead of answering another way forever."""
    assert numba_cache.is_cached(object()) is None
    assert numba_cache.cache_dir(object()) is None
    target = C.Target("nothing", "no kernel", lambda: (object(),), "os:getpid")
    monkeypatch.setenv(C.ENV, "background")
    assert target.cached() is None
    assert target.ready() and target._pid is None  # no background process was started


# ---------------------------------------------------------------------- the probe
def test_is_cached_follows_numbas_cache(tmp_path):
    """False before the first compile, True after it (in a later process too), False again
    when the source changes (numba's cache is then stale)."""
    _tiny_module(tmp_path)
    code = """
        import json, tinyk
        from graspforce.numba_cache import cache_dir, is_cached
        before = is_cached(tinyk.f)
        tinyk.warm()
        print(json.dumps([before, is_cached(tinyk.f), cache_dir(tinyk.f)]))
    """
    before, after, folder = _run(code, tmp_path, "sync")
    assert (before, after) == (False, True)
    assert folder.startswith(str(tmp_path / "cache"))
    probe = "import json, tinyk\nfrom graspforce.numba_cache import is_cached\n"
    probe += "print(json.dumps(is_cached(tinyk.f)))"
    assert _run(probe, tmp_path, "sync") is True
    time.sleep(0.01)
    _tiny_module(tmp_path, step=2.0)  # another function: the cached compile is stale
    assert _run(probe, tmp_path, "sync") is False


# ---------------------------------------------------------------------- the process
_TARGET = """
    import json, time, tinyk
    import graspforce.compiling as C
    target = C.Target("tiny", "tiny kernel", lambda: (tinyk.f,), "tinyk:warm")
    other = C.Target("tiny", "tiny kernel", lambda: (tinyk.f,), "tinyk:warm")
    first = target.ready()
    note = target.note()
    second = other.ready()  # another caller of the same kernel: no second compile
    pids = [target._pid, other._pid]
    end = time.monotonic() + 240
    while not target.ready() and time.monotonic() < end:
        time.sleep(0.1)
    print(json.dumps([first, second, note, pids, target.ready(), target.cached()]))
"""


def test_background_compile_fills_the_cache_once(tmp_path):
    _tiny_module(tmp_path)
    first, second, note, pids, ready, cached = _run(_TARGET, tmp_path)
    assert first is False and second is False
    assert note.startswith(f"compiling in the background (pid {pids[0]}")
    assert pids[0] > 0 and pids[1] == pids[0]
    assert ready and cached
    log = next((tmp_path / "cache").rglob("graspforce-tiny.log")).read_text()
    assert log.count("graspforce: compiled tiny") == 1
    # the next process finds the kernel cached: no process, ready at once
    again = "import json, tinyk\nimport graspforce.compiling as C\n"
    again += "t = C.Target('tiny', 'tiny kernel', lambda: (tinyk.f,), 'tinyk:warm')\n"
    again += "print(json.dumps([t.ready(), t._pid]))"
    assert _run(again, tmp_path) == [True, None]


def test_off_never_starts_a_process(tmp_path):
    _tiny_module(tmp_path)
    code = """
        import json, tinyk
        import graspforce.compiling as C
        t = C.Target("tiny", "tiny kernel", lambda: (tinyk.f,), "tinyk:warm")
        print(json.dumps([t.ready(), t._pid, t.note(), t.cached()]))
    """
    ready, pid, note, cached = _run(code, tmp_path, "off")
    assert (ready, pid, cached) == (False, None, False)
    assert "GRASPFORCE_COMPILE=off" in note and "graspforce warmup" in note
    assert not list((tmp_path / "cache").rglob("graspforce-tiny.*"))


# ------------------------------------------------------- answers while compiling (fakes)
class _FakeTarget:
    """A target whose kernel 'compiles in the background' until ``done`` is set."""

    def __init__(self):
        self.done = False

    def ready(self) -> bool:
        return self.done

    def note(self) -> str:
        return "compiling in the background (pid 12345, log x.log)"


@pytest.fixture
def cylinder():
    return gf.scenarios.paper_grasp("cylinder", model="soft")


@pytest.mark.usefixtures("compiled_realtime")
def test_realtime_answers_with_socp_while_compiling(monkeypatch, cylinder):
    import graspforce.realtime.solver as S

    fake = _FakeTarget()
    monkeypatch.setattr(S, "COMPILED", fake)
    p, g = cylinder.problem, np.asarray(cylinder.weight, dtype=float)
    ref = gf.solve(p, g, method="socp")
    rt = gf.RealtimeSolver(p)
    assert not rt.kernel_ready
    sol = rt.solve(g)
    assert sol.status == "optimal" and sol.method == "realtime"
    assert sol.info["kernel"].startswith("compiling in the background (pid 12345")
    assert "socp answered" in sol.info["kernel"] and sol.info["fallback"] is True
    assert np.allclose(sol.lam, ref.lam, rtol=0, atol=1e-9 * np.abs(ref.lam).max())
    assert sol.certificate is not None and sol.check()
    out = np.empty(p.n_vars)
    assert rt.solve_into(g, out) == 0 and np.allclose(out, ref.lam)
    batch = rt.solve_batch([g, 2 * g])
    assert [s.info["kernel"] for s in batch] == [sol.info["kernel"]] * 2
    assert rt.stats["compiling"] == 4 == rt.stats["fallback"]
    with pytest.raises(InputError, match="still compiling in the background"):
        _ = rt.multipliers
    with pytest.raises(InputError, match="finite"):
        rt.solve([np.nan, 0, 0, 0, 0, 0])
    tr = gf.track(p, [g, g], solver=rt)
    assert tr.found.all() and tr.fallback.all()
    # infeasible while compiling: socp's verdict and certificate
    bad = rt.solve(-1e6 * g)
    assert bad.status == "infeasible" and bad.certificate is not None
    fake.done = True  # the cache holds the kernel now: the next solve runs it
    sol2 = rt.solve(g)
    assert "kernel" not in sol2.info and not sol2.info["fallback"]
    assert np.allclose(sol2.lam, ref.lam, rtol=0, atol=1e-6 * np.abs(ref.lam).max())
    assert rt.kernel_ready and rt.stats["compiling"] == 7
    assert rt.multipliers.shape == (rt.rank + rt.n_torque_rows,)


@pytest.mark.usefixtures("compiled_realtime")
def test_solve_many_answers_with_socp_while_compiling(monkeypatch, cylinder):
    import graspforce.realtime.batch as B

    fake = _FakeTarget()
    monkeypatch.setattr(B, "COMPILED", fake)
    tip = gf.scenarios.paper_grasp("tip", model="hard")
    members = [cylinder.problem, tip.problem]
    loads = [cylinder.weight, tip.weight]
    res = gf.solve_many(members, loads)
    assert res.kernel.startswith("compiling in the background (pid 12345")
    assert res.fallback.all() and res.found.all()
    assert res.solutions()[0].info["kernel"] == res.kernel
    fake.done = True
    res2 = gf.solve_many(members, loads)
    assert res2.kernel is None and not res2.fallback.any()
    assert np.allclose(res.objective, res2.objective, rtol=1e-7)


@pytest.mark.usefixtures("compiled_nonlinear")
def test_nonlinear_runs_interpreted_while_compiling(monkeypatch, cylinder):
    """The same loop, interpreted: the same answer as the compiled loop."""
    import graspforce.solvers._ipm as IPM
    from graspforce.solvers.nonlinear import NonlinearSolver

    p, g = cylinder.problem, cylinder.weight
    compiled = NonlinearSolver(p).solve(g)
    fake = _FakeTarget()
    monkeypatch.setattr(IPM, "COMPILED", fake)
    slow = NonlinearSolver(p).solve(g)
    assert slow.status == compiled.status == "optimal"
    assert "kernel" not in compiled.info
    assert slow.info["kernel"].startswith("compiling in the background (pid 12345")
    assert "interpreted" in slow.info["kernel"]
    assert np.allclose(slow.lam, compiled.lam, rtol=0, atol=1e-9 * np.abs(compiled.lam).max())


# ---------------------------------------------------------------- end to end (the kernel)
_FIRST_SOLVE = """
    import json
    import graspforce as gf
    sc = gf.scenarios.paper_grasp("cylinder", model="soft")
    rt = gf.RealtimeSolver(sc.problem)
    sol = rt.solve(sc.weight)
    ref = gf.solve(sc.problem, sc.weight, method="socp")
    import graspforce.realtime.solver as S
    pid = S.COMPILED._pid
    print(json.dumps([sol.status, sol.info.get("kernel"), bool(sol.check()),
                      sol.certificate is not None, float(abs(sol.objective - ref.objective)
                      / ref.objective), pid, rt.stats["compiling"]]))
"""


@pytest.mark.slow
def test_first_realtime_solve_on_an_empty_cache(tmp_path):
    """An empty numba cache: the first RealtimeSolver.solve returns socp's certified optimum,
    flagged, with a background compile started; once it has finished, a new process runs
    the kernel (no flag)."""
    status, kernel, ok, cert, rel, pid, compiling = _run(_FIRST_SOLVE, tmp_path)
    assert status == "optimal" and ok and cert and rel < 1e-9
    assert kernel.startswith(f"compiling in the background (pid {pid}") and pid > 0
    assert compiling == 1
    _wait_gone(pid)
    status, kernel, ok, cert, rel, pid, compiling = _run(_FIRST_SOLVE, tmp_path)
    assert status == "optimal" and ok and cert and rel < 1e-7
    assert kernel is None and pid is None and compiling == 0

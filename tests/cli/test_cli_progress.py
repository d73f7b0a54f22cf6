"""Progress that tells the truth: the commands say on stderr what a slow step is
doing, stdout stays the command's output (pure JSON with --json), ``-q`` silences them; the
study's workers warm up (numba compiles) in a "compiling" phase of their own before the
chunks, whose bar and time estimate start only then."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from _paths import EXAMPLES
from graspforce.cli import main
from graspforce.cli.common import compile_note

YAML = str(EXAMPLES / "antipodal.yaml")


def _run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    cap = capsys.readouterr()
    return code, cap.out, cap.err


def _status_lines(err: str) -> list[str]:
    return [ln for ln in err.splitlines() if ln.startswith("graspforce: ")]


def _without_times(record: dict) -> dict:
    return {k: v for k, v in record.items() if k not in ("solve_time_s", "iterations")}


def test_paper_grasp_says_it_builds_the_scenario_json_stays_pure(capsys):
    code, out, err = _run(capsys, "solve", "tip", "--json")
    assert code == 0
    assert json.loads(out)["name"] == "tip (hard)"  # stdout: the JSON and nothing else
    assert _status_lines(err) == [
        "graspforce: building the tip scenario (hand posture by inverse kinematics) ..."
    ]


def test_quiet_silences_the_status_and_leaves_stdout_alone(capsys):
    code, loud, err = _run(capsys, "solve", "tip", "--json")
    assert code == 0 and _status_lines(err)
    code, quiet, err = _run(capsys, "solve", "tip", "--json", "-q")
    assert code == 0 and err == ""
    assert _without_times(json.loads(quiet)) == _without_times(json.loads(loud))


def test_a_fast_solve_prints_no_status(capsys):
    code, out, err = _run(capsys, "solve", YAML, "--json")
    assert code == 0 and err == ""
    assert json.loads(out)["status"] == "optimal"


def test_compiled_method_says_so_before_solving(capsys):
    code, out, err = _run(capsys, "solve", YAML, "--method", "nonlinear", "--json")
    assert code == 0
    assert json.loads(out)["method"] == "nonlinear"
    lines = _status_lines(err)
    assert lines and lines[0].startswith("graspforce: solving with nonlinear (the first use")
    assert "compiles numba" in lines[0] and "graspforce warmup" in lines[0]


def test_compile_note_names_only_compiled_methods():
    assert compile_note(["socp", "lmi", "linear"]) == ""
    note = compile_note(["socp", "nonlinear", "realtime"])
    assert "nonlinear and realtime" in note and "socp" not in note


def test_compile_note_says_when_the_compile_runs_in_the_background(monkeypatch):
    monkeypatch.setenv("GRASPFORCE_COMPILE", "background")
    assert "compiles numba in the background" in compile_note(["realtime"])
    monkeypatch.setenv("GRASPFORCE_COMPILE", "sync")
    assert "about a minute" in compile_note(["realtime"])


def test_show_says_what_it_renders(capsys, tmp_path):
    out_png = tmp_path / "antipodal.png"
    code, out, err = _run(capsys, "show", YAML, "--out", str(out_png))
    assert code == 0 and out_png.stat().st_size > 0
    assert _status_lines(err) == [f"graspforce: rendering {out_png} ..."]
    assert out.startswith(f"wrote {out_png}")  # stdout unchanged: the one summary line


def test_analyze_json_with_status_on_stderr(capsys):
    code, out, err = _run(capsys, "analyze", YAML, "--json")
    assert code == 0
    assert len(json.loads(out)["capacity"]) == 18
    assert _status_lines(err) == [
        "graspforce: computing the extra load held along Table 2's 18 directions and epsilon ..."
    ]


# ------------------------------------------------------------------ the warm-up phase
def _note_pid(folder: str) -> None:
    """A warm-up that leaves a file named after the process that ran it."""
    Path(folder, str(os.getpid())).touch()


def _pid(_chunk: int) -> int:
    return os.getpid()


def test_every_local_worker_warms_up_before_its_first_chunk(tmp_path):
    import functools

    from graspforce.parallel import map_chunks

    pids = map_chunks(
        _pid, list(range(8)), workers=2, progress=False,
        warmup=functools.partial(_note_pid, str(tmp_path)),
    )  # fmt: skip
    warmed = {int(p.name) for p in tmp_path.iterdir()}
    assert set(pids) <= warmed and os.getpid() not in warmed
    assert len(warmed) == 2  # one warm-up per worker process, not per chunk


def test_in_process_warm_up_runs_once_then_the_chunks(tmp_path):
    import functools

    from graspforce.parallel import Executor

    calls = []
    with Executor(1, warmup=functools.partial(calls.append, "warm")) as ex:
        for _ in range(2):  # two rounds on one executor: one warm-up
            assert ex.map(lambda c: calls.append(c) or c, [1, 2], progress=False) == [1, 2]
    assert calls == ["warm", 1, 2, 1, 2]


def test_a_failing_warm_up_leaves_the_chunks_to_run():
    from graspforce.parallel import map_chunks

    def boom() -> None:
        raise RuntimeError("warm-up failed")

    assert map_chunks(abs, [-1, -2], warmup=boom, progress=False) == [1, 2]


def test_study_bar_compiles_first_then_estimates(capsys):
    from graspforce.study.grid import StudyGrid
    from graspforce.study.run import run_study

    grid = StudyGrid.build(
        grasps=["tip"], models=["hard"], methods=["socp", "nonlinear"], n_magnitudes=2,
        directions=[1, 2],
    )  # fmt: skip
    result = run_study(grid, None, workers=1, progress=True)
    assert result.n_rows == 8
    err = capsys.readouterr().err
    phase = "study: compiling (numba; cached after the first run), setting up the grasps: "
    assert phase + "0/1 workers ready" in err and phase + "1/1 workers ready" in err
    # the solves' bar (with its time estimate) is drawn only once the warm-up is done
    assert err.index("1/1 workers ready") < err.index("of the expected work")


def test_study_warm_up_compiles_and_sets_up_the_grasps():
    from graspforce.solvers import _ipm_kernel
    from graspforce.study.grid import DEFAULT_SCENARIOS, Variant
    from graspforce.study.run import _cache, warm_up

    setup = (DEFAULT_SCENARIOS, "tip", "soft", 3)
    warm_up((Variant("socp"), Variant("linear", 4), Variant("nonlinear")), ((*setup, None),))
    assert _ipm_kernel._ready  # nonlinear's numba loop is compiled (or loaded) now
    W, mags = _cache()[("loads", *setup)]  # the chunks of this thread find the tip set up
    assert W.shape == (18, 3, 6) and mags.shape == (18, 3)


@pytest.mark.parametrize("argv", [["warmup", "--help"], ["solve", "--help"]])
def test_every_command_takes_quiet(capsys, argv):
    with pytest.raises(SystemExit) as e:
        main(argv)
    assert e.value.code == 0
    assert "-q, --quiet" in capsys.readouterr().out

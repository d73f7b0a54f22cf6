"""The study: grid, rows, Parquet, executors, reproducibility, bad input."""

from __future__ import annotations

import os

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest

from _extras import require, skip_unless
from graspforce.cli import main
from graspforce.errors import InputError
from graspforce.study import (
    COLUMNS,
    SCHEMA,
    TIME_COLUMNS,
    Chunk,
    StudyGrid,
    Variant,
    build_chunks,
    quick_grid,
    read_rows,
    run_study,
    solve_chunk,
)

SYN = "graspforce.study.synthetic"


def same_rows(a: pd.DataFrame, b: pd.DataFrame) -> None:
    """Equal rows, times aside (NaN == NaN, lists compared element-wise)."""
    assert len(a) == len(b)
    for c in COLUMNS:
        if c in TIME_COLUMNS:
            continue
        for u, v in zip(a[c].tolist(), b[c].tolist()):
            np.testing.assert_array_equal(np.asarray(u), np.asarray(v), err_msg=c)


def small_grid(**kw) -> StudyGrid:
    args = {"n_magnitudes": 3, "directions": [1, 5, 8, 18], "scenarios": SYN}
    args.update(kw)
    return StudyGrid.build(**args)


# ------------------------------------------------------------------ grid
def test_grid_counts_and_quick_preset():
    full = StudyGrid.build(scenarios=SYN)
    assert full.n_rows == 3 * 2 * 7 * 18 * 100 == 75600
    assert [v.label for v in full.variants()] == [
        "socp", "nonlinear", "lmi", "linear-4", "linear-10", "linear-20", "socp_sum",
    ]  # fmt: skip
    q = quick_grid()
    assert q.grasps == ("tip", "tripod", "cylinder") and q.models == ("hard", "soft")
    assert len(q.variants()) == 7 and q.loads_of("tip") == (tuple(range(1, 19)), (33, 66))
    assert q.n_rows == sum(len(c.magnitudes) for c in build_chunks(q))
    assert q.n_rows == 3 * 2 * 7 * 18 * 2


@pytest.mark.parametrize(
    "kw, match",
    [
        ({"methods": ["socp", "simplex"]}, "unknown method 'simplex'; allowed: socp"),
        ({"grasps": ["power"]}, "unknown grasp 'power'; allowed: tip, tripod, cylinder"),
        ({"models": ["rigid"]}, "unknown contact model 'rigid'"),
        ({"segments": [2]}, "segments must be an integer in"),
        ({"directions": [19]}, "directions must be an integer in"),
        ({"n_magnitudes": 0}, "number of magnitudes"),
        ({"seed": -1}, "seed must be a non-negative integer"),
    ],
)
def test_grid_bad_input(kw, match):
    with pytest.raises(InputError, match=match):
        StudyGrid.build(**kw)


# ------------------------------------------------------------------ rows
def test_study_writes_every_column(tmp_path):
    grid = small_grid()
    res = run_study(grid, tmp_path, progress=False)
    path = tmp_path / "results.parquet"
    assert res.path == path and path.is_file()
    assert pq.read_schema(path).remove_metadata().equals(SCHEMA.remove_metadata())
    df = pd.read_parquet(path)  # pandas reads it directly
    assert list(df.columns) == list(COLUMNS)
    assert len(df) == grid.n_rows == 3 * 2 * 7 * 4 * 3
    assert set(df["variant"]) == {v.label for v in grid.variants()}
    assert sorted(df["direction"].unique()) == [1, 5, 8, 18]
    ok = df[df["found"]]
    assert len(ok) > 0.9 * len(df)
    m = ok["n_contacts"].to_numpy()
    sizes = np.where(ok["model"] == "soft", 4, 3) * m
    assert all(len(f) == s for f, s in zip(ok["forces"], sizes))
    np.testing.assert_allclose(
        ok["total_normal_force"],
        [
            np.asarray(f)[:: 4 if md == "soft" else 3].sum()
            for f, md in zip(ok["forces"], ok["model"])
        ],
    )
    assert (ok["equilibrium_relative"] < 1e-7).all() and (ok["cone_margin"] > -1e-6).all()
    # per-method solve time recorded with the rows (the study's benchmark figures)
    by_variant = res.metadata["solve_time_by_variant_s"]
    assert set(by_variant) == set(df["variant"])
    np.testing.assert_allclose(sum(by_variant.values()), df["solve_time"].sum())
    assert list(by_variant.values()) == sorted(by_variant.values(), reverse=True)
    # files left: only the result (no temporary files)
    assert sorted(os.listdir(tmp_path)) == ["results.parquet"]


@pytest.mark.slow
@pytest.mark.usefixtures("compiled_nonlinear")
def test_reproducible_same_seed(tmp_path):
    grid = small_grid(methods=["socp", "linear", "nonlinear"], seed=7)
    a = run_study(grid, tmp_path / "a", progress=False).to_pandas()
    b = run_study(grid, tmp_path / "b", progress=False).to_pandas()
    same_rows(a, b)
    assert (a["seed"] == 7).all() and a["study_id"].nunique() == 1


@pytest.mark.parametrize("scenarios", [SYN, "graspforce.scenarios"])
def test_row_independent_of_solve_history(scenarios):
    """Solving a chunk's loads in another order, after other solves, gives the same rows."""
    for model in ("hard", "soft"):
        for v in (Variant("linear", 4), Variant("linear", 20), Variant("socp"), Variant("lmi")):
            mags = tuple(range(0, 100, 12))
            c = Chunk(scenarios, "tip", model, v, 8, 100, 0, "x", mags)
            fwd = pd.DataFrame(solve_chunk(c))
            # other loads of the same solver first, then this chunk backwards
            solve_chunk(Chunk(scenarios, "tip", model, v, 3, 100, 0, "x", (5, 50, 95)))
            back = pd.DataFrame(
                solve_chunk(Chunk(scenarios, "tip", model, v, 8, 100, 0, "x", mags[::-1]))
            )
            same_rows(fwd, back)
            assert fwd["found"].any()


@pytest.mark.usefixtures("compiled_nonlinear")
def test_real_scenarios_subset_via_cli(tmp_path, capsys):
    out = tmp_path / "res"
    code = main(
        [
            "study",
            "--grasps",
            "tip",
            "tripod",
            "--directions",
            "1",
            "7",
            "--magnitudes",
            "3",
            "--out",
            str(out),
            "--no-progress",
        ]
    )
    assert code == 0
    text = capsys.readouterr().out
    assert "rows/s" in text and "full default study (75600 solves): not estimated" in text
    assert "solve time by method" in text and "nonlinear" in text
    df = read_rows(out)
    assert len(df) == 2 * 2 * 7 * 2 * 3
    assert df["found"].mean() > 0.5
    assert set(df["grasp"]) == {"tip", "tripod"}


# ------------------------------------------------------------------ executors
@pytest.mark.slow
def test_dask_and_local_identical_rows(tmp_path):
    distributed = require("distributed")
    grid = small_grid(methods=["socp", "linear"], seed=3)
    local = run_study(grid, None, progress=False).to_pandas()
    with distributed.LocalCluster(
        n_workers=1, threads_per_worker=2, processes=False, protocol="tcp", host="127.0.0.1",
        dashboard_address=None,
    ) as cluster:  # fmt: skip
        res = run_study(grid, tmp_path, scheduler=cluster.scheduler_address, progress=False)
    same_rows(local, res.to_pandas())
    same_rows(local, read_rows(tmp_path))
    assert res.executor.startswith("dask")


@pytest.mark.slow
def test_local_processes_identical_rows():
    grid = small_grid(grasps=["tip", "tripod"], methods=["socp", "linear"], segments=[4])
    one = run_study(grid, None, progress=False).to_pandas()
    two = run_study(grid, None, workers=2, progress=False).to_pandas()
    same_rows(one, two)


# ------------------------------------------------------------------ bad input
def _no_results(root) -> None:
    for _, _, files in os.walk(root):
        assert not [f for f in files if f.endswith((".parquet", ".tmp"))], files


@pytest.mark.parametrize(
    "argv, match",
    [
        (["--methods", "socp", "quadratic"], "unknown method 'quadratic'"),
        (["--grasps", "power"], "unknown grasp 'power'"),
        (["--models", "squishy"], "unknown contact model 'squishy'"),
        pytest.param(
            ["--scheduler", "tcp://127.0.0.1:1", "--scheduler-timeout", "1"],
            "cannot reach the Dask",
            marks=skip_unless("distributed"),  # without it: "--scheduler needs Dask distributed"
        ),
        (["--scheduler", "127.0.0.1"], "scheduler must be an address"),
        (["--quick", "--magnitudes", "5"], "--quick sets the magnitudes"),
    ],
)
def test_cli_bad_input(tmp_path, capsys, argv, match):
    out = tmp_path / "out"
    args = ["study", "--out", str(out), "--no-progress", "--scenarios", SYN, "--magnitudes", "1"]
    if "--quick" in argv:
        args.remove("--magnitudes"), args.remove("1")
    assert main(args + argv) == 2
    err = capsys.readouterr().err
    assert match in err and "Traceback" not in err
    _no_results(tmp_path)


def test_unwritable_output(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    for out in (blocker, blocker / "sub"):
        code = main(["study", "--out", str(out), "--scenarios", SYN, "--magnitudes", "1",
                     "--methods", "socp", "--no-progress"])  # fmt: skip
        assert code == 2
        assert "output" in capsys.readouterr().err
    assert blocker.read_text() == "not a directory"
    _no_results(tmp_path)


def test_failed_write_leaves_old_file(tmp_path, monkeypatch):
    grid = small_grid(methods=["socp"], n_magnitudes=1)
    run_study(grid, tmp_path, progress=False)
    before = (tmp_path / "results.parquet").read_bytes()

    def broken(table, where, **kw):
        with open(where, "wb") as f:
            f.write(b"PAR1 half")
        raise OSError("disk full")

    monkeypatch.setattr("graspforce.study.rows.pq.write_table", broken)
    with pytest.raises(OSError, match="disk full"):
        run_study(small_grid(methods=["socp"], n_magnitudes=2), tmp_path, progress=False)
    assert (tmp_path / "results.parquet").read_bytes() == before
    assert sorted(os.listdir(tmp_path)) == ["results.parquet"]


def test_bad_provider():
    with pytest.raises(InputError, match="scenario provider"):
        run_study(small_grid(scenarios="graspforce.no_such_module"), None, progress=False)

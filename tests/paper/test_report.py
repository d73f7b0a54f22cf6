"""The report: every table from the rows, and only from the rows."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from graspforce.cli import main
from graspforce.report import (
    build_tables,
    percent_differences,
    relative_difference,
    representative_forces,
    representative_load,
    table3,
)
from graspforce.report.paper import TABLE3
from graspforce.study import StudyGrid, read_rows, run_study, write_parquet

SYN = "graspforce.study.synthetic"
TITLES = [
    "Table 3:",
    "Table 4:",
    "Table 5:",
    "Table 6:",
    "Table 7:",
    "Table 8:",
    "Table 9:",
    "1. Computation time, HF vs SF",
    "2. Computation time among methods",
    "3. Computation time of the linear method",
    "4. Optimal forces, HF vs SF",
    "5. Optimal forces among methods",
    "6. Optimal forces of the linear method",
]


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    out = tmp_path_factory.mktemp("study")
    grid = StudyGrid.build(n_magnitudes=3, directions=[1, 3, 6, 7, 12, 18], scenarios=SYN)
    run_study(grid, out, progress=False)
    return out


@pytest.fixture
def rows(study):
    return read_rows(study)


@pytest.mark.slow
def test_report_cli_writes_every_table_and_figure(study, tmp_path, capsys):
    out = tmp_path / "rep"
    assert main(["report", str(study), "--out", str(out)]) == 0
    assert "report written" in capsys.readouterr().out
    text = (out / "report.md").read_text()
    for title in TITLES:
        assert title in text, title
    for png in ("solve_time.png", "grip_force.png", "lp_convergence.png"):
        assert (out / png).stat().st_size > 1000
        assert f"]({png})" in text
    assert "MATLAB (2017)" in text and "Representative load: Table 2 direction 1" in text
    assert sorted(p.name for p in out.iterdir()) == [
        "grip_force.png", "lp_convergence.png", "report.md", "solve_time.png", "tables.json",
    ]  # fmt: skip


@pytest.mark.slow
def test_report_defaults_to_results_dir(study):
    assert main(["report", str(study)]) == 0
    assert (study / "report.md").is_file()


def test_report_bad_input(tmp_path, capsys):
    assert main(["report", str(tmp_path / "nothing")]) == 2
    assert "no study results" in capsys.readouterr().err
    bad = tmp_path / "bad.parquet"
    pd.DataFrame({"x": [1]}).to_parquet(bad)
    assert main(["report", str(bad)]) == 2
    assert "missing" in capsys.readouterr().err


def test_table3_from_rows_with_paper_beside(rows):
    t = table3(rows)
    mean = t.data.set_index(["variant", "model", "grasp"])["mean"]
    sel = (rows["variant"] == "lmi") & (rows["model"] == "hard") & (rows["grasp"] == "tip")
    expect = rows.loc[sel & rows["found"], "solve_time"].mean()
    assert mean["lmi", "hard", "tip"] == pytest.approx(expect)
    row = next(r for r in t.rows if r[:2] == ["lmi", "HF"])
    paper_mean = TABLE3[("lmi", "hard")]["tip"][0]
    assert row[t.headers.index("tip paper mean")] == f"{paper_mean:.3g}"
    assert row[t.headers.index("cylinder paper mean")] == "4.63"
    socp = next(r for r in t.rows if r[:2] == ["socp", "HF"])
    assert socp[t.headers.index("tip paper mean")] == "—"


@pytest.mark.slow
@pytest.mark.usefixtures("compiled_nonlinear")
def test_tables_change_when_a_row_changes(rows, tmp_path):
    """Change one row's time and one row's forces: the tables and report follow."""
    before = build_tables(rows)
    changed = rows.copy()
    i = changed.index[
        (changed["variant"] == "socp") & (changed["model"] == "hard") & (changed["grasp"] == "tip")
    ][0]
    changed.at[i, "solve_time"] = 123.0
    d, k, _ = representative_load(rows, "tip", "hard")
    j = changed.index[
        (changed["variant"] == "nonlinear") & (changed["model"] == "hard")
        & (changed["grasp"] == "tip") & (changed["direction"] == d)
        & (changed["magnitude_index"] == k)
    ][0]  # fmt: skip
    lam = np.array(changed.at[j, "forces"], dtype=float)
    lam[0] += 0.5
    changed.at[j, "forces"] = lam
    after = build_tables(changed)
    t3b = before["table3"].data.set_index(["variant", "model", "grasp"])["mean"]
    t3a = after["table3"].data.set_index(["variant", "model", "grasp"])["mean"]
    assert t3a["socp", "hard", "tip"] > t3b["socp", "hard", "tip"] + 1.0
    assert after["table3"].rows != before["table3"].rows
    t4b, t4a = before["table4"].data, after["table4"].data
    assert t4a.loc[0, "nonlinear"] == pytest.approx(t4b.loc[0, "nonlinear"] + 0.5)
    assert after["table8"].rows != before["table8"].rows
    assert after["comparisons"][4].rows != before["comparisons"][4].rows
    # and through the file and the command line
    import pyarrow as pa

    from graspforce.study.rows import SCHEMA

    d1, d2 = tmp_path / "a", tmp_path / "b"
    for df, d in ((rows, d1), (changed, d2)):
        d.mkdir()
        df2 = df.assign(forces=[list(map(float, f)) for f in df["forces"]])
        write_parquet(
            pa.Table.from_pandas(df2, schema=SCHEMA, preserve_index=False), d / "results.parquet"
        )
        assert main(["report", str(d)]) == 0
    assert (d1 / "report.md").read_text() != (d2 / "report.md").read_text()


def test_representative_rule(rows):
    d, k, _ = representative_load(rows, "tip", "hard")
    assert (d, k) == (1, 1)  # direction 1, the middle of 3 magnitudes
    t = representative_forces(rows, "cylinder", "hard", max_contacts=3)
    assert len(t.rows) == 3 * 3 and any("3 of 5 contacts" in n for n in t.notes)
    no1 = rows[rows["direction"] != 1]
    assert representative_load(no1, "tip", "hard")[0] == 3


def test_relative_difference_uses_largest_contact_force():
    ref = np.array([3.0, 4.0, 0.0, 1.0, 0.0, 1e-12])  # contacts: |f| = 5, |f| ~ 1
    other = ref + np.array([0.0, 0.0, 0.05, 0.0, 0.0, 1e-12])
    d = relative_difference(ref, other, 3)
    np.testing.assert_allclose(d, [0, 0, 1.0, 0, 0, 2e-11])
    assert np.isnan(relative_difference(np.zeros(6), other, 3)).all()  # no force scale


def test_percent_differences_shows_the_papers_explosion(rows):
    t = percent_differences(rows, "tip", "hard")
    assert t.headers[2] == "nonlinear vs socp"
    assert "per-component ratio" in t.headers[-1]
    data = t.data
    assert (data["lmi mean"] < 1e-3).all()  # nonlinear and LMI agree

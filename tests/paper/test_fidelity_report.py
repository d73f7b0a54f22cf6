"""The report shows the paper's printed cells beside ours (Tables 4-9)."""

import pytest

from graspforce.report import markdown as md
from graspforce.report.fidelity import paper_comparison
from graspforce.report.paper import exponent_read
from graspforce.report.tables import percent_differences
from graspforce.study import StudyGrid, read_rows, run_study


@pytest.fixture(scope="module")
def rows(tmp_path_factory):
    out = tmp_path_factory.mktemp("study")
    syn = "graspforce.study.synthetic"
    grid = StudyGrid.build(n_magnitudes=2, directions=[1, 7], scenarios=syn)
    run_study(grid, out, progress=False)
    return read_rows(out)


def test_table4_cell_paper_beside_ours():
    t = paper_comparison(4)
    row = next(r for r in t.rows if r[:2] == ["1", "λ_1,n"])
    j = t.headers.index("nonlinear paper")
    assert row[j] == "0.827"
    ours, ratio = float(row[j + 1]), float(row[j + 2])
    assert ours == pytest.approx(0.827, rel=0.05)
    assert ratio == pytest.approx(ours / 0.827, rel=1e-2)
    lp4 = t.data[(t.data.quantity == "λ_n") & (t.data.contact == 2)]["linear-4 ours"].iloc[0]
    assert lp4 == pytest.approx(1.29, rel=0.05)
    inv = t.data[t.data.kind == "invariant"]
    assert set(inv.quantity) == {"λ_n", "|(λ_t, λ_o)|"}


def test_table5_soft_rows_at_their_own_load():
    t = paper_comparison(5).data
    n = t[(t.quantity == "λ_n") & (t.contact == 1)]
    assert n["nonlinear paper"].iloc[0] == 0.841
    assert n["nonlinear ratio"].iloc[0] == pytest.approx(1.0, abs=0.01)
    m = t[(t.quantity == "λ_1,m")]
    assert m["lmi ours"].iloc[0] == pytest.approx(0.00099, abs=2e-4)


def test_tables_8_9_print_the_papers_cells_and_the_corrected_reading(rows):
    t = percent_differences(rows, "tip", "hard")
    assert "paper lmi" in t.headers and "paper linear-4" in t.headers
    row = next(r for r in t.rows if r[1] == "λ_1,n")
    assert row[t.headers.index("paper lmi")] == "1.07e+05 → 1.07e-05"
    assert row[t.headers.index("paper linear-4")] == "38"
    assert any("exponent sign lost" in n for n in t.notes)
    assert exponent_read(7.8e9) == pytest.approx(7.8e-9)
    assert exponent_read(0.00018) == 0.00018


def test_report_has_the_paper_section_only_for_paper_scenarios(rows, monkeypatch):
    monkeypatch.setattr(md, "PAPER_COMPARISON_TABLES", (4,))
    text = md.render(rows, {}, {"settings": {"scenarios": "graspforce.scenarios"}})
    assert "Table 4 beside the paper" in text
    assert "Table 4 beside the paper" not in md.render(rows, {}, {})

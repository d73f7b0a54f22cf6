"""docs/paper_numbers.py: the committed documents quote what it computes (compared in
memory; nothing is written), and its check notices a stale or missing block."""

from __future__ import annotations

import importlib.util

import pytest

from _paths import ROOT


@pytest.fixture(scope="module")
def numbers():
    spec = importlib.util.spec_from_file_location("paper_numbers", ROOT / "docs/paper_numbers.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_committed_documents_match_the_script(numbers):
    assert numbers.problems() == []


def test_a_changed_number_is_noticed(numbers):
    text = (ROOT / "docs/fidelity.md").read_text(encoding="utf-8")
    body = numbers.block("ratio-test")
    assert body in text
    stale = text.replace(body, body.replace("0.00634", "0.00635"), 1)
    assert stale != text
    assert any("ratio-test" in p for p in numbers.problems(texts={"docs/fidelity.md": stale}))


def test_a_removed_block_is_noticed(numbers):
    text = (ROOT / "docs/paper.md").read_text(encoding="utf-8")
    gone = numbers.MARKER.sub(lambda m: "" if m["name"] == "times" else m[0], text)
    assert any("missing blocks times" in p for p in numbers.problems(texts={"docs/paper.md": gone}))


def test_fill_keeps_inline_blocks_inline(numbers):
    text = "x <!-- numbers:run-inline -->old<!-- /numbers --> y"
    out = numbers.fill(text)
    assert "\n" not in out and out.startswith("x <!-- numbers:run-inline -->the ")


def test_the_report_and_fidelity_share_the_calculations(numbers):
    """The report's marked tables are the generator's; the same names in fidelity.md are
    this script's: one function behind both."""
    from graspforce.report.markdown import CALCULATIONS

    report = (ROOT / numbers.REPORT).read_text(encoding="utf-8")
    fidelity = (ROOT / "docs/fidelity.md").read_text(encoding="utf-8")
    for name in CALCULATIONS:
        assert numbers.block(name) in report and numbers.block(name) in fidelity


def test_rounding_level_ratios_print_as_below_the_floor():
    """The along-t lambda_t ratios are zero in exact arithmetic; their last digits change with
    the numpy and solver builds (numpy 1.26 / HiGHS 1.13 gave 9.05e-12 where today's give
    9.23e-12), so the committed documents print them as '< 1e-9', and the rest unchanged."""
    from graspforce.report.calculations import ROUNDING_PCT, table8_along_t
    from graspforce.report.tables import fmt

    assert fmt(9.23e-12, floor=ROUNDING_PCT) == "< 1e-9"
    assert fmt(-1e-10, floor=ROUNDING_PCT) == "< 1e-9"
    assert fmt(2e-9, floor=ROUNDING_PCT) == "2.00e-09"
    assert fmt(float("nan"), floor=ROUNDING_PCT) == "—"
    t = table8_along_t()
    for row, rec in zip(t.rows, t.data.to_dict("records")):
        for v in ("linear-4", "linear-10", "linear-20"):
            ours = rec[f"along t {v}"]
            cell = row[t.headers.index(f"{v} ours, one load along t")]
            assert (cell == "< 1e-9") == (ours < ROUNDING_PCT), (row, v)
            assert (rec["component"] == "t") == (ours < ROUNDING_PCT)  # only t is unchanged

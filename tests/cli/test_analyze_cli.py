"""``graspforce analyze`` and the report's capacity table."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

import graspforce as gf
from graspforce.analysis import capacity
from graspforce.cli import main
from graspforce.report.capacity import capacity_table
from graspforce.report.markdown import render_table


def test_analyze_json_matches_library(capsys):
    assert main(["analyze", "tripod", "--json", "--rtol", "0.1"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["force_closure"] is True and out["rank"] == 6
    e = out["epsilon_L1"]
    assert 0 < e["lower"] <= e["value"] <= e["upper"] <= 1.1 * e["lower"]
    sc = gf.scenarios.paper_grasp("tripod")
    for k in (0, 9):
        ref = capacity(sc, gf.scenarios.directions()[k])
        assert out["capacity"][k]["force_N"] == pytest.approx(ref.scale, rel=1e-9)
        assert out["capacity"][k]["force_limit"]["sliding"] == [i + 1 for i in ref.sliding]


def test_analyze_text_and_exit_codes(capsys, tmp_path):
    assert main(["analyze", "examples/antipodal.yaml"]) == 0
    text = capsys.readouterr().out
    assert "force closure: no" in text and "unbounded" in text
    bad = tmp_path / "heavy.yaml"
    bad.write_text(
        "name: heavy\nwrench: [0, 0, 0, 0, 1.0, 0]\ncontacts:\n"
        "  - {position: [0, -0.01, 0], normal: [0, 1, 0], mu: 0.5}\n"
        "  - {position: [0, 0.01, 0], normal: [0, -1, 0], mu: 0.5}\n"
    )
    assert main(["analyze", str(bad)]) == 1  # the load itself (a moment about y) is not held
    assert "cannot be held" in capsys.readouterr().out
    assert main(["analyze", "tripod", "--rtol", "2"]) == 2
    assert main(["analyze", "nosuchgrasp"]) == 2


def test_report_capacity_table():
    df = pd.DataFrame({"grasp": ["tip", "tip"], "model": ["hard", "soft"]})
    t = capacity_table(df)
    assert len(t.rows) == 18 and t.headers[2:] == ["tip HF [N]", "tip SF [N]"]
    sc = gf.scenarios.paper_grasp("tip")
    ref = capacity(sc, gf.scenarios.directions()[2]).scale
    assert t.data["tip_hard"][2] == pytest.approx(ref, rel=1e-9)
    assert np.all(np.isfinite(t.data.to_numpy()))
    assert "Capacity" in render_table(t)
    assert capacity_table(pd.DataFrame({"grasp": ["synthetic"], "model": ["hard"]})) is None

"""Pictures and interactive pages of a grasp (no browser here; see test_browser.py)."""

import re

import numpy as np
import pytest

import graspforce as gf
from _extras import require
from graspforce.cli import main
from graspforce.viz import draw_problem, draw_scenario
from graspforce.viz.style import nice_number

TWIST = """
contacts:
  - {position: [0, -0.01, 0], normal: [0, 1, 0], mu: 0.6}
  - {position: [0, 0.01, 0], normal: [0, -1, 0], mu: 0.6}
wrench: [0, 0, 0, 0, 0.01, 0]
"""


def _texts(fig):
    out = [t.get_text() for t in fig.texts]
    for ax in fig.axes:
        out.append(ax.get_title())
        out += [t.get_text() for t in ax.texts]
    return " ".join(out)


def _legend_labels(fig):
    labels = []
    for leg in fig.legends + [ax.get_legend() for ax in fig.axes if ax.get_legend()]:
        labels += [t.get_text() for t in leg.get_texts()]
    return labels


def test_hand_picture_has_finger_legend_and_force_scale():
    sc = gf.scenarios.paper_grasp("tripod")
    fig = draw_scenario(sc, gf.solve(sc.problem, sc.weight))
    labels = _legend_labels(fig)
    for finger in ("thumb", "index", "middle", "ring", "little", "friction cone"):
        assert finger in labels
    assert any("ref. arrow" in t and " N" in t for t in labels)
    assert " N" in _texts(fig)  # the reference arrow's label on the figure
    ax = fig.axes[0]
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        assert len(axis.get_major_locator()()) <= 7  # few ticks: no overlapping stack


def test_infeasible_picture_says_so(tmp_path, capsys):
    f = tmp_path / "twist.yaml"
    f.write_text(TWIST)
    png = tmp_path / "t.png"
    assert main(["show", str(f), "--out", str(png)]) == 1
    assert png.stat().st_size > 1000 and "infeasible" in capsys.readouterr().out
    gfile = gf.io.gripfile.load_grasp_file(f)
    sol = gf.solve(gfile.problem, gfile.wrench)
    assert "infeasible" in _texts(draw_problem(gfile.problem, sol)).lower()


def test_infeasible_page_says_so(tmp_path, capsys):
    require("plotly")
    f = tmp_path / "twist.yaml"
    f.write_text(TWIST)
    png, html = tmp_path / "t.png", tmp_path / "t.html"
    assert main(["show", str(f), "--out", str(png), "--html", str(html)]) == 1
    assert png.stat().st_size > 1000 and "infeasible" in capsys.readouterr().out
    assert "INFEASIBLE" in html.read_text()


def test_show_needs_an_output(capsys):
    assert main(["show", "tip"]) == 2
    assert "--out FILE.png and/or --html" in capsys.readouterr().err


def test_nice_number():
    assert [nice_number(x) for x in (0.7, 1, 3.4, 7.9, 25.8, 130)] == [0.5, 1, 2, 5, 20, 100]


def test_html_is_self_contained_with_hover(tmp_path, capsys):
    require("plotly")
    out = tmp_path / "tip.html"
    assert main(["show", "tip:soft", "--html", str(out)]) == 0
    text = out.read_text()
    assert not re.findall(r"<script[^>]*\bsrc=", text)  # no external script: works offline
    assert len(text) > 1_000_000  # plotly.js itself is in the page
    for needle in ("1: thumb distal phalanx", "2: index distal phalanx", "margin to slipping",
                   "_m = ", "hide cones", "hide frames"):  # fmt: skip
        assert needle in text, needle
    assert [p.name for p in tmp_path.iterdir()] == ["tip.html"]


def test_hover_margin_and_joint_torques_are_the_solution_s():
    from graspforce.viz.html import contact_hover, slip_margin

    sc = gf.scenarios.paper_grasp("tripod")
    sol = gf.solve(sc.problem, sc.weight)
    for i, c in enumerate(sc.contacts):
        f = sol.forces[i]
        m = slip_margin(f, c.mu, c.torsion)
        assert m == pytest.approx(f[0] - np.hypot(f[1], f[2]) / c.mu)
        assert m >= -1e-6 * max(1.0, f[0])  # an optimum is inside its cones
    text = contact_hover(sc.problem, sol, 1, "2: index", sc.hand.joint_names)
    tau = sol.joint_torques
    shown = [j for j, name in enumerate(sc.hand.joint_names) if f"{name}: " in text]
    assert shown and all(f"{tau[j]:.4g} N m" in text for j in shown)


def test_missing_plotly_names_the_extra(monkeypatch):
    import builtins

    from graspforce.errors import MissingExtraError
    from graspforce.viz import html

    real = builtins.__import__

    def fake(name, *a, **k):
        if name.startswith("plotly"):
            raise ImportError("No module named 'plotly'")
        return real(name, *a, **k)

    monkeypatch.setattr(builtins, "__import__", fake)
    with pytest.raises(MissingExtraError, match=r"graspforce\[html\]"):
        html.scenario_figure(gf.scenarios.paper_grasp("tip"))

"""Every figure function draws a legend wherever it draws more than one series."""

import matplotlib.pyplot as plt
import pytest

import graspforce as gf
from _extras import require
from graspforce.report import figures
from graspforce.study import StudyGrid, read_rows, run_study
from graspforce.viz import draw_problem, draw_scenario


def _series(ax) -> int:
    """Labelled series on an axes (matplotlib hides labels starting with '_')."""
    return len([lab for lab in ax.get_legend_handles_labels()[1] if not lab.startswith("_")])


def _check(fig):
    for ax in fig.axes:
        if _series(ax) > 1:
            assert ax.get_legend() is not None or fig.legends, ax.get_title()
    plt.close(fig)


@pytest.fixture(scope="module")
def rows(tmp_path_factory):
    out = tmp_path_factory.mktemp("study")
    grid = StudyGrid.build(n_magnitudes=3, directions=[1, 6, 12],
                           scenarios="graspforce.study.synthetic")  # fmt: skip
    run_study(grid, out, progress=False)
    return read_rows(out)


@pytest.mark.parametrize(
    "build", [figures.solve_time_figure, figures.grip_force_figure,
              figures.lp_convergence_figure],
)  # fmt: skip
def test_report_figures_have_legends(rows, build):
    fig = build(rows)
    assert any(_series(ax) > 1 for ax in fig.axes)  # the test sees several series
    _check(fig)


def test_grip_force_keeps_per_method_magnitudes_solved_in_every_direction(rows):
    df = rows.copy()
    g, m = df["grasp"].iloc[0], df["model"].iloc[0]
    top = df["magnitude_index"].max()
    victim = (df["grasp"] == g) & (df["model"] == m) & (df["magnitude_index"] == top)
    first = df.index[victim][0]
    df.loc[first, "found"] = False  # one infeasible load at the top magnitude
    victim_variant = df.loc[first, "variant"]
    data, n_run = figures.grip_force_data(df, g, m)
    assert n_run == df["magnitude_index"].nunique()
    own = data[data["variant"] == victim_variant]
    assert own["magnitude"].round(9).nunique() == n_run - 1  # dropped, not averaged lower
    others = data[data["variant"] != victim_variant]
    assert (others.groupby("variant")["magnitude"].nunique() == n_run).all()  # kept


def test_robustness_figure_legend_and_zero():
    from graspforce.robustness import robustness
    from graspforce.robustness.report import curve_figure_obj

    p = gf.ForceProblem(gf.Grasp([
        gf.Contact([0, -0.01, 0], [0, 1, 0], 0.8), gf.Contact([0, 0.01, 0], [0, -1, 0], 0.8),
        gf.Contact([0.01, 0, 0], [-1, 0, 0], 0.8)]))  # fmt: skip
    res = robustness([(p, [0, 0, -1, 0, 0, 0])], method="socp", sigma=0.0, samples=20,
                     criteria=("grip", "replan"), progress=False)  # fmt: skip
    fig = curve_figure_obj(res, "socp")
    assert fig.legends  # one legend for the criteria, inside the figure
    ax = fig.axes[0]
    ys = [y for line in ax.get_lines() if line.get_label() in ("grip", "replan")
          for y in line.get_ydata()]  # fmt: skip
    assert ys and min(ys) == 0.0  # no failure is drawn at zero, not at a floor
    assert ax.get_ylim()[0] == 0
    plt.close(fig)


def test_hand_and_problem_pictures_have_legends():
    sc = gf.scenarios.paper_grasp("tip")
    sol = gf.solve(sc.problem, sc.weight)
    for fig in (draw_scenario(sc, sol), draw_problem(sc.problem, sol)):
        assert fig.legends
        plt.close(fig)


def test_interactive_figures_one_colour_per_method_and_legends(rows):
    require("plotly")
    from graspforce.report.interactive import figures_html

    for name, fig in figures_html(rows).items():
        colours: dict[str, set] = {}
        for t in fig.data:
            col = (getattr(t, "line", None) and t.line.color) or getattr(t, "marker_color", None)
            colours.setdefault(t.name, set()).add(col)
        assert all(len(c) == 1 for c in colours.values()), (name, colours)
        shown = [t.name for t in fig.data if t.showlegend is not False]
        assert len(set(shown)) == len(colours)  # every series named once in the legend

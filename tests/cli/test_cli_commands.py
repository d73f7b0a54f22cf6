"""The show and compare commands."""

import json

import pytest

from _paths import EXAMPLES
from graspforce.cli import main


def test_show_paper_grasp_writes_png(tmp_path, capsys):
    out = tmp_path / "tip.png"
    assert main(["show", "tip", "--out", str(out)]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "optimal" in capsys.readouterr().out
    assert [p.name for p in tmp_path.iterdir()] == ["tip.png"]  # no temp files left


def test_show_grasp_file(tmp_path):
    out = tmp_path / "g.png"
    assert main(["show", str(EXAMPLES / "tripod_soft.json"), "--out", str(out)]) == 0
    assert out.stat().st_size > 1000


def test_show_bad_input(tmp_path, capsys):
    assert main(["show", "tip", "--out", str(tmp_path / "x.txt")]) == 2
    assert "--out must end in" in capsys.readouterr().err
    assert main(["show", "fist", "--out", str(tmp_path / "x.png")]) == 2
    assert "paper grasps: tip, tripod, cylinder" in capsys.readouterr().err
    assert not (tmp_path / "x.png").exists()


@pytest.mark.usefixtures("compiled_nonlinear")
def test_compare_prints_every_method(capsys):
    assert main(["compare", str(EXAMPLES / "antipodal.yaml"), "--repeat", "1"]) == 0
    out = capsys.readouterr().out
    for label in ("socp", "nonlinear", "lmi", "linear-4", "linear-10", "linear-20"):
        assert label in out
    assert "Percent difference" in out


def test_compare_json_and_bad_methods(capsys):
    assert main(["compare", "tip", "--methods", "socp,lmi", "--repeat", "1", "--json"]) == 0
    records = json.loads(capsys.readouterr().out)
    assert {r["label"] for r in records} == {"socp", "lmi"}
    assert main(["compare", "tip", "--methods", "socp,magic"]) == 2
    assert "unknown method" in capsys.readouterr().err


def test_robustness_rejects_unknown_method_and_bad_out_before_sampling(tmp_path, capsys):
    args = ["robustness", "tip", "--samples", "10", "--no-progress"]
    assert main([*args, "--method", "foo", "--out", str(tmp_path / "r")]) == 2
    assert "unknown method 'foo'" in capsys.readouterr().err
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert main([*args, "--method", "socp", "--out", str(blocker / "r")]) == 2
    assert "output directory" in capsys.readouterr().err
    assert not (tmp_path / "r").exists()


@pytest.mark.parametrize(
    "argv",
    [
        ["--help"],
        *([c, "--help"] for c in ("solve", "compare", "show", "study", "report", "robustness")),
    ],
)
def test_every_help_page_renders(argv, capsys):
    with pytest.raises(SystemExit) as done:
        main(argv)
    assert done.value.code == 0
    assert "usage: graspforce" in capsys.readouterr().out

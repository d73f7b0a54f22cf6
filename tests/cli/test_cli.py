"""The command line: output, JSON schema, exit codes, bad input."""

import json
import subprocess
import sys

import pytest

from _paths import EXAMPLES
from graspforce.cli import main


def test_solve_example_prints_forces(capsys):
    assert main(["solve", str(EXAMPLES / "antipodal.yaml")]) == 0
    out = capsys.readouterr().out
    assert "optimal" in out and "0.8175" in out and "residuals" in out


def test_solve_json_schema(capsys):
    assert main(["solve", str(EXAMPLES / "tripod_soft.json"), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["status"] == "optimal" and data["found"] is True
    assert len(data["contacts"]) == 3
    c = data["contacts"][0]
    assert set(c) == {"index", "model", "force", "object_force", "normal_force", "torsion"}
    assert len(c["force"]) == 4 and len(data["joint_torques"]) == 3
    assert set(data["residuals"]) >= {"equilibrium", "cone_margin", "torque_violation"}
    assert data["residuals"]["torque_violation"] == 0.0
    # the limits hold
    assert all(-2 - 1e-9 <= t <= 2 + 1e-9 for t in data["joint_torques"])


def write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return str(p)


# two hard fingertips and a moment about the line through them: infeasible for every method
TWIST = """
contacts:
  - {position: [0, -0.01, 0], normal: [0, 1, 0], mu: 0.6}
  - {position: [0, 0.01, 0], normal: [0, -1, 0], mu: 0.6}
wrench: [0, 0, 0, 0, 0.01, 0]
"""


def test_infeasible_exit_1(tmp_path, capsys):
    f = write(
        tmp_path,
        "twist.yaml",
        TWIST,
    )
    assert main(["solve", f]) == 1
    assert "infeasible" in capsys.readouterr().out


@pytest.mark.parametrize(
    "text, match",
    [
        ("contacts: [", "malformed YAML"),
        ("wrench: [0,0,0,0,0,0]", "missing required key 'contacts'"),
        ("contacts: []\nwrench: [0,0,0,0,0,0]", "non-empty"),
        (
            "contacts:\n  - {position: [0,0,0], normal: [0,0,1], mu: 0}\nwrench: [0,0,0,0,0,0]",
            "contact 1",
        ),
        (
            "contacts:\n  - {position: [0,0,0], normal: [0,0,1], mu: 1, model: soft}\n"
            "wrench: [0,0,0,0,0,0]",
            "torsion",
        ),
        ("contacts:\n  - {position: [0,0,0], normal: [0,0,1], mu: 1}\nwrench: [0,0,1]", "length 6"),
        (
            "contacts:\n  - {position: [0,0,0], normal: [0,0,1], mu: 1, colour: red}\n"
            "wrench: [0,0,0,0,0,0]",
            "unknown key",
        ),
        (
            "contacts:\n  - {position: [0,0,0], normal: [0,0,1], mu: 1}\nwrench: [0,0,0,0,0,0]\n"
            "jacobian: [[1], [0]]",
            "rows",
        ),
        (
            "contacts:\n  - {position: [0,0,0], normal: [0,0,1], mu: 1}\nwrench: [0,0,0,0,0,0]\n"
            "jacobian: [[1], [0], [0]]\ntorque_lower: [2]\ntorque_upper: [1]",
            "torque_lower",
        ),
        (
            "contacts:\n  - {position: [0,0,0], normal: [0,0,1], mu: 1}\nwrench: [0,0,0,0,0,0]\n"
            "friction_safety: abc",
            "friction_safety",
        ),
        (
            "contacts:\n  - {position: [0,0,0], normal: [0,0,1], mu: 1}\nwrench: [0,0,0,0,0,0]\n"
            "friction_safety: [1, 2]",
            "friction_safety",
        ),
        (
            "contacts:\n  - {position: [0,0,0], normal: [0,0,1], mu: 1}\nwrench: [0,0,0,0,0,0]\n"
            "min_normal: abc",
            "min_normal",
        ),
    ],
)
def test_bad_file_exit_2(tmp_path, capsys, text, match):
    f = write(tmp_path, "bad.yaml", text)
    assert main(["solve", f]) == 2
    err = capsys.readouterr().err
    assert match in err and "Traceback" not in err


def test_missing_file_and_bad_json(tmp_path, capsys):
    assert main(["solve", str(tmp_path / "none.json")]) == 2
    assert "not found" in capsys.readouterr().err
    f = write(tmp_path, "bad.json", "{not json")
    assert main(["solve", f]) == 2
    assert "malformed JSON" in capsys.readouterr().err


def test_unknown_method_exit_2(capsys):
    assert main(["solve", str(EXAMPLES / "antipodal.yaml"), "--method", "magic"]) == 2
    assert "available methods" in capsys.readouterr().err


def test_console_script_runs():
    r = subprocess.run(
        [sys.executable, "-m", "graspforce", "solve", str(EXAMPLES / "antipodal.yaml")],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    assert "0.8175" in r.stdout


def test_paper_grasp_name_wins_over_a_directory(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "tip").mkdir()
    assert main(["solve", "tip"]) == 0
    assert "optimal" in capsys.readouterr().out


def test_compare_json_is_valid_json_with_nulls(tmp_path, capsys):
    f = write(
        tmp_path,
        "twist.yaml",
        TWIST,
    )
    code = main(["compare", f, "--methods", "socp,linear", "--repeat", "1", "--json"])
    out = capsys.readouterr().out
    assert "NaN" not in out
    records = json.loads(out)
    assert code == 1 and all(r["status"] == "infeasible" for r in records)
    assert records[0]["objective_quadratic"] is None and records[0]["forces"][0] is None

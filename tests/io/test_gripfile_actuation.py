"""A grasp file's ``actuation``: J^T lambda = A u + C eta + tau_0 through the command line."""

from __future__ import annotations

import json

import numpy as np
import pytest

from graspforce.cli import main
from graspforce.io.gripfile import load_grasp_file

#: two opposed fingertips on one-joint fingers (arm 0.05 m), both pulled by ONE tendon
#: (A = [1; 1]) of tension u in [0, upper]: the squeeze is the same on both, n = u / 0.05
TENDON = """
contacts:
  - {{position: [0, -0.02, 0], normal: [0, 1, 0], mu: 0.5}}
  - {{position: [0, 0.02, 0], normal: [0, -1, 0], mu: 0.5}}
wrench: [0, 0, -1, 0, 0, 0]
jacobian: [[0.05, 0], [0, 0], [0, 0], [0, 0.05], [0, 0], [0, 0]]
actuation:
  matrix: [[1], [1]]
  lower: [0]
  upper: [{upper}]
{extra}
"""


def _file(tmp_path, upper="null", extra=""):
    path = tmp_path / "tendon.yaml"
    path.write_text(TENDON.format(upper=upper, extra=extra))
    return str(path)


def test_the_tendon_tension_is_the_squeeze_the_weight_needs(tmp_path, capsys):
    """1 N hung on two mu = 0.5 contacts needs a squeeze of 1 N each: u = 0.05 N m."""
    assert main(["solve", _file(tmp_path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    np.testing.assert_allclose(out["actuator_forces"], [0.05], rtol=1e-6)
    np.testing.assert_allclose([c["normal_force"] for c in out["contacts"]], [1, 1], rtol=1e-6)
    gfile = load_grasp_file(_file(tmp_path))
    assert gfile.problem.actuation.n_actuators == 1
    assert gfile.problem.actuation.n_unreachable == 1  # the two joints cannot differ


def test_a_tendon_too_weak_is_infeasible(tmp_path, capsys):
    assert main(["solve", _file(tmp_path, upper="0.01")]) == 1
    assert "infeasible" in capsys.readouterr().out


@pytest.mark.parametrize(
    "extra,upper,words",
    [
        ("", "null, 1", "actuator upper limits"),
        ("  uper: [1]", "null", "unknown key(s) ['uper']"),
        ("  offset: [1]", "null", "offset tau_0"),
    ],
)
def test_a_bad_actuation_says_what_is_wrong(tmp_path, capsys, extra, upper, words):
    assert main(["solve", _file(tmp_path, upper=upper, extra=extra)]) == 2
    err = capsys.readouterr().err
    assert "'actuation'" in err and words in err and err.count("\n") == 1

"""Bad values on the conic form's entry points become InputError / DimensionError."""

from __future__ import annotations

import numpy as np
import pytest

import graspforce as gf
from graspforce.errors import DimensionError, InputError, UnknownMethodError

G_LOAD = [0, 0, -1.0, 0, 0, 0]


@pytest.fixture
def grasp():
    c1 = gf.Contact([0, -0.01, 0], [0, 1, 0], mu=0.6)
    c2 = gf.Contact([0, 0.01, 0], [0, -1, 0], mu=0.6)
    return gf.Grasp([c1, c2])


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"jacobian": np.zeros((6, 0))}, DimensionError, "no columns"),
        ({"max_normal": -1.0}, InputError, "max_normal"),
        ({"max_normal": [1.0, np.nan]}, InputError, "NaN"),
        ({"max_normal": [1.0, 2.0, 3.0]}, DimensionError, "length 2"),
        ({"max_normal": "x"}, InputError, "max_normal"),
        ({"min_normal": 2.0, "max_normal": 1.0}, InputError, ">= min_normal"),
    ],
)
def test_bad_problem_options(grasp, kwargs, error, match):
    with pytest.raises(error, match=match):
        gf.ForceProblem(grasp, **kwargs)


def test_max_normal_accepts_inf_and_is_read_only(grasp):
    p = gf.ForceProblem(grasp, max_normal=[np.inf, 5.0])
    assert p.max_normal.tolist() == [np.inf, 5.0] and not p.max_normal.flags.writeable
    assert gf.ForceProblem(grasp).max_normal is None
    assert p.with_options().max_normal.tolist() == [np.inf, 5.0]


@pytest.mark.usefixtures("compiled_nonlinear")
@pytest.mark.parametrize("method", ["socp", "lmi", "socp_sum", "linear", "nonlinear"])
def test_max_normal_is_honoured(grasp, method):
    """A cap below the unconstrained optimum's normal force makes the load infeasible; a cap
    above it changes nothing."""
    free = gf.solve(grasp, G_LOAD, method=method)
    cap = free.normal_forces.max()
    loose = gf.solve(gf.ForceProblem(grasp, max_normal=2 * cap), G_LOAD, method=method)
    assert loose.found and loose.objective == pytest.approx(free.objective, rel=1e-6)
    tight = gf.solve(gf.ForceProblem(grasp, max_normal=0.5 * cap), G_LOAD, method=method)
    assert tight.status == "infeasible"


@pytest.mark.parametrize(
    ("wrench", "match"),
    [([[1, 2], [3]], "vector"), ("abc", "vector"), ([np.inf, 0, 0, 0, 0, 0], "finite"),
     ([1e308, 0, 0, 0, 0, 0], "at most"), ([1, 2, 3], "length 6")],
)  # fmt: skip
def test_bad_wrench(grasp, wrench, match):
    with pytest.raises(InputError, match=match):
        gf.solve(grasp, wrench)


@pytest.mark.parametrize("method", [None, ["socp"], 3, "nope"])
def test_bad_method(grasp, method):
    with pytest.raises(UnknownMethodError, match="available methods"):
        gf.solve(grasp, G_LOAD, method=method)


def test_bad_certificate_inputs(grasp):
    p = gf.ForceProblem(grasp)
    C = gf.Certificate
    with pytest.raises(DimensionError):
        C.from_multipliers(p, np.zeros(6), np.zeros(6), np.zeros(5))
    with pytest.raises(DimensionError):
        C.from_multipliers(p, np.zeros(6), np.zeros(4), np.zeros(6))
    with pytest.raises(InputError, match="objective"):
        C.from_multipliers(p, np.zeros(6), np.zeros(6), np.zeros(6), objective="cubic")
    with pytest.raises(DimensionError):
        C.from_ray(p, np.zeros(5), np.zeros(6))
    with pytest.raises(InputError):
        C.from_primal(p, np.zeros(6), "x")


def test_analysis_diagnostics_checks_its_input():
    with pytest.raises(InputError, match="Grasp"):
        gf.analysis.diagnostics(3)

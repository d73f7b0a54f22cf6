"""core.status: one Status enum that reads as the plain strings, one kernel code map."""

import json

import numpy as np
import pytest

import graspforce as gf
from graspforce.core.solution import STATUSES
from graspforce.core.status import (
    FINAL_CODES,
    KERNEL_STATUS,
    SOLUTION_STATUSES,
    STATUS_CODE,
    KernelCode,
    Status,
)
from graspforce.errors import InputError
from graspforce.realtime import kernel as K


def _pinch(mu=0.6):
    return gf.Grasp(
        [gf.Contact([0, -0.01, 0], [0, 1, 0], mu=mu), gf.Contact([0, 0.01, 0], [0, -1, 0], mu=mu)]
    )


def test_status_is_its_plain_string_everywhere():
    s = Status.OPTIMAL
    assert s == "optimal" and "optimal" == s
    assert str(s) == f"{s}" == "optimal"
    assert json.dumps({"status": s}) == '{"status": "optimal"}'
    assert {"optimal": 1}[s] == 1
    assert Status("numerical_error") is Status.NUMERICAL_ERROR


def test_solution_status_is_a_status_and_compares_to_strings():
    sol = gf.solve(_pinch(), [0, 0, -0.981, 0, 0, 0], "socp")
    assert isinstance(sol.status, Status)
    assert sol.status == "optimal" and sol.found
    bad = gf.solve(_pinch(), [0, 0, 0, 0, 1.0, 0], "socp")  # twist about the pinch axis
    assert bad.status == "infeasible" and isinstance(bad.status, Status)


def test_solution_refuses_an_unknown_status_with_the_allowed_ones():
    p = gf.ForceProblem(_pinch())
    with pytest.raises(InputError, match=r"'optimal', 'infeasible'.*got 'unbounded'"):
        gf.Solution(p, np.zeros(6), np.zeros(p.n_vars), "unbounded", "socp")
    assert STATUSES == SOLUTION_STATUSES and Status.UNBOUNDED not in STATUSES


def test_kernel_uses_the_core_codes_and_every_answer_code_has_a_status():
    for code in KernelCode:
        assert getattr(K, code.name) == code.value
        assert type(getattr(K, code.name)) is int  # numba freezes plain ints
    assert set(KERNEL_STATUS) == set(KernelCode) - {KernelCode.BAD_INPUT}
    assert set(FINAL_CODES) <= set(KERNEL_STATUS)
    for status, code in STATUS_CODE.items():  # a fallback's code maps back to its status
        assert KERNEL_STATUS[code] is status


def test_realtime_statuses_come_from_the_map():
    rt = gf.RealtimeSolver(gf.ForceProblem(_pinch()))
    assert rt.solve([0, 0, -0.001, 0, 0, 0]).status is Status.OPTIMAL
    assert rt.solve([0, 0, 0, 0, 1.0, 0]).status is Status.INFEASIBLE
    tr = gf.track(rt.problem, [[0, 0, -0.001, 0, 0, 0]] * 3, solver=rt)
    assert tr.status.tolist() == ["optimal"] * 3 and tr.found.all()

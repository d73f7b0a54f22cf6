"""solve_many's torque rows equal the ones RealtimeSolver takes from conic_form.

The batch packs its ForceProblem members' torque rows in Python from ``p.limit_rows``
(conic_form.unit_limit_rows) and copies them into the kernel's buffers in compiled code;
this test pins the copied rows, row by row, to realtime.solver._torque_rows(ConicForm(p),
1/W), the rows of the Clarabel form's blocks.
"""

from __future__ import annotations

import numpy as np
import pytest

import graspforce as gf
from _rt_grasps import rt_problem
from graspforce.core.conic_form import ConicForm
from graspforce.realtime import batch_setup as BS
from graspforce.realtime.batch_pack import pack
from graspforce.realtime.solver import _torque_rows

# the real-time kernels compile once per session, before these tests (tests/conftest.py)
pytestmark = pytest.mark.usefixtures("compiled_realtime")


def _one_sided_with_a_dead_joint(never: bool) -> gf.ForceProblem:
    p = rt_problem(4, "soft", seed=11, torsion_weight=0.5)
    J = np.array(p.jacobian, copy=True)
    J[:, 0] = 0.0  # a joint no contact moves
    lo = np.array(p.torque_lower, copy=True)
    up = np.array(p.torque_upper, copy=True)
    lo[0], up[0] = (0.2, 1.0) if never else (-1.0, 1.0)  # tau = 0 outside / inside
    lo[1] = -np.inf  # one-sided limit
    return gf.ForceProblem(p.grasp, jacobian=J, torque_lower=lo, torque_upper=up,
                           torsion_weight=0.5)  # fmt: skip


@pytest.mark.parametrize(
    "problem",
    [
        rt_problem(3, "hard", seed=1),
        rt_problem(6, "soft", seed=2, torsion_weight=0.3),
        rt_problem(15, "soft", seed=3),
        _one_sided_with_a_dead_joint(never=False),
        _one_sided_with_a_dead_joint(never=True),
    ],
)
def test_compiled_torque_rows_equal_the_conic_form_rows(problem):
    winv = 1.0 / problem.weights
    want = _torque_rows(ConicForm(problem), winv)
    # behind a Grasp and a problem of another size: the member's rows are found by offset
    other = rt_problem(5, "soft", seed=9)
    packed = pack([other.grasp, other, problem])
    q, m = int(packed.mi[2, BS.MI_Q]), winv.size
    assert q == want.rows.shape[0]
    A, b = np.full((q, m), np.nan), np.full(q, np.nan)
    BS._torque_rows(2, packed.mi, packed.rflat, packed.rb, A, b, 0, m)
    assert bool(packed.mi[2, BS.MI_NEVER]) == (want.never.size > 0)
    np.testing.assert_allclose(A, want.rows, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(b, want.bconst, rtol=1e-12, atol=1e-15)


def test_a_mixed_batch_packs_each_members_own_rows():
    """Members of several sizes, one without limits and one that can never hold, packed at
    once (conic_form.unit_limit_rows_many): each member's rows are its own conic-form rows."""
    items = [
        rt_problem(6, "soft", seed=2, torsion_weight=0.3),
        rt_problem(4, "hard", seed=5, torque_limits=False),
        _one_sided_with_a_dead_joint(never=True),
        rt_problem(3, "hard", seed=1),
        _one_sided_with_a_dead_joint(never=False),
    ]
    packed = pack(items)
    for i, p in enumerate(items):
        winv = 1.0 / p.weights
        want = _torque_rows(ConicForm(p), winv)
        q, m = int(packed.mi[i, BS.MI_Q]), winv.size
        assert q == want.rows.shape[0]
        assert bool(packed.mi[i, BS.MI_NEVER]) == (want.never.size > 0)
        A, b = np.full((q, m), np.nan), np.full(q, np.nan)
        BS._torque_rows(i, packed.mi, packed.rflat, packed.rb, A, b, 0, m)
        np.testing.assert_allclose(A, want.rows, rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(b, want.bconst, rtol=1e-12, atol=1e-15)

"""solve_many's compiled torque rows equal the ones RealtimeSolver takes from conic_form.

The batch builds its ForceProblem members' torque rows in compiled code (speed); this test
pins them, row by row, to realtime.solver._torque_rows(ConicForm(p), 1/W), the one assembly.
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
    packed = pack([problem])
    q, m = int(packed.mi[0, BS.MI_Q]), winv.size
    assert q == want.rows.shape[0]
    A, b = np.full((q, m), np.nan), np.full(q, np.nan)
    never, rows = BS._torque_rows(0, packed.mi, packed.jflat, packed.tlim, winv, A, b, 0, q, m)
    assert rows == q
    assert bool(never) == (want.never.size > 0)
    np.testing.assert_allclose(A, want.rows, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(b, want.bconst, rtol=1e-12, atol=1e-15)

"""gf.manipulation.verify_plan: the pour is held the whole way in MuJoCo (hand frame, g(t)
applied), and fails with half the squeeze or beyond the plan's largest speed-up."""

from __future__ import annotations

import importlib.util

import numpy as np
import pytest

import graspforce as gf
from _paths import EXAMPLES
from graspforce.errors import InputError
from graspforce.manipulation import plan, verify_plan

pytestmark = pytest.mark.mujoco  # verify_plan simulates the pour in MuJoCo

_EX = EXAMPLES / "manipulation.py"
_spec = importlib.util.spec_from_file_location("manipulation_example", _EX)
example = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(example)

# The 15-contact power grasp in MuJoCo's torque-driven hand needs more squeeze than the 5 %
# of verify's default: the pour's first loads run along the cup's axis (friction only), and
# the static verify of those loads finds hold factors 1.1-2.2 (tests below: k = 1.25 fails).
SQUEEZE = 2.5


@pytest.fixture(scope="module")
def cup():
    sc = gf.scenarios.paper_grasp("cylinder", model="hard")
    return sc, plan(sc, example.pour())


def test_pour_is_held_the_whole_way(cup):
    sc, p = cup
    assert p.held.all()
    res = verify_plan(sc, p, squeeze=SQUEEZE)
    assert res.held and res.first_failure is None, res.summary()
    assert res.mode == "hand" and res.held_samples_planned == len(p.times)
    assert res.max_drift_mm < 2.0 and res.max_rotation_deg < 3.0
    assert np.all(np.diff(res.drift_mm) >= 0) and res.drift_mm[-1] == res.max_drift_mm


def test_half_the_squeeze_fails(cup):
    sc, p = cup
    res = verify_plan(sc, p, squeeze=SQUEEZE / 2)
    assert not res.held and res.first_failure is not None
    # the bound is broken by the reported sample's time, not before the previous one
    i = res.first_failure
    assert res.drift_mm[i] >= 2.0 or res.rotation_deg[i] >= 3.0
    assert i == 0 or (res.drift_mm[i - 1] < 2.0 and res.rotation_deg[i - 1] < 3.0)


def test_beyond_the_largest_speedup_fails(cup):
    sc, p = cup
    below = plan(sc, example.pour().scaled(0.9 * p.speedup))
    assert below.held.all()
    assert verify_plan(sc, below, squeeze=SQUEEZE).held
    beyond = plan(sc, example.pour().scaled(2.0 * p.speedup))
    first_unheld = int(np.argmax(~beyond.held))
    assert not beyond.held.all()
    res = verify_plan(sc, beyond, squeeze=SQUEEZE)
    assert not res.held, res.summary()
    assert res.held_samples_planned == beyond.held.sum()
    assert res.first_failure >= first_unheld  # slips only once the plan runs out of forces


def test_verify_plan_bad_input(cup):
    sc, p = cup
    with pytest.raises(InputError, match="duration"):
        verify_plan(sc, p, duration=1.0)
    with pytest.raises(InputError, match="Plan"):
        verify_plan(sc, object())
    with pytest.raises(InputError, match="squeeze"):
        verify_plan(sc, p, squeeze=-1)
    tripod = gf.scenarios.paper_grasp("tripod", model="hard")
    with pytest.raises(InputError, match="do not fit"):
        verify_plan(tripod, p)
    broken = gf.manipulation.Plan(**{**p.__dict__, "forces": np.full_like(p.forces, np.nan)})
    with pytest.raises(InputError, match="first sample"):
        verify_plan(sc, broken)

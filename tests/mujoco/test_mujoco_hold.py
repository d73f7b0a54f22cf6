"""graspforce.mujoco.hold: the realtime solver in the loop at the control rate, the hand's own
actuators holding the object while the load changes (a pinch of our own)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from _mj_models import pinch_xml, slide_finger_xml
from graspforce.errors import DimensionError, InputError
from graspforce.mujoco import grasp_at, hold, load_hand

pytestmark = pytest.mark.mujoco  # MuJoCo loads and simulates in every test
mujoco = pytest.importorskip("mujoco")

MU, MASS, EXTRA, ETA = 0.5, 0.05, 1.0, 1.2


def _pinch(tmp_path):
    """The pinch (motors on two slide pads, a 50 g cube) with MuJoCo's no-slip solver and
    elliptic cones: its default soft friction creeps (the cube slides ~ f_t (1 - d) A / (b d),
    tens of mm in 0.4 s for these light pads), which would hide what the loop does."""
    path = tmp_path / "pinch_noslip.xml"
    path.write_text(pinch_xml(mu=MU, mut=0.002, condim=3, mass=MASS, noslip=True))
    sc = grasp_at(load_hand(str(path)), [0.0201, 0.0201], "box")
    return replace(sc, problem=sc.problem.with_options(friction_safety=ETA))


def _ramp(t):
    """An extra downward pull growing to EXTRA [N] over 0.3 s, then held."""
    return np.array([0.0, 0.0, -EXTRA * min(t / 0.3, 1.0), 0.0, 0.0, 0.0])


def test_the_closed_loop_holds_a_growing_load_the_open_loop_drops(tmp_path):
    sc = _pinch(tmp_path)
    closed = hold(sc, 0.5, _ramp)
    assert closed.held_all, closed.summary()
    assert all(s == "optimal" for s in closed.status) and not np.any(closed.clipped)
    # the last period by hand: each pad squeezes eta (m g + EXTRA) / (2 mu); the left motor
    # has gear 2 (ctrl = force / 2), the right gear 1
    n = ETA * (MASS * 9.81 + EXTRA) / (2 * MU)
    np.testing.assert_allclose(closed.forces[-1][[0, 3]], [n, n], rtol=1e-6)
    np.testing.assert_allclose(closed.controls[-1], [n / 2, n], rtol=1e-6)
    np.testing.assert_allclose(closed.wrenches[-1], sc.weight + _ramp(closed.times[-1]))
    opened = hold(sc, 0.5, _ramp, feedback=False)
    assert not opened.held_all and not opened.feedback
    np.testing.assert_allclose(opened.controls[-1], opened.controls[0])  # never re-solved
    assert "open loop: lost" in opened.summary()


def test_a_load_trajectory_row_per_period(tmp_path):
    sc = _pinch(tmp_path)
    m = sc.hand.model
    rate = 1.0 / (10 * m.opt.timestep)
    rows = np.array([_ramp(i / rate) for i in range(3)])  # the last row holds after its end
    rec = hold(sc, 0.1, rows, rate=rate)
    assert rec.times.shape == (len(rec.status),) and rec.forces.shape[1] == sc.problem.n_vars
    assert len(rec.times) == round(0.1 * rate)
    np.testing.assert_allclose(rec.wrenches[1], sc.weight + rows[1])
    np.testing.assert_allclose(rec.wrenches[-1], sc.weight + rows[-1])
    assert rec.held_all


def test_bad_hold_input(tmp_path):
    sc = _pinch(tmp_path)
    with pytest.raises(DimensionError, match=r"shape \(n, 6\)"):
        hold(sc, 0.1, np.zeros((4, 3)))
    with pytest.raises(InputError, match="6 finite numbers"):
        hold(sc, 0.1, lambda t: [0.0, 1.0])
    with pytest.raises(InputError, match="rate must be in"):
        hold(sc, 0.1, rate=1e6)
    with pytest.raises(InputError, match="seconds must be"):
        hold(sc, -1.0)
    free = mujoco.MjModel.from_xml_string(slide_finger_xml())
    bare = grasp_at(load_hand(free), [0.0], "o", contacts=[("f", [0.01, 0, 0], [1, 0, 0])])
    with pytest.raises(InputError, match="has none"):
        hold(bare, 0.1)

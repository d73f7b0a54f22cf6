"""Criteria ``rerun`` and ``reach`` (robustness/readings.py) on cases with known answers."""

import numpy as np
import pytest

import graspforce as gf
from graspforce.errors import InputError
from graspforce.objects import Box, Cylinder
from graspforce.robustness import RobustnessSettings, on_face, robustness

TAU_U = 1.0  # [N m] (here: N) limit on each normal force, through J
MU = 0.6


def squeeze():
    """Two hard contacts on opposite faces, load 1 N along +y at the centre; J maps each
    normal force to one joint with limit TAU_U. Holds iff each contact carries 0.5 N of
    tangential force within its cone: iff min_i mu_i' >= 0.5 / TAU_U."""
    c1 = gf.Contact([-0.01, 0, 0], [1, 0, 0], MU, tangent=[0, 1, 0])
    c2 = gf.Contact([0.01, 0, 0], [-1, 0, 0], MU, tangent=[0, 1, 0])
    J = np.zeros((6, 2))
    J[0, 0] = J[3, 1] = 1.0
    p = gf.ForceProblem(gf.Grasp([c1, c2]), jacobian=J, torque_lower=[-10.0, -10.0],
                        torque_upper=[TAU_U, TAU_U])  # fmt: skip
    return p, np.array([0.0, 1.0, 0.0, 0.0, 0.0, 0.0])


def test_rerun_fails_exactly_when_the_rerun_is_not_optimal():
    res = robustness(squeeze(), method="socp", sigma=0.0, mu_cv=0.3, samples=120, seed=5,
                     criteria=("rerun", "replan"), kappas=(1.1,))  # fmt: skip
    s = res.samples
    mu = MU * np.exp(s[["x_c1_mu", "x_c2_mu"]].to_numpy())
    need = 0.5 / TAU_U
    clear = np.abs(mu.min(axis=1) - need) > 1e-6
    expected_fail = mu.min(axis=1) < need
    failed = ~(s["rerun_factor"].to_numpy() <= 1.1)
    assert 10 < expected_fail.sum() < 110  # the case is not trivial
    assert np.array_equal(failed[clear], expected_fail[clear])
    assert np.array_equal(failed, s["rerun_status"].to_numpy() != "optimal")
    assert np.array_equal(s["rerun_status"], s["replan_status"])  # one re-run, read twice
    assert set(s["rerun_factor"]) <= {0.0, np.inf}


def test_zero_uncertainty_never_fails():
    res = robustness("tip", method=["socp", "linear:4"], sigma=0.0, samples=4, seed=1,
                     criteria=("rerun", "reach"), kappas=(1.1,))  # fmt: skip
    assert (res.samples["rerun_factor"] == 0).all()
    assert (res.samples["reach_status"] == "reached").all()
    assert (res.curves.p_f == 0).all()


def test_a_contact_moved_off_its_face_fails_reach():
    # thumb pad (contact 1) moved 20 mm along its face: the cube's half side is 10.5 mm
    res = robustness("tip", method="socp", sigma=0.0, mean=[[0.02, 0.0], [0.0, 0.0]],
                     samples=3, criteria=("reach", "grip"), kappas=(1.1,))  # fmt: skip
    assert (res.samples["reach_status"] == "off_face").all()
    assert np.isinf(res.samples["reach_factor"]).all()


def test_reach_is_seeded_and_the_same_for_every_method():
    kw = dict(method=["socp", "linear:4"], sigma=0.002, samples=6, seed=3, criteria=("reach",),
              kappas=(1.1,))  # fmt: skip
    a, b = robustness("tip", **kw), robustness("tip", **kw)
    assert a.samples["reach_status"].tolist() == b.samples["reach_status"].tolist()
    by = a.samples.groupby("method")["reach_status"].apply(list)
    assert by["socp"] == by["linear:4"]
    assert set(a.samples["reach_status"]) <= {"reached", "off_face", "unreachable"}


def test_reach_needs_the_hand_and_the_object():
    with pytest.raises(InputError, match="reach"):
        robustness(squeeze(), sigma=0.001, samples=2, criteria=("reach",))


def test_on_face_box_and_cylinder():
    box = Box.cube(0.02, 0.1)
    assert on_face(box, "+x", 0.01, -0.01) and not on_face(box, "+x", 0.0101, 0.0)
    cyl = Cylinder(0.02, 0.04, 1.0)
    assert on_face(cyl, "side", 0.02, 10.0)  # v wraps around the axis
    assert not on_face(cyl, "side", 0.0201, 0.0)
    assert on_face(cyl, "top", 0.014, 0.014) and not on_face(cyl, "top", 0.015, 0.015)


def test_settings_are_checked_once_and_unknown_options_named():
    st = RobustnessSettings(method=["socp"], criteria=("grip", "rerun"), samples=5)
    assert st.methods == ("socp",) and st.criteria == ("grip", "rerun")
    with pytest.raises(InputError, match="unknown robustness option"):
        robustness("tip", sigmaa=0.001)
    with pytest.raises(InputError, match="criterion"):
        RobustnessSettings(criteria=("grasp",))


@pytest.mark.usefixtures("compiled_nonlinear")
def test_table10_side_by_side_names_the_paper_and_our_kappa():
    from graspforce.robustness.report import markdown, table10_side_by_side

    res = robustness("tip", method=["nonlinear"], sigma=0.0, samples=3,
                     criteria=("grip", "rerun"), kappas=(1.1,))  # fmt: skip
    t = table10_side_by_side(res)
    assert list(t.columns) == ["grasp", "model", "method", "paper p_f [%]", "grip (κ = 1.1)",
                               "rerun"]  # fmt: skip
    assert t["paper p_f [%]"].iloc[0] == "0.5"
    assert t["rerun"].iloc[0].startswith("0.0 [")
    text = markdown(res)
    assert "κ is our own choice" in text and "σ = 0.0 mm" in text

"""The tip layout and load inferred from the paper's Tables 4-5 (docs/fidelity.md)."""

import functools

import numpy as np
import pytest

import graspforce as gf
import graspforce.scenarios as S
from graspforce.errors import InputError

#: Table 4 invariants (frame-independent) and the tolerance the issue states: 5 %.
NORMAL = {"nonlinear": 0.827, "lmi": 0.827, 4: 1.29, 10: 0.879, 20: 0.842}
TANGENTIAL = (0.250, 0.497)  # |(λ_t, λ_o)| of the thumb and the index [N]
REL = 0.05


@functools.cache
def tip(model="hard", geometry="paper"):
    return S.paper_grasp("tip", model, geometry=geometry)


def _solve(sc, key, load):
    if isinstance(key, int):
        return gf.solve(sc.problem, load, method="linear", segments=key)
    return gf.solve(sc.problem, load, method=key)


@pytest.mark.usefixtures("compiled_nonlinear")
@pytest.mark.parametrize("key", list(NORMAL))
def test_paper_tip_reproduces_table4_normal_forces(key):
    sc = tip()
    sol = _solve(sc, key, S.representative_load("tip"))
    assert sol.status == "optimal"
    assert sol.normal_forces == pytest.approx([NORMAL[key]] * 2, rel=REL)


@pytest.mark.usefixtures("compiled_nonlinear")
@pytest.mark.parametrize("method", ["nonlinear", "lmi", "socp"])
def test_paper_tip_reproduces_table4_tangential_magnitudes(method):
    sol = gf.solve(tip().problem, S.representative_load("tip"), method=method)
    mags = [np.linalg.norm(f[1:3]) for f in sol.forces]
    assert mags == pytest.approx(TANGENTIAL, rel=REL)
    # the index (contact 2) is the one on its cone: |f_t| = mu lambda_n
    assert mags[1] == pytest.approx(0.6 * sol.normal_forces[1], rel=1e-4)


def test_opposed_tip_cannot_reproduce_table4():
    """Exactly opposite pads: the squeeze is along the normals, so the LP differs from the
    exact answer in the normal forces only (its t and o equal the exact ones), while Table 4
    prints linear-4's o one tenth of a newton away from the nonlinear o."""
    sc = tip(geometry="opposed")
    w = S.representative_load("tip", geometry="opposed")
    exact = gf.solve(sc.problem, w, method="socp")
    lp = gf.solve(sc.problem, w, method="linear", segments=4)
    assert np.allclose(np.array(lp.forces)[:, 1:], np.array(exact.forces)[:, 1:], atol=1e-6)
    assert abs(lp.forces[0][2] - (-0.050)) > 0.09  # the paper's linear-4 lambda_1,o
    paper = tip()
    lp_paper = gf.solve(paper.problem, S.representative_load("tip"), method="linear", segments=4)
    assert lp_paper.forces[0][2] == pytest.approx(-0.050, abs=0.01)


def test_paper_tip_layout():
    sc = tip()
    p1, p2 = (c.position for c in sc.contacts)
    local = (p2 - p1) @ sc.object.rotation  # cube axes: e1 = index normal, e2 = t
    assert local[0] == pytest.approx(-0.021, abs=1e-6)
    assert np.hypot(local[1], local[2]) == pytest.approx(S.TIP_PAD_OFFSET, abs=1e-6)
    tilt = np.degrees(np.arctan2(np.hypot(*local[1:]), abs(local[0])))
    assert tilt == pytest.approx(12.9, abs=0.05)
    t1, t2 = (c.frame[:, 1] for c in sc.contacts)
    assert np.allclose(t1, t2) and np.allclose(t1, sc.object.rotation[:, 1])
    assert sc.hand.within_limits(sc.q) and sc.ik.penetration <= 1e-3
    opp = tip(geometry="opposed")
    q = (opp.contacts[1].position - opp.contacts[0].position) @ opp.object.rotation
    assert np.hypot(q[1], q[2]) < 1e-6
    assert opp.hand.within_limits(opp.q) and opp.ik.penetration <= 1e-3


def test_representative_tip_load():
    sc = tip()
    w = S.representative_load("tip")
    n1 = sc.contacts[0].normal
    assert abs(w[:3] @ n1) < 1e-12  # in the plane of the faces
    assert np.linalg.norm(w[:3]) == pytest.approx(np.hypot(0.485, 0.486), rel=1e-12)
    assert np.linalg.norm(w[3:]) < 1e-4  # applied (almost) at the centre of mass [N m]
    assert not sc.problem.outside_range(w)
    ws = S.representative_load("tip", "soft")  # Table 5's row: same force, a 1 N mm twist
    assert np.linalg.norm(ws[:3] - w[:3]) < 2e-3
    assert abs(ws[3:] @ n1) == pytest.approx(1.05e-3, rel=0.05)


def test_table5_row_is_the_soft_optimum_at_its_own_load():
    """Table 5 balances a load with a 1.05 N mm twist about the normals: at that load the
    exact SF optimum is the printed row (3 digits), and two hard contacts cannot hold it."""
    w = S.representative_load("tip", "soft")
    sol = gf.solve(tip("soft").problem, w, method="socp")
    f = np.array(sol.forces)
    assert f[:, 0] == pytest.approx([0.841, 0.841], rel=0.01)
    assert np.linalg.norm(f[:, 1:3], axis=1) == pytest.approx([0.239, 0.505], rel=0.02)
    assert f[0, 3] == pytest.approx(0.00099, abs=2e-4)
    assert not gf.solve(tip().problem, w, method="socp").found


@pytest.mark.usefixtures("compiled_nonlinear")
def test_soft_optimum_never_above_hard_at_same_load():
    """SF cone ⊇ HF cone (λ_m = 0 slice), so the exact SF ||λ||² <= HF's; the paper's rows
    (Table 5 1.726 N² vs Table 4 1.677 N²) break this bound, ours keep it."""
    w = S.representative_load("tip")
    hard = gf.solve(tip().problem, w, method="socp").objective
    soft = gf.solve(tip("soft").problem, w, method="socp").objective
    assert soft <= hard * (1 + 1e-6)
    from graspforce.report.paper import paper_norm2

    assert paper_norm2(4, "nonlinear") == pytest.approx(1.677, abs=1e-3)
    assert paper_norm2(5, "nonlinear") == pytest.approx(1.726, abs=1e-3)


def test_cylinder_has_one_layout_and_bad_geometry_is_an_input_error():
    a = S.paper_grasp("cylinder", geometry="paper")
    b = S.paper_grasp("cylinder", geometry="opposed")
    assert np.allclose(a.q, b.q)
    with pytest.raises(InputError, match="geometry"):
        S.paper_grasp("tip", geometry="skewed")
    with pytest.raises(InputError, match="geometry"):
        S.representative_load("tip", geometry="tilted")
    w = S.representative_load("cylinder")
    weight = S.loads("cylinder", 1, f_max=0.0)[0]
    assert np.allclose(w[:3], weight[:3] + S.LOAD_RANGE["cylinder"] / 2 * S.directions()[0])


def test_paper_tripod_is_coplanar_with_t_along_the_axis():
    """Table 9's t column (<= 0.29 %): the pads in one plane across the cylinder's axis, t
    along it. Then null(G) has no t component (the three out-of-plane rows fix the three
    l_t alone), so every method gives the same l_t; the earlier layout (3 mm of height
    spread, the thumb's t 37 deg off the axis) moves them by percent."""
    assert S.paper_grasp("tripod").geometry == S.DEFAULT_GEOMETRY["tripod"] == "opposed"
    sc = S.paper_grasp("tripod", geometry="paper")
    axis = sc.object.rotation[:, 2]
    heights = [(c.position - sc.object.com) @ axis for c in sc.contacts]
    assert np.ptp(heights) < 1e-5  # [m]
    for c, a in zip(sc.contacts, S.TRIPOD_ANGLES):
        assert abs(c.frame[:, 1] @ axis) == pytest.approx(1.0, abs=1e-6)
        radial = (c.position - sc.object.com) - ((c.position - sc.object.com) @ axis) * axis
        assert np.degrees(np.arctan2(radial[1], radial[0])) == pytest.approx(a, abs=0.05)
    assert sc.hand.within_limits(sc.q) and sc.ik.penetration <= 1e-3
    N = sc.problem.null_space
    t_rows = sc.problem.normal_index + 1
    assert np.abs(N[t_rows]).max() < 1e-3  # (unit basis; the IK's residual)
    w = sc.weight.copy()
    w[:3] += 10.0 * S.directions()[6]
    exact = np.array(gf.solve(sc.problem, w, method="nonlinear").forces)
    lp = np.array(gf.solve(sc.problem, w, method="linear", segments=4).forces)
    assert np.abs(lp[:, 1] - exact[:, 1]).max() < 1e-2 * np.abs(exact[:, 1]).max()
    assert np.abs(lp[:, [0, 2]] - exact[:, [0, 2]]).max() > 0.1  # the LP moves n and o
    old = S.paper_grasp("tripod", geometry="opposed")
    old_heights = [(c.position - old.object.com) @ axis for c in old.contacts]
    assert np.ptp(old_heights) > 1e-3
    assert np.abs(old.problem.null_space[t_rows]).max() > 0.02


def test_tip_sweep_infeasible_counts_per_layout():
    """The counts the scenarios docstring and README state (recomputed, HF, n = 100)."""
    paper = S.infeasible_loads("tip", "hard").reshape(18, 100)
    assert paper.sum() == 9
    assert sorted(np.nonzero(paper.any(axis=1))[0] + 1) == [1, 11]
    assert S.infeasible_loads("tip", "hard", geometry="opposed").sum() == 23

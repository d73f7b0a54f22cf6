"""The paper's grasps: geometry, IK postures, weights, loads and solvability."""

import functools

import numpy as np
import pytest

import graspforce as gf
import graspforce.scenarios as S
from graspforce.errors import InputError
from graspforce.hand import default_hand
from graspforce.hand.ik import ContactTarget, UnreachableError, solve_ik
from graspforce.objects import Cylinder

MODELS = ("hard", "soft")


@functools.cache
def scenario(name, model="hard"):
    return S.paper_grasp(name, model)


def _bone_distance(sc, i):
    """Distance of contact i from its bone's axis segment, and where along it (0..1)."""
    digit, seg_name = sc.contact_links[i]
    seg = sc.hand.segment(digit, seg_name)
    t = sc.hand.fingers[digit].frames(sc.hand.digit_q(sc.q, digit))[seg.link]
    a, b = t[:3, :3] @ seg.start + t[:3, 3], t[:3, 3]
    p = sc.contacts[i].position
    s = np.clip((p - a) @ (b - a) / ((b - a) @ (b - a)), 0.0, 1.0)
    return np.linalg.norm(p - (a + s * (b - a))), s, seg.radius


@pytest.mark.parametrize("name", S.GRASPS)
def test_contacts_on_surface_on_phalanx_with_surface_normals(name):
    sc = scenario(name)
    obj = sc.object
    for i, c in enumerate(sc.contacts):
        assert abs(obj.signed_distance(c.position)) < 5e-4
        n_surf = obj.normal_at(c.position)
        assert np.degrees(np.arccos(np.clip(c.normal @ n_surf, -1, 1))) < 1.0
        digit, _seg = sc.contact_links[i]
        if digit == "palm":
            assert abs(c.position[2] - sc.hand.palm.surface_z) < 5e-4
            assert np.allclose(c.normal, [0, 0, 1], atol=1e-6)
            assert sc.hand.palm.contains(c.position[:2])
        else:
            d, s, radius = _bone_distance(sc, i)
            assert abs(d - radius) < 5e-4, (name, i)  # on the skin of that phalanx
            assert 0.0 < s < 1.0


@pytest.mark.parametrize("name", S.GRASPS)
def test_posture_within_joint_limits(name):
    sc = scenario(name)
    assert sc.q.shape == (25,)
    assert sc.hand.within_limits(sc.q)


def _worst_axis_penetration(sc, n=15):
    """Independent check: 15 points along every bone axis, signed distance minus radius."""
    worst = 0.0
    frames = sc.hand.frames(sc.q)
    for (digit, _name), seg in sc.hand.segments.items():
        t = frames[digit][seg.link]
        a, b = t[:3, :3] @ seg.start + t[:3, 3], t[:3, 3]
        for s in np.linspace(0.0, 1.0, n):
            worst = max(worst, seg.radius - sc.object.signed_distance(a + s * (b - a)))
    return worst


@pytest.mark.parametrize("name", S.GRASPS)
def test_no_bone_or_palm_penetrates_the_object(name):
    # skin gives by about a millimetre; deeper is an IK artefact (bones off the contacts)
    sc = scenario(name)
    depth, where = sc.hand.penetration(sc.q, sc.object)
    assert depth <= 1e-3, (name, where, depth)
    assert depth == pytest.approx(sc.ik.penetration)
    assert _worst_axis_penetration(sc) <= 1e-3
    assert depth >= -1e-6  # the contact bones touch the object


def test_contact_counts_and_table6_numbering():
    assert [len(scenario(n).contacts) for n in S.GRASPS] == [2, 3, 15]
    links = scenario("cylinder").contact_links
    expected = [("thumb", "proximal"), ("thumb", "distal")]
    for d in ("index", "middle", "ring"):
        expected += [(d, "proximal"), (d, "middle"), (d, "distal")]
    expected += [("little", "proximal"), ("little", "distal"), ("palm", "palm"), ("palm", "palm")]
    assert links == expected
    assert [d for d, _ in scenario("tripod").contact_links] == ["thumb", "index", "middle"]


def test_tip_contact_line_through_com():
    sc = scenario("tip")
    p1, p2 = (c.position for c in sc.contacts)
    com = sc.object.com
    u = (p2 - p1) / np.linalg.norm(p2 - p1)
    assert np.linalg.norm(np.cross(com - p1, u)) < 1e-9
    assert np.linalg.matrix_rank(sc.grasp.grasp_matrix(), tol=1e-9) == 5


@pytest.mark.parametrize("name", S.GRASPS)
def test_paper_parameters_and_weight(name):
    sc = scenario(name)
    mass = {"tip": 0.1, "tripod": 1.0, "cylinder": 10.0}[name]
    mu = {"tip": 0.6, "tripod": 2.0, "cylinder": 1.0}[name]
    assert sc.object.mass == mass
    assert all(c.mu == mu for c in sc.contacts)
    assert np.allclose(sc.weight[:3], mass * 9.81 * sc.gravity)
    assert np.allclose(sc.weight[3:], 0)
    assert np.allclose(sc.grasp.center, sc.object.com)


@pytest.mark.parametrize("name", S.GRASPS)
@pytest.mark.parametrize("model", MODELS)
def test_weight_alone_is_solvable(name, model):
    sc = scenario(name, model)
    sol = gf.solve(sc.problem, sc.weight, method="socp")
    assert sol.status == "optimal"
    res = sol.residuals()
    assert res["equilibrium"] < 1e-6 and res["torque_violation"] < 1e-6


@pytest.mark.parametrize("model", MODELS)
def test_jacobian_rows_and_torques(model):
    sc = scenario("cylinder", model)
    rows = 4 if model == "soft" else 3
    jac = np.asarray(sc.problem.jacobian)
    assert jac.shape == (15 * rows, 25)
    assert np.all(jac[13 * rows :] == 0)  # palm contacts
    assert np.all(jac[:, :2] == 0)  # wrist columns (palm-fixed frame)
    # a pure normal push of the index distal contact needs flexion torque at its joints
    lam = np.zeros(15 * rows)
    lam[4 * rows] = 1.0
    tau = jac.T @ lam
    sl = sc.hand.slices["index"]
    assert np.all(tau[sl][1:] > 0)
    # rows equal R^T Jv of the contact point: finite-difference the contact position
    cp = sc.contact_points[4]
    h = 1e-6
    k = sl.start + 2
    e = np.zeros(25)
    e[k] = h
    chain = sc.hand.fingers["index"]
    p_plus = chain.point(sc.hand.digit_q(sc.q + e, "index"), cp.link, cp.p_local)
    p_minus = chain.point(sc.hand.digit_q(sc.q - e, "index"), cp.link, cp.p_local)
    dv = (p_plus - p_minus) / (2 * h)
    assert np.allclose(jac[4 * rows : 4 * rows + 3, k], sc.contacts[4].frame.T @ dv, atol=1e-8)


def test_soft_torsion_coefficient():
    sc = scenario("tripod", "soft")
    assert all(c.model == "soft" for c in sc.contacts)
    assert sc.contacts[0].torsion == pytest.approx(3 * np.pi / 16 * 2.0 * 0.005)


def test_directions_table2():
    d = S.directions()
    assert d.shape == (18, 3)
    assert np.allclose(np.linalg.norm(d, axis=1), 1.0)
    assert np.allclose(d[0], [1, 0, 0]) and np.allclose(d[5], [0, 0, -1])
    assert np.allclose(d[6], np.array([1, 1, 0]) / np.sqrt(2))
    assert np.allclose(d[17], np.array([0, -1, -1]) / np.sqrt(2))


@pytest.mark.parametrize("name", S.GRASPS)
def test_loads_are_weight_plus_applied_force(name):
    w = S.loads(name, 5)
    sc = scenario(name)
    assert w.shape == (90, 6)
    applied = w[:, :3] - sc.weight[:3]
    mags = S.magnitudes(name, 5)
    expect = (S.directions()[:, None, :] * mags[None, :, None]).reshape(-1, 3)
    assert np.allclose(applied, expect)
    assert np.allclose(w[:, 3:], 0)


def test_most_loads_feasible_and_reported():
    # a coarse sweep (n = 6, the top magnitude included) of the cylinder grasp
    mask = S.infeasible_loads("cylinder", "hard", n=6)
    assert mask.shape == (108,)
    assert 0 < mask.sum() < 0.1 * mask.size


def test_gravity_parameter():
    sc = S.paper_grasp("cylinder", gravity=[0, 2.0, 0])
    assert np.allclose(sc.gravity, [0, 1, 0])
    assert gf.solve(sc.problem, sc.weight).found  # a vertical 10 kg bottle, thumb up
    with pytest.raises(InputError):
        S.paper_grasp("cylinder", gravity=[0, 0, 0])


def test_bad_names_and_models():
    with pytest.raises(S.UnknownGraspError):
        S.paper_grasp("power")
    assert issubclass(S.UnknownGraspError, InputError)
    with pytest.raises(InputError):
        S.paper_grasp("tip", model="elastic")
    with pytest.raises(InputError):
        S.loads("pinch")
    with pytest.raises(InputError):
        S.loads("tip", 0)


def test_unreachable_ik_target_raises():
    hand = default_hand()
    far = Cylinder(0.02, 0.03, 1.0, position=[0.4, 0.0, 0.1])
    with pytest.raises(UnreachableError, match="not reachable"):
        solve_ik(hand, far, [ContactTarget("index", "distal", "side", 0.0, 0.0)])
    assert issubclass(UnreachableError, InputError)
    with pytest.raises(InputError):
        solve_ik(hand, far, [ContactTarget("index", "metacarpal", "side")])


def test_describe_and_drawing(tmp_path):
    sc = scenario("cylinder")
    text = sc.describe()
    assert "cylinder grasp" in text and text.count("\n") >= 15
    from graspforce.viz import draw_scenario

    sol = gf.solve(sc.problem, sc.weight)
    out = tmp_path / "cyl.png"
    draw_scenario(sc, sol, out)
    assert out.stat().st_size > 10_000

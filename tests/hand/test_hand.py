"""The human hand: sizes, layout, limits, strengths, scaling."""

import numpy as np
import pytest

from graspforce.errors import InputError
from graspforce.hand import HandSizeError, HumanHand, default_hand, scaled
from graspforce.hand.collision import signed_distances
from graspforce.objects import Box, Cylinder

HAND = default_hand()


def test_layout_25_dof():
    assert HAND.dof == 25
    counts = {d: HAND.fingers[d].dof for d in HAND.fingers}
    assert counts == {"thumb": 5, "index": 4, "middle": 4, "ring": 5, "little": 5}
    assert HAND.joint_names[:2] == ["wrist_flex", "wrist_dev"]
    assert len(set(HAND.joint_names)) == 25


def test_length_and_breadth_match_paper():
    assert abs(HAND.measured_length() - 0.189) < 2e-3
    assert abs(HAND.measured_breadth() - 0.084) < 2e-3
    # the Buchholz middle ray is 0.917 L; the offset supplies the rest
    assert HAND.wrist_to_cmc == pytest.approx(0.083 * 0.189, rel=1e-9)


@pytest.mark.parametrize("size", [(0.17, 0.075), (0.205, 0.095), (0.16, 0.07)])
def test_scaled_hands_keep_their_sizes(size):
    hand = scaled(*size)
    assert abs(hand.measured_length() - size[0]) < 2e-3
    assert abs(hand.measured_breadth() - size[1]) < 2e-3


@pytest.mark.parametrize(
    "size", [(1.89, 0.84), (0.05, 0.02), (0.189, 0.2), (0.22, 0.065), (np.nan, 0.08), ("a", 1)]
)
def test_out_of_range_sizes_raise(size):
    with pytest.raises(HandSizeError):
        HumanHand(*size)
    assert issubclass(HandSizeError, InputError)


def test_fingertips_in_anatomical_order():
    q = HAND.neutral()
    tips = {d: HAND.fingertip(q, d) for d in HAND.fingers}
    ys = [tips[d][1] for d in ("index", "middle", "ring", "little")]
    assert ys == sorted(ys)  # y points toward the little finger
    assert tips["middle"][0] > tips["index"][0] > tips["little"][0]
    assert tips["thumb"][1] < tips["index"][1]


def test_flexion_moves_fingers_volarly():
    q = HAND.neutral()
    tip0 = HAND.fingertip(q, "index")
    q[HAND.slices["index"].start + 1] = np.radians(45)
    assert HAND.fingertip(q, "index")[2] > tip0[2] + 0.02


def test_joint_limits_and_torque_signs():
    names = HAND.joint_names
    lo, hi = np.degrees(HAND.lower), np.degrees(HAND.upper)
    i = names.index("index_mcp_flex")
    assert (lo[i], hi[i]) == (0.0, 90.0)
    assert (lo[names.index("index_pip")], hi[names.index("index_pip")]) == (0.0, 100.0)
    assert (lo[names.index("index_dip")], hi[names.index("index_dip")]) == (-10.0, 90.0)
    assert np.all(HAND.torque_upper > 0) and np.all(HAND.torque_lower < 0)
    flex = [k for k, n in enumerate(names) if n.endswith(("_flex", "_pip", "_dip", "_ip"))]
    # flexors are stronger than extensors for every finger joint
    assert np.all(HAND.torque_upper[flex[2:]] > -HAND.torque_lower[flex[2:]])
    # proximal joints carry more moment than distal ones
    assert HAND.torque_upper[i] > HAND.torque_upper[names.index("index_dip")]


def test_segments_and_bad_names():
    seg = HAND.segment("index", "distal")
    assert seg.length == pytest.approx(0.097 * 0.189)
    _p, n = seg.skin(0.5 * seg.length, 0.0)
    assert np.isclose(np.linalg.norm(n), 1.0)
    with pytest.raises(InputError):
        HAND.segment("index", "metacarpal")  # part of the palm, not a segment
    with pytest.raises(InputError):
        HAND.segment("toe", "distal")
    with pytest.raises(InputError):
        HAND.check_q(np.zeros(24))
    assert "torque" in HAND.describe()


def test_palm_contains():
    assert HAND.palm.contains((0.0, 0.0))
    assert not HAND.palm.contains((0.2, 0.0))


def test_penetration_of_bones_and_palm():
    q = HAND.neutral()
    tip = HAND.fingertip(q, "index")
    seg = HAND.segment("index", "distal")
    # a cube whose face cuts 2 mm into the straight index fingertip from above (volar side)
    cube = Box.cube(0.02, 0.1, position=tip + np.array([0.0, 0.0, 0.01 + seg.radius - 0.002]))
    depth, where = HAND.penetration(q, cube)
    assert where == ("index", "distal")
    assert depth == pytest.approx(0.002, abs=1e-9)
    # far away: a negative depth, the clearance
    far = Box.cube(0.02, 0.1, position=[0.0, 0.0, 0.5])
    depth, _ = HAND.penetration(q, far)
    assert depth < -0.4
    # an object sunk 3 mm into the palm's volar skin
    z = HAND.palm.surface_z
    slab = Box([0.01, 0.01, 0.01], 0.1, position=[0.0, 0.0, z + 0.005 - 0.003])
    depth, where = HAND.penetration(q, slab)
    assert where == ("palm", "palm") and depth == pytest.approx(0.003, abs=1e-9)


def test_vectorised_signed_distances_match_the_shapes():
    rng = np.random.default_rng(3)
    rot = np.linalg.qr(rng.normal(size=(3, 3)))[0]
    rot *= np.linalg.det(rot)
    pts = rng.normal(scale=0.04, size=(200, 3))
    for shape in (
        Box([0.02, 0.03, 0.05], 1.0, position=[0.01, 0, 0], rotation=rot),
        Cylinder(0.02, 0.05, 1.0, position=[0, 0.01, 0], rotation=rot),
    ):
        expect = [shape.signed_distance(p) for p in pts]
        assert np.allclose(signed_distances(shape, pts), expect, atol=1e-12)

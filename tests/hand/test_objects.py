"""Box and cylinder surface geometry."""

import numpy as np
import pytest

from graspforce.errors import DimensionError, InputError
from graspforce.objects import GRAVITY, Box, Cylinder


def _rot(seed):
    q, _ = np.linalg.qr(np.random.default_rng(seed).normal(size=(3, 3)))
    return q * np.sign(np.linalg.det(q))


SHAPES = [
    Box.cube(0.021, 0.1, position=[0.01, -0.02, 0.05], rotation=_rot(1)),
    Box([0.02, 0.03, 0.05], 0.3, rotation=_rot(2)),
    Cylinder(0.036, 0.126, 10.0, position=[0.012, 0.0, 0.05], rotation=_rot(3)),
    Cylinder(0.021, 0.028, 1.0),
]


@pytest.mark.parametrize("obj", SHAPES)
def test_surface_points_normals_tangents(obj):
    rng = np.random.default_rng(0)
    for face in obj.faces:
        (u0, u1), (v0, v1) = obj.face_bounds(face)
        for _ in range(10):
            u, v = rng.uniform(u0, u1) * 0.7, rng.uniform(v0, v1) * 0.7
            sp = obj.surface_point(face, u, v)
            assert abs(obj.signed_distance(sp.position)) < 1e-12
            assert obj.signed_distance(sp.position + 1e-4 * sp.normal) < 0  # inward
            assert obj.signed_distance(sp.position - 1e-4 * sp.normal) > 0
            frame = np.column_stack([sp.normal, sp.tangent_u, sp.tangent_v])
            assert np.allclose(frame.T @ frame, np.eye(3))
            assert np.allclose(np.cross(sp.tangent_u, sp.tangent_v), sp.normal)
            back = obj.closest_point(sp.position + 2e-4 * sp.normal)
            assert back.face == face and np.allclose(back.position, sp.position, atol=1e-9)


@pytest.mark.parametrize("obj", SHAPES)
def test_closest_point_and_distance_agree(obj):
    rng = np.random.default_rng(1)
    for _ in range(200):
        p = obj.position + rng.normal(scale=0.04, size=3)
        cp = obj.closest_point(p)
        assert abs(obj.signed_distance(cp.position)) < 1e-12
        assert np.isclose(np.linalg.norm(p - cp.position), abs(obj.signed_distance(p)), atol=1e-12)


def test_offset_moves_arc_length_on_cylinder():
    c = SHAPES[2]
    sp = c.surface_point("side", 0.01, 0.0)
    moved = c.offset(sp, 0.002, 0.003)
    assert moved.face == "side"
    assert moved.u == pytest.approx(0.012) and moved.v == pytest.approx(0.003)
    # arc length along the circumference: chord slightly shorter than the arc
    chord = np.linalg.norm(moved.position - c.surface_point("side", 0.012, 0.0).position)
    assert chord == pytest.approx(2 * 0.036 * np.sin(0.003 / 0.072), rel=1e-9)
    # box offsets stay on the face
    b = SHAPES[0]
    edge = b.offset(b.surface_point("+x", 0.0, 0.0), 1.0, 0.0)
    assert edge.face == "+x" and abs(edge.u) == pytest.approx(0.0105)


def test_weight_and_com():
    c = SHAPES[2]
    w = c.weight([0, 0, -2])
    assert np.allclose(w, [0, 0, -10 * GRAVITY, 0, 0, 0])
    assert np.allclose(c.com, [0.012, 0.0, 0.05])


def test_bad_input():
    with pytest.raises(InputError):
        Box.cube(-0.01, 1.0)
    with pytest.raises(InputError):
        Cylinder(0.01, 0.02, 0.0)
    with pytest.raises(InputError):
        Box.cube(0.01, 1.0, rotation=np.diag([1.0, 1.0, -1.0]))
    with pytest.raises(DimensionError):
        Box.cube(0.01, 1.0, position=[0, 0])
    with pytest.raises(InputError):
        SHAPES[0].surface_point("side", 0, 0)
    with pytest.raises(InputError):
        SHAPES[0].weight([0, 0, 0])

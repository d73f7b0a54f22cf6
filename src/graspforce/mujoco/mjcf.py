"""Write a graspforce scenario (the built-in human hand holding an object) as MJCF.

The MJCF body tree mirrors the DH chains of :mod:`graspforce.hand.human` exactly. For a
chain with base transform T₀ and DH joints i = 1..k (``A_i = Rz(q_i + off_i) Tz(d_i)
Tx(a_i) Rx(α_i)``), body ``B_i`` carries hinge ``i`` about its own z axis and sits at
``T₀`` (i = 1) or at ``C_{i-1} = A_{i-1}(q = 0)`` in its parent ``B_{i-1}``; so
``frame_i = B_i · C_i`` and a point ``p`` of DH link i is the point ``C_i p`` of body ``B_i``.
MuJoCo's joint Jacobians of that point then equal the DH Jacobians (up to rounding: numbers
are written with 17 significant digits).

Layout: the ``palm`` body is welded to the world at the origin, so MuJoCo's world frame is
graspforce's palm frame (x toward the fingers, z out of the palm). The wrist joints move a
``forearm`` body hung below the palm (their contact Jacobian columns are zero, as in
graspforce's palm-fixed model). Joint order (depth first): wrist 2, thumb 5, index 4,
middle 4, ring 5, little 5 = graspforce's ``q`` order. Each bone is a capsule of the
segment's radius; the palm a box around its outline. Each joint has a motor (gear 1) whose
control range is the joint's torque limits [N·m]. The object is a free body (``object``) at
its grasp pose with the scenario's mass and friction (priority 1, condim 3 or 4). Sites
``contact_1`` ... sit at the planned contacts with x axis = n (into the object) and y axis = t;
keyframe ``grasp`` holds the posture. Hand and object geoms collide with each other only
(contype/conaffinity 2/1 and 1/2).
"""

from __future__ import annotations

import os

import numpy as np
from scipy.spatial.transform import Rotation

from graspforce.core.contact_model import ContactModel
from graspforce.errors import InputError
from graspforce.hand.dh import dh_transform
from graspforce.io.atomic import write_text

from .builder import Mjcf, box, capsule, free_object, hinge, site

__all__ = ["export", "to_mjcf"]

HAND = {"class": "hand"}


def _quat(r) -> np.ndarray:
    """w x y z of the rotation matrix ``r``."""
    x, y, z, w = Rotation.from_matrix(np.asarray(r, dtype=float)).as_quat()
    return np.array([w, x, y, z])


def _dh_const(j) -> np.ndarray:
    """C_i = A_i(q = 0) of one DH joint (module docstring)."""
    return dh_transform(j.offset, j.d, j.a, j.alpha)


def _link_names(hand, digit: str) -> dict[int, str]:
    names = {k: f"{digit}_link{k}" for k in range(1, hand.fingers[digit].dof + 1)}
    for (d, seg), s in hand.segments.items():
        if d == digit:
            names[s.link] = f"{digit}_{seg}"
    return names


def _bone(body, name, seg, c):
    a = c[:3, :3] @ seg.start + c[:3, 3]
    capsule(body, np.concatenate([a, c[:3, 3]]), seg.radius, name=name, **HAND)


def _dh_body(parent, name, t, j):
    """The body of DH joint ``j`` at the pose ``t`` in ``parent``, with its hinge about z."""
    body = Mjcf.body(parent, name, pos=t[:3, 3], quat=_quat(t[:3, :3]))
    hinge(body, j.name, "0 0 1", [j.lower, j.upper])
    return body


def _chain(parent, hand, digit: str):
    chain = hand.fingers[digit]
    names = _link_names(hand, digit)
    segs = {s.link: (n, s) for (d, n), s in hand.segments.items() if d == digit}
    bodies, t = {}, chain.base
    body = parent
    for i, j in enumerate(chain.joints, start=1):
        body = _dh_body(body, names[i], t, j)
        c = _dh_const(j)
        if i in segs:
            _bone(body, f"{digit}_{segs[i][0]}", segs[i][1], c)
        bodies[i] = (body, c)
        t = c
    return bodies


def _forearm(palm, hand):
    body = palm
    t = hand.wrist.base
    for i, j in enumerate(hand.wrist.joints, start=1):
        body = _dh_body(body, "forearm" if i == 2 else f"wrist_link{i}", t, j)
        t = _dh_const(j)
    capsule(body, [0, 0, 0, *(t[:3, 3] * 0.25)], 0.3 * hand.breadth, name="forearm", **HAND)


def _palm(world, hand):
    palm = Mjcf.body(world, "palm", pos="0 0 0")
    o = hand.palm.outline
    lo, hi = o.min(axis=0), o.max(axis=0)
    z0, z1 = hand.palm.surface_z - hand.palm.thickness, hand.palm.surface_z
    box(
        palm,
        [(hi[0] - lo[0]) / 2, (hi[1] - lo[1]) / 2, (z1 - z0) / 2],
        name="palm",
        pos=[(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (z0 + z1) / 2],
        **HAND,
    )
    return palm


def _object(world, sc):
    obj = sc.object
    kind = type(obj).__name__
    if kind == "Box":
        shape, size = "box", obj.half
    elif kind == "Cylinder":
        shape, size = "cylinder", [obj.radius, obj.length / 2]
    else:
        raise InputError(f"cannot export an object of type {kind} (box or cylinder only)")
    contact = ContactModel.parse(sc.model)
    mu_t = sc.torsion if contact.soft else 0.0
    quat = _quat(obj.rotation)
    free_object(
        world, "object", shape, size, pos=obj.position, quat=quat, joint="object_free",
        geom_name="object", mass=obj.mass, friction=[sc.mu, mu_t, 1e-4],
        condim=str(contact.size), priority="1", contype="1", conaffinity="2",
        rgba="0.85 0.6 0.2 0.6",
    )  # fmt: skip
    return np.concatenate([obj.position, quat])


def _sites(bodies, palm, sc):
    for i, (cp, c) in enumerate(zip(sc.contact_points, sc.contacts), start=1):
        if cp.digit == "palm":
            parent, ct = palm, np.eye(4)
        else:
            parent, ct = bodies[cp.digit][cp.link]
        rot = ct[:3, :3]
        if cp.digit == "palm":
            r_link = np.eye(3)
        else:
            f = sc.hand.fingers[cp.digit].frames(sc.hand.digit_q(sc.q, cp.digit))[cp.link]
            r_link = f[:3, :3]
        n_loc = rot @ (r_link.T @ c.frame[:, 0])
        t_loc = rot @ (r_link.T @ c.frame[:, 1])
        site(
            parent, f"contact_{i}", ct[:3, :3] @ cp.p_local + ct[:3, 3], size="0.002",
            xyaxes=np.concatenate([n_loc, t_loc]), rgba="1 0 0 1",
        )  # fmt: skip


def _check_scenario(sc):
    from graspforce.hand.human import HumanHand

    if not isinstance(getattr(sc, "hand", None), HumanHand) or not hasattr(sc, "contact_points"):
        raise InputError(
            "export needs a scenario of graspforce's human hand (gf.scenarios.paper_grasp); "
            f"got {type(sc).__name__}"
        )


def to_mjcf(sc) -> str:
    """The MJCF text of a scenario (module docstring)."""
    _check_scenario(sc)
    hand = sc.hand
    doc = Mjcf(
        f"graspforce_{sc.name}_{sc.model}",
        compiler={"angle": "radian", "autolimits": "true", "boundmass": "1e-4",
                  "boundinertia": "1e-9"},
        option={"timestep": "0.0005", "cone": "elliptic", "noslip_iterations": "20",
                "gravity": 9.81 * np.asarray(sc.gravity)},
    )  # fmt: skip
    doc.default(
        "hand",
        geom={"contype": "2", "conaffinity": "1", "density": "1100", "rgba": "0.9 0.75 0.65 1"},
        joint={"damping": "0.001", "armature": "1e-5"},
    )
    palm = _palm(doc.worldbody, hand)
    _forearm(palm, hand)
    bodies = {d: _chain(palm, hand, d) for d in hand.fingers}
    _sites(bodies, palm, sc)
    obj_qpos = _object(doc.worldbody, sc)
    for name, lo, hi in zip(hand.joint_names, hand.torque_lower, hand.torque_upper):
        doc.motor(name=name, joint=name, gear="1", ctrlrange=[lo, hi])
    doc.key("grasp", np.concatenate([sc.q, obj_qpos]))
    return doc.to_xml()


def export(scenario, path) -> str:
    """Write ``scenario`` as an MJCF file at ``path`` (atomically); returns the path.

    Raises:
        InputError: not a human-hand scenario, or an object that is neither box nor cylinder.
    """
    text = to_mjcf(scenario)
    path = os.fspath(path)
    write_text(path, text)
    return path

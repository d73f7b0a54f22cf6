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
import xml.etree.ElementTree as ET

import numpy as np
from scipy.spatial.transform import Rotation

from graspforce.core.contact_model import ContactModel
from graspforce.errors import InputError
from graspforce.hand.dh import dh_transform
from graspforce.io.atomic import write_text

__all__ = ["export", "to_mjcf"]


def _num(x) -> str:
    return " ".join(repr(float(v)) for v in np.atleast_1d(x))


def _quat(r) -> str:
    x, y, z, w = Rotation.from_matrix(np.asarray(r, dtype=float)).as_quat()
    return _num([w, x, y, z])


def _pose(el, t):
    el.set("pos", _num(t[:3, 3]))
    el.set("quat", _quat(t[:3, :3]))


def _dh_const(j) -> np.ndarray:
    """C_i = A_i(q = 0) of one DH joint (module docstring)."""
    return dh_transform(j.offset, j.d, j.a, j.alpha)


def _link_names(hand, digit: str) -> dict[int, str]:
    names = {k: f"{digit}_link{k}" for k in range(1, hand.fingers[digit].dof + 1)}
    for (d, seg), s in hand.segments.items():
        if d == digit:
            names[s.link] = f"{digit}_{seg}"
    return names


def _capsule(body, name, seg, c):
    a = c[:3, :3] @ seg.start + c[:3, 3]
    b = c[:3, 3]
    ET.SubElement(
        body, "geom", name=name, type="capsule", size=_num(seg.radius),
        fromto=_num(np.concatenate([a, b])), **{"class": "hand"},
    )  # fmt: skip


def _chain(parent, hand, digit: str):
    chain = hand.fingers[digit]
    names = _link_names(hand, digit)
    segs = {s.link: (n, s) for (d, n), s in hand.segments.items() if d == digit}
    bodies, t = {}, chain.base
    body = parent
    for i, j in enumerate(chain.joints, start=1):
        body = ET.SubElement(body, "body", name=names[i])
        _pose(body, t)
        ET.SubElement(
            body, "joint", name=j.name, type="hinge", axis="0 0 1",
            range=_num([j.lower, j.upper]),
        )  # fmt: skip
        c = _dh_const(j)
        if i in segs:
            _capsule(body, f"{digit}_{segs[i][0]}", segs[i][1], c)
        bodies[i] = (body, c)
        t = c
    return bodies


def _forearm(palm, hand):
    body = palm
    t = hand.wrist.base
    for i, j in enumerate(hand.wrist.joints, start=1):
        body = ET.SubElement(body, "body", name="forearm" if i == 2 else f"wrist_link{i}")
        _pose(body, t)
        ET.SubElement(
            body, "joint", name=j.name, type="hinge", axis="0 0 1",
            range=_num([j.lower, j.upper]),
        )  # fmt: skip
        t = _dh_const(j)
    ET.SubElement(
        body, "geom", name="forearm", type="capsule", size=_num(0.3 * hand.breadth),
        fromto=_num([0, 0, 0, *(t[:3, 3] * 0.25)]), **{"class": "hand"},
    )  # fmt: skip


def _palm(world, hand):
    palm = ET.SubElement(world, "body", name="palm", pos="0 0 0")
    o = hand.palm.outline
    lo, hi = o.min(axis=0), o.max(axis=0)
    z0, z1 = hand.palm.surface_z - hand.palm.thickness, hand.palm.surface_z
    ET.SubElement(
        palm, "geom", name="palm", type="box",
        pos=_num([(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (z0 + z1) / 2]),
        size=_num([(hi[0] - lo[0]) / 2, (hi[1] - lo[1]) / 2, (z1 - z0) / 2]),
        **{"class": "hand"},
    )  # fmt: skip
    return palm


def _object(world, sc):
    obj = sc.object
    body = ET.SubElement(world, "body", name="object")
    body.set("pos", _num(obj.position))
    body.set("quat", _quat(obj.rotation))
    ET.SubElement(body, "freejoint", name="object_free")
    kind = ContactModel.parse(sc.model)
    mu_t = sc.torsion if kind.soft else 0.0
    attrs = {
        "name": "object", "mass": _num(obj.mass), "friction": _num([sc.mu, mu_t, 1e-4]),
        "condim": str(kind.size), "priority": "1", "contype": "1", "conaffinity": "2",
        "rgba": "0.85 0.6 0.2 0.6",
    }  # fmt: skip
    kind = type(obj).__name__
    if kind == "Box":
        attrs.update(type="box", size=_num(obj.half))
    elif kind == "Cylinder":
        attrs.update(type="cylinder", size=_num([obj.radius, obj.length / 2]))
    else:
        raise InputError(f"cannot export an object of type {kind} (box or cylinder only)")
    ET.SubElement(body, "geom", **attrs)
    return np.concatenate([obj.position, [float(v) for v in _quat(obj.rotation).split()]])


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
        ET.SubElement(
            parent, "site", name=f"contact_{i}", size="0.002",
            pos=_num(ct[:3, :3] @ cp.p_local + ct[:3, 3]),
            xyaxes=_num(np.concatenate([n_loc, t_loc])), rgba="1 0 0 1",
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
    root = ET.Element("mujoco", model=f"graspforce_{sc.name}_{sc.model}")
    ET.SubElement(
        root, "compiler", angle="radian", autolimits="true", boundmass="1e-4", boundinertia="1e-9"
    )
    ET.SubElement(
        root,
        "option",
        timestep="0.0005",
        cone="elliptic",
        noslip_iterations="20",
        gravity=_num(9.81 * np.asarray(sc.gravity)),
    )
    default = ET.SubElement(root, "default")
    dh = ET.SubElement(default, "default", **{"class": "hand"})
    ET.SubElement(dh, "geom", contype="2", conaffinity="1", density="1100", rgba="0.9 0.75 0.65 1")
    ET.SubElement(dh, "joint", damping="0.001", armature="1e-5")
    world = ET.SubElement(root, "worldbody")
    palm = _palm(world, hand)
    _forearm(palm, hand)
    bodies = {d: _chain(palm, hand, d) for d in hand.fingers}
    _sites(bodies, palm, sc)
    obj_qpos = _object(world, sc)
    act = ET.SubElement(root, "actuator")
    for name, lo, hi in zip(hand.joint_names, hand.torque_lower, hand.torque_upper):
        ET.SubElement(act, "motor", name=name, joint=name, gear="1", ctrlrange=_num([lo, hi]))
    key = ET.SubElement(root, "keyframe")
    ET.SubElement(key, "key", name="grasp", qpos=_num(np.concatenate([sc.q, obj_qpos])))
    ET.indent(root)
    return ET.tostring(root, encoding="unicode") + "\n"


def export(scenario, path) -> str:
    """Write ``scenario`` as an MJCF file at ``path`` (atomically); returns the path.

    Raises:
        InputError: not a human-hand scenario, or an object that is neither box nor cylinder.
    """
    text = to_mjcf(scenario)
    path = os.fspath(path)
    write_text(path, text)
    return path

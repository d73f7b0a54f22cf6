"""The paper's three grasps as ready problems, Table 2's load directions and load sweeps.

Frame: the palm frame of :mod:`graspforce.hand.human` (right hand; x toward the fingers,
y toward the little finger, z out of the palm's volar side; origin at the palm centre).

Grasps (Cloutier & Yang 2018, "Numerical Examples"; postures from inverse kinematics,
:mod:`graspforce.hand.ik`, computed deterministically at first use and cached). Besides
putting the contacts on the object, the IK keeps every bone capsule out of it: no bone
reaches more than 0.5 mm into the object (:meth:`HumanHand.penetration`; skin gives by
about a millimetre):

* ``"tip"``: cube, side 0.021 m, 0.1 kg, μ = 0.6, thumb and index fingertip pads on
  opposite faces, symmetric about the centre of mass, so the line through the two contacts
  passes through it (two hard contacts cannot resist a moment about that line, rank G = 5).
  ``geometry="paper"`` (default): the pads sit :data:`TIP_PAD_OFFSET` = 4.8 mm apart along
  the faces (2.4 mm either side of the face centres), tilting the squeeze line 12.9° from
  the normals, and both contacts' t axes are the same cube edge: the layout inferred from
  Table 4 (docs/fidelity.md). ``geometry="opposed"``: pads on the face centres, exactly
  opposite, t along each bone. Default gravity: **+z** (palm facing down, picking the cube
  up from a table).
* ``"tripod"``: cylinder r = 0.021 m, length 0.028 m, 1 kg, μ = 2, axis along the palm
  normal, thumb, index and middle pads on its side (picking up a lid). Default gravity: +z.
  ``geometry="opposed"`` (the default for the tripod, :data:`DEFAULT_GEOMETRY`): our own
  layout, the pads where the IK let them slide (heights -0.35 / 0.78 / 2.7 mm), t along each
  bone. ``geometry="paper"``: the three pads in one plane across the axis at
  :data:`TRIPOD_ANGLES`, t along the axis: Table 9's t column (docs/fidelity.md).
* ``"cylinder"``: cylinder r = 0.036 m, length 0.126 m, 10 kg, μ = 1, axis across the palm
  (along y), resting on the palm 20 mm distal of its centre; 15 contacts numbered as the
  paper's Table 6: 1–2 thumb proximal, distal; 3–5 index proximal, middle, distal; 6–8
  middle; 9–11 ring; 12–13 little proximal, distal; 14–15 palm. Default gravity: **−z**
  (palm facing up, the object resting in the palm): see :data:`CYLINDER_NOTE` for what the
  torque limits allow in other directions.

Contact frames: ``n`` into the object (the skin's outward normal), ``t`` along the bone
toward its distal end (for the palm: +x; for the "paper" tip: the cube edge along the index
bone, for both contacts), ``o = n × t``. Hand Jacobian in contact frames,
contact i on link L: rows ``[R_iᵀ Jv(p_i); n_iᵀ Jw]`` (the last row for soft contacts only),
zero rows for palm contacts, so joint torques are ``τ = Jᵀ λ`` with λ the force the hand
applies to the object. Torque limits are the hand's (:class:`HumanHand.torque_lower` /
``torque_upper``); wrist columns are zero (palm-fixed frame).

Soft-finger torsion: for a paraboloidal (Hertz-like) contact pressure over a disc of radius a
the largest torsional friction moment is ``(3π/16) μ a λ_n`` (Johnson 1985, Contact
Mechanics, §7.2), so ``μ_t = (3π/16) μ a``. The fingerpad pressure distribution is close to an
inverted paraboloid (Pawluk & Howe 1999, J. Biomech. Eng. 121:605–611) and its contact radius
at grasp forces of a few newtons is about 5 mm (gross contact areas of order 80–100 mm²;
Dzidek et al. 2017, J. R. Soc. Interface 14:20160935): ``a = 5 mm`` here, for every contact.

Loads (:func:`loads`): the weight plus a force at the centre of mass along each of the 18
directions of Table 2 (:func:`directions`), ``n`` magnitudes ``linspace(0, f_max, n)``
(direction-major rows). ``f_max`` per grasp (:data:`LOAD_RANGE`: tip 25 N, tripod 50 N,
cylinder 350 N, i.e. about 25, 5 and 3.6 times the weight) is chosen so most of the sweep is
feasible within the torque limits; :func:`infeasible_loads` reports which are not. With the
default gravity and n = 100 the infeasible loads are: tip 9 / 1800 (HF and SF; directions
1, 11; the "opposed" layout: 23, directions 3, 15, 16), tripod 181 (HF; directions 2, 3, 5,
9, 13, 15) and 126 (SF; 2, 3, 9, 13, 15) / 1800, cylinder 68 (HF) and 66 (SF) / 1800
(directions 2, 9, 10, 13, 15, 17) — all in the upper part of the magnitude range (none
below 55 % of ``f_max``). The paper's representative tip load (:func:`representative_load`,
0.686 N, no weight) is not a member of this sweep: see docs/fidelity.md for why the range
stays 25 N.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import least_squares

from graspforce.core.checks import check_int
from graspforce.core.contact import Contact
from graspforce.core.grasp import Grasp
from graspforce.core.problem import ForceProblem
from graspforce.errors import InputError
from graspforce.hand.collision import bone_penetration, digit_bones
from graspforce.hand.human import HumanHand, default_hand
from graspforce.hand.ik import ContactPoint, ContactTarget, IKResult, UnreachableError, solve_ik
from graspforce.hand.jacobian import bone_tangent, hand_jacobian
from graspforce.names import PAPER_GRASPS
from graspforce.objects import Box, Cylinder, Shape

__all__ = [
    "CONTACT_RADIUS",
    "CYLINDER_NOTE",
    "DEFAULT_GEOMETRY",
    "GEOMETRIES",
    "GRASPS",
    "LOAD_RANGE",
    "TIP_PAD_OFFSET",
    "TRIPOD_ANGLES",
    "Scenario",
    "UnknownGraspError",
    "describe",
    "directions",
    "hand_jacobian",
    "infeasible_loads",
    "loads",
    "magnitudes",
    "max_mass",
    "paper_grasp",
    "representative_load",
    "torsion_coefficient",
]

GRASPS = PAPER_GRASPS
#: Contact layouts of :func:`paper_grasp` (docs/fidelity.md): "paper" is inferred from the
#: paper's tables, "opposed" is our own earlier choice (the cylinder has one layout).
GEOMETRIES = ("paper", "opposed")
#: The layout ``geometry=None`` selects per grasp.  The tripod keeps our own layout by default:
#: the inferred one meets Table 9's t column but not its n and o columns (docs/fidelity.md),
#: and the committed study was run on ours.
DEFAULT_GEOMETRY = {"tip": "paper", "tripod": "opposed", "cylinder": "paper"}
#: [m] tip grasp, "paper" layout: the thumb pad sits this far from the point opposite the
#: index pad, along the face (squeeze line tilted atan(4.8/21) = 12.9 deg from the normals).
#: Fitted to Table 4's 30 cells at the load of :func:`representative_load` (docs/fidelity.md).
TIP_PAD_OFFSET = 4.80e-3
#: [deg] tripod, "paper" layout: the pads' angles around the cylinder's axis (thumb, index,
#: middle; 0 along palm +x, i.e. toward the fingers, positive toward +y), all three at the
#: cylinder's mid-height, t along the axis (docs/fidelity.md, "Tripod (Table 9)").
TRIPOD_ANGLES = (-132.7, -31.6, 28.0)
CONTACT_RADIUS = 0.005  # [m] fingerpad contact radius (see module docstring)
_DEG = np.pi / 180.0
_CLEARANCE = 5e-4  # [m] bone penetration the tip-pinch search tolerates (as solve_ik's)

#: Default gravity direction in the palm frame per grasp (see module docstring).
DEFAULT_GRAVITY = {
    "tip": (0.0, 0.0, 1.0),
    "tripod": (0.0, 0.0, 1.0),
    "cylinder": (0.0, 0.0, -1.0),
}

#: Largest applied-force magnitude [N] of the load sweep per grasp (see :func:`loads`).
LOAD_RANGE = {"tip": 25.0, "tripod": 50.0, "cylinder": 350.0}

#: What the published torque limits allow for the 10 kg cylinder (``max_mass``, socp, HF;
#: SF within 1 %): its weight alone is feasible for every axis direction of gravity. Largest
#: mass [kg] held: -z (resting in the palm, default) unlimited (the palm carries it); +x
#: 38.5; -x 26.9; +y (axis vertical, thumb up) 38.8; -y 34.7; +z (palm facing down) 25.9.
#: Tip grasp: 2.4–7.1 kg ("opposed" layout: 2.3–6.1 kg); tripod: 3.9–11.5 kg (HF) over the
#: same six directions.
CYLINDER_NOTE = (
    "With the published finger strengths the 10 kg cylinder's weight (98 N) is feasible for "
    "gravity along every palm axis; the weakest direction is +z (palm facing down, 25.9 kg "
    "largest mass), and resting in the palm (-z, default) needs no finger torque at all."
)


class UnknownGraspError(InputError, KeyError):
    """A grasp name that is not one of :data:`GRASPS`."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""


@dataclass(frozen=True)
class Scenario:
    """A paper grasp, ready to solve (all vectors in the palm frame, SI units)."""

    name: str
    model: str
    problem: ForceProblem
    weight: np.ndarray  # (6,) gravity wrench on the object about its COM [N, N·m]
    gravity: np.ndarray  # (3,) unit direction of gravity
    q: np.ndarray  # (25,) posture [rad]
    object: Shape
    hand: HumanHand
    contacts: list[Contact]
    grasp: Grasp
    contact_links: list[tuple[str, str]]  # (digit, segment) per contact; ("palm", "palm")
    contact_points: list[ContactPoint] = field(repr=False)
    ik: IKResult = field(repr=False)
    mu: float = 1.0
    torsion: float | None = None
    geometry: str = "paper"  # "paper" | "opposed" (see paper_grasp)

    def describe(self) -> str:
        return describe(self)


def torsion_coefficient(mu: float, radius: float = CONTACT_RADIUS) -> float:
    """Torsional friction coefficient μ_t = (3π/16) μ a [m] (module docstring)."""
    return 3.0 * np.pi / 16.0 * float(mu) * float(radius)


def _check_name(name) -> str:
    if name not in GRASPS:
        raise UnknownGraspError(f"unknown grasp {name!r}; the paper's grasps are {GRASPS}")
    return name


def _posture(hand: HumanHand, **digits) -> np.ndarray:
    q = hand.neutral()
    for d, vals in digits.items():
        q[hand.slices[d]] = np.asarray(vals, float) * _DEG
    return np.clip(q, hand.lower, hand.upper)


# -- tip grasp: a coupled thumb-index pinch ---------------------------------------------
def _pinch(hand: HumanHand, side: float, offset: float = 0.0):
    """Index and thumb postures with the pads facing each other across ``side`` [m].

    The thumb pad sits ``offset`` [m] from the point opposite the index pad, along
    ``o_thumb = n_thumb × t`` (``t``: the index bone axis projected on the face), so the
    squeeze line is tilted by ``atan(offset / side)`` from the normals (docs/fidelity.md).
    """
    ci, ct = hand.fingers["index"], hand.fingers["thumb"]
    si, st = hand.segment("index", "distal"), hand.segment("thumb", "distal")
    x0 = np.concatenate(
        [[0.0, 35 * _DEG, 40 * _DEG, 15 * _DEG], [40 * _DEG, 0.0, 0.0, 20 * _DEG, 20 * _DEG]]
    )
    x0 = np.concatenate([x0, [0.65 * si.length, 0.0, 0.65 * st.length, 0.0]])
    lo = np.concatenate([ci.lower, ct.lower, [0.3 * si.length, -1.2, 0.3 * st.length, -1.2]])
    hi = np.concatenate([ci.upper, ct.upper, [0.9 * si.length, 1.2, 0.9 * st.length, 1.2]])
    scale = np.concatenate([np.ones(9), [0.01, 1.0, 0.01, 1.0]])

    def pads(x):
        fi = ci.frames(x[:4])[si.link]
        ft = ct.frames(x[4:9])[st.link]
        pi, ni = si.skin(x[9], x[10])
        pt, nt = st.skin(x[11], x[12])
        return (
            fi[:3, :3] @ pi + fi[:3, 3],
            fi[:3, :3] @ ni,
            ft[:3, :3] @ pt + ft[:3, 3],
            ft[:3, :3] @ nt,
        )

    bones = [digit_bones(hand, d) for d in ("index", "thumb")]

    def cube_penetration(x):
        """Bone penetration [m] of index and thumb into the cube their pads would hold."""
        fi, ft = ci.frames(x[:4]), ct.frames(x[4:9])
        cube = _pinch_cube(side, *pads(x)[:2], fi[si.link][:3, 0], offset / 2)
        return np.concatenate(
            [bone_penetration(cube, fi, bones[0]), bone_penetration(cube, ft, bones[1])]
        )

    def res(x, w, xr, penalise):
        pi, ni, pt, nt = pads(x)
        e3 = _face_axes(ni, ci.frames(x[:4])[si.link][:3, 0])[1]
        target = pi + side * ni - offset * e3  # o_thumb = -e3
        blocks = [(pt - target) / 0.01, nt + ni, w * (x - xr) / scale]
        if penalise:  # the same non-penetration residuals as solve_ik's
            blocks.append(10.0 * np.maximum(cube_penetration(x) - _CLEARANCE, 0.0) / 0.01)
        return np.concatenate(blocks)

    def passes(x, penalise):
        for w in (0.05, 1e-4):
            x = least_squares(
                res,
                x,
                bounds=(lo, hi),
                args=(w, x.copy(), penalise),
                xtol=1e-12,
                ftol=1e-12,
                gtol=1e-12,
            ).x
        return x

    x = passes(np.minimum(np.maximum(x0, lo + 1e-9), hi - 1e-9), False)
    if np.max(cube_penetration(x)) > _CLEARANCE + 1e-5:
        x = passes(x, True)
    pi, ni, _, _ = pads(x)
    q = hand.neutral()
    q[hand.slices["index"]] = x[:4]
    q[hand.slices["thumb"]] = x[4:9]
    axis = ci.frames(x[:4])[si.link][:3, 0]
    return q, pi, ni, axis, x[9:]


def _face_axes(n_index, axis):
    """Cube edge directions in the face plane: e2 (the index bone axis projected on the
    face) and e3 = n_index × e2."""
    e2 = axis - (axis @ n_index) * n_index
    e2 = e2 / np.linalg.norm(e2)
    return e2, np.cross(n_index, e2)


def _pinch_cube(side, p_index, n_index, axis, shift=0.0, mass=0.1) -> Box:
    """The cube held by the index pad, edges along its bone: the pad sits ``shift`` [m]
    from the face centre along +e3 (0: centred)."""
    e2, e3 = _face_axes(n_index, axis)
    return Box.cube(
        side,
        mass,
        position=p_index + side / 2 * n_index - shift * e3,
        rotation=np.column_stack([n_index, e2, e3]),
    )


def _tip(hand: HumanHand, geometry: str):
    side = 0.021  # [m] (paper)
    offset = TIP_PAD_OFFSET if geometry == "paper" else 0.0
    q, p_index, n_index, axis, (s_i, phi_i, s_t, phi_t) = _pinch(hand, side, offset)
    idle = _posture(
        hand, middle=[0, 45, 60, 30], ring=[5, 0, 55, 65, 30], little=[10, 0, 65, 70, 30]
    )
    for d in ("middle", "ring", "little"):
        q[hand.slices[d]] = idle[hand.slices[d]]
    h = offset / 2
    cube = _pinch_cube(side, p_index, n_index, axis, h)
    # start where the pinch put the pads; face "+x" has u along e3, face "-x" v along e3
    thumb_uv, index_uv = dict(u=-h, v=0.0), dict(u=0.0, v=h)
    targets = [
        ContactTarget(
            "thumb", "distal", "+x", **thumb_uv, free_surface=False, s=s_t, phi=phi_t,
            s_range=(0.3, 0.9),
        ),
        ContactTarget(
            "index", "distal", "-x", **index_uv, free_surface=False, s=s_i, phi=phi_i,
            s_range=(0.3, 0.9),
        ),
    ]  # fmt: skip
    return cube, targets, q, 0.6


def _tripod(hand: HumanHand, geometry: str):
    r = 0.021  # [m] (paper)
    cyl = Cylinder(r, 0.028, 1.0, position=[0.055, -0.012, 0.075])
    q0 = _posture(
        hand,
        thumb=[45, 10, 0, 20, 10],
        index=[0, 50, 50, 20],
        middle=[0, 50, 50, 20],
        ring=[5, 0, 55, 65, 30],
        little=[10, 0, 65, 70, 30],
    )
    if geometry == "paper":
        # one plane across the axis: every pad at the same height (u = 0) and the angles
        # TRIPOD_ANGLES fixed; docs/fidelity.md, "Tripod (Table 9)"
        targets = [
            ContactTarget(d, "distal", "side", 0.0, r * a * _DEG, free_surface=False)
            for d, a in zip(("thumb", "index", "middle"), TRIPOD_ANGLES)
        ]
        return cyl, targets, q0, 2.0
    targets = [
        ContactTarget("thumb", "distal", "side", 0.0, r * -160 * _DEG, pull=20.0),
        ContactTarget("index", "distal", "side", 0.0, r * -40 * _DEG, pull=20.0),
        ContactTarget("middle", "distal", "side", 0.0, r * 35 * _DEG, pull=20.0),
    ]
    return cyl, targets, q0, 2.0


def _cylinder(hand: HumanHand, geometry: str):
    r = 0.036  # [m] (paper)
    rot = np.column_stack([[1.0, 0, 0], [0, 0, -1.0], [0, 1.0, 0]])  # axis along palm y
    # where the cylinder touches the palm [m]: 20 mm distal of the palm centre. Any nearer
    # the wrist and the thumb's metacarpal capsule (the thenar eminence) cannot clear the
    # cylinder within the CMC joint limits (at 12 mm it reaches 4.8 mm into it at best).
    xc = 0.020
    cyl = Cylinder(r, 0.126, 10.0, position=[xc, 0.0, hand.palm.surface_z + r], rotation=rot)
    flex = [0, 50, 60, 40]
    q0 = _posture(
        hand,
        thumb=[50, 0, 0, 30, 30],
        index=flex,
        middle=flex,
        ring=[0, *flex],
        little=[0, *flex],
    )
    targets = [
        ContactTarget("thumb", "proximal", "side", -0.05, r * -170 * _DEG),
        ContactTarget("thumb", "distal", "side", -0.05, r * -120 * _DEG),
    ]
    for d in ("index", "middle", "ring", "little"):
        y = float(hand.mcp[d][1])
        segs = ("proximal", "middle", "distal") if d != "little" else ("proximal", "distal")
        for seg, th in zip(("proximal", "middle", "distal"), (-10, -80, -140)):
            if seg in segs:
                targets.append(ContactTarget(d, seg, "side", y, r * th * _DEG))
    for y in (-0.02, 0.025):
        targets.append(ContactTarget("palm", "palm", "side", y, r * 90 * _DEG, xy=(xc, y)))
    return cyl, targets, q0, 1.0


_BUILDERS = {"tip": _tip, "tripod": _tripod, "cylinder": _cylinder}


def _layout(name: str, geometry: str) -> str:
    """The cache key of a grasp's layout: tip and tripod have two, the cylinder one."""
    return geometry if name in ("tip", "tripod") else "paper"


@functools.lru_cache(maxsize=16)
def _geometry(name: str, length: float, breadth: float, geometry: str = "paper"):
    hand = HumanHand(length, breadth)
    obj, targets, q0, mu = _BUILDERS[name](hand, geometry)
    try:
        ik = solve_ik(hand, obj, targets, q0=q0)
    except UnreachableError as e:
        raise UnreachableError(f"{name} grasp: {e}") from e
    return hand, obj, ik, mu


def _check_geometry(geometry, name: str = "tip") -> str:
    """A layout name; ``None`` is the grasp's :data:`DEFAULT_GEOMETRY`."""
    if geometry is None:
        return DEFAULT_GEOMETRY[name]
    if geometry not in GEOMETRIES:
        raise InputError(f"geometry must be one of {GEOMETRIES}, got {geometry!r}")
    return geometry


def _tangents(name, geometry, hand, obj, ik) -> list[np.ndarray]:
    """Each contact's t axis: along its bone (module docstring), except in the "paper"
    layouts: the tip's are both the cube edge e2 (inferred from Table 4's LP rows), the
    tripod's the cylinder's axis, signed like the bone (Table 9's t column)."""
    if name == "tip" and geometry == "paper":
        return [obj.rotation[:, 1].copy() for _ in ik.contacts]
    if name == "tripod" and geometry == "paper":
        axis = obj.rotation[:, 2]
        bones = [bone_tangent(hand, ik.q, cp) for cp in ik.contacts]
        return [axis * (1.0 if b @ axis >= 0 else -1.0) for b in bones]
    return [bone_tangent(hand, ik.q, cp) for cp in ik.contacts]


def paper_grasp(
    name: str,
    model: str = "hard",
    gravity=None,
    hand: HumanHand | None = None,
    geometry: str | None = None,
):
    """One of the paper's grasps as a :class:`Scenario`.

    Args:
        name: ``"tip"``, ``"tripod"`` or ``"cylinder"``.
        model: ``"hard"`` or ``"soft"`` contact for every contact.
        gravity: (3,) direction of gravity in the palm frame; default per grasp
            (:data:`DEFAULT_GRAVITY`).
        hand: another :class:`HumanHand` size (default: the paper's 0.189 × 0.084 m hand).
        geometry: ``"paper"``: the contact layout inferred from the paper's tables (tip:
            pads :data:`TIP_PAD_OFFSET` apart along the face, t axes parallel; tripod: the
            pads in one plane across the axis at :data:`TRIPOD_ANGLES`, t along the axis;
            see docs/fidelity.md); ``"opposed"``: our own layout (tip: pads exactly
            opposite, t along each bone; tripod: pads where the IK let them slide, t along
            each bone). ``None`` (default): :data:`DEFAULT_GEOMETRY` (tip "paper", tripod
            "opposed"). The cylinder has one layout.

    Raises:
        UnknownGraspError: an unknown name.
        InputError: a bad model, gravity direction or geometry.
    """
    _check_name(name)
    geometry = _check_geometry(geometry, name)
    if model not in ("hard", "soft"):
        raise InputError(f"contact model must be 'hard' or 'soft', got {model!r}")
    if hand is None:
        hand = default_hand()
    if not isinstance(hand, HumanHand):
        raise InputError("hand must be a HumanHand")
    hand, obj, ik, mu = _geometry(name, hand.length, hand.breadth, _layout(name, geometry))
    g = np.asarray(DEFAULT_GRAVITY[name] if gravity is None else gravity, dtype=float)
    if g.shape != (3,) or not np.all(np.isfinite(g)) or np.linalg.norm(g) == 0:
        raise InputError("gravity must be a finite, non-zero 3-vector (direction in palm frame)")
    g = g / np.linalg.norm(g)
    mu_t = torsion_coefficient(mu) if model == "soft" else None
    contacts = [
        Contact(cp.position, cp.normal, mu, model=model, torsion=mu_t, tangent=t)
        for cp, t in zip(ik.contacts, _tangents(name, geometry, hand, obj, ik))
    ]
    grasp = Grasp(contacts, center=obj.com)
    jac = hand_jacobian(hand, ik.q, ik.contacts, contacts)
    problem = ForceProblem(
        grasp, jacobian=jac, torque_lower=hand.torque_lower, torque_upper=hand.torque_upper
    )
    return Scenario(
        name=name,
        model=model,
        problem=problem,
        weight=obj.weight(g),
        gravity=g,
        q=ik.q.copy(),
        object=obj,
        hand=hand,
        contacts=contacts,
        grasp=grasp,
        contact_links=[(cp.digit, cp.segment) for cp in ik.contacts],
        contact_points=list(ik.contacts),
        ik=ik,
        mu=mu,
        torsion=mu_t,
        geometry=geometry,
    )


# Table 2 of the paper: + / - along x, y, z, then the 12 diagonals in the printed order.
_TABLE2 = [
    (1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1),
    (1, 1, 0), (1, -1, 0), (-1, 1, 0), (-1, -1, 0),
    (1, 0, 1), (1, 0, -1), (-1, 0, 1), (-1, 0, -1),
    (0, 1, 1), (0, 1, -1), (0, -1, 1), (0, -1, -1),
]  # fmt: skip


def directions() -> np.ndarray:
    """The 18 applied-force directions of Table 2 (palm frame), unit rows, shape (18, 3)."""
    d = np.array(_TABLE2, dtype=float)
    return d / np.linalg.norm(d, axis=1, keepdims=True)


def magnitudes(name: str, n: int = 100) -> np.ndarray:
    """The ``n`` applied-force magnitudes [N] of the sweep: ``linspace(0, LOAD_RANGE, n)``."""
    _check_name(name)
    n = _check_n(n)
    return np.linspace(0.0, LOAD_RANGE[name], n)


def _check_n(n) -> int:
    return check_int("n", n, 1)


def loads(name: str, n: int = 100, gravity=None, f_max: float | None = None) -> np.ndarray:
    """Load sweep: weight plus an applied force at the COM, shape (18 n, 6) [N, N·m].

    Row ``(d − 1) n + k`` is ``weight + m_k · [directions()[d − 1]; 0]`` with
    ``m = linspace(0, f_max, n)`` (default ``f_max = LOAD_RANGE[name]``).
    """
    _check_name(name)
    n = _check_n(n)
    fm = LOAD_RANGE[name] if f_max is None else float(f_max)
    if not (np.isfinite(fm) and fm >= 0):
        raise InputError(f"f_max must be finite and >= 0 [N], got {f_max!r}")
    g = np.asarray(DEFAULT_GRAVITY[name] if gravity is None else gravity, float)
    # the layout passed as paper_grasp passes it: one lru_cache entry, one inverse kinematics
    hand = default_hand()
    _, obj, _, _ = _geometry(name, hand.length, hand.breadth, _layout(name, "paper"))
    w = obj.weight(g)
    m = np.linspace(0.0, fm, n)
    out = np.tile(w, (18 * n, 1))
    out[:, :3] += (directions()[:, None, :] * m[None, :, None]).reshape(-1, 3)
    return out


#: Table 4's nonlinear HF row [N]: (λ_n, λ_t, λ_o) of contact 1 (thumb) and 2 (index).
TABLE4_NONLINEAR = ((0.827, -0.245, 0.051), (0.827, -0.240, -0.435))
#: Table 5's nonlinear SF row: (λ_n, λ_t, λ_o [N], λ_m [N m]) of contacts 1 and 2.
TABLE5_NONLINEAR = ((0.841, -0.234, 0.047, 0.00099), (0.841, -0.251, -0.438, -0.0001))


def representative_load(
    name: str, model: str = "hard", geometry: str | None = "paper", gravity=None
) -> np.ndarray:
    """The load (6,) [N, N·m] of the paper's representative rows (Tables 4-7).

    Tip: the wrench that the printed nonlinear row balances in this layout's contact
    frames, ``g = −G λ_row`` (eq. 1), with λ_row Table 4's row (HF) or Table 5's (SF). In
    the "paper" layout that is, for both models, 0.686 N in the plane of the faces along
    ``t − o_thumb`` (no weight); the HF moment is at most 0.06 N·mm (the inference's
    residual), the SF row adds a 1.05 N·mm twist about the squeeze normal, which two hard
    contacts cannot hold (docs/fidelity.md, "Table 5"). ``gravity`` is unused for the tip.

    Tripod and cylinder: the paper prints no tripod forces, and only 6 of the cylinder's 15
    contacts, so no load can be inferred: the middle of the study's sweep along Table 2
    direction 1, ``weight + LOAD_RANGE/2 · directions()[0]``.
    """
    _check_name(name)
    _check_geometry(geometry)
    if name != "tip":
        w = loads(name, 1, gravity=gravity, f_max=0.0)[0]
        w[:3] += LOAD_RANGE[name] / 2 * directions()[0]
        return w
    sc = paper_grasp(name, model, geometry=geometry)
    row = TABLE4_NONLINEAR if model == "hard" else TABLE5_NONLINEAR
    return -sc.grasp.grasp_matrix() @ np.concatenate(row)


def infeasible_loads(
    name: str,
    model: str = "hard",
    n: int = 100,
    gravity=None,
    method: str = "socp",
    geometry: str | None = None,
) -> np.ndarray:
    """Boolean mask (18 n,) of the sweep's loads that ``graspforce.solve`` cannot hold."""
    from graspforce.solvers import solve

    sc = paper_grasp(name, model, gravity, geometry=geometry)
    w = loads(name, n, gravity=sc.gravity)
    return np.array([not solve(sc.problem, wi, method=method).found for wi in w])


def max_mass(
    name: str, model: str = "hard", gravity=None, hi: float = 200.0, geometry: str | None = None
) -> float:
    """Largest object mass [kg] whose weight alone is feasible (bisection on the mass)."""
    from graspforce.solvers import solve

    sc = paper_grasp(name, model, gravity, geometry=geometry)
    unit = sc.weight / sc.object.mass

    def ok(m):
        return solve(sc.problem, m * unit, method="socp").found

    lo = 0.0
    if ok(hi):
        return float("inf")
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if ok(mid) else (lo, mid)
    return lo


def describe(sc: Scenario) -> str:
    """Text summary of a scenario: object, contacts, posture residual."""
    o = sc.object
    kind = type(o).__name__
    lines = [
        f"{sc.name} grasp ({sc.model} contacts, {sc.geometry} layout): {kind}, mass "
        f"{o.mass} kg, mu {sc.mu}" + (f", mu_t {sc.torsion * 1e3:.2f} mm" if sc.torsion else ""),
        f"  object centre {np.round(o.com, 4)} m, gravity direction {np.round(sc.gravity, 3)}",
        f"  IK residual: {sc.ik.position_error * 1e3:.2e} mm, "
        f"{np.degrees(sc.ik.angle_error):.2e} deg",
    ]
    for i, (c, (d, s)) in enumerate(zip(sc.contacts, sc.contact_links), start=1):
        lines.append(
            f"  {i:2d} {d:6s} {s:9s} p = {np.round(c.position, 4)} n = {np.round(c.normal, 3)}"
        )
    return "\n".join(lines)

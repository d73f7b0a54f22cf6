"""Build MJCF text: one document and small functions for the parts graspforce writes.

Every MJCF model graspforce makes (the export of a scenario, the pads scene of the physics
check, the example hands, the test models) is built here::

    doc = Mjcf("pinch", option={"gravity": [0, 0, -9.81]})
    pad = doc.body(doc.worldbody, "left", pos=[-0.05, 0, 0])
    slide(pad, "l", axis=[1, 0, 0], range=[-0.05, 0.05])
    sphere(pad, 0.01, name="lpad", mass=0.01)
    free_object(doc.worldbody, "box", "box", [0.02, 0.02, 0.02], pos=[0, 0, 0], mass=0.2)
    doc.motor(joint="l", gear=2, ctrlrange=[-1, 1])
    xml = doc.to_xml()

Attribute values are written as given when they are strings, numbers and arrays of numbers
through :func:`num` (exactly: the text reads back to the same float64). Sections
(``compiler``, ``default``, ``tendon``, ``actuator``, ...) are made when first used and kept
in MJCF's customary order.

Why text and not ``mujoco.MjSpec``: MuJoCo 4.2's ``MjSpec.to_xml`` writes numbers with six
significant digits (a body at 1/3 m comes back at 0.333333 m) and rewrites ``fromto``
capsules as pos/quat and motors as ``general``, so a written file would neither keep the
export's exact Jacobians nor read like the model it describes. Text is MuJoCo's stable
interface; :meth:`Mjcf.spec` and :meth:`Mjcf.model` compile it when a model is wanted.
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET

import numpy as np

from graspforce.errors import InputError
from graspforce.io.atomic import write_text

from ._require import mujoco

__all__ = [
    "Mjcf",
    "box",
    "capsule",
    "cylinder",
    "element",
    "free_object",
    "freejoint",
    "geom",
    "hinge",
    "inertial",
    "num",
    "site",
    "slide",
    "sphere",
]

#: the order of MJCF's top-level sections when a document is written
_SECTIONS = (
    "compiler",
    "option",
    "size",
    "default",
    "worldbody",
    "contact",
    "equality",
    "tendon",
    "actuator",
    "sensor",
    "keyframe",
)


def num(x, digits: int | None = None) -> str:
    """Numbers as MJCF text, space separated: whole numbers as integers ("0 -1 0"), others
    as the shortest text that reads back to the same float64 (``repr``), or with ``digits``
    significant digits (``format(v, ".{digits}g")``)."""
    values = np.atleast_1d(np.asarray(x, dtype=float)).ravel()
    if digits is not None:
        return " ".join(f"{float(v):.{digits}g}" for v in values)
    return " ".join(_exact(float(v)) for v in values)


def _exact(v: float) -> str:
    if v.is_integer() and abs(v) < 1e15:
        return "-0" if v == 0 and np.signbit(v) else str(int(v))
    return repr(v)


def _text(value) -> str:
    if isinstance(value, str):
        return value
    if isinstance(value, bool):
        return "true" if value else "false"
    return num(value)


def _set(el: ET.Element, attrs: dict) -> ET.Element:
    """Set the attributes that are not None, in the order given."""
    for key, value in attrs.items():
        if value is not None:
            el.set(key, _text(value))
    return el


def _add(parent: ET.Element, tag: str, attrs: dict) -> ET.Element:
    return _set(ET.SubElement(parent, tag), attrs)


def element(parent, tag: str, **attrs) -> ET.Element:
    """Any MJCF element ``tag`` in ``parent`` (for what has no helper here: a light, ...)."""
    return _add(parent, tag, attrs)


# -- bodies, joints, geoms, sites -------------------------------------------------------------
def hinge(body, name: str | None, axis, range=None, **attrs) -> ET.Element:
    """A hinge joint of ``body`` about ``axis`` (body frame), limits ``range`` [rad]."""
    return _add(
        body, "joint", {"name": name, "type": "hinge", "axis": axis, "range": range, **attrs}
    )


def slide(body, name: str | None, axis, range=None, **attrs) -> ET.Element:
    """A slide joint of ``body`` along ``axis`` (body frame), limits ``range`` [m]."""
    return _add(
        body, "joint", {"name": name, "type": "slide", "axis": axis, "range": range, **attrs}
    )


def geom(body, kind: str, size=None, *, name=None, pos=None, **attrs) -> ET.Element:
    """A geom of MJCF type ``kind`` with MJCF's ``size`` (the shape helpers below name it)."""
    return _add(body, "geom", {"name": name, "type": kind, "pos": pos, "size": size, **attrs})


def capsule(body, fromto, radius: float, *, name=None, **attrs) -> ET.Element:
    """A capsule of ``radius`` [m] around the segment ``fromto`` = (a, b) [m, body frame]."""
    return _add(
        body, "geom", {"name": name, "type": "capsule", "size": radius, "fromto": fromto, **attrs}
    )


def sphere(body, radius: float, *, name=None, pos=None, **attrs) -> ET.Element:
    """A sphere of ``radius`` [m] centred at ``pos`` [m, body frame]."""
    return geom(body, "sphere", radius, name=name, pos=pos, **attrs)


def box(body, half, *, name=None, pos=None, **attrs) -> ET.Element:
    """A box of half sizes ``half`` = (hx, hy, hz) [m] centred at ``pos``."""
    return geom(body, "box", half, name=name, pos=pos, **attrs)


def cylinder(body, radius: float, half_length: float, *, name=None, pos=None, **attrs):
    """A cylinder of ``radius`` [m] and half length ``half_length`` [m] along its z axis."""
    return geom(body, "cylinder", [radius, half_length], name=name, pos=pos, **attrs)


def site(body, name: str, pos, size: float = 0.002, **attrs) -> ET.Element:
    """A site (a named point and frame) at ``pos`` [m, body frame]."""
    return _add(body, "site", {"name": name, "size": size, "pos": pos, **attrs})


def freejoint(body, name: str | None = None) -> ET.Element:
    """A free joint: ``body`` moves in all six directions."""
    return _add(body, "freejoint", {"name": name})


def inertial(body, mass: float, diaginertia, pos=(0.0, 0.0, 0.0)) -> ET.Element:
    """The mass [kg] and principal inertia [kg m²] of ``body`` (its geoms then add none)."""
    return _add(body, "inertial", {"pos": pos, "mass": mass, "diaginertia": diaginertia})


def free_object(
    parent,
    name: str,
    shape: str,
    size,
    *,
    pos,
    quat=None,
    joint=None,
    geom_name=None,
    geom_quat=None,
    **attrs,
) -> ET.Element:
    """A free body ``name`` at ``pos`` (orientation ``quat`` = w x y z) with one geom of MJCF
    type ``shape`` ("box", "cylinder", "sphere") and MJCF ``size``, turned by ``geom_quat``
    in the body; ``joint`` names its free joint, ``attrs`` go to the geom (mass, friction,
    ...). Returns the body."""
    body = _add(parent, "body", {"name": name, "pos": pos, "quat": quat})
    freejoint(body, joint)
    geom(body, shape, size, name=geom_name, quat=geom_quat, **attrs)
    return body


# -- the document ----------------------------------------------------------------------------
class Mjcf:
    """One MJCF document: ``<mujoco model=...>`` with its sections (module docstring).

    ``compiler`` and ``option`` are the attributes of those elements; ``comment`` an XML
    comment at the top of the document.
    """

    def __init__(self, model: str, *, compiler=None, option=None, comment=None, size=None):
        self.root = ET.Element("mujoco", model=model)
        if comment is not None:
            self.root.append(ET.Comment(f" {comment} "))
        for tag, attrs in (("compiler", compiler), ("option", option), ("size", size)):
            if attrs is not None:
                _set(self.section(tag), attrs)
        self.worldbody = self.section("worldbody")
        self._classes: dict[str | None, ET.Element] = {}

    def section(self, tag: str) -> ET.Element:
        """The top-level element ``tag``, made (in MJCF's section order) if not there yet."""
        if tag not in _SECTIONS:
            raise InputError(f"unknown MJCF section {tag!r}; allowed: {', '.join(_SECTIONS)}")
        found = self.root.find(tag)
        if found is not None:
            return found
        rank = _SECTIONS.index(tag)
        at = len(self.root)
        for i, child in enumerate(self.root):
            if child.tag in _SECTIONS and _SECTIONS.index(child.tag) > rank:
                at = i
                break
        el = ET.Element(tag)
        self.root.insert(at, el)
        return el

    def default(self, cls: str | None = None, **elements: dict) -> ET.Element:
        """Defaults: ``default(joint={"damping": 0.05})`` for the model, ``default("hand",
        geom={...})`` for the class ``hand`` (inside the model's)."""
        if None not in self._classes:
            self._classes[None] = self.section("default")
        if cls not in self._classes:
            self._classes[cls] = _add(self._classes[None], "default", {"class": cls})
        el = self._classes[cls]
        for tag, attrs in elements.items():
            _add(el, tag, attrs)
        return el

    @staticmethod
    def body(parent, name: str | None = None, *, pos=None, quat=None, **attrs) -> ET.Element:
        """A body in ``parent`` (``doc.worldbody`` or another body)."""
        return _add(parent, "body", {"name": name, "pos": pos, "quat": quat, **attrs})

    def actuator(self, kind: str, *, joint=None, tendon=None, name=None, **attrs):
        """An actuator of MJCF type ``kind`` ("motor", "position", "general", ...) on
        ``joint`` or ``tendon`` (gear, ctrlrange, kp, gainprm, ... through ``attrs``)."""
        return _add(
            self.section("actuator"),
            kind,
            {"name": name, "joint": joint, "tendon": tendon, **attrs},
        )

    def motor(self, *, joint=None, tendon=None, name=None, gear=None, ctrlrange=None, **attrs):
        """A motor on ``joint`` or ``tendon``: force = gear · ctrl, ctrl within ``ctrlrange``
        (``forcerange`` etc. through ``attrs``)."""
        return self.actuator(
            "motor", joint=joint, tendon=tendon, name=name, gear=gear, ctrlrange=ctrlrange, **attrs
        )

    def fixed_tendon(self, name: str, coefs) -> ET.Element:
        """A fixed tendon: length = Σ coef · q over ``coefs`` = [(joint, coef [m]), ...]."""
        tendon = _add(self.section("tendon"), "fixed", {"name": name})
        for joint, coef in coefs:
            _add(tendon, "joint", {"joint": joint, "coef": coef})
        return tendon

    def exclude(self, body1: str, body2: str) -> ET.Element:
        """No contacts between the two bodies."""
        return _add(self.section("contact"), "exclude", {"body1": body1, "body2": body2})

    def pair(self, geom1: str, geom2: str, **attrs) -> ET.Element:
        """An explicit contact pair (collides whatever contype/conaffinity say)."""
        return _add(self.section("contact"), "pair", {"geom1": geom1, "geom2": geom2, **attrs})

    def key(self, name: str, qpos) -> ET.Element:
        """A keyframe ``name`` holding ``qpos`` (numbers, or text from :func:`num`)."""
        return _add(self.section("keyframe"), "key", {"name": name, "qpos": qpos})

    def to_xml(self) -> str:
        """The document as text (two-space indentation, a final newline)."""
        root = self.root
        ET.indent(root)
        return ET.tostring(root, encoding="unicode") + "\n"

    def write(self, path) -> str:
        """Write the document to ``path`` (atomically); returns the path."""
        path = os.fspath(path)
        write_text(path, self.to_xml())
        return path

    def spec(self):
        """The document as a fresh ``mujoco.MjSpec``."""
        return mujoco().MjSpec.from_string(self.to_xml())

    def model(self):
        """The document compiled: a ``mujoco.MjModel``."""
        return mujoco().MjModel.from_xml_string(self.to_xml())

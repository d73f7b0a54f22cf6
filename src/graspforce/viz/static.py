"""Static PNG drawings of a grasp: hand posture, object, contacts, forces and friction cones.

In the spirit of the paper's Figs. 1 and 4. Everything is drawn in the palm frame (see
:mod:`graspforce.hand.human`), axes in millimetres: bones as thick round-capped lines whose
width follows the segment thickness, coloured per digit (legend); the palm as its volar
outline; the object as a light wireframe (rims and a few generators for a cylinder, faint
faces for a box) so that nothing behind it is hidden; each contact as a dot in its digit's
colour, numbered from 1, with its frame (n red, t green, o blue). Given a solution, the force
each contact applies to the object (``object_forces``) is a black arrow ending at the contact,
scaled so that the largest is ``force_length`` [m] (a labelled reference arrow gives the
scale), and each friction cone (half-angle atan mu about n) an outline opening away from the
object with a fixed slant length, so that a large mu gives a wide cone rather than a huge one.
An answer that is not optimal is said so in the title and in red on the figure; no forces are
drawn then.

Uses matplotlib's Agg backend; nothing is shown on screen.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.lines import Line2D
from matplotlib.ticker import FuncFormatter, MaxNLocator
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

from ..errors import InputError
from ..io.atomic import save_figure
from ..objects import Box, Cylinder
from .style import (
    CONE_COLOUR,
    DIGIT_COLOURS,
    FOREARM_COLOUR,
    FRAME_COLOURS,
    INK,
    NEUTRAL_COLOUR,
    OBJECT_COLOUR,
    OBJECT_EDGE_COLOUR,
    PALM_EDGE_COLOUR,
    PALM_FACE_COLOUR,
    WARNING_COLOUR,
    arrow_scale,
    cone_outline,
)

__all__ = ["VIEWS", "draw_problem", "draw_scenario"]

#: Default camera (elevation, azimuth) [deg] per grasp.
VIEWS = {"tip": (25.0, -150.0), "tripod": (18.0, -110.0), "cylinder": (22.0, -125.0)}


def _draw_hand(ax, hand, q, scale_pts):
    palm = hand.palm
    xy = palm.outline
    verts = [[(x, y, palm.surface_z) for x, y in xy]]
    ax.add_collection3d(
        Poly3DCollection(
            verts, facecolor=PALM_FACE_COLOUR, edgecolor=PALM_EDGE_COLOUR, alpha=0.45, lw=1.0
        )
    )
    frames = hand.frames(q)
    w = frames["wrist"]  # forearm stub
    ax.plot(*np.array([w[0][:3, 3], w[-1][:3, 3]]).T, color=FOREARM_COLOUR, lw=6, alpha=0.4)
    for digit, fr in frames.items():
        if digit == "wrist":
            continue
        col = DIGIT_COLOURS[digit]
        if digit in ("index", "middle"):  # fixed metacarpal, part of the palm
            a, b = hand.cmc[digit], hand.mcp[digit]
            r = hand.segment(digit, "proximal").radius * 1.2
            ax.plot(*np.array([a, b]).T, color=col, lw=r * scale_pts, alpha=0.3,
                    solid_capstyle="round")  # fmt: skip
        for (d, _name), seg in hand.segments.items():
            if d != digit:
                continue
            t = fr[seg.link]
            p0 = t[:3, :3] @ seg.start + t[:3, 3]
            ax.plot(*np.array([p0, t[:3, 3]]).T, color=col, lw=seg.radius * scale_pts,
                    alpha=0.55, solid_capstyle="round")  # fmt: skip


def _draw_object(ax, obj):
    if isinstance(obj, Box):
        c = obj.corners()
        idx = lambda i, j, k: i * 4 + j * 2 + k  # noqa: E731
        faces = []
        for axis in range(3):
            for side in (0, 1):
                quad = []
                for a, b in ((0, 0), (0, 1), (1, 1), (1, 0)):
                    ijk = [0, 0, 0]
                    ijk[axis] = side
                    ijk[(axis + 1) % 3], ijk[(axis + 2) % 3] = a, b
                    quad.append(c[idx(*ijk)])
                faces.append(quad)
        ax.add_collection3d(
            Poly3DCollection(
                faces, facecolor=OBJECT_COLOUR, edgecolor=OBJECT_EDGE_COLOUR, alpha=0.12, lw=1
            )
        )
    elif isinstance(obj, Cylinder):
        th = np.linspace(0, 2 * np.pi, 64)
        for z in (-obj.length / 2, obj.length / 2):
            ring = np.stack(
                [obj.radius * np.cos(th), obj.radius * np.sin(th), np.full_like(th, z)], 1
            )
            ring = ring @ obj.rotation.T + obj.position
            ax.plot(*ring.T, color=OBJECT_EDGE_COLOUR, lw=1.0, alpha=0.8)
            ax.add_collection3d(Poly3DCollection([ring], facecolor=OBJECT_COLOUR, alpha=0.12))
        for a in np.linspace(0, 2 * np.pi, 8, endpoint=False):
            line = np.array(
                [[obj.radius * np.cos(a), obj.radius * np.sin(a), z]
                 for z in (-obj.length / 2, obj.length / 2)]
            )  # fmt: skip
            ax.plot(
                *(line @ obj.rotation.T + obj.position).T,
                color=OBJECT_EDGE_COLOUR,
                lw=0.5,
                alpha=0.4,
            )
    ax.scatter(*obj.com, color=OBJECT_EDGE_COLOUR, marker="x", s=30)


def _cone(ax, p, n, mu, slant):
    rim, apex = cone_outline(p, n, mu, slant)
    loop = np.vstack([rim, rim[:1]])
    ax.plot(*loop.T, color=CONE_COLOUR, lw=0.7, alpha=0.7)
    for j in range(0, len(rim), len(rim) // 4):
        ax.plot(*np.array([apex, rim[j]]).T, color=CONE_COLOUR, lw=0.5, alpha=0.6)
    tris = [[apex, rim[i], rim[(i + 1) % len(rim)]] for i in range(len(rim))]
    ax.add_collection3d(Poly3DCollection(tris, facecolor=CONE_COLOUR, alpha=0.05, lw=0))


def _draw_contacts(ax, contacts, colours, frame_length, labels):
    for c, col, lab in zip(contacts, colours, labels):
        p = c.position
        ax.scatter(*p, color=col, edgecolor=INK, s=22, depthshade=False, zorder=5)
        for k, fc in enumerate(FRAME_COLOURS):
            ax.plot(*np.array([p, p + frame_length * c.frame[:, k]]).T, color=fc, lw=1.1)
        if lab:
            q = p - 1.6 * frame_length * np.asarray(c.normal) / np.linalg.norm(c.normal)
            ax.text(*q, lab, fontsize=7, color=INK, ha="center", va="center")


def _screen_right(view) -> np.ndarray:
    """Unit vector that points right on screen for camera (elevation, azimuth) [deg]."""
    az = np.radians(view[1])
    return np.array([-np.sin(az), np.cos(az), 0.0])


def _draw_forces(ax, contacts, solution, force_length, cone_slant, anchor, view):
    """Arrows (ending at the contacts), cone outlines and a labelled reference arrow drawn
    across the screen (never foreshortened) from ``anchor``."""
    f = np.asarray(solution.object_forces, float)
    per_newton, ref = arrow_scale(f, force_length)
    for c, fi in zip(contacts, f):
        v = per_newton * fi
        if np.linalg.norm(v) > 1e-9:
            ax.quiver(*(c.position - v), *v, color=INK, lw=1.6, arrow_length_ratio=0.22)
        _cone(ax, c.position, c.normal, c.mu, cone_slant)
    if ref > 0:
        v = per_newton * ref * _screen_right(view)
        ax.quiver(*anchor, *v, color=NEUTRAL_COLOUR, lw=2.5, arrow_length_ratio=0.25)
        ax.text(*(anchor + v / 2 + [0, 0, 0.004]), f"{ref:g} N", fontsize=8, ha="center")
    return ref


def _finish(ax, fig, lo, hi, title, solution, legend_items, view):
    centre, half = (lo + hi) / 2, (hi - lo).max() / 2
    for setter, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), centre):
        setter(c - half, c + half)
    ax.set_box_aspect((1, 1, 1))
    mm = FuncFormatter(lambda v, _: f"{v * 1e3:.0f}")
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_major_locator(MaxNLocator(5))  # few ticks: no overlapping labels
        axis.set_major_formatter(mm)
    ax.tick_params(labelsize=8)
    ax.view_init(elev=view[0], azim=view[1])
    if solution is not None and not solution.found:
        title = f"{title}: {solution.status.upper()}"
        reason = solution.info.get("reason") or "no forces hold this load"
        fig.text(0.5, 0.06, f"{solution.status}: {reason}"[:110] + " (no forces drawn)",
                 color=WARNING_COLOUR, ha="center", fontsize=9, weight="bold")  # fmt: skip
    ax.set_title(title, fontsize=11)
    fig.legend(handles=legend_items, loc="upper left", fontsize=7.5, framealpha=0.9,
               bbox_to_anchor=(0.01, 0.99))  # fmt: skip


def _legend(digits, forces_ref, drawn_forces):
    items = [Line2D([], [], color=DIGIT_COLOURS[d], lw=5, alpha=0.7, label=d) for d in digits]
    items += [Line2D([], [], color=c, lw=1.2, label=f"contact {a} axis")
              for a, c in zip("nto", FRAME_COLOURS)]  # fmt: skip
    if drawn_forces:
        items.append(Line2D([], [], color=INK, lw=1.6, marker=">", ms=5,
                            label=f"force on object (ref. arrow {forces_ref:g} N)"))  # fmt: skip
        items.append(Line2D([], [], color=CONE_COLOUR, lw=0.8, label="friction cone"))
    return items


def _save(fig, path):
    if path is not None:
        save_figure(fig, path, bbox_inches="tight")
        plt.close(fig)
    return fig


def draw_scenario(
    scenario,
    solution=None,
    path=None,
    view: tuple[float, float] | None = None,
    frame_length: float = 0.007,
    force_length: float = 0.03,
    title: str | None = None,
    cone_slant: float | None = None,
):
    """Draw a :class:`graspforce.scenarios.Scenario` (and optionally a solution).

    Args:
        scenario: the scenario.
        solution: a :class:`graspforce.Solution` of ``scenario.problem``, or None; when it
            is not optimal the picture says so (title and a red line) and draws no forces.
        path: where to save the PNG; None returns the figure without saving.
        view: camera (elevation, azimuth) [deg]; default per grasp (:data:`VIEWS`).
        frame_length: length of the drawn contact-frame axes [m].
        force_length: drawn length of the largest force [m].
        title: figure title (default: grasp name and contact model).
        cone_slant: slant length of the drawn friction cones [m] (default 0.4 force_length).

    Returns:
        The matplotlib figure (closed after saving when ``path`` is given).
    """
    if solution is not None and len(solution.object_forces) != len(scenario.contacts):
        raise InputError("solution does not belong to this scenario (contact counts differ)")
    fig = plt.figure(figsize=(8, 7))
    ax = fig.add_subplot(111, projection="3d")
    _draw_object(ax, scenario.object)
    links = scenario.contact_links or [("palm", "palm")] * len(scenario.contacts)
    colours = [DIGIT_COLOURS.get(d, INK) for d, _ in links]
    labels = [str(i + 1) for i in range(len(scenario.contacts))]
    _draw_contacts(ax, scenario.contacts, colours, frame_length, labels)
    hand = scenario.hand
    pts = [c.position for c in scenario.contacts]
    for d, fr in hand.frames(scenario.q).items():
        if d != "wrist":
            pts.extend(fr[:, :3, 3])
    pts.extend(np.c_[hand.palm.outline, np.full(len(hand.palm.outline), hand.palm.surface_z)])
    pts = np.array(pts)
    lo, hi = pts.min(0) - 0.01, pts.max(0) + 0.01
    half = (hi - lo).max() / 2
    view = view if view is not None else VIEWS.get(scenario.name, (20.0, -60.0))
    ref, drawn = 0.0, solution is not None and solution.found
    if drawn:
        anchor = (lo + hi) / 2 - half * (0.85 * _screen_right(view) + [0, 0, 0.9])
        slant = 0.4 * force_length if cone_slant is None else cone_slant
        ref = _draw_forces(ax, scenario.contacts, solution, force_length, slant, anchor, view)
    # line widths are in points: about 0.5 of the 8-inch figure spans the 2·half metres
    _draw_hand(ax, hand, scenario.q, scale_pts=2.0 * 0.25 * 8 * 72 / (2 * half))
    ax.set_xlabel("x (distal) [mm]", fontsize=9)
    ax.set_ylabel("y (ulnar) [mm]", fontsize=9)
    ax.set_zlabel("z (volar) [mm]", fontsize=9)
    digits = [d for d in DIGIT_COLOURS if d != "palm"]
    if any(d == "palm" for d, _ in links):
        digits.append("palm")
    _finish(ax, fig, lo, hi, title or f"{scenario.name} grasp, {scenario.model} contacts",
            solution, _legend(digits, ref, drawn), view)  # fmt: skip
    return _save(fig, path)


def draw_problem(
    problem,
    solution=None,
    path=None,
    title: str | None = None,
    force_length: float = 0.03,
    frame_length: float = 0.008,
    view: tuple[float, float] = (25.0, -60.0),
):
    """Draw a grasp without a hand: contact points (numbered from 1), frames, and given an
    optimal solution the force arrows, friction cones and a reference arrow (for grasp files,
    which carry no hand posture or object); a non-optimal solution is said so in red.

    Needs a problem built from a :class:`graspforce.Grasp` (contact positions are required).
    Lengths scale with the grasp's span.
    """
    grasp = getattr(problem, "grasp", None)
    if grasp is None:
        raise InputError("drawing needs contact positions: a problem built from a Grasp")
    if solution is not None and len(solution.object_forces) != grasp.n_contacts:
        raise InputError("solution does not belong to this problem (contact counts differ)")
    fig = plt.figure(figsize=(7, 6))
    ax = fig.add_subplot(111, projection="3d")
    pts = np.array([c.position for c in grasp.contacts] + [np.asarray(grasp.center, float)])
    span = max(float(np.ptp(pts, axis=0).max()), 0.02)
    k = span / 0.03
    colours = [NEUTRAL_COLOUR] * grasp.n_contacts
    labels = [str(i + 1) for i in range(grasp.n_contacts)]
    _draw_contacts(ax, grasp.contacts, colours, frame_length * k, labels)
    ax.scatter(*grasp.center, color=INK, marker="x", s=30)
    centre = (pts.min(0) + pts.max(0)) / 2
    lo, hi = centre - span, centre + span
    ref, drawn = 0.0, solution is not None and solution.found
    if drawn:
        anchor = centre - span * (0.8 * _screen_right(view) + [0, 0, 0.9])
        ref = _draw_forces(ax, grasp.contacts, solution, force_length * k, 0.4 * force_length * k,
                           anchor, view)  # fmt: skip
    ax.set_xlabel("x [mm]", fontsize=9)
    ax.set_ylabel("y [mm]", fontsize=9)
    ax.set_zlabel("z [mm]", fontsize=9)
    _finish(ax, fig, lo, hi, title or f"grasp with {grasp.n_contacts} contacts", solution,
            _legend([], ref, drawn), view)  # fmt: skip
    return _save(fig, path)

"""What every figure shares: colours by role, labels, scales (no plotting here).

The grasp views (:mod:`.static`, :mod:`.html`), the study report's figures, the robustness
curves, the capacity map and the examples take their colours from here."""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "CAPACITY_CMAP",
    "CAPACITY_COLOUR",
    "CONE_COLOUR",
    "CRITERION_COLOURS",
    "DIGIT_COLOURS",
    "FOREARM_COLOUR",
    "FRAME_COLOURS",
    "GUIDE_COLOUR",
    "HAND_GEOM_COLOUR",
    "HIGHLIGHT_COLOUR",
    "INK",
    "LOAD_COLOUR",
    "NEUTRAL_COLOUR",
    "OBJECT_COLOUR",
    "OBJECT_EDGE_COLOUR",
    "OBJECT_GEOM_COLOUR",
    "PALM_EDGE_COLOUR",
    "PALM_FACE_COLOUR",
    "SERIES_COLOURS",
    "UNBOUNDED_COLOUR",
    "WARNING_COLOUR",
    "arrow_scale",
    "cone_outline",
    "criterion_colour",
    "nice_number",
    "series_colour",
]

# Every colour a figure uses is named here, by role, as a hex string (the same value in
# matplotlib and plotly), so the PNGs and the interactive pages agree and a palette change
# is one edit.

#: One colour per series (a method, a criterion, a grasp x model curve), by its index in the
#: figure: matplotlib's tab10 cycle, the same in every panel, PNG and HTML page.
SERIES_COLOURS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b",
                  "#e377c2", "#7f7f7f", "#bcbd22", "#17becf")  # fmt: skip
#: Text, force arrows on the object, zero lines, the "zero" markers.
INK = "#000000"
#: Reference levels drawn under the data (p_f = 1 %, 0.1 %).
GUIDE_COLOUR = "#808080"
#: What a figure is about when it has one quantity to stress (a torque use, a contact force
#: in the MuJoCo picture, "not held" marks, unbounded directions).
HIGHLIGHT_COLOUR = SERIES_COLOURS[3]
#: The applied load (the object's weight and the extra load) where it is drawn as an arrow.
LOAD_COLOUR = SERIES_COLOURS[0]
#: A failed solve said on the figure itself.
WARNING_COLOUR = "#c00000"
#: Contacts without a digit (a bare grasp) and the labelled reference arrow.
NEUTRAL_COLOUR = "#444444"

#: One colour per digit (and the palm), used for bones, contact dots and legends.
DIGIT_COLOURS = {
    "thumb": "#c0504d",
    "index": "#4f81bd",
    "middle": "#6a9a3a",
    "ring": "#8064a2",
    "little": "#f79646",
    "palm": "#8c6d4f",
}
#: The palm's face and outline, and the forearm stub.
PALM_FACE_COLOUR, PALM_EDGE_COLOUR, FOREARM_COLOUR = "#f2d7c4", "#a07050", "#b09080"
#: Contact-frame axes n, t, o.
FRAME_COLOURS = ("#d62728", "#2ca02c", "#1f77b4")
#: The object's face colour (the browser test looks for it in the screenshot).
OBJECT_COLOUR = "#6fa8dc"
#: The object's wireframe and centre mark.
OBJECT_EDGE_COLOUR = "#1f4e79"
CONE_COLOUR = "#d62728"
#: A MuJoCo scene drawn from its geoms: the hand's and the object's.
HAND_GEOM_COLOUR, OBJECT_GEOM_COLOUR = "#737373", SERIES_COLOURS[1]

#: The robustness criteria's p_f curves: grip blue, replan red, any other criterion the next
#: free series colours (distinct from both).
CRITERION_COLOURS = {"grip": SERIES_COLOURS[0], "replan": SERIES_COLOURS[3]}
_OTHER_CRITERION_COLOURS = (SERIES_COLOURS[2], SERIES_COLOURS[4], SERIES_COLOURS[5])

#: Capacity bars (finite), the bars of unbounded directions, and the colour map of the
#: capacity over the sphere (log scale).
CAPACITY_COLOUR, UNBOUNDED_COLOUR, CAPACITY_CMAP = SERIES_COLOURS[0], SERIES_COLOURS[7], "viridis"


def series_colour(j: int) -> str:
    """The colour of series ``j`` (cycling through :data:`SERIES_COLOURS`)."""
    return SERIES_COLOURS[j % len(SERIES_COLOURS)]


def criterion_colour(name: str, j: int) -> str:
    """The colour of robustness criterion ``name``, the ``j``-th of its figure."""
    return CRITERION_COLOURS.get(name, _OTHER_CRITERION_COLOURS[j % len(_OTHER_CRITERION_COLOURS)])


def nice_number(x: float) -> float:
    """The largest 1, 2 or 5 x 10^k not above ``x`` (> 0): a round length for a scale bar."""
    if not x > 0 or not math.isfinite(x):
        return 1.0
    k = math.floor(math.log10(x))
    for m in (5.0, 2.0, 1.0):
        if m * 10**k <= x:
            return m * 10**k
    return 10.0 ** (k - 1) * 5.0


def arrow_scale(forces: np.ndarray, force_length: float) -> tuple[float, float]:
    """The drawing's arrow scale: (metres per newton, a round reference force [N]) so that
    the largest force is drawn ``force_length`` [m] long and the reference is about half of
    it (not the tolerance scale s of :func:`graspforce.core._kkt.tolerance_scale`)."""
    f = np.asarray(forces, float).reshape(-1, 3)
    big = float(np.max(np.linalg.norm(f, axis=1))) if len(f) else 0.0
    if not big > 0:
        return 0.0, 0.0
    return force_length / big, nice_number(big)


def cone_outline(p, n, mu, slant: float, k: int = 24) -> tuple[np.ndarray, np.ndarray]:
    """The rim (k, 3) and apex of a friction cone of half-angle atan(mu) about ``n`` drawn
    with slant length ``slant`` [m], opening away from the object (towards -n, where the
    finger pushes from). The slant is fixed so that a large mu gives a wide, not a huge cone."""
    n = np.asarray(n, float) / np.linalg.norm(n)
    a = np.eye(3)[int(np.argmin(np.abs(n)))]
    t = np.cross(n, a)
    t /= np.linalg.norm(t)
    o = np.cross(n, t)
    axial, radius = slant / math.hypot(1.0, mu), slant * mu / math.hypot(1.0, mu)
    th = np.linspace(0, 2 * np.pi, k, endpoint=False)
    rim = (
        np.asarray(p, float)
        - axial * n
        + radius * (np.cos(th)[:, None] * t + np.sin(th)[:, None] * o)
    )
    return rim, np.asarray(p, float)

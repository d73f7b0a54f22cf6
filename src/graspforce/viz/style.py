"""What the static and interactive views share: colours, labels, scales (no plotting here)."""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "CONE_COLOUR",
    "DIGIT_COLOURS",
    "FRAME_COLOURS",
    "OBJECT_COLOUR",
    "arrow_scale",
    "cone_outline",
    "nice_number",
]

#: One colour per digit (and the palm), used for bones, contact dots and legends.
DIGIT_COLOURS = {
    "thumb": "#c0504d",
    "index": "#4f81bd",
    "middle": "#6a9a3a",
    "ring": "#8064a2",
    "little": "#f79646",
    "palm": "#8c6d4f",
}
#: Contact-frame axes n, t, o.
FRAME_COLOURS = ("#d62728", "#2ca02c", "#1f77b4")
#: The object's face colour (the browser test looks for it in the screenshot).
OBJECT_COLOUR = "#6fa8dc"
CONE_COLOUR = "#d62728"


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

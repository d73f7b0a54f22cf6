"""Views of a grasp: static pictures (matplotlib PNG) and interactive 3-D pages (plotly HTML).

- :func:`draw_scenario`, :func:`draw_problem` (:mod:`.static`): PNG/PDF/SVG files.
- :func:`scenario_figure`, :func:`problem_figure`, :func:`write_html` (:mod:`.html`): a
  self-contained HTML page (plotly.js embedded, works offline) that can be rotated and
  zoomed, with hover text per contact; needs the ``html`` extra (``pip install
  graspforce[html]``).
"""

from __future__ import annotations

__all__ = ["VIEWS", "draw_problem", "draw_scenario", "problem_figure", "scenario_figure",
           "write_html"]  # fmt: skip


def __getattr__(name: str):
    # matplotlib and plotly (an optional extra) are imported only when a view is asked for,
    # so the figures elsewhere can take their colours from .style without loading either
    if name in ("VIEWS", "draw_problem", "draw_scenario"):
        from . import static

        return getattr(static, name)
    if name in ("problem_figure", "scenario_figure", "write_html"):
        from . import html

        return getattr(html, name)
    raise AttributeError(f"module 'graspforce.viz' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(__all__)

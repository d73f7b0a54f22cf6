"""One self-contained HTML page from a Markdown report and interactive plotly figures.

The Markdown is rendered by markdown-it-py (CommonMark + tables); every image link whose file
name has an interactive figure (``{"grip_force.png": fig}``) is replaced by that figure (hover
for values), the others stay images. plotly.js is embedded once in the page's head: the page
works offline. Needs the ``html`` extra.
"""

from __future__ import annotations

import html as _html
import re
from pathlib import Path

from ..errors import MissingExtraError
from .atomic import write_text

__all__ = ["markdown_page", "write_page"]

_STYLE = """
body { font-family: system-ui, sans-serif; max-width: 1200px; margin: 2em auto; padding: 0 1em;
       color: #222; line-height: 1.45; }
table { border-collapse: collapse; margin: 1em 0; font-size: 0.9em; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: right; }
th { background: #f2f2f2; }
td:first-child, th:first-child { text-align: left; }
code { background: #f4f4f4; padding: 0 0.2em; }
.figure { margin: 1em 0; }
"""


def _imports():
    try:
        import plotly.io as pio
        from markdown_it import MarkdownIt
        from plotly.offline import get_plotlyjs
    except ImportError as e:
        raise MissingExtraError.named("html", "HTML reports", str(e)) from e
    return pio, MarkdownIt, get_plotlyjs


def markdown_page(markdown_text: str, figures: dict, title: str) -> str:
    """The HTML text of the page (see the module docstring)."""
    pio, MarkdownIt, get_plotlyjs = _imports()
    body = MarkdownIt("commonmark").enable("table").render(markdown_text)
    used = set()

    def swap(match: re.Match) -> str:
        name = Path(_html.unescape(match.group(1))).name
        fig = figures.get(name)
        if fig is None:
            return match.group(0)
        used.add(name)
        div = pio.to_html(fig, include_plotlyjs=False, full_html=False,
                          config={"displaylogo": False})  # fmt: skip
        return f'<div class="figure" data-figure="{_html.escape(name)}">{div}</div>'

    body = re.sub(r'<img src="([^"]+)"[^>]*>', swap, body)
    extra = [n for n in figures if n not in used]  # figures the text does not link
    for name in extra:
        body += swap(re.match(r'<img src="([^"]+)">', f'<img src="{name}">'))
    return (
        "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
        f"<title>{_html.escape(title)}</title><style>{_STYLE}</style>"
        f"<script type=\"text/javascript\">{get_plotlyjs()}</script></head>\n"
        f"<body>\n{body}\n</body></html>\n"
    )


def write_page(path, markdown_text: str, figures: dict, title: str) -> Path:
    """Write :func:`markdown_page` to ``path`` atomically; returns the path."""
    return write_text(path, markdown_page(markdown_text, figures, title))

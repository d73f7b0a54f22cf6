"""mkdocs-gallery configuration (mkdocs.yml `conf_script`): how the examples' figures are shown.

The examples save their figures as PNG files (and close them), so the matplotlib scraper
finds no open figure. `saved_png_scraper` shows the PNG files an example wrote under its
working directory (the gallery runs an example in its own folder, examples/) and moves them
into the gallery's images, so a build leaves no file behind in the source tree.
"""

from __future__ import annotations

import shutil
import time
from pathlib import Path

_started: dict[str, float] = {}


def _note_start(gallery_conf, fname, *args, **kwargs):
    """Module resetter, called before each example: remember when it started."""
    _started[str(Path(fname).name)] = time.time()


def saved_png_scraper(block, script, **kwargs):
    from mkdocs_gallery.scrapers import figure_md_or_html

    start = _started.get(script.src_py_file.name, 0.0)
    folder = script.src_py_file.parent
    written = sorted(
        (p for p in folder.rglob("*.png") if p.stat().st_mtime >= start - 1.0),
        key=lambda p: p.stat().st_mtime,
    )
    images = []
    for png, image_path in zip(written, script.run_vars.image_path_iterator):
        image_path = Path(image_path)
        shutil.move(str(png), str(image_path))
        images.append(image_path)
    _remove_written_results(folder, start)
    if not images:
        return ""
    if len(images) == 1:
        return figure_md_or_html(images, script)
    from mkdocs_gallery.scrapers import HLIST_HEADER

    html = "".join(figure_md_or_html([p], script, raw_html=True) for p in images)
    return HLIST_HEADER % html


def _remove_written_results(folder: Path, start: float) -> None:
    """The examples write under results/NAME (git-ignored): remove what this run wrote there
    (CSV tables beside the pictures) and the folders it leaves empty."""
    results = folder / "results"
    if not results.is_dir():
        return
    for path in sorted(results.rglob("*"), key=lambda p: -len(p.parts)):
        if path.is_file() and path.stat().st_mtime >= start - 1.0:
            path.unlink()
        elif path.is_dir() and not any(path.iterdir()):
            path.rmdir()
    if not any(results.iterdir()):
        results.rmdir()


conf = {
    "image_scrapers": ("matplotlib", saved_png_scraper),
    "reset_modules": ("matplotlib", _note_start),
}

"""The HTML pages in a real browser (headless Chromium via selenium): they render without
console errors, the 3-D scene holds one point per contact, and a screenshot shows the scene
(not blank, the object's colour present). One browser for the module: kept few and quick."""

import time
from pathlib import Path

import numpy as np
import pytest

from _browser import browser, open_page
from graspforce.cli import main

pytestmark = pytest.mark.browser  # selenium, plotly, chromium and chromedriver (tests/_extras.py)


@pytest.fixture(scope="module")
def driver():
    d = browser()
    yield d
    d.quit()


def _png(path):
    from PIL import Image

    return np.asarray(Image.open(path).convert("RGB")).astype(int)


def _bluish(img) -> float:
    """Share of pixels in the object's colour family (#6fa8dc, shaded: blue well above red)."""
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    return float(np.mean((b - r > 60) & (b > 150) & (g > r)))


def test_show_html_in_browser(driver, tmp_path, capsys):
    page = tmp_path / "cyl.html"
    assert main(["show", "cylinder:soft", "--html", str(page)]) == 0
    errors = open_page(driver, page)
    assert errors == []
    names = driver.execute_script(
        "return document.querySelector('.js-plotly-plot').data.map(t => t.name)"
    )
    assert "object" in names and "friction cones" in names
    n = driver.execute_script(
        "const d = document.querySelector('.js-plotly-plot').data;"
        "return d.find(t => t.name === 'contacts').x.length;"
    )
    assert n == 15  # the paper's power grasp: 15 contacts
    hover = driver.execute_script(
        "const d = document.querySelector('.js-plotly-plot').data;"
        "return d.find(t => t.name === 'contacts').hovertext[2];"
    )
    assert hover.startswith("<b>contact 3: index proximal phalanx</b>")
    assert "margin to slipping" in hover and "N m" in hover
    # the "hide cones" button hides the cones (plotly's legendonly state)
    driver.execute_script(
        "Array.from(document.querySelectorAll('.updatemenu-button'))"
        ".find(b => b.textContent === 'hide cones').dispatchEvent(new MouseEvent('click'));"
    )
    time.sleep(0.5)
    assert (
        driver.execute_script(
            "const d = document.querySelector('.js-plotly-plot').data;"
            "return d.find(t => t.name === 'friction cones').visible;"
        )
        == "legendonly"
    )
    shot = tmp_path / "shot.png"
    driver.save_screenshot(str(shot))
    img = _png(shot)
    assert img.std() > 20 and len(np.unique(img.reshape(-1, 3), axis=0)) > 500  # not blank
    # hide everything but the object: its colour must still fill a good part of the picture
    driver.execute_script(
        "const gd = document.querySelector('.js-plotly-plot');"
        "const idx = gd.data.map((t, i) => i).filter(i => gd.data[i].name !== 'object');"
        "Plotly.restyle(gd, {visible: false}, idx);"
    )
    driver.save_screenshot(str(shot))
    assert _bluish(_png(shot)) > 0.05
    # and the toggle buttons exist
    assert (
        driver.execute_script(
            "return Array.from(document.querySelectorAll('.updatemenu-button')).length"
        )
        == 4
    )


def test_report_pages_in_browser(driver, tmp_path, capsys):
    from graspforce.study import StudyGrid, run_study

    syn = "graspforce.study.synthetic"
    grid = StudyGrid.build(n_magnitudes=3, directions=[1, 6], scenarios=syn)
    run_study(grid, tmp_path, progress=False)
    assert main(["report", str(tmp_path), "--html"]) == 0
    page = tmp_path / "report.html"
    assert open_page(driver, page) == []
    n_plots = driver.execute_script("return document.querySelectorAll('.js-plotly-plot').length")
    assert n_plots == 3
    assert driver.execute_script("return document.querySelectorAll('table').length") >= 5
    assert "<img" not in Path(page).read_text()  # every figure is the interactive one

    out = tmp_path / "rob"
    code = main(["robustness", "tip", "--method", "socp", "--samples", "40", "--no-progress",
                 "--out", str(out), "--html"])  # fmt: skip
    assert code == 0
    assert open_page(driver, out / "robustness.html") == []
    assert driver.execute_script("return document.querySelectorAll('.js-plotly-plot').length") == 1

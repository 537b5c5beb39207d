"""The live views in a real JupyterLab, in headless Chromium: they show a picture and follow the sliders.

Needs a Chromium (Debian: ``apt-get install chromium``, which .ci/run does). Screenshots go to
tests/_artifacts/browser/ (kept by CI, ignored by git).
"""

import os
import shutil
import time
from pathlib import Path

import pytest

from labdriver import (
    JupyterLab,
    chromium,
    element_pixels,
    errors_in_outputs,
    find_chromium,
    n_colours,
    open_notebook,
    run_all_cells,
    wait_until,
)

ROOT = Path(__file__).resolve().parents[1]
ARTIFACTS = ROOT / "tests" / "_artifacts" / "browser"

if find_chromium() is None:
    if os.environ.get("CI"):
        raise RuntimeError("CI must have Chromium for the browser tests: .ci/run installs Debian's chromium")
    pytest.skip("no Chromium on this machine (Debian: apt-get install chromium)", allow_module_level=True)

pytestmark = pytest.mark.browser


@pytest.fixture(scope="module")
def lab(tmp_path_factory):
    from tpskin.edition import make_student_edition

    root = tmp_path_factory.mktemp("lab")
    make_student_edition(ROOT / "notebooks", root)  # what a student opens
    with JupyterLab(root) as server:
        yield server


@pytest.fixture(scope="module")
def browser():
    with chromium() as b:
        yield b


def _live_views(page):
    return page.locator(".jp-OutputArea-output iframe")


def test_start_here_live_view_shows_the_cube_and_follows_the_slider(lab, browser):
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    page = browser.new_page(viewport={"width": 1280, "height": 1000})
    try:
        open_notebook(page, lab, "00-start-here.ipynb")
        run_all_cells(page, timeout=300)
        assert not errors_in_outputs(page), errors_in_outputs(page)
        views = _live_views(page)
        wait_until(lambda: views.count() >= 3, 60, what="three live views (tetrahedron, cube, slider)")
        # every live view shows a picture, not a blank frame
        for k in range(views.count()):
            view = views.nth(k)
            view.scroll_into_view_if_needed()
            image = wait_until(lambda v=view: (lambda im: im if n_colours(im) > 20 else None)(element_pixels(v)),
                               60, what=f"live view {k} to show a picture")
            assert image.shape[0] > 100 and image.shape[1] > 100
        page.screenshot(path=str(ARTIFACTS / "00-start-here-live.png"), full_page=True)

        # the slider moves the cube in the last view
        last = views.nth(views.count() - 1)
        last.scroll_into_view_if_needed()
        time.sleep(1.0)
        before = element_pixels(last)
        slider = page.locator(".widget-slider [role=slider]").last
        slider.focus()
        for _ in range(30):
            page.keyboard.press("ArrowRight")
        changed = wait_until(lambda: (lambda im: im if (im.shape != before.shape or (im != before).any()) else None)(
            element_pixels(last)), 30, what="the picture to change after moving the slider")
        page.screenshot(path=str(ARTIFACTS / "00-start-here-slider.png"))
        value = page.locator(".widget-slider .widget-readout").last.inner_text()
        assert float(value) > 1.0
        assert (changed != before).mean() > 0.005, "the picture barely changed"
        assert not errors_in_outputs(page), errors_in_outputs(page)
    finally:
        page.close()
    log = (Path(lab.log_path)).read_text()
    assert "Segmentation fault" not in log and "KernelRestarter: restarting kernel" not in log, log[-3000:]
    shutil.copy(lab.log_path, ARTIFACTS / "jupyterlab.log")

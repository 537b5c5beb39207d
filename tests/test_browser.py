"""The live views in a real JupyterLab, in headless Chromium: every notebook runs, every view shows a picture,
and a slider moves its view; the final picture after the slider stops is the final value's.

The time from the last key press on the slider to the first picture the browser shows of the final
value is printed for each notebook (``release -> final picture``, the median and the largest of
`RELEASES` releases on its first view, one release on each other view, with the kernel's own time for
that picture; run with ``-s`` to see it)
and appended to tests/_artifacts/browser/release-times.txt; it is never asserted (CI machines are noisy).

Needs a Chromium (Debian: ``apt-get install chromium``, which .ci/run does). Screenshots go to
tests/_artifacts/browser/ (kept by CI, ignored by git). One JupyterLab and one Chromium serve the whole
module (tests/conftest.py's ``lab`` and ``browser``); a notebook run in JupyterLab by one test is handed on,
Run All done and its kernel running, to the later tests of the same notebook (`GOES_ON`), not run again.
"""

import json
import os
import time
from pathlib import Path
from urllib.parse import urlsplit

import nbformat
import numpy as np
import pytest
from labdriver import (
    ScreenChanges,
    cell_texts,
    close_notebook_page,
    element_pixels,
    errors_in_outputs,
    find_chromium,
    kernel_output,
    n_colours,
    open_notebook,
    run_all_cells,
    student_edition_problems,
    views_in_own_process,
    wait_until,
)

from tpskin.edition import notebook_paths

ROOT = Path(__file__).resolve().parents[1]
ARTIFACTS = ROOT / "tests" / "_artifacts" / "browser"
NOTEBOOKS = [p.name for p in notebook_paths(ROOT / "notebooks")]

if find_chromium() is None:
    if os.environ.get("CI"):
        raise RuntimeError(
            "CI must have Chromium for the browser tests: .ci/run installs Debian's chromium"
        )
    pytest.skip(
        "no Chromium on this machine (Debian: apt-get install chromium)", allow_module_level=True
    )

# "alone": ./workbook test runs these after the rest, with the machine to themselves (they time views)
pytestmark = [pytest.mark.browser, pytest.mark.alone]


VIEWPORT = {"width": 1280, "height": 1000}
# Notebooks that more than one test drives after Run All (a Run All is 10-40 s): the first test to run
# one hands its page on, kernel running, to the next (`_run_notebook`); the last closes it. 06, 07, 08,
# 09 and 11 are played to their end (`test_a_play_control_plays_the_animation_to_its_last_time`), 10's
# brush paints with the mouse, 11's sliders run a redefined pose_character, in that order (the file's).
BRUSH_NOTEBOOK = "10-beyond-skinning.ipynb"
TP_NOTEBOOK = "11-tp-animate-the-character.ipynb"
GOES_ON = {
    "test_notebook_runs_live_and_its_first_slider_moves_its_view": {
        "06-smooth-skinning.ipynb",
        "07-collapsing-elbow.ipynb",
        "08-fixing-the-elbow.ipynb",
        "09-character-animation.ipynb",
        BRUSH_NOTEBOOK,
        TP_NOTEBOOK,
    },
    "test_a_play_control_plays_the_animation_to_its_last_time": {TP_NOTEBOOK},
}


@pytest.fixture(scope="module")
def pages(lab):
    """{notebook: its page after Run All, handed on by the test that ran it}; closed at the end."""
    handed = {}
    yield handed
    for page in handed.values():
        close_notebook_page(page, lab)


def _new_page(browser):
    page = browser.new_page(viewport=VIEWPORT)
    page.add_init_script(PICTURE_CLOCK)
    return page


def _run_notebook(browser, lab, pages, notebook):
    """A page of ``notebook`` after Run All, and whether it was handed on: the page an earlier test of
    the notebook left (its kernel still running, its widgets as that test left them), else a new page
    on which the notebook is opened and run."""
    page = pages.pop(notebook, None)
    if page is not None:
        page.bring_to_front()
        return page, True
    page = _new_page(browser)
    try:
        open_notebook(page, lab, notebook)
        run_all_cells(page, timeout=600)
    except BaseException:
        close_notebook_page(page, lab)
        raise
    return page, False


def _done(request, pages, lab, notebook, page, passed):
    """The end of a test: a passing test hands its page on to the next test of its notebook
    (`GOES_ON`); otherwise the page is closed and its kernel stopped."""
    if passed and notebook in GOES_ON.get(request.function.__name__, ()):
        pages[notebook] = page
    else:
        close_notebook_page(page, lab)


# In every frame (the views' iframes too): when each picture arrived, and, in the notebook, each key press;
# the last picture's pixels on request (as PNG).
PICTURE_CLOCK = r"""
(() => {
  const now = () => performance.timeOrigin + performance.now();
  window.__tpskinPictures = [];
  window.__tpskinKeys = [];
  let last = null;
  document.addEventListener('keydown', () => window.__tpskinKeys.push(now()), true);
  document.addEventListener('load', (e) => {
    const img = e.target;
    if (img instanceof HTMLImageElement && img.naturalWidth >= 100) {
      requestAnimationFrame(() => { last = img; window.__tpskinPictures.push(now()); });
    }
  }, true);
  window.__tpskinLastPicture = () => {
    if (!last) return null;
    const canvas = document.createElement('canvas');
    canvas.width = last.naturalWidth;
    canvas.height = last.naturalHeight;
    canvas.getContext('2d').drawImage(last, 0, 0);
    return canvas.toDataURL('image/png');
  };
})();
"""

# Notebooks that play an animation with a Play control: each is played to its end in the browser. A
# name from NOTEBOOKS is run as it is; PLAYBACK_NOTEBOOK is written by the test (the kit's character).
PLAYBACK_NOTEBOOK = "playback-character.ipynb"
PLAYBACK = [
    PLAYBACK_NOTEBOOK,
    "06-smooth-skinning.ipynb",
    "07-collapsing-elbow.ipynb",
    "08-fixing-the-elbow.ipynb",
    "09-character-animation.ipynb",
    "11-tp-animate-the-character.ipynb",
]
# What a Play shows is counted here by the pictures loaded into its view, with no screencast: the CDP
# screencast that counts changes on screen makes Chromium copy and encode its every frame, and on these
# 2 cores that starves the view (the Play test of the kit's character, 09 and 11, four runs alternating,
# 2026-12-25: 25.7-29.2 pictures loaded a second without it, 4.1-24.1 with it at the page's size,
# 10.9-29.8 at a quarter of it). The first test's half-length Play counts changes on screen, at a
# quarter of the page's size, and says so.
SCREENCAST_SCALE = 0.25
# The last picture is told from one this long before the clip's end (s); a clip that holds its last
# pose (the elbow bend of 07 and 08, over its last half second) needs more
PLAY_REFERENCE_BEFORE = {"07-collapsing-elbow.ipynb": 0.75, "08-fixing-the-elbow.ipynb": 0.75}
PLAYBACK_CELL = """\
import tpskin
from tpskin import assets, viewer

print("tpskin from", tpskin.__file__)
character = assets.character()
clip = character.clips["walk"]
fig = viewer.Figure(title="walk")
fig.add_mesh(character.mesh, name="body", edges=False)
viewer.interact(
    fig,
    lambda t: character.pose(t, clip="walk", method="lbs"),
    t=(0.0, clip.duration, 0.0, 0.01),
    play="t",
    fps=30,
)
"""

# Run in the kernel: the played view's final picture rendered again off the record (nothing sent to the
# browser), at the Play slider's end and a little before it; the view's own state is put back. The
# played view is the interactive whose clock the Play's button started (a notebook may hold several).
REFERENCE_PICTURES = """\
import base64, io
import numpy as np
import tpskin.viewer.sliders as _s
from PIL import Image as _Image
from vtkmodules.util.numpy_support import vtk_to_numpy as _v2n
from vtkmodules.vtkRenderingCore import vtkWindowToImageFilter as _W2I

def _picture_at(inter, values):
    \"\"\"The view drawn off the record (nothing sent to the browser) for ``values``: a PNG, base64.\"\"\"
    rw = inter.figure.plotter.render_window
    result = inter.callback(**values)
    layers = result if isinstance(result, dict) else {inter.target: result}
    for layer, points in layers.items():
        points = points.get("points") if isinstance(points, dict) else points
        if points is not None:
            inter.figure.update(layer, points, render=False)
    rw.Render()
    w2i = _W2I()
    w2i.SetInput(rw)
    w2i.ReadFrontBufferOff()
    w2i.ShouldRerenderOff()
    w2i.Update()
    image = w2i.GetOutput()
    w, h, _ = image.GetDimensions()
    pixels = _v2n(image.GetPointData().GetScalars()).reshape(h, w, -1)[::-1, :, :3]
    buffer = io.BytesIO()
    _Image.fromarray(np.ascontiguousarray(pixels)).save(buffer, format="PNG")
    return base64.b64encode(buffer.getvalue()).decode()

def _reference_pictures(before, inter):
    name = next(k for k, slider in inter.sliders.items() if slider is inter.clock.slider)
    end = inter.clock.slider.max
    # the view is left at its end
    return {key: _picture_at(inter, {**inter.values, name: value})
            for key, value in (("before", end - before), ("end", end))}
"""


def _picture(view, min_colours=20):
    image = element_pixels(view)
    return image if n_colours(image) >= min_colours else None


def _changed(view, before):
    image = element_pixels(view)
    if image.shape != before.shape:
        return image
    return image if (image != before).mean() > 0.002 else None


def _release_to_final_picture(page, output, what):
    """Move the output's first slider with the keyboard, then wait for the final value's picture.

    Checks that the kernel drew the value the slider reads, and that the view showed a picture after
    the kernel sent it. Returns (last key -> that picture, last key -> kernel sent it, the kernel's
    report of that draw), in ms (0 or less: the final value's picture was there before the last
    key's message, e.g. an integer slider at its end).
    """
    slider = output.locator(".widget-slider [role=slider]").first
    readout = output.locator(".widget-slider .widget-readout").first
    start = readout.inner_text()
    low, now, high = (
        float(slider.get_attribute(f"aria-value{key}")) for key in ("min", "now", "max")
    )
    slider.focus()
    # five steps towards the farther end: never up against it, so the last key moves the slider
    key = "ArrowRight" if high - now >= now - low else "ArrowLeft"
    for _ in range(5):
        page.keyboard.press(key)
    assert readout.inner_text() != start, f"the slider of {what} did not move"
    released = page.evaluate("() => Math.max(...window.__tpskinKeys)")
    return _final_picture(page, output, float(readout.inner_text()), released, what)


RELEASES = 3  # slider releases timed on a notebook's first view (one figure on a shared machine is
# mostly its load); its other views: one each (that their sliders work, and a figure; 2 s a release)


def _releases(page, output, what, n=RELEASES):
    """`_release_to_final_picture` ``n`` times, as a student drags, lets go and looks, and drags on.

    Between two, the view's anti-aliased picture (drawn half a second after the last move) has come.
    """
    samples = []
    for k in range(n):
        if k:
            time.sleep(0.8)
        samples.append(_release_to_final_picture(page, output, what))
    return samples


def _final_picture(page, output, final, released, what):
    """Wait until the kernel drew ``final`` and the view showed that picture.

    Returns (shown - released, sent - released, the draw's entry of `draw_report`), times in ms.
    """
    view = output.locator("iframe").first

    def final_drawn():  # the kernel has drawn the sliders' final values, and sent that picture
        report = json.loads(
            kernel_output(
                page, "import json, tpskin.viewer.sliders as s; print(json.dumps(s.draw_report()))"
            )
        )
        newest = report[0] if report else None
        if newest and newest["values"] == newest["sliders"]:
            if any(  # of the value the slider reads
                isinstance(v, (int, float)) and abs(v - final) <= 1e-2 * max(1.0, abs(final))
                for v in newest["values"].values()
            ):
                return newest
        return None

    drawn = wait_until(
        final_drawn, 30, what=f"the kernel of {what} to draw the final value {final}"
    )
    frame = view.element_handle().content_frame()
    sent = 1e3 * drawn["at"]
    shown = wait_until(
        lambda: next(
            (t for t in frame.evaluate("() => window.__tpskinPictures") if t >= sent), None
        ),
        30,
        what=f"{what} to show the final value's picture",
    )
    return shown - released, sent - released, drawn


def _timing(samples):
    """One view's figures from (shown, sent, draw report) samples: the median and the largest time
    from the last key to the picture shown; medians of when the kernel sent it and of its own work."""
    shown, sent, callback, draw = (
        np.median(column)
        for column in zip(
            *((a, b, d["callback_ms"], d["draw_ms"]) for a, b, d in samples), strict=True
        )
    )
    largest = f"max {max(a for a, _, _ in samples):.0f}; " if len(samples) > 1 else ""
    return (
        f"{shown:.0f} ({largest}kernel sent it at {sent:.0f}; callback {callback:.0f}, "
        f"draw {draw:.0f})"
    )


def _play_then_pause(page, output, what):
    """Play the output's Play control from its start for half its length, pause it; how it kept up (text).

    The Play runs in the animation's own time (its slider's range in seconds, over its speed): half of
    it, so that it pauses somewhere in the middle.
    """
    frame = output.locator("iframe").first.element_handle().content_frame()
    readout = output.locator(".widget-slider .widget-readout").first
    output.scroll_into_view_if_needed()  # an iframe out of sight shows no new pictures
    # which interactive is this output's? the one whose clock its Play button starts (a notebook may
    # hold several Plays): count each clock's starts, press the button, find the clock that started
    # (it may be over already: a short Play ends before a loaded kernel answers), stop it there
    kernel_output(
        page,
        "import tpskin.viewer.sliders as s\n"
        "_starts = {id(i.clock): i.clock.starts for i in s._INTERACTIVES if i.play is not None}",
    )
    output.locator(".widget-play button").first.click()
    started = (
        "import tpskin.viewer.sliders as s\n"
        "_r = [i.clock for i in s._INTERACTIVES if i.play is not None\n"
        "      and i.clock.starts > _starts.get(id(i.clock), 0)]\n"
        "if _r: c = _r[0]; c.play.playing = False\n"
        "print(bool(_r))"
    )
    wait_until(
        lambda: kernel_output(page, started).strip() == "True",
        20,
        interval=0.05,
        what=f"{what}: its Play to start",
    )
    clock = "import tpskin.viewer.sliders as s"
    wait_until(
        lambda: kernel_output(page, "print(c.running)").strip() == "False",
        10,
        interval=0.05,
        what=f"{what}: its Play to stop",
    )
    seconds = 0.5 * float(
        kernel_output(
            page,
            clock
            + "; c.slider.value = c.slider.min; print((c.slider.max - c.slider.min) / c.speed)",
        )
    )
    time.sleep(0.5)
    n_before = frame.evaluate("() => window.__tpskinPictures.length")
    first = readout.inner_text()
    play = clock + "; c.play.playing = {}"
    screen = ScreenChanges(page, output.locator("iframe").first, scale=SCREENCAST_SCALE)
    screen.start()
    played = time.time() * 1e3
    kernel_output(page, play.format(True))  # as its button does
    # (not time.sleep: Playwright handles the screencast's frames, and acknowledges them, only while
    # it is called)
    page.wait_for_timeout(1e3 * seconds)
    paused = time.time() * 1e3
    kernel_output(page, play.format(False))
    time.sleep(0.3)  # the picture of the pause
    changes = [t for t in screen.stop() if played <= t <= paused]
    screen.close()

    seen = [None]

    def settled():  # the kernel echoes the Play's last step to the slider
        text = readout.inner_text()
        same, seen[0] = text == seen[0], text
        return text if same else None

    final = float(wait_until(settled, 10, interval=0.3, what=f"{what}'s slider to settle"))
    assert readout.inner_text() != first, f"{what} did not move its slider"
    pictures = [
        t for t in frame.evaluate("() => window.__tpskinPictures")[n_before:] if t <= paused
    ]
    shown, sent, drawn = _final_picture(page, output, final, paused, what)
    span = (paused - played) / 1e3  # from the play's message to the pause's
    return (
        f"Play, screencast on at {SCREENCAST_SCALE:g} of the page: {len(pictures) / span:.1f} "
        f"pictures/s loaded into the view, {len(changes) / span:.1f} changes/s on screen, "
        "pause -> final picture "
        f"{_timing([(shown, sent, drawn)])} ms"
    )


@pytest.mark.parametrize("notebook", NOTEBOOKS)
def test_notebook_runs_live_and_its_first_slider_moves_its_view(
    lab, browser, pages, request, notebook
):
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    stem = notebook.removesuffix(".ipynb")
    page, _ = _run_notebook(browser, lab, pages, notebook)
    passed = False
    try:
        assert not errors_in_outputs(page), errors_in_outputs(page)
        # the student edition ran to the end: every check says "not done yet", no cell failed
        # (tests/test_notebooks.py leaves this run to here where Chromium is)
        cells = cell_texts(page)
        edition = nbformat.read(lab.root / notebook, as_version=4)
        assert [source for source, _, _ in cells] == [
            c.source for c in edition.cells if c.cell_type == "code"
        ], "JupyterLab's cells are not the student edition's"
        problems = student_edition_problems(cells)
        assert not problems, "\n".join(problems)
        error_outputs = page.locator(
            ".jp-OutputArea-output[data-mime-type='application/vnd.jupyter.error']"
        )
        assert error_outputs.count() == 0, error_outputs.all_inner_texts()[:2]
        views = page.locator(".jp-OutputArea-output iframe")
        assert views.count() >= 1, f"{notebook} shows no live view"
        for k in range(views.count()):
            view = views.nth(k)
            view.scroll_into_view_if_needed()
            wait_until(
                lambda v=view: _picture(v),
                60,
                what=f"live view {k} of {notebook} to show a picture",
            )
        page.screenshot(path=str(ARTIFACTS / f"{stem}-end.png"))
        # JupyterLab at localhost (as a student opens it), the views' pages at 127.0.0.1: another site, so
        # the views have a renderer process of their own, not a share of JupyterLab's main thread
        assert views_in_own_process(page) >= 1, (
            f"{notebook}: its live views share JupyterLab's renderer process (at "
            f"{urlsplit(views.first.get_attribute('src')).netloc}, JupyterLab at {urlsplit(page.url).netloc})"
        )

        # the first output that holds both sliders and a view: move the slider, the view must change
        outputs = page.locator(".jp-OutputArea-output:has(iframe):has(.widget-slider)")
        if outputs.count() == 0:
            pytest.fail(f"{notebook} has no live view with a slider")
        output = outputs.first
        output.scroll_into_view_if_needed()
        view = output.locator("iframe").first
        time.sleep(1.0)
        before = wait_until(lambda: _picture(view), 30, what="the slider's view to show a picture")
        output.screenshot(path=str(ARTIFACTS / f"{stem}-slider-before.png"))
        timings = [_releases(page, output, f"{notebook}, view 0")]
        wait_until(
            lambda: _changed(view, before), 30, what=f"the view of {notebook} to follow its slider"
        )
        output.screenshot(path=str(ARTIFACTS / f"{stem}-slider-after.png"))
        for k in range(1, outputs.count()):  # every other live view's first slider: timed too
            other = outputs.nth(k)
            other.scroll_into_view_if_needed()
            timings.append(_releases(page, other, f"{notebook}, view {k}", n=1))
        line = (
            f"{stem}: release -> final picture (ms; the first view: median of {RELEASES}, the others: "
            "one release), per live view with sliders: "
            + ", ".join(_timing(samples) for samples in timings)
        )
        players = page.locator(".jp-OutputArea-output:has(iframe):has(.widget-play)")
        if players.count():  # its first Play for half its length, pause: no backlog after it
            line += "; " + _play_then_pause(page, players.first, f"{notebook}, Play")
        line += f"; load average {os.getloadavg()[0]:.1f}"
        _report(line)
        assert not errors_in_outputs(page), errors_in_outputs(page)
        # JupyterLab 4.6 delivered the slider's messages on a kernel side thread; every update ran on
        # the main thread (rendering VTK on the side thread is what crashes kernels)
        report = json.loads(
            kernel_output(
                page, "import json, tpskin.viewer as v; print(json.dumps(v.thread_report()))"
            )
        )
        assert sum(report["arrived"].values()) >= 1, report
        assert set(report["updated"]) == {"MainThread"}, report
        if notebook == NOTEBOOKS[0]:
            assert "subshell" in report["arrived"], (
                f"messages did not come on a side thread: {report}"
            )
        passed = True
    finally:
        _done(request, pages, lab, notebook, page, passed)


def _report(line):
    """Print a measured line and keep it in the artifacts' ``release-times.txt`` (never asserted)."""
    print(line)
    with open(ARTIFACTS / "release-times.txt", "a") as f:
        f.write(line + "\n")


def _last_picture(frame):
    """The last picture a view's frame showed, as an (h, w, 3) array."""
    return _png(frame.evaluate("() => window.__tpskinLastPicture()").split(",", 1)[1])


def _distances(picture, *others):
    """The mean absolute pixel difference of ``picture`` to each of ``others`` (base64 PNGs)."""
    found = []
    for other in map(_png, others):
        assert picture.shape == other.shape, (picture.shape, other.shape)
        found.append(np.abs(picture.astype(int) - other).mean())
    return found


def _png(data):
    import base64
    import io

    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(base64.b64decode(data))).convert("RGB"))


@pytest.mark.parametrize("notebook", PLAYBACK)
def test_a_play_control_plays_the_animation_to_its_last_time(
    lab, browser, pages, request, notebook
):
    """Press play: the view shows new pictures while the kernel's clock runs, and the last is the end's.

    Prints the new pictures per second loaded into the view while playing (never asserted), with
    nothing else watching: no screencast (`SCREENCAST_SCALE`), and the kernel asked nothing until the
    clip's length has passed.
    """
    import nbformat

    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    if notebook == PLAYBACK_NOTEBOOK:
        nb = nbformat.v4.new_notebook()
        nb.cells = [nbformat.v4.new_code_cell(PLAYBACK_CELL)]
        nb.metadata["kernelspec"] = {
            "name": "python3",
            "display_name": "Python 3",
            "language": "python",
        }
        nbformat.write(nb, lab.root / notebook)
    stem = notebook.removesuffix(".ipynb")
    page, handed = _run_notebook(browser, lab, pages, notebook)
    passed = False
    try:
        assert not errors_in_outputs(page), errors_in_outputs(page)
        if handed:  # every Play's time back at its start, where Run All leaves it
            kernel_output(
                page,
                "import tpskin.viewer.sliders as _s\n"
                "for _i in _s._INTERACTIVES:\n"
                "    if _i.play is not None:\n"
                "        _i.clock.slider.value = _i.clock.slider.min",
            )
        output = page.locator(".jp-OutputArea-output:has(iframe):has(.widget-play)").first
        output.scroll_into_view_if_needed()
        view = output.locator("iframe").first
        wait_until(
            lambda: _picture(view), 60, what=f"the played view of {notebook} to show a picture"
        )
        time.sleep(1.0)  # the first anti-aliased picture has come
        frame = view.element_handle().content_frame()
        kernel_output(page, REFERENCE_PICTURES)
        kernel_output(  # every Play's frames so far: which one the button starts is seen after
            page,
            "import tpskin.viewer.sliders as _s\n"
            "_frames = {id(i): i.clock.frames for i in _s._INTERACTIVES if i.play is not None}\n"
            "_starts = {id(i): i.clock.starts for i in _s._INTERACTIVES if i.play is not None}",
        )
        pictures_before = frame.evaluate("() => window.__tpskinPictures.length")
        pressed = time.time() * 1e3
        output.locator(".widget-play button").first.click()  # play
        started = (
            "_i = next((i for i in _s._INTERACTIVES if i.play is not None\n"
            "           and i.clock.starts > _starts.get(id(i), 0)), None)\n"
            "if _i is not None: _c = _i.clock\n"
            "print(_i is not None)"
        )
        wait_until(
            lambda: kernel_output(page, started).strip() == "True",
            10,
            interval=0.05,
            what=f"{notebook}'s Play to start",
        )
        fps, frames_before, length = json.loads(
            kernel_output(
                page,
                "import json; print(json.dumps([1 / _c.dt, _frames[id(_i)],"
                " (_c.slider.max - _c.slider.min) / _c.speed]))",
            )
        )
        page.wait_for_timeout(1e3 * length)  # the clip's length, the kernel left alone
        wait_until(
            lambda: kernel_output(page, "print(_c.running)").strip() == "False",
            120,
            interval=0.1,
            what=f"{notebook}'s Play to reach its end",
        )
        ended = time.time() * 1e3
        time.sleep(0.3)  # the end's picture
        report = json.loads(kernel_output(page, "import json; print(json.dumps(_s.draw_report()))"))
        n_frames = json.loads(kernel_output(page, "print(_c.frames)")) - frames_before
        end = json.loads(kernel_output(page, "print(json.dumps(_c.slider.max))"))
        newest = report[0]
        assert newest["values"] == newest["sliders"], report[:1]
        assert end in newest["values"].values(), (
            f"the last frame drawn was {newest['values']}, not t={end}"
        )
        drawn_at = 1e3 * newest["at"]
        shown, _, _ = _final_picture(page, output, end, drawn_at, f"{notebook}, Play")
        times = frame.evaluate("() => window.__tpskinPictures")[pictures_before:]
        first = min(times)
        playing = [t for t in times if t <= drawn_at + shown]
        rate = (len(playing) - 1) / ((max(playing) - first) / 1e3) if len(playing) > 1 else 0.0
        assert len(playing) >= 5, f"{notebook}: only {len(playing)} pictures while playing"
        time.sleep(1.0)  # the anti-aliased picture of the end
        output.screenshot(path=str(ARTIFACTS / f"{stem}-played.png"))
        before = PLAY_REFERENCE_BEFORE.get(notebook, 0.25)
        refs = json.loads(
            kernel_output(
                page, f"import json; print(json.dumps(_reference_pictures({before}, _i)))"
            )
        )
        d_end, d_before = _distances(_last_picture(frame), refs["end"], refs["before"])
        assert d_end < 0.5 * d_before, (
            f"{notebook}: the last picture is not the end's (mean difference {d_end:.2f} to the end, "
            f"{d_before:.2f} to {before} s before it)"
        )
        line = (
            f"{stem}: Play at {fps:.0f} frames/s: {rate:.1f} pictures/s loaded into the view "
            f"({len(playing)} pictures; no screencast; "
            f"the kernel drew {n_frames} frames in {(ended - pressed) / 1e3:.1f} s "
            f"from the click), the end drawn -> on screen {shown:.0f} ms; "
            f"load average {os.getloadavg()[0]:.1f}"
        )
        _report(line)
        passed = True
    finally:
        _done(request, pages, lab, notebook, page, passed)


# A painter on an arm, written by the test: the mouse paints the forearm's weight (`Figure.on_pick`), the
# arm bends with the painted weights, an undo toggle takes the stroke back.
PAINTING_NOTEBOOK = "painting-arm.ipynb"
PAINTING_CELL = """\
import ipywidgets as widgets
import numpy as np
import tpskin
from tpskin import viewer

print("tpskin from", tpskin.__file__)
arm = tpskin.assets.arm(n_around=24, n_rings=49, radius=0.2)
skeleton = tpskin.Skeleton.from_joints(["upper_arm", "forearm"], [-1, 0], [[0, 0, 0], [1, 0, 0]],
                                       tips={"forearm": [2, 0, 0]})
start = tpskin.inverse_distance_weights(arm.vertices, skeleton.bone_segments(), power=1)
painter = tpskin.WeightPainter(arm.vertices, arm.faces, start, bone_names=skeleton.names)
state = {"undo": False}


def transforms(bend):
    turn = tpskin.rotation_matrix([0, -1, 0], np.radians(bend))
    return skeleton.skinning_transforms(np.stack([np.eye(3), turn]))


def posed(bend=30.0):
    return tpskin.linear_blend_skinning(arm.vertices, painter.weights, transforms(bend))


def draw(bend=30.0, undo=False):
    if undo != state["undo"]:
        painter.undo()
        state["undo"] = undo
    return {"arm": {"points": posed(bend), "scalars": painter.weights[:, 1]}}


fig = viewer.Figure(window_size=(700, 420), title="painting the forearm")
fig.add_mesh(posed(), arm.faces, name="arm", scalars=start[:, 1], clim=(0, 1), edges=False,
             shading="smooth")
fig.set_view("xz")
view = viewer.interact(fig, draw, frame_motion=False, bend=(0.0, 90.0, 30.0, 1.0),
                       undo=widgets.ToggleButton(value=False, description="undo"))


def paint(pick):
    painter.paint(list(pick.vertices), "forearm", radius=0.25, strength=0.6, join=not pick.start)
    view.update()


mouse = fig.on_pick(paint, layers="arm")
print(mouse.message)
view
"""

# Run in the kernel, with FIG (the figure) and POINTS (the arm as drawn) filled in: where the front of the
# arm's forearm is on screen now, in the view's pixels from its top-left corner, for x from 1.15 to 1.85
# along the bone; the vertices on that line; the camera.
SCREEN_POINTS = """\
import json
_ren = FIG.plotter.renderer
_w, _h = FIG.plotter.render_window.GetSize()
_front = np.flatnonzero((np.abs(arm.vertices[:, 2]) < 1e-9) & (arm.vertices[:, 1] < 0))
_line = _front[np.argsort(arm.vertices[_front, 0])]
_line = _line[(arm.vertices[_line, 0] > 1.15) & (arm.vertices[_line, 0] < 1.85)]
_p = POINTS
_screen = []
for _v in (_line[0], _line[-1]):
    _ren.SetWorldPoint(*_p[_v], 1.0)
    _ren.WorldToDisplay()
    _x, _y, _ = _ren.GetDisplayPoint()
    _screen.append([_x, _h - _y])
print(json.dumps({"size": [_w, _h], "ends": _screen, "line": _line.tolist(),
                  "camera": [list(c) for c in FIG.plotter.camera_position]}))
"""


def _drag_along_the_forearm(page, view, figure, points, steps=30):
    """Drag the mouse in ``view`` along the front of the forearm; what `SCREEN_POINTS` said before it."""
    code = SCREEN_POINTS.replace("FIG", figure).replace("POINTS", points)
    where = json.loads(kernel_output(page, code))
    box = view.bounding_box()
    scale = (box["width"] / where["size"][0], box["height"] / where["size"][1])
    assert 0.9 < scale[0] < 1.1 and 0.9 < scale[1] < 1.1, (box, where["size"])
    (x0, y0), (x1, y1) = (
        (box["x"] + scale[0] * x, box["y"] + scale[1] * y) for x, y in where["ends"]
    )
    page.mouse.move(x0, y0)
    page.mouse.down()
    page.mouse.move(x1, y1, steps=steps)
    page.mouse.up()
    return where


def _run_and_find_the_view(page, lab, notebook, has, what):
    """Open ``notebook``, Run All without errors; the first output with a live view and ``has``, and the view."""
    open_notebook(page, lab, notebook)
    run_all_cells(page, timeout=600)
    return _find_the_view(page, has, what)


def _find_the_view(page, has, what):
    """After Run All, no errors; the first output with a live view and ``has``, and the view."""
    assert not errors_in_outputs(page), errors_in_outputs(page)
    output = page.locator(f".jp-OutputArea-output:has(iframe):has({has})").first
    output.scroll_into_view_if_needed()
    view = output.locator("iframe").first
    wait_until(lambda: _picture(view), 60, what=f"{what} to show a picture")
    return output, view


def test_dragging_the_mouse_on_a_live_view_paints_the_weights_and_undo_takes_the_stroke_back(
    lab, browser
):
    """A drag across the forearm in the browser: the kernel picks the vertices under the mouse, paints them,
    the arm's picture changes, the camera stays still; the undo toggle restores every weight.

    Prints the mouse positions picked, the callback calls they merged into, and the time from the mouse's
    release to the last painted picture (never asserted).
    """
    import nbformat

    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell(PAINTING_CELL)]
    nb.metadata["kernelspec"] = {
        "name": "python3",
        "display_name": "Python 3",
        "language": "python",
    }
    nbformat.write(nb, lab.root / PAINTING_NOTEBOOK)
    page = _new_page(browser)
    try:
        output, view = _run_and_find_the_view(
            page, lab, PAINTING_NOTEBOOK, ".widget-toggle-button", "the painting view"
        )
        text = page.locator(".jp-OutputArea-output").first.inner_text()
        assert str(ROOT / "tpskin") in text, f"the kernel imported another tpskin: {text}"
        assert "Mouse: click or drag on the arm" in text, text
        time.sleep(1.5)  # the anti-aliased picture, at the view's own size
        before = element_pixels(view)
        output.screenshot(path=str(ARTIFACTS / "painting-before.png"))
        frame = view.element_handle().content_frame()
        n_pictures = frame.evaluate("() => window.__tpskinPictures.length")
        where = _drag_along_the_forearm(page, view, "fig", "posed(view.values['bend'])")
        released = time.time() * 1e3

        report = (
            "import json; print(json.dumps([mouse.picks, mouse.calls, mouse.error, painter.n_undo, "
            "dict(mouse.threads), (mouse.last or {}).get('at')]))"
        )

        def painted():
            picks, calls, error, n_undo, threads, at = json.loads(kernel_output(page, report))
            assert error is None, error
            return (picks, calls, n_undo, threads, at) if calls and at else None

        wait_until(painted, 30, what="the kernel to paint the stroke")
        time.sleep(1.0)  # the drag's last positions
        picks, calls, n_undo, threads, at = painted()
        assert threads == {"MainThread": calls}, threads
        assert n_undo == 1, f"one stroke must be one undo step, got {n_undo}"
        after = json.loads(
            kernel_output(
                page,
                "print(json.dumps({'w': painter.weights[:, 1].tolist(), 'start': start[:, 1].tolist(),"
                " 'camera': [list(c) for c in fig.plotter.camera_position]}))",
            )
        )
        assert after["camera"] == where["camera"], "the stroke turned the camera"
        w, w0 = np.array(after["w"]), np.array(after["start"])
        line = where["line"]  # the front of the forearm, where the mouse went
        gain = w[line] - w0[line]
        assert np.all(gain > 0.05), (
            f"the forearm's weight along the drag went {w0[line]} -> {w[line]}"
        )
        arm_x = json.loads(kernel_output(page, "print(json.dumps(arm.vertices[:, 0].tolist()))"))
        far = np.array(arm_x) < 0.8  # more than the brush's radius from every point of the drag
        np.testing.assert_array_equal(w[far], w0[far])
        shown = wait_until(
            lambda: next(
                (
                    t
                    for t in frame.evaluate("() => window.__tpskinPictures")[n_pictures:]
                    if t >= 1e3 * at
                ),
                None,
            ),
            30,
            what="the view to show the painted arm",
        )
        painted_picture = wait_until(
            lambda: _changed(view, before), 30, what="the picture to change where the mouse painted"
        )
        output.screenshot(path=str(ARTIFACTS / "painting-after.png"))

        output.locator("button.widget-toggle-button").first.click()  # undo
        wait_until(
            lambda: (
                kernel_output(page, "print(np.array_equal(painter.weights, start))").strip()
                == "True"
            ),
            30,
            what="the undo to restore the weights",
        )
        time.sleep(1.5)  # its anti-aliased picture
        undone = element_pixels(view)
        output.screenshot(path=str(ARTIFACTS / "painting-undone.png"))
        d_painted = np.abs(painted_picture.astype(int) - before).mean()
        d_undone = np.abs(undone.astype(int) - before).mean()
        assert d_undone < 0.25 * d_painted, (
            f"after undo the picture is not the unpainted one ({d_undone:.2f} from it, the painted "
            f"one {d_painted:.2f})"
        )
        line = (
            f"painting: a 30-step drag picked {picks} positions, painted in {calls} callback calls "
            f"(one undo step); mouse release -> painted picture {shown - released:.0f} ms; "
            f"load average {os.getloadavg()[0]:.1f}"
        )
        _report(line)
        assert not errors_in_outputs(page), errors_in_outputs(page)
    finally:
        close_notebook_page(page, lab)


def test_notebook_09s_brush_paints_with_the_mouse_and_its_undo_toggle_takes_the_stroke_back(
    lab, browser, pages, request
):
    """Notebook 09 as a student runs it (Run All has painted the forearm onto the forearm): brush on
    "remove", a drag across the forearm of its painting view takes the forearm's weight away there with the
    sliders' brush, and the "undo" toggle takes the stroke back. (The page may be the one the slider
    test left: its sliders moved, in "look" mode, which paints nothing.)"""
    notebook = BRUSH_NOTEBOOK
    page, _ = _run_notebook(browser, lab, pages, notebook)
    passed = False
    try:
        output, view = _find_the_view(page, ".widget-toggle-buttons", "09's painting view")
        time.sleep(1.0)
        message = page.locator(".jp-OutputArea-output", has_text="Mouse:").first.inner_text()
        assert "Mouse: click or drag on the arm" in message, message
        state = (
            "import json; print(json.dumps({'w': painter.weights[:, 1].tolist(), 'n': painter.n_undo,"
            " 'error': mouse.error, 'calls': mouse.calls, 'mode': painting.values['mode']}))"
        )
        first = json.loads(kernel_output(page, state))
        output.locator(".widget-toggle-buttons button", has_text="remove").first.click()
        wait_until(
            lambda: json.loads(kernel_output(page, state))["mode"] == "remove",
            10,
            what="the brush to be on 'remove'",
        )
        where = _drag_along_the_forearm(page, view, "fig_paint", "painted_arm()[0]")

        def painted():
            now = json.loads(kernel_output(page, state))
            assert now["error"] is None, now["error"]
            return now if now["calls"] > first["calls"] else None

        wait_until(painted, 30, what="09's kernel to paint the stroke")
        time.sleep(1.0)
        after = painted()
        assert after["n"] == first["n"] + 1, "one stroke of the mouse must be one undo step"
        w0, w = np.array(first["w"]), np.array(after["w"])
        line = where["line"]
        # the forearm's weight taken away along the drag, from its first vertex on; in 09 the arm moves
        # as its weight is painted away, so the straight screen line leaves the forearm somewhere along
        # it (where depends on how fast the kernel paints): a good part of the line, not all of it
        dropped = w[line] < w0[line] - 0.1
        assert dropped[0] and dropped.mean() >= 0.5, (w0[line], w[line])
        # beyond the brush's radius from the drag's first vertex (x > 1.15): untouched
        far = json.loads(
            kernel_output(
                page,
                "print(json.dumps((along_x < 1.15 - painting.values['radius']).tolist()))",
            )
        )
        np.testing.assert_array_equal(w[far], w0[far])
        output.screenshot(path=str(ARTIFACTS / "09-painted-with-the-mouse.png"))
        output.locator("button.widget-toggle-button", has_text="undo").first.click()
        wait_until(
            lambda: json.loads(kernel_output(page, state))["w"] == first["w"],
            30,
            what="09's undo toggle to take the stroke back",
        )
        assert not errors_in_outputs(page), errors_in_outputs(page)
        passed = True
    finally:
        _done(request, pages, lab, notebook, page, passed)


# The TP's live view runs the student's functions: after Run All, a deliberately wrong pose_character (the
# right one squashed to 60 % of its height) is defined in the kernel, and a slider is dragged.
TP_WRONG = """\
import tpskin.exercises
_right = tpskin.exercises.get("pose_character").reference


def pose_character(vertices, weights, parents, bind_frames, rotations, method="lbs"):
    return _right(vertices, weights, parents, bind_frames, rotations, method) * [1.0, 1.0, 0.6]
"""


def _drag_by_keys(page, output, steps=60, every=0.01):
    """Hold a slider's arrow key as a drag does: ``steps`` moves ``every`` seconds apart (with the
    time a key press takes, some 30 moves a second: more than the 20 new pictures a second the view
    should keep up with).

    Returns (first and last key times in ms, the slider's final value).
    """
    slider = output.locator(".widget-slider [role=slider]").first
    readout = output.locator(".widget-slider .widget-readout").first
    low, now, high = (
        float(slider.get_attribute(f"aria-value{key}")) for key in ("min", "now", "max")
    )
    key = "ArrowRight" if high - now >= now - low else "ArrowLeft"
    slider.focus()
    first = time.time() * 1e3
    for _ in range(steps):
        page.keyboard.press(key)
        time.sleep(every)
    last = page.evaluate("() => Math.max(...window.__tpskinKeys)")
    return first, last, float(readout.inner_text().replace("\u2212", "-"))  # a minus sign


def test_the_tp_sliders_run_the_students_own_pose_character(lab, browser, pages, request):
    """Redefine pose_character in the TP's kernel, drag a slider: the view shows the new function's skin,
    not the reference's at the same pose. Prints the new pictures per second while dragging (never asserted).
    """
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    page, _ = _run_notebook(browser, lab, pages, TP_NOTEBOOK)
    passed = False
    try:
        output, view = _find_the_view(page, ".widget-toggle-buttons", "the TP's live view")
        output = page.locator(
            ".jp-OutputArea-output:has(iframe):has(.widget-slider):not(:has(.widget-play))"
        ).first
        view = output.locator("iframe").first
        time.sleep(1.0)
        kernel_output(page, REFERENCE_PICTURES)
        found = kernel_output(
            page,
            "_live = next(i for i in _s._INTERACTIVES if i.callback is posed)\n"
            "print(sorted(_live.sliders)[:3])",
        )
        assert "elbow_r" in found, found
        kernel_output(page, TP_WRONG)  # from now on the sliders should run this one
        frame = view.element_handle().content_frame()
        n_before = frame.evaluate("() => window.__tpskinPictures.length")
        first, last, final = _drag_by_keys(page, output)
        shown, _, drawn = _final_picture(page, output, final, last, "the TP's live view")
        stamps = frame.evaluate("() => window.__tpskinPictures")[n_before:]
        during = [t for t in stamps if first <= t <= last]
        rate = len(during) / ((last - first) / 1e3)
        time.sleep(1.5)  # the anti-aliased picture of the last pose
        output.screenshot(path=str(ARTIFACTS / "11-tp-redefined-pose-character.png"))
        shown_png = _last_picture(frame)
        pictures = json.loads(
            kernel_output(
                page,
                "import json\n"
                "_values = _live.values\n"
                "_wrong = pose_character\n"
                "pose_character = _right\n"
                "_r = _picture_at(_live, _values)\n"
                "pose_character = _wrong\n"
                "print(json.dumps({'reference': _r, 'wrong': _picture_at(_live, _values),"
                " 'values': _values}))",
            )
        )
        assert abs(pictures["values"]["shoulder_raise_r"] - final) < 1e-6, (
            pictures["values"],
            final,
        )
        d_wrong, d_reference = _distances(shown_png, pictures["wrong"], pictures["reference"])
        assert d_wrong < 0.5 * d_reference, (
            f"the view does not show the redefined pose_character (mean difference {d_wrong:.2f} to "
            f"it, {d_reference:.2f} to the reference at the same pose)"
        )
        _report(
            f"11-tp: dragging a slider ({(last - first) / 1e3:.1f} s of key presses): {rate:.1f} new "
            f"pictures/s in the browser, release -> final picture {shown:.0f} ms (callback "
            f"{drawn['callback_ms']:.0f} ms, draw {drawn['draw_ms']:.0f} ms); the redefined "
            f"pose_character is what the view shows ({d_wrong:.2f} from it, {d_reference:.2f} from "
            f"the reference); load average {os.getloadavg()[0]:.1f}"
        )
        assert not errors_in_outputs(page), errors_in_outputs(page)
        passed = True
    finally:
        _done(request, pages, lab, TP_NOTEBOOK, page, passed)

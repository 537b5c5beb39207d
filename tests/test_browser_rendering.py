"""Rendering in the browser (``TPSKIN_RENDERING=browser``) in a real JupyterLab, in headless Chromium.

The kernel's environment sets the mode as a course would (one variable); a small notebook shows an arm
with a slider that bends it. The view must be drawn by the browser (vtk.js in a WebGL ``<canvas>``, no
``<img>`` pictures), its pixels not empty; the slider and `Figure.update` (``Figure.render``) must change
it; and after the first scene the view's websocket must bring only the moved points: per update about
the bytes of one points array (float32), far below the first scene (points, triangles, the scene's
description), and the triangles never again.

Headless Chromium renders WebGL with SwiftShader (software): `browser` asks for it explicitly
(``--use-angle=swiftshader --enable-unsafe-swiftshader``: newer Chromiums refuse the software fallback
without the second). The bytes and the browser's time per update are printed (never asserted).
"""

import json
import os
import time

import nbformat
import numpy as np
import pytest
from labdriver import (
    JupyterLab,
    chromium,
    element_pixels,
    errors_in_outputs,
    find_chromium,
    kernel_output,
    n_colours,
    open_notebook,
    run_all_cells,
    wait_until,
)

if find_chromium() is None:
    if os.environ.get("CI"):
        raise RuntimeError("CI must have Chromium for the browser tests: .ci/run installs it")
    pytest.skip(
        "no Chromium on this machine (Debian: apt-get install chromium)", allow_module_level=True
    )

# "alone": ./workbook test runs these after the rest, with the machine to themselves (they time views)
pytestmark = [pytest.mark.browser, pytest.mark.alone]

#: Software WebGL in headless Chromium (SwiftShader through ANGLE).
WEBGL_FLAGS = ["--use-angle=swiftshader", "--enable-unsafe-swiftshader"]

NOTEBOOK = "browser-rendering.ipynb"
N_AROUND, N_RINGS = (
    64,
    200,
)  # 12 800 vertices, 25 472 triangles: the triangles weigh 2.6 x the points
CELL = f"""\
import numpy as np
import tpskin
from tpskin import viewer

print("tpskin from", tpskin.__file__, "rendering:", viewer.rendering())
arm = tpskin.assets.arm(n_around={N_AROUND}, n_rings={N_RINGS}, radius=0.2)
skeleton = tpskin.Skeleton.from_joints(["upper_arm", "forearm"], [-1, 0], [[0, 0, 0], [1, 0, 0]],
                                       tips={{"forearm": [2, 0, 0]}})
weights = tpskin.inverse_distance_weights(arm.vertices, skeleton.bone_segments(), power=2)


def bent(bend=10.0):
    turn = tpskin.rotation_matrix([0, -1, 0], np.radians(bend))
    transforms = skeleton.skinning_transforms(np.stack([np.eye(3), turn]))
    return tpskin.linear_blend_skinning(arm.vertices, weights, transforms)


fig = viewer.Figure(window_size=(480, 300), title="drawn by the browser")
fig.add_mesh(bent(), arm.faces, name="arm", edges=False)
fig.set_view("xz")
viewer.interact(fig, bent, frame_motion=False, bend=(0.0, 120.0, 10.0, 5.0))
"""


@pytest.fixture(scope="module")
def lab(tmp_path_factory):
    root = tmp_path_factory.mktemp("lab-browser-rendering")
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell(CELL)]
    nb.metadata["kernelspec"] = {
        "name": "python3",
        "display_name": "Python 3",
        "language": "python",
    }
    nbformat.write(nb, root / NOTEBOOK)
    with JupyterLab(root, env={"TPSKIN_RENDERING": "browser"}) as server:
        yield server
        log = server.log_path.read_text()
    assert "Segmentation fault" not in log and "restarting kernel" not in log, log[-3000:]


@pytest.fixture(scope="module")
def browser():
    """A Chromium of its own, with software WebGL (the session's has none)."""
    with chromium(extra_args=WEBGL_FLAGS) as b:
        yield b


class ViewSocket:
    """The frames the view's websocket receives (its own trame server's port), with their times."""

    def __init__(self, page, port):
        self.frames = []  # (monotonic time, bytes, binary)
        self.port = port
        page.on("websocket", self._socket)

    def _socket(self, ws):
        if f":{self.port}/" in ws.url:
            ws.on("framereceived", self._frame)

    def _frame(self, payload):
        binary = isinstance(payload, bytes)
        size = len(payload) if binary else len(payload.encode())
        self.frames.append((time.monotonic(), size, binary))

    def since(self, start):
        return [f for f in self.frames if f[0] >= start]


def _turn(page, view, before, tries=4):
    """Drag the mouse across the view (vtk.js turns its camera) until the picture differs from ``before``.

    Tried again, a little slower, up to ``tries`` times, should a drag come while the page is busy
    applying a scene (software WebGL, a loaded machine).
    """
    box = view.bounding_box()
    x, y = box["x"] + 0.5 * box["width"], box["y"] + 0.6 * box["height"]
    for k in range(tries):
        page.mouse.move(x, y)
        page.mouse.down()
        for step in range(1, 11):
            page.mouse.move(x + 0.03 * step * box["width"], y - 0.03 * step * box["height"])
            time.sleep(0.02 * (k + 1))
        page.mouse.up()
        try:
            return wait_until(lambda: _changed(view, before), 8, what="the mouse to turn the view")
        except TimeoutError:
            if k == tries - 1:
                raise
    return None


def _drawn(view):
    """The view's pixels when it shows a mesh (many colours), else None."""
    image = element_pixels(view)
    return image if n_colours(image) >= 20 else None


def _changed(view, before):
    image = element_pixels(view)
    return image if image.shape == before.shape and (image != before).mean() > 0.002 else None


FETCHES = """\
import json
from trame_vtk.modules.vtk import get_helper
from tpskin.viewer import browser_rendering as _b
_server = fig._view.viewer.server
_scene = get_helper(_server).scene(fig.plotter.render_window, new_state=True)
_names = {}
def _walk(node):
    for name in ("points", "polys"):
        value = (node.get("properties") or {}).get(name)
        if isinstance(value, dict) and "hash" in value:
            _names[name] = value["hash"]
    for child in node.get("dependencies") or []:
        _walk(child)
_walk(_scene)
print(json.dumps({**_names, "fetched": [h for _, h in _b.array_requests(_server).log]}))
"""


def _fetches(page):
    """The arm's points and triangles hashes now, and every array hash the page fetched, in order."""
    return json.loads(kernel_output(page, FETCHES))


def _pushes(page):
    return int(kernel_output(page, "print(fig._live.pushes)").strip())


def test_the_browser_draws_the_view_and_receives_only_the_moved_points(lab, browser):
    started = time.monotonic()
    page = browser.new_page(viewport={"width": 1100, "height": 800})
    port = None
    try:
        # the view server's port is known once the kernel runs; listen to every socket until then
        socket = ViewSocket(page, port="")
        open_notebook(page, lab, NOTEBOOK)
        t_open = time.monotonic()
        run_all_cells(page, timeout=120)
        assert not errors_in_outputs(page), errors_in_outputs(page)
        text = page.locator(".jp-OutputArea-output").first.inner_text()
        assert "rendering: browser" in text, text
        facts = json.loads(
            kernel_output(
                page,
                "import json\n"
                "print(json.dumps({'port': fig._view.viewer.server.port, 'live': type(fig._live).__name__,"
                " 'rendering': fig.rendering, 'points': fig.layers['arm'].poly.points.nbytes,"
                " 'faces': int(fig.layers['arm'].poly.n_cells)}))",
            )
        )
        assert facts["live"] == "BrowserScene" and facts["rendering"] == "browser", facts
        port = facts["port"]
        socket.port = port
        output = page.locator(".jp-OutputArea-output:has(iframe):has(.widget-slider)").first
        output.scroll_into_view_if_needed()
        view = output.locator("iframe").first
        frame = view.element_handle().content_frame()
        # drawn by the browser: a canvas in the view's page (vtk.js's WebGL one), no picture stream.
        # Never hook or ask WebGL here: a second getContext, or wrapping WebGL's draw calls, stops
        # vtk.js from answering the mouse.
        wait_until(
            lambda: frame.evaluate(
                "() => [...document.querySelectorAll('canvas')].some(c => c.width > 100)"
            ),
            60,
            what="the view's canvas",
        )
        assert frame.locator("img").count() == 0, "the view shows pictures, not a rendered canvas"
        before = wait_until(lambda: _drawn(view), 60, what="the browser to draw the arm")
        output.screenshot(path=str(_artifacts() / "browser-rendering-before.png"))
        first = wait_until(  # the first scene: the page fetched the arm's points and its triangles
            lambda: (lambda f: f if {f["points"], f["polys"]} <= set(f["fetched"]) else None)(
                _fetches(page)
            ),
            30,
            what="the page to fetch the first scene's arrays",
        )
        time.sleep(0.5)
        first_scene = sum(size for _, size, _ in socket.frames)
        assert first_scene > facts["points"], (
            f"the first scene ({first_scene} bytes) is smaller than the arm's points "
            f"({facts['points']} bytes): the view's socket was not seen"
        )

        # the slider: five steps, each one update of the points
        pushes0 = _pushes(page)
        mark = time.monotonic()
        slider = output.locator(".widget-slider [role=slider]").first
        slider.focus()
        for _ in range(5):
            page.keyboard.press("ArrowRight")
            time.sleep(0.3)
        after = wait_until(lambda: _changed(view, before), 30, what="the view to follow its slider")
        output.screenshot(path=str(_artifacts() / "browser-rendering-after.png"))
        time.sleep(1.5)  # the last update's arrays, and the scene stored once updates stopped
        after = element_pixels(view)
        pushes = _pushes(page) - pushes0
        assert pushes >= 1, "the slider did not make the kernel send an update"
        # only the moved points: every array fetched since is a points array of the arm, one per update
        # at most, the triangles never again
        now = _fetches(page)
        fetched = now["fetched"][len(first["fetched"]) :]
        assert fetched, "the page fetched no array after the slider moved"
        assert now["points"] in fetched, (now, fetched)
        assert first["polys"] not in fetched and now["polys"] == first["polys"], (first, now)
        assert all(h.endswith(now["points"].rsplit("_", 1)[1]) for h in fetched), fetched
        assert len(fetched) <= pushes, (len(fetched), pushes)
        received = sum(size for _, size, _ in socket.since(mark))
        per_update = received / pushes
        assert per_update < 0.5 * first_scene, (per_update, first_scene)

        # the student turns the view with the mouse (vtk.js's camera, in the browser); a slider move
        # then keeps that camera (the kernel's, unchanged, is not sent again)
        _turn(page, view, after)
        time.sleep(1.0)
        turned = element_pixels(view)
        output.screenshot(path=str(_artifacts() / "browser-rendering-turned.png"))
        slider.focus()
        page.keyboard.press("ArrowRight")
        slid = wait_until(
            lambda: _changed(view, turned), 30, what="the turned view to follow its slider"
        )
        time.sleep(1.0)
        slid = element_pixels(view)
        output.screenshot(path=str(_artifacts() / "browser-rendering-turned-slid.png"))
        d_turned, d_unturned = (
            np.abs(slid.astype(int) - other).mean() for other in (turned, after)
        )
        assert d_turned < 0.5 * d_unturned, (
            f"the slider put the camera back: the view is {d_turned:.2f} from the turned one, "
            f"{d_unturned:.2f} from the one before turning"
        )

        # Figure.update (and so Figure.render) from the kernel moves the view too
        kernel_output(page, "fig.update('arm', bent(100.0))")
        wait_until(lambda: _changed(view, slid), 30, what="the view to follow Figure.update")
        assert not errors_in_outputs(page), errors_in_outputs(page)
        print(
            f"browser rendering: first scene {first_scene / 1024:.0f} kB; {pushes} slider updates, "
            f"{per_update / 1024:.1f} kB each (the arm's points {facts['points'] / 1024:.0f} kB; "
            f"{len(fetched)} arrays fetched, all points); whole test {time.monotonic() - started:.0f} s "
            f"(notebook opened to now {time.monotonic() - t_open:.0f} s); "
            f"load average {os.getloadavg()[0]:.1f}"
        )
    finally:
        page.close()
        lab.shutdown_kernels()


def _artifacts():
    from pathlib import Path

    folder = Path(__file__).resolve().parents[1] / "tests" / "_artifacts" / "browser"
    folder.mkdir(parents=True, exist_ok=True)
    return folder

"""One viewer for every notebook: live in JupyterLab, a picture everywhere else.

The only module of tpskin that imports pyvista. A `Figure` holds one pyvista plotter and the meshes drawn
in it; `Figure.update` changes their points **in place** and renders once (never re-adding a mesh), and
`interact` binds ipywidgets sliders to a function that returns new vertex positions.

Three display modes, chosen by `display_mode` (override with the ``TPSKIN_VIEWER`` environment variable):

``"live"``
    In a Jupyter kernel with pyvista's trame backend: a 3D view you can rotate, streamed by trame.
``"image"``
    In a Jupyter kernel without trame (or ``TPSKIN_VIEWER=image``): an off-screen picture in an
    ``ipywidgets.Image`` that sliders re-render. Works wherever widgets work (VS Code, JupyterHub, ...).
``"static"``
    No browser at all (nbval, CI, a script): one off-screen picture, displayed as PNG in a notebook or
    written with `Figure.screenshot`.

Slider callbacks never render on the thread they arrive on: JupyterLab delivers widget messages on a
kernel side thread ("comms over subshells"), and rendering VTK there crashes the kernel. The callback only
records the newest slider values and asks the kernel's main event loop to run one update; values that arrive
while an update is pending are merged into it, so a fast drag never piles up renders and the last position
is always the one shown.

In live mode with server-side rendering a figure sends its new picture itself (`live.LiveImages`): one render,
encoded and sent at once, to the browser pages showing that view only (a kernel's live views share one trame
server, which sends every picture to every view), instead of pyvista's ``plotter.render()`` (which renders
twice, and whose trame view publishes the *previous* picture, the new one following only when trame-vtk's
stale-image timer fires half a second later). While updates keep coming the picture is drawn without
multisampling (much cheaper with software OpenGL; ``benchmarks/README.md`` has the figures) and, once they
stop, drawn again with it.

The package, one part per file:

``environment``
    `display_mode`, off-screen set-up, JupyterHub's proxy prefix, no VTK.wasm download.
``figure``
    `Figure` (meshes, points, labels, lines, cameras, pictures) and `show`.
``live``
    ``LiveImages``: the kernel pushes each new picture of a live view itself.
``browser_rendering``
    ``BrowserScene``: with ``TPSKIN_RENDERING=browser`` (or `set_rendering`) the browser renders the
    view (vtk.js), and the kernel sends only the arrays that moved.
``picking``
    `PickHandler` and `Pick`: `Figure.on_pick` hands the vertex under the mouse (a click or a drag on a
    mesh of a live view) to a callback on the kernel's main thread, drags merged, never queued.
``scheduler``
    ``MainLoopScheduler``: the hand-over of slider and pick updates to the kernel's main thread.
``sliders``
    `interact`, `Interactive`, the Play control and its clock (``PlayClock``), and `thread_report`.
``_server``
    The kernel's view server: its own trame server on the loopback, behind a secret of the kernel's own.
``_trame_internals``
    Everything taken from pyvista's, trame-pyvista's, trame-vtk's and wslink's private internals (among
    them ``PictureRoutes``: each view's pictures to its own page), with the versions
    it was written against (``tests/test_viewer_internals.py`` fails when they change).
"""

from .environment import display_mode, rendering, set_rendering
from .figure import Figure, show
from .picking import Pick, PickHandler
from .sliders import Interactive, interact, thread_report

__all__ = [
    "Figure",
    "Interactive",
    "Pick",
    "PickHandler",
    "display_mode",
    "interact",
    "rendering",
    "set_rendering",
    "show",
    "thread_report",
]

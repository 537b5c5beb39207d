"""Picking on live views: the vertex under the mouse, clicked or dragged, handed to a callback (`Figure.on_pick`).

In a live view rendered on the server (the default), the browser sends every mouse press, drag and
release to the kernel, where trame-vtk hands them to the plotter's VTK interactor: that is how the
mouse turns the camera, and it is also where pyvista's own ``enable_point_picking`` works with the
trame backend. `PickHandler` puts its own interactor style on the figure's interactor (pyvista's public
``plotter.iren.style``): a press **on** one of the picked layers starts a stroke (the camera stays
still), a drag continues it, the release ends it; a press anywhere else turns the camera as before.

Each mouse position is picked at once (a ray cast, ``vtkCellPicker``: the front-most triangle under the
mouse, then its corner nearest to the hit), and the callback runs on the kernel's main thread through
`MainLoopScheduler`: while one call runs, the positions picked meanwhile merge into the next call
(`Pick.vertices` holds them all, oldest first), so a fast drag never piles up work.

Where the kernel never sees the mouse (image and static modes, a view switched to client-side rendering
with its toolbar), nothing is picked and nothing fails: `PickHandler.available` is False and
`PickHandler.message` says what to use instead.
"""

from __future__ import annotations

import collections
import math
import threading
import time
import weakref
from dataclasses import dataclass

from .scheduler import MainLoopScheduler

__all__ = ["Pick", "PickHandler"]


@dataclass(frozen=True)
class Pick:
    """What the mouse picked, given to `Figure.on_pick`'s callback.

    Attributes
    ----------
    layer : str
        The layer under the mouse (its name in the figure).
    vertex : int
        The vertex under the mouse now: the corner, nearest to where the ray hit, of the triangle hit.
    point : tuple of float
        Where the ray hit the surface, in the layer's coordinates as drawn now.
    vertices : tuple of int
        Every vertex picked since the callback's last call, oldest first (drag positions the callback had
        no time for are merged here, none lost); ends with ``vertex``.
    start : bool
        True on the first call of a stroke (the mouse was pressed on the mesh since the last call).
    stroke : int
        Counts the strokes of this handler (1 for the first press), the same for every call of one stroke.
    """

    layer: str
    vertex: int
    point: tuple
    vertices: tuple
    start: bool
    stroke: int


class PickHandler:
    """Mouse picking on one figure's layers: made by `Figure.on_pick`, not directly.

    Parameters
    ----------
    figure : Figure
        The figure whose view is picked.
    callback : callable
        ``callback(pick)`` with a `Pick`, on the kernel's main thread.
    layers : sequence of str
        The mesh layers that can be picked (the others let the mouse through to the camera).
    active : callable, optional
        Asked at each press on a layer: False lets this press turn the camera instead (e.g. a "look"
        mode of a brush). None: always active.

    Attributes
    ----------
    available : bool
        Whether this view can report the mouse to the kernel (a live view); False in image and static modes.
    message : str
        One line for the user: how to paint with the mouse here, or why not and what to use instead.
    error : str or None
        The last exception raised by the callback (``"ValueError: ..."``); None after a call that succeeded.
    picks, calls : int
        Mouse positions picked on a layer, and callback calls they were merged into.
    threads : collections.Counter
        Where the callback ran (thread names cut at the first ``-``): always ``MainThread``.
    """

    def __init__(self, figure, callback, *, layers, active=None):
        self._figure = weakref.ref(figure)
        self.callback = callback
        self.layers = tuple(layers)
        self.active = active
        self.error = None
        self.picks = 0
        self.calls = 0
        self.threads = collections.Counter()
        self.last = None  # {"pick": Pick, "at": epoch seconds, "ms": the callback's time}
        self._pending = []  # (stroke, start, layer, vertex, point) picked and not handed over yet
        self._lock = threading.Lock()
        self._stroke = 0
        self._in_stroke = False
        self._at = None  # the stroke's last mouse position (display pixels)
        self._scheduler = MainLoopScheduler(self._flush)
        self._style = None
        self._previous_style = None
        self._picker = None
        iren = getattr(figure.plotter, "iren", None)
        self.available = figure.mode == "live" and iren is not None
        if self.available:
            self._install(iren)
            names = " or the ".join(self.layers)
            self.message = f"Mouse: click or drag on the {names} (a drag beside it turns the view)."
        else:
            why = {
                "image": "image mode: the view is a picture",
                "static": "static mode: no browser",
            }.get(figure.mode, f"{figure.mode} mode")
            self.message = f"Mouse: cannot pick in this view ({why}); use the sliders instead."

    # ------------------------------------------------------------------ the interactor style
    def _install(self, iren):
        from vtkmodules.vtkInteractionStyle import vtkInteractorStyleTrackballCamera
        from vtkmodules.vtkRenderingCore import vtkCellPicker

        self._picker = vtkCellPicker()
        self._picker.SetTolerance(1e-4)
        self._picker.PickFromListOn()
        style = vtkInteractorStyleTrackballCamera()
        me = weakref.ref(self)

        def observer(method):
            def call(_obj, _event):
                handler = me()
                if handler is not None:
                    method(handler)

            return call

        # observers on the style itself replace its own handling of these events (VTK's rule)
        style.AddObserver("LeftButtonPressEvent", observer(PickHandler._on_press))
        style.AddObserver("MouseMoveEvent", observer(PickHandler._on_move))
        style.AddObserver("LeftButtonReleaseEvent", observer(PickHandler._on_release))
        self._previous_style = iren.style
        iren.style = style
        self._style = style
        self._iren = iren

    def _event_position(self):
        return self._iren.interactor.GetEventPosition()

    def _on_press(self):
        x, y = self._event_position()
        hit = self.pick(x, y)
        if hit is not None and (self.active is None or self.active()):
            with self._lock:
                self._stroke += 1
                self._in_stroke = True
            self._at = (x, y)
            self._record(hit, start=True)
        else:
            self._style.OnLeftButtonDown()

    #: Pixels between two picks along a stroke: the browser may send mouse moves far apart (it thins
    #: them when busy); the stroke is picked along the segment between them, as a brush draws a line.
    STROKE_STEP = 6

    def _stroke_to(self, x, y):
        """Pick along the segment from the stroke's last position to ``(x, y)``; record the hits."""
        x0, y0 = self._at if self._at is not None else (x, y)
        n = max(1, min(50, math.ceil(math.hypot(x - x0, y - y0) / self.STROKE_STEP)))
        for k in range(1, n + 1):
            hit = self.pick(round(x0 + (x - x0) * k / n), round(y0 + (y - y0) * k / n))
            if hit is not None:
                self._record(hit, start=False)
        self._at = (x, y)

    def _on_move(self):
        if not self._in_stroke:
            self._style.OnMouseMove()
            return
        self._stroke_to(*self._event_position())

    def _on_release(self):
        if self._in_stroke:
            x, y = self._event_position()
            if (x, y) != self._at:  # the stroke ends where the mouse was let go
                self._stroke_to(x, y)
            self._in_stroke = False
            self._at = None
        else:
            self._style.OnLeftButtonUp()

    # ------------------------------------------------------------------ picking
    def pick(self, x, y):
        """The picked layer's vertex under display position ``(x, y)``, or None.

        Parameters
        ----------
        x, y : int
            Pixels in the render window, from its lower-left corner (VTK's display coordinates).

        Returns
        -------
        tuple (str, int, tuple) or None
            ``(layer, vertex, point)``: the layer hit first along the ray, the corner of the triangle
            hit nearest to the hit point, and that point; None when no picked layer is under the mouse.
        """
        figure = self._figure()
        if figure is None or self._picker is None:
            return None
        renderer = self._iren.interactor.FindPokedRenderer(int(x), int(y))
        actors = {}
        picker = self._picker
        picker.InitializePickList()
        for name in self.layers:
            layer = figure.layers.get(name)
            if layer is not None and figure.plotter.renderers[layer.at] is renderer:
                picker.AddPickList(layer.actor)
                actors[layer.actor.GetAddressAsString("vtkObject")] = name
        if not actors or not picker.Pick(int(x), int(y), 0, renderer):
            return None
        actor = picker.GetActor()
        name = actors.get(actor.GetAddressAsString("vtkObject")) if actor is not None else None
        vertex = picker.GetPointId()
        if name is None or vertex < 0:
            return None
        return name, int(vertex), tuple(float(c) for c in picker.GetPickPosition())

    def _record(self, hit, *, start):
        layer, vertex, point = hit
        with self._lock:
            self.picks += 1
            self._pending.append((self._stroke, start, layer, vertex, point))
        self._scheduler.submit({})

    def _flush(self, _values):
        with self._lock:
            pending, self._pending = self._pending, []
        strokes = {}  # one call per stroke in the batch (a release and a new press can fall in one)
        for stroke, start, layer, vertex, point in pending:
            strokes.setdefault(stroke, []).append((start, layer, vertex, point))
        for stroke, items in strokes.items():
            vertices = []
            for _, _, vertex, _ in items:
                if not vertices or vertices[-1] != vertex:
                    vertices.append(vertex)
            _, layer, vertex, point = items[-1]
            self._call(
                Pick(
                    layer=layer,
                    vertex=vertex,
                    point=point,
                    vertices=tuple(vertices),
                    start=any(start for start, *_ in items),
                    stroke=stroke,
                )
            )

    def _call(self, pick):
        self.threads[threading.current_thread().name.split("-")[0]] += 1
        self.calls += 1
        t0 = time.perf_counter()
        try:
            self.callback(pick)
            self.error = None
        except Exception as exc:  # kept for the user; the view and the kernel stay alive
            self.error = f"{type(exc).__name__}: {exc}"
        self.last = {"pick": pick, "at": time.time(), "ms": 1e3 * (time.perf_counter() - t0)}

    def close(self):
        """Stop picking: the figure's previous interactor style (the camera on every drag) comes back."""
        if self._style is not None:
            self._iren.style = self._previous_style
            self._style = None
        self.available = False

    def __repr__(self):
        state = "live" if self.available else "not available"
        return f"<tpskin PickHandler ({state}) on {list(self.layers)}>"

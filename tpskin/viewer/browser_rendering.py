"""Rendering in the browser: vtk.js draws the scene, the kernel sends only the arrays that changed (`BrowserScene`).

The other way to show a live view (``TPSKIN_RENDERING=browser``, see `environment.rendering`). The
figure is shown through trame-vtk's local view (pyvista's ``jupyter_backend="client"``): the page
receives the scene once (every array), renders it with vtk.js and WebGL, and turns the camera itself.
After that, `BrowserScene.push` sends the scene's description (a few kB of JSON, each array named by the
md5 hash of its bytes) and the browser asks for the arrays whose hash it has not seen: after a slider
move, the points (and, for smooth shading, the normals) of the layers that moved, nothing else.

Every private piece of trame-vtk and trame-pyvista this mode uses is here (not in `_trame_internals`),
written against the versions `_trame_internals.WRITTEN_AGAINST` names:

``trame_vtk.modules.vtk.get_helper(server).scene(render_window, new_state=...)``
    The scene's description, as trame-vtk's ``VtkLocalView.update`` makes it: ``new_state=False`` for the
    delta the open pages apply, ``True`` for the whole scene a page reads when it (re)connects.
``server.protocol.publish("trame.vtk.delta", delta)``
    The message ``VtkLocalView.update`` sends; the browser's view applies the one whose ``id`` is its own.
``view._VtkLocalView__scene_id``
    The state key of the whole scene (``VtkLocalView.update`` sets it at every update: trame sends a
    state change to every page of the server, so `BrowserScene` sets it only once updates stop).
``view.get_widgets()``, ``plotter._on_render_callbacks``, ``view._plotter_render_callback``
    The view's orientation widgets (part of the scene) and pyvista's on-render callbacks, as for
    server-side rendering.

When one is missing, `BrowserScene.for_view` returns None (with a `TrameInternalsWarning`) and the figure
keeps pyvista's ``plotter.render()`` (which sends the whole scene description to every page at each
update, and the changed arrays as well: correct, only more bytes).
"""

from __future__ import annotations

import collections
import threading
import time
import weakref

import numpy as np

from ._trame_internals import warn_once
from .scheduler import running_loop

__all__ = ["DELTA_TOPIC", "ArrayRequests", "BrowserScene", "array_requests", "single_precision"]

DELTA_TOPIC = "trame.vtk.delta"
SCENE_KEY_ATTRIBUTE = "_VtkLocalView__scene_id"


def single_precision(plotter) -> None:
    """Store the points and the per-point float arrays of every drawn dataset as float32 (in place).

    vtk.js draws in single precision anyway; trame-vtk sends arrays as they are stored, so a float64
    array travels at twice the bytes. The datasets stay the same objects (`Figure.update` writes into
    them as before); an array already in float32 is left alone, so calling this again costs a check.

    Parameters
    ----------
    plotter : pyvista.Plotter
        The figure's plotter: every actor's mapper input that is a ``vtkPolyData``.

    Examples
    --------
    >>> import pyvista as pv
    >>> plotter = pv.Plotter(off_screen=True)
    >>> _ = plotter.add_mesh(pv.Sphere())
    >>> single_precision(plotter)
    >>> sphere = next(iter(plotter.renderer.actors.values())).mapper.dataset
    >>> str(sphere.points.dtype), str(sphere.point_data["Normals"].dtype)
    ('float32', 'float32')
    >>> plotter.close()
    """
    for dataset in _datasets(plotter):
        if dataset.points.dtype == np.float64:
            dataset.points = dataset.points.astype(np.float32)
        for name in list(dataset.point_data.keys()):
            values = dataset.point_data[name]
            if values.dtype == np.float64:
                active = dataset.point_data.active_normals_name == name
                dataset.point_data[name] = values.astype(np.float32)
                if active:
                    dataset.point_data.active_normals_name = name


def _datasets(plotter):
    import pyvista as pv

    seen = set()
    for renderer in plotter.renderers:
        for actor in renderer.actors.values():
            mapper = getattr(actor, "mapper", None)
            dataset = getattr(mapper, "dataset", None) if mapper is not None else None
            if isinstance(dataset, pv.PolyData) and id(dataset) not in seen:
                seen.add(id(dataset))
                yield dataset


class BrowserScene:
    """Send a browser-rendered view what changed: the scene's description and the arrays that moved.

    `push` is what `Figure.render` calls in this mode (sliders, Play, `Figure.update`): it runs pyvista's
    on-render callbacks except the view's own (which would send the whole scene to every page), makes the
    arrays single precision (`single_precision`), and publishes trame-vtk's delta of the scene; the
    browser fetches the arrays it lacks by their hash (trame-vtk's ``viewport.geometry.array.get``, one
    binary message each, to that page only). ``settle`` seconds after the last push, the whole scene is
    stored once in trame's state, for pages that connect later (a view scrolled to after Run All, a
    reconnection). Nothing is rendered in the kernel (the browser renders); `still` renders off-screen
    for a screenshot.

    Everything here belongs to one figure and runs on the kernel's main thread (the trame server's loop);
    a call from another thread is handed over to that loop.

    Parameters
    ----------
    plotter : pyvista.Plotter
        The figure's plotter.
    server : trame_server.core.Server
        The view's trame server.
    views : tuple
        trame-pyvista's local views of the figure.
    helper : trame_vtk.modules.vtk.Helper
        trame-vtk's helper of ``server``.
    settle : float
        Seconds without a push before the whole scene is stored in trame's state.
    """

    def __init__(self, plotter, server, views, helper, *, settle=0.5):
        self._plotter = weakref.ref(plotter)
        self._server = server
        self._views = views
        self._helper = helper
        self._settle = float(settle)
        self._settle_handle = None
        self._loop = running_loop()
        self.closed = False
        self._cameras = _cameras(plotter)  # as the first scene sent them
        self._requests = array_requests(server)
        self._known = set()  # the array hashes sent to the pages (they fetch each new one once)
        for view in views:
            self._known |= _array_hashes(
                helper.scene(plotter.render_window, new_state=True, widgets=view.get_widgets())
            )
        self._awaiting = set()  # hashes of the last delta the browser has not fetched yet
        self._awaiting_since = 0.0
        self._pending = False  # a push waits for them
        self.max_wait = 2.0  # seconds: then the newest state goes anyway
        self.pushes = 0  # deltas sent
        self.push_cpu = 0.0  # the kernel's CPU seconds (all threads) spent sending them
        self.last_push_ms = None

    @classmethod
    def for_view(cls, plotter, widget, *, settle=0.5):
        """The scene sender of a view shown with ``jupyter_backend="client"``, or None (with a warning).

        Parameters
        ----------
        plotter : pyvista.Plotter
            The figure's plotter.
        widget : trame_pyvista.jupyter.Widget
            What ``plotter.show(jupyter_backend="client", return_viewer=True)`` returned.
        settle : float
            See the class.

        Returns
        -------
        BrowserScene or None
            None when a piece of trame (module notes) is missing: the figure then keeps using
            ``plotter.render()``.
        """
        try:
            from trame_vtk.modules.vtk import get_helper

            viewer = widget.viewer
            server = viewer.server
            views = tuple(viewer.views)
            helper = get_helper(server)
            ok = (
                views
                and callable(getattr(helper, "scene", None))
                and all(
                    isinstance(getattr(view, SCENE_KEY_ATTRIBUTE, None), str)
                    and callable(getattr(view, "get_widgets", None))
                    and hasattr(view, "_plotter_render_callback")
                    for view in views
                )
                and hasattr(plotter, "_on_render_callbacks")
            )
        except Exception as exc:  # noqa: BLE001 - another trame: pyvista's own path, and say so
            ok, why = False, f"{type(exc).__name__}: {exc}"
        else:
            why = "no local view with a scene key, widgets and render callback, or no Helper.scene"
        if not ok:
            warn_once(
                f"trame's local view is not as expected ({why}); browser views use plotter.render()"
            )
            return None
        return cls(plotter, server, views, helper, settle=settle)

    def push(self):
        """Send the scene's changes now (the arrays that moved go when the browser asks for them)."""
        plotter = self._plotter()
        protocol = getattr(
            self._server, "protocol", None
        )  # None: not started, the page gets it all
        if plotter is None or self.closed or protocol is None or self._handed_over():
            return
        if self._waiting_for_browser():  # the newest state goes when the browser has the last one
            self._pending = True
            return
        self._pending = False
        t0, cpu0 = time.perf_counter(), time.process_time()
        self._before_render(plotter)
        single_precision(plotter)
        render_window = plotter.render_window
        cameras = _cameras(plotter)
        keep_cameras = cameras != self._cameras
        self._cameras = cameras
        for view in self._views:
            delta = self._helper.scene(render_window, new_state=False, widgets=view.get_widgets())
            # the kernel's camera did not move: keep the one the student turned
            if not keep_cameras:
                _drop_cameras(delta)
            self._await_arrays(_array_hashes(delta))
            protocol.publish(DELTA_TOPIC, delta)
        self.pushes += 1
        self.push_cpu += time.process_time() - cpu0
        self.last_push_ms = int(round(1e3 * (time.perf_counter() - t0)))
        self._schedule_settle()

    def _handed_over(self):
        """True when called off the main thread: `push` is then queued on the trame server's loop."""
        if threading.current_thread() is threading.main_thread():
            return False
        if self._loop is not None and not self._loop.is_closed():
            self._loop.call_soon_threadsafe(self.push)
        return True

    def _await_arrays(self, hashes):
        """Wait for the browser to fetch the arrays it has not got, if a page is there to fetch them."""
        new = hashes - self._known
        self._known |= hashes
        if new and self._requests is not None and self._requests.connected():
            self._awaiting = new
            self._awaiting_since = time.monotonic()
            self._requests.watch(new, self._fetched)

    def _waiting_for_browser(self):
        if not self._awaiting:
            return False
        waited = time.monotonic() - self._awaiting_since
        if waited >= self.max_wait:  # the page is gone or stuck: send anyway
            self._awaiting = set()
            return False
        if not self._pending and self._loop is not None:  # sends the newest state if no fetch comes
            self._loop.call_later(self.max_wait - waited, self._send_pending)
        return True

    def _fetched(self, data_hash):
        self._awaiting.discard(data_hash)
        if not self._awaiting:
            self._send_pending()

    def _send_pending(self):
        if self._pending and not self.closed:
            loop = self._loop or running_loop()
            if loop is not None:
                loop.call_soon(self.push)
            else:
                self.push()

    def _before_render(self, plotter):
        """What ``plotter.render()`` does before rendering, the views' own update left out."""
        plotter.renderers.on_plotter_render()
        skipped = [view._plotter_render_callback for view in self._views]
        for callback in list(plotter._on_render_callbacks):
            if not any(callback is other for other in skipped):
                callback(plotter)

    def _schedule_settle(self):
        self._cancel_settle()
        loop = running_loop()
        if loop is None or self._settle < 0:
            self.store_scene()
        else:
            self._settle_handle = loop.call_later(self._settle, self.store_scene)

    def store_scene(self):
        """Store the whole scene in trame's state now (what a page reads when it connects)."""
        self._settle_handle = None
        plotter = self._plotter()
        if plotter is None or self.closed or getattr(self._server, "protocol", None) is None:
            return
        for view in self._views:
            scene = self._helper.scene(
                plotter.render_window, new_state=True, widgets=view.get_widgets()
            )
            self._server.state[getattr(view, SCENE_KEY_ATTRIBUTE)] = scene
        self._server.state.flush()

    def still(self):
        """Render the figure in the kernel now, for a screenshot (pyvista renders nothing in this mode).

        Through ``plotter.render()`` with pyvista's ``suppress_rendering`` lifted for the call: the
        pages receive the whole scene as well, as pyvista's own path sends it.
        """
        plotter = self._plotter()
        if plotter is None or self.closed or plotter.render_window is None:
            return
        suppressed = plotter.suppress_rendering
        plotter.suppress_rendering = False
        try:
            plotter.render()
        finally:
            plotter.suppress_rendering = suppressed

    def _cancel_settle(self):
        if self._settle_handle is not None:
            self._settle_handle.cancel()
            self._settle_handle = None

    def close(self):
        """Stop sending (the figure is closing)."""
        self.closed = True
        self._cancel_settle()


ARRAY_RPC = "viewport.geometry.array.get"


class ArrayRequests:
    """The arrays the browser's pages fetch (trame-vtk's ``viewport.geometry.array.get``), reported by hash.

    Installed once on a server's wslink handler (`array_requests`): its RPC is wrapped so that, after
    answering, it tells the `BrowserScene` waiting for that hash. A scene then sends its next delta only
    once the page has fetched the arrays of the previous one: a page that draws slowly (software WebGL)
    gets the newest state, never a queue of every update (the newest wins, as for server-side pictures).

    Parameters
    ----------
    handler : wslink.protocol.WslinkHandler
        The server's websocket handler.
    """

    def __init__(self, handler):
        self._handler = handler
        self._watchers: dict[str, list] = {}  # hash -> [weak callbacks]
        self.log = collections.deque(maxlen=1000)  # (epoch seconds, hash) of the last fetches

    def connected(self) -> bool:
        """Whether any page is connected to the server (else nobody fetches: nothing to wait for)."""
        return bool(getattr(self._handler, "connections", None))

    def watch(self, hashes, callback) -> None:
        """Call ``callback(hash)`` (a bound method, held weakly) when a page fetches each of ``hashes``."""
        for data_hash in hashes:
            self._watchers.setdefault(data_hash, []).append(weakref.WeakMethod(callback))

    def fetched(self, data_hash) -> None:
        """A page fetched ``data_hash``: tell who waits for it."""
        self.log.append((time.time(), data_hash))
        for ref in self._watchers.pop(data_hash, ()):
            callback = ref()
            if callback is not None:
                callback(data_hash)

    def _wrap(self):
        obj, func = self._handler.functionMap[ARRAY_RPC]
        requests = self

        def rpc(protocol, data_hash, *args, **kwargs):
            result = func(protocol, data_hash, *args, **kwargs)
            requests.fetched(data_hash)
            return result

        rpc.__wrapped__ = func
        self._handler.functionMap[ARRAY_RPC] = (obj, rpc)


def array_requests(server) -> ArrayRequests | None:
    """The `ArrayRequests` of a running trame server, installed the first time (None when wslink differs).

    Parameters
    ----------
    server : trame_server.core.Server
        The trame server of the live views.
    """
    protocol = getattr(server, "protocol", None)
    handler = getattr(getattr(protocol, "publish", None), "__self__", None)
    if handler is None:
        return None
    found = getattr(handler, "_tpskin_array_requests", False)
    if found is not False:
        return found
    found = None
    if ARRAY_RPC in getattr(handler, "functionMap", {}) and hasattr(handler, "connections"):
        found = ArrayRequests(handler)
        found._wrap()
    else:
        warn_once(
            "trame-vtk's array RPC or wslink's connections are not as expected; browser views may "
            "fall behind a fast slider"
        )
    handler._tpskin_array_requests = found
    return found


def _array_hashes(description) -> set[str]:
    """The hashes of every array a scene description names."""
    found = set()
    if isinstance(description, dict):
        for value in (description.get("properties") or {}).values():
            if isinstance(value, dict) and "hash" in value:
                found.add(value["hash"])
            elif isinstance(value, list):
                found |= {v["hash"] for v in value if isinstance(v, dict) and "hash" in v}
        for child in description.get("dependencies") or ():
            found |= _array_hashes(child)
    return found


def _cameras(plotter):
    """Every renderer's camera as the kernel has it: what a delta would set the browser's cameras to."""
    return [
        (
            tuple(r.GetActiveCamera().GetPosition()),
            tuple(r.GetActiveCamera().GetFocalPoint()),
            tuple(r.GetActiveCamera().GetViewUp()),
            r.GetActiveCamera().GetViewAngle(),
            r.GetActiveCamera().GetParallelProjection(),
            r.GetActiveCamera().GetParallelScale(),
        )
        for r in plotter.renderers
    ]


def _drop_cameras(description):
    """Take the cameras' properties out of a scene description (vtk.js then leaves its cameras as they are)."""
    if isinstance(description, dict):
        if str(description.get("type", "")).endswith("Camera"):
            description["properties"] = {}
        for child in description.get("dependencies") or ():
            _drop_cameras(child)

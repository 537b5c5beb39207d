"""Live pictures: the kernel sends each new picture of a live view to the browser itself."""

from __future__ import annotations

import asyncio
import io
import threading
import time
import weakref

import numpy as np


class _LiveImages:
    """Send a live view's new picture to the browser now, rendered once (server-side rendering only).

    ``plotter.render()`` renders, then calls the trame view's ``update()``, which renders again, hands the
    pixels to trame-vtk's encoder thread and publishes the picture that thread finished *last time*; the
    new one follows only when the stale-image timer (``delta_stale_time_before_render``, 0.5 s) fires, and
    is postponed again by every update that comes before. The 'trame' view also serialises the whole
    geometry on every update, for client-side rendering it does not show. `push` instead:

    * renders once, reads the pixels back, encodes a JPEG here and publishes it on the view's image topic
      right away (about 2 ms on top of the render for 600x400);
    * draws without multisampling while updates keep coming (MSAA 4x costs 3x the whole render with
      llvmpipe) and, ``refine_after`` seconds after the last one, once more with the figure's own setting,
      this time through trame-vtk's image cache (``vtkWebApplication.StillRenderToBuffer``) so that trame's
      own later pushes (camera moved with the mouse, resize) start from the current picture;
    * leaves the geometry alone while the view renders on the server, and sends it when the view's toolbar
      switches to client-side rendering (then `push` does what ``plotter.render()`` does).

    Everything here belongs to one figure (its render window, its view id, its state key); it only runs on
    the main thread (the trame server's loop), and hands itself over to that loop when called elsewhere.
    Anything unexpected in trame's internals makes `for_view` return None: the figure then keeps using
    ``plotter.render()``.
    """

    TOPIC = "viewport.image.push.subscription"

    def __init__(self, plotter, viewer, helper, *, quality=90, still_quality=98, refine_after=0.5):
        from vtkmodules.vtkRenderingCore import vtkWindowToImageFilter

        self._plotter = weakref.ref(plotter)
        self._server = viewer.server
        self._views = list(viewer.views)
        self._rw = plotter.render_window
        self._app = helper._vtk_core  # the vtkWebApplication of trame-vtk's image delivery
        self._view_id = helper.id(self._rw)
        self._mode_key = getattr(viewer, "SERVER_RENDERING", None)
        self._still_samples = self._rw.GetMultiSamples()
        self._quality = int(quality)
        self._still_quality = int(still_quality)
        self._failed = False
        self._refine_after = float(refine_after)
        self._refine_handle = None
        self._geometry_stale = False
        self._loop = _running_loop()
        self._w2i = vtkWindowToImageFilter()
        self._w2i.SetInput(self._rw)
        self._w2i.ReadFrontBufferOff()
        self._w2i.ShouldRerenderOff()
        self.closed = False
        self.last_push_ms = None
        if self._mode_key is not None:
            me = weakref.ref(self)

            def on_mode(**state):  # the toolbar's server/client rendering toggle
                live = me()
                if live is not None and not live.closed and not state.get(live._mode_key, True):
                    live._send_geometry()

            self._server.state.change(self._mode_key)(on_mode)

    @classmethod
    def for_view(cls, plotter, widget, **kwargs):
        """The picture sender of a view returned by ``plotter.show(return_viewer=True)``, or None."""
        try:
            from trame_vtk.modules.vtk import get_helper

            viewer = widget.viewer
            helper = get_helper(viewer.server)
            if helper is None or not hasattr(helper, "_vtk_core") or not viewer.views:
                return None
            return cls(plotter, viewer, helper, **kwargs)
        except Exception:  # another trame-pyvista: keep pyvista's own path
            return None

    def _server_rendering(self):
        if self._mode_key is None:
            return True
        return bool(self._server.state[self._mode_key])

    def push(self):
        """Render the figure once and send the picture; falls back to ``plotter.render()`` when client-side."""
        plotter = self._plotter()
        if plotter is None or self.closed:
            return
        if threading.current_thread() is not threading.main_thread():
            if self._loop is not None and not self._loop.is_closed():
                self._loop.call_soon_threadsafe(self.push)
            return
        if self._failed or self._server.protocol is None or not self._server_rendering():
            self.still()
            plotter.render()  # client-side rendering needs the geometry: pyvista's full update
            self._geometry_stale = False
            return
        self._cancel_refine()
        loop = _running_loop()
        try:
            if loop is not None and self._refine_after >= 0:
                self._rw.SetMultiSamples(0)
                self._send(plotter, still=False)
                self._refine_handle = loop.call_later(self._refine_after, self._refine)
            else:  # nothing would come back to refine the picture: draw it at full quality now
                self._rw.SetMultiSamples(self._still_samples)
                self._send(plotter, still=True)
        except Exception:  # trame's internals changed under us: pyvista's own path from now on
            self._failed = True
            self.still()
            plotter.render()

    def _send(self, plotter, *, still):
        from PIL import Image
        from vtkmodules.util.numpy_support import vtk_to_numpy

        t0 = time.perf_counter()
        plotter.renderers.on_plotter_render()
        for callback in list(
            getattr(plotter, "_on_render_callbacks", ())
        ):  # but the trame views' update()
            if not any(
                callback is getattr(view, "_plotter_render_callback", None) for view in self._views
            ):
                callback(plotter)
        quality = self._still_quality if still else self._quality
        if still:  # the render, and trame's cached copy of its picture
            self._app.InvalidateCache(self._rw)
            self._app.StillRenderToBuffer(self._rw, 0, quality)
        else:
            self._rw.Render()
        self._w2i.Modified()
        self._w2i.Update()
        image = self._w2i.GetOutput()
        width, height, _ = image.GetDimensions()
        pixels = vtk_to_numpy(image.GetPointData().GetScalars()).reshape(height, width, -1)[
            ::-1, :, :3
        ]
        buffer = io.BytesIO()
        Image.fromarray(np.ascontiguousarray(pixels)).save(buffer, format="JPEG", quality=quality)
        jpeg = buffer.getvalue()
        work_ms = int(round(1e3 * (time.perf_counter() - t0)))
        self._server.protocol.publish(
            self.TOPIC,
            {
                "image": jpeg,
                "format": "jpeg",
                "id": self._view_id,
                "global_id": self._view_id,
                "size": [width, height],
                "memsize": len(jpeg),
                "stale": False,
                "mtime": 0,
                "localTime": 0,
                "workTime": work_ms,
            },
        )
        self._geometry_stale = True
        self.last_push_ms = work_ms

    def _refine(self):
        self._refine_handle = None
        plotter = self._plotter()
        if plotter is None or self.closed or self._rw.GetMultiSamples() == self._still_samples:
            return
        self._rw.SetMultiSamples(self._still_samples)
        if not self._failed and self._server.protocol is not None and self._server_rendering():
            try:
                self._send(plotter, still=True)
            except Exception:
                self._failed = True
                plotter.render()

    def still(self):
        """Back to the figure's own anti-aliasing now (before a screenshot, or client-side rendering)."""
        self._cancel_refine()
        if self._rw is not None:
            self._rw.SetMultiSamples(self._still_samples)

    def _send_geometry(self):
        if not self._geometry_stale:
            return
        self._geometry_stale = False
        self.still()
        for view in self._views:
            if callable(getattr(type(view), "update_geometry", None)):
                view.update_geometry()

    def _cancel_refine(self):
        if self._refine_handle is not None:
            self._refine_handle.cancel()
            self._refine_handle = None

    def close(self):
        self.closed = True
        self.still()
        self._rw = None


def _running_loop():
    try:
        return asyncio.get_running_loop()
    except RuntimeError:
        return None

"""Live pictures: the kernel sends each new picture of a live view to the browser itself (`LiveImages`)."""

from __future__ import annotations

import collections
import io
import threading
import time
import weakref

import numpy as np

from . import _trame_internals
from .scheduler import running_loop

__all__ = ["LiveImages"]


class LiveImages:
    """Send a live view's new picture to the browser now, rendered once (server-side rendering only).

    ``plotter.render()`` renders, then calls the trame view's ``update()``, which renders again, hands the
    pixels to trame-vtk's encoder thread and publishes the picture that thread finished *last time*; the
    new one follows only when the stale-image timer (``delta_stale_time_before_render``, 0.5 s) fires, and
    is postponed again by every update that comes before. The 'trame' view also serialises the whole
    geometry on every update, for client-side rendering it does not show. `push` instead:

    * renders once, reads the pixels back, encodes a JPEG here and publishes it on the view's image topic
      right away (a small cost next to the render: ``benchmarks/README.md``, live view latency), to the
      browser pages showing this view only (`_trame_internals.PictureRoutes`), not to every live view
      of the kernel;
    * draws without multisampling, and at ``ratio`` of the view's size (a quarter of the pixels with
      the default 0.5: the browser stretches the picture to the view, as trame's and ParaView's
      *interactive ratio* does), while updates keep coming: with software OpenGL the render costs
      about its pixels (multisampling more than the rest of the render together), and so do the
      JPEG and the browser's decoding. When those pictures take longer than ``budget`` to draw (a
      busy machine, several views in one figure), the next ones get fewer pixels, down to
      ``min_ratio``, and more again once they are drawn in under half of it (`_adapt`): the motion
      keeps its pace and looks coarser while it lasts; ``refine_after`` seconds after the last
      update, it draws once more at full size with the figure's own setting, this time through
      trame-vtk's image cache (``vtkWebApplication.StillRenderToBuffer``) so that trame's own later
      pushes (camera moved with the mouse, resize) start from the current picture;
    * leaves the geometry alone while the view renders on the server, and sends it when the view's toolbar
      switches to client-side rendering (then `push` does what ``plotter.render()`` does).

    Everything here belongs to one figure (its render window, its view id, its state key); it only runs on
    the main thread (the trame server's loop), and hands itself over to that loop when called elsewhere.
    Everything it takes from trame's and pyvista's internals goes through `_trame_internals`; anything
    unexpected there makes `for_view` return None (the figure then keeps using ``plotter.render()``) or,
    during a push, switches the figure to ``plotter.render()``, with a `TrameInternalsWarning` either way.

    Parameters
    ----------
    plotter : pyvista.Plotter
        The figure's plotter.
    parts : _trame_internals.LiveViewParts
        The view's pieces of trame (`for_view` finds them).
    quality : int
        JPEG quality of the pictures sent while updates keep coming.
    still_quality : int
        JPEG quality of the anti-aliased picture sent once they stop.
    refine_after : float
        Seconds without an update before that picture is drawn (negative: always draw at full quality).
    ratio : float
        Width and height of the pictures sent while updates keep coming, as a fraction of the
        view's (in (0, 1]; 1: full size), while they are drawn within ``budget``.
    min_ratio : float
        The smallest fraction they go down to when they take longer (in (0, ``ratio``]).
    budget : float
        Seconds a picture sent while updates keep coming may take to draw (render, read back and
        encode): a frame at 30 a second.
    """

    def __init__(
        self,
        plotter,
        parts,
        *,
        quality=90,
        still_quality=98,
        refine_after=0.5,
        ratio=0.5,
        min_ratio=0.3,
        budget=1 / 30,
    ):
        from vtkmodules.vtkRenderingCore import vtkWindowToImageFilter

        self._plotter = weakref.ref(plotter)
        self._parts = parts
        self._rw = plotter.render_window
        self._still_samples = self._rw.GetMultiSamples()
        self._quality = int(quality)
        self._still_quality = int(still_quality)
        self._failed = False
        self._refine_after = float(refine_after)
        if not 0.0 < float(ratio) <= 1.0:
            raise ValueError(f"ratio must be in (0, 1], got {ratio!r}")
        if not 0.0 < float(min_ratio) <= float(ratio):
            raise ValueError(f"min_ratio must be in (0, ratio={ratio}], got {min_ratio!r}")
        if not float(budget) > 0.0:
            raise ValueError(f"budget must be a positive number of seconds, got {budget!r}")
        self._ratio = float(ratio)
        self._min_ratio = float(min_ratio)
        self._budget = float(budget)
        self.moving_ratio = self._ratio  # the next moving picture's (`_adapt`)
        self._draw_average = None  # seconds, the moving pictures' recent draws
        self._draws = 0  # moving pictures drawn
        self._refine_handle = None
        self._moving_shown = False  # the browser's last picture was drawn while moving: refine it
        self._geometry_stale = False
        self._loop = running_loop()
        self._w2i = vtkWindowToImageFilter()
        self._w2i.SetInput(self._rw)
        self._w2i.ReadFrontBufferOff()
        self._w2i.ShouldRerenderOff()
        self.closed = False
        self.last_push_ms = None
        # the pieces of the last pictures sent (diagnostics: benchmarks/bench_live.py reads them)
        self.timings: collections.deque = collections.deque(maxlen=500)
        if parts.mode_key is not None:
            me = weakref.ref(self)

            def on_mode(**state):  # the toolbar's server/client rendering toggle
                live = me()
                if live is not None and not live.closed and not state.get(parts.mode_key, True):
                    live._send_geometry()

            parts.server.state.change(parts.mode_key)(on_mode)

    @classmethod
    def for_view(cls, plotter, widget, **options):
        """The picture sender of a live view, or None (with a warning) when trame is not as expected.

        Parameters
        ----------
        plotter : pyvista.Plotter
            The figure's plotter.
        widget : trame_pyvista.jupyter.Widget
            What ``plotter.show(jupyter_backend="trame", return_viewer=True)`` returned.
        **options
            The picture sender's settings (``quality``, ``ratio``, ...): see `LiveImages`.

        Returns
        -------
        LiveImages or None
            None when `_trame_internals.live_view_parts` finds a piece missing: the figure then keeps
            using ``plotter.render()``.
        """
        try:
            parts = _trame_internals.live_view_parts(plotter, widget)
        except Exception as exc:  # e.g. another trame-pyvista: keep pyvista's own path, and say so
            _trame_internals.warn_once(
                f"reading trame's view failed ({type(exc).__name__}: {exc}); "
                "live views use plotter.render()"
            )
            return None
        if parts is None:
            return None
        return cls(plotter, parts, **options)

    def _can_send(self):
        return (
            not self._failed
            and _trame_internals.server_connected(self._parts)
            and _trame_internals.server_rendering(self._parts)
        )

    def push(self):
        """Render the figure once and send the picture; falls back to ``plotter.render()`` when client-side."""
        plotter = self._plotter()
        if plotter is None or self.closed:
            return
        if threading.current_thread() is not threading.main_thread():
            if self._loop is not None and not self._loop.is_closed():
                self._loop.call_soon_threadsafe(self.push)
            return
        if not self._can_send():
            self.still()
            plotter.render()  # client-side rendering needs the geometry: pyvista's full update
            self._geometry_stale = False
            return
        self._cancel_refine()
        loop = running_loop()
        try:
            if loop is not None and self._refine_after >= 0:
                self._rw.SetMultiSamples(0)
                self._send(plotter, still=False)
                self._refine_handle = loop.call_later(self._refine_after, self._refine)
            else:  # nothing would come back to refine the picture: draw it at full quality now
                self._rw.SetMultiSamples(self._still_samples)
                self._send(plotter, still=True)
        except (
            Exception
        ) as exc:  # trame's internals changed under us: pyvista's own path from now on
            self._give_up(plotter, exc)

    def _give_up(self, plotter, exc):
        self._failed = True
        _trame_internals.warn_once(
            f"sending a live picture failed ({type(exc).__name__}: {exc}); "
            "this figure uses plotter.render() from now on"
        )
        self.still()
        plotter.render()

    def _send(self, plotter, *, still):
        from PIL import Image
        from vtkmodules.util.numpy_support import vtk_to_numpy

        t0 = time.perf_counter()
        _trame_internals.prepare_render(plotter, self._parts)
        quality = self._still_quality if still else self._quality
        # a smaller picture while updates come: the window is resized for this render only (text
        # too: its DPI follows), so that everything else (picking, trame's own renders, screenshots)
        # always finds the view's own size; resizing costs nothing measurable next to the render
        size, dpi = self._rw.GetSize(), self._rw.GetDPI()
        ratio = self.moving_ratio
        reduced = not still and ratio < 1.0
        try:
            if reduced:
                self._rw.SetSize(*(max(1, round(side * ratio)) for side in size))
                self._rw.SetDPI(max(1, round(dpi * ratio)))
            if still:  # the render, and trame's cached copy of its picture
                _trame_internals.still_render_into_cache(self._parts, self._rw, quality)
            else:
                self._rw.Render()
            t1 = time.perf_counter()
            self._w2i.Modified()
            self._w2i.Update()
            image = self._w2i.GetOutput()
            width, height, _ = image.GetDimensions()
            scalars = vtk_to_numpy(image.GetPointData().GetScalars())
            pixels = np.ascontiguousarray(scalars.reshape(height, width, -1)[::-1, :, :3])
        finally:
            if reduced:
                self._rw.SetSize(*size)
                self._rw.SetDPI(dpi)
        t2 = time.perf_counter()
        buffer = io.BytesIO()
        Image.fromarray(pixels).save(buffer, format="JPEG", quality=quality)
        jpeg = buffer.getvalue()
        t3 = time.perf_counter()
        if not still:
            self._adapt(t3 - t0)
        work_ms = int(round(1e3 * (t3 - t0)))
        _trame_internals.publish_picture(self._parts, jpeg, size=(width, height), work_ms=work_ms)
        self._geometry_stale = True
        self._moving_shown = not still
        self.last_push_ms = work_ms
        self.timings.append(
            {
                "at": time.time(),
                "still": still,
                "size": (width, height),
                "ratio": ratio if reduced else 1.0,
                "bytes": len(jpeg),
                "render_ms": 1e3 * (t1 - t0),
                "readback_ms": 1e3 * (t2 - t1),
                "encode_ms": 1e3 * (t3 - t2),
                "publish_ms": 1e3 * (time.perf_counter() - t3),
            }
        )

    def _adapt(self, seconds):
        """The next moving picture's `moving_ratio`, from the time this one took to draw.

        An average over the last few draws over ``budget``: a tenth fewer pixels on each side, down to
        ``min_ratio``; under half the budget, back towards ``ratio`` by as much. Between the two the
        size stays, so it does not flicker frame to frame. Nothing changes before three draws have
        been averaged: one slow draw (the first after a pause compiles, allocates) changes nothing.

        Examples
        --------
        >>> live = LiveImages.__new__(LiveImages)
        >>> live._ratio, live._min_ratio, live._budget = 0.5, 0.3, 1 / 30
        >>> live.moving_ratio, live._draw_average, live._draws = 0.5, None, 0
        >>> for _ in range(20):
        ...     live._adapt(0.045)  # 45 ms a picture: slower than 30 a second
        >>> round(live.moving_ratio, 2)
        0.3
        >>> for _ in range(20):
        ...     live._adapt(0.010)
        >>> live.moving_ratio
        0.5
        """
        average = (
            seconds if self._draw_average is None else 0.7 * self._draw_average + 0.3 * seconds
        )
        self._draw_average = average
        self._draws += 1
        if self._draws < 3:
            return
        if average > self._budget:
            self.moving_ratio = max(self._min_ratio, 0.9 * self.moving_ratio)
        elif average < 0.5 * self._budget:
            self.moving_ratio = min(self._ratio, self.moving_ratio / 0.9)

    def _refine(self):
        self._refine_handle = None
        plotter = self._plotter()
        if plotter is None or self.closed or not self._moving_shown:
            return
        self.still()
        if self._can_send():
            try:
                self._send(plotter, still=True)
            except Exception as exc:
                self._give_up(plotter, exc)

    def still(self):
        """Back to the figure's own anti-aliasing now (before a screenshot, or client-side rendering).

        A refinement still due stays due: the browser may be showing a picture drawn while moving
        (half size), and gets the full one at its time.
        """
        if self._rw is not None:
            self._rw.SetMultiSamples(self._still_samples)

    def _send_geometry(self):
        if not self._geometry_stale:
            return
        self._geometry_stale = False
        self.still()
        _trame_internals.send_geometry(self._parts)

    def _cancel_refine(self):
        if self._refine_handle is not None:
            self._refine_handle.cancel()
            self._refine_handle = None

    def close(self):
        """Stop sending pictures (the figure is closing); its render window is not touched again."""
        self.closed = True
        self._cancel_refine()
        self.still()
        self._rw = None

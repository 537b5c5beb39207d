"""Hand updates to the kernel's main thread, merging bursts, never queueing.

Slider messages and picks may arrive on a kernel side thread (JupyterLab's comms over subshells); VTK
must render on the main thread, where the kernel's asyncio loop and the trame server live.
`MainLoopScheduler` runs a whole update there (`picking`'s mouse strokes, the refit button);
`ComputeThenDraw` computes a slider's update on a worker thread and draws it there (`sliders`: the
sliders and the Play clock).
"""

from __future__ import annotations

import asyncio
import threading
from collections.abc import Mapping

__all__ = ["ComputeThenDraw", "MainLoopScheduler", "running_loop"]


class MainLoopScheduler:
    """Run the newest pending update on the kernel's main thread, merging bursts.

    Slider callbacks may arrive on another thread (JupyterLab's comms over subshells); VTK must only
    render on the main thread, where the kernel's asyncio loop and the trame server live.

    Updates never queue up: while one runs, new submissions merge into one pending update, which starts
    ``min_gap`` seconds after the previous one ended (time for the kernel to read the slider messages
    that came meanwhile, and merge them too, when they arrive on the main thread). A slider drag or a
    Play control therefore always draws its newest position, skipping the ones it has no time for.

    Parameters
    ----------
    run : callable
        Called on the main thread with the merged ``{slider name: value}`` of every `submit` since its last
        call. It must be made on the main thread, in the kernel's running asyncio loop (a cell or a
        callback); without a running loop, `submit` runs ``run`` at once when called on the main thread and
        drops the update when called from another one (a skipped frame rather than a crashed kernel).
    min_gap : float, default 0.003
        Seconds between the end of one update and the start of the next (a few milliseconds are
        enough for the kernel to read the messages waiting on its main thread; a larger gap only
        lowers the number of pictures per second).

    Examples
    --------
    >>> import asyncio
    >>> seen = []
    >>> async def burst():
    ...     scheduler = MainLoopScheduler(seen.append)
    ...     for angle in range(5):
    ...         scheduler.submit({"angle": angle})
    ...     await asyncio.sleep(0)
    >>> asyncio.run(burst())
    >>> seen                      # five submissions, one update with the newest value
    [{'angle': 4}]
    """

    def __init__(self, run, *, min_gap=0.003):
        self._run = run
        self._min_gap = float(min_gap)
        self._next_start = 0.0  # loop time before which no update starts
        self._lock = threading.Lock()
        self._pending: dict | None = None
        self._scheduled = False
        self._loop = running_loop()
        self._main = threading.main_thread()

    def submit(self, values: Mapping) -> None:
        """Ask for one update with ``values`` merged into those still pending; safe from any thread.

        Parameters
        ----------
        values : mapping
            ``{slider name: new value}``.
        """
        with self._lock:
            self._pending = {**(self._pending or {}), **values}
            if self._scheduled:
                return
            self._scheduled = True
        if self._loop is not None and not self._loop.is_closed():
            self._loop.call_soon_threadsafe(self._flush)
        elif threading.current_thread() is self._main:
            self._flush()
        else:  # no loop to hand over to: better to skip a frame than crash the kernel
            with self._lock:
                self._scheduled = False

    def _flush(self):
        if self._loop is not None and threading.current_thread() is self._main:
            wait = self._next_start - self._loop.time()
            if wait > 0:  # right after an update: let the messages that came meanwhile merge first
                self._loop.call_later(wait, self._flush)
                return
        with self._lock:
            values, self._pending, self._scheduled = self._pending, None, False
        if values is not None:
            try:
                self._run(values)
            finally:
                if self._loop is not None:
                    self._next_start = self._loop.time() + self._min_gap


def running_loop():
    """The asyncio loop running on this thread (the kernel's, on its main thread), or None."""
    try:
        return asyncio.get_running_loop()
    except RuntimeError:
        return None


class ComputeThenDraw:
    """Compute the newest update on a thread of its own, draw it on the kernel's main thread.

    `MainLoopScheduler` runs a whole update on the main thread: the slider's callback (numpy), then
    the render. Here the callback runs on a short-lived worker thread while the main thread draws the
    picture before, so that a frame costs the main thread its draw only, and the longer of the two,
    not their sum, sets the pace (numpy, VTK's render and the JPEG encoder release the GIL; measured
    in ``benchmarks/README.md``, playback, fifth round). At most one computation runs and at most one
    computed update waits to be drawn; submissions that come meanwhile merge into one, as in
    `MainLoopScheduler`, so a drag or a Play never builds a backlog and always ends on its newest
    position.

    Parameters
    ----------
    compute : callable
        ``compute(values)``, with the merged ``{slider name: value}`` of the submissions since the last
        call, on the worker thread; it must not touch VTK or the widgets, and what it returns goes to
        ``draw``. An exception it raises goes to ``draw`` instead (as the result).
    draw : callable
        ``draw(result)`` on the main thread, in the kernel's asyncio loop.
    on_draw : callable, optional
        Called on the main thread just before each ``draw``, once the next computation could start
        (the Play clock hands over its next frame there, `sliders.PlayClock.prefetch`).
    min_gap : float, default 0.003
        Seconds between the end of one draw and the start of the next, for the kernel to read the
        messages waiting on its main thread.

    Notes
    -----
    Without a running loop (a script), `submit` computes and draws at once when called on the main
    thread and drops the update when called from another one. A callback that never returns holds
    up its own view only (the kernel and the other views go on); the kernel's interrupt does not
    reach it there: restart the kernel.

    Examples
    --------
    >>> import asyncio, threading
    >>> seen = []
    >>> async def burst():
    ...     pipeline = ComputeThenDraw(
    ...         lambda values: (values["angle"] * 2, threading.current_thread().name),
    ...         seen.append,
    ...     )
    ...     for angle in range(5):
    ...         pipeline.submit({"angle": angle})
    ...     await asyncio.sleep(0.2)
    >>> asyncio.run(burst())
    >>> seen[-1]                  # the newest value, computed off the main thread
    (8, 'tpskin-compute')
    >>> len(seen) <= 2            # the burst merged: the first value, then the newest
    True
    """

    def __init__(self, compute, draw, *, on_draw=None, min_gap=0.003):
        self._compute = compute
        self._draw = draw
        self._on_draw = on_draw
        self._min_gap = float(min_gap)
        self._next_start = 0.0  # loop time before which no draw starts
        self._lock = threading.Lock()
        self._pending: dict | None = None  # submitted, not yet computing
        self._computing = False
        self._ready = _NOTHING  # computed, not yet drawn
        self._loop = running_loop()
        self._main = threading.main_thread()

    def submit(self, values: Mapping) -> None:
        """Ask for one update with ``values`` merged into those still pending; safe from any thread.

        Parameters
        ----------
        values : mapping
            ``{slider name: new value}``.
        """
        if self._loop is None or self._loop.is_closed():
            if threading.current_thread() is self._main:  # no loop to hand over to (a script)
                self._draw(self._computed(dict(values)))
            return  # from another thread: better to skip a frame than crash the kernel
        with self._lock:
            self._pending = {**(self._pending or {}), **values}
            start = self._take_pending()
        if start is not None:
            self._start(start)

    def _take_pending(self):
        """The values to compute now, or None (called with the lock held)."""
        if self._pending is None or self._computing or self._ready is not _NOTHING:
            return None
        values, self._pending = self._pending, None
        self._computing = True
        return values

    def _start(self, values):
        threading.Thread(
            target=self._work, args=(values,), name="tpskin-compute", daemon=True
        ).start()

    def _computed(self, values):
        try:
            return self._compute(values)
        except Exception as exc:  # noqa: BLE001 - handed to draw, which shows it
            return exc

    def _work(self, values):
        result = self._computed(values)
        with self._lock:
            self._computing = False
            self._ready = result
        try:
            self._loop.call_soon_threadsafe(self._draw_ready)
        except RuntimeError:  # the loop closed meanwhile (the kernel is shutting down)
            pass

    def _draw_ready(self):
        wait = self._next_start - self._loop.time()
        if wait > 0:  # right after a draw: let the messages that came meanwhile merge first
            self._loop.call_later(wait, self._draw_ready)
            return
        with self._lock:
            result, self._ready = self._ready, _NOTHING
        if result is _NOTHING:
            return
        try:
            if self._on_draw is not None:
                self._on_draw()  # may submit: merged with what came meanwhile, the newest wins
            with self._lock:
                start = self._take_pending()
            if start is not None:  # the next computation runs while this result is drawn
                self._start(start)
            self._draw(result)
        finally:
            self._next_start = self._loop.time() + self._min_gap


_NOTHING = object()  # no computed update waits to be drawn

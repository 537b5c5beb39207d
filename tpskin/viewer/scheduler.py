"""``MainLoopScheduler``: hand work to the kernel's main thread, merging bursts, never queueing.

Slider messages and picks may arrive on a kernel side thread (JupyterLab's comms over subshells); VTK
must render on the main thread, where the kernel's asyncio loop and the trame server live. `sliders`
(the sliders, the Play clock, the refit button) and `picking` (mouse strokes) both hand their updates
over through this one class.
"""

from __future__ import annotations

import asyncio
import threading
from collections.abc import Mapping

__all__ = ["MainLoopScheduler", "running_loop"]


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

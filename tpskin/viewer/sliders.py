"""Sliders: `interact`, `Interactive`, the Play control, and the hand-over of updates to the kernel's main loop."""

from __future__ import annotations

import asyncio
import collections
import math
import sys
import threading
import time
import weakref
from collections.abc import Callable, Mapping

import numpy as np

from . import _trame_internals
from .figure import Figure
from .scheduler import ComputeThenDraw, MainLoopScheduler

__all__ = [
    "SHOW_EVERY",
    "Interactive",
    "PlayClock",
    "draw_report",
    "interact",
    "make_slider",
    "nice_step",
    "thread_report",
]


#: Seconds between two positions of a played slider sent to the page; the figure draws every frame.
SHOW_EVERY = 0.1


class PlayClock:
    """Play a slider in the animation's own time, on the kernel's clock, dropping the frames it is late for.

    The ``ipywidgets.Play`` control gives the buttons (play / pause, stop, repeat); the clock runs here,
    in the kernel's main loop, not in the browser: a browser-side Play sends one message per frame,
    and each message makes the kernel go busy and idle, which JupyterLab shows (status bar, tab icon)
    at a cost for the browser (measured in ``benchmarks/README.md``, playback). While playing, every
    ``1 / fps`` seconds the clock sets the slider to the animation's time now,
    ``start + speed * (seconds since play was pressed)``, and the figure draws it (through
    `MainLoopScheduler`, which merges what it has no time for). A frame that comes late is dropped,
    never queued: the animation keeps its own time and a slow machine shows fewer pictures. The
    last frame is always the slider's end, exactly; then the clock stops (or, with the Play's
    repeat button on, starts again from the beginning). The page's slider is told its position
    every `SHOW_EVERY` seconds, at the end and where the clock stops, not at every frame: each
    position is a widget message that JupyterLab's page lays out and draws, and at 30 frames a
    second in a page of several live views that cost the browser about as much as the pictures
    (``benchmarks/README.md``, playback, third round). When a frame's draw takes longer than the
    time to the next frame, `Interactive` asks for that next frame as the draw starts (`prefetch`):
    its callback then runs on the worker thread meanwhile, for the time at which its own draw will
    start.

    Parameters
    ----------
    play : ipywidgets.Play
        Its ``playing``, ``repeat`` and ``value`` are read (and written when the clock stops).
    slider : ipywidgets.ValueWidget
        The slider played, from its ``min`` to its ``max``.
    fps : float
        Frames per second.
    speed : float, default 1.0
        Slider units per second of wall-clock time (1: the slider's value is the time in seconds).
    on_frame : callable, optional
        Called on the main thread after each frame's slider value is set (tests, diagnostics).

    Attributes
    ----------
    frames : int
        Frames set since the clock was made.
    starts : int
        Times the clock started playing (a short animation may be over before anyone looks).
    """

    def __init__(self, play, slider, *, fps, speed=1.0, on_frame=None):
        if not fps > 0:
            raise ValueError(f"fps must be positive, got {fps}")
        if not speed > 0:
            raise ValueError(f"speed must be positive, got {speed}")
        self.play = play
        self.slider = slider
        self.dt = 1.0 / float(fps)
        self.speed = float(speed)
        self.on_frame = on_frame
        self.frames = 0
        self.starts = 0
        self.running = False
        self._handle = None
        self._due = math.inf  # loop time of the next frame
        self._syncing = False  # the clock writes play.value itself
        self._continuous = None  # the slider's continuous_update, put back when the clock stops
        self._shown_at = -math.inf  # when the page's slider was last told its position
        try:
            self._loop = asyncio.get_running_loop()
        except RuntimeError:
            self._loop = None
        # The Play's position starts at the slider's (a time slider may start mid-clip): its stop button
        # then always moves it to its start, which rewinds the slider (`_rewind`); at 0 already, the
        # first stop after Run All changed nothing and the first Play played the clip's end only.
        play.value = self._play_index()
        me = weakref.ref(self)

        def on_playing(change):
            clock = me()
            if clock is not None:
                clock._call(clock.start if change["new"] else clock.stop)

        def on_value(change):  # the stop button sets the Play back to 0 while paused
            clock = me()
            if clock is not None and not clock._syncing and change["new"] == play.min:
                clock._call(clock._rewind)

        play.observe(on_playing, names="playing")
        play.observe(on_value, names="value")

    def _call(self, fn):
        if self._loop is None or self._loop.is_closed():
            return  # no kernel loop (a script): nothing plays
        if threading.current_thread() is threading.main_thread():
            fn()
        else:  # JupyterLab delivers widget messages on a side thread
            self._loop.call_soon_threadsafe(fn)

    def start(self):
        """Start playing from the slider's value (from its start when it is at its end)."""
        if self.running or self._loop is None:
            return
        lo, hi = float(self.slider.min), float(self.slider.max)
        value = float(self.slider.value)
        self._from = lo if value >= hi else value
        self._t0 = self._loop.time()
        self._k = 0
        self.running = True
        self.starts += 1
        # The slider's browser side snaps each value to its step and, with continuous_update, sends
        # the snapped value back: an older time, drawn again, between two frames. Off while playing.
        self._continuous = getattr(self.slider, "continuous_update", None)
        if self._continuous:
            self.slider.continuous_update = False
        self._shown_at = -math.inf
        self._tick()

    def stop(self):
        """Stop where it is (the pause button); the Play's position is set to the slider's."""
        if self._handle is not None:
            self._handle.cancel()
            self._handle = None
        if not self.running:
            return
        self.running = False
        self._sync(playing=False)

    def _rewind(self):
        if not self.running:
            self._set(float(self.slider.min))

    def _sync(self, *, playing):
        self.slider.send_state("value")  # the page's slider shows where the clock stopped
        if self._continuous:
            self.slider.continuous_update = self._continuous
            self._continuous = None
        index = self._play_index()
        self._syncing = True
        try:
            with self.play.hold_trait_notifications():
                self.play.value = index
                self.play.playing = playing
        finally:
            self._syncing = False

    def _play_index(self):
        """The Play's position (an integer between its min and max) for the slider's value now."""
        lo, hi = float(self.slider.min), float(self.slider.max)
        n = max(1, int(self.play.max) - int(self.play.min))
        fraction = min(1.0, max(0.0, (float(self.slider.value) - lo) / ((hi - lo) or 1.0)))
        return int(self.play.min) + round(n * fraction)

    def _set(self, value, *, show=True):
        if isinstance(self.slider.value, (int, np.integer)) and not isinstance(
            self.slider.value, bool
        ):
            value = int(round(value))
        if show:
            self.slider.value = value
            self._shown_at = self._loop.time() if self._loop is not None else 0.0
        else:  # the figure draws it; the page's slider hears of it a few times a second
            _trame_internals.set_value_unseen(self.slider, value)
        self.frames += 1
        if self.on_frame is not None:
            self.on_frame(value)

    def prefetch(self, *, lead):
        """Set the next frame now if it is due within ``lead`` seconds, for the time it will be drawn.

        `Interactive` calls this just before it draws a frame, ``lead`` being how long its draws take:
        the next frame's callback then runs on its worker thread while this one is drawn, instead of
        waiting for the main thread, and shows the animation's time at which its own draw starts
        (``lead`` seconds from now). A frame due later is left to its time.

        Parameters
        ----------
        lead : float
            Seconds from now.
        """
        if not self.running or self._handle is None or self._due > self._loop.time() + lead:
            return
        self._handle.cancel()
        self._tick(at=self._loop.time() + lead)

    def _tick(self, at=None):
        """Set the frame of the animation's time ``at`` (loop time; default now), schedule the next."""
        self._handle = None
        if not self.running:
            return
        hi = float(self.slider.max)
        now = self._loop.time()
        at = now if at is None else max(now, at)
        value = min(hi, self._from + self.speed * (at - self._t0))
        self._set(value, show=value >= hi or now - self._shown_at >= SHOW_EVERY)
        if value >= hi:
            if self.play.repeat:
                self._from, self._t0, self._k = float(self.slider.min), at + self.dt, 0
                self._schedule(self._t0)
            else:
                self.running = False
                self._sync(playing=False)
            return
        # the next frame due after this one: frames the machine had no time for are dropped, not queued
        self._k = max(self._k + 1, math.floor((at - self._t0) / self.dt) + 1)
        due = self._t0 + self._k * self.dt
        end = self._t0 + (hi - self._from) / self.speed  # the end lands exactly, not a frame late
        self._schedule(min(due, end))

    def _schedule(self, due):
        self._due = due
        self._handle = self._loop.call_at(due, self._tick)


def _one_blas_thread():
    """numpy's BLAS (and scipy's) on one thread while a slider's callback runs: a context manager.

    After a product on several threads, OpenBLAS's helper threads spin, waiting for the next one: a
    0.5 ms product of dense skinning weights every 33 ms, as a Play makes, kept 0.86-1.0 of a core
    busy (on these 2 cores), taken from the browser that shows the pictures; on one thread, 0.01-0.1.
    OpenBLAS's setting is the process's: threadpoolctl lets one thread at a time change it, so a
    callback that runs while another holds the limit leaves it alone. Finding the libraries takes
    6.5 ms in a kernel that has loaded VTK: it is done again only when new modules were imported.
    """
    global _blas_controller
    modules = len(sys.modules)
    if _blas_controller is None or _blas_controller[0] != modules:
        from threadpoolctl import ThreadpoolController

        _blas_controller = (modules, ThreadpoolController())
    return _blas_controller[1].limit(limits=1, user_api="blas")


_blas_controller = None  # (len(sys.modules) when it was made, threadpoolctl.ThreadpoolController)


def nice_step(lo, hi, value):
    """A slider step of about a hundredth of ``[lo, hi]`` on which ``value`` and ``hi`` fall exactly.

    The step is 1, 2, 2.5 or 5 times a power of ten, no larger than a fiftieth of the range, the
    largest such that ``value - lo`` and ``hi - lo`` are whole numbers of steps: a slider then starts
    at its default and reaches its end, instead of snapping to the nearest multiple (1.01 for 1.0).
    A hundredth of the range when no such step exists (within 1/10 000 of the range).

    Examples
    --------
    >>> nice_step(0.5, 2.0, 1.0), nice_step(0.0, 180.0, 45.0), nice_step(0.0, 1.0, 1 / 3)
    (0.025, 2.5, 0.01)
    """
    span = float(hi) - float(lo)
    if not span > 0:
        return 1.0
    top = math.floor(math.log10(span / 100))
    for exponent in range(top, top - 3, -1):
        for mantissa in (5, 2.5, 2, 1):
            step = mantissa * 10.0**exponent
            if step > span / 50:
                continue
            if all(
                abs(x / step - round(x / step)) < 1e-9 for x in (float(value) - float(lo), span)
            ):
                return float(f"{step:.12g}")
    return span / 100


def make_slider(name: str, spec):
    """An ipywidgets slider from `interact`'s short description of it.

    Parameters
    ----------
    name : str
        The slider's keyword in the callback; also its label unless ``spec`` gives a ``description``.
    spec : tuple, dict or ipywidgets.ValueWidget
        ``(min, max, value)`` or ``(min, max, value, step)`` (an ``IntSlider`` when all are integers, else a
        ``FloatSlider`` whose default step is `nice_step`: about a hundredth of the range, landing exactly
        on ``value`` and ``max``), a dict of slider options with
        an optional ``"kind": "int"``, or a ready widget (returned as it is).

    Returns
    -------
    ipywidgets.ValueWidget
        The slider, with ``continuous_update=True`` unless ``spec`` says otherwise.

    Examples
    --------
    >>> make_slider("angle", (0.0, 3.0, 1.0)).step
    0.05
    >>> make_slider("scale", (0.5, 2.0, 1.0)).value  # not 1.01: the steps land on the default
    1.0
    >>> type(make_slider("n", (1, 10, 3))).__name__
    'IntSlider'
    """
    import ipywidgets as widgets

    if isinstance(spec, widgets.ValueWidget):
        return spec
    if isinstance(spec, Mapping):
        spec = dict(spec)
        kind = spec.pop("kind", "float")
        cls = widgets.IntSlider if kind == "int" else widgets.FloatSlider
        spec.setdefault("description", name)
        spec.setdefault("continuous_update", True)
        return cls(**spec)
    values = tuple(spec)
    if len(values) not in (3, 4):
        raise ValueError(
            f"slider {name!r} must be (min, max, value) or (min, max, value, step), got {spec!r}"
        )
    lo, hi, value = values[:3]
    step = values[3] if len(values) == 4 else nice_step(lo, hi, value)
    if all(isinstance(v, (int, np.integer)) for v in values):
        return widgets.IntSlider(
            min=lo, max=hi, value=value, step=step or 1, description=name, continuous_update=True
        )
    return widgets.FloatSlider(
        min=lo,
        max=hi,
        value=value,
        step=step,
        description=name,
        continuous_update=True,
        readout_format=".3g",
    )


DEFAULT_FPS = 30.0  # frames per second of a Play control, unless interact is told otherwise
_NEVER_MS = 10**9  # the Play control's own timer: 11 days (setTimeout's limit is 2**31 - 1 ms)

# Every live `Interactive`, weakly (it never keeps one alive): lets a test ask a kernel where its slider
# messages arrived. Holds no state that figures share.
_INTERACTIVES: weakref.WeakSet = weakref.WeakSet()


def draw_report() -> list[dict]:
    """What each interactive figure of this kernel drew last, newest first (diagnostics, tests).

    ``[{"values": {slider: value drawn}, "sliders": {slider: value now}, "at": epoch seconds,
    "callback_ms": the callback's time, "draw_ms": moving the points, rendering and sending}, ...]``;
    after a slider stops, ``values == sliders`` once its final picture was sent. For values whose
    layers were as they are (a pose held still: nothing drawn), ``at`` is when the picture that
    shows them was sent.
    """
    report = [
        {**inter.drawn, "sliders": inter.values}
        for inter in list(_INTERACTIVES)
        if inter.drawn is not None
    ]
    return sorted(report, key=lambda r: -r["at"])


def thread_report() -> dict:
    """Where the slider messages of this kernel's interactive figures arrived, and where they were drawn.

    ``{"arrived": {thread: count}, "updated": {thread: count}}``, thread names cut at the first ``-``
    (``subshell`` for JupyterLab's side threads). Updates are always drawn on ``MainThread`` (their
    callbacks run on a ``tpskin-compute`` worker thread).
    """
    total = {"arrived": collections.Counter(), "updated": collections.Counter()}
    for inter in list(_INTERACTIVES):
        for key in total:
            total[key].update(inter.threads[key])
    return {key: dict(value) for key, value in total.items()}


class Interactive:
    """What `interact` returns: the figure, its sliders, and the last error raised by the callback.

    Parameters
    ----------
    figure : Figure
        The figure the sliders move.
    sliders : dict of str to ipywidgets.ValueWidget
        The sliders, by the keyword the callback receives their value as.
    callback : callable
        ``callback(**values)`` returns new points (see `interact`).
    target : str
        The layer moved when ``callback`` returns an array.
    play : ipywidgets.Play, optional
        A Play control shown before the sliders.

    Attributes
    ----------
    clock : PlayClock or None
        What plays the ``play`` slider (None without a Play control).
    error : str or None
        The last exception raised by ``callback`` (``"ValueError: ..."``), None after a successful update.
    threads : dict
        ``{"arrived": Counter, "updated": Counter}`` of thread names (see `thread_report`).
    """

    def __init__(self, figure, sliders, callback, *, target, play=None):
        self.figure = figure
        self.sliders = sliders
        self.callback = callback
        self.target = target
        self.play = play
        self.clock: PlayClock | None = None  # set by interact when there is a Play control
        self.error: str | None = None
        self.drawn: dict | None = None  # what the view shows: {"values": ..., "at": epoch seconds}
        # the callback on a worker thread, the picture on the main thread: the next frame is computed
        # while this one is drawn
        self._scheduler = ComputeThenDraw(self._compute, self._draw, on_draw=self._prefetch)
        self._draw_s = 0.0  # seconds the last draws took (smoothed): the Play clock's lead
        self._refitter = MainLoopScheduler(lambda _values: self.figure.refit())
        self._message = None
        self_ref = weakref.ref(self)

        # where slider messages arrived and where updates ran (thread names: counts), for diagnostics
        self.threads = {"arrived": collections.Counter(), "updated": collections.Counter()}

        def on_change(change, _name=None):
            me = self_ref()
            if me is not None:
                me.threads["arrived"][threading.current_thread().name.split("-")[0]] += 1
                me._scheduler.submit({change["owner"]._tpskin_name: change["new"]})

        for key, slider in sliders.items():
            slider._tpskin_name = key
            slider.observe(on_change, names="value")
        _INTERACTIVES.add(self)

    @property
    def values(self) -> dict:
        """The sliders' current values, ``{name: value}``."""
        return {key: s.value for key, s in self.sliders.items()}

    def _layer_updates(self, values):
        """``{layer name: (points or None, scalars or None)}`` the callback returns for ``values``."""
        with _one_blas_thread():
            result = self.callback(**values)
        if not isinstance(result, Mapping):
            result = {self.target: result}
        updates = {}
        for name, value in result.items():
            if isinstance(value, Mapping):  # {"points": ..., "scalars": ...}
                unknown = set(value) - {"points", "scalars"}
                if unknown:
                    raise ValueError(
                        f"layer {name!r}: unknown keys {sorted(unknown)}; use 'points' and 'scalars'"
                    )
                updates[name] = (value.get("points"), value.get("scalars"))
            else:
                updates[name] = (value, None)
        return updates

    def motion_samples(self, *, n_between=3, max_samples=40):
        """Slider positions that show how far the motion goes: ends, defaults, a few in between.

        Every slider at its default; each slider alone at its ends and at ``n_between`` evenly spaced
        values between them (the others at their defaults); and, when there are at most 16, every
        combination of the sliders' ends. At most ``max_samples`` of them, the single-slider ones first.

        Returns
        -------
        list of dict
            ``{slider name: value}`` for each position.
        """
        defaults = self.values
        samples = [dict(defaults)]
        ends = {}
        for key, slider in self.sliders.items():
            lo, hi = getattr(slider, "min", None), getattr(slider, "max", None)
            if (
                lo is None or hi is None
            ):  # not a range slider (a dropdown, a checkbox): its value only
                continue
            ends[key] = (lo, hi)
            for t in np.linspace(0.0, 1.0, n_between + 2):
                value = lo + t * (hi - lo)
                if isinstance(defaults[key], (int, np.integer)):
                    value = int(round(value))
                samples.append({**defaults, key: value})
        if 1 < len(ends) and 2 ** len(ends) <= 16:
            for corner in range(2 ** len(ends)):
                samples.append(
                    {**defaults, **{k: ends[k][(corner >> i) & 1] for i, k in enumerate(ends)}}
                )
        unique = []
        for sample in samples:
            if sample not in unique:
                unique.append(sample)
        return unique[:max_samples]

    def motion_bounds(self, *, time_budget=1.0):
        """Per view, the box the moving layers reach over `motion_samples` (the callback's results).

        Positions where the callback raises are left out (the error shows when a slider gets there).
        Stops sampling after ``time_budget`` seconds (a slow callback: the positions tried so far).

        Returns
        -------
        dict of int to (float, float, float, float, float, float)
            ``{view index: (xmin, xmax, ymin, ymax, zmin, zmax)}``.
        """
        start = time.perf_counter()
        boxes: dict[int, list] = {}
        for sample in self.motion_samples():
            if time.perf_counter() - start > time_budget:
                break
            try:
                updates = self._layer_updates(sample)
            except Exception:  # noqa: BLE001 - framing only; the view reports it when a slider gets there
                continue
            for name, (points, _) in updates.items():
                if points is None or name not in self.figure.layers:
                    continue
                p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
                p = p[np.all(np.isfinite(p), axis=1)]
                if len(p):
                    lo, hi = p.min(axis=0), p.max(axis=0)
                    box = (lo[0], hi[0], lo[1], hi[1], lo[2], hi[2])
                    boxes.setdefault(self.figure.layers[name].at, []).append(box)
        merged = {}
        for k, views in boxes.items():
            b = np.array(views)
            merged[k] = tuple(
                float(x) for x in np.ravel(np.column_stack([b[:, 0::2].min(0), b[:, 1::2].max(0)]))
            )
        return merged

    def _compute(self, _changed):
        """The callback's new arrays for the sliders' newest values (any thread: VTK is not touched).

        Returns ``(values, [figure updates] or None, error text or None, callback ms)``.
        """
        values = self.values  # always draw the newest position of every slider
        t0 = time.perf_counter()
        try:
            prepared = []
            for name, (points, scalars) in self._layer_updates(values).items():
                if points is None:
                    points = self.figure.layers[name].poly.points
                prepared.append(self.figure._prepare_update(name, points, scalars=scalars))
        except Exception as exc:  # shown next to the sliders; the kernel and the view stay alive
            return values, None, f"{type(exc).__name__}: {exc}", 1e3 * (time.perf_counter() - t0)
        return values, prepared, None, 1e3 * (time.perf_counter() - t0)

    def _draw(self, computed):
        """Draw what `_compute` made (main thread), or show its error."""
        if isinstance(computed, Exception):  # _compute itself failed (ComputeThenDraw hands it on)
            computed = ({}, None, f"{type(computed).__name__}: {computed}", None)
        values, prepared, error, callback_ms = computed
        self.threads["updated"][threading.current_thread().name.split("-")[0]] += 1
        if error is None:
            try:
                t1 = time.perf_counter()
                moved = [u for u in prepared if not self.figure._changes_nothing(u)]
                # every layer returned is as it is (a pose held still): the picture shown is this
                # one. A callback that returns no layer may have changed the figure itself: drawn.
                held = bool(prepared) and not moved and self.drawn is not None
                if not held:
                    for update in moved:
                        self.figure._apply_update(update)
                    self.figure.render()
                t2 = time.perf_counter()
                if not held:
                    self._draw_s += 0.3 * ((t2 - t1) - self._draw_s)
                self.drawn = {
                    "values": values,
                    "at": self.drawn["at"] if held else time.time(),  # when its picture was sent
                    "callback_ms": callback_ms,
                    "draw_ms": 1e3 * (t2 - t1),
                }
            except Exception as exc:  # shown next to the sliders; the view stays alive
                error = f"{type(exc).__name__}: {exc}"
        self.error = error
        if self._message is not None:
            self._message.value = (
                "" if error is None else f"<span style='color:#c0392b'>⚠ {error}</span>"
            )

    def _prefetch(self):
        """Before a draw: the Play clock's next frame, if due by the draw's end, is computed meanwhile."""
        if self.clock is not None:
            self.clock.prefetch(lead=self._draw_s)

    def _apply(self, changed):
        """Compute and draw now, on this thread (the first picture, `update`)."""
        self._draw(self._compute(changed))

    def update(self, **values):
        """Set slider values from code and redraw now, on this thread (what a slider drag does).

        Parameters
        ----------
        **values
            New values by slider name; sliders not named keep theirs.

        Raises
        ------
        KeyError
            If a name is not one of the sliders.
        """
        for key, value in values.items():
            if key not in self.sliders:
                raise KeyError(f"no slider named {key!r}; sliders are {sorted(self.sliders)}")
            self.sliders[key].value = value
        self._apply(values)

    def widget(self):
        """The Play control, the sliders, the figure's view and the error line, in one ``ipywidgets.VBox``.

        A "fit view" button next to the first control refits the camera (`Figure.refit`) to where the
        meshes are now; it sits above the picture, never on it.
        """
        import ipywidgets as widgets

        self._message = widgets.HTML("")
        controls = list(self.sliders.values())
        if self.play is not None:
            controls = [self.play, *controls]
        refit = widgets.Button(
            description="fit view",
            icon="expand",
            tooltip="frame the meshes where they are now",
            layout=widgets.Layout(width="auto"),
        )
        refit.on_click(lambda _button: self._refitter.submit({}))
        return widgets.VBox(
            [
                widgets.HBox([*controls[:1], refit]),
                *[widgets.HBox([c]) for c in controls[1:]],
                self.figure.widget(),
                self._message,
            ]
        )

    def show(self):
        """Display the sliders and the view (static mode: the figure's picture only)."""
        from IPython.display import display

        if self.figure.mode == "static":
            self.figure.show()
        else:
            display(self.widget())

    def _ipython_display_(self):
        self.show()


def interact(
    figure_or_mesh,
    callback: Callable,
    *,
    target=None,
    play=None,
    interval=None,
    fps=None,
    speed=1.0,
    frame_motion=True,
    **sliders,
):
    """Bind sliders to a function returning new vertex positions, and display the result.

    Parameters
    ----------
    figure_or_mesh : Figure or Mesh
        The figure to animate (its layer ``target`` is updated), or a mesh to draw in a new figure.
    callback : callable
        Called with every slider's value as keyword arguments; returns the new vertices of ``target``
        (an (n_vertices, 3) array) or a dict ``{layer name: new points}`` to move several layers; a value
        may also be a dict ``{"points": ..., "scalars": ...}`` to recolour a layer drawn with ``scalars``.
    target : str, optional
        The layer moved when ``callback`` returns an array; defaults to the figure's first layer.
    play : str, optional
        Name of a slider to drive with an ``ipywidgets.Play`` control (time, for animations): it
        plays the slider from its value to its end in the animation's own time (`PlayClock`), the
        slider's value being the time in seconds unless ``speed`` says otherwise.
    interval : float, optional
        Milliseconds between two frames of the Play control (another way to give ``fps``).
    fps : float, optional
        Frames per second of the Play control; 30 unless ``interval`` is given. A frame the machine
        has no time for is dropped: the animation keeps its time, the picture comes less often. A
        frame whose layers are all as they were (a clip holding its pose) is not drawn again: the
        picture shown is already that one, and it is sharpened once nothing moves.
    speed : float, default 1.0
        Slider units per second while playing (0.5: a slider in seconds plays at half speed).
    frame_motion : bool, default True
        Fit the camera to where the moving layers go over the sliders' range (`Interactive.motion_bounds`:
        the callback is called at the sliders' ends, defaults and a few values between), so that the
        motion never leaves the picture; a camera placed with `Figure.look_at` is kept as it is.
    **sliders
        One per keyword: ``(min, max, value)``, ``(min, max, value, step)``, a dict of slider options,
        or a ready ipywidgets slider.

    Returns
    -------
    Interactive
        Holds ``figure``, ``sliders`` and ``update(**values)``; displays itself when it ends a cell.

    Notes
    -----
    Live and image modes redraw at every slider move; static mode (no browser) draws the initial
    position only. Errors raised by ``callback`` are shown under the sliders instead of killing the view.
    A slider's move runs ``callback`` on a worker thread while the main thread draws the position
    before (`scheduler.ComputeThenDraw`): it returns arrays and must not draw or change widgets itself.
    """
    import ipywidgets as widgets

    if isinstance(figure_or_mesh, Figure):
        figure = figure_or_mesh
    else:
        figure = Figure()
        figure.add_mesh(figure_or_mesh)
    if not figure.layers:
        raise ValueError("the figure has nothing drawn in it; add a mesh first")
    target = target or next(iter(figure.layers))
    if target not in figure.layers:
        raise KeyError(f"no layer named {target!r}; this figure has {sorted(figure.layers)}")
    if not sliders:
        raise ValueError("interact needs at least one slider, e.g. angle=(0.0, 3.14, 0.0)")
    made = {key: make_slider(key, spec) for key, spec in sliders.items()}
    play_widget = None
    if play is not None:
        if play not in made:
            raise ValueError(f"play={play!r} is not one of the sliders {sorted(made)}")
        if interval is not None and fps is not None:
            raise ValueError("give the Play control's interval or its fps, not both")
        fps = 1000.0 / float(interval) if interval is not None else float(fps or DEFAULT_FPS)
        s = made[play]
        n_frames = max(1, math.ceil(round((s.max - s.min) / float(speed) * fps, 6)))
        # The kernel keeps the time (PlayClock); the control's own browser-side timer would send a
        # message every frame, so it is set never to fire (its buttons still start, pause and stop).
        play_widget = widgets.Play(
            min=0, max=n_frames, step=1, interval=_NEVER_MS, description="play"
        )
    inter = Interactive(figure, made, callback, target=target, play=play_widget)
    if play_widget is not None:
        inter.clock = PlayClock(play_widget, made[play], fps=fps, speed=speed)
    if frame_motion:
        figure.frame_motion(inter.motion_bounds())  # the whole motion stays in the picture
    inter._apply({})  # draw the initial position (errors shown, not raised)
    if inter.error is not None:
        raise RuntimeError(f"the callback failed on the sliders' initial values: {inter.error}")
    return inter

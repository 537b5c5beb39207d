"""The viewer renders real pictures off-screen and updates meshes in place."""

import statistics
import threading

import numpy as np
import pytest

from tpskin import Mesh, viewer
from tpskin.viewer import Figure
from tpskin.viewer.environment import behind_jupyterhub
from tpskin.viewer.scheduler import MainLoopScheduler


def _colours(image):
    return len(np.unique(image.reshape(-1, 3), axis=0))


@pytest.fixture
def cube():
    from tpskin import assets

    return assets.cube()


def test_cube_renders_off_screen_to_a_real_picture(cube):
    fig = Figure(window_size=(320, 240))
    fig.add_mesh(cube, edges=True)
    image = fig.image()
    fig.close()
    assert image.shape == (240, 320, 3) and image.dtype == np.uint8
    assert _colours(image) > 10, "the picture is blank or a single colour"
    background = np.all(image == 255, axis=2)
    assert 0.05 < 1 - background.mean() < 0.95, (
        "the cube should cover part of the picture, not all or nothing"
    )


def test_update_moves_points_in_place_without_new_actors(cube):
    fig = Figure(window_size=(200, 150))
    name = fig.add_mesh(cube, shading="smooth", normals="faces")
    before = fig.image()
    actors = dict(fig.plotter.actors)
    poly = fig.layers[name].poly
    fig.update(name, cube.vertices * [1.0, 1.0, 2.5])
    after = fig.image()
    assert fig.plotter.actors.keys() == actors.keys(), "update must not add actors"
    assert fig.layers[name].poly is poly
    np.testing.assert_allclose(poly.points, cube.vertices * [1.0, 1.0, 2.5])
    assert not np.array_equal(before, after)
    fig.close()


def test_update_rejects_wrong_counts_and_nan(cube):
    fig = Figure(window_size=(100, 100))
    fig.add_mesh(cube, name="cube")
    with pytest.raises(ValueError, match="has 8 points"):
        fig.update("cube", np.zeros((7, 3)))
    with pytest.raises(ValueError, match="NaN"):
        fig.update("cube", np.full((8, 3), np.nan))
    with pytest.raises(KeyError, match="no layer named 'arm'"):
        fig.update("arm", cube.vertices)
    fig.close()


def test_closed_figure_says_so(cube):
    fig = Figure(window_size=(100, 100))
    fig.add_mesh(cube)
    fig.close()
    fig.close()  # closing twice is harmless
    with pytest.raises(RuntimeError, match="closed"):
        fig.image()


def test_interact_callback_moves_mesh_and_reports_errors(cube):
    fig = Figure(window_size=(100, 100))
    fig.add_mesh(cube, name="cube")

    def stretch(height=1.0):
        if height < 0:
            raise ValueError("negative height")
        return cube.vertices * [1, 1, height]

    inter = viewer.interact(fig, stretch, height=(0.0, 3.0, 1.0))
    inter.update(height=2.0)
    np.testing.assert_allclose(fig.layers["cube"].poly.points[:, 2], cube.vertices[:, 2] * 2.0)
    inter.sliders["height"].min = -1.0
    inter.update(height=-1.0)
    assert inter.error == "ValueError: negative height"
    np.testing.assert_allclose(fig.layers["cube"].poly.points[:, 2], cube.vertices[:, 2] * 2.0)
    fig.close()


def test_scheduler_merges_bursts_and_runs_on_the_loop_thread():
    import asyncio

    seen = []

    async def main():
        sched = MainLoopScheduler(
            lambda values: seen.append((threading.current_thread().name, values))
        )

        def burst():
            for k in range(50):
                sched.submit({"angle": k})

        t = threading.Thread(target=burst, name="comm-thread")
        t.start()
        t.join()
        await asyncio.sleep(0.05)

    asyncio.run(main())
    assert seen, "no update ran"
    assert all(name == threading.main_thread().name for name, _ in seen)
    assert seen[-1][1] == {"angle": 49}, "the last value must be the one drawn"
    assert len(seen) < 50, "a burst must be merged, not replayed"


def _submitted_from_a_comm_thread(make_scheduler, n, interval):
    """Run ``make_scheduler()``'s scheduler on an asyncio loop while a thread named ``comm-thread``
    submits ``{"t": 0}`` ... ``{"t": n - 1}``, ``interval`` seconds apart; return 0.2 s after it."""
    import asyncio
    import time

    async def main():
        scheduler = make_scheduler()

        def send():
            for k in range(n):
                scheduler.submit({"t": k})
                time.sleep(interval)

        thread = threading.Thread(target=send, name="comm-thread")
        thread.start()
        while thread.is_alive():
            await asyncio.sleep(0.005)
        await asyncio.sleep(0.2)

    asyncio.run(main())


def test_compute_then_draw_computes_off_the_main_thread_while_the_last_update_is_drawn():
    """The callback's thread and the drawing thread work at once; a burst ends on its newest value."""
    import time

    from tpskin.viewer.scheduler import ComputeThenDraw

    computed, drawn = [], []

    def compute(values):
        start = time.perf_counter()
        time.sleep(0.02)  # numpy work: the GIL released
        computed.append((threading.current_thread().name, values["t"], start, time.perf_counter()))
        return values["t"]

    def draw(t):
        start = time.perf_counter()
        time.sleep(0.03)  # the render
        drawn.append((threading.current_thread().name, t, start, time.perf_counter()))

    # values faster than either stage, from a comm thread
    _submitted_from_a_comm_thread(lambda: ComputeThenDraw(compute, draw), 40, 0.004)
    assert {name for name, *_ in computed} == {"tpskin-compute"}
    assert {name for name, *_ in drawn} == {threading.main_thread().name}
    assert drawn[-1][1] == 39, "the newest value must be the last drawn"
    order = [t for _, t, *_ in drawn]
    assert order == sorted(set(order)), "drawn in order, once each"
    assert len(computed) < 20, f"{len(computed)} computations for 40 values: a burst must merge"
    # each computation after the first ran while the one before was being drawn
    draws = {t: (start, end) for _, t, start, end in drawn}
    overlapping = [
        t
        for (_, t, start, _), (_, before, *_) in zip(computed[1:], computed, strict=False)
        if before in draws and start < draws[before][1]
    ]
    assert len(overlapping) >= len(computed) // 2, (computed, drawn)


def test_compute_then_draw_hands_an_exception_to_draw_and_runs_at_once_without_a_loop():
    from tpskin.viewer.scheduler import ComputeThenDraw

    seen = []
    pipeline = ComputeThenDraw(lambda values: 1 / values["x"], seen.append)
    pipeline.submit({"x": 4})  # no running loop (a script): at once, on this thread
    pipeline.submit({"x": 0})
    assert seen[0] == 0.25 and isinstance(seen[1], ZeroDivisionError)


def test_a_dragged_slider_runs_its_callback_on_a_worker_and_draws_a_copy_on_the_main_thread(cube):
    """The callback may reuse its output array: what is drawn is the array as it was returned. It
    runs with one BLAS thread (OpenBLAS's helpers would spin between frames, taking the browser's
    core)."""
    import asyncio

    fig = Figure(window_size=(80, 60), mode="static")
    fig.add_mesh(cube, name="cube")
    from threadpoolctl import threadpool_info

    out = cube.vertices.copy()
    threads, blas = [], []

    def stretched(h=1.0):
        threads.append(threading.current_thread().name)
        blas.extend(lib["num_threads"] for lib in threadpool_info() if lib["user_api"] == "blas")
        if h < 0:
            raise ValueError("negative height")
        np.multiply(cube.vertices, [1.0, 1.0, h], out=out)  # the same buffer every call
        return out

    async def main():
        inter = viewer.interact(fig, stretched, h=(-1.0, 3.0, 1.0))
        inter.sliders["h"].value = 2.0  # what a slider message does
        for _ in range(100):
            await asyncio.sleep(0.01)
            if inter.drawn is not None and inter.drawn["values"] == {"h": 2.0}:
                break
        out[:] = 0.0  # the callback's next call would write here: the drawn points must not move
        drawn = fig.layers["cube"].poly.points.copy()
        inter.sliders["h"].value = -1.0
        for _ in range(100):
            await asyncio.sleep(0.01)
            if inter.error is not None:
                break
        return inter, drawn

    inter, drawn = asyncio.run(main())
    assert "tpskin-compute" in threads, threads
    assert blas and set(blas) == {1}, f"BLAS threads while the callback ran: {blas}"
    assert set(inter.threads["updated"]) == {"MainThread"}, inter.threads
    np.testing.assert_allclose(drawn[:, 2], cube.vertices[:, 2] * 2.0)
    np.testing.assert_allclose(fig.layers["cube"].poly.points[:, 2], cube.vertices[:, 2] * 2.0)
    assert inter.error == "ValueError: negative height"
    fig.close()


def test_mesh_round_trips_through_pyvista(cube):
    poly = cube.to_pyvista()
    back = Mesh.from_pyvista(poly)
    np.testing.assert_array_equal(back.vertices, cube.vertices)
    np.testing.assert_array_equal(back.faces, cube.faces)


def test_side_by_side_views_frame_what_each_view_shows():
    from tpskin import assets

    ball = assets.icosphere(2)
    fig = Figure(window_size=(400, 200), n_views=2, titles=["left", "right"])
    fig.add_mesh(ball, at=0)
    fig.add_mesh(
        ball.with_vertices(ball.vertices + [3.0, 0.0, 0.0]), at=1
    )  # only in the right view
    image = fig.image()
    fig.close()
    left, right = image[:, :200], image[:, 200:]
    for half in (left, right):
        assert (np.any(half < 200, axis=2)).mean() > 0.02, (
            "a view is empty: the shared camera misses its mesh"
        )
    with pytest.raises(ValueError, match="at must be a view index"):
        Figure(n_views=2).add_mesh(ball, at=2)


def test_static_show_in_a_script_displays_nothing_and_does_not_fail(cube):
    fig = viewer.show(cube, window_size=(120, 90))
    assert isinstance(fig, Figure)
    fig.close()


def test_interact_can_recolour_and_look_at_frames_a_close_up(cube):
    fig = Figure(window_size=(160, 120))
    fig.add_mesh(cube, name="cube", scalars=cube.vertices[:, 2])

    def colour_by(axis=2):
        return {"cube": {"scalars": cube.vertices[:, int(axis)]}}

    inter = viewer.interact(fig, colour_by, axis=(0, 2, 2))
    inter.update(axis=0)
    np.testing.assert_allclose(fig.layers["cube"].poly.point_data["values"], cube.vertices[:, 0])
    fig.look_at(cube.vertices[7], direction=(-1.0, -1.0, -1.0), distance=0.8)
    close = fig.image()
    assert _colours(close) > 5
    with pytest.raises(ValueError, match="direction must be a non-zero vector"):
        fig.look_at([0, 0, 0], direction=(0, 0, 0))
    fig.close()


def test_smooth_shading_interpolates_and_flat_does_not():
    from tpskin import assets

    ball = assets.icosphere(1)
    pictures = {}
    for shading in ("flat", "smooth"):
        fig = Figure(window_size=(160, 160))
        name = fig.add_mesh(ball, shading=shading, edges=False)
        assert fig.layers[name].actor.prop.interpolation.name.lower() == (
            "flat" if shading == "flat" else "gouraud"
        )
        pictures[shading] = fig.image()
        fig.close()
    # a flat-shaded icosphere has few distinct colours (one per face), a smooth one many gradients
    assert _colours(pictures["smooth"]) > 2 * _colours(pictures["flat"])


def test_jupyterhub_prefix_routes_live_views_through_the_proxy(monkeypatch):
    import pyvista as pv

    theme = pv.global_theme.trame
    before = (theme.server_proxy_enabled, theme.server_proxy_prefix)
    monkeypatch.delenv("PYVISTA_TRAME_SERVER_PROXY_PREFIX", raising=False)
    monkeypatch.setenv("JUPYTERHUB_SERVICE_PREFIX", "/user/alice/")
    try:
        behind_jupyterhub()
        assert theme.server_proxy_enabled and theme.server_proxy_prefix == "/user/alice/proxy/"
    finally:
        theme.server_proxy_enabled, theme.server_proxy_prefix = before


def test_display_mode_can_be_forced_and_rejects_typos(monkeypatch):
    monkeypatch.setenv("TPSKIN_VIEWER", "image")
    assert viewer.display_mode() == "image"
    monkeypatch.setenv("TPSKIN_VIEWER", "lvie")
    with pytest.raises(ValueError, match="TPSKIN_VIEWER must be one of"):
        viewer.display_mode()


def test_only_the_viewer_pulls_in_pyvista_vtk_and_widgets():
    import subprocess
    import sys

    code = (
        "import sys, tpskin, tpskin.checks, tpskin.grading, tpskin.edition, tpskin.cli\n"
        "print(sorted(m for m in sys.modules if m.split('.')[0] in "
        "('pyvista', 'vtkmodules', 'trame', 'trame_vtk', 'ipywidgets') or m == 'tpskin.viewer'))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]", f"the maths modules imported {out.stdout.strip()}"


def test_the_viewer_package_keeps_its_public_names():
    from tpskin.viewer import environment, figure, picking, sliders

    assert viewer.Figure is figure.Figure and viewer.show is figure.show
    assert viewer.interact is sliders.interact and viewer.Interactive is sliders.Interactive
    assert viewer.thread_report is sliders.thread_report
    assert viewer.PickHandler is picking.PickHandler and viewer.Pick is picking.Pick
    assert viewer.display_mode is environment.display_mode
    assert set(viewer.__all__) <= set(dir(viewer))
    with pytest.raises(TypeError):
        viewer.show(np.zeros((3, 3)), [[0, 1, 2]], (100, 100))  # options are keyword-only


def test_image_shows_an_update_made_without_render():
    from tpskin import assets

    fig = Figure(window_size=(120, 90))
    sphere = assets.icosphere(2)
    fig.add_mesh(sphere, name="s")
    before = fig.image()
    fig.update("s", sphere.vertices * [1.0, 0.3, 1.0], render=False)
    after = fig.image()
    fig.close()
    assert (before != after).any(axis=2).mean() > 0.02


def _border_is_background(image):
    edges = [image[0], image[-1], image[:, 0], image[:, -1]]
    return all(np.all(edge == 255) for edge in edges)


def test_interact_frames_the_whole_motion_of_its_sliders(cube):
    """00's stretched cube: at the top of the slider's range it still fits in the picture."""

    def stretched(height=1.0):
        new = cube.vertices * [1.0, 1.0, height]
        return {"cube": new, "corners": new}

    framed = {}
    for frame_motion in (False, True):
        fig = Figure(window_size=(200, 140))
        fig.add_mesh(cube, name="cube")
        fig.add_points(cube.vertices, name="corners", size=8)
        fig.set_view("oblique")  # framed on the cube as it is drawn first, as 00 does
        inter = viewer.interact(fig, stretched, frame_motion=frame_motion, height=(0.2, 3.0, 1.0))
        inter.update(height=3.0)
        framed[frame_motion] = _border_is_background(fig.image())
        inter.update(height=1.0)
        assert _colours(fig.image()) > 5
        fig.close()
    assert framed == {False: False, True: True}, "the tall cube must stay inside the frame"


def test_motion_samples_cover_ends_defaults_and_values_between(cube):
    fig = Figure(window_size=(100, 100))
    fig.add_mesh(cube, name="cube")
    seen = []

    def move(a=0.5, b=2):
        seen.append((a, b))
        return cube.vertices + [a, b, 0.0]

    inter = viewer.interact(fig, move, a=(0.0, 1.0, 0.5), b=(0, 4, 2))
    assert seen[-1] == (0.5, 2), "the figure ends at the sliders' defaults"
    samples = inter.motion_samples()
    assert {"a": 0.5, "b": 2} in samples and {"a": 1.0, "b": 4} in samples
    assert {"a": 0.25, "b": 2} in samples and {"a": 0.5, "b": 3} in samples
    assert all(isinstance(s["b"], int) for s in samples)
    bounds = inter.motion_bounds()[0]
    np.testing.assert_allclose(bounds[0::2], cube.vertices.min(axis=0) + [0.0, 0.0, 0.0])
    np.testing.assert_allclose(bounds[1::2], cube.vertices.max(axis=0) + [1.0, 4.0, 0.0])
    fig.close()


def test_a_look_at_close_up_is_not_refitted_by_interact(cube):
    fig = Figure(window_size=(100, 100))
    fig.add_mesh(cube, name="cube")
    fig.look_at(cube.vertices[7], direction=(-1.0, -1.0, -1.0), distance=0.8)
    camera = fig.plotter.camera
    before = [camera.position, camera.focal_point, camera.view_angle]
    viewer.interact(fig, lambda h=1.0: cube.vertices * [1, 1, h], h=(0.5, 3.0, 1.0))
    after = [camera.position, camera.focal_point, camera.view_angle]
    for a, b in zip(after, before, strict=True):
        np.testing.assert_allclose(a, b)
    fig.close()


def test_a_frame_that_changes_nothing_is_not_drawn_again(cube):
    """A clip holding its pose (the elbow bend's last half second): no render and no picture for it,
    the frame still counts as drawn (the draw report has its values); new points or new colours draw."""
    fig = Figure(window_size=(100, 100))
    fig.add_mesh(cube, name="cube", scalars=np.zeros(cube.n_vertices), clim=(0, 1))

    def bend(t=0.0, colour=0.0):
        return {
            "cube": {
                "points": cube.vertices * [1, 1, 1 + min(t, 1.0)],
                "scalars": np.full(cube.n_vertices, colour),
            }
        }

    inter = viewer.interact(fig, bend, t=(0.0, 2.0, 0.0, 0.1), colour=(0.0, 1.0, 0.0, 0.1))
    renders = []
    render = fig.render
    fig.render = lambda: (renders.append(inter.values["t"]), render())
    for t in (0.5, 1.0, 1.5, 2.0):  # the pose holds from t = 1 on
        inter.update(t=t)
        assert inter.drawn["values"]["t"] == t and inter.error is None
        if t == 1.0:
            sent = inter.drawn["at"]
    assert renders == [0.5, 1.0]
    assert inter.drawn["at"] == sent, "a held pose's picture is the one sent at t = 1"
    inter.update(colour=0.5)  # the same points, other colours
    inter.update(t=0.2)
    assert renders == [0.5, 1.0, 2.0, 0.2]
    np.testing.assert_allclose(fig.layers["cube"].poly.points[:, 2], cube.vertices[:, 2] * 1.2)

    # a callback that changes the figure itself and returns no layer
    def recolour(colour=0.0):
        fig.update("cube", fig.layers["cube"].poly.points, scalars=np.full(8, colour), render=False)
        return {}

    again = viewer.interact(fig, recolour, colour=(0.0, 1.0, 0.0, 0.1))
    renders.clear()
    again.update(colour=0.7)
    assert renders and again.error is None
    fig.close()


def test_a_slow_update_skips_to_the_newest_value_instead_of_queueing():
    """A Play control or a drag faster than the updates: no backlog, the last value is drawn at the end."""
    import time

    runs = []

    def slow(values):
        runs.append((time.perf_counter(), values["t"]))
        time.sleep(0.03)  # an update that takes longer than a frame slot

    # a 200 frames/s clock on another thread, as comm messages arrive
    _submitted_from_a_comm_thread(lambda: MainLoopScheduler(slow, min_gap=0.01), 60, 0.005)
    assert runs[-1][1] == 59, "the last value must be drawn"
    assert len(runs) < 30, f"{len(runs)} updates for 60 values: stale ones must be skipped"
    starts = [t for t, _ in runs]
    assert all(b - a >= 0.03 + 0.009 for a, b in zip(starts, starts[1:], strict=False))


def _clock_run(coroutine):
    import asyncio

    return asyncio.run(coroutine())


def _play_and_slider(lo=0.0, hi=0.6, value=0.0, n_frames=18):
    import ipywidgets as widgets

    play = widgets.Play(min=0, max=n_frames, step=1, interval=10**9)
    slider = widgets.FloatSlider(min=lo, max=hi, value=value, step=0.05, continuous_update=True)
    return play, slider


def test_the_play_clock_keeps_the_animations_time_and_ends_on_its_last_time():
    import asyncio
    import time

    from tpskin.viewer.sliders import PlayClock

    play, slider = _play_and_slider()
    frames = []

    async def main():
        clock = PlayClock(
            play, slider, fps=50, on_frame=lambda v: frames.append((time.perf_counter(), v))
        )
        start = time.perf_counter()
        play.playing = True  # what the play button does
        assert slider.continuous_update is False, "no snapped echo from the browser while playing"
        while clock.running and time.perf_counter() - start < 5:
            await asyncio.sleep(0.01)
        return clock, start

    clock, start = _clock_run(main)
    values = [v for _, v in frames]
    assert values[-1] == 0.6 == slider.value, "the last frame is the slider's end, exactly"
    assert all(b > a for a, b in zip(values, values[1:], strict=False)), "time only goes forward"
    assert not play.playing and play.value == play.max, "the Play control shows it has ended"
    assert slider.continuous_update is True, "the slider's own setting is back"
    assert clock.starts == 1
    # the animation's own time: each frame shows the time elapsed since play was pressed
    lags = [abs(v - (t - start)) for t, v in frames[:-1]]
    assert max(lags) < 0.1, f"frames shown up to {max(lags):.3f} s off the animation's time"
    assert 20 <= len(frames) <= 32, f"{len(frames)} frames for 0.6 s at 50 frames/s"


def test_the_play_clock_tells_the_page_its_slider_a_few_times_a_second_and_the_end(page_comm):
    """The figure draws every frame; the page's slider gets a position every SHOW_EVERY seconds,
    the last one, and where a pause stops it (each is a message JupyterLab lays out and draws)."""
    import asyncio
    import time

    from tpskin.viewer.sliders import SHOW_EVERY, PlayClock

    play, slider = _play_and_slider(hi=0.6)
    page = slider.comm = page_comm
    drawn = []

    async def main(until):
        clock = PlayClock(play, slider, fps=50, on_frame=drawn.append)
        start = time.perf_counter()
        play.playing = True
        while clock.running and time.perf_counter() - start < until:
            await asyncio.sleep(0.01)
        play.playing = False
        await asyncio.sleep(0.01)
        return clock

    _clock_run(lambda: main(5.0))
    assert drawn[-1] == 0.6 == page.values[-1], "the page's slider shows the end"
    assert len(drawn) >= 20, drawn
    assert page.values[0] == drawn[0], "the first frame is shown"
    assert set(page.values) <= set(drawn)
    assert len(page.values) <= 0.6 / SHOW_EVERY + 3, (len(page.values), len(drawn))

    page.values.clear()
    slider.value = 0.0
    drawn.clear()
    _clock_run(lambda: main(0.25))  # paused mid-clip
    assert 0.0 < slider.value < 0.6
    assert page.values[-1] == slider.value, "the page's slider shows where the clock paused"


def test_the_play_clock_drops_the_frames_it_has_no_time_for():
    import asyncio
    import time

    from tpskin.viewer.sliders import PlayClock

    play, slider = _play_and_slider()
    frames = []

    def slow_draw(value):  # a picture that takes 5 frame slots (100 ms at 50 frames/s)
        frames.append(value)
        time.sleep(0.1)

    async def main():
        clock = PlayClock(play, slider, fps=50, on_frame=slow_draw)
        start = time.perf_counter()
        play.playing = True
        while clock.running and time.perf_counter() - start < 10:
            await asyncio.sleep(0.01)
        return time.perf_counter() - start

    took = _clock_run(main)
    assert frames[-1] == 0.6
    # 30 frames would take 3 s if they queued; dropping keeps the clip's 0.6 s (plus one slow frame)
    assert len(frames) <= 10, f"{len(frames)} frames drawn: late ones must be dropped"
    assert took < 1.5, f"the 0.6 s clip took {took:.2f} s: frames queued up"


def test_the_play_clock_sets_its_next_frame_early_for_the_time_it_will_be_drawn():
    """As a draw starts, the clock sets the next frame: it is computed while this one is drawn."""
    import asyncio
    import time

    from tpskin.viewer.scheduler import ComputeThenDraw
    from tpskin.viewer.sliders import PlayClock

    play, slider = _play_and_slider(hi=0.8)
    draws = []

    async def main():
        loop = asyncio.get_running_loop()

        def compute(values):  # the callback: 20 ms of numpy
            time.sleep(0.02)
            return values["t"]

        def draw(value):  # the render: 45 ms, longer than a frame at 25 frames/s
            draws.append((loop.time(), value))
            time.sleep(0.045)

        clock = PlayClock(play, slider, fps=25)
        pipeline = ComputeThenDraw(compute, draw, on_draw=lambda: clock.prefetch(lead=0.045))
        clock.on_frame = lambda value: pipeline.submit({"t": value})  # what Interactive does
        start = loop.time()
        play.playing = True
        while clock.running and time.perf_counter() - start < 5:
            await asyncio.sleep(0.005)
        await asyncio.sleep(0.1)
        return start

    start = _clock_run(main)
    values = [v for _, v in draws]
    assert values[-1] == 0.8 == slider.value, "the last frame is the slider's end, exactly"
    assert all(b > a for a, b in zip(values, values[1:], strict=False)), "time only goes forward"
    # one draw after the other: each frame was computed while the one before was drawn (45-50 ms
    # apart). Medians: a test running beside others (./workbook test's first pass) may have one draw
    # held up, which says nothing of the clock
    gaps = [b - a for (a, _), (b, _) in zip(draws[1:], draws[2:-1], strict=False)]
    assert gaps and statistics.median(gaps) < 0.056, (
        f"draws {gaps} s apart: frames waited for draws"
    )
    # and each shows the clip's time at which its draw starts (without `prefetch`: 55 ms earlier)
    offsets = [v - (t - start) for t, v in draws[2:-1]]
    assert statistics.median([abs(o) for o in offsets]) < 0.015, offsets


def test_pause_resume_repeat_and_stop_of_the_play_clock():
    import asyncio

    from tpskin.viewer.sliders import PlayClock

    play, slider = _play_and_slider(hi=0.3)
    seen = []

    async def main():
        clock = PlayClock(play, slider, fps=50, on_frame=seen.append)
        play.playing = True
        await asyncio.sleep(0.12)
        play.playing = False  # pause
        paused_at = slider.value
        await asyncio.sleep(0.1)
        assert slider.value == paused_at and not clock.running, "a paused clock sets nothing"
        assert 0.0 < paused_at < 0.3
        n = len(seen)
        play.playing = True  # resume: from where it paused
        await asyncio.sleep(0.03)
        assert seen[n] >= paused_at
        play.repeat = True  # at the end, again from the start
        await asyncio.sleep(0.4)
        assert 0.3 in seen and any(v < paused_at for v in seen[seen.index(0.3) :])
        assert clock.running
        play.playing = False  # the stop button: pause, then the Play back to its start
        play.value = play.min
        await asyncio.sleep(0.02)
        assert slider.value == 0.0 and not clock.running

    _clock_run(main)


def test_the_first_stop_rewinds_a_time_slider_that_starts_mid_clip():
    """A time slider starting mid-clip (1.5 s of 2): the Play's stop button must bring it to 0.

    The Play's position started at 0 whatever the slider's: the browser's stop, setting it to 0,
    changed nothing, and the first Play after Run All played only the clip's last half second.
    """
    import asyncio

    from tpskin.viewer.sliders import PlayClock

    play, slider = _play_and_slider(hi=2.0, value=1.5, n_frames=40)

    async def main():
        clock = PlayClock(play, slider, fps=20)  # noqa: F841 - kept alive: its observers hold it weakly
        assert play.value == 30, "the Play's position is the slider's (1.5 s of 2 s, 40 frames)"
        play.value = play.min  # what the stop button sends
        await asyncio.sleep(0.02)
        return slider.value

    assert _clock_run(main) == 0.0, "the stop button did not rewind the slider"


def test_interact_plays_its_time_slider_with_the_kernels_clock(cube):
    fig = Figure(window_size=(100, 100))
    fig.add_mesh(cube, name="cube")
    inter = viewer.interact(
        fig, lambda t=0.0: cube.vertices * [1, 1, 1 + t], t=(0.0, 1.2, 0.0, 0.01), play="t", fps=25
    )
    assert inter.clock is not None and inter.clock.slider is inter.sliders["t"]
    assert inter.clock.dt == pytest.approx(0.04)
    assert inter.play.max == 30, "one Play position per frame"
    with pytest.raises(ValueError, match="interval or its fps"):
        viewer.interact(
            fig, lambda t=0.0: cube.vertices, t=(0.0, 1.0, 0.0), play="t", fps=25, interval=40
        )
    fig.close()


def test_a_removed_layer_can_be_drawn_again_and_a_static_figure_stays_off_screen(cube):
    fig = Figure(window_size=(120, 90), mode="static")
    assert fig.mode == "static" and fig.plotter.off_screen
    fig.add_mesh(cube, name="cube", normals="faces")
    n_actors = len(fig.plotter.actors)
    fig.remove("cube")
    assert "cube" not in fig.layers and len(fig.plotter.actors) == n_actors - 2
    assert _colours(fig.image()) == 1, "nothing drawn once the only layer is removed"
    fig.add_mesh(cube, name="cube")  # the name is free again
    assert _colours(fig.image()) > 10
    with pytest.raises(KeyError, match="no layer named 'arm'"):
        fig.remove("arm")
    fig.close()
    with pytest.raises(ValueError, match="mode must be"):
        Figure(mode="stattic")


def test_refit_frames_a_mesh_that_moved_out_of_the_picture_and_keeps_the_direction(cube):
    fig = Figure(window_size=(160, 120), mode="static")
    fig.add_mesh(cube, name="cube")
    fig.image()
    camera = fig.plotter.camera
    direction = np.subtract(camera.focal_point, camera.position)
    fig.update("cube", cube.vertices + [0.0, 0.0, 6.0])  # out of the top of the picture
    gone = fig.image()
    assert _colours(gone) <= 2, "the moved cube should have left the picture"
    fig.refit()
    back = fig.image()
    assert _colours(back) > 10, "refit must bring the cube back into the picture"
    new_direction = np.subtract(camera.focal_point, camera.position)
    np.testing.assert_allclose(
        new_direction / np.linalg.norm(new_direction),
        direction / np.linalg.norm(direction),
        atol=1e-9,
    )
    fig.close()


def test_interacts_widget_has_a_fit_view_button_above_the_picture(cube):
    import ipywidgets as widgets

    fig = Figure(window_size=(100, 100), mode="image")
    fig.add_mesh(cube, name="cube")
    inter = viewer.interact(fig, lambda h=1.0: cube.vertices * [1, 1, h], h=(0.5, 3.0, 1.0))
    box = inter.widget()
    first_row = box.children[0]
    buttons = [w for w in first_row.children if isinstance(w, widgets.Button)]
    assert [b.description for b in buttons] == ["fit view"]
    assert box.children.index(first_row) < box.children.index(fig.widget()), "above the view"
    fig.close()


# ---------------------------------------------------------------------- picking (Figure.on_pick)
@pytest.fixture
def arm_figure():
    """A live-mode figure of the arm seen from the front (-y), as a notebook shows it (no browser needed)."""
    from tpskin import assets

    arm = assets.arm(n_around=24, n_rings=49, radius=0.2)
    fig = Figure(window_size=(600, 400), mode="live")
    fig.add_mesh(arm, name="arm")
    fig.add_points([[0.0, 0.0, 0.5]], name="dot")
    fig.set_view("xz")
    fig.plotter.iren.initialize()  # as showing the live view does (the interactor then takes events)
    yield fig, arm
    fig.close()


def _display(fig, point):
    """Where ``point`` lands in the render window, in pixels from the lower left (VTK's projection)."""
    renderer = fig.plotter.renderer
    renderer.SetWorldPoint(*point, 1.0)
    renderer.WorldToDisplay()
    x, y, _ = renderer.GetDisplayPoint()
    return int(round(x)), int(round(y))


def _mouse(fig, action, x, y):
    """What the browser's press, drag and release become in the kernel: events of the VTK interactor."""
    iren = fig.plotter.iren.interactor
    iren.SetEventInformation(int(x), int(y), 0, 0, "\0", 0)
    {
        "press": iren.LeftButtonPressEvent,
        "move": iren.MouseMoveEvent,
        "release": iren.LeftButtonReleaseEvent,
    }[action]()


def _drag(fig, points, *, steps=None):
    (x0, y0), (x1, y1) = points
    steps = steps or 12
    _mouse(fig, "press", x0, y0)
    for t in np.linspace(0.0, 1.0, steps)[1:]:
        _mouse(fig, "move", x0 + t * (x1 - x0), y0 + t * (y1 - y0))
    _mouse(fig, "release", x1, y1)


def test_the_picked_vertex_is_the_one_the_camera_projects_under_the_mouse(arm_figure):
    fig, arm = arm_figure
    handler = fig.on_pick(lambda pick: None)
    facing = np.flatnonzero(arm.vertices[:, 1] < -0.19)  # on the side the camera looks at (-y)
    facing = facing[(arm.vertices[facing, 0] > 0.05) & (arm.vertices[facing, 0] < 1.95)]
    for vertex in facing[:: max(1, len(facing) // 15)]:
        layer, picked, point = handler.pick(*_display(fig, arm.vertices[vertex]))
        assert layer == "arm"
        assert picked == vertex, (vertex, picked, arm.vertices[vertex], point)
        assert np.linalg.norm(np.subtract(point, arm.vertices[vertex])) < 0.02
    # a vertex hidden behind the front: the front is picked
    back = np.flatnonzero(arm.vertices[:, 1] > 0.19)[10]
    layer, picked, _ = handler.pick(*_display(fig, arm.vertices[back]))
    assert arm.vertices[picked, 1] < 0
    assert handler.pick(5, 5) is None  # the background
    # a layer moved in place is picked where it is drawn now
    fig.update("arm", arm.vertices + [0.0, 0.0, 0.3], render=False)
    moved = facing[len(facing) // 2]
    assert handler.pick(*_display(fig, arm.vertices[moved] + [0.0, 0.0, 0.3]))[1] == moved


def test_a_drag_on_the_mesh_picks_along_it_and_a_drag_beside_it_turns_the_camera(arm_figure):
    fig, arm = arm_figure
    calls = []
    handler = fig.on_pick(calls.append)
    assert handler.available and "click or drag on the arm" in handler.message
    camera = fig.plotter.camera_position
    start, end = _display(fig, [0.3, -0.2, 0.0]), _display(fig, [1.7, -0.2, 0.0])
    _drag(fig, (start, end))
    assert fig.plotter.camera_position == camera, "a stroke on the mesh must not turn the camera"
    # no running loop (a script): each position is handed over at once, on this (main) thread; a move
    # far from the last is picked along the way (every STROKE_STEP pixels), so the stroke has no gap
    n = handler.picks
    assert n == handler.calls == len(calls) and n >= 12
    assert handler.threads == {"MainThread": n}
    assert [c.start for c in calls] == [True] + [False] * (n - 1)
    assert len({c.stroke for c in calls}) == 1
    x = arm.vertices[[c.vertex for c in calls], 0]
    assert abs(x[0] - 0.3) < 0.05 and abs(x[-1] - 1.7) < 0.05 and np.all(np.diff(x) >= 0)
    spacing = np.diff(np.unique(arm.vertices[:, 0])).max()
    assert np.diff(x).max() <= 2 * spacing + 1e-9, "a gap in the stroke"
    assert {c.layer for c in calls} == {"arm"}
    # beside the arm: the camera turns, nothing is picked
    _drag(fig, ((300, 380), (400, 380)))
    assert fig.plotter.camera_position != camera
    assert handler.picks == n
    # a second stroke: a new stroke number, start again
    _drag(fig, (_display(fig, [1.0, -0.2, 0.0]), _display(fig, [1.0, -0.2, 0.0])), steps=2)
    assert calls[-1].stroke == calls[0].stroke + 1 and calls[-2].start


def test_positions_picked_while_the_callback_waits_merge_into_one_call_per_stroke(arm_figure):
    import asyncio

    fig, arm = arm_figure
    calls = []

    async def main():
        fig.on_pick(calls.append)  # made in the kernel's loop, as a notebook cell does
        a, b, c = (_display(fig, [x, -0.2, 0.0]) for x in (0.3, 1.0, 1.7))
        # a burst, as the messages of a fast drag that reach the kernel before it can paint
        _drag(fig, (a, b), steps=8)
        _drag(fig, (b, c), steps=8)
        await asyncio.sleep(0.05)

    asyncio.run(main())
    assert [len(c.vertices) > 1 for c in calls] == [True, True], calls
    first, second = calls
    assert first.start and second.start and second.stroke == first.stroke + 1
    x1, x2 = arm.vertices[list(first.vertices), 0], arm.vertices[list(second.vertices), 0]
    assert np.all(np.diff(x1) > 0) and np.all(np.diff(x2) > 0)  # in order, no vertex twice in a row
    assert abs(x1[0] - 0.3) < 0.05 and abs(x1[-1] - 1.0) < 0.05 and abs(x2[-1] - 1.7) < 0.05
    assert first.vertex == first.vertices[-1]


def test_an_inactive_picker_lets_the_mouse_turn_the_camera_and_close_gives_the_camera_back(
    arm_figure,
):
    fig, _ = arm_figure
    calls, looking = [], [True]
    before = fig.plotter.iren.style
    handler = fig.on_pick(calls.append, layers="arm", active=lambda: not looking[0])
    camera = fig.plotter.camera_position
    on_arm = (_display(fig, [0.8, -0.2, 0.0]), _display(fig, [1.2, -0.2, 0.0]))
    _drag(fig, on_arm)
    assert not calls and fig.plotter.camera_position != camera
    looking[0] = False
    fig.set_view("xz")
    _drag(fig, on_arm)
    assert calls and calls[0].start
    handler.close()
    assert fig.plotter.iren.style is before and not handler.available
    n = len(calls)
    _drag(fig, on_arm)
    assert len(calls) == n


def test_a_failing_pick_callback_is_reported_and_the_next_one_runs(arm_figure):
    fig, _ = arm_figure
    seen = []

    def callback(pick):
        seen.append(pick.vertex)
        if len(seen) == 1:
            raise ValueError("bone 7 is not a bone")

    handler = fig.on_pick(callback)
    point = _display(fig, [1.0, -0.2, 0.0])
    _drag(fig, (point, point), steps=2)
    assert handler.error is None and len(seen) == 2  # the second call succeeded
    _mouse(fig, "press", *point)
    seen.clear()
    handler.callback = lambda pick: 1 / 0
    _mouse(fig, "move", *point)
    _mouse(fig, "release", *point)
    assert handler.error.startswith("ZeroDivisionError")


@pytest.mark.parametrize("mode", ["image", "static"])
def test_on_pick_without_a_live_view_says_so_in_one_line_and_picks_nothing(mode, cube):
    fig = Figure(window_size=(200, 150), mode=mode)
    fig.add_mesh(cube, name="cube")
    fig.add_lines([[[0, 0, 0], [1, 1, 1]]], name="axis")
    handler = fig.on_pick(lambda pick: pytest.fail("nothing can be picked here"))
    assert not handler.available
    assert mode in handler.message and "sliders" in handler.message
    assert "\n" not in handler.message
    assert handler.pick(100, 75) is None
    with pytest.raises(ValueError, match="only meshes can be picked; 'axis' is a lines layer"):
        fig.on_pick(print, layers=["axis"])
    with pytest.raises(KeyError, match="no layer named 'arm'"):
        fig.on_pick(print, layers="arm")
    fig.close()


def test_the_browsers_mouse_messages_reach_the_picker(arm_figure):
    """trame-vtk hands each mouse message of a server-rendered view to vtkWebApplication's
    HandleInteractionEvent (x, y as fractions of the view): the route of a real drag."""
    pytest.importorskip("trame_vtk")
    from vtkmodules.vtkWebCore import vtkWebApplication, vtkWebInteractionEvent

    fig, arm = arm_figure
    calls = []
    fig.on_pick(calls.append)
    app = vtkWebApplication()
    width, height = fig.plotter.render_window.GetSize()

    def send(x, y, left):
        event = vtkWebInteractionEvent()
        event.SetButtons(vtkWebInteractionEvent.LEFT_BUTTON if left else 0)
        event.SetX(x / width)
        event.SetY(y / height)
        app.HandleInteractionEvent(fig.plotter.render_window, event)

    (x0, y0), (x1, y1) = _display(fig, [0.4, -0.2, 0.0]), _display(fig, [1.6, -0.2, 0.0])
    send(x0, y0, True)
    for t in np.linspace(0, 1, 10)[1:]:
        send(x0 + t * (x1 - x0), y0 + t * (y1 - y0), True)
    send(x1, y1, False)
    x = arm.vertices[[c.vertex for c in calls], 0]
    assert calls[0].start and abs(x[0] - 0.4) < 0.05 and abs(x[-1] - 1.6) < 0.05


def test_the_empty_wasm_folder_is_this_users_own_even_if_another_user_took_the_name(
    tmp_path, monkeypatch
):
    """A classmate's /tmp/tpskin-no-vtk-wasm-<uid>, made first and open to all, is never pointed at."""
    import os
    import stat
    import tempfile

    from tpskin.viewer import environment

    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    taken = tmp_path / f"tpskin-no-vtk-wasm-{os.getuid()}"
    taken.mkdir()
    taken.chmod(0o777)
    monkeypatch.delenv("VTK_WASM_DIR_OVERRIDE", raising=False)
    environment.no_wasm_download()
    folder = os.environ["VTK_WASM_DIR_OVERRIDE"]
    assert folder != str(taken) and os.path.dirname(folder) == str(tmp_path)
    assert stat.S_IMODE(os.stat(folder).st_mode) == 0o700 and not os.listdir(folder)


def test_the_viewer_has_no_import_circle():
    """No module of tpskin/viewer imports, even inside a function, one that imports it back."""
    import ast
    from pathlib import Path

    folder = Path(viewer.__file__).parent
    modules = {path.stem: path for path in folder.glob("*.py")}
    imports = {}
    for name, path in modules.items():
        found = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.level == 1:
                found.update(
                    [node.module.split(".")[0]] if node.module else [a.name for a in node.names]
                )
            elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith(
                "tpskin.viewer."
            ):
                found.add(node.module.split(".")[2])
            elif isinstance(node, ast.Import):
                found.update(
                    a.name.split(".")[2] for a in node.names if a.name.startswith("tpskin.viewer.")
                )
        imports[name] = found & set(modules)
    assert (
        "scheduler" in imports["sliders"] and "scheduler" in imports["picking"]
    )  # the scan sees imports

    def reaches(start, goal, seen=()):
        return any(
            d == goal or (d not in seen and reaches(d, goal, (*seen, d))) for d in imports[start]
        )

    circles = sorted(name for name in modules if reaches(name, name))
    assert circles == [], f"import circle through {circles}: {imports}"


@pytest.mark.parametrize("direction", [(0.0, -1.0, 0.0), (0.45, 1.0, -0.35), (-1.0, 0.2, -0.6)])
def test_frame_fits_the_points_it_is_given_and_only_those(direction):
    """A long bar, framed from any side: it fills the picture without touching its border."""
    from tpskin import assets

    sphere = assets.icosphere(2)
    bar = sphere.vertices * [2.0, 0.3, 0.5] + [5.0, 1.0, -2.0]
    far = sphere.vertices * 0.2 + [40.0, 40.0, 40.0]  # drawn, not asked for: it may leave the view
    fig = Figure(window_size=(240, 160), mode="static")
    fig.add_mesh(bar, sphere.faces, name="bar", edges=False)
    fig.add_mesh(far, sphere.faces, name="far", edges=False)
    fig.frame(bar, direction=direction)
    image = fig.image()
    fig.close()
    drawn = np.nonzero(np.any(image < 250, axis=2))
    assert _border_is_background(image)
    rows, columns = np.ptp(drawn[0]) / 160, np.ptp(drawn[1]) / 240
    assert max(rows, columns) > 0.7  # as close as it can: one extent (nearly) fills the view


def test_frame_aims_one_view_of_unlinked_views_and_checks_its_input(cube):
    fig = Figure(window_size=(300, 150), n_views=2, link_views=False, mode="static")
    for k in range(2):
        fig.add_mesh(cube, at=k)
    fig.set_view("xz")
    before = fig.plotter.renderers[1].camera.position
    fig.frame(cube.vertices[:4], at=0, direction=(1.0, 0.0, 0.0))
    assert fig.plotter.renderers[1].camera.position == before  # the other view is left alone
    np.testing.assert_allclose(
        fig.plotter.renderers[0].camera.focal_point,
        np.ptp(cube.vertices[:4], axis=0) / 2 + cube.vertices[:4].min(axis=0),
    )
    for bad, said in (
        (dict(points=np.zeros((0, 3))), "at least one point"),
        (dict(points=cube.vertices, direction=(0.0, 0.0, 0.0)), "non-zero"),
        (dict(points=cube.vertices, direction=(0.0, 0.0, 1.0)), "parallel"),
        (dict(points=cube.vertices, zoom=0.0), "zoom must be positive"),
        (dict(points=cube.vertices, at=2), "view index"),
    ):
        with pytest.raises(ValueError, match=said):
            fig.frame(**bad)
    fig.close()

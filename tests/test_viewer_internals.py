"""The private pieces of pyvista, trame-pyvista and trame-vtk that tpskin's live view uses are still there.

Builds a real live figure off-screen, as a notebook does (trame server, trame-pyvista viewer, trame-vtk
view), and checks every piece that ``tpskin/viewer/_trame_internals.py`` relies on. When one of these tests
fails after an upgrade, the live view has fallen back to ``plotter.render()`` (slow, one picture late):
read the failure, then fix ``_trame_internals`` and update its `WRITTEN_AGAINST` versions.
"""

import inspect
import io
import re
import warnings
from importlib import metadata

import numpy as np
import pytest

from tpskin import assets
from tpskin.viewer import Figure, _trame_internals
from tpskin.viewer._trame_internals import (
    IMAGE_TOPIC,
    PICTURE_MESSAGE_KEYS,
    WRITTEN_AGAINST,
    TrameInternalsWarning,
)

pytest.importorskip("trame_pyvista")
pytest.importorskip("trame_vtk")

VERSIONS = ", ".join(f"{name} {version}" for name, version in WRITTEN_AGAINST.items())


def _installed():
    return {name: metadata.version(name) for name in WRITTEN_AGAINST}


@pytest.fixture
def live_figure(monkeypatch):
    """A live figure with its trame view, as `Figure.widget()` makes it in JupyterLab."""
    monkeypatch.setenv("TPSKIN_VIEWER", "live")
    fig = Figure(window_size=(240, 160))
    fig.add_mesh(assets.cube(), name="cube")
    widget = fig.widget()
    yield fig, widget
    fig.close()


def test_the_module_names_every_version_it_was_written_against():
    doc = _trame_internals.__doc__
    for name, version in WRITTEN_AGAINST.items():
        assert f"{name} {version}" in doc, f"the docstring must name {name} {version}"
    assert set(_installed()) == set(WRITTEN_AGAINST)  # every package is installed


def test_a_live_figure_finds_every_piece_without_a_warning(live_figure):
    fig, widget = live_figure
    with warnings.catch_warnings():
        warnings.simplefilter("error", TrameInternalsWarning)
        parts = _trame_internals.live_view_parts(fig.plotter, widget)
    assert parts is not None, f"written against {VERSIONS}, installed {_installed()}"
    assert fig._live is not None, "the figure did not get its picture sender"


def test_trame_vtk_helper_holds_the_web_application_and_view_ids(live_figure):
    from trame_vtk.modules.vtk import get_helper
    from vtkmodules.vtkWebCore import vtkWebApplication

    fig, widget = live_figure
    helper = get_helper(widget.viewer.server)
    assert helper is not None, "trame_vtk.modules.vtk.get_helper(server) found no Helper"
    assert isinstance(getattr(helper, "_vtk_core", None), vtkWebApplication), (
        f"trame-vtk's Helper._vtk_core is not a vtkWebApplication (written against {VERSIONS})"
    )
    view_id = helper.id(fig.plotter.render_window)
    assert isinstance(view_id, str) and view_id.isdigit() and view_id != "0", view_id
    app = helper._vtk_core
    for name in ("InvalidateCache", "StillRenderToBuffer"):
        assert callable(getattr(app, name, None)), f"vtkWebApplication.{name} is gone"
    # StillRenderToBuffer(render window, mtime, quality) renders and returns the encoded picture
    parts = _trame_internals.live_view_parts(fig.plotter, widget)
    assert parts.view_id == view_id
    _trame_internals.still_render_into_cache(parts, fig.plotter.render_window, 90)
    assert app.StillRenderToBuffer(fig.plotter.render_window, 0, 90) is not None


def test_trame_pyvista_viewer_has_server_views_and_rendering_toggle(live_figure):
    _, widget = live_figure
    viewer = widget.viewer
    assert viewer.server is not None
    assert viewer.server.protocol is not None, "the trame server has no protocol once shown"
    assert callable(getattr(viewer.server.protocol, "publish", None))
    views = list(viewer.views)
    assert views, "trame-pyvista's viewer.views is empty"
    key = viewer.SERVER_RENDERING
    assert isinstance(key, str) and viewer.server.state[key] is True, (
        f"viewer.SERVER_RENDERING {key!r} is not a state key that starts True"
    )
    assert callable(viewer.server.state.change)
    assert any(callable(getattr(type(view), "update_geometry", None)) for view in views), (
        "no view of the 'trame' mode has update_geometry() (client-side rendering)"
    )


def test_pyvista_calls_the_views_update_through_its_on_render_callbacks(live_figure, monkeypatch):
    fig, widget = live_figure
    plotter = fig.plotter
    views = list(widget.viewer.views)
    callbacks = plotter._on_render_callbacks
    assert isinstance(callbacks, set), type(callbacks)
    for view in views:
        assert view._plotter_render_callback in callbacks, (
            "trame-pyvista's view._plotter_render_callback is not in pyvista's "
            "plotter._on_render_callbacks"
        )
    assert callable(plotter.renderers.on_plotter_render)

    updates, others = [], []
    for view in views:  # the callback calls view.update() at call time
        monkeypatch.setattr(view, "update", lambda *a, **k: updates.append(1))
    plotter.add_on_render_callback(lambda p: others.append(p))
    plotter.render()
    assert updates, "plotter.render() no longer reaches the trame views' update()"
    assert others == [plotter]
    updates.clear()
    parts = _trame_internals.live_view_parts(plotter, widget)
    _trame_internals.prepare_render(plotter, parts)
    assert not updates, "prepare_render must skip the trame views' update()"
    assert others == [plotter, plotter], "prepare_render must run the other on-render callbacks"


def test_the_picture_message_has_trame_vtks_own_layout():
    from trame_vtk.modules.vtk.protocols import publish_image_delivery

    source = inspect.getsource(publish_image_delivery.vtkWebPublishImageDelivery)
    push_render = inspect.getsource(publish_image_delivery.vtkWebPublishImageDelivery.push_render)
    assert f'self.publish("{IMAGE_TOPIC}", reply)' in push_render, (
        f"trame-vtk no longer publishes its pictures on {IMAGE_TOPIC!r} (written against {VERSIONS})"
    )
    keys = set(re.findall(r'reply\["(\w+)"\]\s*=', source))
    assert keys == set(PICTURE_MESSAGE_KEYS), (
        f"trame-vtk's picture message has keys {sorted(keys)}, tpskin sends {sorted(PICTURE_MESSAGE_KEYS)}"
    )


def test_a_live_update_publishes_one_jpeg_of_the_new_picture(live_figure, monkeypatch):
    from PIL import Image

    fig, widget = live_figure
    protocol = widget.viewer.server.protocol
    sent, updates = [], []
    monkeypatch.setattr(protocol, "publish", lambda topic, message: sent.append((topic, message)))
    for view in widget.viewer.views:
        monkeypatch.setattr(view, "update", lambda *a, **k: updates.append(1))
    fig.update("cube", assets.cube().vertices * [1.0, 1.0, 2.0])
    assert len(sent) == 1 and not updates, (sent, updates)
    topic, message = sent[0]
    assert topic == IMAGE_TOPIC
    assert tuple(message) == PICTURE_MESSAGE_KEYS
    assert message["id"] == _trame_internals.live_view_parts(fig.plotter, widget).view_id
    picture = Image.open(io.BytesIO(message["image"]))
    assert picture.format == "JPEG" and picture.size == (240, 160) == tuple(message["size"])
    assert len(np.unique(np.asarray(picture).reshape(-1, 3), axis=0)) > 10
    timing = fig._live.timings[-1]  # what the benchmark reads: this picture's pieces
    assert timing["bytes"] == len(message["image"]) and timing["size"] == (240, 160)
    pieces = [timing[f"{k}_ms"] for k in ("render", "readback", "encode", "publish")]
    assert all(ms >= 0 for ms in pieces) and timing["still"]  # no loop here: full quality at once
    assert sum(pieces[:3]) <= message["workTime"] + 1  # the work trame's statistics show


def test_pictures_sent_while_updates_come_are_half_size_then_one_full_size(
    live_figure, monkeypatch
):
    """During a play or a drag, each picture is drawn at half the view's width and height (text too:
    the window's DPI follows); once the updates stop, the refined picture is full size. The window
    is resized for those renders only: picking, trame's own renders and screenshots always find the
    view's size, and a resize by trame (the browser's view changed) is the next pictures' size."""
    import asyncio

    from PIL import Image

    fig, widget = live_figure
    routes = _trame_internals.picture_routes(
        _trame_internals.live_view_parts(fig.plotter, widget).server
    )
    sent, dpis = [], []
    monkeypatch.setattr(routes, "publish", sent.append)
    # the sizes here must not depend on how fast this machine draws: no draw is over the budget
    # (pictures drawn slowly get smaller: the next test)
    monkeypatch.setattr(fig._live, "_budget", 1e9)
    rw = fig.plotter.render_window
    size, dpi = tuple(rw.GetSize()), rw.GetDPI()
    assert size == (240, 160)
    fig.plotter.renderer.AddObserver("StartEvent", lambda *_: dpis.append(rw.GetDPI()))

    async def play(scales, resize_after=None):
        between = []
        for k, scale in enumerate(scales):
            fig.update("cube", assets.cube().vertices * scale)
            between.append((tuple(rw.GetSize()), rw.GetDPI()))
            if k == resize_after:
                rw.SetSize(300, 200)  # what trame does when the browser's view changes size
            await asyncio.sleep(0.01)
        await asyncio.sleep(fig._live._refine_after + 0.3)  # the refined picture
        return between

    try:
        between = asyncio.run(play([[1.0, 1.0, 1.2], [1.0, 1.0, 1.4], [1.0, 1.0, 1.6]]))
        sizes = [tuple(m["size"]) for m in sent]
        assert sizes == [(120, 80)] * 3 + [(240, 160)], sizes
        assert [Image.open(io.BytesIO(m["image"])).size for m in sent] == sizes
        assert dpis == [round(dpi / 2)] * 3 + [dpi], dpis
        assert between == [(size, dpi)] * 3  # the view's own size between renders
        assert [t["still"] for t in fig._live.timings][-4:] == [False, False, False, True]

        sent.clear()
        asyncio.run(play([1.5, 1.2], resize_after=0))
        assert [tuple(m["size"]) for m in sent] == [(120, 80), (150, 100), (300, 200)]
        assert (tuple(rw.GetSize()), rw.GetDPI()) == ((300, 200), dpi)
    finally:
        fig._live.still()
        rw.SetSize(*size)


def test_pictures_drawn_slower_than_the_budget_get_fewer_pixels_and_more_again_when_faster(
    live_figure, monkeypatch
):
    """While updates come, a draw slower than the budget (a busy machine, several views) makes the next
    pictures smaller, a tenth a side each time, down to ``min_ratio``; the refined picture is still
    full size, and draws well within the budget take the size back up to ``ratio``."""
    import asyncio

    fig, widget = live_figure
    live = fig._live
    routes = _trame_internals.picture_routes(
        _trame_internals.live_view_parts(fig.plotter, widget).server
    )
    sent = []
    monkeypatch.setattr(routes, "publish", sent.append)

    async def play(n):
        for k in range(n):
            fig.update("cube", assets.cube().vertices * (1.0 + 0.05 * k))
            await asyncio.sleep(0.01)
        await asyncio.sleep(live._refine_after + 0.3)

    try:
        monkeypatch.setattr(live, "_budget", 1e-9)  # every draw is too slow
        asyncio.run(play(12))
        widths = [m["size"][0] for m in sent]
        assert widths[:3] == [120] * 3  # three draws averaged before anything changes
        moving = widths[:-1]
        assert all(a >= b for a, b in zip(moving, moving[1:])), widths  # noqa: B905
        assert widths[-2] == round(240 * live._min_ratio) == 72 and widths[-1] == 240, widths
        sent.clear()
        monkeypatch.setattr(live, "_budget", 1e9)  # every draw is quick
        asyncio.run(play(8))
        widths = [m["size"][0] for m in sent]
        assert widths[0] == 72 and widths[-2] == 120 and widths[-1] == 240, widths
        assert live.moving_ratio == live._ratio
    finally:
        live.still()


def test_the_full_size_picture_comes_without_multisampling_and_after_a_screenshot(
    live_figure, monkeypatch
):
    """A figure drawn without MSAA, and one whose screenshot is taken while it moves, still get
    their full-size picture once the updates stop (the refinement used to be skipped when MSAA
    had nothing to add, and cancelled by a screenshot)."""
    import asyncio

    fig, widget = live_figure
    routes = _trame_internals.picture_routes(
        _trame_internals.live_view_parts(fig.plotter, widget).server
    )
    sent = []
    monkeypatch.setattr(routes, "publish", sent.append)

    async def play(screenshot):
        fig.update("cube", assets.cube().vertices * 1.3)
        if screenshot:
            assert fig.image().shape == (160, 240, 3)
        await asyncio.sleep(fig._live._refine_after + 0.3)

    monkeypatch.setattr(fig._live, "_still_samples", 0)
    asyncio.run(play(screenshot=False))
    assert [tuple(m["size"]) for m in sent] == [(120, 80), (240, 160)]
    monkeypatch.undo()
    monkeypatch.setattr(routes, "publish", sent.append)
    sent.clear()
    asyncio.run(play(screenshot=True))
    assert [tuple(m["size"]) for m in sent] == [(120, 80), (240, 160)]


def test_ipywidgets_property_lock_runs_the_observers_and_tells_the_page_nothing(
    monkeypatch, page_comm
):
    import ipywidgets as widgets

    seen = []
    slider = widgets.FloatSlider(min=0.0, max=1.0, value=0.0)
    slider.comm = page_comm
    slider.observe(lambda change: seen.append(change["new"]), names="value")
    monkeypatch.setattr(_trame_internals, "_warned", set())
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the lock is there: no fallback warning
        _trame_internals.set_value_unseen(slider, 0.25)
    assert slider.value == 0.25 and seen == [0.25]
    assert page_comm.values == [], page_comm.values
    slider.value = 0.5  # a plain assignment still reaches the page
    assert page_comm.values == [0.5]


def test_a_view_without_trame_parts_falls_back_and_warns_once(live_figure, monkeypatch):
    fig, _ = live_figure
    monkeypatch.setattr(_trame_internals, "_warned", set())

    class NotTrame:
        viewer = None

    with pytest.warns(TrameInternalsWarning, match="live views use plotter.render"):
        assert _trame_internals.live_view_parts(fig.plotter, NotTrame()) is None
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no second warning
        assert _trame_internals.live_view_parts(fig.plotter, NotTrame()) is None


def test_a_failing_push_switches_to_plotter_render_and_warns_once(live_figure, monkeypatch):
    fig, widget = live_figure
    monkeypatch.setattr(_trame_internals, "_warned", set())

    def broken(*args, **kwargs):
        raise KeyError("image")

    updates = []
    for view in widget.viewer.views:
        monkeypatch.setattr(view, "update", lambda *a, **k: updates.append(1))
    monkeypatch.setattr(_trame_internals, "publish_picture", broken)
    with pytest.warns(TrameInternalsWarning, match="plotter.render"):
        fig.render()
    assert updates, "after a failed push the figure must render through pyvista"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fig.render()  # pyvista's path now, quietly
    assert len(updates) == 2


def test_the_live_view_starts_with_its_toolbar_folded(live_figure):
    """``jupyter_kwargs={"collapse_menu": True}``: one small round button, not a bar over the mesh."""
    fig, widget = live_figure
    viewer = widget.viewer
    key = getattr(viewer, "SHOW_UI", None)
    assert isinstance(key, str), f"trame-pyvista's viewer has no SHOW_UI state key ({VERSIONS})"
    assert viewer.server.state[key] is False, "the toolbar is unfolded over the view"


def test_the_live_views_iframe_loads_lazily(live_figure):
    """tpskin's handler makes trame-pyvista's own widget, with loading="lazy" on its iframe."""
    fig, widget = live_figure
    assert type(widget).__module__ == "trame_pyvista.jupyter", type(widget)
    iframes = re.findall(r"<iframe [^>]*>", widget.value)
    assert len(iframes) == 1, widget.value[:300]
    assert 'loading="lazy"' in iframes[0] and f'src="{widget.src}"' in iframes[0], iframes[0]


class _FakeSocket:
    """A websocket client of the trame server: what wslink sends it, decoded (no network)."""

    closed = False

    def __init__(self):
        from wslink.chunking import UnChunker

        self.messages = []
        self.bytes = 0
        self._unchunker = UnChunker()
        self._unchunker.set_max_message_size(1 << 30)

    async def send_bytes(self, chunk):
        self.bytes += len(chunk)
        message = self._unchunker.process_chunk(chunk)
        if message is not None:
            self.messages.append(message)

    def pictures(self):
        return [
            m["result"]
            for m in self.messages
            if str(m.get("id", "")).startswith(f"publish:{IMAGE_TOPIC}")
        ]


def test_each_views_pictures_go_only_to_the_client_that_shows_that_view(monkeypatch):
    """Two live figures, two browser pages (websocket clients) each asking for one view's pictures.

    Everything is wslink's and trame-vtk's real code but the socket: each client says hello with the
    server's secret and calls ``viewport.image.push.observer.add`` with its view's id, as trame-vtk's
    view does; then each figure is updated. A client must receive its own view's pictures and none of
    the other view's (wslink's ``publish`` without a client id sent every picture to every client).
    """
    import asyncio

    from wslink.chunking import UnChunker

    monkeypatch.setenv("TPSKIN_VIEWER", "live")
    figures = [Figure(window_size=(240, 160)) for _ in range(2)]
    try:
        for fig in figures:
            fig.add_mesh(assets.cube(), name="cube")
        widgets = [fig.widget() for fig in figures]
        parts = [
            _trame_internals.live_view_parts(f.plotter, w)
            for f, w in zip(figures, widgets, strict=True)
        ]
        server = parts[0].server
        assert parts[1].server is server and parts[0].view_id != parts[1].view_id
        handler = server.protocol.publish.__self__
        assert _trame_internals.picture_routes(server) is not None

        async def play():
            sockets = {}
            for k, part in enumerate(parts):
                client = f"tpskin-test-{k}"
                sockets[client] = _FakeSocket()
                handler.connections[client] = sockets[client]
                handler.unchunkers[client] = UnChunker()
                hello = {"id": "system:c0:0", "method": "wslink.hello"}
                hello["args"] = [{"secret": server.protocol.secret}]
                await handler.onCompleteMessage(hello, client)
                add = {"id": f"rpc:{client}:1", "method": _trame_internals.OBSERVER_ADD}
                add["args"] = [part.view_id]
                await handler.onCompleteMessage(add, client)
            await asyncio.sleep(0.2)
            first = {c: len(s.pictures()) for c, s in sockets.items()}
            for fig in figures:
                fig.update("cube", assets.cube().vertices * [1.0, 1.0, 2.0])
                fig.update("cube", assets.cube().vertices * [2.0, 1.0, 1.0])
            await asyncio.sleep(0.2)
            for fig in figures:
                fig._live.still()  # no refinement left on a loop about to close
            return sockets, first

        sockets, first = asyncio.run(play())
        for k, (client, socket) in enumerate(sockets.items()):
            ids = [p["id"] for p in socket.pictures()]
            assert first[client] >= 1, f"client {k} got no first picture when it asked: {ids}"
            assert ids.count(parts[k].view_id) >= first[client] + 2, (k, ids)
            assert set(ids) == {parts[k].view_id}, (
                f"client {k} (view {parts[k].view_id}) received pictures of views {sorted(set(ids))}"
            )
    finally:
        for client in [c for c in handler.connections if str(c).startswith("tpskin-test-")]:
            handler.connections.pop(client)
            handler.authentified_client_ids.discard(client)
            handler.unchunkers.pop(client, None)
        for fig in figures:
            fig.close()


def test_a_slow_client_gets_the_newest_picture_not_a_queue_of_old_ones(live_figure, monkeypatch):
    """While a picture is on its way to a page, newer ones replace each other; the last always goes.

    The page's socket holds its first picture (a browser that reads slowly); meanwhile the figure draws
    five frames. Once the socket takes it, the page must receive one more picture, the fifth frame's
    (wslink alone would queue all five behind the first).
    """
    import asyncio

    from wslink.chunking import UnChunker

    fig, widget = live_figure
    parts = _trame_internals.live_view_parts(fig.plotter, widget)
    server = parts.server
    handler = server.protocol.publish.__self__
    routes = _trame_internals.picture_routes(server)
    published = []
    real_publish = routes.publish
    monkeypatch.setattr(routes, "publish", lambda m: (published.append(m), real_publish(m)))

    class SlowSocket(_FakeSocket):
        async def send_bytes(self, chunk):
            if self.hold is not None and b"viewport.image.push.subscription" in chunk[:200]:
                await self.hold.wait()
            await super().send_bytes(chunk)

    socket = SlowSocket()
    client = "tpskin-test-slow"

    async def play():
        socket.hold = asyncio.Event()
        handler.connections[client] = socket
        handler.unchunkers[client] = UnChunker()
        hello = {"id": "system:c0:0", "method": "wslink.hello"}
        hello["args"] = [{"secret": server.protocol.secret}]
        await handler.onCompleteMessage(hello, client)
        add = {"id": f"rpc:{client}:1", "method": _trame_internals.OBSERVER_ADD}
        add["args"] = [parts.view_id]
        task = asyncio.ensure_future(handler.onCompleteMessage(add, client))
        await asyncio.sleep(0.1)  # the first picture is on its way, held by the socket
        for k in range(5):
            fig.update("cube", assets.cube().vertices * [1.0, 1.0, 1.0 + 0.2 * (k + 1)])
            await asyncio.sleep(0.01)
        socket.hold.set()
        await task
        await asyncio.sleep(0.2)
        fig._live.still()

    try:
        asyncio.run(play())
    finally:
        handler.connections.pop(client, None)
        handler.authentified_client_ids.discard(client)
        handler.unchunkers.pop(client, None)
    received = socket.pictures()
    assert len(published) == 6, len(published)  # the first picture, then five frames
    assert len(received) == 2, (
        f"the page received {len(received)} pictures, not the first and the newest"
    )
    assert received[0]["image"] == published[0]["image"]
    assert received[-1]["image"] == published[-1]["image"], (
        "the last picture sent is not the newest"
    )


def test_the_view_servers_websockets_are_not_deflated(live_figure):
    """A browser offers permessage-deflate; the view server declines it (its pictures are JPEG).

    aiohttp deflates messages over 16 KiB in a worker thread, whose result the kernel's loop only takes
    once the frame it is drawing is done: a picture then left the kernel one frame late (and, sent newest
    first, every other one was dropped). A real client connects offering deflate, as Chromium does.
    """
    import asyncio

    import aiohttp

    fig, widget = live_figure
    server = widget.viewer.server
    assert server.protocol.publish.__self__.web_app.ws_compress is False, (
        f"the live figure's server still offers deflate, or wslink no longer reads "
        f"config['ws_compress'] ({VERSIONS})"
    )
    assert _trame_internals.uncompressed_websockets(server)  # once more: nothing changes

    async def negotiated():
        async with aiohttp.ClientSession() as session:
            url = f"http://127.0.0.1:{server.port}/ws"
            async with session.ws_connect(url, compress=15) as ws:
                return ws.compress

    assert asyncio.get_event_loop().run_until_complete(negotiated()) == 0, (
        "the view server accepted permessage-deflate"
    )

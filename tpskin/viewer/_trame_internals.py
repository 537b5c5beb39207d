"""Every private piece of pyvista, trame-pyvista, trame-vtk and ipywidgets that the live view relies on, in one place.

Written against pyvista 0.49.3, trame 4.0.0, trame-server 4.1.0, trame-client 4.1.4, trame-vtk 2.11.17,
trame-pyvista 0.3.6, vtk 9.7.2, wslink 2.6.0, aiohttp 3.14.5 and ipywidgets 8.1.9 (`WRITTEN_AGAINST`).
``tests/test_viewer_internals.py`` builds a real plotter and trame view off-screen, as `Figure` does, and
fails when any of the pieces below is gone or has changed shape; read it before upgrading one of these
packages.

What is used, and from where:

``trame_vtk.modules.vtk.get_helper(server)``
    trame-vtk's per-server ``Helper``; its private ``_vtk_core`` is the ``vtkWebApplication`` that renders
    and caches the pictures of trame-vtk's image delivery (`still_render_into_cache`), and ``Helper.id``
    gives a render window's view id, the ``id`` of the picture messages (`publish_picture`).
``widget.viewer.server``, ``.views``, ``.SERVER_RENDERING``
    The trame-pyvista viewer behind the widget that ``plotter.show(jupyter_backend="trame",
    return_viewer=True)`` returns: its trame server, its trame-vtk views, and the state key of the
    toolbar's server/client rendering toggle.
``plotter._on_render_callbacks`` and ``view._plotter_render_callback``
    pyvista calls every on-render callback after ``plotter.render()``; trame-pyvista's views register
    ``_plotter_render_callback`` there (it calls ``view.update()``, which renders again and publishes
    trame-vtk's previous picture). `prepare_render` runs the other callbacks but not those.
``plotter.renderers.on_plotter_render()``
    What ``plotter.render()`` does to the renderers before ``render_window.Render()``.
``server.protocol.publish("viewport.image.push.subscription", message)``
    The message trame-vtk's ``vtkWebPublishImageDelivery.push_render`` sends with each picture; the
    browser's view shows any message of this layout whose ``id`` is its own (`publish_picture`).
wslink's ``WslinkHandler`` (``server.protocol.publish.__self__``)
    Its ``publish(topic, message, client_id=...)`` sends to one websocket client; its ``functionMap``
    holds the RPCs, among them ``viewport.image.push.observer.add``/``remove``, which a browser's view
    calls with its view id when it starts/stops showing pictures; its ``web_app.last_active_client_id``
    is the client whose RPC runs now; ``connections`` the clients connected; ``sendWrappedMessage``
    (with ``network_monitor`` around it, as wslink's ``PublishManager`` does) sends one message to one
    client and returns when it is written. `PictureRoutes` uses them so that each view's pictures reach
    only the clients that asked for that view, newest first: wslink's ``publish`` without a client id
    (what trame-vtk does) sends every picture to every client, and queues them all.
``handler.web_app.config["ws_compress"]``
    wslink's aiohttp server reads it (else ``WSLINK_WS_COMPRESS``, on by default) for each websocket it
    opens, to offer permessage-deflate. `uncompressed_websockets` turns it off for the view server:
    its pictures are JPEG, which deflate does not shrink, and aiohttp deflates every message over 16 KiB
    in a worker thread whose result the kernel's loop picks up only after the frame it is drawing, so a
    picture left the kernel one frame late and, newest first, every other one was dropped
    (``benchmarks/README.md``, issue 21).
``view.update_geometry()``
    trame-vtk's remote/local view: sends the scene for client-side rendering (`send_geometry`).
``trame_pyvista.jupyter.Widget(viewer, src, iframe_attrs=...)``
    The widget ``show_trame`` makes, built by tpskin's own ``handler`` (a documented option of
    ``plotter.show(jupyter_kwargs=...)``) to add ``loading="lazy"`` to the view's iframe
    (`lazy_view_widget`).
``widget._lock_property(value=...)``
    ipywidgets' property lock: while it holds a value, setting the widget's trait to that value runs
    the kernel's observers but sends nothing to the page (ipywidgets uses it not to echo a value the
    page sent). `set_value_unseen` uses it so that a played slider draws every frame but tells the
    page its position only a few times a second (`sliders.PlayClock`).

The rest of the viewer calls only the functions here. When a piece is missing at run time, `live_view_parts`
returns None and the figure keeps using ``plotter.render()``; this and every other fallback warns once
(`TrameInternalsWarning`), never silently.
"""

from __future__ import annotations

import asyncio
import threading
import warnings
from dataclasses import dataclass

__all__ = [
    "IMAGE_TOPIC",
    "PICTURE_MESSAGE_KEYS",
    "WRITTEN_AGAINST",
    "LiveViewParts",
    "PictureRoutes",
    "TrameInternalsWarning",
    "lazy_view_widget",
    "live_view_parts",
    "picture_routes",
    "prepare_render",
    "publish_picture",
    "send_geometry",
    "server_connected",
    "set_value_unseen",
    "server_rendering",
    "still_render_into_cache",
    "uncompressed_websockets",
    "warn_once",
]

WRITTEN_AGAINST = {
    "pyvista": "0.49.3",
    "trame": "4.0.0",
    "trame-server": "4.1.0",
    "trame-client": "4.1.4",
    "trame-vtk": "2.11.17",
    "trame-pyvista": "0.3.6",
    "vtk": "9.7.2",
    "wslink": "2.6.0",
    "aiohttp": "3.14.5",
    "ipywidgets": "8.1.9",
}

IMAGE_TOPIC = "viewport.image.push.subscription"
OBSERVER_ADD = "viewport.image.push.observer.add"
OBSERVER_REMOVE = "viewport.image.push.observer.remove"

# The keys of trame-vtk's picture message (vtkWebPublishImageDelivery.still_render's reply plus "format"
# and "id" set in push_render).
PICTURE_MESSAGE_KEYS = (
    "image",
    "format",
    "id",
    "global_id",
    "size",
    "memsize",
    "stale",
    "mtime",
    "localTime",
    "workTime",
)


class TrameInternalsWarning(RuntimeWarning):
    """trame's or pyvista's internals are not what tpskin's live view expects; it falls back to slower paths."""


_warned: set[str] = set()
_warned_lock = threading.Lock()


def warn_once(message: str) -> None:
    """Warn with `TrameInternalsWarning` the first time ``message`` comes up in this process.

    Parameters
    ----------
    message : str
        What changed and what the figure does instead; the installed versions are appended.
    """
    with _warned_lock:
        if message in _warned:
            return
        _warned.add(message)
    warnings.warn(
        f"{message} (tpskin's live view was written against {_versions_text()}; "
        "see tpskin/viewer/_trame_internals.py)",
        TrameInternalsWarning,
        stacklevel=3,
    )


def _versions_text() -> str:
    from importlib import metadata

    parts = []
    for name, tested in WRITTEN_AGAINST.items():
        try:
            installed = metadata.version(name)
        except metadata.PackageNotFoundError:
            installed = "not installed"
        parts.append(f"{name} {tested}" + ("" if installed == tested else f" (here {installed})"))
    return ", ".join(parts)


@dataclass(frozen=True)
class LiveViewParts:
    """What the live view needs from trame, for one figure.

    Attributes
    ----------
    server : trame_server.core.Server
        The trame server of the view (its ``state`` and its ``protocol``).
    views : tuple
        The trame-vtk views of the figure's viewer (usually one).
    web_app : vtkWebApplication
        trame-vtk's renderer and picture cache (``Helper._vtk_core``).
    view_id : str
        trame-vtk's id of the figure's render window, the ``id`` of its picture messages.
    mode_key : str or None
        The state key of the toolbar's server/client rendering toggle (None: always server-side).
    """

    server: object
    views: tuple
    web_app: object
    view_id: str
    mode_key: str | None


def live_view_parts(plotter, widget) -> LiveViewParts | None:
    """The pieces of trame behind ``widget = plotter.show(jupyter_backend="trame", return_viewer=True)``.

    Parameters
    ----------
    plotter : pyvista.Plotter
        The figure's plotter.
    widget : trame_pyvista.jupyter.Widget
        What ``plotter.show(..., return_viewer=True)`` returned.

    Returns
    -------
    LiveViewParts or None
        None, with a `TrameInternalsWarning` (once), when one of them is missing: the caller then keeps
        pyvista's own ``plotter.render()``.
    """
    try:
        from trame_vtk.modules.vtk import get_helper
    except ImportError as exc:
        warn_once(
            f"trame_vtk.modules.vtk.get_helper is gone ({exc}); live views use plotter.render()"
        )
        return None
    viewer = getattr(widget, "viewer", None)
    server = getattr(viewer, "server", None)
    views = tuple(getattr(viewer, "views", ()) or ())
    if server is None or not views:
        warn_once(
            f"the trame view {type(widget).__name__} has no viewer with a server and views; "
            "live views use plotter.render()"
        )
        return None
    helper = get_helper(server)
    web_app = getattr(helper, "_vtk_core", None)
    if web_app is None or not callable(getattr(helper, "id", None)):
        warn_once("trame-vtk's Helper has no _vtk_core or id(); live views use plotter.render()")
        return None
    missing = [
        name
        for name in ("InvalidateCache", "StillRenderToBuffer")
        if not callable(getattr(web_app, name, None))
    ]
    if missing:
        warn_once(f"trame-vtk's vtkWebApplication lacks {missing}; live views use plotter.render()")
        return None
    if not hasattr(plotter, "_on_render_callbacks") or not all(
        hasattr(view, "_plotter_render_callback") for view in views
    ):
        warn_once(
            "pyvista's plotter._on_render_callbacks or trame-pyvista's view._plotter_render_callback "
            "is gone; live views use plotter.render()"
        )
        return None
    mode_key = getattr(viewer, "SERVER_RENDERING", None)
    picture_routes(server)  # before the browser's view asks for its pictures
    uncompressed_websockets(server)  # before the browser's view connects (its iframe loads lazily)
    return LiveViewParts(
        server=server,
        views=views,
        web_app=web_app,
        view_id=helper.id(plotter.render_window),
        mode_key=mode_key if isinstance(mode_key, str) else None,
    )


def server_connected(parts: LiveViewParts) -> bool:
    """Whether the trame server is running with a protocol to publish on (False before it starts).

    Parameters
    ----------
    parts : LiveViewParts
        From `live_view_parts`.
    """
    return getattr(parts.server, "protocol", None) is not None


def server_rendering(parts: LiveViewParts) -> bool:
    """Whether the view shows server-side pictures now (the toolbar's toggle; True when it has none).

    Parameters
    ----------
    parts : LiveViewParts
        From `live_view_parts`.
    """
    if parts.mode_key is None:
        return True
    return bool(parts.server.state[parts.mode_key])


def prepare_render(plotter, parts: LiveViewParts) -> None:
    """What ``plotter.render()`` does around its render, except the trame views' own ``update()``.

    Parameters
    ----------
    plotter : pyvista.Plotter
        The figure's plotter.
    parts : LiveViewParts
        From `live_view_parts`: its views' callbacks are skipped.
    """
    plotter.renderers.on_plotter_render()
    skipped = [view._plotter_render_callback for view in parts.views]
    for callback in list(plotter._on_render_callbacks):
        if not any(callback is other for other in skipped):
            callback(plotter)


def still_render_into_cache(parts: LiveViewParts, render_window, quality: int) -> None:
    """Render through trame-vtk's picture cache, so that trame's own later pushes start from this picture.

    Parameters
    ----------
    parts : LiveViewParts
        From `live_view_parts`.
    render_window : vtkRenderWindow
        The figure's render window.
    quality : int
        JPEG quality, 0-100, of the picture trame caches.
    """
    parts.web_app.InvalidateCache(render_window)
    parts.web_app.StillRenderToBuffer(render_window, 0, int(quality))


def set_value_unseen(widget, value) -> None:
    """``widget.value = value`` for the kernel's observers only: the page is not told.

    Through ipywidgets' property lock; without it (another ipywidgets), a plain assignment, sent as
    usual, and a `TrameInternalsWarning` once.

    Parameters
    ----------
    widget : ipywidgets.ValueWidget
        A slider (its ``value`` a number: the lock holds its JSON form).
    value : float or int
        The new value.
    """
    lock = getattr(widget, "_lock_property", None)
    if lock is None:
        warn_once("ipywidgets has no _lock_property: a played slider's page is told every frame")
        widget.value = value
        return
    with lock(value=value):
        widget.value = value


def publish_picture(
    parts: LiveViewParts, jpeg: bytes, *, size: tuple[int, int], work_ms: int
) -> None:
    """Send a JPEG to the browser's view now, as trame-vtk's image delivery would.

    Parameters
    ----------
    parts : LiveViewParts
        From `live_view_parts`.
    jpeg : bytes
        The encoded picture.
    size : (int, int)
        Its width and height in pixels.
    work_ms : int
        Milliseconds spent making it (shown in trame's statistics).
    """
    message = {
        "image": jpeg,
        "format": "jpeg",
        "id": parts.view_id,
        "global_id": parts.view_id,
        "size": [int(size[0]), int(size[1])],
        "memsize": len(jpeg),
        "stale": False,
        "mtime": 0,
        "localTime": 0,
        "workTime": int(work_ms),
    }
    routes = picture_routes(parts.server)
    if routes is None:
        parts.server.protocol.publish(IMAGE_TOPIC, message)
    else:
        routes.publish(message)


class PictureRoutes:
    """Each view's pictures to the websocket clients showing that view, not to every client of the server.

    A kernel has one trame server, and each live view is a page of it in its own iframe, with its own
    websocket client; wslink's ``publish`` without a client id (what trame-vtk does) sends every picture
    to every client, and each page drops the ones whose ``id`` is not its view's. The browser's view asks
    for its pictures with the ``viewport.image.push.observer.add`` RPC (``remove`` when it stops); the
    routes record which client made that call for which view id, and send each picture message (tpskin's
    own, `publish_picture`, and trame-vtk's, through its image delivery protocol's ``publish``) to those
    clients only. A picture of a view that no connected client asked for goes to every client, as trame
    would send it (a page that reconnected under a new client id keeps its pictures).

    The newest picture wins: while a picture of a view is still being sent to a client (a browser that
    reads slowly, a busy proxy), the next one waits, and a newer one replaces it; when the send ends,
    the one waiting goes. A client therefore never has more than one picture of a view queued behind
    another, and always receives the last (wslink queues every message: a slow page fell seconds behind
    and kept showing old pictures after the kernel had stopped).

    Parameters
    ----------
    handler : wslink.protocol.WslinkHandler
        The server's websocket handler (`picture_routes` finds it and installs the routes once).
    """

    def __init__(self, handler):
        self._handler = handler
        self._publish = handler.publish
        self._clients: dict[str, set[str]] = {}  # view id -> the client ids that asked for it
        self._waiting: dict[
            tuple, dict
        ] = {}  # (client, view id) -> the newest picture not yet sent
        self._sending: set[tuple] = set()  # (client, view id) with a picture on its way

    def watch(self, view_id, client_id) -> None:
        """Record that the client ``client_id`` shows the view ``view_id``."""
        if client_id is not None:
            self._clients.setdefault(str(view_id), set()).add(client_id)

    def unwatch(self, view_id, client_id) -> None:
        """Record that the client ``client_id`` no longer shows the view ``view_id``."""
        self._clients.get(str(view_id), set()).discard(client_id)

    def clients(self, view_id) -> list[str] | None:
        """The connected clients showing ``view_id``, or None when none is known (send to all)."""
        known = self._clients.get(str(view_id))
        if not known:
            return None
        connected = self._handler.connections
        known.intersection_update(connected)  # closed pages forgotten
        return sorted(known) or None

    def publish(self, message) -> None:
        """Send a picture message to the clients of its view (``message["id"]``)."""
        clients = self.clients(message.get("id"))
        if clients is None:
            self._publish(IMAGE_TOPIC, message)
            return
        for client in clients:
            self._send_newest(client, message)

    def _send_newest(self, client, message):
        key = (client, str(message.get("id")))
        if key in self._sending:
            self._waiting[key] = message  # replaces an older one still waiting
            return
        try:
            asyncio.get_running_loop()
        except RuntimeError:  # no loop to send on (not the server's thread): as wslink would
            self._publish(IMAGE_TOPIC, message, client_id=client)
            return
        self._sending.add(key)
        asyncio.ensure_future(self._send_until_none_waits(key, message))

    async def _send_until_none_waits(self, key, message):
        handler = self._handler
        try:
            while message is not None:
                if not handler.isClientAuthenticated(key[0]):
                    break
                handler.network_monitor.on_enter()
                try:
                    await handler.sendWrappedMessage(
                        f"publish:{IMAGE_TOPIC}:0", message, client_id=key[0]
                    )
                finally:
                    handler.network_monitor.on_exit()
                message = self._waiting.pop(key, None)
        except ConnectionError:  # the page closed while its picture was on the way
            pass
        except Exception as exc:  # noqa: BLE001 - wslink changed: say so once, the next picture tries again
            warn_once(f"sending a live picture failed ({type(exc).__name__}: {exc})")
        finally:
            self._sending.discard(key)
            self._waiting.pop(key, None)

    def publish_topic(self, topic, data, client_id=None, **kwargs) -> None:
        """A protocol's ``publish``: picture messages routed, anything else as wslink sends it."""
        if topic == IMAGE_TOPIC and client_id is None and isinstance(data, dict):
            self.publish(data)
        else:
            self._publish(topic, data, client_id=client_id, **kwargs)

    def _wrap_rpc(self, name, record):
        obj, func = self._handler.functionMap[name]
        handler = self._handler

        def rpc(protocol, view_id, *args, **kwargs):
            client = getattr(handler.web_app, "last_active_client_id", None)
            record(_real_view_id(protocol, view_id), client)  # before: its first picture is routed
            result = func(protocol, view_id, *args, **kwargs)
            if isinstance(result, dict) and "viewId" in result:
                record(result["viewId"], client)
            return result

        rpc.__wrapped__ = func
        self._handler.functionMap[name] = (obj, rpc)


def _real_view_id(protocol, view_id):
    try:
        return str(protocol.get_global_id(protocol.get_view(view_id)))
    except Exception:  # noqa: BLE001 - a view trame cannot find: keep the id the browser gave
        return str(view_id)


def picture_routes(server) -> PictureRoutes | None:
    """The `PictureRoutes` of a running trame server, installed on its websocket handler the first time.

    Parameters
    ----------
    server : trame_server.core.Server
        The trame server of the live views.

    Returns
    -------
    PictureRoutes or None
        None (with a `TrameInternalsWarning`, once) when wslink's handler or trame-vtk's image delivery
        protocol is not as expected, or the server has not started: pictures then go to every client.
    """
    protocol = getattr(server, "protocol", None)
    handler = getattr(getattr(protocol, "publish", None), "__self__", None)
    if handler is None:
        return None
    routes = getattr(handler, "_tpskin_picture_routes", False)
    if routes is not False:  # installed (or found wanting) already
        return routes
    try:
        from trame_vtk.modules.vtk.protocols import vtkWebPublishImageDelivery

        function_map = handler.functionMap
        deliveries = [
            link
            for link in protocol.getLinkProtocols()
            if isinstance(link, vtkWebPublishImageDelivery)
        ]
        ok = (
            OBSERVER_ADD in function_map
            and OBSERVER_REMOVE in function_map
            and all(
                hasattr(handler, name)
                for name in (
                    "connections",
                    "web_app",
                    "network_monitor",
                    "sendWrappedMessage",
                    "isClientAuthenticated",
                )
            )
            and deliveries
        )
    except Exception as exc:  # noqa: BLE001 - another wslink or trame-vtk: say so, keep sending to all
        ok, reason = False, f"{type(exc).__name__}: {exc}"
    else:
        reason = "no observer RPCs, connections, web_app, sendWrappedMessage or image delivery"
    if not ok:
        warn_once(
            f"wslink's handler is not as expected ({reason}); every picture goes to every live view"
        )
        handler._tpskin_picture_routes = None
        return None
    routes = PictureRoutes(handler)
    routes._wrap_rpc(OBSERVER_ADD, routes.watch)
    routes._wrap_rpc(OBSERVER_REMOVE, routes.unwatch)
    for delivery in deliveries:
        delivery.publish = routes.publish_topic
    handler._tpskin_picture_routes = routes
    return routes


def uncompressed_websockets(server) -> bool:
    """Make the trame server open its next websockets without permessage-deflate; True when it did.

    The live pictures are JPEG (deflate does not shrink them) and aiohttp deflates each message over
    16 KiB in a worker thread, whose result the kernel's loop picks up only once the frame it is drawing
    is done: each picture of a figure larger than about 600x400 left the kernel a frame late and, sent
    newest first (`PictureRoutes`), every other one was dropped. The rest of trame's messages (its
    state) are small, and the browser is on this machine or behind the same proxy either way.

    Parameters
    ----------
    server : trame_server.core.Server
        The trame server of the live views (running: its websocket handler exists).

    Returns
    -------
    bool
        False (with a `TrameInternalsWarning`, once) when wslink's server has no ``config`` dict to set
        ``ws_compress`` in, or the server has not started: its websockets then stay compressed.
    """
    protocol = getattr(server, "protocol", None)
    handler = getattr(getattr(protocol, "publish", None), "__self__", None)
    if handler is None:
        return False
    config = getattr(getattr(handler, "web_app", None), "config", None)
    if not isinstance(config, dict) or not hasattr(type(handler.web_app), "ws_compress"):
        warn_once(
            "wslink's server has no config dict with ws_compress; live pictures are deflated "
            "(a frame late when over 16 KiB)"
        )
        return False
    config["ws_compress"] = False
    return True


def send_geometry(parts: LiveViewParts) -> None:
    """Send the scene to the views that can render it in the browser (client-side rendering).

    Parameters
    ----------
    parts : LiveViewParts
        From `live_view_parts`.
    """
    for view in parts.views:
        if callable(getattr(type(view), "update_geometry", None)):
            view.update_geometry()


def lazy_view_widget(viewer, src, *, iframe_attrs, **kwargs):
    """trame-pyvista's view widget, its iframe loading only when the browser scrolls near it.

    Given to ``plotter.show(jupyter_backend="trame", jupyter_kwargs={"handler": lazy_view_widget})``,
    which calls it instead of making its ``Widget`` itself. A notebook's iframes otherwise all load at
    once when Run All ends (each loads trame's page, 2.6 MB of scripts to run, and asks the kernel for
    its first picture), and the one scrolled to waits for all of them.

    Parameters
    ----------
    viewer : trame_pyvista viewer
        The figure's trame viewer.
    src : str
        The view page's address.
    iframe_attrs : dict
        The iframe's other attributes (empty unless trame's Jupyter extension is used).
    **kwargs
        ``width``, ``height`` and the rest, passed on to the widget.

    Returns
    -------
    trame_pyvista.jupyter.Widget
    """
    from trame_pyvista.jupyter import Widget

    return Widget(viewer, src, iframe_attrs={**iframe_attrs, "loading": "lazy"}, **kwargs)

"""The kernel's own view server: the trame server of tpskin's live views, on the loopback, behind a secret.

pyvista's Jupyter backend starts one trame server per kernel and, left to itself, accepts any websocket
client that says wslink's built-in default secret (``wslink-secret``): on a shared machine (a JupyterHub
with one system user per student) anyone could read a student's views, drive their camera or close the
server, directly or through their own jupyter-server-proxy (``/user/<me>/proxy/<port>/``). tpskin starts
its views' server itself, before the first ``plotter.show(jupyter_backend="trame")``:

- under its own name (`SERVER_NAME`), so that pyvista's own server is left as pyvista makes it;
- listening on ``127.0.0.1`` only (jupyter-server-proxy and Binder reach it there);
- requiring this kernel's `secret` on wslink's hello: ``secrets.token_urlsafe``, made once per process,
  never written anywhere; only the iframes this kernel makes carry it, as the ``secret`` parameter of
  their address (`with_secret`), which trame's client reads and then removes from the iframe's address.

docs/live-views.md says what another user of the machine can and cannot reach.
"""

from __future__ import annotations

import functools
import ipaddress
import secrets
import threading
from urllib.parse import parse_qsl, urlencode, urlsplit, urlunsplit

__all__ = ["LOOPBACK", "SERVER_NAME", "configure", "secret", "view_server", "with_secret"]

SERVER_NAME = "tpskin-views"
LOOPBACK = "127.0.0.1"

_lock = threading.Lock()


@functools.cache
def secret() -> str:
    """This kernel's secret for its view server: 43 random URL-safe characters, made once per process.

    Returns
    -------
    str
        The same string for every call in this process; another process (another kernel) has its own.

    Examples
    --------
    >>> secret() == secret() and len(secret()) >= 43 and secret() != "wslink-secret"
    True
    """
    return secrets.token_urlsafe(32)


def with_secret(handler):
    """A ``show_trame`` handler that gives the view's address this kernel's `secret`, then calls ``handler``.

    The address also names the server's `LOOPBACK` instead of ``localhost`` (see `_view_address`).

    Parameters
    ----------
    handler : callable
        ``handler(viewer, src, **kwargs)``, as pyvista's ``jupyter_kwargs={"handler": ...}`` takes it.

    Returns
    -------
    callable
        The same call, with ``src`` carrying ``secret=<this kernel's secret>`` in its query.
    """

    @functools.wraps(handler)
    def secured(viewer, src, **kwargs):
        return handler(viewer, _view_address(src), **kwargs)

    return secured


def _view_address(src: str) -> str:
    """The iframe's address ``src`` with its ``secret`` set to this kernel's (any other one dropped).

    A direct address to ``localhost`` (pyvista's default) becomes one to `LOOPBACK`, where the server
    listens: the view's page is then another *site* than a JupyterLab opened at ``localhost`` (as
    ``tpskin lab`` and ``jupyter lab`` open it), and a browser that isolates sites (Chromium: measured;
    Firefox's too) gives it its own renderer process. Sharing JupyterLab's process, every picture the view
    loads waited for the notebook page's work on the same main thread, and the other way round
    (benchmarks/README.md, issue 21). A proxied address (JupyterHub, Binder) is the notebook's own origin
    and stays as it is.

    >>> _view_address("/user/a/proxy/8/index.html?ui=p&reconnect=auto") == (
    ...     "/user/a/proxy/8/index.html?ui=p&reconnect=auto&secret=" + secret())
    True
    >>> _view_address("http://localhost:8123/index.html?ui=p").split("?")[0]
    'http://127.0.0.1:8123/index.html'
    """
    parts = urlsplit(src)
    if parts.hostname == "localhost" and parts.port is not None:
        parts = parts._replace(netloc=f"{LOOPBACK}:{parts.port}")
    query = [(k, v) for k, v in parse_qsl(parts.query, keep_blank_values=True) if k != "secret"]
    return urlunsplit(parts._replace(query=urlencode([*query, ("secret", secret())])))


def view_server() -> str:
    """Start this kernel's view server if it is not running yet; return its name for ``show_trame``.

    The server listens on `LOOPBACK` at a free port and accepts only websocket clients whose hello
    carries `secret`. Pass the name as ``jupyter_kwargs={"name": view_server(), ...}``.

    Returns
    -------
    str
        `SERVER_NAME`.

    Raises
    ------
    RuntimeError
        If trame's command-line arguments (``TRAME_ARGS``) ask for another secret, a key file or an
        address that is not the loopback, or if the started server does not hold this kernel's secret.
    """
    with _lock:
        from trame_pyvista.jupyter import elegantly_launch
        from trame_pyvista.widgets import get_server

        server = get_server(SERVER_NAME)
        if not server.running:
            configure(server)
            elegantly_launch(server, host=LOOPBACK, port=0, wslink_backend="aiohttp")
        if server.protocol is None or server.protocol.secret != secret():
            raise RuntimeError("tpskin's view server did not start with this kernel's secret")
        return SERVER_NAME


def configure(server) -> None:
    """Make a trame server that has not started yet listen on `LOOPBACK` and require `secret`.

    trame reads its options from the command line (or ``TRAME_ARGS``) when it starts; these become
    their defaults, and options that would ask for anything else are refused.

    Parameters
    ----------
    server : trame_server.core.Server
        A server that has not started.

    Raises
    ------
    RuntimeError
        If trame's arguments set ``--authKey``, ``--authKeyFile`` or a ``--host`` that is not the loopback.
    """
    server.cli.set_defaults(authKey=secret(), authKeyFile=None, host=LOOPBACK)
    options = server.cli.parse_known_args()[0]
    if options.authKeyFile or options.authKey != secret():
        raise RuntimeError(
            "trame's arguments (TRAME_ARGS or the command line) set --authKey or --authKeyFile; "
            "tpskin's live views use a secret of their own kernel: remove them"
        )
    try:
        loopback = ipaddress.ip_address(options.host).is_loopback
    except ValueError:
        loopback = options.host == "localhost"
    if not loopback:
        raise RuntimeError(
            f"trame's arguments (TRAME_ARGS or the command line) set --host {options.host}; "
            f"tpskin's live views listen on {LOOPBACK} only (jupyter-server-proxy reaches them there)"
        )

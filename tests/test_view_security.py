"""Each kernel's live views are its own: a random secret per kernel, the loopback only, private temp folders.

A live figure is made in this process as a notebook makes it (its trame view server starts here), then raw
websocket clients speak wslink's protocol to that server, as anyone on the machine could: a ``wslink.hello``
with a ``secret``, then trame's calls (read the whole state, stop the server). docs/live-views.md says
what another user of the machine can and cannot reach.
"""

import asyncio
import functools
import os
import stat
import subprocess
import sys
import tempfile
from pathlib import Path
from urllib.parse import parse_qs, urlsplit

import pytest

from tpskin import assets
from tpskin.viewer import Figure, _server
from tpskin.viewer.environment import no_wasm_download

pytest.importorskip("trame_pyvista")
pytest.importorskip("trame_vtk")
aiohttp = pytest.importorskip("aiohttp")
msgpack = pytest.importorskip("msgpack")
psutil = pytest.importorskip("psutil")
chunking = pytest.importorskip("wslink.chunking")

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_SECRET = "wslink-secret"  # wslink's and trame's built-in default, in their clients too
REFUSED = "Authentication failed"


@pytest.fixture(scope="module")
def live_view():
    """A live figure's view, made in a hostile environment: trame told to listen everywhere."""
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("TPSKIN_VIEWER", "live")
        patch.setenv(
            "TRAME_DEFAULT_HOST", "0.0.0.0"
        )  # pyvista's and trame's switch to listen everywhere
        fig = Figure(window_size=(160, 120))
        fig.add_mesh(assets.cube(), name="cube")
        widget = fig.widget()
        yield widget
        fig.close()


def _port(widget):
    return widget.viewer.server.port


def _iframe_secret(widget):
    """The secret in the address of the view's iframe (what the browser is given)."""
    return parse_qs(urlsplit(widget.src).query)["secret"][0]


async def _session(port, secret, calls=(), *, url=None):
    """A raw wslink client: hello with ``secret``, then each ``(method, args)``; the replies, in order.

    It connects to the view server's ``ws`` endpoint on ``port``, or to ``url`` (through a proxy).
    """
    replies = []
    async with aiohttp.ClientSession() as session:
        async with session.ws_connect(url or f"http://127.0.0.1:{port}/ws") as ws:
            unchunker = chunking.UnChunker()
            unchunker.set_max_message_size(1 << 30)  # ours: we trust this server's replies

            async def call(rpc_id, method, args):
                message = {
                    "wslink": "1.0",
                    "id": rpc_id,
                    "method": method,
                    "args": args,
                    "kwargs": {},
                }
                for chunk in chunking.generate_chunks(msgpack.packb(message), 0):
                    await ws.send_bytes(chunk)
                while True:
                    frame = await asyncio.wait_for(ws.receive(), 10)
                    if frame.type != aiohttp.WSMsgType.BINARY:
                        return {"closed": frame.type.name}
                    reply = unchunker.process_chunk(frame.data)
                    if reply is not None and reply.get("id") == rpc_id:
                        return reply

            replies.append(await call("system:c0:0", "wslink.hello", [{"secret": secret}]))
            client = replies[0].get("result", {}).get("clientID", "c0")
            for n, (method, args) in enumerate(calls):
                replies.append(await call(f"rpc:{client}:{n}", method, args))
    return replies


def _run(coroutine):
    # the view server runs on this thread's event loop (as in a kernel): it serves while the client runs
    return asyncio.get_event_loop().run_until_complete(coroutine)


@functools.cache
def _secret_of_another_kernel():
    code = "from tpskin.viewer import _server; print(_server.secret())"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert done.returncode == 0, done.stderr
    return done.stdout.strip()


def test_each_kernel_has_its_own_random_secret():
    mine, other = _server.secret(), _secret_of_another_kernel()
    assert _server.secret() == mine, "one kernel keeps one secret"
    assert mine != other, "two kernels got the same secret"
    for secret in (mine, other):
        assert secret != DEFAULT_SECRET and len(secret) >= 43, secret  # 32 random bytes, URL-safe


def test_the_views_iframe_carries_this_kernels_secret(live_view):
    assert _iframe_secret(live_view) == _server.secret()
    assert live_view.viewer.server.protocol.secret == _server.secret()


@pytest.mark.parametrize("who", ["the default secret", "a wrong secret", "another kernel's secret"])
def test_a_client_without_this_kernels_secret_can_neither_read_nor_close_the_views(live_view, who):
    secret = {
        "the default secret": DEFAULT_SECRET,
        "a wrong secret": _server.secret()[:-1] + ("A" if _server.secret()[-1] != "A" else "B"),
        "another kernel's secret": _secret_of_another_kernel(),
    }[who]
    hello, state, exit_ = _run(
        _session(_port(live_view), secret, [("trame.state.get", []), ("application.exit", [])])
    )
    assert hello.get("error", {}).get("message") == REFUSED, hello
    for reply in (state, exit_):
        assert "result" not in reply and "Unauthorized" in reply["error"]["message"], reply
    assert live_view.viewer.server.running, "the server stopped for a client without the secret"
    # the view's own client still gets in after the refused one (the server was not closed)
    hello, state = _run(
        _session(_port(live_view), _iframe_secret(live_view), [("trame.state.get", [])])
    )
    assert "result" in hello and isinstance(state["result"], dict), (hello, state)


def test_the_views_own_secret_is_accepted_and_reads_the_state(live_view):
    hello, state = _run(
        _session(_port(live_view), _iframe_secret(live_view), [("trame.state.get", [])])
    )
    assert hello["result"]["clientID"], hello
    assert isinstance(state["result"], dict) and state["result"], state


def test_without_the_secret_http_serves_only_the_environments_own_files(live_view):
    """The page and scripts anyone may load come from the installed packages, nothing of the student's."""
    served = {Path(folder).resolve() for folder in live_view.viewer.server.serve.values()}
    assert served, "the view server serves no static folder (trame's modules)"
    environment = Path(sys.prefix).resolve()
    outside = [str(f) for f in served if not f.is_relative_to(environment)]
    assert not outside, f"the view server serves folders outside the environment: {outside}"


def test_the_view_server_listens_on_the_loopback_only(live_view):
    port = _port(live_view)
    listening = [
        c.laddr.ip
        for c in psutil.Process().net_connections(kind="inet")
        if c.status == psutil.CONN_LISTEN and c.laddr.port == port
    ]
    assert listening == [_server.LOOPBACK], f"port {port} listens on {listening}"


async def _through_the_proxy(lab, port, secret):
    """The view's page and a hello, through jupyter-server-proxy's ``/proxy/<port>/`` (as on a hub)."""
    base = f"{lab.url}/proxy/{port}"
    async with aiohttp.ClientSession() as session:
        async with session.get(f"{base}/index.html", params={"token": lab.token}) as page:
            text = await page.text()
    (hello,) = await _session(port, secret, url=f"{base}/ws?token={lab.token}")
    return page.status, text, hello


def test_jupyter_server_proxy_reaches_the_loopback_server_with_the_secret_only(live_view, tmp_path):
    from labdriver import JupyterLab

    pytest.importorskip("jupyter_server_proxy")
    port = _port(live_view)
    with JupyterLab(tmp_path) as lab:
        status, page, hello = _run(_through_the_proxy(lab, port, _iframe_secret(live_view)))
        assert status == 200 and "<html" in page.lower(), (status, page[:200])
        assert hello["result"]["clientID"], hello
        _, _, hello = _run(_through_the_proxy(lab, port, DEFAULT_SECRET))
        assert hello.get("error", {}).get("message") == REFUSED, hello


@pytest.mark.parametrize(
    "args", ["--host 0.0.0.0", "--authKey wslink-secret", "--authKeyFile /some/key"]
)
def test_trame_arguments_asking_for_another_address_or_secret_are_refused(monkeypatch, args):
    from trame_pyvista.widgets import get_server

    monkeypatch.setenv("TRAME_ARGS", args)
    with pytest.raises(RuntimeError, match=args.split()[0]):
        _server.configure(get_server(f"tpskin-test-{args.split()[0].strip('-')}"))


def test_without_trame_arguments_the_defaults_are_the_loopback_and_this_kernels_secret(monkeypatch):
    from trame_pyvista.widgets import get_server

    monkeypatch.delenv("TRAME_ARGS", raising=False)
    server = get_server("tpskin-test-defaults")
    _server.configure(server)
    options = server.cli.parse_known_args()[0]
    assert (options.host, options.authKey, options.authKeyFile) == (
        _server.LOOPBACK,
        _server.secret(),
        None,
    )


# ------------------------------------------------------------------ temporary folders
def _hostile_tmp(tmp_path, kind):
    """A shared temporary folder where another user made ``tpskin-no-vtk-wasm-<uid>`` first."""
    shared = tmp_path / "tmp"
    shared.mkdir()
    name = shared / f"tpskin-no-vtk-wasm-{os.getuid()}"
    elsewhere = tmp_path / "theirs"
    elsewhere.mkdir()
    if kind == "a file":
        name.write_text("not a folder")
    elif kind == "a symbolic link to their folder":
        name.symlink_to(elsewhere, target_is_directory=True)
    elif kind == "a folder open to everyone":
        name.mkdir()
        name.chmod(0o777)
    elif kind == "a folder of another user":
        name.mkdir(mode=0o700)
        os.chown(name, 65534, 65534)  # nobody
    return shared, name, elsewhere


KINDS = ["a file", "a symbolic link to their folder", "a folder open to everyone"]
if hasattr(os, "geteuid") and os.geteuid() == 0:  # only root can give a folder to another user
    KINDS.append("a folder of another user")


@pytest.mark.skipif(not hasattr(os, "getuid"), reason="user ids are POSIX")
@pytest.mark.parametrize("kind", KINDS)
def test_a_hostile_name_in_the_shared_tmp_changes_nothing(tmp_path, monkeypatch, kind):
    shared, name, elsewhere = _hostile_tmp(tmp_path, kind)
    before = (name.lstat(), sorted(elsewhere.iterdir()))
    monkeypatch.setattr(tempfile, "tempdir", str(shared))
    monkeypatch.delenv("VTK_WASM_DIR_OVERRIDE", raising=False)
    no_wasm_download()
    used = Path(os.environ["VTK_WASM_DIR_OVERRIDE"])
    info = used.lstat()
    assert used.parent == shared and used != name, used
    assert stat.S_ISDIR(info.st_mode) and info.st_uid == os.getuid(), used
    assert stat.S_IMODE(info.st_mode) == 0o700, oct(info.st_mode)
    assert (name.lstat(), sorted(elsewhere.iterdir())) == before, (
        "the other user's name was changed"
    )


def test_a_private_folder_already_ours_is_used_again(tmp_path, monkeypatch):
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    monkeypatch.delenv("VTK_WASM_DIR_OVERRIDE", raising=False)
    no_wasm_download()
    first = os.environ.pop("VTK_WASM_DIR_OVERRIDE")
    no_wasm_download()
    assert (
        os.environ["VTK_WASM_DIR_OVERRIDE"]
        == first
        == str(tmp_path / f"tpskin-no-vtk-wasm-{os.getuid()}")
    )


def test_no_fixed_name_in_the_shared_tmp_is_left_in_the_package():
    """Only `_kit.private_temp_folder` joins a name to the temporary directory; no "/tmp/..." literal,
    except the grader's, which names a folder inside its sandbox's own private /tmp."""
    found = []
    for path in sorted((ROOT / "tpskin").rglob("*.py")):
        for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            where = f"{path.relative_to(ROOT)}:{n}"
            if "gettempdir" in line and path.name != "_kit.py":
                found.append(where)
            # the sandbox's own folder, inside its private /tmp
            inside = path.name == "isolation.py" and line.startswith("INSIDE = ")
            if ('"/tmp/' in line or "'/tmp/" in line) and not inside:
                found.append(where)
    assert not found, f"a fixed name in the shared temporary folder: {found}"

"""The Jupyter server's kernel websocket without Nagle's algorithm (tpskin.labserver, `tpskin lab`).

Each case starts a real Jupyter server in a child process, opens a kernel's websocket to it as a browser
does and reads ``TCP_NODELAY`` on the server's end of that socket.
"""

import json
import subprocess
import sys
import textwrap

import pytest

from tpskin.cli import lab_command
from tpskin.labsettings import KERNEL_CONNECTION_ARGUMENT

pytest.importorskip("jupyter_server")

# Run in a child process: a Jupyter server on a free port, in this process's event loop; one kernel and
# its websocket; prints {"nodelay": TCP_NODELAY on the server's socket, "class": the connection class}.
SERVER_SOCKET = textwrap.dedent(
    """
    import json, socket, sys, tempfile
    from jupyter_server.serverapp import ServerApp
    from jupyter_server.services.kernels.connection.channels import ZMQChannelsWebsocketConnection
    from tornado.escape import json_decode
    from tornado.httpclient import AsyncHTTPClient
    from tornado.ioloop import IOLoop
    from tornado.websocket import websocket_connect

    root = tempfile.mkdtemp()
    with socket.socket() as free:
        free.bind(("127.0.0.1", 0))
        port = free.getsockname()[1]
    app = ServerApp()
    app.initialize(argv=[f"--port={port}", "--ip=127.0.0.1", "--ServerApp.port_retries=0",
                         "--IdentityProvider.token=t", "--ServerApp.open_browser=False",
                         f"--ServerApp.root_dir={root}", "--allow-root", *sys.argv[1:]])
    # (the server binds its port on the loop's first turn, before main runs)


    async def main():
        http = AsyncHTTPClient()
        base = f"http://127.0.0.1:{port}/api/kernels"
        kernel = json_decode((await http.fetch(f"{base}?token=t", method="POST", body="{}")).body)
        ws = await websocket_connect(f"ws://127.0.0.1:{port}/api/kernels/{kernel['id']}/channels?token=t")
        for _ in range(100):  # until the server has the connection open
            handlers = list(ZMQChannelsWebsocketConnection._open_sessions.values())
            if handlers and handlers[0].ws_connection is not None:
                break
            await __import__("asyncio").sleep(0.05)
        handler = handlers[0]
        server_socket = handler.ws_connection.stream.socket
        got = {"nodelay": bool(server_socket.getsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY)),
               "class": type(handler.connection).__name__}
        ws.close()
        await http.fetch(f"{base}/{kernel['id']}?token=t", method="DELETE")
        print(json.dumps(got))


    IOLoop.current().run_sync(main, timeout=60)
    """
)


def _server_socket(*args):
    done = subprocess.run(
        [sys.executable, "-c", SERVER_SOCKET, *args],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_the_kernel_connection_tpskin_lab_names_sets_tcp_nodelay():
    got = _server_socket(KERNEL_CONNECTION_ARGUMENT)
    assert got == {"nodelay": True, "class": "NoDelayKernelConnection"}


def test_the_default_connection_keeps_nagle_on():
    """The case the class exists for: tornado's websocket leaves Nagle's algorithm on."""
    assert _server_socket() == {"nodelay": False, "class": "ZMQChannelsWebsocketConnection"}


def test_as_a_server_extension_it_replaces_the_default_connection():
    extension = '--ServerApp.jpserver_extensions={"tpskin.labserver": True}'
    assert _server_socket(extension) == {"nodelay": True, "class": "NoDelayKernelConnection"}


def test_tpskin_lab_names_it_unless_told_another(tmp_path):
    cmd, _, _ = lab_command(tmp_path, ["--no-browser"], as_root=False)
    assert KERNEL_CONNECTION_ARGUMENT in cmd
    other = "--ServerApp.kernel_websocket_connection_class=my.Connection"
    cmd, _, _ = lab_command(tmp_path, ["--no-browser", other], as_root=False)
    assert [a for a in cmd if "kernel_websocket_connection_class" in a] == [other]

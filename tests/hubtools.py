"""A real JupyterHub on this machine, with one system user per student (tests/test_hub.py, benchmarks/bench_hub.py).

The hub's parts come from `.ci/run`: JupyterHub in a virtual environment made from the system's
``/usr/bin/python3`` (a Python under ``/root`` cannot run as a student) with the kit's dependencies, under
``$TPSKIN_HUB_PREFIX`` (``/opt/tpskin-hub``), and configurable-http-proxy from npm in the checkout's
``.node``. The hub runs as root with LocalProcessSpawner: each student's server and kernels run as that
student. The kit the students import is a copy of this checkout's ``tpskin``, ``notebooks`` and ``assets``
in a folder they can read (put first on their ``PYTHONPATH``), so the hub runs the code under test.

Run as a script, ``python hubtools.py probe URL`` is the "other student" (the secrets it tries in
``$TPSKIN_PROBE_SECRETS``, the hub cookies in ``$TPSKIN_PROBE_COOKIE``): a wslink client that
says hello to a trame view server with each secret, then asks it for its state, a picture, to turn its camera
and to exit, listens for what it publishes, and prints one JSON line of what it got (tests/test_hub.py runs
it as the second student, with ``runuser``).
"""

from __future__ import annotations

import contextlib
import json
import os
import pwd
import secrets
import shutil
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
#: The checkout whose tpskin, notebooks and assets the students run: this one, or ``$TPSKIN_HUB_KIT`` (e.g. an
#: older commit's ``git archive``, to see the hub test fail where the views were not yet private).
KIT = Path(os.environ.get("TPSKIN_HUB_KIT") or REPO)
PREFIX = Path(os.environ.get("TPSKIN_HUB_PREFIX", "/opt/tpskin-hub"))
VENV = PREFIX / "venv"
PROXY = REPO / ".node" / "node_modules" / ".bin" / "configurable-http-proxy"
#: trame's and wslink's built-in secret: what a view server accepts unless told otherwise.
DEFAULT_SECRET = "wslink-secret"
SECRETS_VARIABLE = "TPSKIN_PROBE_SECRETS"  # the secrets the probe tries, as a JSON list
COOKIE_VARIABLE = "TPSKIN_PROBE_COOKIE"  # the hub cookies it sends, if any
PASSWORD = "tpskin-hub-test"  # SharedPasswordAuthenticator wants 8 characters or more

# Run in a kernel: each running trame server's port and the secret its wslink hello expects.
SERVER_SECRETS = """\
import json as _json
from trame.app.core import AVAILABLE_SERVERS as _servers
_found = {}
for _s in list(_servers.values()):
    try:
        _found[str(_s.port)] = _s.protocol.secret
    except Exception:
        pass
print(_json.dumps(_found))
"""


def missing_parts() -> list[str]:
    """What this machine lacks to run a hub with system users (empty: everything is there)."""
    missing = []
    if not hasattr(os, "geteuid") or os.geteuid() != 0:
        missing.append("not root (the hub creates two system users)")
    for tool in ("useradd", "userdel", "runuser"):
        if shutil.which(tool) is None:
            missing.append(f"no {tool}")
    if (
        not (VENV / "bin" / "jupyterhub").exists()
        or not (VENV / "bin" / "jupyterhub-singleuser").exists()
    ):
        missing.append(f"no JupyterHub in {VENV} (.ci/run installs it; TPSKIN_HUB_PREFIX moves it)")
    if not PROXY.exists():
        missing.append(f"no configurable-http-proxy at {PROXY} (.ci/run: npm install)")
    if shutil.which("node") is None:
        missing.append("no node (configurable-http-proxy runs on it)")
    return missing


def free_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def listening_ports(ports) -> list[int]:
    """Those of ``ports`` that something on this machine listens on."""
    import psutil

    wanted = set(ports)
    return sorted(
        {c.laddr.port for c in psutil.net_connections(kind="tcp") if c.status == "LISTEN"} & wanted
    )


def processes_of(uid) -> list:
    """The live processes of the user ``uid`` (a zombie has ended: its parent has not reaped it yet)."""
    import psutil

    return [
        p
        for p in psutil.process_iter(["uids", "status"])
        if p.info["uids"]
        and p.info["uids"].real == uid
        and p.info["status"] != psutil.STATUS_ZOMBIE
    ]


class Students:
    """``names`` as system users with closed homes (0700), each holding ``files`` (a folder's content).

    Removed on exit (``userdel -r``), their processes stopped first by process id.
    """

    def __init__(self, names, files=None):
        self.names = list(names)
        self.files = Path(files) if files else None
        self.made = []

    def __enter__(self):
        for name in self.names:
            subprocess.run(["useradd", "--create-home", "--shell", "/bin/bash", name], check=True)
            self.made.append(name)
            home = Path(pwd.getpwnam(name).pw_dir)
            if self.files is not None:
                shutil.copytree(self.files, home, dirs_exist_ok=True)
            home.chmod(0o700)  # after the copy, which gives the folder its source's mode
            subprocess.run(["chown", "-R", f"{name}:{name}", str(home)], check=True)
        return self

    def uid(self, name) -> int:
        return pwd.getpwnam(name).pw_uid

    def home(self, name) -> Path:
        return Path(pwd.getpwnam(name).pw_dir)

    def ports(self) -> set[int]:
        """The ports every student's processes (server, kernels, view servers) listen on now."""
        found = set()
        for name in self.made:
            for proc in processes_of(self.uid(name)):
                with contextlib.suppress(Exception):
                    found |= {
                        c.laddr.port
                        for c in proc.net_connections(kind="tcp")
                        if c.status == "LISTEN"
                    }
        return found

    def leftovers(self) -> dict:
        """Each student's processes still running: {name: [command lines]}."""
        import psutil

        found = {}
        for name in self.made:
            commands = []
            for proc in processes_of(self.uid(name)):
                with contextlib.suppress(psutil.NoSuchProcess):  # ended (or became a zombie) since
                    commands.append(" ".join(proc.cmdline()[:3]))
            if commands:
                found[name] = commands
        return found

    def __exit__(self, *exc):
        for name in self.made:
            with contextlib.suppress(KeyError):
                for proc in processes_of(self.uid(name)):
                    with contextlib.suppress(Exception):
                        proc.kill()
            subprocess.run(["userdel", "--remove", name], check=False, capture_output=True)
        self.made = []


def kit_copy(folder: Path) -> Path:
    """`KIT`'s ``tpskin``, ``notebooks`` and ``assets`` copied into ``folder`` (readable by all)."""
    folder.mkdir(parents=True, exist_ok=True)
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", "_data")
    for name in ("tpskin", "notebooks", "assets"):
        shutil.copytree(KIT / name, folder / name, ignore=ignore, dirs_exist_ok=True)
    shutil.copy2(Path(__file__), folder / "hubtools.py")
    subprocess.run(["chmod", "-R", "a+rX", str(folder)], check=True)
    return folder


HUB_CONFIG = """\
c = get_config()  # noqa
c.JupyterHub.ip = "127.0.0.1"
c.JupyterHub.port = {port}
c.JupyterHub.hub_ip = "127.0.0.1"
c.JupyterHub.hub_port = {hub_port}
c.ConfigurableHTTPProxy.api_url = "http://127.0.0.1:{api_port}"
c.ConfigurableHTTPProxy.command = [{proxy!r}]
c.ConfigurableHTTPProxy.pid_file = {state!r} + "/proxy.pid"
c.JupyterHub.db_url = "sqlite:///" + {state!r} + "/jupyterhub.sqlite"
c.JupyterHub.cookie_secret_file = {state!r} + "/cookie_secret"
c.JupyterHub.pid_file = {state!r} + "/jupyterhub.pid"
c.JupyterHub.cleanup_servers = True
c.JupyterHub.cleanup_proxy = True
c.JupyterHub.authenticator_class = "shared-password"
c.SharedPasswordAuthenticator.user_password = {password!r}
c.Authenticator.allowed_users = set({users!r})
c.JupyterHub.spawner_class = "jupyterhub.spawner.LocalProcessSpawner"
c.Spawner.cmd = [{singleuser!r}]
c.Spawner.default_url = "/lab"
c.Spawner.args = {server_args!r}
c.Spawner.notebook_dir = "~"
c.Spawner.start_timeout = 180
c.Spawner.http_timeout = 180
c.Spawner.environment = {environment!r}
"""


class Hub:
    """JupyterHub on free local ports, for ``users``; ``kit`` goes first on the students' ``PYTHONPATH``.

    Stopped on exit (SIGTERM: with ``cleanup_servers`` it stops the proxy, the servers and their kernels).
    ``ports()`` lists the ports it and its servers listened on, to check afterwards that none is left.
    """

    def __init__(self, users, kit, *, state=None, environment=None, keep_log=None):
        self.users = list(users)
        self.kit = Path(kit)
        self.port, self.hub_port, self.api_port = free_port(), free_port(), free_port()
        self._tmp = None
        self.state = Path(state) if state else None
        self.environment = {
            "PATH": f"{VENV / 'bin'}:/usr/local/bin:/usr/bin:/bin",
            "PYTHONPATH": str(self.kit),
            "VTK_DEFAULT_OPENGL_WINDOW": "vtkEGLRenderWindow",
            **(environment or {}),
        }
        self.process = None
        self.server_ports = set()
        self.log_path = None
        self.keep_log = keep_log  # where to copy the hub's log on exit

    @property
    def url(self):
        return f"http://127.0.0.1:{self.port}"

    def server_args(self):
        """The single-user servers' arguments: ``window.jupyterapp``, which tests/labdriver.py reads, and
        the kit's kernel websocket without Nagle's wait (docs/deploying.md), when the kit has it."""
        from labdriver import KERNEL_CONNECTION_ARGUMENT

        args = ["--LabApp.expose_app_in_browser=True"]
        if KERNEL_CONNECTION_ARGUMENT and (self.kit / "tpskin" / "labserver.py").exists():
            args.append(KERNEL_CONNECTION_ARGUMENT)
        return args

    def __enter__(self):
        if self.state is None:
            self._tmp = tempfile.TemporaryDirectory(prefix="tpskin-hub-")
            self.state = Path(self._tmp.name)
        self.state.mkdir(parents=True, exist_ok=True)
        self.state.chmod(0o700)
        config = self.state / "jupyterhub_config.py"
        config.write_text(
            HUB_CONFIG.format(
                port=self.port,
                hub_port=self.hub_port,
                api_port=self.api_port,
                proxy=str(PROXY),
                state=str(self.state),
                password=PASSWORD,
                users=sorted(self.users),
                singleuser=str(VENV / "bin" / "jupyterhub-singleuser"),
                environment=self.environment,
                server_args=self.server_args(),
            )
        )
        self.log_path = self.state / "jupyterhub.log"
        self._log = open(self.log_path, "w")
        env = {k: v for k, v in os.environ.items() if not k.startswith(("JUPYTER", "PYTHON"))}
        env["PATH"] = f"{VENV / 'bin'}:{PROXY.parent}:{env.get('PATH', '/usr/bin:/bin')}"
        self.process = subprocess.Popen(
            [str(VENV / "bin" / "jupyterhub"), "-f", str(config)],
            stdout=self._log,
            stderr=subprocess.STDOUT,
            cwd=self.state,
            env=env,
        )
        deadline = time.monotonic() + 90
        while time.monotonic() < deadline:
            if self.process.poll() is not None:
                raise RuntimeError(f"JupyterHub exited early:\n{self.log()}")
            with contextlib.suppress(OSError):
                urllib.request.urlopen(f"{self.url}/hub/api", timeout=2)
                return self
            time.sleep(0.5)
        raise RuntimeError(f"JupyterHub did not answer within 90 s:\n{self.log()}")

    def log(self, tail=4000) -> str:
        return self.log_path.read_text(errors="replace")[-tail:] if self.log_path else ""

    def login(self, context, name):
        """Post ``name``'s login form in a new page of a Playwright ``context``; the hub then spawns their server.

        Returns the page at once: `wait_for_lab` waits for the server (log every student in first, then wait,
        so that their servers start together).
        """
        page = context.new_page()
        page.goto(f"{self.url}/hub/login")
        page.fill("input[name=username]", name)
        page.fill("input[name=password]", PASSWORD)
        page.click("input[type=submit], button[type=submit]")
        return page

    def wait_for_lab(self, page, name, timeout=240):
        page.wait_for_url(f"**/user/{name}/lab**", timeout=timeout * 1000, wait_until="commit")

    def user_url(self, name) -> str:
        return f"{self.url}/user/{name}"

    def notebook_url(self, name, relpath) -> str:
        return f"{self.user_url(name)}/lab/tree/{relpath}?reset"

    def ports(self) -> set[int]:
        return {self.port, self.hub_port, self.api_port} | self.server_ports

    def __exit__(self, *exc):
        if self.process is not None and self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(60)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait(10)
        self._log.close()
        if self.keep_log is not None:
            shutil.copy2(self.log_path, self.keep_log)
        if self._tmp is not None:
            self._tmp.cleanup()


class UserLab:
    """What `labdriver.open_notebook` needs of a lab: one student's JupyterLab behind the hub."""

    def __init__(self, hub, name):
        self.hub, self.name = hub, name

    def notebook_url(self, relpath):
        return self.hub.notebook_url(self.name, relpath)


VIEW_CELLS = (
    "import numpy as np\n"
    "import tpskin\n"
    "from tpskin import viewer\n"
    "print('tpskin from', tpskin.__file__)",
    "arm = tpskin.assets.arm(n_around=24, n_rings=49, radius=0.2)\n"
    "skeleton = tpskin.Skeleton.from_joints(['upper_arm', 'forearm'], [-1, 0], [[0, 0, 0], [1, 0, 0]],\n"
    "                                       tips={'forearm': [2, 0, 0]})\n"
    "weights = tpskin.inverse_distance_weights(arm.vertices, skeleton.bone_segments(), power=2)\n"
    "\n"
    "\n"
    "def bent(bend=10.0):\n"
    "    turn = tpskin.rotation_matrix([0, -1, 0], np.radians(bend))\n"
    "    transforms = skeleton.skinning_transforms(np.stack([np.eye(3), turn]))\n"
    "    return tpskin.linear_blend_skinning(arm.vertices, weights, transforms)\n"
    "\n"
    "\n"
    "fig = viewer.Figure(window_size=(480, 300), title='my elbow')\n"
    "fig.add_mesh(bent(), arm.faces, name='arm', edges=False, shading='smooth')\n"
    "fig.set_view('xz')\n"
    "viewer.interact(fig, bent, frame_motion=False, bend=(0.0, 120.0, 10.0, 1.0))",
)


def view_notebook(path: Path) -> Path:
    """A two-cell notebook with one live view and one slider (bending an arm): what each student opens."""
    import nbformat

    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell(source) for source in VIEW_CELLS]
    nb.metadata["kernelspec"] = {
        "name": "python3",
        "display_name": "Python 3",
        "language": "python",
    }
    nbformat.write(nb, path)
    return path


def home_files(folder: Path, notebook="hub-view.ipynb") -> Path:
    """What goes into each student's home: the student edition in ``work/``, the view notebook, no news pop-up."""
    folder.mkdir(parents=True, exist_ok=True)
    subprocess.run(
        [
            sys.executable,
            "-c",
            "from tpskin.cli import main; main()",
            "release",
            str(folder / "work"),
        ],
        check=True,
        capture_output=True,
        env={**os.environ, "PYTHONPATH": str(KIT)},
    )
    view_notebook(folder / notebook)
    settings = folder / ".jupyter" / "lab" / "user-settings" / "@jupyterlab" / "apputils-extension"
    settings.mkdir(parents=True, exist_ok=True)
    (settings / "notification.jupyterlab-settings").write_text(
        '{"fetchNews": "false", "checkForUpdates": false}'
    )
    return folder


def open_live_views(pages, hub, notebook="hub-view.ipynb", timeout=300):
    """Open ``notebook`` in each student's JupyterLab (``pages``: {name: page}) and Run All, all at once.

    Returns {name: (the output holding the view and its slider, the view)}. Raises AssertionError with the
    cells' errors when a cell fails.
    """
    from labdriver import errors_in_outputs, kernel_status, wait_until

    for name, page in pages.items():
        page.goto(hub.notebook_url(name, notebook), wait_until="commit")
    for page in pages.values():
        page.wait_for_selector(".jp-NotebookPanel .jp-Notebook", timeout=120000)
    for name, page in pages.items():
        wait_until(lambda p=page: kernel_status(p) == "idle", 120, what=f"{name}'s kernel to start")
        page.evaluate("() => { window.jupyterapp.commands.execute('notebook:run-all-cells'); }")
    time.sleep(1.0)

    def finished(page):
        if kernel_status(page) != "idle":
            return False
        prompts = page.locator(".jp-CodeCell .jp-InputPrompt").all_inner_texts()
        return not any("*" in p for p in prompts)

    found = {}
    for name, page in pages.items():
        wait_until(
            lambda p=page: finished(p), timeout, interval=0.5, what=f"{name}'s cells to finish"
        )
        errors = (
            errors_in_outputs(page)
            + page.locator(
                ".jp-OutputArea-output[data-mime-type='application/vnd.jupyter.error']"
            ).all_inner_texts()
        )
        assert not errors, f"{name}'s notebook printed errors: {errors}"
        output = page.locator(".jp-OutputArea-output:has(iframe):has(.widget-slider)").first
        wait_until(lambda o=output: o.count() > 0, 60, what=f"{name}'s live view")
        output.evaluate(
            "e => e.scrollIntoView({block: 'center'})"
        )  # no wait for "stable" under load
        found[name] = (output, output.locator("iframe").first)
    for name, (_, view) in found.items():
        wait_until(lambda v=view: picture(v), 90, what=f"{name}'s view to show a picture")
    return found


def picture(view, min_colours=20):
    """The view's pixels, once it shows more than a blank page."""
    from labdriver import element_pixels, n_colours

    image = element_pixels(view)
    return image if n_colours(image) >= min_colours else None


def changed(view, before, fraction=0.002):
    """The view's pixels once they differ from ``before`` (else None)."""
    from labdriver import element_pixels

    image = element_pixels(view)
    if image.shape != before.shape:
        return image
    return image if (image != before).mean() > fraction else None


def settled(view, quiet=1.5, timeout=30):
    """The view's pixels once they have not changed for ``quiet`` seconds (a sharper picture follows a drag)."""
    from labdriver import element_pixels

    last, since = element_pixels(view), time.monotonic()
    deadline = since + timeout
    while time.monotonic() < deadline:
        time.sleep(0.3)
        now = element_pixels(view)
        if now.shape != last.shape or (now != last).mean() > 0.0005:
            last, since = now, time.monotonic()
        elif time.monotonic() - since >= quiet:
            return now
    raise TimeoutError(f"the view kept changing for {timeout} s")


def drag_slider(page, output, pixels=120, steps=12):
    """Drag the output's slider handle with the mouse by ``pixels`` (negative: to the left)."""
    handle = output.locator(".widget-slider .noUi-handle").first
    box = handle.bounding_box()
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    page.mouse.move(x, y)
    page.mouse.down()
    page.mouse.move(x + pixels, y, steps=steps)
    page.mouse.up()
    return output.locator(".widget-slider .widget-readout").first.inner_text()


def view_port(view, name) -> int:
    """The port of the view server behind an iframe whose address is ``/user/<name>/proxy/<port>/...``."""
    import re

    src = view.get_attribute("src") or ""
    match = re.search(rf"/user/{re.escape(name)}/proxy/(\d+)/", src)
    if not match:
        raise AssertionError(f"the view's address does not go through {name}'s proxy: {src!r}")
    return int(match.group(1))


def run_probe(
    url,
    secrets_to_try,
    *,
    user=None,
    cookie=None,
    origin=None,
    listen=0.0,
    exit_each=False,
    script=None,
):
    """Start `probe` (as ``user`` with ``runuser`` when given); returns the running process (JSON on stdout).

    ``script``: this file, or a copy ``user`` can read (`kit_copy` makes one).
    """
    python = str(VENV / "bin" / "python") if user else sys.executable
    script = Path(script or __file__)
    command = [python, str(script), "probe", url, "--listen", str(listen)]
    # the secrets and the cookie in the environment, which only the probe's user can read (a command line
    # is public)
    env = {
        **os.environ,
        SECRETS_VARIABLE: json.dumps(list(secrets_to_try)),
        COOKIE_VARIABLE: cookie or "",
    }
    if origin:
        command += ["--origin", origin]
    if exit_each:
        command.append("--exit")
    if user:
        command = ["runuser", "-u", user, "--", *command]
    return subprocess.Popen(
        command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd="/", env=env
    )


# ---------------------------------------------------------------------------------------------------------
# The other student's wslink client (run as a script; imports aiohttp and msgpack, which trame brings)

CALLS = (  # what a client that passed the hello could do to someone else's views
    ("read the state", "trame.state.get", []),
    ("read a picture", "viewport.image.push", [{"view": -1, "size": [300, 200]}]),
    (
        "turn the camera",
        "viewport.mouse.interaction",
        [{"action": "down", "view": -1, "buttonLeft": 1, "x": 0.5, "y": 0.5}],
    ),
)


def _refused(reply) -> bool:
    error = reply.get("error") if isinstance(reply, dict) else None
    return bool(error) and any(
        word in str(error.get("message", "")) for word in ("Unauthorized", "Authentication")
    )


class _Client:
    """One wslink connection: calls by id, and a count of what the server publishes meanwhile."""

    def __init__(self, ws):
        from wslink.chunking import UnChunker

        self.ws = ws
        self.unchunker = UnChunker()
        self.unchunker.set_max_message_size(1 << 31)
        self.answers = {}
        self.published = 0
        self.published_bytes = 0

    async def call(self, rpcid, method, args):
        import msgpack
        from wslink.chunking import generate_chunks

        message = {"wslink": "1.0", "id": rpcid, "method": method, "args": args, "kwargs": {}}
        for chunk in generate_chunks(msgpack.packb(message), 512 * 1024):
            await self.ws.send_bytes(chunk)
        return await self.wait(rpcid, 10.0)

    async def wait(self, rpcid, timeout):
        """The answer to ``rpcid`` (an error dict if none comes within ``timeout`` s)."""
        import aiohttp

        deadline = time.monotonic() + timeout
        while rpcid not in self.answers and time.monotonic() < deadline:
            try:
                msg = await self.ws.receive(timeout=max(0.05, deadline - time.monotonic()))
            except TimeoutError:
                break
            if msg.type in (
                aiohttp.WSMsgType.CLOSE,
                aiohttp.WSMsgType.CLOSED,
                aiohttp.WSMsgType.CLOSING,
            ):
                return {"error": {"message": "connection closed"}, "closed": True}
            if msg.type != aiohttp.WSMsgType.BINARY:
                continue
            full = self.unchunker.process_chunk(msg.data)
            if isinstance(full, dict) and str(full.get("id", "")).startswith(
                ("system:c0:", "rpc:c0:")
            ):
                self.answers[full["id"]] = full
            elif full is not None:
                self.published += 1
                self.published_bytes += len(msg.data)
        return self.answers.get(rpcid, {"error": {"message": "no answer"}})


async def _probe(url, secrets_to_try, cookie, origin, listen, exit_each):
    import asyncio

    import aiohttp
    import msgpack

    headers = {"Cookie": cookie} if cookie else {}
    if origin:
        headers["Origin"] = origin
    report = []
    for k, secret in enumerate(secrets_to_try):
        entry = {"secret": "default" if secret == DEFAULT_SECRET else "other", "calls": {}}
        report.append(entry)
        try:
            async with (
                aiohttp.ClientSession() as session,
                session.ws_connect(url, headers=headers, max_msg_size=0) as ws,
            ):
                client = _Client(ws)
                hello = await client.call("system:c0:0", "wslink.hello", [{"secret": secret}])
                entry["hello"] = "accepted" if "result" in hello else "refused"
                for n, (what, method, args) in enumerate(CALLS, start=1):
                    reply = await client.call(f"rpc:c0:{n}", method, args)
                    refused = _refused(reply) or reply.get("closed")
                    entry["calls"][what] = (
                        "refused" if refused else f"answered ({len(msgpack.packb(reply))} bytes)"
                    )
                if listen:
                    await client.wait("never", listen)
                if exit_each:
                    reply = await client.call("rpc:c0:9", "application.exit", [])
                    entry["calls"]["close the server"] = (
                        "refused" if _refused(reply) else "answered"
                    )
                entry["published"] = [client.published, client.published_bytes]
                if k + 1 < len(secrets_to_try):
                    await asyncio.sleep(0.5)
        except (aiohttp.ClientError, OSError) as exc:
            entry["hello"] = f"no connection ({type(exc).__name__}: {exc})"
    return report


def main(argv=None):
    import argparse
    import asyncio

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    probe = sub.add_parser("probe", help="say hello to a trame view server and try to use it")
    probe.add_argument("url")
    probe.add_argument("--origin")
    probe.add_argument("--listen", type=float, default=0.0)
    probe.add_argument(
        "--exit", action="store_true", help="ask the server to exit after each secret's calls"
    )
    args = parser.parse_args(argv)
    report = asyncio.run(
        _probe(
            args.url,
            json.loads(os.environ.get(SECRETS_VARIABLE, "[]")) or [DEFAULT_SECRET],
            os.environ.get(COOKIE_VARIABLE) or None,
            args.origin,
            args.listen,
            args.exit,
        )
    )
    print(json.dumps({"user": pwd.getpwuid(os.getuid()).pw_name, "report": report}))


def random_secret() -> str:
    return secrets.token_urlsafe(24)


if __name__ == "__main__":
    main()

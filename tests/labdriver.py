"""Drive a real JupyterLab in headless Chromium (Debian's, through Playwright; no browser download).

Used by tests/test_browser.py and benchmarks/bench_live.py. See ../shared/notes for why it is done this way:
`?reset` so that no restored workspace gets in the way, kernel status read from the notebook's own session,
JupyterLab commands started without awaiting their promise.
"""

from __future__ import annotations

import contextlib
import json
import os
import secrets
import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import numpy as np

try:  # the server's argument for the kernel websocket without Nagle's wait (tpskin.labserver)
    from tpskin.labsettings import KERNEL_CONNECTION_ARGUMENT
except ImportError:  # an older kit first on PYTHONPATH (a benchmark's "before"): tornado's default
    KERNEL_CONNECTION_ARGUMENT = None

CHROMIUM_FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]


def find_chromium() -> str | None:
    for name in ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable"):
        path = shutil.which(name)
        if path:
            return path
    return None


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class JupyterLab:
    """A JupyterLab server on a free local port, serving ``root``; stopped on exit.

    ``comms`` is JupyterLab's ``commsOverSubshells``: ``"perCommTarget"`` (JupyterLab 4.6's default, widget
    messages on a kernel side thread) unless told, whatever the environment's overrides.json says;
    ``"disabled"`` is what ``tpskin lab`` sets. ``nodelay``: the kernel's websocket without Nagle's
    algorithm, as ``tpskin lab`` starts the server (`tpskin.labserver`); False: tornado's default.
    """

    def __init__(self, root, *, log_path=None, env=None, comms="perCommTarget", nodelay=True):
        self.comms = comms
        self.nodelay = nodelay
        self.root = Path(root)
        self.port = free_port()
        self.token = secrets.token_hex(12)
        self.log_path = Path(log_path) if log_path else self.root / "jupyterlab.log"
        self.env = {**os.environ, **(env or {})}
        self.env.pop("TPSKIN_VIEWER", None)  # the point is the live view
        self.process = None

    @property
    def url(self):
        return f"http://127.0.0.1:{self.port}"

    def __enter__(self):
        settings = self.root / ".lab-settings"
        workspaces = self.root / ".lab-workspaces"
        settings.mkdir(exist_ok=True)
        workspaces.mkdir(exist_ok=True)
        # no "news" pop-up over the views
        (settings / "@jupyterlab").mkdir(exist_ok=True)
        (settings / "@jupyterlab" / "apputils-extension").mkdir(exist_ok=True)
        (
            settings / "@jupyterlab" / "apputils-extension" / "notification.jupyterlab-settings"
        ).write_text('{"fetchNews": "false", "checkForUpdates": false}')
        # by default JupyterLab 4.6's: widget messages on a kernel side thread, the case that crashes a
        # kernel rendering VTK in a slider callback. Set here so the tests exercise it whatever the
        # environment's overrides.json (which `tpskin lab` sets to "disabled") says.
        (
            settings / "@jupyterlab" / "apputils-extension" / "kernels-settings.jupyterlab-settings"
        ).write_text(json.dumps({"commsOverSubshells": self.comms}))
        self._log = open(self.log_path, "w")
        self.process = subprocess.Popen(
            [
                sys.executable,
                "-m",
                "jupyter",
                "lab",
                "--no-browser",
                "--ip",
                "127.0.0.1",
                f"--port={self.port}",
                "--allow-root",
                f"--ServerApp.token={self.token}",
                "--LabApp.expose_app_in_browser=True",
                f"--ServerApp.root_dir={self.root}",
                f"--LabApp.user_settings_dir={settings}",
                f"--LabApp.workspaces_dir={workspaces}",
                "--ServerApp.open_browser=False",
                *(
                    [KERNEL_CONNECTION_ARGUMENT]
                    if self.nodelay and KERNEL_CONNECTION_ARGUMENT
                    else []
                ),
            ],
            stdout=self._log,
            stderr=subprocess.STDOUT,
            env=self.env,
            cwd=self.root,
        )
        deadline = time.monotonic() + 90
        while time.monotonic() < deadline:
            if self.process.poll() is not None:
                raise RuntimeError(
                    f"JupyterLab exited early; see {self.log_path}:\n{self.log_path.read_text()[-3000:]}"
                )
            with contextlib.suppress(OSError):
                urllib.request.urlopen(f"{self.url}/api/status?token={self.token}", timeout=2)
                return self
            time.sleep(0.5)
        raise RuntimeError(f"JupyterLab did not answer within 90 s; see {self.log_path}")

    def __exit__(self, *exc):
        if self.process is not None and self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(20)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait(10)
        self._log.close()

    def shutdown_kernels(self):
        """Stop every kernel (each notebook's kernel holds a render window and a trame server)."""
        import json

        with urllib.request.urlopen(f"{self.url}/api/kernels?token={self.token}", timeout=10) as r:
            kernels = json.loads(r.read())
        for kernel in kernels:
            req = urllib.request.Request(
                f"{self.url}/api/kernels/{kernel['id']}?token={self.token}", method="DELETE"
            )
            with contextlib.suppress(OSError):
                urllib.request.urlopen(req, timeout=30)

    def shutdown_kernel(self, kernel_id):
        """Stop one kernel (by its id, `kernel_id`), leaving the other notebooks' kernels running."""
        req = urllib.request.Request(
            f"{self.url}/api/kernels/{kernel_id}?token={self.token}", method="DELETE"
        )
        with contextlib.suppress(OSError):
            urllib.request.urlopen(req, timeout=30)

    def notebook_url(self, relpath):
        """The notebook's page at ``localhost``, as ``tpskin lab`` and ``jupyter lab`` open it.

        (The server's API is called at `url`, 127.0.0.1.) The address matters: the live views' pages are
        at 127.0.0.1, another site, so the browser gives them their own process, as a student's does.
        """
        return f"http://localhost:{self.port}/lab/tree/{relpath}?reset&token={self.token}"


_PLAYWRIGHT = {"instance": None, "users": 0}


@contextlib.contextmanager
def playwright():
    """The process's one Playwright (its sync API cannot run twice at once in a thread).

    The first user starts it, the last one to leave stops it: the session's Chromium (conftest's
    ``browser``) and a test's own (the hub's students, software WebGL) share it.
    """
    from playwright.sync_api import sync_playwright

    if _PLAYWRIGHT["instance"] is None:
        _PLAYWRIGHT["instance"] = sync_playwright().start()
    _PLAYWRIGHT["users"] += 1
    try:
        yield _PLAYWRIGHT["instance"]
    finally:
        _PLAYWRIGHT["users"] -= 1
        if _PLAYWRIGHT["users"] == 0:
            _PLAYWRIGHT["instance"].stop()
            _PLAYWRIGHT["instance"] = None


@contextlib.contextmanager
def chromium(executable=None, extra_args=()):
    """A headless Chromium (`CHROMIUM_FLAGS` and ``extra_args``), launched by the process's `playwright`."""
    executable = executable or find_chromium()
    if executable is None:
        raise RuntimeError("no Chromium found (Debian: apt-get install chromium)")
    with playwright() as p:
        browser = p.chromium.launch(executable_path=executable, args=[*CHROMIUM_FLAGS, *extra_args])
        try:
            yield browser
        finally:
            browser.close()


def wait_until(predicate, timeout, interval=0.25, what="condition"):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = predicate()
        if value is not None and value is not False:
            return value
        time.sleep(interval)
    raise TimeoutError(f"timed out after {timeout} s waiting for {what}")


def _kernel_field(page, field):
    """A field of the current notebook's own kernel (``status``, ``id``), or None when it has none."""
    return page.evaluate(
        """(field) => {
            const w = window.jupyterapp && window.jupyterapp.shell.currentWidget;
            const k = w && w.sessionContext && w.sessionContext.session && w.sessionContext.session.kernel;
            return k ? k[field] : null;
        }""",
        field,
    )


def kernel_status(page):
    """The kernel status of the current notebook's own session ('idle', 'busy', ... or None)."""
    return _kernel_field(page, "status")


def kernel_id(page):
    """The id of the current notebook's own kernel (None when it has none)."""
    return _kernel_field(page, "id")


def close_notebook_page(page, lab):
    """Close ``page`` and stop its notebook's kernel (each holds a render window and a trame server);
    other pages' kernels keep running."""
    try:
        kernel = kernel_id(page)
    except Exception:  # a page already closed or crashed: nothing to read
        kernel = None
    page.close()
    if kernel is not None:
        lab.shutdown_kernel(kernel)


def run_all_cells(page, timeout=600):
    """Run every cell and wait until JupyterLab's Run All has ended and the kernel is idle with no cell
    left queued or running.

    The end of Run All is its command's promise (kept in the page, never awaited by Playwright): the
    prompts alone can say "done" too early, a windowed notebook renders only the cells in sight.
    """
    wait_until(lambda: kernel_status(page) == "idle", 120, what="the notebook's kernel to start")
    page.evaluate(
        """() => {
            window.__tpskinRunAll = false;
            const ended = () => { window.__tpskinRunAll = true; };
            window.jupyterapp.commands.execute('notebook:run-all-cells').then(ended, ended);
        }"""
    )

    def finished():
        if not page.evaluate("() => window.__tpskinRunAll === true"):
            return False
        if kernel_status(page) != "idle":
            return False
        prompts = page.locator(".jp-CodeCell .jp-InputPrompt").all_inner_texts()
        return not any("*" in p for p in prompts)

    wait_until(finished, timeout, interval=0.25, what="all cells to finish")


def kernel_output(page, code, timeout_ms=30000):
    """Run ``code`` in the current notebook's kernel (not in a cell) and return what it printed."""
    return page.evaluate(
        """async ([code, timeoutMs]) => {
            const w = window.jupyterapp.shell.currentWidget;
            const kernel = w.sessionContext.session.kernel;
            let out = "";
            const future = kernel.requestExecute({code: code, silent: false, store_history: false});
            future.onIOPub = (msg) => {
                if (msg.header.msg_type === "stream") { out += msg.content.text; }
                if (msg.header.msg_type === "error") { out += "ERROR " + msg.content.evalue; }
            };
            const timer = new Promise((resolve) => setTimeout(() => resolve("timeout"), timeoutMs));
            await Promise.race([future.done, timer]);
            return out;
        }""",
        [code, timeout_ms],
    )


def views_in_own_process(page) -> int:
    """How many of the page's live views run in a renderer process of their own.

    Chromium lists an out-of-process iframe as a target of type ``iframe``: a view's page at another site
    than JupyterLab's (127.0.0.1 against localhost) gets its own process and main thread; at JupyterLab's
    site it shares JupyterLab's, and each picture it loads waits for the notebook page's work.
    """
    cdp = page.context.browser.new_browser_cdp_session()
    try:
        targets = cdp.send("Target.getTargets")["targetInfos"]
    finally:
        cdp.detach()
    return sum(t["type"] == "iframe" and "index.html" in t["url"] for t in targets)


def open_notebook(page, lab, relpath):
    page.goto(lab.notebook_url(relpath))
    page.wait_for_selector(".jp-NotebookPanel .jp-Notebook", timeout=60000)


def element_pixels(locator) -> np.ndarray:
    """A screenshot of one element as an (h, w, 3) uint8 array."""
    import io

    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(locator.screenshot())).convert("RGB"))


def n_colours(image) -> int:
    return len(np.unique(image.reshape(-1, 3), axis=0))


def cell_texts(page) -> list[tuple[str, str, list]]:
    """Every code cell of the current notebook as ``(source, its streams' text, its errors)``.

    Errors are ``"<name>: <value>"`` strings. Read from JupyterLab's model of the notebook, not from the
    page, so that cells scrolled out of sight count too.
    """
    return page.evaluate(
        """() => {
            const model = window.jupyterapp.shell.currentWidget.content.model;
            const cells = [];
            for (let i = 0; i < model.cells.length; i++) {
                const cell = model.cells.get(i);
                if (cell.type !== "code") continue;
                let text = "";
                const errors = [];
                for (let k = 0; k < cell.outputs.length; k++) {
                    const o = cell.outputs.get(k).toJSON();
                    if (o.output_type === "stream") text += Array.isArray(o.text) ? o.text.join("") : o.text;
                    if (o.output_type === "error") errors.push(o.ename + ": " + o.evalue);
                }
                cells.push([cell.sharedModel.getSource(), text, errors]);
            }
            return cells;
        }"""
    )


def student_edition_problems(cells) -> list[str]:
    """What is wrong with a student edition run top to bottom, from its ``(source, text, errors)`` cells.

    Every check cell must say "not done yet" (and nothing passes: no solution is left), and no cell may end
    in an error: an unfinished exercise never blocks the cells after it. Used on a run in JupyterLab
    (`cell_texts`, tests/test_browser.py) and on a headless run (tests/test_notebooks.py).
    """
    problems = []
    for k, (source, text, errors) in enumerate(cells):
        if source.lstrip().startswith("# NBVAL_CHECK_OUTPUT"):
            if "not done yet" not in text or "✅" in text or "🎉" in text:
                problems.append(f"code cell {k} (a check) printed:\n{text}")
        if errors:
            problems.append(f"code cell {k} raised {'; '.join(errors)}")
    return problems


def errors_in_outputs(page) -> list[str]:
    return page.locator(
        ".jp-OutputArea-output[data-mime-type='application/vnd.jupyter.stderr']"
    ).all_inner_texts()


class ScreenChanges:
    """Changes on screen over one element, as Chromium's compositor shows them (a CDP screencast).

    `start` records every frame the compositor sends for the page; `stop` crops each to the element's
    box and returns the times (epoch ms) of the frames whose crop differs from the previous one. This
    counts what the student sees, whichever way the element was drawn (an ``<img>`` load, a canvas).
    JPEG frames of identical content decode identically (the page does not scroll meanwhile), so any
    pixel that moves by more than ``threshold`` is a change.

    Chromium encodes every frame of the screencast, which costs the machine: ``scale`` shrinks the
    frames it sends (1: the page's size).
    """

    def __init__(self, page, locator, *, scale=1.0, threshold=16, min_pixels=20):
        self._page = page
        self._locator = locator
        self._scale = scale
        self._threshold = threshold
        self._min_pixels = min_pixels
        self._cdp = page.context.new_cdp_session(page)
        self._frames = []
        self._recording = False
        self._cdp.on("Page.screencastFrame", self._on_frame)

    def _on_frame(self, params):
        if self._recording:
            meta = params["metadata"]
            self._frames.append((1e3 * meta["timestamp"], meta, params["data"]))
        with contextlib.suppress(Exception):
            self._cdp.send("Page.screencastFrameAck", {"sessionId": params["sessionId"]})

    def start(self):
        self._box = self._locator.bounding_box()
        self._frames = []
        self._recording = True
        size = self._page.viewport_size
        self._cdp.send(
            "Page.startScreencast",
            {
                "format": "jpeg",
                "quality": 70,
                "everyNthFrame": 1,
                "maxWidth": max(1, int(size["width"] * self._scale)),
                "maxHeight": max(1, int(size["height"] * self._scale)),
            },
        )

    def stop(self) -> list[float]:
        import base64
        import io

        from PIL import Image

        self._cdp.send("Page.stopScreencast")
        self._recording = False
        box, changes, previous = self._box, [], None
        for t, meta, data in self._frames:
            image = Image.open(io.BytesIO(base64.b64decode(data)))
            scale = image.width / meta["deviceWidth"]
            top = meta.get("offsetTop", 0.0)
            crop = image.crop(
                tuple(
                    int(round(scale * v))
                    for v in (
                        box["x"],
                        box["y"] + top,
                        box["x"] + box["width"],
                        box["y"] + top + box["height"],
                    )
                )
            )
            pixels = np.asarray(crop.convert("L"), dtype=np.int16)
            if previous is not None and previous.shape == pixels.shape:
                moved = int((np.abs(pixels - previous) > self._threshold).sum())
                if moved >= self._min_pixels:
                    changes.append(t)
            previous = pixels
        return changes

    def close(self):
        with contextlib.suppress(Exception):
            self._cdp.detach()

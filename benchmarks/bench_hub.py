"""What a class costs on a JupyterHub: CPU, memory and proxy traffic per student, measured on a real hub.

Run on demand as root (it creates system users), after `.ci/run` installed the hub's parts:

    PYTHONPATH=$PWD .venv/bin/python benchmarks/bench_hub.py --json benchmarks/_data/hub.json
    PYTHONPATH=$PWD .venv/bin/python benchmarks/bench_hub.py --parts rendering --json benchmarks/_data/hub.json
    .venv/bin/python benchmarks/bench_hub.py --capacity benchmarks/_data/hub.json   # the table only

Parts (``--parts``, all by default):

* ``hub``: the harness of tests/test_hub.py (tests/hubtools.py): one JupyterHub, LocalProcessSpawner, one
  system user per student, each in headless Chromium on a notebook with one live view and a slider. For
  N = 1, 2, 4 students dragging at once (keys on the slider, as fast as the browser sends them), for each:
  the pictures their browser received per second and the bytes per picture, through the hub's proxy (the
  view's websocket frames, as the browser gets them); the kernel's CPU per picture; the single-user
  server's and the proxy's CPU. Then the memory (RSS and PSS) of each kernel, server, the hub and the proxy.
* ``imports``: a fresh Python's memory after each step of what a notebook-06 kernel loads: numpy,
  scipy, tpskin, VTK, pyvista, trame, the live view's server, numba (and one compiled kernel).
* ``notebook``: notebook 06 run cell by cell in a real kernel (live mode, as a student's after Run All),
  the kernel's memory after each cell; the cells that add the most.
* ``rendering`` (not by default; no hub, no root): server-side pictures against ``TPSKIN_RENDERING=browser``
  in one run, one JupyterLab and one headless Chromium with software WebGL: bench_live's 50k-vertex arm
  dragged and the character's wave played, each in both renderings; the kernel's CPU per update and per
  frame sent, the bytes per frame, the changes on screen over the view and Chromium's CPU, the kernel's RSS.
* the capacity tables for 30, 100 and 300 students, computed from the figures above (``--capacity`` reads
  them back from ``--json``): the hub's drag (server-side pictures), and both renderings on the
  character's Play when the ``rendering`` part is there.

The machine is shared: the load average and the CPU other processes took are printed with the figures.
"""

from __future__ import annotations

import argparse
import json
import os
import secrets
import shutil
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

import hubtools  # noqa: E402

MB = 1024 * 1024
PICTURE_BYTES = (
    2000  # a websocket frame this big from a view server is a picture (the rest: state, acks)
)


def _load():
    return " / ".join(f"{x:.1f}" for x in os.getloadavg())


def _memory(proc):
    info = proc.memory_full_info()
    return {"rss_mb": info.rss / MB, "pss_mb": getattr(info, "pss", info.rss) / MB}


def _cpu(proc):
    t = proc.cpu_times()
    return t.user + t.system + getattr(t, "children_user", 0) + getattr(t, "children_system", 0)


def _processes(students, hub):
    """{name: {"kernel": Process, "server": Process}}, and the hub's and the proxy's Process."""
    import psutil

    found = {}
    for name in students.made:
        mine = {}
        for proc in hubtools.processes_of(students.uid(name)):
            line = " ".join(proc.cmdline())
            if "ipykernel" in line:
                mine["kernel"] = proc
            elif "jupyterhub-singleuser" in line:
                mine["server"] = proc
        found[name] = mine
    hub_proc = psutil.Process(hub.process.pid)
    proxy = next(
        p
        for p in hub_proc.children(recursive=True)
        if "configurable-http-proxy" in " ".join(p.cmdline())
    )
    return found, hub_proc, proxy


class Frames:
    """The websocket frames a student's browser receives from their views (through the hub's proxy)."""

    def __init__(self, page):
        self.frames = []
        self.sockets = 0
        page.on("websocket", self._socket)

    def _socket(self, ws):
        if "/proxy/" in ws.url:
            self.sockets += 1
            ws.on(
                "framereceived",
                lambda payload: self.frames.append((time.monotonic(), len(payload))),
            )

    def between(self, start, end):
        sizes = [n for t, n in self.frames if start <= t <= end]
        pictures = [n for n in sizes if n >= PICTURE_BYTES]
        return {"frames": len(sizes), "pictures": len(pictures), "bytes": sum(sizes)}


DRAG = """([gap, seconds]) => {
    const out = [...document.querySelectorAll('.jp-OutputArea-output')]
        .find((o) => o.querySelector('iframe') && o.querySelector('.widget-slider'));
    const handle = out.querySelector('.widget-slider .noUi-handle');
    const readout = out.querySelector('.widget-slider .widget-readout');
    const drag = {keys: 0, moves: 0, last: readout.textContent};
    window.__tpskinDrag = drag;
    const t0 = performance.now();
    const timer = setInterval(() => {
        if (performance.now() - t0 > seconds * 1000) { clearInterval(timer); return; }
        const right = Math.floor(drag.keys / 40) % 2 === 0;
        const key = right ? 'ArrowRight' : 'ArrowLeft';
        handle.dispatchEvent(new KeyboardEvent('keydown', {key: key, code: key, keyCode: right ? 39 : 37,
                                                           which: right ? 39 : 37, bubbles: true}));
        drag.keys += 1;
        if (readout.textContent !== drag.last) { drag.moves += 1; drag.last = readout.textContent; }
    }, gap);
}"""


def drag_together(pages, seconds, gap_ms=30):
    """Every student's slider moved at once, each page by its own timer (a key every ``gap_ms``, back and forth).

    The keys are sent inside each page, so that N students drag at the same rate whatever N (a driver that
    presses keys page after page would divide the rate by N). Returns (start, end, {name: slider moves}).
    """
    start = time.monotonic()
    for page in pages.values():
        page.evaluate(DRAG, [gap_ms, seconds])
    time.sleep(seconds + 0.2)
    end = time.monotonic()
    moves = {name: page.evaluate("() => window.__tpskinDrag.moves") for name, page in pages.items()}
    stuck = [name for name, n in moves.items() if n == 0]
    if stuck:
        raise RuntimeError(
            f"the slider of {stuck} did not move: the page's key events no longer reach it"
        )
    return start, end, moves


def hub_part(counts, seconds, notebook="hub-view.ipynb"):
    """The ``hub`` part: per-student figures for each N in ``counts``, and the memory of every process."""
    import psutil
    from labdriver import chromium

    most = max(counts)
    tag = secrets.token_hex(3)
    names = [f"tpb{tag}{k}" for k in range(most)]
    root = Path(tempfile.mkdtemp(prefix="tpskin-hubbench-"))
    root.chmod(0o711)
    results = {"load_before": _load(), "drags": [], "notebook": notebook}
    try:
        kit = hubtools.kit_copy(root / "kit")
        files = hubtools.home_files(root / "home")
        with hubtools.Students(names, files) as students:
            with hubtools.Hub(names, kit, state=root / "hub") as hub, chromium() as browser:
                pages, frames = {}, {}
                for name in names:
                    context = browser.new_context(viewport={"width": 1000, "height": 800})
                    pages[name] = hub.login(context, name)
                    frames[name] = Frames(pages[name])
                for name in names:
                    hub.wait_for_lab(pages[name], name)
                hubtools.open_live_views(pages, hub, notebook=notebook)
                procs, hub_proc, proxy = _processes(students, hub)
                time.sleep(3)
                for n in counts:
                    dragging = {name: pages[name] for name in names[:n]}
                    watched = [p for name in dragging for p in procs[name].values()] + [proxy]
                    cpu0 = {p.pid: _cpu(p) for p in watched}
                    busy0 = psutil.cpu_times()
                    start, end, moves = drag_together(dragging, seconds)
                    time.sleep(1.0)  # the last pictures arrive
                    cpu1 = {p.pid: _cpu(p) for p in watched}
                    busy1 = psutil.cpu_times()
                    elapsed = end - start
                    ours = sum(cpu1[p] - cpu0[p] for p in cpu0)
                    total = (busy1.user + busy1.system) - (busy0.user + busy0.system)
                    each = []
                    for name in dragging:
                        got = frames[name].between(start, end + 1.0)
                        kernel = procs[name]["kernel"]
                        server = procs[name]["server"]
                        each.append(
                            {
                                "slider_moves_per_s": moves[name] / elapsed,
                                "views_connected": frames[name].sockets,
                                "pictures_per_s": got["pictures"] / elapsed,
                                "bytes_per_picture": got["bytes"] / max(got["pictures"], 1),
                                "mb_per_s": got["bytes"] / elapsed / MB,
                                "kernel_cpu_ms_per_picture": 1000
                                * (cpu1[kernel.pid] - cpu0[kernel.pid])
                                / max(got["pictures"], 1),
                                "kernel_cores": (cpu1[kernel.pid] - cpu0[kernel.pid]) / elapsed,
                                "server_cores": (cpu1[server.pid] - cpu0[server.pid]) / elapsed,
                            }
                        )
                    results["drags"].append(
                        {
                            "students": n,
                            "seconds": elapsed,
                            "each": each,
                            "proxy_cores": (cpu1[proxy.pid] - cpu0[proxy.pid]) / elapsed,
                            "others_cores": max(0.0, total - ours) / elapsed,
                            "load": _load(),
                        }
                    )
                    time.sleep(2)
                results["memory"] = {
                    "kernel": [_memory(procs[n]["kernel"]) for n in names],
                    "server": [_memory(procs[n]["server"]) for n in names],
                    "hub": _memory(hub_proc),
                    "proxy": _memory(proxy),
                }
    finally:
        shutil.rmtree(root, ignore_errors=True)
    return results


IMPORT_STEPS = [
    ("python", "pass"),
    ("numpy", "import numpy"),
    ("scipy (sparse, spatial, linalg)", "import scipy.sparse, scipy.spatial, scipy.linalg"),
    ("tpskin (the lecture's modules)", "import tpskin"),
    ("pyvista (and the VTK modules it imports)", "import pyvista"),
    ("trame, trame-vtk, trame-pyvista", "import trame.app, trame_vtk.modules.vtk, trame_pyvista"),
    ("matplotlib", "import matplotlib.pyplot"),
    ("ipywidgets", "import ipywidgets"),
    ("numba", "import numba"),
    (
        "one numba kernel compiled",
        "import numpy as np, tpskin; m = tpskin.assets.arm(n_around=320, n_rings=200);"
        " tpskin.vertex_normals(m.vertices, m.faces, kernels='numba')",
    ),
    ("the rest of VTK (vtkmodules.all)", "import vtkmodules.all"),
    (
        "an off-screen render window",
        "import pyvista as pv; p = pv.Plotter(off_screen=True, window_size=(600, 400));"
        " p.add_mesh(pv.Sphere()); p.screenshot(return_img=True)",
    ),
]

LADDER = """
import json, os, sys, psutil
me = psutil.Process()
def mem():
    info = me.memory_full_info()
    return [info.rss / 1048576, info.pss / 1048576]
for what, code in json.loads(sys.argv[1]):
    exec(code)
    print(json.dumps([what, *mem()]), flush=True)
"""


def imports_part():
    """RSS and PSS of one fresh Python after each step of `IMPORT_STEPS` (cumulative)."""
    env = {
        **os.environ,
        "VTK_DEFAULT_OPENGL_WINDOW": "vtkEGLRenderWindow",
        "TPSKIN_VIEWER": "static",
    }
    out = subprocess.run(
        [sys.executable, "-c", LADDER, json.dumps(IMPORT_STEPS)],
        capture_output=True,
        text=True,
        env=env,
        check=True,
        timeout=600,
    ).stdout
    return [json.loads(line) for line in out.splitlines() if line.startswith("[")]


LOADED = (  # what a kernel holds after Run All
    "import sys, json\n"
    "_vtk = [m for m in sys.modules if m.startswith('vtkmodules.vtk')]\n"
    "print(json.dumps({'numba': 'numba' in sys.modules, 'vtkmodules.all': 'vtkmodules.all' in sys.modules,\n"
    "                  'VTK modules': len(_vtk), 'matplotlib': 'matplotlib.pyplot' in sys.modules}))"
)


def notebook_part(notebook="06-smooth-skinning"):
    """Notebook ``notebook`` run cell by cell in a real kernel: its RSS and PSS after each code cell."""
    import nbformat
    import psutil
    from nbclient import NotebookClient

    path = next((ROOT / "notebooks").glob(f"{notebook}*.ipynb"))
    nb = nbformat.read(path, as_version=4)
    work = Path(tempfile.mkdtemp(prefix="tpskin-nbmem-"))
    shutil.copy(path, work / path.name)
    client = NotebookClient(
        nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(work)}}
    )
    rows = []
    env_saved = os.environ.pop("TPSKIN_VIEWER", None)
    try:
        with client.setup_kernel():
            pid = client.km.provisioner.process.pid
            kernel = psutil.Process(pid)
            rows.append(["kernel started", *_memory(kernel).values()])
            for k, cell in enumerate(nb.cells):
                if cell.cell_type != "code":
                    continue
                client.execute_cell(cell, k)
                first = next((line for line in cell.source.splitlines() if line.strip()), "")
                rows.append([f"cell {k}: {first[:60]}", *_memory(kernel).values()])
            probe = nbformat.v4.new_code_cell(LOADED)
            nb.cells.append(probe)
            client.execute_cell(probe, len(nb.cells) - 1)
            loaded = "".join(o.get("text", "") for o in probe.outputs).strip()
    finally:
        if env_saved is not None:
            os.environ["TPSKIN_VIEWER"] = env_saved
        shutil.rmtree(work, ignore_errors=True)
    return {"notebook": path.stem, "cells": rows, "loaded": loaded}


# ------------------------------------------------------------------ rendering: server against browser
RENDERING_SCENES = {
    # bench_live's drag scene: the 50k-vertex arm, edges drawn, the elbow bent by a slider (LBS)
    "arm": """\
import numpy as np
import tpskin
from tpskin import assets, viewer

viewer.set_rendering({rendering!r})
mesh = assets.arm(n_around=128, n_rings=391)
skeleton = tpskin.Skeleton.from_joints(["upper", "fore"], [-1, 0], [[0, 0, 0], [1, 0, 0]],
                                       tips={{"fore": [2, 0, 0]}})
weights = tpskin.inverse_distance_weights(mesh.vertices, skeleton.bone_segments())


def bend(angle=0.0):
    rotations = np.stack([np.eye(3), tpskin.rotation_matrix([0.0, 0.0, 1.0], np.radians(angle))])
    return tpskin.linear_blend_skinning(mesh.vertices, weights, skeleton.skinning_transforms(rotations))


fig = viewer.Figure(window_size=(600, 400), title="arm")
fig.add_mesh(mesh, name="arm")
viewer.interact(fig, bend, angle=(0.0, 180.0, 0.0, 0.5))
""",
    # the character's Play, as notebooks 09 and 11 show it (the wave, at 30 frames/s)
    "character": """\
import tpskin
from tpskin import assets, viewer

viewer.set_rendering({rendering!r})
character = assets.character()
clip = character.clips["wave"]
fig = viewer.Figure(title="wave")
fig.add_mesh(character.mesh, name="body", edges=False)
viewer.interact(
    fig,
    lambda t: character.pose(t, clip="wave", method="lbs"),
    t=(0.0, clip.duration, 0.0, 0.01),
    play="t",
    fps=30,
)
""",
}

# In every frame: the pictures the page loaded (server-side rendering). The browser rendering is counted
# on screen only (`ScreenChanges`): wrapping WebGL's draw calls in the page stops vtk.js from answering
# the mouse (tests/test_browser_rendering.py), and might change what is measured.
PICTURES_LOADED = r"""
(() => {
  window.__tpskinPictures = 0;
  document.addEventListener('load', (e) => {
    if (e.target instanceof HTMLImageElement && e.target.naturalWidth >= 100) window.__tpskinPictures += 1;
  }, true);
})();
"""

KERNEL_FACTS = (
    "import json, os, time, psutil, tpskin.viewer as _v\n"
    "_i = next((i for i in _v.sliders._INTERACTIVES if i.play is not None), None)\n"
    "print(json.dumps({'cpu': time.process_time(), 'updates': sum(_v.thread_report()['updated'].values()),\n"
    "                  'port': fig._view.viewer.server.port, 'sender': type(fig._live).__name__,\n"
    "                  'rss_mb': psutil.Process().memory_info().rss / 1048576,\n"
    "                  'vertices': int(fig.layers[next(iter(fig.layers))].poly.n_points),\n"
    "                  'pushes': getattr(fig._live, 'pushes', None), 'push_cpu': getattr(fig._live, 'push_cpu', 0.0),\n"
    "                  'running': bool(_i is not None and _i.clock is not None and _i.clock.running)}))"
)


def _chromium_cpu():
    """CPU seconds of every Chromium process this benchmark started (the browser, its GPU and renderers)."""
    import psutil

    total = 0.0
    for proc in psutil.Process().children(recursive=True):
        try:
            if "chrom" in proc.name().lower():
                t = proc.cpu_times()
                total += t.user + t.system
        except psutil.Error:
            pass
    return total


def rendering_part(seconds, renderings=("server", "browser"), scenes=("arm", "character")):
    """Each scene in each rendering, one after the other in one JupyterLab and one Chromium (software WebGL).

    For each: the kernel's CPU per update (``time.process_time`` in the kernel, all its threads), the bytes
    the view's websocket brought per update, the frames the browser drew (WebGL draws or pictures loaded,
    counted per animation frame in the view's page) and Chromium's CPU (all its processes) per frame
    drawn; the kernel's RSS after it. The arm is dragged (its page sends a key every 30 ms for ``seconds``);
    the character plays its wave once (3 s at 30 frames/s).
    """
    import nbformat
    from labdriver import CHROMIUM_FLAGS, JupyterLab, find_chromium
    from playwright.sync_api import sync_playwright

    root = Path(tempfile.mkdtemp(prefix="tpskin-renderbench-"))
    rows = []
    try:
        for scene in scenes:
            for rendering in renderings:
                nb = nbformat.v4.new_notebook()
                nb.cells = [
                    nbformat.v4.new_code_cell(RENDERING_SCENES[scene].format(rendering=rendering))
                ]
                nb.metadata["kernelspec"] = {
                    "name": "python3",
                    "display_name": "Python 3",
                    "language": "python",
                }
                nbformat.write(nb, root / f"{scene}-{rendering}.ipynb")
        flags = CHROMIUM_FLAGS + ["--use-angle=swiftshader", "--enable-unsafe-swiftshader"]
        with JupyterLab(root) as lab, sync_playwright() as p:
            browser = p.chromium.launch(executable_path=find_chromium(), args=flags)
            try:
                for scene in scenes:
                    for rendering in renderings:
                        rows.append(_one_rendering(browser, lab, scene, rendering, seconds))
                        print(json.dumps(rows[-1]), flush=True)
            finally:
                browser.close()
    finally:
        shutil.rmtree(root, ignore_errors=True)
    return {
        "date": time.strftime("%Y-%m-%d %H:%M"),
        "load_before": rows[0]["load"] if rows else _load(),
        "rows": rows,
    }


class _Sockets:
    """Every websocket frame a page receives: (monotonic time, url, bytes)."""

    def __init__(self, page):
        self.frames = []
        page.on("websocket", self._socket)

    def _socket(self, ws):
        url = ws.url
        ws.on(
            "framereceived",
            lambda payload: self.frames.append((time.monotonic(), url, _size(payload))),
        )

    def bytes_since(self, start, port):
        return sum(n for t, url, n in self.frames if t >= start and f":{port}/" in url)


def _size(payload):
    return len(payload) if isinstance(payload, bytes) else len(payload.encode())


def _one_rendering(browser, lab, scene, rendering, seconds):
    """One scene in one rendering: open, Run All, let the first scene in, then drag or play; the figures."""
    from labdriver import (
        ScreenChanges,
        element_pixels,
        errors_in_outputs,
        kernel_output,
        n_colours,
        open_notebook,
        run_all_cells,
        wait_until,
    )

    page = browser.new_page(viewport={"width": 1100, "height": 900})
    page.add_init_script(PICTURES_LOADED)
    sockets = _Sockets(page)
    try:
        open_notebook(page, lab, f"{scene}-{rendering}.ipynb")
        run_all_cells(page, timeout=300)
        assert not errors_in_outputs(page), errors_in_outputs(page)
        output = page.locator(".jp-OutputArea-output:has(iframe):has(.widget-slider)").first
        output.scroll_into_view_if_needed()
        view = output.locator("iframe").first
        frame = wait_until(
            lambda: view.element_handle().content_frame(), 30, what="the view's page"
        )
        wait_until(
            lambda: n_colours(element_pixels(view)) >= 20, 90, what=f"the first frame of {scene}"
        )
        time.sleep(3.0)  # the first scene, its refined picture

        def facts():
            return json.loads(kernel_output(page, KERNEL_FACTS))

        loaded = "() => window.__tpskinPictures || 0"
        before, loaded0 = facts(), frame.evaluate(loaded)
        screen = ScreenChanges(page, view)  # what the student sees change, however it is drawn
        browser0 = _chromium_cpu()
        screen.start()
        start = time.monotonic()
        if scene == "arm":
            page.evaluate(DRAG, [30, seconds])
            time.sleep(seconds)
        else:
            output.locator(".widget-play button").first.click()
            time.sleep(1.0)
            wait_until(lambda: not facts()["running"], 60, interval=0.2, what="the Play to end")
        active = time.monotonic() - start
        time.sleep(1.5)  # what is still on its way
        browser_cpu = _chromium_cpu() - browser0
        n_changes = len(screen.stop())
        screen.close()
        after = facts()
        n_pictures = frame.evaluate(loaded) - loaded0
        received = sockets.bytes_since(start, before["port"])
        updates = max(after["updates"] - before["updates"], 1)
        cpu = after["cpu"] - before["cpu"]
        if after["pushes"] is None:  # server-side pictures: every update sends one
            sent, push_cpu = updates, 0.0
        else:
            sent, push_cpu = (
                after["pushes"] - before["pushes"],
                after["push_cpu"] - before["push_cpu"],
            )
        sent = max(sent, 1)
        # a frame sent costs the callback of an update and the sending: with a browser that keeps up
        # (a GPU), every update is sent; here the software-WebGL page let the newest state skip some
        per_frame = (cpu - push_cpu) / updates + push_cpu / sent
        return {
            "scene": scene,
            "rendering": rendering,
            "sender": after["sender"],
            "vertices": after["vertices"],
            "seconds": active,
            "updates": updates,
            "updates_per_s": updates / active,
            "kernel_cpu_ms_per_update": 1e3 * cpu / updates,
            "kernel_cores": cpu / active,
            "frames_sent": sent,
            "kernel_cpu_ms_per_frame_sent": 1e3 * per_frame,
            "bytes_per_frame_sent": received / sent,
            "mb_per_s": received / active / MB,
            "pictures_loaded": n_pictures,
            "screen_changes": n_changes,
            "screen_changes_per_s": n_changes / (active + 1.5),
            "browser_cpu_ms_per_change": 1e3 * browser_cpu / max(n_changes, 1),
            "browser_cores": browser_cpu / (active + 1.5),
            "kernel_rss_mb": after["rss_mb"],
            "load": _load(),
        }
    finally:
        page.close()
        lab.shutdown_kernels()


#: Pictures per second a dragging student is given in the capacity table: a course's choice of smoothness (the
#: rate `benchmarks/bench_live.py` measured for one drag on a quiet machine is of this order).
RATE = 15.0


def capacity(figures, classes=(30, 100, 300), interacting=1 / 3, rate=RATE):
    """Cores, memory and proxy bandwidth for each class size, from the measured figures.

    Model: at any moment ``interacting`` of the students drag a slider and each is given ``rate`` pictures
    per second; a picture costs what one dragging student's picture cost in the hub part (N = 1): the
    kernel's, the single-user server's and the proxy's CPU per picture, and the bytes per picture through
    the proxy. Every student holds a kernel and a server in memory (PSS, the shared libraries counted once
    per share; the largest of the hub part's kernels and of the ``notebook`` part's).
    The drag's figures are notebook 06's when the hub part ran on it (``--notebook
    work/06-smooth-skinning.ipynb``: its views, its mesh sizes), else the one-view notebook's.
    """
    drags = figures.get("hub 06-smooth-skinning") or figures["hub"]
    first = next(d for d in drags["drags"] if d["students"] == 1)
    one = first["each"][0]
    pictures = max(one["pictures_per_s"], 1e-9)
    cpu_per_picture = (one["kernel_cores"] + one["server_cores"] + first["proxy_cores"]) / pictures
    proxy_per_picture = first["proxy_cores"] / pictures
    mb_per_picture = one["mb_per_s"] / pictures
    memory = drags["memory"]
    server_mb = max(m["pss_mb"] for m in memory["server"])
    kernel_mb = max(m["pss_mb"] for m in memory["kernel"])
    kernel_what = f"{Path(drags.get('notebook', 'hub-view.ipynb')).stem} after Run All, on the hub"
    if figures.get("notebook") and max(row[2] for row in figures["notebook"]["cells"]) > kernel_mb:
        kernel_mb = max(row[2] for row in figures["notebook"]["cells"])
        kernel_what = f"{figures['notebook']['notebook']} after Run All"
    rows = _class_rows(
        classes,
        interacting,
        rate,
        who="dragging",
        cpu_s=cpu_per_picture,
        mb=mb_per_picture,
        proxy_s=proxy_per_picture,
        student_mb=kernel_mb + server_mb,
        shared_mb=memory["hub"]["pss_mb"] + memory["proxy"]["pss_mb"],
    )
    return {
        "assumptions": {
            "interacting": interacting,
            "rate": rate,
            "dragged": drags.get("notebook", "hub-view.ipynb"),
            "cpu_ms_per_picture": 1000 * cpu_per_picture,
            "kernel_ms_per_picture": 1000 * one["kernel_cores"] / pictures,
            "kb_per_picture": 1024 * mb_per_picture,
            "kernel_pss_mb": kernel_mb,
            "kernel": kernel_what,
            "server_pss_mb": server_mb,
        },
        "rows": rows,
    }


def _class_rows(classes, interacting, rate, *, who, cpu_s, mb, proxy_s, student_mb, shared_mb):
    """One row per class size: how many at work (key ``who``), cores, memory, proxy traffic and its cores.

    ``interacting`` of the class at work at once, each given ``rate`` frames per second; ``cpu_s``, ``mb``
    and ``proxy_s`` are a frame's CPU seconds (all processes), megabytes and the proxy's CPU seconds;
    ``student_mb`` a student's kernel and server, ``shared_mb`` the hub and the proxy.
    """
    rows = []
    for n in classes:
        frames = n * interacting * rate
        rows.append(
            {
                "students": n,
                who: round(n * interacting),
                "cores": frames * cpu_s,
                "memory_gb": (n * student_mb + shared_mb) / 1024,
                "proxy_mb_s": frames * mb,
                "proxy_cores": frames * proxy_s,
            }
        )
    return rows


def capacity_by_rendering(
    figures, classes=(30, 100, 300), interacting=1 / 3, rate=RATE, scene="character"
):
    """`capacity` for each rendering, from the ``rendering`` part's figures on ``scene`` (the character's Play).

    Model, per rendering: ``interacting`` of the class play the character at once, each given ``rate``
    frames per second. A frame costs the kernel what the ``rendering`` part measured in that rendering
    (its CPU per frame sent: an update's callback and the sending; every update is sent by a browser that
    keeps up), plus the single-user server's and the proxy's CPU per picture of the hub part
    (N = 1; the same slider and Play messages pass through them in both renderings, so the same cost is
    assumed per update), and travels through the proxy at the bytes per update measured in that rendering.
    Memory: `capacity`'s kernel and server per student, the browser-rendered kernel smaller by the RSS
    the ``rendering`` part saw it save on the same scene. The browser's own CPU is not the hub's (it is
    the student's machine): reported per frame beside the table, not added to it.
    """
    base = capacity(figures, classes=classes, interacting=interacting, rate=rate)
    drags = figures.get("hub 06-smooth-skinning") or figures["hub"]
    first = next(d for d in drags["drags"] if d["students"] == 1)
    one = first["each"][0]
    pictures = max(one["pictures_per_s"], 1e-9)
    relay_s = (one["server_cores"] + first["proxy_cores"]) / pictures  # server + proxy, per update
    proxy_s = first["proxy_cores"] / pictures
    rows = {r["rendering"]: r for r in figures["rendering"]["rows"] if r["scene"] == scene}
    a = base["assumptions"]
    saved_mb = max(0.0, rows["server"]["kernel_rss_mb"] - rows["browser"]["kernel_rss_mb"])
    tables = {}
    for rendering, r in rows.items():
        kernel_mb = a["kernel_pss_mb"] - (saved_mb if rendering == "browser" else 0.0)
        per_frame = r["kernel_cpu_ms_per_frame_sent"] / 1000 + relay_s
        out = _class_rows(
            classes,
            interacting,
            rate,
            who="playing",
            cpu_s=per_frame,
            mb=r["bytes_per_frame_sent"] / MB,
            proxy_s=proxy_s,
            student_mb=kernel_mb + a["server_pss_mb"],
            shared_mb=drags["memory"]["hub"]["pss_mb"] + drags["memory"]["proxy"]["pss_mb"],
        )
        tables[rendering] = {
            "kernel_ms_per_frame": r["kernel_cpu_ms_per_frame_sent"],
            "cpu_ms_per_frame": 1000 * per_frame,
            "kb_per_frame": r["bytes_per_frame_sent"] / 1024,
            "kernel_pss_mb": kernel_mb,
            "browser_cores": r["browser_cores"],
            "vertices": r["vertices"],
            "rows": out,
        }
    return {"interacting": interacting, "rate": rate, "scene": scene, "tables": tables}


def capacity_by_rendering_markdown(table):
    t = table["tables"]
    lines = [
        f"Model: {table['interacting']:.0%} of the class playing the character's wave (notebooks 09 and 11, "
        f"{t['server']['vertices']} vertices) at once, each given {table['rate']:.0f} frames/s. Per frame, "
        + "; ".join(
            f"{where}: {x['cpu_ms_per_frame']:.0f} ms of CPU (the kernel {x['kernel_ms_per_frame']:.0f} ms, "
            f"the rest the server and the proxy), {x['kb_per_frame']:.0f} kB through the proxy, a kernel of "
            f"{x['kernel_pss_mb']:.0f} MB PSS"
            for where, x in (
                ("server-side pictures", t["server"]),
                ("browser rendering", t["browser"]),
            )
        )
        + ". The browser's own CPU is on the students' machines, not the hub's: while playing, headless "
        f"Chromium here (software WebGL) took {t['browser']['browser_cores']:.2f} of a core in the browser "
        f"rendering, {t['server']['browser_cores']:.2f} to show the pictures.",
        "",
        "| students | playing at once | rendering | cores | memory (GB) | proxy traffic (MB/s) "
        "| of which the proxy (cores) |",
        "|---|---|---|---|---|---|---|",
    ]
    for k in range(len(t["server"]["rows"])):
        for where, label in (("server", "server"), ("browser", "browser")):
            r = t[where]["rows"][k]
            lines.append(
                f"| {r['students']} | {r['playing']} | {label} | {r['cores']:.0f} | {r['memory_gb']:.0f} | "
                f"{r['proxy_mb_s']:.1f} | {r['proxy_cores']:.1f} |"
            )
    return "\n".join(lines)


def capacity_markdown(table):
    a = table["assumptions"]
    lines = [
        f"Model: {a['interacting']:.0%} of the class dragging a slider of `{a['dragged']}` at once, each given "
        f"{a['rate']:.0f} pictures/s; a picture costs {a['cpu_ms_per_picture']:.0f} ms of CPU (of which the "
        f"kernel {a['kernel_ms_per_picture']:.0f} ms; the rest the server and the proxy) and "
        f"{a['kb_per_picture']:.0f} kB through the proxy; every student holds a kernel ({a['kernel']}, "
        f"{a['kernel_pss_mb']:.0f} MB PSS) and a server ({a['server_pss_mb']:.0f} MB PSS).",
        "",
        "| students | dragging at once | cores | memory (GB) | proxy traffic (MB/s) | of which the proxy (cores) |",
        "|---|---|---|---|---|---|",
    ]
    for r in table["rows"]:
        lines.append(
            f"| {r['students']} | {r['dragging']} | {r['cores']:.0f} | {r['memory_gb']:.0f} | "
            f"{r['proxy_mb_s']:.1f} | {r['proxy_cores']:.1f} |"
        )
    return "\n".join(lines)


def rendering_markdown(part):
    """The ``rendering`` part's rows as a table (one row per scene and rendering)."""
    lines = [
        "| scene | rendering | vertices | updates/s | frames sent/s | kernel CPU ms/update | "
        "kernel CPU ms/frame sent | kB/frame sent | MB/s | pictures loaded/s | changes on screen/s | "
        "Chromium cores | kernel RSS (MB) | load |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in part["rows"]:
        lines.append(
            f"| {r['scene']} | {r['rendering']} | {r['vertices']} | {r['updates_per_s']:.1f} | "
            f"{r['frames_sent'] / r['seconds']:.1f} | {r['kernel_cpu_ms_per_update']:.0f} | "
            f"{r['kernel_cpu_ms_per_frame_sent']:.0f} | {r['bytes_per_frame_sent'] / 1024:.0f} | "
            f"{r['mb_per_s']:.2f} | {r['pictures_loaded'] / r['seconds']:.1f} | "
            f"{r['screen_changes_per_s']:.1f} | {r['browser_cores']:.2f} | {r['kernel_rss_mb']:.0f} | "
            f"{r['load']} |"
        )
    return "\n".join(lines)


def report(figures):
    for key in [k for k in figures if k.startswith("hub")]:
        hub = figures[key]
        print(
            f"\n## {key}: {hub.get('notebook', 'hub-view.ipynb')} (load average before: {hub['load_before']})\n"
        )
        print(
            "| students dragging | slider moves/s each | pictures/s each | bytes/picture | MB/s each | "
            "kernel CPU ms/picture | kernel cores | server cores | proxy cores | other processes (cores) | load |"
        )
        print("|---|---|---|---|---|---|---|---|---|---|---|")
        for d in hub["drags"]:
            e = d["each"]

            def spread(key, fmt, e=e):
                values = sorted(x[key] for x in e)
                return (
                    fmt.format(values[0])
                    if len(values) == 1
                    else f"{fmt.format(values[0])}-{fmt.format(values[-1])}"
                )

            print(
                f"| {d['students']} | {spread('slider_moves_per_s', '{:.1f}')} | "
                f"{spread('pictures_per_s', '{:.1f}')} | "
                f"{spread('bytes_per_picture', '{:.0f}')} | "
                f"{spread('mb_per_s', '{:.2f}')} | {spread('kernel_cpu_ms_per_picture', '{:.0f}')} | "
                f"{spread('kernel_cores', '{:.2f}')} | {spread('server_cores', '{:.2f}')} | {d['proxy_cores']:.3f} | "
                f"{d['others_cores']:.2f} | {d['load']} |"
            )
        connected = sorted(
            {
                x["views_connected"]
                for d in hub["drags"]
                for x in d["each"]
                if "views_connected" in x
            }
        )
        if connected:
            print(
                f"\nviews connected in each student's page (websockets through the proxy): {connected}"
            )
        m = hub["memory"]
        print("\n| process | RSS (MB) | PSS (MB) |\n|---|---|---|")
        for what in ("kernel", "server"):
            rss = [x["rss_mb"] for x in m[what]]
            pss = [x["pss_mb"] for x in m[what]]
            print(
                f"| {what} (each) | {min(rss):.0f}-{max(rss):.0f} | {min(pss):.0f}-{max(pss):.0f} |"
            )
        for what in ("hub", "proxy"):
            print(f"| {what} | {m[what]['rss_mb']:.0f} | {m[what]['pss_mb']:.0f} |")
    if "imports" in figures:
        print("\n## a kernel's memory, step by step (one fresh Python, cumulative)\n")
        print("| after | RSS (MB) | +RSS | PSS (MB) |\n|---|---|---|---|")
        last = 0.0
        for what, rss, pss in figures["imports"]:
            print(f"| {what} | {rss:.0f} | {rss - last:+.0f} | {pss:.0f} |")
            last = rss
    if figures.get("notebook"):
        cells = figures["notebook"]["cells"]
        print(f"\n## {figures['notebook']['notebook']} in a real kernel, cell by cell\n")
        steps = [
            (cells[k][0], cells[k][1] - cells[k - 1][1], cells[k][1]) for k in range(1, len(cells))
        ]
        print(
            f"kernel started: {cells[0][1]:.0f} MB RSS; after the last cell: {cells[-1][1]:.0f} MB RSS, "
            f"{cells[-1][2]:.0f} MB PSS; loaded then: {figures['notebook']['loaded']}"
        )
        print("\n| cell (the 8 that add most) | +RSS (MB) | RSS after (MB) |\n|---|---|---|")
        for what, grew, after in sorted(steps, key=lambda s: -s[1])[:8]:
            print(f"| `{what}` | {grew:+.0f} | {after:.0f} |")
    if figures.get("rendering"):
        print(
            f"\n## rendering: server against browser (load average before: {figures['rendering']['load_before']})\n"
        )
        print(rendering_markdown(figures["rendering"]))
    if "hub" in figures:
        print("\n## capacity\n")
        print(capacity_markdown(capacity(figures)))
    if "hub" in figures and figures.get("rendering"):
        print("\n## capacity, both renderings\n")
        print(capacity_by_rendering_markdown(capacity_by_rendering(figures)))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--parts", nargs="+", default=["hub", "imports", "notebook"])
    parser.add_argument("--students", nargs="+", type=int, default=[1, 2, 4])
    parser.add_argument("--seconds", type=float, default=8.0, help="each drag's length")
    parser.add_argument("--json", type=Path, help="write the figures there")
    parser.add_argument(
        "--notebook",
        default="hub-view.ipynb",
        help="what each student opens in their home (default: one view; e.g. work/06-smooth-skinning.ipynb)",
    )
    parser.add_argument(
        "--capacity", type=Path, help="print the report and capacity table of a --json file"
    )
    args = parser.parse_args(argv)
    if args.capacity:
        report(json.loads(args.capacity.read_text()))
        return
    if "hub" in args.parts:
        missing = hubtools.missing_parts()
        if missing:
            sys.exit("bench_hub: " + "; ".join(missing))
    figures = {}
    if args.json and args.json.exists():  # a part run alone keeps the others' figures
        figures = json.loads(args.json.read_text())
    figures.update({"cores": os.cpu_count(), "date": time.strftime("%Y-%m-%d %H:%M")})
    if "imports" in args.parts:
        figures["imports"] = imports_part()
    if "notebook" in args.parts:
        figures["notebook"] = notebook_part()
    if "rendering" in args.parts:
        figures["rendering"] = rendering_part(args.seconds)
    if "hub" in args.parts:
        key = "hub" if args.notebook == "hub-view.ipynb" else f"hub {Path(args.notebook).stem}"
        figures[key] = hub_part(args.students, args.seconds, args.notebook)
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(figures, indent=1))
    print(textwrap.dedent(f"bench_hub: {figures['date']}, {figures['cores']} cores"))
    report(figures)


if __name__ == "__main__":
    main()

"""Live 3D view latency in real JupyterLab, in headless Chromium: slider key press -> new picture.

Four parts (``--parts``; the first three by default):

``flow``
    A student's flow on a real notebook (``--notebook``, 07 by default; tpskin only): Run All, scroll
    to each live view in turn (time to its first picture), then drag the first slider for
    ``--flow-drag-seconds``: new distinct pictures per second while the keys go, and release -> the
    final value's picture (the kernel's `draw_report` says when it drew it).
``playback``
    ``tpskin.assets.character()`` playing ``--clip`` with a Play control at ``--fps``, plain pyvista
    (a Play linked to a time slider whose callback renders, the browser's clock) against tpskin's
    ``interact(..., play="t")`` (the kernel's clock): new distinct pictures per second in the browser
    from the first picture to the end's, frames drawn, whether the last one is the clip's end.
``drag``
    The 50k-vertex arm below, key presses and a continuous drag, plain against tpskin.
``notebooks``
    The real notebooks (``--play-notebooks``; 06, 07, 08 and the TP notebook) after Run All, every
    live view visited, then ``--runs`` plays of the character and a drag: pictures loaded into the
    played view and changes on screen, worst and median, and the bytes each view's page received
    (``benchmarks/_live_notebooks.py``). Before / after a change, as below, with ``--parts notebooks``.

Run on demand (not a test; it never gates CI)::

    .venv/bin/python benchmarks/bench_live.py                # plain pyvista+trame, tpskin
    .venv/bin/python benchmarks/bench_live.py --variants tpskin patched \
        --patched /tmp/viewer_fast      # a modified copy of the tpskin/viewer/ package

Before / after a change of the viewer, run the ``tpskin`` variant with each checkout on the path
(the kernels inherit ``PYTHONPATH``)::

    git worktree add /tmp/viewer-before <base commit>
    PYTHONPATH=/tmp/viewer-before .venv/bin/python benchmarks/bench_live.py --variants tpskin
    PYTHONPATH=$PWD .venv/bin/python benchmarks/bench_live.py --variants tpskin

Needs Debian's Chromium (``/usr/bin/chromium``) and the Playwright Python package (never
``playwright install``); everything listens on 127.0.0.1. See ``benchmarks/README.md`` ("Live
view latency") for the method, the results and where the time goes.

The scene: ``tpskin.assets.arm(n_around=128, n_rings=391)`` (50,050 vertices, 100,096
triangles), two bones (upper arm, forearm), ``tpskin.inverse_distance_weights``; one slider (0
to 180 degrees, step 0.5) bends the elbow and the callback skins the arm (``--skinning lbs`` or
``dqs``) and moves the drawn mesh in place. The view is 600x400, edges drawn, the camera
tpskin's "oblique" one.

Variants (each in its own JupyterLab, fresh kernel and browser page):

``plain``
    What a pyvista user writes: ``view = plotter.show(jupyter_backend="server",
    return_viewer=True)`` and an ipywidgets slider whose callback does ``mesh.points[:] = new;
    plotter.render()``. JupyterLab's "comms over subshells" is disabled for this one (else
    rendering in the callback may crash the kernel), so the callback runs on the kernel's main
    thread and ipywidgets' own throttling applies.
``tpskin``
    ``tpskin.viewer.interact`` as it is (default JupyterLab settings; the kernel logs which
    thread the slider messages arrived on).
``patched``
    The same with ``tpskin.viewer`` replaced by the copy given with ``--patched``: a modified
    copy of the ``tpskin/viewer/`` package (a folder), or a single-file viewer such as the
    ``tpskin/viewer.py`` of older commits; imported as ``tpskin._viewer_patched`` so that its
    relative imports work.

What is measured, all clocks epoch milliseconds on this machine (kernel ``time.time()``,
browser ``performance.timeOrigin + performance.now()``):

1. compute alone: the skinning call per update (median of 30, LBS and DQS), in the kernel;
2. kernel update: callback start -> render returned (the push to the browser included), logged
   by the kernel into a JSON-lines file;
3. key -> picture: ``--presses`` ArrowRight presses on the focused slider, each after the
   previous one has settled; an init script in every frame records each key press in the page
   and, at the next animation frame after each ``<img>`` load in the view's iframe, a hash of
   the picture's pixels. Latency = first picture whose hash differs from the one shown before
   the key;
4. drag: ArrowRight pressed every ``--drag-interval`` s for ``--drag-seconds`` s; new distinct
   pictures per second while the keys go, the time from the last key to the first picture
   after the kernel's last update and to the last picture, and whether the final picture is
   the final slider value's: the last update rendered the slider's value, and the browser's
   picture is much closer to a reference rendered by the kernel on the live render window (no
   push) for that value than to one 3 degrees before. The CPU used meanwhile by the
   benchmark's processes and by the rest of the machine is reported too: other jobs on a
   2-core machine change these numbers a lot.

Afterwards (unless ``--no-profile``) the kernel times the synchronous pieces of one update.
"""

from __future__ import annotations

import argparse
import base64
import contextlib
import io
import json
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from labdriver import (  # noqa: E402
    JupyterLab,
    chromium,
    kernel_output,
    open_notebook,
    run_all_cells,
    wait_until,
)

N_AROUND, N_RINGS = 128, 391  # 50,050 vertices
WINDOW = (600, 400)

# ----------------------------------------------------------------------------------------- browser
INIT_SCRIPT = r"""
(() => {
  const now = () => performance.timeOrigin + performance.now();
  if (window.top === window) {
    window.__benchKeys = [];
    document.addEventListener('keydown', (e) => {
      if (window.__benchKeys.length < 5000) window.__benchKeys.push({t: now(), key: e.key});
    }, true);
  }
  window.__benchPics = [];
  const canvas = document.createElement('canvas');
  function pixelsOf(img) {
    const w = img.naturalWidth, h = img.naturalHeight;
    if (canvas.width !== w) canvas.width = w;
    if (canvas.height !== h) canvas.height = h;
    const ctx = canvas.getContext('2d', {willReadFrequently: true});
    ctx.drawImage(img, 0, 0);
    return ctx.getImageData(0, 0, w, h).data;
  }
  // THUMB: a picture is told from the one before by a 96 x 64 copy of it (a few hundred microseconds),
  // not all its pixels (a read back of the whole picture and 150 kB for the collector each time, in the
  // process that draws the view: --picture-hash full, the rounds before the eighth)
  const THUMB = false;
  const small = document.createElement('canvas');
  small.width = 96;
  small.height = 64;
  function thumbOf(img) {
    const ctx = small.getContext('2d', {willReadFrequently: true});
    ctx.drawImage(img, 0, 0, small.width, small.height);
    return ctx.getImageData(0, 0, small.width, small.height).data;
  }
  function hashOf(img) {
    const d = new Uint32Array((THUMB ? thumbOf(img) : pixelsOf(img)).buffer);
    let h = 0x811c9dc5;
    for (let i = 0; i < d.length; i++) { h ^= d[i]; h = Math.imul(h, 0x01000193) >>> 0; }
    return h.toString(16) + ':' + img.naturalWidth + 'x' + img.naturalHeight;
  }
  window.__benchLastImage = null;
  document.addEventListener('load', (e) => {
    const img = e.target;
    if (!(img instanceof HTMLImageElement) || !img.isConnected || img.naturalWidth < 100) return;
    const tLoad = now();
    requestAnimationFrame(() => {
      const t = now();
      let h;
      try { h = hashOf(img); } catch (err) { h = 'error:' + err; }
      window.__benchLastImage = img;
      if (window.__benchPics.length < 20000) window.__benchPics.push({t, tLoad, h});
    });
  }, true);
  window.__benchPicturePNG = () => {
    const img = window.__benchLastImage;
    if (!img) return null;
    pixelsOf(img);
    return canvas.toDataURL('image/png');
  };
})();
"""


def _now_ms():
    return time.time() * 1000.0


def view_frame(page):
    """The trame iframe (its page is the trame server's index.html?ui=...)."""
    for frame in page.frames:
        if "index.html" in frame.url and "ui=" in frame.url:
            return frame
    return None


def pictures(frame):
    return frame.evaluate("() => window.__benchPics.slice()")


def keys(page):
    return page.evaluate("() => window.__benchKeys.slice()")


def last_hash_before(pics, t):
    before = [p["h"] for p in pics if p["t"] <= t]
    return before[-1] if before else None


def first_change_after(pics, t):
    """The first picture after ``t`` whose hash differs from the one shown at ``t``."""
    shown = last_hash_before(pics, t)
    for p in pics:
        if p["t"] > t and p["h"] != shown:
            return p
    return None


def wait_quiet(frame, quiet_s, timeout_s):
    """Wait until no new picture arrived for ``quiet_s`` seconds; return the pictures."""
    deadline = time.monotonic() + timeout_s
    while True:
        pics = pictures(frame)
        last = pics[-1]["t"] if pics else 0.0
        if _now_ms() - last >= quiet_s * 1000 or time.monotonic() > deadline:
            return pics
        time.sleep(0.1)


def wait_settled(frame, log_path, quiet_s, timeout_s):
    """Wait until no picture and no kernel update came for ``quiet_s`` seconds; the pictures."""
    deadline = time.monotonic() + timeout_s
    while True:
        pics = pictures(frame)
        log = read_log(log_path)
        last = max(
            [pics[-1]["t"] if pics else 0.0] + [r.get("t1", r.get("t", 0.0)) for r in log[-3:]]
        )
        if _now_ms() - last >= quiet_s * 1000 or time.monotonic() > deadline:
            return pics
        time.sleep(0.1)


def process_table():
    """``{pid: (parent pid, CPU seconds used so far, command line)}`` of every process, from /proc."""
    hz = os.sysconf("SC_CLK_TCK")
    table = {}
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            with open(f"/proc/{pid}/stat") as f:
                rest = f.read().rsplit(")", 1)[1].split()
            with open(f"/proc/{pid}/cmdline", "rb") as f:
                cmdline = f.read().replace(b"\0", b" ").decode(errors="replace")
        except OSError:
            continue
        table[int(pid)] = (int(rest[1]), (int(rest[11]) + int(rest[12])) / hz, cmdline)
    return table


def ours(table, pid):
    """Whether ``pid`` is this benchmark's process or one of its descendants."""
    me = os.getpid()
    for _ in range(50):
        if pid == me:
            return True
        pid = table[pid][0] if pid in table else 0
        if pid <= 1:
            return False
    return False


def cpu_snapshot():
    """(CPU seconds used so far by the whole machine, by this benchmark's processes), /proc."""
    hz = os.sysconf("SC_CLK_TCK")
    with open("/proc/stat") as f:
        fields = [int(x) for x in f.readline().split()[1:]]
    busy = (sum(fields) - fields[3] - fields[4]) / hz  # all but idle and iowait
    table = process_table()
    return busy, sum(cpu for pid, (_, cpu, _) in table.items() if ours(table, pid))


def decode_png_data_url(url):
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(base64.b64decode(url.split(",", 1)[1]))).convert("RGB"))


# --------------------------------------------------------------------------------------- notebooks
SETUP = r"""
import json, os, sys, threading, time
os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
import numpy as np
import tpskin
from tpskin import assets

BENCH_LOG = open({log!r}, "a")
def bench_log(**record):
    BENCH_LOG.write(json.dumps(record) + "\n")
    BENCH_LOG.flush()

mesh = assets.arm(n_around={n_around}, n_rings={n_rings})
skeleton = tpskin.Skeleton.from_joints(["upper", "fore"], [-1, 0], [[0, 0, 0], [1, 0, 0]],
                                       tips={{"fore": [2, 0, 0]}})
weights = tpskin.inverse_distance_weights(mesh.vertices, skeleton.bone_segments())
SKINNING = {{"lbs": tpskin.linear_blend_skinning, "dqs": tpskin.dual_quaternion_skinning}}

def bend(angle, method={method!r}):
    rotations = np.stack([np.eye(3), tpskin.rotation_matrix([0.0, 0.0, 1.0], np.radians(angle))])
    return SKINNING[method](mesh.vertices, weights, skeleton.skinning_transforms(rotations))

for method in SKINNING:
    bend(1.0, method)  # JIT loading
    times = []
    for k in range(30):
        t0 = time.perf_counter()
        bend(3.0 * k, method)
        times.append(time.perf_counter() - t0)
    bench_log(kind="compute", method=method, ms=[1e3 * t for t in times])
print(mesh.n_vertices, "vertices", mesh.n_faces, "faces")
"""

REFERENCE = r"""
def bench_reference(path, final_value, offsets=(0.0, -3.0)):
    # Reference pictures of the live render window for some values, not pushed; then restored.
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkRenderingCore import vtkWindowToImageFilter
    rw = BENCH_RENDER_WINDOW
    saved = BENCH_POLY.points.copy()
    out = {{}}
    for off in offsets:
        BENCH_POLY.points[:] = bend(final_value + off)
        rw.Render()
        w2i = vtkWindowToImageFilter()
        w2i.SetInput(rw)
        w2i.ReadFrontBufferOff()
        w2i.ShouldRerenderOff()
        w2i.Update()
        image = w2i.GetOutput()
        w, h, _ = image.GetDimensions()
        pixels = vtk_to_numpy(image.GetPointData().GetScalars()).reshape(h, w, -1)[::-1, :, :3]
        out[str(off)] = pixels.copy()
    BENCH_POLY.points[:] = saved
    rw.Render()
    np.savez(path, **out)
"""

PROFILE = r"""
def bench_profile(path, repeats=5):
    # Where the kernel's time goes: the synchronous pieces of one update, median of `repeats`.
    import io
    from PIL import Image
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkRenderingCore import vtkWindowToImageFilter
    rw, poly = BENCH_RENDER_WINDOW, BENCH_POLY
    base = BENCH_SLIDER.value
    frames = [bend(base - 0.5 * (k + 1)) for k in range(repeats)]
    res = {{"multisamples": rw.GetMultiSamples(), "size": list(rw.GetSize())}}
    def timed(name, fn):
        ts = []
        for k in range(repeats):
            t = time.perf_counter()
            fn(k)
            ts.append(1e3 * (time.perf_counter() - t))
        res[name] = sorted(ts)[len(ts) // 2]
    def assign(k):
        poly.points[:] = frames[k]
    def render_new(k):
        assign(k)
        rw.Render()
    def grab(k=0):
        w2i = vtkWindowToImageFilter()
        w2i.SetInput(rw)
        w2i.ReadFrontBufferOff()
        w2i.ShouldRerenderOff()
        w2i.Update()
        image = w2i.GetOutput()
        w, h, _ = image.GetDimensions()
        return vtk_to_numpy(image.GetPointData().GetScalars()).reshape(h, w, -1)[::-1, :, :3].copy()
    timed("compute (skinning)", lambda k: bend(base - 0.5 * (k + 1)))
    timed("points[:] = new", assign)
    timed("Render(), new points", render_new)
    timed("Render(), same scene", lambda k: rw.Render())
    ms = rw.GetMultiSamples()
    rw.SetMultiSamples(0)
    rw.Render()
    timed("Render(), new points, no MSAA", render_new)
    rw.SetMultiSamples(ms)
    rw.Render()
    timed("read back pixels", grab)
    pixels = grab()
    for q in (100, 90, 80):
        def encode(k, q=q):
            buffer = io.BytesIO()
            Image.fromarray(pixels).save(buffer, "JPEG", quality=q)
            return buffer
        timed(f"JPEG q{{q}} (PIL)", encode)
        res[f"JPEG q{{q}} kB"] = len(encode(0).getvalue()) / 1e3
    for v in list(BENCH_VIEWER().views):
        name = type(v).__name__
        timed(f"{{name}}.update()", lambda k: (assign(k), v.update()))
        if callable(getattr(type(v), "update_geometry", None)):
            timed(f"{{name}}.update_geometry()", lambda k: (assign(k), v.update_geometry()))
    timed("the variant's render call", lambda k: (assign(k), BENCH_RENDER()))
    poly.points[:] = bend(base)
    BENCH_RENDER()
    with open(path, "w") as f:
        json.dump(res, f)
"""

PLAIN = r"""
import ipywidgets as widgets
import pyvista as pv
from IPython.display import display

plotter = pv.Plotter(notebook=True, window_size={window!r})
poly = pv.PolyData.from_regular_faces(mesh.vertices.copy(), mesh.faces)
plotter.add_mesh(poly, show_edges=True, edge_color="#404040", color="#e8c07d", ambient=0.3,
                 diffuse=0.75, specular=0.15, name="arm")
plotter.camera_position = [(1.0, -2.2, 1.3), (0.0, 0.0, 0.0), (0.0, 0.0, 1.0)]
plotter.reset_camera()
plotter.camera.zoom(0.9)
view = plotter.show(jupyter_backend="server", return_viewer=True)
slider = widgets.FloatSlider(min=0.0, max=180.0, step=0.5, value=0.0, description="angle",
                             continuous_update=True)

def on_change(change):
    t0 = time.time()
    poly.points[:] = bend(change["new"])
    plotter.render()
    t1 = time.time()
    bench_log(kind="update", value=change["new"], t_msg=1e3 * t0, t0=1e3 * t0, t1=1e3 * t1,
              thread=threading.current_thread().name)

slider.observe(on_change, names="value")
BENCH_RENDER_WINDOW, BENCH_POLY, BENCH_SLIDER = plotter.render_window, poly, slider
BENCH_VIEWER, BENCH_RENDER = (lambda: view.viewer), plotter.render
display(widgets.VBox([slider, view]))
"""

TPSKIN = r"""
{import_viewer}
bench_log(kind="viewer", file=viewer.__file__)
fig = viewer.Figure(window_size={window!r})
fig.add_mesh(mesh, name="arm")
inter = viewer.interact(fig, lambda angle: bend(angle), angle=(0.0, 180.0, 0.0, 0.5))

_scheduler = inter._scheduler
_stage = "_draw" if hasattr(_scheduler, "_draw") else "_run"  # ComputeThenDraw's main-thread part
_run = getattr(_scheduler, _stage)
def _timed_run(values):
    t0 = time.time()
    _run(values)
    t1 = time.time()
    bench_log(kind="update", value=inter.sliders["angle"].value, t0=1e3 * t0, t1=1e3 * t1,
              error=inter.error, thread=threading.current_thread().name)
setattr(_scheduler, _stage, _timed_run)
def _sent_ms():  # when the browser sent the message being handled (its header's date)
    try:
        date = get_ipython().kernel.get_parent()["header"]["date"]
        return 1e3 * date.timestamp() if hasattr(date, "timestamp") else None
    except Exception:
        return None
inter.sliders["angle"].observe(
    lambda change: bench_log(kind="msg", value=change["new"], t=1e3 * time.time(), sent=_sent_ms(),
                             thread=threading.current_thread().name), names="value")
BENCH_RENDER_WINDOW, BENCH_POLY = fig.plotter.render_window, fig.layers["arm"].poly
BENCH_SLIDER = inter.sliders["angle"]
BENCH_VIEWER, BENCH_RENDER = (lambda: fig._view.viewer), fig.render
inter
"""

PLAY_SETUP = r"""
import json, os, threading, time
os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
import numpy as np
import tpskin
from tpskin import assets

BENCH_LOG = open({log!r}, "a")
def bench_log(**record):
    BENCH_LOG.write(json.dumps(record) + "\n")
    BENCH_LOG.flush()

character = assets.character()
CLIP = {clip!r}
DURATION = character.clips[CLIP].duration
def pose(t):
    return character.pose(t, clip=CLIP, method="lbs")
times = []
for k in range(20):
    t0 = time.perf_counter()
    pose(k * DURATION / 20)
    times.append(1e3 * (time.perf_counter() - t0))
bench_log(kind="compute", method="pose", ms=times)
print(character.mesh.n_vertices, "vertices", character.mesh.n_faces, "faces")
"""

# What a pyvista user writes: a Play control (the browser's clock, one message per frame) linked to a
# time slider, whose callback moves the points and renders; comms over subshells disabled.
PLAY_PLAIN = r"""
import ipywidgets as widgets
import pyvista as pv
from IPython.display import display

plotter = pv.Plotter(notebook=True, window_size={window!r})
poly = pv.PolyData.from_regular_faces(character.mesh.vertices.copy(), character.mesh.faces)
plotter.add_mesh(poly, color="#e8c07d", ambient=0.3, diffuse=0.75, specular=0.15, name="body")
plotter.camera_position = [(1.0, -2.2, 1.3), (0.0, 0.0, 0.0), (0.0, 0.0, 1.0)]
plotter.reset_camera()
plotter.camera.zoom(0.9)
view = plotter.show(jupyter_backend="server", return_viewer=True)
N_FRAMES = round(DURATION * {fps})
play = widgets.Play(min=0, max=N_FRAMES, step=1, interval=round(1000 / {fps}))
slider = widgets.FloatSlider(min=0.0, max=DURATION, step=0.01, value=0.0, description="t")
play.observe(lambda c: setattr(slider, "value", c["new"] * DURATION / N_FRAMES), names="value")

def on_change(change):
    t0 = time.time()
    poly.points[:] = pose(change["new"])
    plotter.render()
    bench_log(kind="update", value=change["new"], t0=1e3 * t0, t1=1e3 * time.time())

slider.observe(on_change, names="value")
BENCH_PLAYING = lambda: play.playing
display(widgets.VBox([play, slider, view]))
"""

PLAY_TPSKIN = r"""
from tpskin import viewer
fig = viewer.Figure(window_size={window!r})
fig.add_mesh(character.mesh, name="body", edges=False)
inter = viewer.interact(fig, pose, t=(0.0, DURATION, 0.0, 0.01), play="t", fps={fps})
_stage = "_draw" if hasattr(inter._scheduler, "_draw") else "_run"  # ComputeThenDraw: the draw
_run = getattr(inter._scheduler, _stage)
def _timed_run(values):
    t0 = time.time()
    _run(values)
    bench_log(kind="update", value=inter.sliders["t"].value, t0=1e3 * t0, t1=1e3 * time.time())
setattr(inter._scheduler, _stage, _timed_run)
BENCH_PLAYING = lambda: inter.clock.running or inter.play.playing
inter
"""

IMPORT_TPSKIN = "from tpskin import viewer"
IMPORT_PATCHED = r"""
import importlib.util
_path = {path!r}
if os.path.isdir(_path):  # a copy of the tpskin/viewer/ package
    _spec = importlib.util.spec_from_file_location(
        "tpskin._viewer_patched", os.path.join(_path, "__init__.py"),
        submodule_search_locations=[_path])
else:  # a single-file viewer (tpskin/viewer.py before it became a package)
    _spec = importlib.util.spec_from_file_location("tpskin._viewer_patched", _path)
viewer = importlib.util.module_from_spec(_spec)
sys.modules[_spec.name] = viewer
_spec.loader.exec_module(viewer)
print("viewer from", viewer.__file__)
"""


def make_notebook(path, variant, log_path, method, patched=None):
    import nbformat

    cells = [SETUP.format(log=str(log_path), n_around=N_AROUND, n_rings=N_RINGS, method=method)]
    if variant == "plain":
        cells.append(PLAIN.format(window=WINDOW))
    else:
        imp = IMPORT_TPSKIN if variant == "tpskin" else IMPORT_PATCHED.format(path=str(patched))
        cells.append(TPSKIN.format(import_viewer=imp, window=WINDOW))
    cells.append(REFERENCE.format())
    cells.append(PROFILE.format())
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell(c.strip()) for c in cells]
    nb.metadata["kernelspec"] = {
        "name": "python3",
        "display_name": "Python 3",
        "language": "python",
    }
    nbformat.write(nb, path)


# ------------------------------------------------------------------------------------------ kernel
def kernel_id(page):
    return page.evaluate(
        """() => {
            const w = window.jupyterapp && window.jupyterapp.shell.currentWidget;
            const s = w && w.sessionContext && w.sessionContext.session;
            const k = s && s.kernel;
            return k ? k.id : null;
        }"""
    )


def kernel_execute(runtime_dir, kid, code, timeout=120):
    """Run code in the notebook's kernel (on its main thread) through its connection file."""
    from jupyter_client import BlockingKernelClient

    client = BlockingKernelClient()
    client.load_connection_file(str(Path(runtime_dir) / f"kernel-{kid}.json"))
    client.start_channels()
    try:
        reply = client.execute_interactive(
            code, timeout=timeout, store_history=False, output_hook=lambda msg: None
        )
    finally:
        client.stop_channels()
    if reply["content"]["status"] != "ok":
        trace = "\n".join(reply["content"].get("traceback", []))
        content = reply["content"]
        raise RuntimeError(
            f"kernel code failed: {content.get('ename')}: {content.get('evalue')}\n{trace}"
        )


def read_log(path):
    with open(path) as f:
        return [json.loads(line) for line in f if line.strip()]


# ----------------------------------------------------------------------------------------- one run
def run_variant(browser, variant, workdir, args):
    root = Path(workdir) / variant
    root.mkdir(parents=True)
    log_path = root / "kernel-log.jsonl"
    log_path.touch()
    make_notebook(root / "bench.ipynb", variant, log_path, args.skinning, args.patched)
    runtime = root / ".runtime"
    runtime.mkdir()
    if variant == "plain":  # the callback renders: it must run on the kernel's main thread
        settings = root / ".lab-settings" / "@jupyterlab" / "apputils-extension"
        settings.mkdir(parents=True)
        (settings / "kernels-settings.jupyterlab-settings").write_text(
            '{"commsOverSubshells": "disabled"}'
        )
    result = {"variant": variant, "load_before": os.getloadavg()}
    with JupyterLab(root, env={"JUPYTER_RUNTIME_DIR": str(runtime)}) as lab:
        page = browser.new_page(viewport={"width": 1280, "height": 1000})
        page.add_init_script(INIT_SCRIPT)
        try:
            open_notebook(page, lab, "bench.ipynb")
            run_all_cells(page, timeout=600)
            errors = page.locator(
                ".jp-OutputArea-output[data-mime-type='application/vnd.jupyter.stderr']"
            ).all_inner_texts()
            result["stderr"] = [e[-500:] for e in errors]
            frame = wait_until(lambda: view_frame(page), 60, what="the trame iframe")
            page.locator(".jp-OutputArea-output iframe").last.scroll_into_view_if_needed()
            wait_until(lambda: len(pictures(frame)) > 0, 60, what="a first picture")
            wait_quiet(frame, 2.0, 30)
            slider = page.locator(".widget-slider [role=slider]").last
            slider.focus()
            kid = kernel_id(page)

            # --- spaced key presses
            per_key = []
            for _ in range(args.presses):
                t_key = _now_ms()
                page.keyboard.press("ArrowRight")
                with contextlib.suppress(TimeoutError):
                    wait_until(
                        lambda t=t_key: first_change_after(pictures(frame), t),
                        5,
                        interval=0.05,
                        what="a new picture",
                    )
                wait_settled(frame, log_path, args.settle, 10)
                per_key.append(t_key)
            pics = pictures(frame)
            key_times = [k["t"] for k in keys(page) if k["key"] == "ArrowRight"][-args.presses :]
            log = read_log(log_path)
            updates = [r for r in log if r["kind"] == "update"]
            msgs = [r for r in log if r["kind"] == "msg"]
            lat, parts = [], []
            for t in key_times:
                p = first_change_after(pics, t)
                lat.append(None if p is None else p["t"] - t)
                u = next((r for r in updates if r["t0"] > t), None)
                m = next((r for r in msgs if r["t"] > t), None)
                if p is not None and u is not None:
                    t_msg = m["t"] if m is not None else u["t_msg"]
                    parts.append(
                        {
                            "key_to_kernel": t_msg - t,
                            "queued": u["t0"] - t_msg,
                            "callback": u["t1"] - u["t0"],
                            "to_picture": p["t"] - u["t1"],
                        }
                    )
            result["key_to_picture_ms"] = lat
            result["parts_ms"] = parts
            result["kernel_update_ms"] = [
                u["t1"] - u["t0"] for u in updates if u["t0"] > key_times[0] - 1
            ]
            result["viewer_file"] = next(
                (r["file"] for r in log if r["kind"] == "viewer"), "pyvista (plain)"
            )
            result["compute_ms"] = {
                r["method"]: statistics.median(r["ms"]) for r in log if r["kind"] == "compute"
            }

            # --- continuous drag
            n_updates_before = len(updates)
            cpu_before, t_cpu = cpu_snapshot(), time.monotonic()
            t_start = _now_ms()
            end = time.monotonic() + args.drag_seconds
            n = 0
            while time.monotonic() < end:
                page.keyboard.press("ArrowRight")
                n += 1
                time.sleep(args.drag_interval)
            t_end = _now_ms()
            cpu_after, t_cpu = cpu_snapshot(), time.monotonic() - t_cpu
            machine_cpu = (cpu_after[0] - cpu_before[0]) / t_cpu
            ours_cpu = (cpu_after[1] - cpu_before[1]) / t_cpu
            pics = wait_settled(frame, log_path, 3.0, 120)
            drag_keys = [
                k["t"] for k in keys(page) if k["key"] == "ArrowRight" and k["t"] >= t_start - 1
            ]
            t0, t1 = drag_keys[0], drag_keys[-1]
            hashes = []
            prev = last_hash_before(pics, t0)
            for p in pics:
                if t0 < p["t"] <= t1 and p["h"] != prev:
                    hashes.append(p)
                if t0 < p["t"] <= t1:
                    prev = p["h"]
            changes_after = [p for p in pics if p["t"] > t1]
            last_change = max((p["t"] for p in pics if p["t"] > t0), default=t1)
            log = read_log(log_path)
            drag_updates = [r for r in log if r["kind"] == "update"][n_updates_before:]
            final_update = drag_updates[-1] if drag_updates else None
            first_final = (
                next((p for p in pics if p["t"] > final_update["t1"]), None)
                if final_update
                else None
            )
            result["drag"] = {
                "keys": len(drag_keys),
                "seconds": (t1 - t0) / 1000,
                "new_pictures": len(hashes),
                "pictures_per_s": len(hashes) / ((t1 - t0) / 1000),
                "kernel_updates": len(drag_updates),
                "last_key_to_last_picture_ms": last_change - t1,
                "last_key_to_final_value_ms": (first_final["t"] - t1) if first_final else None,
                "pictures_after_last_key": len(changes_after),
                "t_start": t_start,
                "t_end": t_end,
                "cpu_cores_used_by_benchmark": ours_cpu,
                "cpu_cores_used_by_others": machine_cpu - ours_cpu,
            }
            # --- is the final picture the final slider value's?
            readout = float(page.locator(".widget-slider .widget-readout").last.inner_text())
            shown = decode_png_data_url(frame.evaluate("() => window.__benchPicturePNG()"))
            ref_path = root / "reference.npz"
            kernel_execute(runtime, kid, f"bench_reference({str(ref_path)!r}, BENCH_SLIDER.value)")
            refs = np.load(ref_path)
            final_ref, other_ref = refs["0.0"], refs["-3.0"]
            same_size = shown.shape == final_ref.shape
            d_final = float(np.abs(shown.astype(int) - final_ref).mean()) if same_size else None
            d_other = float(np.abs(shown.astype(int) - other_ref).mean()) if same_size else None
            last_update = drag_updates[-1]["value"] if drag_updates else None
            result["final"] = {
                "slider_readout": readout,
                "last_rendered_value": last_update,
                "expected_value": 0.5 * (args.presses + n),
                "shown_vs_final_ref": d_final,
                "shown_vs_3_steps_before": d_other,
                "shown_shape": list(shown.shape),
                "ref_shape": list(final_ref.shape),
                "ok": bool(
                    same_size
                    and last_update is not None
                    and abs(last_update - readout) < 1e-6
                    and d_final < 0.35 * d_other
                ),
            }
            from PIL import Image

            Image.fromarray(shown).save(root / "final-shown.png")
            Image.fromarray(final_ref).save(root / "final-reference.png")
            page.screenshot(path=str(root / "page.png"))
            result["pictures_total"] = len(pics)
            if args.profile:
                prof_path = root / "profile.json"
                kernel_execute(runtime, kid, f"bench_profile({str(prof_path)!r})", timeout=300)
                result["profile_ms"] = json.loads(prof_path.read_text())
        except Exception:
            with contextlib.suppress(Exception):
                page.screenshot(path=str(root / "failed-page.png"), full_page=True)
                (root / "failed-outputs.txt").write_text(
                    "\n----\n".join(page.locator(".jp-OutputArea-output").all_inner_texts())
                )
            raise
        finally:
            page.close()
        log_text = Path(lab.log_path).read_text()
        result["kernel_crashed"] = (
            "Segmentation fault" in log_text or "restarting kernel" in log_text
        )
    result["load_after"] = os.getloadavg()
    return result


def _new_notebook(path, cells):
    import nbformat

    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell(c.strip()) for c in cells]
    nb.metadata["kernelspec"] = {
        "name": "python3",
        "display_name": "Python 3",
        "language": "python",
    }
    nbformat.write(nb, path)


def distinct_pictures(pics, t0, t1):
    """The pictures shown in ``(t0, t1]`` that differ from the one before them."""
    new, prev = [], last_hash_before(pics, t0)
    for p in pics:
        if t0 < p["t"] <= t1:
            if p["h"] != prev:
                new.append(p)
            prev = p["h"]
    return new


def run_playback(browser, variant, workdir, args):
    """The kit's character playing a clip with a Play control; new pictures per second in the browser."""
    root = Path(workdir) / f"play-{variant}"
    root.mkdir(parents=True)
    log_path = root / "kernel-log.jsonl"
    log_path.touch()
    body = PLAY_PLAIN if variant == "plain" else PLAY_TPSKIN
    _new_notebook(
        root / "play.ipynb",
        [
            PLAY_SETUP.format(log=str(log_path), clip=args.clip),
            body.format(window=WINDOW, fps=args.fps),
        ],
    )
    if variant == "plain":
        settings = root / ".lab-settings" / "@jupyterlab" / "apputils-extension"
        settings.mkdir(parents=True)
        (settings / "kernels-settings.jupyterlab-settings").write_text(
            '{"commsOverSubshells": "disabled"}'
        )
    result = {"variant": variant, "load_before": os.getloadavg(), "runs": []}
    with JupyterLab(root) as lab:
        page = browser.new_page(viewport={"width": 1280, "height": 1000})
        page.add_init_script(INIT_SCRIPT)
        try:
            open_notebook(page, lab, "play.ipynb")
            run_all_cells(page, timeout=600)
            page.locator(
                ".jp-OutputArea-output:has(.widget-play)"
            ).last.scroll_into_view_if_needed()
            frame = wait_until(lambda: view_frame(page), 60, what="the trame iframe")
            wait_until(lambda: len(pictures(frame)) > 0, 60, what="a first picture")
            wait_quiet(frame, 1.5, 30)
            log = read_log(log_path)
            result["compute_ms"] = statistics.median(
                next(r["ms"] for r in log if r["kind"] == "compute")
            )
            buttons = page.locator(".widget-play button")
            for _ in range(args.play_repeats):
                buttons.nth(1).click()  # stop: back to the start
                wait_quiet(frame, 1.0, 10)
                n_log = len(read_log(log_path))
                cpu_before, t_cpu = cpu_snapshot(), time.monotonic()
                t_click = _now_ms()
                buttons.first.click()
                time.sleep(0.3)
                wait_until(
                    lambda: kernel_output(page, "print(BENCH_PLAYING())").strip() == "False",
                    60,
                    interval=0.1,
                    what="the clip to end",
                )
                cpu_after, t_cpu = cpu_snapshot(), time.monotonic() - t_cpu
                pics = wait_quiet(frame, 1.5, 30)
                updates = [r for r in read_log(log_path)[n_log:] if r["kind"] == "update"]
                if not updates:
                    continue
                last = updates[-1]
                end_pic = next((p for p in pics if p["t"] > last["t1"]), None)
                t_end = end_pic["t"] if end_pic else last["t1"]
                first = next((p for p in pics if p["t"] > t_click), None)
                t_first = first["t"] if first else t_click
                new = distinct_pictures(pics, t_first - 1, t_end)
                span = (t_end - t_first) / 1e3
                result["runs"].append(
                    {
                        "pictures_per_s": (len(new) - 1) / span if span > 0 else 0.0,
                        "frames": len(updates),
                        "seconds": span,
                        "last_time": last["value"],
                        "end_to_picture_ms": (end_pic["t"] - last["t1"]) if end_pic else None,
                        "update_ms": statistics.median(r["t1"] - r["t0"] for r in updates),
                        "cpu_benchmark": (cpu_after[1] - cpu_before[1]) / t_cpu,
                        "cpu_others": (cpu_after[0] - cpu_before[0] - cpu_after[1] + cpu_before[1])
                        / t_cpu,
                    }
                )
            result["duration"] = float(kernel_output(page, "print(DURATION)"))
        except Exception:
            with contextlib.suppress(Exception):
                page.screenshot(path=str(root / "failed-page.png"), full_page=True)
            raise
        finally:
            page.close()
    result["load_after"] = os.getloadavg()
    return result


def run_notebook_flow(browser, workdir, args):
    """A student's flow: Run All on a real notebook, scroll to each live view, drag the first slider."""
    import shutil

    root = Path(workdir) / "flow"
    root.mkdir(parents=True)
    shutil.copy(ROOT / "notebooks" / args.notebook, root / args.notebook)
    result = {"notebook": args.notebook, "load_before": os.getloadavg()}
    with JupyterLab(root) as lab:
        page = browser.new_page(viewport={"width": 1280, "height": 1000})
        page.add_init_script(INIT_SCRIPT)
        try:
            open_notebook(page, lab, args.notebook)
            t0 = time.monotonic()
            run_all_cells(page, timeout=900)
            result["run_all_s"] = time.monotonic() - t0
            views = page.locator(".jp-OutputArea-output iframe")
            firsts = []
            for k in range(views.count()):
                view = views.nth(k)
                t_scroll = _now_ms()
                view.scroll_into_view_if_needed()
                frame = view.element_handle().content_frame()

                def first_picture(frame=frame):
                    try:
                        pics = frame.evaluate("() => window.__benchPics || []")
                    except Exception:  # noqa: BLE001 - the iframe's page is still loading
                        return None
                    return pics[0]["t"] if pics else None

                firsts.append(wait_until(first_picture, 60, interval=0.05) - t_scroll)
            result["scroll_to_first_picture_ms"] = firsts
            output = page.locator(".jp-OutputArea-output:has(iframe):has(.widget-slider)").first
            output.scroll_into_view_if_needed()
            frame = output.locator("iframe").first.element_handle().content_frame()
            wait_quiet(frame, 1.5, 30)
            slider = output.locator(".widget-slider [role=slider]").first
            slider.focus()
            low, now, high = (
                float(slider.get_attribute(f"aria-value{key}")) for key in ("min", "now", "max")
            )
            key = "ArrowRight" if high - now >= now - low else "ArrowLeft"
            t_start = _now_ms()
            end = time.monotonic() + args.flow_drag_seconds
            while time.monotonic() < end:
                page.keyboard.press(key)
                time.sleep(args.drag_interval)
            drag_keys = [k["t"] for k in keys(page) if k["key"] == key and k["t"] >= t_start - 1]
            t_last = drag_keys[-1]
            final = float(output.locator(".widget-slider .widget-readout").first.inner_text())

            def final_drawn():
                report = json.loads(
                    kernel_output(
                        page,
                        "import json, tpskin.viewer.sliders as s; print(json.dumps(s.draw_report()))",
                    )
                )
                newest = report[0] if report else None
                if newest and newest["values"] == newest["sliders"]:
                    if any(
                        isinstance(v, (int, float)) and abs(v - final) <= 1e-2 * max(1, abs(final))
                        for v in newest["values"].values()
                    ):
                        return newest
                return None

            drawn = wait_until(final_drawn, 30, what="the final value drawn")
            pics = wait_quiet(frame, 1.5, 30)
            shown = next((p for p in pics if p["t"] >= 1e3 * drawn["at"]), None)
            new = distinct_pictures(pics, drag_keys[0], t_last)
            result["drag"] = {
                "keys": len(drag_keys),
                "pictures_per_s": len(new) / ((t_last - drag_keys[0]) / 1e3),
                "release_to_final_ms": (shown["t"] - t_last) if shown else None,
            }
        finally:
            page.close()
    result["load_after"] = os.getloadavg()
    return result


def report_flow(flow, playbacks, args):
    lines = []
    if flow is not None:
        firsts = flow["scroll_to_first_picture_ms"]
        lines += [
            f"Student's flow on notebooks/{flow['notebook']} (tpskin; load average "
            f"{flow['load_before'][0]:.1f} / {flow['load_after'][0]:.1f}):",
            f"  Run All: {flow['run_all_s']:.1f} s; {len(firsts)} live views; scrolled to, each "
            f"showed its first picture after (ms): {', '.join(f'{t:.0f}' for t in firsts)}",
            f"  then its first slider dragged ({flow['drag']['keys']} keys in "
            f"{args.flow_drag_seconds:.0f} s): {flow['drag']['pictures_per_s']:.1f} new pictures/s, "
            f"release -> final picture {flow['drag']['release_to_final_ms']:.0f} ms",
            "",
        ]
    if playbacks:
        lines.append(
            f"Playback: tpskin.assets.character() (6,326 vertices), clip {args.clip!r}, "
            f"Play at {args.fps} frames/s, {args.play_repeats} plays each (median (range)):"
        )
        lines.append("")
        names = [r["variant"] for r in playbacks]
        lines.append("| | " + " | ".join(names) + " |")
        lines.append("|---|" + "---|" * len(names))

        def row(label, fn):
            cells = []
            for r in playbacks:
                try:
                    cells.append(fn(r))
                except Exception as exc:  # noqa: BLE001 - a failed run still prints the rest
                    cells.append(f"error: {exc}")
            lines.append(f"| {label} | " + " | ".join(cells) + " |")

        row("pose (ms)", lambda r: f"{r['compute_ms']:.1f}")
        row(
            "new pictures / s in the browser",
            lambda r: _med_range_1([x["pictures_per_s"] for x in r["runs"]]),
        )
        row("frames drawn by the kernel", lambda r: _med_range([x["frames"] for x in r["runs"]]))
        row("clip on screen (s)", lambda r: _med_range_1([x["seconds"] for x in r["runs"]]))
        row("kernel update (ms)", lambda r: _med_range([x["update_ms"] for x in r["runs"]]))
        row(
            "last frame drawn = clip's end",
            lambda r: (
                "yes"
                if all(abs(x["last_time"] - r["duration"]) < 1e-9 for x in r["runs"])
                else "no ("
                + ", ".join(f"{x['last_time']:.3f}" for x in r["runs"])
                + f" of {r['duration']})"
            ),
        )
        row(
            "end drawn -> on screen (ms)",
            lambda r: _med_range([x["end_to_picture_ms"] for x in r["runs"]]),
        )
        row(
            "CPU cores, benchmark / others",
            lambda r: (
                f"{statistics.median(x['cpu_benchmark'] for x in r['runs']):.2f} / "
                f"{statistics.median(x['cpu_others'] for x in r['runs']):.2f}"
            ),
        )
        row(
            "load average before / after",
            lambda r: f"{r['load_before'][0]:.1f} / {r['load_after'][0]:.1f}",
        )
    return "\n".join(lines)


def _med_range_1(values):
    values = [v for v in values if v is not None]
    if not values:
        return "n/a"
    return f"{statistics.median(values):.1f} ({min(values):.1f}-{max(values):.1f})"


# ------------------------------------------------------------------------------------------ report
def _med_range(values):
    values = [v for v in values if v is not None]
    if not values:
        return "n/a"
    return f"{statistics.median(values):.0f} ({min(values):.0f}-{max(values):.0f})"


def report(results):
    rows = [
        ("viewer imported from", lambda r: r.get("viewer_file", "?")),
        (
            "compute LBS / DQS (ms)",
            lambda r: " / ".join(
                f"{r['compute_ms'].get(m, float('nan')):.1f}" for m in ("lbs", "dqs")
            ),
        ),
        ("kernel update (ms) median (range)", lambda r: _med_range(r["kernel_update_ms"])),
        ("key -> picture (ms) median (range)", lambda r: _med_range(r["key_to_picture_ms"])),
        (
            "  key -> kernel message",
            lambda r: _med_range([p["key_to_kernel"] for p in r["parts_ms"]]),
        ),
        ("  message -> callback start", lambda r: _med_range([p["queued"] for p in r["parts_ms"]])),
        (
            "  callback (compute+render+push)",
            lambda r: _med_range([p["callback"] for p in r["parts_ms"]]),
        ),
        (
            "  callback end -> picture",
            lambda r: _med_range([p["to_picture"] for p in r["parts_ms"]]),
        ),
        (
            "missed key presses (no new picture in 5 s)",
            lambda r: str(sum(v is None for v in r["key_to_picture_ms"])),
        ),
        ("drag: new pictures / s", lambda r: f"{r['drag']['pictures_per_s']:.1f}"),
        (
            "drag: keys / kernel updates",
            lambda r: f"{r['drag']['keys']} / {r['drag']['kernel_updates']}",
        ),
        (
            "drag: last key -> final value shown (ms)",
            lambda r: f"{r['drag']['last_key_to_final_value_ms']:.0f}",
        ),
        (
            "drag: last key -> last picture (ms)",
            lambda r: f"{r['drag']['last_key_to_last_picture_ms']:.0f}",
        ),
        (
            "final picture = final slider value",
            lambda r: (
                "yes"
                if r["final"]["ok"]
                else f"NO ({r['final']['slider_readout']} vs {r['final']['last_rendered_value']}, "
                f"d={r['final']['shown_vs_final_ref']} vs {r['final']['shown_vs_3_steps_before']})"
            ),
        ),
        (
            "drag: CPU cores busy, benchmark / other processes",
            lambda r: (
                f"{r['drag']['cpu_cores_used_by_benchmark']:.2f} / "
                f"{r['drag']['cpu_cores_used_by_others']:.2f}"
            ),
        ),
        (
            "kernel crash / stderr under a cell",
            lambda r: (
                f"{'yes' if r['kernel_crashed'] else 'no'} / {'yes' if r['stderr'] else 'no'}"
            ),
        ),
        (
            "load average before / after",
            lambda r: f"{r['load_before'][0]:.1f} / {r['load_after'][0]:.1f}",
        ),
    ]
    names = [r["variant"] for r in results]
    width = max(len(label) for label, _ in rows)
    lines = ["| " + " | ".join([" " * width, *names]) + " |", "|" + "---|" * (len(names) + 1)]
    for label, fn in rows:
        cells = []
        for r in results:
            try:
                cells.append(fn(r))
            except Exception as exc:  # a failed run still prints the rest
                cells.append(f"error: {exc}")
        lines.append("| " + " | ".join([label.ljust(width), *cells]) + " |")
    return "\n".join(lines)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument(
        "--variants", nargs="+", default=["plain", "tpskin"], choices=["plain", "tpskin", "patched"]
    )
    parser.add_argument(
        "--patched",
        type=Path,
        default=Path("/tmp/viewer_fast"),
        help="modified copy of the tpskin/viewer/ package (or a one-file viewer.py) for 'patched'",
    )
    parser.add_argument("--skinning", choices=["lbs", "dqs"], default="lbs")
    parser.add_argument("--presses", type=int, default=20)
    parser.add_argument(
        "--settle",
        type=float,
        default=0.8,
        help="quiet time (s) after a picture before the next spaced key press",
    )
    parser.add_argument("--drag-seconds", type=float, default=5.0)
    parser.add_argument("--drag-interval", type=float, default=0.03)
    parser.add_argument(
        "--no-profile",
        dest="profile",
        action="store_false",
        help="skip timing the pieces of one update in the kernel afterwards",
    )
    parser.add_argument(
        "--parts",
        nargs="+",
        default=["drag", "flow", "playback"],
        choices=["drag", "flow", "playback", "notebooks"],
        help="drag: the 50k-vertex arm; flow: Run All on --notebook, then drag; playback: the "
        "character; notebooks: Play and a drag in the real notebooks after Run All (--play-notebooks)",
    )
    parser.add_argument(
        "--play-notebooks",
        nargs="+",
        default=None,
        help="for --parts notebooks (default: 06, 07, 08 and the TP notebook)",
    )
    parser.add_argument(
        "--runs", type=int, default=5, help="plays per notebook (--parts notebooks)"
    )
    parser.add_argument(
        "--play-at-once",
        action="store_true",
        help="--parts notebooks: press Play as soon as its view shows a picture after Run All, "
        "without visiting the other views first (they load while it plays)",
    )
    parser.add_argument(
        "--screen",
        choices=["half", "full", "off"],
        default="half",
        help="--parts notebooks: the screencast counting changes on screen, at half the page's size "
        "(Chromium encodes every frame of it), full size, or none",
    )
    parser.add_argument(
        "--notebooks-from",
        type=Path,
        help="--parts notebooks: take the notebooks from this folder (another checkout's), not ours",
    )
    parser.add_argument("--notebook", default="07-collapsing-elbow.ipynb")
    parser.add_argument("--flow-drag-seconds", type=float, default=3.0)
    parser.add_argument(
        "--comms",
        default="disabled",
        choices=["disabled", "perCommTarget"],
        help="--parts notebooks: JupyterLab's commsOverSubshells (disabled: what `tpskin lab` sets, "
        "a student's; perCommTarget: JupyterLab 4.6's own default, what the tests use)",
    )
    parser.add_argument(
        "--round-trips",
        action="store_true",
        help="--parts notebooks: time each widget message of the mouse drags (kernel and page hooks)",
    )
    parser.add_argument(
        "--picture-hash",
        default="thumb",
        choices=["thumb", "full"],
        help="--parts notebooks: how the view's page tells a picture from the one before: a 96 x 64 copy "
        "(thumb) or every pixel (full, the rounds before the eighth: a cost in the view's own process)",
    )
    parser.add_argument(
        "--kernel-websocket",
        default="nodelay",
        choices=["nodelay", "tornado"],
        help="--parts notebooks: the Jupyter server's kernel websocket without Nagle's algorithm "
        "(nodelay: what `tpskin lab` starts, tpskin.labserver) or tornado's default",
    )
    parser.add_argument(
        "--mouse-drags",
        type=int,
        default=3,
        help="--parts notebooks: mouse drags of the played slider after the key drag "
        "(pointer events at the display's rate, sent by the page)",
    )
    parser.add_argument("--clip", default="wave", help="the character's clip to play")
    parser.add_argument("--fps", type=int, default=30, help="frames per second of the Play control")
    parser.add_argument("--play-repeats", type=int, default=3)
    parser.add_argument("--json", type=Path, help="write the raw results here")
    parser.add_argument(
        "--workdir",
        type=Path,
        help="keep notebooks, logs and pictures here (else a temporary folder)",
    )
    args = parser.parse_args(argv)
    if "patched" in args.variants and not args.patched.exists():
        parser.error(f"--patched {args.patched} does not exist")
    workdir_cm = (
        contextlib.nullcontext(args.workdir)
        if args.workdir
        else tempfile.TemporaryDirectory(prefix="bench-live-")
    )
    results, playbacks, flow, notebooks = [], [], None, []
    with workdir_cm as workdir, chromium() as browser:
        Path(workdir).mkdir(parents=True, exist_ok=True)
        if "notebooks" in args.parts:
            import _live_notebooks

            for notebook in args.play_notebooks or _live_notebooks.NOTEBOOKS:
                print(
                    f"--- {notebook}: Run All, every view, Play x{args.runs}, drag ...", flush=True
                )
                try:
                    notebooks.append(_live_notebooks.run_notebook(browser, workdir, notebook, args))
                except Exception as exc:  # noqa: BLE001 - the other notebooks still run
                    print(f"{notebook} failed: {type(exc).__name__}: {exc}", flush=True)
                    notebooks.append({"notebook": notebook, "error": f"{type(exc).__name__}"})
        if "flow" in args.parts:
            print(f"--- student's flow on {args.notebook} ...", flush=True)
            try:
                flow = run_notebook_flow(browser, workdir, args)
            except Exception as exc:  # noqa: BLE001 - the other parts still run
                print(f"flow failed: {type(exc).__name__}: {exc}", flush=True)
        for variant in (
            [v for v in args.variants if v != "patched"] if "playback" in args.parts else []
        ):
            print(f"--- playback, {variant} ...", flush=True)
            try:
                playbacks.append(run_playback(browser, variant, workdir, args))
            except Exception as exc:  # noqa: BLE001
                print(f"playback {variant} failed: {type(exc).__name__}: {exc}", flush=True)
        for variant in args.variants if "drag" in args.parts else []:
            print(f"--- {variant} ...", flush=True)
            t = time.monotonic()
            try:
                results.append(run_variant(browser, variant, workdir, args))
            except Exception as exc:
                print(f"{variant} failed: {type(exc).__name__}: {exc}", flush=True)
                continue
            print(f"    done in {time.monotonic() - t:.0f} s", flush=True)
    print("\n" + report_flow(flow, playbacks, args))
    if notebooks:
        import _live_notebooks

        one_view = None
        for r in playbacks:
            if r["variant"] == "tpskin" and r["runs"]:
                one_view = _med_range_1([x["pictures_per_s"] for x in r["runs"]]) + " pictures/s"
        print(
            f"\nThe real notebooks after Run All, {args.runs} plays each, "
            f"{os.cpu_count()} CPUs, commsOverSubshells {args.comms}, kernel websocket "
            f"{args.kernel_websocket}, picture hash {args.picture_hash}:\n\n"
            + _live_notebooks.report_notebooks(notebooks, one_view)
        )
        if args.json:
            args.json.with_suffix(".notebooks.json").write_text(json.dumps(notebooks, indent=1))
    if not results:
        return 0 if (flow or playbacks or notebooks) else 1
    print(
        f"\n{N_AROUND * N_RINGS + 2} vertices, {WINDOW[0]}x{WINDOW[1]} view, "
        f"skinning {args.skinning}, {os.cpu_count()} CPUs\n"
    )
    print(report(results))
    profiles = [r for r in results if "profile_ms" in r]
    if profiles:
        print("\nKernel-side pieces of one update, ms (median of 5, after the browser runs):\n")
        keys_ = list(dict.fromkeys(k for r in profiles for k in r["profile_ms"]))
        print("| | " + " | ".join(r["variant"] for r in profiles) + " |")
        print("|---|" + "---|" * len(profiles))
        for k in keys_:
            cells = []
            for r in profiles:
                v = r["profile_ms"].get(k, "")
                cells.append(f"{v:.1f}" if isinstance(v, float) else str(v))
            print(f"| {k} | " + " | ".join(cells) + " |")
    if args.json:
        args.json.write_text(
            json.dumps({"drag": results, "flow": flow, "playback": playbacks}, indent=1)
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())

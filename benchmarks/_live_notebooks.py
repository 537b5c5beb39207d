"""bench_live.py's ``notebooks`` part: Play and a drag in the real notebooks, after Run All, as a student meets them.

For each notebook: Run All; scroll to every live view in turn (each loads its page and asks for its first
picture, as when a student reads down the notebook); then, on the notebook's first Play control (the
character), ``--runs`` plays from the start, and a drag of its time slider. For each play:

* pictures loaded into the played view (``<img>`` loads of a new picture in its iframe, the init script
  of bench_live.py) and changes on screen over it (Chromium's compositor, `labdriver.ScreenChanges`),
  both per second from the first new picture to the end's;
* frames drawn by the kernel's Play clock, and whether the last one is the clip's end;
* on the wire, counted in the kernel at wslink's handler (every picture message it sends, to which
  websocket client, for which view, when published and when sent): bytes per drawn frame to the played
  view's client and to all the other clients, and the worst delay between a picture's publication and
  the end of its sending (a backlog in the websocket shows there);
* CPU cores used by the benchmark's processes (kernel, JupyterLab, Chromium) and by the rest of the
  machine, and per process (the kernel, the Jupyter server, Chromium's browser, GPU and renderer
  processes);
* per frame in the kernel, median over the play: the callback (the skinning), the whole update (moving
  the points, the normals, rendering, sending), and of the picture sent (`LiveImages.timings`): render,
  read back, JPEG, publish, its size in pixels and kB.

While a clip plays the benchmark does not talk to the kernel (each request would make it busy, then
idle, between two frames): it waits for the clip's length, then asks. The screencast that counts the
changes on screen costs Chromium a JPEG of the page per frame; ``--screen half`` (the default) asks for
it at half size, ``off`` skips it, ``full`` is the size of the page.

Then ``--mouse-drags`` mouse drags of the same slider (`POINTER_DRAG`: the page moves the pointer at the
display's rate, as the browser delivers a held mouse's moves; arrow keys sent by Playwright wait for the
busy page, 64-71 ms each, and measure the input more than the view): pictures received by the view per
second (each of a new slider position) and the new ones among them, slider values that reached the kernel,
its updates and pictures sent, and CPU cores per process.

A notebook without a Play control gets the drags only, on its first slider.
"""

from __future__ import annotations

import json
import os
import shutil
import statistics
import time
from pathlib import Path

from bench_live import (
    INIT_SCRIPT,
    ROOT,
    _now_ms,
    cpu_snapshot,
    distinct_pictures,
    ours,
    process_table,
    wait_quiet,
)
from labdriver import (
    JupyterLab,
    ScreenChanges,
    kernel_output,
    open_notebook,
    run_all_cells,
    views_in_own_process,
    wait_until,
)

NOTEBOOKS = [
    "06-smooth-skinning.ipynb",
    "07-collapsing-elbow.ipynb",
    "08-fixing-the-elbow.ipynb",
    "11-tp-animate-the-character.ipynb",
]

# Run in the kernel once: every picture message wslink's handler sends is recorded (client, view id,
# bytes, published at, sent at). Works with any tpskin (it wraps wslink, not tpskin). "Published at" is
# when it went to wslink's publish (every picture before tpskin's PictureRoutes), else when its send
# started (PictureRoutes sends newest first: a picture that waited behind another was replaced).
WIRE = r"""
import time as _bt
import pyvista as _bpv
from trame_pyvista.widgets import get_server as _bgs
try:  # tpskin's own view server (with its secret), else pyvista's
    from tpskin.viewer._server import SERVER_NAME as _bname
except ImportError:
    _bname = _bpv.global_theme.trame.jupyter_server_name
_bh = _bgs(_bname).protocol.publish.__self__
if not hasattr(_bh, "_bench_wire"):
    _bh._bench_wire, _bh._bench_pub = [], {}
    _bsend, _bpublish = _bh.sendWrappedMessage, _bh.pub_manager.publish
    def _bench_publish(topic, data, *a, **k):
        if topic == "viewport.image.push.subscription":
            _bh._bench_pub[id(data)] = _bt.time()
        return _bpublish(topic, data, *a, **k)
    async def _bench_send(rpcid, content, method="", client_id=None, skip_last_active_client=False):
        _bin = _bt.time()
        await _bsend(rpcid, content, method=method, client_id=client_id,
                     skip_last_active_client=skip_last_active_client)
        if str(rpcid).startswith("publish:viewport.image.push.subscription"):
            _bh._bench_wire.append((str(client_id), str(content.get("id")), len(content.get("image") or b""),
                                    _bh._bench_pub.get(id(content), _bin), _bt.time()))
    _bh.pub_manager.publish, _bh.sendWrappedMessage = _bench_publish, _bench_send
    _bh._bench_adds = []  # when a browser's view asked for its pictures (it has just loaded)
    _bobj, _badd = _bh.functionMap["viewport.image.push.observer.add"]
    def _bench_add(protocol, *a, **k):
        _bh._bench_adds.append(_bt.time())
        return _badd(protocol, *a, **k)
    _bh.functionMap["viewport.image.push.observer.add"] = (_bobj, _bench_add)
print(len(_bh._bench_wire))
"""

PLAYERS = "import tpskin.viewer.sliders as _bs\n_bp = [i for i in _bs._INTERACTIVES if i.play is not None]\n"

# Run in the kernel after Run All: each player's updates (start, end, callback ms, whole update ms).
FRAMES = (
    PLAYERS
    + r"""
for _i in _bp:
    if not hasattr(_i, "_bench_frames"):
        _i._bench_frames = []
        # the update on the main thread: the whole of it (MainLoopScheduler), or its draw only
        # (ComputeThenDraw, whose callback runs on a worker thread meanwhile)
        _bstage = "_draw" if hasattr(_i._scheduler, "_draw") else "_run"
        def _bench_run(values, _run=getattr(_i._scheduler, _bstage), _i=_i):
            _a = _bt.time()
            _run(values)
            _d = _i.drawn or {}
            _i._bench_frames.append((_a, _bt.time(), _d.get("callback_ms"), _d.get("draw_ms")))
        setattr(_i._scheduler, _bstage, _bench_run)
print(len(_bp))
"""
)

# After a play: the played figure's frames and pictures in [t0, t1] (epoch s), as JSON.
FRAME_REPORT = r"""
_bl = getattr(_bi.figure, "_live", None)
_bpics = [dict(t) for t in getattr(_bl, "timings", ()) if {t0} <= t["at"] <= {t1} and not t["still"]]
import json
print(json.dumps({{"frames": [f for f in getattr(_bi, "_bench_frames", []) if {t0} <= f[0] <= {t1}],
                   "pictures": _bpics}}))
"""


def _process_kind(cmdline):
    if "ipykernel_launcher" in cmdline:
        return "kernel"
    if "jupyter lab" in cmdline or "jupyter-lab" in cmdline:
        return "server"
    if "chrom" in cmdline:
        for flag, kind in (
            ("--type=renderer", "renderers"),
            ("--type=gpu-process", "gpu"),
            ("--type=", "utility"),
        ):
            if flag in cmdline:
                return kind
        return "browser"
    return "driver"  # this benchmark, Playwright's driver


def cpu_by_process():
    """CPU seconds used so far by each kind of this benchmark's processes (see `_process_kind`)."""
    table, total = process_table(), {}
    for pid, (_, seconds, cmdline) in table.items():
        if ours(table, pid):
            kind = _process_kind(cmdline)
            total[kind] = total.get(kind, 0.0) + seconds
    return total


def cores_since(before, seconds):
    """CPU cores each kind of process used since ``before`` (a `cpu_by_process`), over ``seconds``."""
    return {k: (v - before.get(k, 0.0)) / seconds for k, v in cpu_by_process().items()}


def _median(values):
    values = [v for v in values if v is not None]
    return statistics.median(values) if values else None


def _kernel_json(page, code):
    """What ``code`` printed in the kernel, read as JSON (the kernel's answer in the error if not)."""
    text = kernel_output(page, code, timeout_ms=120000)
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        raise RuntimeError(f"the kernel answered {text[-500:]!r} to {code[-200:]!r}") from None


def _wire(page, since):
    return _kernel_json(page, f"import json; print(json.dumps(_bh._bench_wire[{since}:]))")


def _wire_figures(records, frames):
    """Bytes per drawn frame to the played view's client(s) and to the others; the worst send delay."""
    if not records:
        return {"played_kb": 0.0, "others_kb": 0.0, "clients": 0, "worst_delay_ms": None}
    by_view = {}
    for _, view, size, _, _ in records:
        by_view[view] = by_view.get(view, 0) + size
    played = max(by_view, key=by_view.get)
    # the played view's client: the one that received most of its bytes
    received = {}
    for client, view, size, _, _ in records:
        if view == played:
            received[client] = received.get(client, 0) + size
    mine = max(received, key=received.get)
    to_mine = sum(size for client, _, size, _, _ in records if client == mine)
    to_others = sum(size for client, _, size, _, _ in records if client != mine)
    delays = [1e3 * (sent - pub) for _, _, _, pub, sent in records if pub]
    return {
        "played_kb": to_mine / 1e3 / max(frames, 1),
        "others_kb": to_others / 1e3 / max(frames, 1),
        "clients": len({client for client, *_ in records}),
        "worst_delay_ms": max(delays) if delays else None,
    }


def _visit_every_view(page):
    """Scroll to each live view in turn and wait for its first picture (as a student reading down).

    Returns the milliseconds from the scroll to each view's first picture (None: none within 30 s).
    """
    views = page.locator(".jp-OutputArea-output iframe")
    firsts = []
    for k in range(views.count()):
        view = views.nth(k)
        t_scroll = _now_ms()
        view.scroll_into_view_if_needed()

        def first_picture(view=view):
            try:
                frame = view.element_handle().content_frame()
                pics = frame.evaluate("() => window.__benchPics || []")
            except Exception:  # noqa: BLE001 - the iframe's page is still loading
                return None
            return pics[0]["t"] if pics else None

        try:
            firsts.append(wait_until(first_picture, 30, interval=0.1) - t_scroll)
        except TimeoutError:
            firsts.append(None)
        print(f"      view {k}: first picture {firsts[-1]}", flush=True)
    return firsts


def _has_picture(frame):
    try:
        return bool(frame.evaluate("() => (window.__benchPics || []).length"))
    except Exception:  # noqa: BLE001 - the iframe's page is still loading
        return False


def _drag(page, output, frame, seconds, interval):
    """Arrow keys on the output's first slider for ``seconds``: new pictures per second while they go.

    At an end of the slider the keys turn back (a short slider, 08's 40 steps, reached its end
    within the drag and the presses after it drew nothing).
    """
    slider = output.locator(".widget-slider [role=slider]").first
    slider.focus()
    low, now, high = (
        float(slider.get_attribute(f"aria-value{key}")) for key in ("min", "now", "max")
    )
    key = "ArrowRight" if high - now >= now - low else "ArrowLeft"
    t_start = _now_ms()
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        page.keyboard.press(key)
        now = float(slider.get_attribute("aria-valuenow"))
        if now >= high or now <= low:
            key = "ArrowLeft" if now >= high else "ArrowRight"
        time.sleep(interval)
    t_last = _now_ms()
    pics = wait_quiet(frame, 1.5, 30)
    return len(distinct_pictures(pics, t_start, t_last)) / ((t_last - t_start) / 1e3)


# Run in the page: a mouse drag of a slider's handle, as the browser delivers a student's. Chromium sends
# a held mouse's moves to the page once per display frame (60 a second, coalesced); these mouse events
# (noUiSlider listens to mouse events where `navigator.pointerEnabled` is unset, as in Chromium) go
# at that rate from the page's own timer, each where the pointer is at that moment, the pointer
# sweeping the track back and forth (one way in ``sweep_s``). Real input would have the scheduler's
# priority over the page's tasks; these wait their turn, so the page is not favoured. Returns the
# times (epoch ms) of the moves.
POINTER_DRAG = r"""
async (handle, [seconds, sweep_s]) => {
  const now = () => performance.timeOrigin + performance.now();
  const track = handle.closest('.noUi-target').getBoundingClientRect();
  const grip = handle.getBoundingClientRect();
  const y = grip.top + grip.height / 2;
  let x = grip.left + grip.width / 2;
  const options = (x, buttons) => ({bubbles: true, cancelable: true, composed: true, view: window,
    button: 0, buttons, clientX: x, clientY: y});
  const target = handle.querySelector('.noUi-touch-area') || handle;
  target.dispatchEvent(new MouseEvent('mousedown', options(x, 1)));
  const speed = track.width / sweep_s / 1e3;  // px per ms
  let direction = (x - track.left) < track.width / 2 ? 1 : -1;
  const moves = [];
  const t0 = now();
  let last = t0;
  while (now() - t0 < 1e3 * seconds) {
    await new Promise((done) => setTimeout(done, 1000 / 60));
    const t = now();
    x += direction * speed * (t - last);
    last = t;
    if (x >= track.right || x <= track.left) {
      x = Math.min(Math.max(x, track.left), track.right);
      direction = -direction;
    }
    document.documentElement.dispatchEvent(new MouseEvent('mousemove', options(x, 1)));
    moves.push(t);
  }
  document.documentElement.dispatchEvent(new MouseEvent('mouseup', options(x, 0)));
  return moves;
}
"""


_ARRIVED = PLAYERS + "print(sum(sum(i.threads['arrived'].values()) for i in _bp))"


# --round-trips: each widget message of a drag, timed. In the kernel, when the comm message's handler
# started and ended, beside the date the page put in its header (one clock: the same machine); in the
# page, when each kernel message reached JupyterLab's websocket handler, beside the date the kernel put
# in its header. The next value's message leaves as the page handles the idle status of the one before.
ROUND_TRIPS_KERNEL = """\
import time as _rt_time
_rt_kernel = get_ipython().kernel
if not hasattr(_rt_kernel, "_bench_comm_msg"):
    _rt_kernel._bench_comm_msg = _rt_kernel.shell_handlers["comm_msg"]
    _rt_kernel._bench_comm_log = []

    def _rt_comm_msg(*args, **kwargs):
        started = _rt_time.time()
        try:
            return _rt_kernel._bench_comm_msg(*args, **kwargs)
        finally:
            sent = args[-1]["header"]["date"]
            _rt_kernel._bench_comm_log.append([sent.timestamp(), started, _rt_time.time()])

    _rt_kernel.shell_handlers["comm_msg"] = _rt_comm_msg
_rt_kernel._bench_comm_log.clear()
"""
ROUND_TRIPS_PAGE = r"""() => {
  window.__benchWire = [];
  if (window.__benchWireHooked) return;
  window.__benchWireHooked = true;
  const now = () => performance.timeOrigin + performance.now();
  const decoder = new TextDecoder();
  const send = WebSocket.prototype.send;
  WebSocket.prototype.send = function (data) {
    if (!this.__benchHooked) {
      this.__benchHooked = true;
      this.addEventListener('message', (e) => {
        const t = now();
        const text = typeof e.data === 'string' ? e.data : decoder.decode(new Uint8Array(e.data));
        const field = (re) => (text.match(re) || [])[1];
        window.__benchWire.push([t, field(/"date":\s*"([^"]+)"/),
          field(/"execution_state":\s*"([a-z]+)"/) || field(/"method":\s*"([a-z_]+)"/)]);
      });
    }
    return send.call(this, data);
  };
}"""


def _round_trips(page):
    """Medians (ms) of one drag's widget messages (`ROUND_TRIPS_KERNEL`, `ROUND_TRIPS_PAGE`)."""
    from datetime import datetime

    log = sorted(_kernel_json(page, "import json; print(json.dumps(_rt_kernel._bench_comm_log))"))
    wire = page.evaluate("() => window.__benchWire")

    def kernel_ms(date):
        return 1e3 * datetime.fromisoformat(date.replace("Z", "+00:00")).timestamp()

    figures = {
        "page_to_handler_ms": _median([1e3 * (b - a) for a, b, _ in log]),
        "handler_ms": _median([1e3 * (c - b) for _, b, c in log]),
        "period_ms": _median([1e3 * (b[0] - a[0]) for a, b in zip(log, log[1:], strict=False)]),
    }
    for kind in ("busy", "echo_update", "idle"):  # the kernel's date -> JupyterLab's handler
        figures[f"{kind}_to_page_ms"] = _median(
            [t - kernel_ms(date) for t, date, what in wire if date and what == kind]
        )
    return figures


def _pointer_drag(page, output, frame, seconds, sweep_s=1.5, round_trips=False):
    """A mouse drag of the output's first slider (`POINTER_DRAG`): pictures per second, and counts.

    Pictures the view received per second and the new ones among them; from the kernel, the slider
    values that reached the players, their updates and the pictures sent during the drag (a notebook
    without a Play control has no player: its values and updates stay at 0); CPU cores per process;
    with ``round_trips``, the widget messages' times (`_round_trips`).
    """
    handle = output.locator(".widget-slider .noUi-handle").first.element_handle()
    if round_trips:
        kernel_output(page, ROUND_TRIPS_KERNEL)
        page.evaluate(ROUND_TRIPS_PAGE)
    arrived = int(kernel_output(page, _ARRIVED))
    procs_before, t_cpu = cpu_by_process(), time.monotonic()
    moves = handle.evaluate(POINTER_DRAG, [seconds, sweep_s])
    t_cpu = time.monotonic() - t_cpu
    procs = {k: round(v, 2) for k, v in cores_since(procs_before, t_cpu).items()}
    pics = wait_quiet(frame, 1.5, 30)
    t_start, t_last = moves[0], moves[-1]
    new = distinct_pictures(pics, t_start, t_last)
    sent = _kernel_json(
        page,
        "import json; print(json.dumps(len([r for r in _bh._bench_wire"
        f" if {t_start / 1e3} <= r[4] <= {t_last / 1e3}])))",
    )
    frames = _kernel_json(
        page,
        PLAYERS
        + "import json; print(json.dumps([f for i in _bp for f in getattr(i, '_bench_frames', [])"
        f" if {t_start / 1e3} <= f[0] <= {t_last / 1e3}]))",
    )
    timed = _round_trips(page) if round_trips else {}
    return {
        **timed,
        # every picture the view received (each one of a new slider position: the kernel draws only
        # on a change), and those that differ from the one before (a clip that holds still over part
        # of its slider, 08's last quarter, draws the same picture at several positions)
        "pictures_per_s": len([p for p in pics if t_start < p["t"] <= t_last])
        / ((t_last - t_start) / 1e3),
        "new_per_s": len(new) / ((t_last - t_start) / 1e3),
        "moves": len(moves),
        "values_arrived": int(kernel_output(page, _ARRIVED)) - arrived,
        "updates": len(frames),
        "pictures_sent": sent,
        "update_ms": _median([1e3 * (f[1] - f[0]) for f in frames]),
        "callback_ms": _median([f[2] for f in frames]),
        "cpu_by_process": procs,
    }


def _one_play(page, output, frame, screen):
    """Press Play from the start, wait for the clock's end; the run's figures."""
    buttons = output.locator(".widget-play button")
    buttons.nth(1).click()  # stop: back to the start
    wait_quiet(frame, 1.0, 10)
    state = _kernel_json(
        page,
        PLAYERS + "import json; print(json.dumps([[i.clock.starts, i.clock.frames] for i in _bp]"
        " + [len(_bh._bench_wire)]))",
    )
    *clocks, n_wire = state
    n_adds = int(kernel_output(page, "print(len(_bh._bench_adds))"))
    longest = float(  # the longest clip left to play among the players (the played one rewound)
        kernel_output(
            page,
            PLAYERS + "print(max((i.clock.slider.max - i.clock.slider.value) / i.clock.speed"
            " for i in _bp))",
        )
    )
    cpu_before, t_cpu = cpu_snapshot(), time.monotonic()
    procs_before = cpu_by_process()
    if screen is not None:
        screen.start()
    t_click = _now_ms()
    buttons.first.click()
    page.wait_for_timeout(1e3 * longest + 300)  # not a word to the kernel while it plays
    started = (
        PLAYERS + f"_bc = [i.clock for i, (s, f) in zip(_bp, {clocks!r}) if i.clock.starts > s]\n"
        "print(bool(_bc) and not _bc[0].running)"
    )
    wait_until(lambda: kernel_output(page, started).strip() == "True", 120, interval=0.1)
    cpu_after, t_cpu = cpu_snapshot(), time.monotonic() - t_cpu
    procs = cores_since(procs_before, t_cpu)
    # a backlog in the websocket still arrives after the clock's end: watch 3 s more, then until the
    # view has been quiet for 3 s
    page.wait_for_timeout(3000)  # (screencast frames keep coming: Playwright's events pumped)
    pics = wait_quiet(frame, 3.0, 60)
    changes = screen.stop() if screen is not None else None
    info = _kernel_json(
        page,
        PLAYERS + f"_bk = next(k for k, (i, (s, f)) in enumerate(zip(_bp, {clocks!r}))"
        " if i.clock.starts > s)\n"
        "_bi = _bp[_bk]\n"
        "_bd = _bs.draw_report()\n"
        "import json; print(json.dumps({'k': _bk, 'frames': _bi.clock.frames,"
        " 'end': _bi.clock.slider.max, 'last': _bd[0]['values'] if _bd else None}))",
    )
    frames = info["frames"] - clocks[info["k"]][1]
    wire = _wire(page, n_wire)
    first = next((p for p in pics if p["t"] > t_click), None)
    t_first = first["t"] if first else t_click
    # the played view's pictures end with the clip's end, then (half a second later) its anti-aliased
    # copy, the last message its client receives (a client's messages keep their order): the run ends
    # with the picture before that copy
    published = sorted({1e3 * r[3] for r in wire if r[3]})
    refined = len(published) > 1 and published[-1] - published[-2] > 400
    shown = distinct_pictures(pics, t_first - 1, float("inf"))
    if refined and len(shown) > 1:
        shown = shown[:-1]
    t_end = shown[-1]["t"] if shown else t_first
    loads = distinct_pictures(pics, t_first - 1, t_end)
    span = max((t_end - t_first) / 1e3, 1e-3)
    on_screen = [t for t in changes or () if t_first - 50 <= t <= t_end + 50]
    adds = _kernel_json(page, f"import json; print(json.dumps(_bh._bench_adds[{n_adds}:]))")
    kernel = _kernel_json(
        page,
        PLAYERS
        + f"_bi = _bp[{info['k']}]\n"
        + FRAME_REPORT.format(t0=t_click / 1e3, t1=t_end / 1e3 + 0.3),
    )
    sent = kernel["pictures"]
    return {
        "views_loading": sum(t_click <= 1e3 * t <= t_end for t in adds),
        "loads_per_s": (len(loads) - 1) / span if len(loads) > 1 else 0.0,
        "loads": len(loads),  # distinct pictures from the first after the click to the clip's end
        "changes_per_s": (
            None if changes is None else (len(on_screen) - 1) / span if len(on_screen) > 1 else 0.0
        ),
        "callback_ms": _median([f[2] for f in kernel["frames"]]),
        "update_ms": _median([1e3 * (f[1] - f[0]) for f in kernel["frames"]]),
        **{
            f"{piece}_ms": _median([p[f"{piece}_ms"] for p in sent])
            for piece in ("render", "readback", "encode", "publish")
        },
        "picture": (sent[-1]["size"], _median([p["bytes"] / 1e3 for p in sent])) if sent else None,
        # the moving pictures' size as a fraction of the view's (LiveImages._adapt; 0.5 before it)
        "ratio": _median([p.get("ratio", 0.5) for p in sent]),
        "cpu_by_process": procs,
        "frames": frames,
        "seconds": span,
        "end_on_screen_s": (t_end - t_click) / 1e3,  # click -> the clip's end shown
        "ends_at_end": bool(info["last"]) and info["end"] in info["last"].values(),
        "cpu_benchmark": (cpu_after[1] - cpu_before[1]) / t_cpu,
        "cpu_others": (cpu_after[0] - cpu_before[0] - cpu_after[1] + cpu_before[1]) / t_cpu,
        **_wire_figures(wire, frames),
    }


def run_notebook(browser, workdir, notebook, args):
    """Run All on one real notebook, visit its views, then play and drag (see the module's notes)."""
    root = Path(workdir) / notebook.removesuffix(".ipynb")
    root.mkdir(parents=True)
    shutil.copy(Path(args.notebooks_from or ROOT / "notebooks") / notebook, root / notebook)
    result = {"notebook": notebook, "load_before": os.getloadavg(), "plays": []}
    nodelay = args.kernel_websocket == "nodelay"
    with JupyterLab(root, comms=args.comms, nodelay=nodelay) as lab:
        page = browser.new_page(viewport={"width": 1280, "height": 1000})
        thumb = args.picture_hash == "thumb"
        page.add_init_script(
            INIT_SCRIPT.replace("const THUMB = false;", f"const THUMB = {str(thumb).lower()};")
        )
        try:
            open_notebook(page, lab, notebook)
            t0 = time.monotonic()
            run_all_cells(page, timeout=900)
            result["run_all_s"] = time.monotonic() - t0
            _kernel_json(page, WIRE)  # the count of pictures recorded so far
            _kernel_json(page, FRAMES)  # the count of players
            if not args.play_at_once:
                result["first_picture_ms"] = _visit_every_view(page)
            result["views_own_process"] = views_in_own_process(page)
            players = page.locator(".jp-OutputArea-output:has(iframe):has(.widget-play)")
            if players.count():
                output = players.first
            else:
                output = page.locator(".jp-OutputArea-output:has(iframe):has(.widget-slider)").first
            output.scroll_into_view_if_needed()
            view = output.locator("iframe").first
            frame = wait_until(lambda: view.element_handle().content_frame(), 60)
            wait_until(lambda: _has_picture(frame), 60, interval=0.1, what="the played view")
            if not args.play_at_once:
                wait_quiet(frame, 1.5, 30)
            if players.count():
                scale = {"full": 1.0, "half": 0.5, "off": None}[args.screen]
                screen = None if scale is None else ScreenChanges(page, view, scale=scale)
                try:
                    for _ in range(args.runs):
                        result["plays"].append(_one_play(page, output, frame, screen))
                        print(f"    {notebook}: {result['plays'][-1]}", flush=True)
                finally:
                    if screen is not None:
                        screen.close()
            n_wire = int(kernel_output(page, "print(len(_bh._bench_wire))"))
            result["drag_per_s"] = _drag(
                page, output, frame, args.flow_drag_seconds, args.drag_interval
            )
            wire = _wire(page, n_wire)
            result["drag_wire"] = _wire_figures(wire, len({(r[1], r[3]) for r in wire}))
            result["mouse_drags"] = []
            for _ in range(args.mouse_drags):
                wait_quiet(frame, 1.0, 30)
                result["mouse_drags"].append(
                    _pointer_drag(
                        page,
                        output,
                        frame,
                        args.flow_drag_seconds,
                        round_trips=args.round_trips,
                    )
                )
                print(f"    {notebook}: mouse drag {result['mouse_drags'][-1]}", flush=True)
        finally:
            page.close()
    result["load_after"] = os.getloadavg()
    return result


def report_notebooks(results, one_view=None):
    """A markdown table: one row per notebook, worst and median over its plays."""

    def worst_median(values, fmt="{:.1f}"):
        values = [v for v in values if v is not None]
        if not values:
            return "n/a"
        return f"{fmt.format(min(values))} / {fmt.format(statistics.median(values))}"

    def median(values, fmt):
        values = [v for v in values if v is not None]
        return fmt.format(statistics.median(values)) if values else "n/a"

    lines = [
        "| notebook (views shown / live views; in a process of their own) | plays "
        "| pictures loaded / s, worst / median | changes on screen / s, worst / median "
        "| frames drawn, median | click -> end on screen (s), median "
        "| last = clip's end | "
        "kB per frame to the played view / to the other views, median | worst publish -> sent (ms) | "
        "drag, keys: new pictures / s | drag, mouse: pictures received / s (new ones), worst / median "
        "| CPU cores, benchmark / others, median | load before / after |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in results:
        plays = r.get("plays", [])
        if "error" in r:
            lines.append(f"| {r['notebook']} | error: {r['error']} |" + " |" * 11)
            continue
        firsts = r.get("first_picture_ms", [])
        shown = sum(t is not None for t in firsts)
        lines.append(
            f"| {r['notebook'].removesuffix('.ipynb')} ({shown}/{len(firsts)}; "
            f"{r.get('views_own_process', 'n/a')} in own process) "
            f"| {len(plays)}, views loading during each: "
            f"{','.join(str(p['views_loading']) for p in plays)} "
            f"| {worst_median([p['loads_per_s'] for p in plays])} "
            f"| {worst_median([p['changes_per_s'] for p in plays])} "
            f"| {statistics.median([p['frames'] for p in plays]) if plays else 'n/a'} "
            f"| {median([p.get('end_on_screen_s') for p in plays], '{:.1f}')} "
            f"| {'yes' if plays and all(p['ends_at_end'] for p in plays) else ('n/a' if not plays else 'no')} "
            f"| {median([p['played_kb'] for p in plays], '{:.0f}')} / "
            f"{median([p['others_kb'] for p in plays], '{:.0f}')} "
            f"| {max((p['worst_delay_ms'] or 0 for p in plays), default=0):.0f} "
            f"| {r['drag_per_s']:.1f} "
            f"| {worst_median([d['pictures_per_s'] for d in r.get('mouse_drags', [])])} "
            f"({worst_median([d.get('new_per_s') for d in r.get('mouse_drags', [])])}) "
            f"| {median([p['cpu_benchmark'] for p in plays], '{:.2f}')} / "
            f"{median([p['cpu_others'] for p in plays], '{:.2f}')} "
            f"| {r['load_before'][0]:.1f} / {r['load_after'][0]:.1f} |"
        )
    lines += ["", *_report_costs(results)]
    if one_view is not None:
        lines.append("")
        lines.append(f"One view in a notebook of its own (--parts playback): {one_view}")
    return "\n".join(lines)


KINDS = ("kernel", "server", "browser", "gpu", "renderers", "utility", "driver")


def _report_costs(results):
    """Where the time goes while playing: per frame in the kernel, CPU cores per process (medians)."""

    def med(plays, key, fmt="{:.1f}"):
        value = _median([p.get(key) for p in plays])
        return "n/a" if value is None else fmt.format(value)

    lines = [
        "Per frame in the kernel (ms of wall time) and CPU cores per process while playing, medians over "
        "the plays:",
        "",
        "| notebook | callback (skinning) | whole update | render | read back | JPEG | publish "
        "| picture (pixels, kB) | ratio | " + " | ".join(f"CPU {k}" for k in KINDS) + " |",
        "|---|---|---|---|---|---|---|---|---|" + "---|" * len(KINDS),
    ]
    for r in results:
        plays = [p for p in r.get("plays", []) if "callback_ms" in p]
        if not plays:
            continue
        picture = next((p["picture"] for p in reversed(plays) if p.get("picture")), None)
        cores = [
            med([{"v": p["cpu_by_process"].get(k, 0.0)} for p in plays], "v", "{:.2f}")
            for k in KINDS
        ]
        lines.append(
            f"| {r['notebook'].removesuffix('.ipynb')} | {med(plays, 'callback_ms')} "
            f"| {med(plays, 'update_ms')} | {med(plays, 'render_ms')} | {med(plays, 'readback_ms')} "
            f"| {med(plays, 'encode_ms')} | {med(plays, 'publish_ms')} "
            f"| {'n/a' if picture is None else f'{picture[0][0]}x{picture[0][1]}, {picture[1]:.0f}'} "
            f"| {med(plays, 'ratio', '{:.2f}')} | " + " | ".join(cores) + " |"
        )
    return lines

"""What a class costs on a JupyterHub: CPU, memory and proxy traffic per student, measured on a real hub.

Run on demand as root (it creates system users), after `.ci/run` installed the hub's parts:

    PYTHONPATH=$PWD .venv/bin/python benchmarks/bench_hub.py --json benchmarks/_data/hub.json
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
* the capacity table for 30, 100 and 300 students, computed from the figures above (``--capacity`` reads
  them back from ``--json``).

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
        page.on("websocket", self._socket)

    def _socket(self, ws):
        if "/proxy/" in ws.url:
            ws.on(
                "framereceived",
                lambda payload: self.frames.append((time.monotonic(), len(payload))),
            )

    def between(self, start, end):
        sizes = [n for t, n in self.frames if start <= t <= end]
        pictures = [n for n in sizes if n >= PICTURE_BYTES]
        return {"frames": len(sizes), "pictures": len(pictures), "bytes": sum(sizes)}


def drag_together(pages, outputs, seconds, gap=0.03):
    """Every student's slider moved by key presses at once (round robin, ``gap`` s per round), back and forth."""
    for name in pages:
        outputs[name].locator(".widget-slider [role=slider]").first.focus()
    start = time.monotonic()
    k = 0
    while time.monotonic() - start < seconds:
        key = "ArrowRight" if (k // 40) % 2 == 0 else "ArrowLeft"
        for page in pages.values():
            page.keyboard.press(key)
        k += 1
        time.sleep(max(0.0, gap - 0.002 * len(pages)))
    return start, time.monotonic()


def hub_part(counts, seconds):
    """The ``hub`` part: per-student figures for each N in ``counts``, and the memory of every process."""
    import psutil
    from labdriver import chromium

    most = max(counts)
    tag = secrets.token_hex(3)
    names = [f"tpb{tag}{k}" for k in range(most)]
    root = Path(tempfile.mkdtemp(prefix="tpskin-hubbench-"))
    root.chmod(0o711)
    results = {"load_before": _load(), "drags": []}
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
                outputs = {n: o for n, (o, _) in hubtools.open_live_views(pages, hub).items()}
                procs, hub_proc, proxy = _processes(students, hub)
                time.sleep(3)
                for n in counts:
                    dragging = {name: pages[name] for name in names[:n]}
                    watched = [p for name in dragging for p in procs[name].values()] + [proxy]
                    cpu0 = {p.pid: _cpu(p) for p in watched}
                    busy0 = psutil.cpu_times()
                    start, end = drag_together(dragging, outputs, seconds)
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


def capacity(figures, classes=(30, 100, 300), interacting=1 / 3):
    """Cores, memory and proxy bandwidth for each class size, from the measured figures.

    Model: at any moment ``interacting`` of the students drag (at the pictures per second one dragging
    student got, N = 1); every student holds a kernel and a server in memory (PSS, the shared libraries
    counted once per share; the notebook's kernel when the ``notebook`` part ran, else the hub part's);
    the proxy's CPU scales with its bytes.
    """
    one = next(d for d in figures["hub"]["drags"] if d["students"] == 1)["each"][0]
    proxy_drag = next(d for d in figures["hub"]["drags"] if d["students"] == 1)
    cores_each = one["kernel_cores"] + one["server_cores"]
    proxy_core_per_mb = proxy_drag["proxy_cores"] / max(one["mb_per_s"], 1e-9)
    memory = figures["hub"]["memory"]
    server_mb = max(m["pss_mb"] for m in memory["server"])
    if figures.get("notebook"):
        kernel_mb = max(row[3] for row in figures["notebook"]["cells"])
        kernel_what = f"{figures['notebook']['notebook']} after Run All"
    else:
        kernel_mb = max(m["pss_mb"] for m in memory["kernel"])
        kernel_what = "the one-view notebook"
    rows = []
    for n in classes:
        active = n * interacting
        mb_s = active * one["mb_per_s"]
        rows.append(
            {
                "students": n,
                "dragging": round(active),
                "cores": active * cores_each + mb_s * proxy_core_per_mb,
                "memory_gb": (
                    n * (kernel_mb + server_mb)
                    + memory["hub"]["pss_mb"]
                    + memory["proxy"]["pss_mb"]
                )
                / 1024,
                "proxy_mb_s": mb_s,
                "proxy_cores": mb_s * proxy_core_per_mb,
            }
        )
    return {
        "assumptions": {
            "interacting": interacting,
            "cores_per_dragging_student": cores_each,
            "kernel_pss_mb": kernel_mb,
            "kernel": kernel_what,
            "server_pss_mb": server_mb,
            "mb_s_per_dragging_student": one["mb_per_s"],
            "proxy_cores_per_mb_s": proxy_core_per_mb,
        },
        "rows": rows,
    }


def capacity_markdown(table):
    a = table["assumptions"]
    lines = [
        f"Model: {a['interacting']:.0%} of the class dragging at once, {a['cores_per_dragging_student']:.2f} core each "
        f"(kernel + server), {a['mb_s_per_dragging_student']:.2f} MB/s each through the proxy "
        f"({a['proxy_cores_per_mb_s'] * 100:.1f} % of a core per MB/s); every student holds a kernel "
        f"({a['kernel']}, {a['kernel_pss_mb']:.0f} MB PSS) and a server ({a['server_pss_mb']:.0f} MB PSS).",
        "",
        "| students | dragging at once | cores | memory (GB) | proxy traffic (MB/s) | of which the proxy (cores) |",
        "|---|---|---|---|---|---|",
    ]
    for r in table["rows"]:
        lines.append(
            f"| {r['students']} | {r['dragging']} | {r['cores']:.0f} | {r['memory_gb']:.0f} | "
            f"{r['proxy_mb_s']:.0f} | {r['proxy_cores']:.2f} |"
        )
    return "\n".join(lines)


def report(figures):
    if "hub" in figures:
        hub = figures["hub"]
        print(f"\n## hub (load average before: {hub['load_before']})\n")
        print(
            "| students dragging | pictures/s each | bytes/picture | MB/s each | kernel CPU ms/picture | "
            "kernel cores | server cores | proxy cores | other processes (cores) | load |"
        )
        print("|---|---|---|---|---|---|---|---|---|---|")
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
                f"| {d['students']} | {spread('pictures_per_s', '{:.1f}')} | {spread('bytes_per_picture', '{:.0f}')} | "
                f"{spread('mb_per_s', '{:.2f}')} | {spread('kernel_cpu_ms_per_picture', '{:.0f}')} | "
                f"{spread('kernel_cores', '{:.2f}')} | {spread('server_cores', '{:.2f}')} | {d['proxy_cores']:.3f} | "
                f"{d['others_cores']:.2f} | {d['load']} |"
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
    if "hub" in figures:
        print("\n## capacity\n")
        print(capacity_markdown(capacity(figures)))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--parts", nargs="+", default=["hub", "imports", "notebook"])
    parser.add_argument("--students", nargs="+", type=int, default=[1, 2, 4])
    parser.add_argument("--seconds", type=float, default=8.0, help="each drag's length")
    parser.add_argument("--json", type=Path, help="write the figures there")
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
    figures = {"cores": os.cpu_count(), "date": time.strftime("%Y-%m-%d %H:%M")}
    if "imports" in args.parts:
        figures["imports"] = imports_part()
    if "notebook" in args.parts:
        figures["notebook"] = notebook_part()
    if "hub" in args.parts:
        figures["hub"] = hub_part(args.students, args.seconds)
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(figures, indent=1))
    print(textwrap.dedent(f"bench_hub: {figures['date']}, {figures['cores']} cores"))
    report(figures)


if __name__ == "__main__":
    main()

"""Benchmark: read a ~1M-triangle OFF file, then compute area-weighted vertex normals.

Run on demand (it is not a test and never gates CI)::

    .venv/bin/python benchmarks/bench_off_normals.py            # 5 rounds
    .venv/bin/python benchmarks/bench_off_normals.py --repeat 9 --size 0.25
    .venv/bin/python benchmarks/bench_off_normals.py --before f9f5cc4   # and that commit's tpskin

It writes a finely divided torus (about 500 000 vertices and 1 000 000 triangles) into
``benchmarks/_data/`` (git-ignored) twice: once as `tpskin.write_off` writes it (every float in its
shortest round-trip form, up to 17 significant digits) and once with 6 decimals, as most exporters
write. It then times, round by round so that a busy machine slows every contender alike
(the order rotates from round to round),

- reading: ``tpskin.read_off``, libigl's ``igl.read_triangle_mesh``, ``meshio.read`` and
  ``trimesh.load(..., process=False)``;
- area-weighted vertex normals: ``tpskin.vertex_normals(v, f, weighting="area")``,
  ``igl.per_vertex_normals(v, f, igl.PER_VERTEX_NORMALS_WEIGHTING_TYPE_AREA)``, trimesh's
  ``geometry.mean_vertex_normals`` given area-weighted face normals, and trimesh's own
  ``Trimesh.vertex_normals`` (angle-weighted, built on a fresh ``Trimesh``),

and prints the median and the best times with their ratios to libigl (on a shared machine the
best time is the steadier of the two). A missing library gives a row saying
"not available". Every reader's arrays are compared with tpskin's before anything is timed.

``--before REV`` adds the rows ``tpskin.read_off, before REV`` and ``tpskin.vertex_normals, before
REV``: that commit's ``tpskin/`` (``git archive``) runs in a worker process of its own, in the same
rounds as the others (the parent asks, the worker times its own call and sends the seconds back, so
the pipe is not timed), and its arrays are compared with the current tpskin's first.
"""

from __future__ import annotations

import argparse
import gc
import hashlib
import io
import pickle
import statistics
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

import numpy as np

import tpskin

DATA = Path(__file__).resolve().parent / "_data"


def make_files(size):
    """Write (or reuse) the two test files; return {label: path}."""
    n_around, n_tube = max(3, round(1000 * size**0.5)), max(3, round(500 * size**0.5))
    mesh = tpskin.assets.torus(n_around, n_tube)  # 2 * n_around * n_tube triangles
    DATA.mkdir(exist_ok=True)
    files = {}
    exact = DATA / f"torus_{n_around}x{n_tube}_repr.off"
    if not exact.exists():
        tpskin.write_off(exact, mesh, comment="tpskin benchmark: a torus, floats as repr")
    files["17 digits (write_off)"] = exact
    short = DATA / f"torus_{n_around}x{n_tube}_6f.off"
    if not short.exists():
        with open(short, "w", encoding="ascii", newline="\n") as out:
            out.write(f"OFF\n{mesh.n_vertices} {mesh.n_faces} 0\n")
            np.savetxt(out, mesh.vertices, fmt="%.6f")
            np.savetxt(out, np.column_stack([np.full(mesh.n_faces, 3), mesh.faces]), fmt="%d")
    files["6 decimals (%.6f)"] = short
    return files


def optional(name):
    try:
        return __import__(name)
    except ImportError:
        return None


def readers(igl, meshio, trimesh):
    """name -> function(path) -> (vertices, faces), or None when the library is missing."""
    return {
        "tpskin.read_off": lambda p: (lambda m: (m.vertices, m.faces))(tpskin.read_off(p)),
        "igl.read_triangle_mesh": igl and (lambda p: igl.read_triangle_mesh(str(p))),
        "meshio.read": meshio
        and (lambda p: (lambda m: (m.points, m.cells_dict["triangle"]))(meshio.read(str(p)))),
        "trimesh.load": trimesh
        and (lambda p: (lambda m: (m.vertices, m.faces))(trimesh.load(str(p), process=False))),
    }


def normal_functions(igl, trimesh):
    """name -> function(vertices, faces) -> normals, or None when not available."""
    vertex_normals = getattr(tpskin, "vertex_normals", None)

    def trimesh_area(v, f):
        face_normals = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
        return trimesh.geometry.mean_vertex_normals(len(v), f, face_normals)

    return {
        'tpskin.vertex_normals(weighting="area")': vertex_normals
        and (lambda v, f: vertex_normals(v, f, weighting="area")),
        "igl.per_vertex_normals(AREA)": igl
        and (lambda v, f: igl.per_vertex_normals(v, f, igl.PER_VERTEX_NORMALS_WEIGHTING_TYPE_AREA)),
        "trimesh mean_vertex_normals(area-weighted)": trimesh and trimesh_area,
        "trimesh Trimesh.vertex_normals (angle)": trimesh
        and (lambda v, f: trimesh.Trimesh(v, f, process=False).vertex_normals),
    }


def _digest(*arrays):
    """A hash of the arrays' dtypes, shapes and bytes: equal arrays, equal digests."""
    h = hashlib.sha256()
    for a in arrays:
        a = np.ascontiguousarray(a)
        h.update(f"{a.dtype}{a.shape}".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def _serve():
    """The worker of ``--before``: read pickled requests on stdin, answer on stdout.

    ``("read", path)`` -> ``(seconds, digest of the mesh's arrays)``; ``("load", path)`` keeps that
    mesh for ``("normals",)`` -> ``(seconds, normals)``. Each call is timed here, alone.
    """
    import tpskin as before

    requests, answers = sys.stdin.buffer, sys.stdout.buffer
    mesh = None
    while True:
        try:
            request = pickle.load(requests)
        except EOFError:
            return
        gc.collect()
        start = time.perf_counter()
        if request[0] == "read":
            result = before.read_off(request[1])
            answer = (time.perf_counter() - start, _digest(result.vertices, result.faces))
        elif request[0] == "load":
            mesh = before.read_off(request[1])
            answer = (0.0, None)
        else:
            normals = before.vertex_normals(mesh.vertices, mesh.faces, weighting="area")
            answer = (time.perf_counter() - start, normals)
        pickle.dump(answer, answers)
        answers.flush()


class Before:
    """That revision's tpskin in a worker process (``git archive`` of its ``tpskin/``)."""

    def __init__(self, revision):
        root = Path(__file__).resolve().parent.parent
        commit = subprocess.run(
            ["git", "-C", str(root), "rev-parse", "--short", f"{revision}^{{commit}}"],
            check=True,
            capture_output=True,
            text=True,
        ).stdout.strip()
        archive = subprocess.run(
            ["git", "-C", str(root), "archive", commit, "tpskin"], check=True, capture_output=True
        ).stdout
        self.commit = commit
        self._folder = tempfile.TemporaryDirectory(prefix=f"tpskin-before-{commit}-")
        with tarfile.open(fileobj=io.BytesIO(archive)) as tar:
            tar.extractall(self._folder.name, filter="data")
        code = f"import sys; sys.path.insert(0, {self._folder.name!r}); "
        code += f"sys.path.insert(1, {str(Path(__file__).parent)!r}); "
        code += "import bench_off_normals as b; b._serve()"
        self._worker = subprocess.Popen(
            [sys.executable, "-c", code], stdin=subprocess.PIPE, stdout=subprocess.PIPE
        )
        self.seconds = 0.0

    def ask(self, *request):
        pickle.dump(request, self._worker.stdin)
        self._worker.stdin.flush()
        self.seconds, result = pickle.load(self._worker.stdout)
        return result

    def close(self):
        self._worker.stdin.close()
        self._worker.wait()
        self._folder.cleanup()


def time_rounds(functions, arguments, repeat):
    """Median wall-clock seconds of each available function after one warm-up call.

    Every round calls each function once, starting one further down the list each time, so that
    neither a busy machine nor the memory left behind by the previous contender favours anyone.
    """
    names = [name for name, fn in functions.items() if fn is not None]
    times = {name: [] for name in names}
    for name in names:
        functions[name](*arguments)
    for round_ in range(repeat):
        for name in names[round_ % len(names) :] + names[: round_ % len(names)]:
            gc.collect()
            start = time.perf_counter()
            functions[name](*arguments)
            seconds = time.perf_counter() - start
            # a worker's call is timed where it runs, without the pipe
            worker = getattr(functions[name], "worker", None)
            times[name].append(worker.seconds if worker else seconds)
    return {name: (statistics.median(t), min(t)) for name, t in times.items()}


def table(title, functions, timings, reference, notes):
    """Print median and best times, each with its ratio to libigl's."""
    base = timings.get(reference)
    print(f"\n{title}")
    print(f"  {'':44s} {'median':>9s} {'vs libigl':>9s} {'best':>9s} {'vs libigl':>9s}")
    for name, fn in functions.items():
        if fn is None or name not in timings:
            print(f"  {name:44s} {'not available':>19s}")
            continue
        cells = []
        for i in (0, 1):
            ratio = f"{timings[name][i] / base[i]:8.2f}x" if base else "      n/a"
            cells.append(f"{timings[name][i] * 1e3:6.0f} ms {ratio}")
        note = f"   {notes[name]}" if notes.get(name) else ""
        print(f"  {name:44s} {cells[0]} {cells[1]}{note}")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=5, help="timed rounds (default 5)")
    parser.add_argument("--size", type=float, default=1.0, help="millions of triangles (1.0)")
    parser.add_argument("--before", metavar="REV", help="also time that commit's tpskin")
    args = parser.parse_args(argv)
    igl, meshio, trimesh = optional("igl"), optional("meshio"), optional("trimesh")
    before = Before(args.before) if args.before else None
    try:
        run(args, igl, meshio, trimesh, before)
    finally:
        if before:
            before.close()


def _asking(before, *request):
    """A function that asks the worker; the worker's own timing is read from it."""

    def ask(*_):
        return before.ask(*request)

    ask.worker = before
    return ask


def run(args, igl, meshio, trimesh, before):
    """Time the readers on each file, then the normals."""
    print(f"tpskin from {Path(tpskin.__file__).parent}", end="")
    print(f"; before: {before.commit} in a worker process" if before else "")
    files = make_files(args.size)
    read = readers(igl, meshio, trimesh)
    mesh = None
    for label, path in files.items():
        mesh = tpskin.read_off(path)
        if before:
            read[f"tpskin.read_off, before {before.commit}"] = _asking(before, "read", str(path))
        notes = {}
        for name, fn in read.items():  # check before timing: every reader gives tpskin's arrays
            if fn is not None and name.startswith("tpskin.read_off, before"):
                same = fn() == _digest(mesh.vertices, mesh.faces)
                notes[name] = "" if same else "(arrays differ from tpskin's!)"
            elif fn is not None and name != "tpskin.read_off":
                vertices, faces = fn(path)
                same = np.array_equal(vertices, mesh.vertices) and np.array_equal(faces, mesh.faces)
                notes[name] = "" if same else "(arrays differ from tpskin's!)"
        timings = time_rounds(read, (path,), args.repeat)
        size_mb = path.stat().st_size / 1e6
        title = (
            f"Reading {path.name}: {mesh.n_vertices} vertices, {mesh.n_faces} triangles, "
            f"{size_mb:.0f} MB, floats with {label} ({args.repeat} rounds)"
        )
        table(title, read, timings, "igl.read_triangle_mesh", notes)

    v, f = mesh.vertices, mesh.faces
    normals = normal_functions(igl, trimesh)
    if before:
        before.ask("load", str(path))
        normals[f"tpskin.vertex_normals, before {before.commit}"] = _asking(before, "normals")
    notes = {}
    reference = normals["igl.per_vertex_normals(AREA)"]
    expected = reference(v, f) if reference else None
    for name, fn in normals.items():
        if fn is not None and expected is not None:
            error = float(np.abs(fn(v, f) - expected).max())
            notes[name] = f"max |difference| to libigl {error:.1e}"
    timings = time_rounds(normals, (v, f), args.repeat)
    title = f"Area-weighted vertex normals, {mesh.n_faces} triangles ({args.repeat} rounds)"
    table(title, normals, timings, "igl.per_vertex_normals(AREA)", notes)
    if normals['tpskin.vertex_normals(weighting="area")'] is None:
        print("\n  tpskin.vertex_normals is not available yet (tpskin/normals.py).")


if __name__ == "__main__":
    main()

"""Skinning frame times: tpskin's compiled kernels, its numpy reference, libigl, the memory bound.

Run on demand (not a test; it never gates CI)::

    env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE .venv/bin/python benchmarks/bench_skinning.py

Options: ``--sizes 100000 1000000``, ``--bones 2 20``, ``--indices int64 int32``, ``--repeats 7``,
``--quick`` (10k and 100k vertices, 3 repeats), ``--before REV`` (also time the kernels of
``tpskin/_fast/skinning.py`` as of git revision ``REV``, in the same rounds: see below),
``--paired N`` (with ``--before``: only N alternating calls of both kernels, and the median of
the paired ratios),
``--no-blends`` (skip the last table), ``--blends`` (only the last table: LBS, DQS and
``exponential_map_skinning``, numpy only, on the kit's character, 6 326 vertices, then on tubes
of ``--sizes`` vertices). See ``benchmarks/README.md`` for the accounting and the last results.
Without ``--before`` the script only uses tpskin's public API, so it also times an older checkout
(``PYTHONPATH=/path/to/checkout``) against the same bound.

One *frame* is one call that turns bind-pose vertices into deformed ones for a new set of bone
transforms, with 4 influences per vertex:

* ``tpskin numba``: ``linear_blend_skinning`` / ``dual_quaternion_skinning`` with
  ``kernels="numba"`` on the sparse ``(bone_indices, bone_weights)`` layout, input checks
  included (they are part of every call); the indices as numpy makes them (int64) or as glTF
  stores them (int32, ``--indices``), float64 weights;
* ``tpskin numba, 1 thread``: the same with ``numba.set_num_threads(1)`` (meshes below
  ``tpskin._fast.skinning.PARALLEL_MIN_VERTICES`` always run on one thread);
* ``tpskin numba, dense W``: the same with dense ``(n_vertices, n_bones)`` weights, converted to the
  sparse layout on every call;
* ``tpskin numpy``: the readable reference, ``kernels="numpy"``, sparse layout;
* ``libigl``: ``M = igl.lbs_matrix(V, W)`` once (not timed), then per frame only ``M @ T`` with
  ``T`` the stacked transposed 3x4 matrices (LBS only: libigl's Python bindings have no DQS);
* ``before REV`` (with ``--before REV``): the same call as ``tpskin numba``, with the module
  ``tpskin/_fast/skinning.py`` of revision ``REV`` (read with ``git show``, imported beside the
  current one) in place of the current kernels for the call; ``before REV, 1 thread`` likewise;
* ``copy, all cores``: a parallel copy moving as many bytes as the frame (read + write), timed in
  the same rounds: what a pure memory pass achieves on the machine as busy as it is;
* ``memory bound``: the bytes a frame must move, counted from the arrays the caller passes (vertices,
  indices, weights read, positions written: 112 B per vertex with int64 indices and 4 influences,
  96 B with int32), divided by the copy bandwidth with all cores (best of 10 copies of
  256 MiB on all threads with ``np.copyto``, read + write bytes; the one-thread figure if a busy
  core makes it higher) measured in this run.

Every method runs once untimed (JIT loading, page faults), then the methods take turns for
``--repeats`` rounds (a fast method is called several times per round, about 50 ms of it), so
that a busy machine slows them all alike; after each libigl call the run rests 0.3 s, untimed, until
OpenBLAS's threads stop spinning. The table shows the median and the best frame time, and
the median's (and the best's) ratio to the memory bound, the median's ratio to the bound of the
all-core copy alone (``x all-core``: the brief's "physical limit" for a kernel that runs on all
cores; on a machine where one thread copies faster than all of them, ``x bound`` is the stricter),
and the median CPU time of the process per call (all threads: the work a frame costs, whatever
share of the cores the run gets).
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import platform
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from functools import partial
from importlib.metadata import version
from pathlib import Path

import igl
import numba
import numpy as np

import tpskin
import tpskin._fast.skinning
from tpskin.skinning import (
    dual_quaternion_skinning,
    exponential_map_skinning,
    linear_blend_skinning,
)

INDEX_DTYPES = {"int64": np.int64, "int32": np.int32}

K = 4  # influences per vertex
# OpenBLAS's worker threads keep spinning for a while after a call: without a rest the method
# timed next would share the second core with them
USES_BLAS = {"libigl M @ T"}
BLAS_REST = 0.3  # s


def make_rig(n_vertices, n_bones, rng):
    """A tube along x cut into ``n_bones`` bones of length 1, bent at every joint; 4 weights each.

    The vertices are ordered along the tube (as a real mesh is, roughly) and weighted by inverse
    squared distance to the 4 nearest bone centres. Returns vertices, the sparse pair, the dense
    weights and rigid transforms ``T_i(t) T_i(0)^-1`` of a bent pose.
    """
    x = np.sort(rng.random(n_vertices)) * n_bones
    angle = rng.random(n_vertices) * 2 * np.pi
    radius = 0.2 * (1 + 0.1 * rng.random(n_vertices))
    vertices = np.stack([x, radius * np.cos(angle), radius * np.sin(angle)], axis=1)

    centres = np.arange(n_bones) + 0.5
    nearest = np.clip(np.floor(x).astype(np.int64) - 1, 0, max(n_bones - K, 0))
    idx = nearest[:, None] + np.arange(K)
    valid = idx < n_bones  # fewer bones than influences: the extra slots are padding
    idx = np.where(valid, idx, 0)
    w = np.where(valid, 1.0 / ((x[:, None] - centres[idx]) ** 2 + 0.05), 0.0)
    w /= w.sum(axis=1, keepdims=True)
    dense = tpskin.to_dense((idx, w), n_bones)

    # forward kinematics of a chain bent by 25 degrees at every joint about a random axis
    names = [f"bone{i}" for i in range(n_bones)]
    joints = np.zeros((n_bones, 3))
    joints[:, 0] = np.arange(n_bones)
    skeleton = tpskin.Skeleton.from_joints(
        names, np.arange(n_bones) - 1, joints, tips={names[-1]: [n_bones, 0.0, 0.0]}
    )
    bend = np.radians(25.0)
    rotations = np.stack([tpskin.rotation_matrix(a, bend) for a in rng.normal(size=(n_bones, 3))])
    transforms = skeleton.skinning_transforms(rotations)
    return vertices, (idx, w), dense, transforms


class ParallelCopy:
    """``np.copyto(target, source)`` split into one slice per thread (numpy releases the GIL).

    ``memcpy`` on every core: the fastest way this machine moves memory (a numba ``prange`` loop
    copying element by element was slower here).
    """

    def __init__(self, source, target, threads):
        self.pool = ThreadPoolExecutor(threads) if threads > 1 else None
        edges = np.linspace(0, len(source), threads + 1).astype(int)
        self.slices = [slice(a, b) for a, b in zip(edges[:-1], edges[1:], strict=True)]
        self.source, self.target = source, target

    def _copy(self, part):
        np.copyto(self.target[part], self.source[part])

    def __call__(self):
        if self.pool is None:
            return self._copy(self.slices[0])
        list(self.pool.map(self._copy, self.slices))


def copy_bandwidth(n_bytes=256 * 2**20, repeats=10, *, threads):
    """Best copy rate in bytes per second on ``threads`` threads, counting bytes read plus written."""
    src = np.ones(n_bytes // 8)
    dst = np.zeros_like(src)
    copy = ParallelCopy(src, dst, threads)
    copy()
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        copy()
        best = min(best, time.perf_counter() - t0)
    return 2 * src.nbytes / best


def frame_bytes(vertices, bone_indices, bone_weights):
    """Bytes one frame must move: the caller's vertices, indices and weights read, positions written."""
    return vertices.nbytes + bone_indices.nbytes + bone_weights.nbytes + vertices.size * 8


def one_thread(f):
    """``f`` with numba limited to one thread: the kernels' parallel speed-up, by difference."""

    def run():
        before = numba.get_num_threads()
        numba.set_num_threads(1)
        try:
            return f()
        finally:
            numba.set_num_threads(before)

    return run


def previous_kernels(revision):
    """``(label, module)``: ``tpskin/_fast/skinning.py`` as of git ``revision``, imported as
    ``tpskin._fast._skinning_<commit>`` (its relative imports find the current tpskin).

    The source goes to a folder of the temporary directory named after the commit and is rewritten
    only if it changed, so numba's on-disk cache compiles it once.
    """
    root = Path(__file__).resolve().parent.parent

    def git(*args):
        return subprocess.run(
            ["git", "-C", str(root), *args], check=True, capture_output=True, text=True
        ).stdout

    commit = git("rev-parse", "--short", f"{revision}^{{commit}}").strip()
    source = git("show", f"{commit}:tpskin/_fast/skinning.py")
    path = Path(tempfile.gettempdir()) / "tpskin-bench-skinning" / commit / "skinning.py"
    path.parent.mkdir(parents=True, exist_ok=True)
    if not path.exists() or path.read_text() != source:
        path.write_text(source)
    name = f"tpskin._fast._skinning_{commit}"
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return f"before {commit}", module


def with_kernels(module, f):
    """``f`` with ``module`` in place of ``tpskin._fast.skinning`` (where the dispatch finds it)."""
    package = sys.modules["tpskin._fast"]

    def run():
        current = package.skinning
        package.skinning = module
        try:
            return f()
        finally:
            package.skinning = current

    return run


def run_case(n_vertices, n_bones, index_dtype, repeats, rng, bandwidth, threads, before=None):
    vertices, (idx, w), dense, transforms = make_rig(n_vertices, n_bones, rng)
    idx = idx.astype(index_dtype)
    sparse = (idx, w)
    full = index_dtype == np.int64  # the other methods do not depend on the indices' dtype
    n_bytes = frame_bytes(vertices, idx, w)
    source = np.ones(n_bytes // 16)  # a copy of n_bytes / 2 moves n_bytes
    target = np.zeros_like(source)

    methods = {}
    for label, skin in (("LBS", linear_blend_skinning), ("DQS", dual_quaternion_skinning)):
        compiled = partial(skin, vertices, sparse, transforms, kernels="numba")
        methods[label] = {
            "tpskin numba": compiled,
            "tpskin numba, 1 thread": one_thread(compiled),
        }
        if before is not None:
            name, module = before
            methods[label][name] = with_kernels(module, compiled)
            methods[label][f"{name}, 1 thread"] = with_kernels(module, one_thread(compiled))
        if full:
            methods[label]["tpskin numba, dense W"] = partial(
                skin, vertices, dense, transforms, kernels="numba"
            )
            methods[label]["tpskin numpy"] = partial(
                skin, vertices, sparse, transforms, kernels="numpy"
            )
    if full:
        M = igl.lbs_matrix(vertices, dense)  # once per mesh: not part of a frame
        T = np.ascontiguousarray(transforms[:, :3, :].transpose(0, 2, 1).reshape(-1, 3))
        methods["LBS"]["libigl M @ T"] = lambda: M @ T
    methods["copy"] = {"copy, all cores": ParallelCopy(source, target, threads)}
    # the methods must agree before their times mean anything
    lbs = linear_blend_skinning(vertices, sparse, transforms, kernels="numpy")
    for name, f in methods["LBS"].items():
        np.testing.assert_allclose(f(), lbs, atol=1e-9, err_msg=name)
    dqs = dual_quaternion_skinning(vertices, sparse, transforms, kernels="numpy")
    for name, f in methods["DQS"].items():
        np.testing.assert_allclose(f(), dqs, atol=1e-9, err_msg=name)

    # calls per round: about 50 ms of each method, so that the fast ones get more samples
    calls = {}
    for skin, group in methods.items():
        for name, f in group.items():
            t0 = time.perf_counter()
            f()
            calls[skin, name] = int(np.clip(0.05 / (time.perf_counter() - t0), 1, 20))
    times = {key: [] for key in calls}
    cpu = {key: [] for key in calls}  # the process's CPU time, all threads: the work itself
    for _ in range(repeats):
        for skin, group in methods.items():
            for name, f in group.items():
                for _ in range(calls[skin, name]):
                    c0, t0 = time.process_time(), time.perf_counter()
                    f()
                    times[skin, name].append(time.perf_counter() - t0)
                    cpu[skin, name].append(time.process_time() - c0)
                if name in USES_BLAS:
                    time.sleep(BLAS_REST)
    bound = n_bytes / bandwidth
    rows = []
    for skin in ("LBS", "DQS"):
        for group, name in [*((skin, name) for name in methods[skin]), ("copy", "copy, all cores")]:
            median, best = np.median(times[group, name]), np.min(times[group, name])
            work = 1e3 * np.median(cpu[group, name])
            rows.append((skin, name, 1e3 * median, 1e3 * best, median / bound, best / bound, work))
        rows.append((skin, "memory bound", 1e3 * bound, 1e3 * bound, 1.0, 1.0, np.nan))
    return n_bytes, rows


# ------------------------------------------------------------------ LBS, DQS, exponential map


def blend_rows(label, vertices, weights, transforms, repeats):
    """Median and best frame time of the three blends on one rig (tpskin's default dispatch)."""
    methods = {
        "LBS": partial(linear_blend_skinning, vertices, weights, transforms),
        "DQS": partial(dual_quaternion_skinning, vertices, weights, transforms),
        "LBS numpy": partial(linear_blend_skinning, vertices, weights, transforms, kernels="numpy"),
        "DQS numpy": partial(
            dual_quaternion_skinning, vertices, weights, transforms, kernels="numpy"
        ),
        "exponential map": partial(exponential_map_skinning, vertices, weights, transforms),
    }
    calls = {}
    for name, f in methods.items():
        t0 = time.perf_counter()
        f()
        calls[name] = int(np.clip(0.05 / (time.perf_counter() - t0), 1, 20))
    times = {name: [] for name in methods}
    for _ in range(repeats):  # the methods take turns, so that a busy machine slows them alike
        for name, f in methods.items():
            for _ in range(calls[name]):
                t0 = time.perf_counter()
                f()
                times[name].append(time.perf_counter() - t0)
    lbs = np.median(times["LBS numpy"])
    for name in methods:
        median, best = np.median(times[name]), np.min(times[name])
        print(
            f"{label:<26}{len(vertices):>9}  {name:<16}{1e3 * median:>10.2f}{1e3 * best:>9.2f}"
            f"{median / lbs:>12.1f}"
        )
    print()


def compare_blends(sizes, repeats):
    """The three blends at the character's size (its mesh, weights and a frame of a clip), then on
    `make_rig` tubes of ``sizes`` vertices with 20 bones."""
    print(
        "\nLBS, DQS and the exponential map, one frame each (default kernels: numpy below "
        "50 000 vertices, numba above when installed; 'numpy': the readable reference)"
    )
    header = (
        f"{'rig':<26}{'n_vertices':>9}  {'method':<16}{'median ms':>10}{'best ms':>9}"
        f"{'x LBS numpy':>12}"
    )
    print(header)
    print("-" * len(header))
    body = tpskin.assets.character()
    transforms = body.skinning_transforms(0.6, "elbow_bend")
    # body.weights: the (bone_indices, bone_weights) pair, 4 influences
    blend_rows("character (elbow_bend)", body.mesh.vertices, body.weights, transforms, repeats)
    rng = np.random.default_rng(1)
    for n_vertices in sizes:
        vertices, sparse, _, transforms = make_rig(n_vertices, 20, rng)
        blend_rows("tube, 20 bones", vertices, sparse, transforms, repeats)


def parse_arguments():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[100_000, 1_000_000])
    parser.add_argument("--bones", type=int, nargs="+", default=[2, 20])
    parser.add_argument("--indices", nargs="+", choices=INDEX_DTYPES, default=["int64", "int32"])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--quick", action="store_true", help="10k and 100k vertices, 3 repeats")
    parser.add_argument(
        "--blends",
        action="store_true",
        help="only the table of LBS, DQS and the exponential map (the character, then --sizes)",
    )
    parser.add_argument(
        "--no-blends", action="store_true", help="skip the last table (LBS, DQS, exponential map)"
    )
    parser.add_argument(
        "--before",
        metavar="REV",
        help="also time tpskin/_fast/skinning.py as of git revision REV, in the same rounds",
    )
    parser.add_argument(
        "--paired",
        type=int,
        metavar="N",
        help="with --before: only alternate N calls of the current and the REV kernels, call by "
        "call, and print each one's median and the median of the paired ratios",
    )
    args = parser.parse_args()
    if args.paired and not args.before:
        parser.error("--paired needs --before REV")
    if args.quick:
        args.sizes, args.repeats = [10_000, 100_000], 3
    return args


def warm_up(indices, before, rng):
    """Load (and if needed compile) the kernels before any timing, for every index dtype."""
    tiny = make_rig(10, 2, rng)
    for module in [tpskin._fast.skinning] + ([before[1]] if before else []):
        for index_dtype in indices:
            sparse = (tiny[1][0].astype(INDEX_DTYPES[index_dtype]), tiny[1][1])
            for skin in (linear_blend_skinning, dual_quaternion_skinning):
                with_kernels(module, partial(skin, tiny[0], sparse, tiny[3], kernels="numba"))()
        for skin in (linear_blend_skinning, dual_quaternion_skinning):
            with_kernels(module, partial(skin, tiny[0], tiny[2], tiny[3], kernels="numba"))()


def paired(sizes, n_bones, indices, before, n_pairs, rng):
    """Alternate the current kernels and ``before``'s, call by call, ``n_pairs`` times.

    Each pair runs within milliseconds, so the machine's changes of speed (these cores' compute
    varies by up to 2x within an hour) reach both calls alike: the median of the paired ratios
    (before / now, above 1 when the current kernel is faster) is steadier than two medians.
    """
    name, module = before
    print(f"\npaired calls, {n_pairs} pairs: now / {name} (median ms, paired ratio before / now)")
    for n_vertices in sizes:
        vertices, (idx, w), _, transforms = make_rig(n_vertices, n_bones, rng)
        for index_dtype in indices:
            sparse = (idx.astype(INDEX_DTYPES[index_dtype]), w)
            for label, skin in (("LBS", linear_blend_skinning), ("DQS", dual_quaternion_skinning)):
                now = partial(skin, vertices, sparse, transforms, kernels="numba")
                then = with_kernels(module, now)
                np.testing.assert_allclose(now(), then(), atol=1e-12)
                times = np.empty((n_pairs, 2))
                for i in range(n_pairs):
                    for j, f in enumerate((now, then)):
                        t0 = time.perf_counter()
                        f()
                        times[i, j] = time.perf_counter() - t0
                ratio = np.median(times[:, 1] / times[:, 0])
                print(
                    f"{label:<5}{n_vertices:>11}{n_bones:>6}{index_dtype:>7}  "
                    f"now {1e3 * np.median(times[:, 0]):7.2f}  {name} "
                    f"{1e3 * np.median(times[:, 1]):7.2f}  ratio {ratio:5.3f}"
                )


def main():
    args = parse_arguments()
    before = previous_kernels(args.before) if args.before else None
    rng = np.random.default_rng(0)
    warm_up(args.indices, before, rng)
    print(
        f"tpskin from {os.path.dirname(tpskin.__file__)}\n"
        f"python {platform.python_version()}, numpy {np.__version__}, numba {numba.__version__} "
        f"({numba.config.NUMBA_NUM_THREADS} threads, {numba.threading_layer()} layer), "
        f"libigl {version('libigl')}, "
        f"{os.cpu_count()} cores"
    )
    for var in (
        "OPENBLAS_CORETYPE",
        "OPENBLAS_L2_SIZE",
        "OPENBLAS_NUM_THREADS",
        "NUMBA_NUM_THREADS",
    ):
        print(f"  {var}={os.environ.get(var, '(unset)')}")
    print(f"  load average at start: {os.getloadavg()[0]:.2f}")
    if args.paired:
        paired(args.sizes, args.bones[-1], args.indices, before, args.paired, rng)
        print(f"load average at end: {os.getloadavg()[0]:.2f}")
        return
    if args.blends:
        compare_blends(args.sizes, args.repeats)
        print(f"load average at end: {os.getloadavg()[0]:.2f}")
        return

    threads = numba.get_num_threads()
    one = copy_bandwidth(threads=1)
    every = copy_bandwidth(threads=threads)
    bandwidth = max(one, every)  # a busy core can make two threads slower than one
    print(
        f"copy bandwidth (np.copyto of 256 MiB, best of 10, read + write bytes): "
        f"{threads} threads {every / 1e9:.1f} GB/s, 1 thread {one / 1e9:.1f} GB/s"
    )
    print(
        "memory bound per frame: the bytes of the caller's vertices, indices and weights read and "
        f"the positions written (int64 indices: 112 B per vertex) / {bandwidth / 1e9:.1f} GB/s\n"
    )
    header = (
        f"{'skin':<5}{'n_vertices':>11}{'bones':>6}{'index':>7}  {'method':<24}{'median ms':>10}"
        f"{'best ms':>9}{'x bound':>9}{'best x':>8}{'x all-core':>11}{'CPU ms':>8}"
    )
    print(header)
    print("-" * len(header))
    for n_vertices in args.sizes:
        for n_bones in args.bones:
            for index_dtype in args.indices:
                n_bytes, rows = run_case(
                    n_vertices,
                    n_bones,
                    INDEX_DTYPES[index_dtype],
                    args.repeats,
                    rng,
                    bandwidth,
                    threads,
                    before,
                )
                for skin, name, ms, best, ratio, best_ratio, work in rows:
                    all_core = ratio * every / bandwidth  # the median over the all-core bound
                    print(
                        f"{skin:<5}{n_vertices:>11}{n_bones:>6}{index_dtype:>7}  {name:<24}"
                        f"{ms:>10.2f}{best:>9.2f}{ratio:>9.1f}{best_ratio:>8.1f}{all_core:>11.1f}"
                        f"{work:>8.1f}"
                    )
                print(f"  ({n_bytes / 1e6:.0f} MB per frame)\n")
    if not args.no_blends:
        compare_blends(args.sizes, args.repeats)
    print(f"load average at end: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()

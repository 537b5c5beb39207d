"""Running graded copies: nbval's command, the kernel's environment, the clock of a run, its junit report.

`run_nbval` runs several notebooks in one pytest (``pytest --nbval-lax``, `nbval_command`), one fresh
kernel each, in the sandbox when there is one (`tpskin.grading.isolation`), with the environment the
grader writes for the kernel (`kernel_env`, the protocol of `tpskin._protocol`); it stops the run's
whole process group when a notebook is late, and reads back each code cell's status from the junit
report (`parse_junit`).
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import tempfile
import threading
import time
import xml.etree.ElementTree as ET
from pathlib import Path

from .. import _protocol
from .. import feedback as _feedback
from .copy import code_cells
from .isolation import INSIDE, sandbox, sandboxed
from .reasons import detected_lines, new_output

__all__ = ["nbval_command", "kernel_env", "run_nbval", "parse_junit"]

_FEEDBACK = "feedback"  # the folder of a run where the kernels write their failing checks' records

#: the environment variables that set how many threads numpy's BLAS, OpenMP and numba start
_THREAD_VARIABLES = (
    "OMP_NUM_THREADS",
    "OPENBLAS_NUM_THREADS",
    "MKL_NUM_THREADS",
    "NUMBA_NUM_THREADS",
)


def nbval_command(notebook, *, rootdir, cell_timeout, junitxml=None, progress=False):
    """The command that checks a notebook (or a list of notebooks, one kernel each) with nbval:
    ``pytest --nbval-lax``, isolated from any project's pytest settings (no addopts, no warning filters,
    its own rootdir). ``progress=True`` prints one line per cell as it ends (``-v``) instead of ``-q``."""
    cmd = [
        sys.executable,
        "-m",
        "pytest",
        "-p",
        "nbval",  # named: the grader turns pytest's plugin autoloading off (PYTEST_DISABLE_PLUGIN_AUTOLOAD)
        "-p",
        "tpskin._nbval_watch",  # a cell that kills its kernel fails at once, not at the cell limit
        "--nbval-lax",
        f"--nbval-cell-timeout={cell_timeout}",
        "-v" if progress else "-q",
    ]
    cmd += [
        "-p",
        "no:cacheprovider",
        "-o",
        "addopts=",
        "-o",
        "filterwarnings=",
        # the whole diff of a check cell's outputs in the report: the grader reads the new lines there
        "-o",
        "truncation_limit_lines=0",
        "-o",
        "truncation_limit_chars=0",
        "--rootdir",
        str(rootdir),
    ]
    if junitxml is not None:
        cmd.append(f"--junitxml={junitxml}")
    notebooks = [notebook] if isinstance(notebook, str | os.PathLike) else list(notebook)
    return [*cmd, *(str(path) for path in notebooks)]


def kernel_env(home, options):
    """The graded kernel's environment: no figures drawn, each check inside the cell limit, a private home.

    ``home`` is the run's folder as the kernel sees it; ``options`` a `GradeOptions`: its cell limit
    sets each check's budget, its ``seed`` the unseen cases, its ``feedback`` where failing checks
    write (a folder of ``home``), its ``threads`` the threads each kernel's numerical libraries may
    start (``--jobs`` kernels share the cores: one BLAS or numba pool per kernel as wide as the
    machine would make them fight), unless the grader's own environment sets them.
    """
    env = {
        key: value
        for key, value in os.environ.items()
        if not key.startswith(("JPY_", "JUPYTER_", "PYTEST_", "NBGRADER_"))
    }
    budget = max(2.0, 0.6 * options.cell_timeout)
    env.pop(_protocol.FEEDBACK_DIR, None)
    feedback = Path(home) / _FEEDBACK if options.feedback else None
    env.update(_protocol.kernel_variables(budget=budget, seed=options.seed, feedback=feedback))
    env.update(
        HOME=str(home),
        TMPDIR=str(home),
        IPYTHONDIR=str(Path(home) / ".ipython"),
        JUPYTER_RUNTIME_DIR=str(Path(home) / ".jupyter-runtime"),
        MPLCONFIGDIR=str(Path(home) / ".matplotlib"),
        PYTHONDONTWRITEBYTECODE="1",
        # pytest would import every installed plugin (hypothesis alone takes seconds): nbval is named
        PYTEST_DISABLE_PLUGIN_AUTOLOAD="1",
    )
    if options.threads is not None:
        for name in _THREAD_VARIABLES:
            env.setdefault(name, str(options.threads))
    return env


def run_nbval(notebooks, options):
    """Run ``notebooks`` ({file name: notebook}) in one pytest, one fresh kernel per notebook, in order.

    One pytest for several notebooks saves its start (a few seconds each time) but must still stop a
    notebook that runs longer than ``options.notebook_timeout``: pytest's progress lines (one per cell,
    read as they come) tell which notebook is running and since when; the run is stopped when that one
    is late. The run's private folder is made in ``options.workdir``; the sandbox hides
    ``options.hidden``.

    Returns
    -------
    (dict, str or None, dict)
        ``{file name: {code cell index: (status, message, output)}}`` (`parse_junit`; empty when
        the run could not be trusted), the name of the notebook that ran over its time (the run was
        then stopped), or None, and with ``options.feedback``, what the failing checks wrote
        (`tpskin.feedback.collect`), by exercise.
    """
    import nbformat

    names = list(notebooks)
    n_cells = {name: len(code_cells(nb)) for name, nb in notebooks.items()}
    with tempfile.TemporaryDirectory(dir=options.workdir, prefix="tpskin-run-") as tmp:
        tmp = Path(tmp)
        os.chmod(tmp, 0o700)
        for name, nb in notebooks.items():
            nbformat.write(nb, tmp / name)
        use_bwrap = sandbox() == "bwrap"
        inside = Path(INSIDE) if use_bwrap else tmp
        cmd = nbval_command(
            [inside / name for name in names],
            rootdir=inside,
            cell_timeout=options.cell_timeout,
            junitxml=inside / "junit.xml",
            progress=True,
        )
        if use_bwrap:
            cmd = sandboxed(cmd, tmp, options.hidden)
        env = kernel_env(inside, options)
        returncode, stopped = _watch(cmd, tmp, env, n_cells, options.notebook_timeout)
        junit = tmp / "junit.xml"
        cells = {}
        # pytest exits with 0 or 1 after writing its report; any other end (killed by the student's code,
        # say) leaves a file the student may have written: nothing to trust
        if stopped is None and returncode in (0, 1) and junit.is_file():
            try:
                cells = parse_junit(junit, names)
            except ET.ParseError:
                cells = {}
        # written by the student's kernel, in its sandbox: it may forge its own feedback (never its
        # grade, which is nbval's comparison above); collect follows no symlink and bounds sizes
        notes = _feedback.collect(tmp / _FEEDBACK) if options.feedback else {}
        return cells, stopped, notes


def _watch(cmd, cwd, env, n_cells, notebook_timeout):
    """Run ``cmd`` (pytest on the notebooks of ``n_cells``, {file name: code cells}, in order) in a
    session of its own until it ends or a notebook has run over ``notebook_timeout`` seconds (pytest's
    progress lines tell which, `_RunClock`); then end its whole process group.

    Returns (the exit code, the name of the late notebook or None).
    """
    process = subprocess.Popen(
        cmd,
        cwd=cwd,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        stdin=subprocess.DEVNULL,
        start_new_session=True,
        text=True,
        errors="replace",
    )
    clock = _RunClock(list(n_cells), n_cells)
    reader = threading.Thread(target=clock.read, args=(process.stdout,), daemon=True)
    reader.start()
    stopped = None
    try:
        while process.poll() is None:
            late = clock.late(notebook_timeout)
            if late is not None:
                stopped = late
                break
            time.sleep(0.2)
    finally:
        _stop_group(process)
        reader.join(timeout=5)
        process.stdout.close()
    return process.returncode, stopped


class _RunClock:
    """Which notebook of a pytest run is running, and since when, from pytest's progress lines."""

    _LINE = re.compile(r"::Cell (\d+) (PASSED|FAILED|SKIPPED|XFAIL|XPASS|ERROR)")

    def __init__(self, names, n_cells):
        self.names, self.n_cells = names, n_cells
        self.running, self.since = 0, time.monotonic()  # index into names
        self.lock = threading.Lock()

    def read(self, stream):
        for line in stream:
            match = self._LINE.search(line)
            if match is None:
                continue
            with self.lock:
                name = _which(line[: match.start()], self.names)
                if name is None:
                    continue
                index = self.names.index(name)
                if int(match.group(1)) == self.n_cells[name] - 1 and index >= self.running:
                    self.running, self.since = index + 1, time.monotonic()

    def late(self, timeout):
        """The notebook that has run longer than ``timeout`` seconds, or None."""
        with self.lock:
            if self.running < len(self.names) and time.monotonic() - self.since > timeout:
                return self.names[self.running]
        return None


def _stop_group(process):
    """End the run's whole process group (pytest, the kernel and whatever the student's code started)."""
    import signal

    try:
        os.killpg(process.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass  # already gone
    process.wait()


def parse_junit(path, names):
    """{notebook: {code cell index: (status, message, output)}} with status "passed", "failed" or
    "skipped", for the notebooks ``names`` (file names) of the run; ``output`` is what a failing check
    cell printed (`tpskin.grading.reasons.new_output`, "" for other cells)."""
    found = {}
    for case in ET.parse(path).iter("testcase"):
        match = re.search(r"Cell (\d+)$", case.get("name", ""))
        name = _which(case.get("classname", ""), names)
        if not match or name is None:
            continue
        cells = found.setdefault(name, {})
        status, message, output = "passed", "", ""
        for tag in ("failure", "error", "skipped"):
            node = case.find(tag)
            if node is not None:
                status = "skipped" if tag == "skipped" else "failed"
                message = " ".join((node.get("message") or "").split())
                output = new_output(node.text or node.get("message") or "")
                detected = detected_lines(node.text or "")
                if detected:
                    message = "detected: " + " | ".join(detected)
                break
        cells[int(match.group(1))] = (status, message, output)
    return found


def _which(text, names):
    """The notebook of ``names`` that pytest's ``text`` (a node's path, ``03-x.ipynb`` or ``03-x::ipynb``)
    names, or None."""
    text = text.strip().replace("::ipynb", ".ipynb")
    return next((n for n in names if text == n or text.endswith(("/" + n, "." + n))), None)

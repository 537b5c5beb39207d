"""Grade students' notebooks with nbval, so that editing a check cell, hanging or crashing cannot fake a grade.

For every submitted notebook, `graded_copy` makes the notebook that is run: the student's cells as they are,
but every check cell (found by the exercise it checks, ``check("name")``) put back exactly as in the
instructor's source, with the source's reference output — the fully passing one. A deleted check cell is put
back after the student's exercise cell. ``pytest --nbval-lax`` then re-runs the copy in a fresh kernel and
compares each check cell's new output with the reference: a check passes only if the student's code really
produces the same lines. A cell that runs too long is interrupted (``cell_timeout``), a whole notebook that
hangs is stopped (``notebook_timeout``); checks that did not run count as failed, and the table says why.

What the grader adds around the student's code:

* **speed**: figures are not drawn, and a graded kernel does not even import pyvista's plotting, VTK's
  rendering or matplotlib for them (``TPSKIN_GRADING=1``: checks never depend on pictures; the doctor
  report of 00 is skipped too); one pytest runs all of a student's notebooks, one fresh kernel each
  (pytest's start, a few seconds, is paid once per student), with pytest's plugin autoloading off;
  ``jobs`` runs at a time, each result in a fixed place, so the table does not depend on ``jobs``;
  ``shard=(k, n)`` grades the k-th of n shares of the students, and `merge_csv` joins the shards;
* **cases the student has not seen**: every notebook's kernel gets ``TPSKIN_GRADING_SEED``, so each
  check also runs cases drawn from it (`tpskin.checks`); ``seed`` (by default ``TPSKIN_GRADING_SEED``
  of the grader's environment, else a random one) is the same for the whole run and is written in
  the CSV, so that ``TPSKIN_GRADING_SEED=<seed> tpskin grade ...`` reproduces a run;
* **a stuck exercise costs that exercise only**: each check's time (``TPSKIN_CHECK_BUDGET``) is set to
  60 % of the cell limit, so the check returns tpskin's reference before the cell is interrupted;
* **tampering is reported**: the copy's first cell calls `tpskin.checks.seal`, and its check cells call
  `tpskin.checks.graded_check`, which refuses to check when the checker, the registry or the references
  were changed, and reports a rebound ``check``; a function that calls tpskin's own answer fails with a
  ``⛔`` line. The table quotes those lines;
* **isolation**: every submission is copied into a private folder before any student code runs, and
  each student's notebooks run on their own copies (pytest has read every notebook before the first
  cell runs: a notebook that rewrites the student's next one changes nothing). With bubblewrap
  (``bwrap``, `sandbox`) a run sees the machine read-only, its own folder as the only writable place,
  a private ``/tmp``, its own processes only, no network, and neither the submissions, the other
  students' copies nor the source notebooks. Without
  it, the copies only keep submission paths off the command lines: student code still runs with your
  permissions and could reach other files — install bubblewrap, or grade in a throw-away account;
* **feedback that shows where** (``feedback=True``): each notebook's kernel gets
  ``TPSKIN_FEEDBACK_DIR``, a folder inside its own run folder, where every failing check writes its
  lines and a picture of its first failing geometric case (`tpskin.feedback`); the grader reads them
  back into ``NotebookGrade.feedback`` and `tpskin.feedback.write_feedback` makes one file per
  student. Student code can write there too: it can forge its own feedback, never its grade (the
  grade comes from nbval's comparison of the check cells' outputs, as without feedback).

What the grader reads from the submission besides the checks:

* **old notebook names**: a student's file of a former name (`tpskin.edition.FORMER_NAMES`: the old
  ``08-character-animation.ipynb`` for ``09-character-animation``) is graded as the current notebook
  when the student has no file of the current name; the grade names the current notebook and its
  first warning the old file. An exercise that has no check cell in the submission and that no code
  cell mentions (an exercise newer than the student's notebook) is "missing", and is not run;
* **hint steps used** (`hints_used`, ``NotebookGrade.hints``): for each exercise, the highest hint
  step the notebook asked for, from its code cells' ``hint("name", k)`` calls and from the lines
  ``hint k of n for name`` its stored outputs show. Information for the instructor, never a penalty:
  the score does not depend on it.
"""

from __future__ import annotations

import ast
import copy
import csv
import functools
import os
import re
import shutil
import subprocess
import sys
import tempfile
import threading
import time
import xml.etree.ElementTree as ET
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

from . import _protocol
from . import feedback as _feedback
from .cells import check_name, is_check_cell
from .edition import notebook_paths, submitted_notebook

__all__ = [
    "nbval_command",
    "CheckResult",
    "NotebookGrade",
    "check_name",
    "graded_copy",
    "hints_used",
    "grade_notebook",
    "grade_folder",
    "format_table",
    "write_csv",
    "read_csv",
    "merge_csv",
    "sandbox",
    "shard_students",
    "stage_submissions",
]

#: The first cell of every graded copy: record tpskin's checker before any student code runs.
SEAL_CELL = (
    "# the grader: record tpskin's checker before any student code runs\n"
    "import tpskin.checks\ntpskin.checks.seal()"
)
_DETECTED = "⛔"


@dataclass
class CheckResult:
    exercise: str
    passed: bool
    reason: str = ""  # empty when passed: "wrong output", "timeout", "kernel died", "not run", ...


@dataclass
class NotebookGrade:
    student: str
    notebook: str
    checks: list[CheckResult] = field(default_factory=list)
    problem: str = ""  # a problem with the whole submission (unreadable, missing, timed out)
    warnings: list[str] = field(default_factory=list)
    seed: int | None = None  # the seed of the cases the student has not seen (tpskin.checks)
    hints: dict[str, int] = field(default_factory=dict)  # {exercise: hint steps used} (hints_used)
    # {exercise: record of tpskin.feedback.collect} for the failing checks, when graded with feedback
    feedback: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def score(self) -> int:
        return sum(c.passed for c in self.checks)

    @property
    def total(self) -> int:
        return len(self.checks)


def _suspicious(nb) -> list[str]:
    """Student code that could make a check print what it did not compute (reported, not punished)."""
    found = []
    for index, cell in enumerate(nb.cells):
        if cell.cell_type != "code" or is_check_cell(cell):
            continue
        source = cell.source if isinstance(cell.source, str) else "".join(cell.source)
        try:
            tree = ast.parse(source)
        except SyntaxError:
            continue
        for node in ast.walk(tree):
            names = []
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                names.append(node.name)
            elif isinstance(node, (ast.Assign, ast.AugAssign, ast.AnnAssign)):
                targets = node.targets if isinstance(node, ast.Assign) else [node.target]
                for t in targets:
                    if isinstance(t, ast.Name):
                        names.append(t.id)
                    elif isinstance(t, ast.Attribute):
                        names.append(ast.unparse(t))
            elif isinstance(node, ast.Import | ast.ImportFrom):
                names.extend(
                    alias.asname or alias.name for alias in node.names if alias.asname == "check"
                )
            for name in names:
                if name in ("check", "print") or name.startswith(
                    ("tpskin.checks", "checks.", "builtins")
                ):
                    found.append(f"cell {index} redefines {name}")
        if "NBVAL_" in source:
            found.append(f"cell {index} has an nbval marker")
    return found


_HINT_LINE = re.compile(r"\bhint (\d+) of (\d+)(?: \(the recipe\))? for ([A-Za-z_][A-Za-z0-9_]*):")
_HINT_CALLS = ("hint", "hint_text")


def _output_text(cell):
    """The text a code cell's stored outputs show (streams, and the plain text of results)."""
    parts = []
    for out in cell.get("outputs", []):
        text = out.get("text", "") if out.get("output_type") == "stream" else ""
        text = text or out.get("data", {}).get("text/plain", "")
        parts.append("".join(text) if isinstance(text, list) else str(text))
    return "\n".join(parts)


def _hint_calls(source, steps):
    """{exercise: step} of the ``hint("name", k)`` / ``hint_text`` calls of one cell's source.

    A step that is not written as a number (``hint("x", k)`` in a loop) counts as the last one.
    IPython's magics and shell lines (``%time``, ``!ls``) are left out before the source is read.
    """
    plain = "\n".join(
        "" if line.lstrip().startswith(("%", "!")) else line for line in source.splitlines()
    )
    try:
        tree = ast.parse(plain)
    except SyntaxError:
        return {}
    found = {}
    for node in ast.walk(tree):
        if not isinstance(node, ast.Call):
            continue
        func = node.func
        called = func.id if isinstance(func, ast.Name) else getattr(func, "attr", None)
        if called not in _HINT_CALLS or not node.args:
            continue
        first = node.args[0]
        if not (isinstance(first, ast.Constant) and first.value in steps):
            continue
        name = first.value
        given = node.args[1] if len(node.args) > 1 else None
        given = next((k.value for k in node.keywords if k.arg == "step"), given)
        if given is None:
            step = 1
        elif isinstance(given, ast.Constant) and isinstance(given.value, int):
            step = given.value
        else:
            step = steps[name]
        found[name] = max(found.get(name, 0), min(max(step, 1), steps[name]))
    return found


def hints_used(nb, names) -> dict[str, int]:
    """For each exercise of ``names`` with hint steps, the highest step the notebook ``nb`` asked for.

    Read from the submission as it was handed in: the ``hint("name", k)`` and ``hint_text`` calls of
    its code cells (``k`` 1 when not given, the last step when it is not a number), and the lines
    ``hint k of n for name`` of its stored outputs (a call since deleted, or made another way). The
    check's own first step (a failing check prints it) does not count. 0 when none was asked for.
    """
    from . import exercises

    steps = {}
    for name in names:
        try:
            steps[name] = len(exercises.get(name).hint_steps)
        except KeyError:
            continue
    used = dict.fromkeys(steps, 0)
    for cell in nb.cells:
        if cell.get("cell_type") != "code":
            continue
        source = cell.source if isinstance(cell.source, str) else "".join(cell.source)
        for name, step in _hint_calls(source, steps).items():
            used[name] = max(used[name], step)
        for match in _HINT_LINE.finditer(_output_text(cell)):
            name, step = match.group(3), int(match.group(1))
            if name in steps:
                used[name] = max(used[name], min(step, steps[name]))
    return {name: used[name] for name in names if name in used}


def _mentioned(nb, name) -> bool:
    """Whether a code cell of ``nb`` checks ``name`` or mentions it (defines, assigns, calls...)."""
    word = re.compile(rf"\b{re.escape(name)}\b")
    return any(
        c.cell_type == "code"
        and word.search(c.source if isinstance(c.source, str) else "".join(c.source))
        for c in nb.cells
    )


def graded_copy(source_nb, submission_nb):
    """The notebook to run: the submission with the source's check cells (and outputs) restored.

    Returns ``(notebook, exercises)`` where ``exercises`` maps each check's exercise name to the index of its
    cell among the copy's code cells (what nbval calls "Cell N"). A deleted check cell is put back, but
    not the check of an exercise that no code cell of the submission mentions (newer than the
    student's notebook, say): that exercise is missing from ``exercises`` and is not run.
    """
    reference = {check_name(c): c for c in source_nb.cells if is_check_cell(c) and check_name(c)}
    nb = copy.deepcopy(submission_nb)
    cells, seen = [], set()
    for cell in nb.cells:
        name = check_name(cell) if cell.cell_type == "code" else None
        if name in reference and name not in seen:
            cells.append(copy.deepcopy(reference[name]))
            seen.add(name)
            continue
        if cell.cell_type == "code":
            source = cell.source if isinstance(cell.source, str) else "".join(cell.source)
            if "NBVAL_" in source:  # no student cell may steer nbval (skip, ignore, check)
                cell.source = re.sub(
                    r"#\s*NBVAL_\w+", "# (nbval marker removed by the grader)", source
                )
            if is_check_cell(cell) or name is not None:
                continue  # a second copy of a check cell, or a check of an unknown exercise
            cell.outputs = []
            cell.execution_count = None
        cells.append(cell)
    # put back deleted check cells: after the cell defining the exercise's function, else at the end
    for name, ref in reference.items():
        if name in seen or not _mentioned(submission_nb, name):
            continue
        at = len(cells)
        for i, cell in enumerate(cells):
            source = cell.source if isinstance(cell.source, str) else "".join(cell.source)
            if cell.cell_type == "code" and re.search(rf"^\s*def\s+{name}\s*\(", source, re.M):
                at = i + 1
        cells.insert(at, copy.deepcopy(ref))
    for cell in cells:
        if is_check_cell(cell) and check_name(cell) in reference:
            cell.source = _sealed_source(cell.source)
    nb.cells = [_new_code_cell(SEAL_CELL), *cells]
    exercises, code_index = {}, 0
    for cell in nb.cells:
        if cell.cell_type == "code":
            if is_check_cell(cell) and check_name(cell) in reference:
                exercises[check_name(cell)] = code_index
            code_index += 1
    return nb, exercises


_PLAIN_CHECK = re.compile(r"""\bcheck\(\s*(["'])([A-Za-z_][A-Za-z0-9_]*)\1\s*\)""")


def _sealed_source(source):
    """A check cell's source calling `tpskin.checks.graded_check` (not whatever ``check`` is bound to)."""
    source = source if isinstance(source, str) else "".join(source)
    return _PLAIN_CHECK.sub(
        lambda m: (
            f'__import__("tpskin.checks").checks.graded_check({m.group(1)}{m.group(2)}'
            f"{m.group(1)}, globals())"
        ),
        source,
    )


def _new_code_cell(source):
    import nbformat

    return nbformat.v4.new_code_cell(source)


def _retired_calls(nb):
    """{new exercise: old name} for the check cells of exercises the workbook renamed since."""
    from . import exercises

    found = {}
    for cell in nb.cells:
        name = check_name(cell) if cell.cell_type == "code" else None
        if name and name not in exercises.names() and exercises.retired(name):
            found[exercises.retired(name)[0]] = name
    return found


def _parse_junit(path, names):
    """{notebook: {code cell index: (status, message)}} with status "passed", "failed" or "skipped",
    for the notebooks ``names`` (file names) of the run."""
    found = {}
    for case in ET.parse(path).iter("testcase"):
        match = re.search(r"Cell (\d+)$", case.get("name", ""))
        name = _which(case.get("classname", ""), names)
        if not match or name is None:
            continue
        cells = found.setdefault(name, {})
        status, message = "passed", ""
        for tag in ("failure", "error", "skipped"):
            node = case.find(tag)
            if node is not None:
                status = "skipped" if tag == "skipped" else "failed"
                message = " ".join((node.get("message") or "").split())
                detected = _detected_lines(node.text or "")
                if detected:
                    message = "detected: " + " | ".join(detected)
                break
        cells[int(match.group(1))] = (status, message)
    return found


def _which(text, names):
    """The notebook of ``names`` that pytest's ``text`` (a node's path, ``03-x.ipynb`` or ``03-x::ipynb``)
    names, or None."""
    text = text.strip().replace("::ipynb", ".ipynb")
    return next((n for n in names if text == n or text.endswith(("/" + n, "." + n))), None)


def _detected_lines(text):
    """The check's ``⛔`` lines in nbval's report of a cell (what the new run printed), once each."""
    found = []
    for line in text.splitlines():
        # a line of the report's diff ("- ⛔ ..."), not pytest's shortened repr of the outputs ('⛔ ...')
        match = re.match(rf"^\s*(?:[-+?]\s+)?{_DETECTED}\s*(.*)$", line)
        if match:
            what = match.group(1).strip()
            what = re.sub(r"^[A-Za-z_][A-Za-z0-9_]* — [^:]*: ", "", what)  # one case's label
            what = re.sub(r"^[A-Za-z_][A-Za-z0-9_]*: ", "", what)
            if what and what not in found:
                found.append(what)
    return found


def _reason(status, message):
    if status == "passed":
        return ""
    if message.startswith("detected: "):
        return message
    if "Failed to interrupt kernel" in message or "Kernel dead" in message:
        return "kernel died"
    if "Timeout" in message or "timed out" in message:
        return "timeout"
    if "outputs differ" in message.lower():
        return "wrong output"
    if status == "skipped":
        return "not run"
    return "error: " + message[:80]


def _kills_kernel(status, message):
    """A cell after which nbval cannot go on: the kernel died, or hung beyond an interrupt."""
    return status == "failed" and (
        "Failed to interrupt kernel" in message or "Kernel dead" in message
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
        "--rootdir",
        str(rootdir),
    ]
    if junitxml is not None:
        cmd.append(f"--junitxml={junitxml}")
    notebooks = [notebook] if isinstance(notebook, str | os.PathLike) else list(notebook)
    return [*cmd, *(str(path) for path in notebooks)]


@functools.lru_cache(maxsize=1)
def sandbox() -> str:
    """``"bwrap"`` when bubblewrap runs here (user namespaces allowed), else ``"tempdir"`` (see the module
    notes for what each guarantees)."""
    exe = shutil.which("bwrap")
    if exe is None:
        return "tempdir"
    probe = [exe, "--ro-bind", "/", "/", "--dev", "/dev", "--proc", "/proc", "--unshare-all"]
    try:
        done = subprocess.run(
            [*probe, "--die-with-parent", "true"], capture_output=True, timeout=30
        )
    except (OSError, subprocess.TimeoutExpired):
        return "tempdir"
    return "bwrap" if done.returncode == 0 else "tempdir"


_INSIDE = "/tmp/submission"  # where a notebook's own folder is, inside the sandbox


def _needed_under_tmp():
    """What a graded kernel needs that may live under ``/tmp`` (a venv, a checkout of the kit, as on CI):
    Python's prefixes, the tpskin package and its assets, outermost folders only."""
    from ._kit import folder

    needed = {sys.prefix, sys.exec_prefix, sys.base_prefix, Path(__file__).resolve().parent}
    needed.add(folder("assets"))
    found = sorted(
        {Path(p).resolve() for p in needed if Path(p).resolve().is_relative_to("/tmp")},
        key=lambda p: len(p.parts),
    )
    outermost = []
    for path in found:
        if (
            path.is_dir()
            and path != Path("/tmp")
            and not any(path.is_relative_to(o) for o in outermost)
        ):
            outermost.append(path)
    return outermost


def _sandboxed(cmd, work, hidden):
    """``cmd`` run by bubblewrap: read-only machine, ``work`` at `_INSIDE` the only writable folder.

    ``/tmp`` is private (empty), except what the kernel needs from it, bound back read-only
    (`_needed_under_tmp`); ``hidden`` folders are then mounted over by empty ones.
    """
    wrap = ["bwrap", "--ro-bind", "/", "/", "--dev", "/dev", "--proc", "/proc", "--tmpfs", "/tmp"]
    needed = _needed_under_tmp()
    for path in needed:
        wrap += ["--ro-bind", str(path), str(path)]
    for path in hidden:  # mounted over by empty folders: out of sight
        path = Path(path).resolve()
        under_tmp = path.is_relative_to("/tmp")
        if path.is_dir() and (not under_tmp or any(path.is_relative_to(n) for n in needed)):
            wrap += ["--tmpfs", str(path)]
    wrap += ["--bind", str(work), _INSIDE, "--chdir", _INSIDE]
    wrap += ["--unshare-all", "--die-with-parent", "--new-session", "--"]
    return wrap + cmd


_FEEDBACK = "feedback"  # the folder of a run where the kernels write their failing checks' records


#: the environment variables that set how many threads numpy's BLAS, OpenMP and numba start
_THREAD_VARIABLES = (
    "OMP_NUM_THREADS",
    "OPENBLAS_NUM_THREADS",
    "MKL_NUM_THREADS",
    "NUMBA_NUM_THREADS",
)


def _kernel_env(home, *, cell_timeout, seed=None, feedback=False, threads=None):
    """The graded kernel's environment: no figures drawn, each check inside the cell limit, a private home.

    ``threads``: the threads each kernel's numerical libraries may start (``--jobs`` kernels share the
    cores: one BLAS or numba pool per kernel as wide as the machine would make them fight), unless the
    grader's own environment sets them."""
    env = {
        key: value
        for key, value in os.environ.items()
        if not key.startswith(("JPY_", "JUPYTER_", "PYTEST_", "NBGRADER_"))
    }
    budget = max(2.0, 0.6 * cell_timeout)
    env.pop(_protocol.FEEDBACK_DIR, None)
    env.update(
        _protocol.kernel_variables(
            budget=budget, seed=seed, feedback=Path(home) / _FEEDBACK if feedback else None
        )
    )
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
    if threads is not None:
        for name in _THREAD_VARIABLES:
            env.setdefault(name, str(threads))
    return env


def _run_nbval(
    notebooks,
    *,
    cell_timeout,
    notebook_timeout,
    workdir,
    hidden=(),
    seed=None,
    feedback=False,
    threads=None,
):
    """Run ``notebooks`` ({file name: notebook}) in one pytest, one fresh kernel per notebook, in order.

    One pytest for several notebooks saves its start (a few seconds each time) but must still stop a
    notebook that runs longer than ``notebook_timeout``: pytest's progress lines (one per cell, read as
    they come) tell which notebook is running and since when; the run is stopped when that one is late.

    Returns
    -------
    (dict, str or None, dict)
        ``{file name: {code cell index: (status, message)}}`` (empty when the run could not be trusted),
        the name of the notebook that ran over its time (the run was then stopped), or None, and
        with ``feedback``, what the failing checks wrote (`tpskin.feedback.collect`), by exercise.
    """
    import nbformat

    names = list(notebooks)
    n_cells = {name: len(_code_cells(nb)) for name, nb in notebooks.items()}
    with tempfile.TemporaryDirectory(dir=workdir, prefix="tpskin-run-") as tmp:
        tmp = Path(tmp)
        os.chmod(tmp, 0o700)
        for name, nb in notebooks.items():
            nbformat.write(nb, tmp / name)
        use_bwrap = sandbox() == "bwrap"
        inside = Path(_INSIDE) if use_bwrap else tmp
        cmd = nbval_command(
            [inside / name for name in names],
            rootdir=inside,
            cell_timeout=cell_timeout,
            junitxml=inside / "junit.xml",
            progress=True,
        )
        if use_bwrap:
            cmd = _sandboxed(cmd, tmp, hidden)
        env = _kernel_env(
            inside, cell_timeout=cell_timeout, seed=seed, feedback=feedback, threads=threads
        )
        process = subprocess.Popen(
            cmd,
            cwd=tmp,
            env=env,
            stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL,
            stdin=subprocess.DEVNULL,
            start_new_session=True,
            text=True,
            errors="replace",
        )
        clock = _RunClock(names, n_cells)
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
        junit = tmp / "junit.xml"
        cells = {}
        # pytest exits with 0 or 1 after writing its report; any other end (killed by the student's code,
        # say) leaves a file the student may have written: nothing to trust
        if stopped is None and process.returncode in (0, 1) and junit.is_file():
            try:
                cells = _parse_junit(junit, names)
            except ET.ParseError:
                cells = {}
        # written by the student's kernel, in its sandbox: it may forge its own feedback (never its
        # grade, which is nbval's comparison above); collect follows no symlink and bounds sizes
        notes = _feedback.collect(tmp / _FEEDBACK) if feedback else {}
        return cells, stopped, notes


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


def _code_cells(nb):
    return [c for c in nb.cells if c.cell_type == "code"]


@dataclass
class _Graded:
    """One notebook on its way through the grader: its copy, and the checks graded so far."""

    grade: NotebookGrade
    names: list[str]
    nb: object = None  # the graded copy; None when there is nothing to run (missing, unreadable)
    by_cell: dict[int, str] = field(default_factory=dict)
    renamed: dict[str, str] = field(default_factory=dict)
    results: dict[str, CheckResult] = field(default_factory=dict)
    attempts: int = 0

    def take_notes(self, notes):
        """Keep what this notebook's failing checks wrote (records of a later run replace earlier ones)."""
        self.grade.feedback.update({n: r for n, r in notes.items() if n in self.names})

    def absorb(self, cells):
        """Take the checks of one run's ``cells``; the index of a cell that killed the kernel, or None."""
        killer = next((i for i in sorted(cells) if _kills_kernel(*cells[i])), None)
        for index, name in self.by_cell.items():
            if name in self.results or index not in cells:
                continue
            if killer is not None and index > killer:
                continue  # not really run: graded on the next attempt
            status, message = cells[index]
            self.results[name] = CheckResult(name, status == "passed", _reason(status, message))
        self.attempts += 1
        return killer

    def neutralise(self, killer):
        """Replace the cell that killed the kernel, for the next attempt."""
        culprit = _code_cells(self.nb)[killer]
        if killer in self.by_cell:
            name = self.by_cell[killer]
            self.results[name] = CheckResult(name, False, "kernel died")
            culprit.source = (
                f"import tpskin.exercises\n{name} = "
                f"tpskin.exercises.get({name!r}).reference"
                "  # the grader: this check killed the kernel"
            )
            culprit.outputs = []
        else:
            culprit.source = (
                "# the grader removed this cell: it killed the kernel (or hung beyond an interrupt)"
            )
        self.grade.warnings.append(f"code cell {killer} killed the kernel")

    def finish(self):
        grade = self.grade
        default = "not run (notebook stopped)" if grade.problem else "not run"
        grade.checks = [self.results.get(n, CheckResult(n, False, default)) for n in self.names]
        failed = {c.exercise for c in grade.checks if not c.passed}
        grade.feedback = {n: r for n, r in grade.feedback.items() if n in failed}
        for result in grade.checks:
            if not result.passed and result.exercise in self.renamed:
                result.reason = (
                    f"old notebook: written as {self.renamed[result.exercise]}, the exercise is "
                    f"now {result.exercise} ({result.reason})"
                )
        return grade


def _prepare(source_path, submission_path, student, seed=None, former=None):
    """One notebook ready to run; ``former``: the old file name the submission was handed in as."""
    import nbformat

    source_path, submission_path = Path(source_path), Path(submission_path)
    source_nb = nbformat.read(source_path, as_version=4)
    names = [check_name(c) for c in source_nb.cells if is_check_cell(c) and check_name(c)]
    graded = _Graded(NotebookGrade(student, source_path.name, seed=seed), names)
    if not submission_path.exists():
        graded.grade.problem = "missing"
        graded.results = {n: CheckResult(n, False, "missing") for n in names}
        return graded
    try:
        submission = nbformat.read(submission_path, as_version=4)
    except (
        Exception
    ) as exc:  # any unreadable file is a 0 with a reason, never a crash of the grader
        graded.grade.problem = f"unreadable ({type(exc).__name__})"
        graded.results = {n: CheckResult(n, False, "unreadable") for n in names}
        return graded
    graded.grade.warnings = _suspicious(submission)
    if former:
        graded.grade.warnings.insert(
            0, f"graded from the old {former} (the notebook is now {source_path.name})"
        )
    graded.grade.hints = hints_used(submission, names)
    graded.renamed = _retired_calls(submission)
    graded.grade.warnings += [
        f'old notebook: check("{old}") is now check("{new}")' for new, old in graded.renamed.items()
    ]
    nb, exercises = graded_copy(source_nb, submission)
    # exercises the submission never mentions (newer than the student's notebook) are not run
    graded.results = {n: CheckResult(n, False, "missing") for n in names if n not in exercises}
    if exercises or not names:
        graded.nb = nb
        graded.by_cell = {index: name for name, index in exercises.items()}
    return graded


def _grade_together(
    sources,
    submissions,
    *,
    student,
    cell_timeout,
    notebook_timeout,
    max_reruns,
    workdir,
    hidden,
    seed=None,
    feedback=False,
    threads=None,
    formers=(),
):
    """Grade one student's notebooks: first all in one pytest run, then alone those that need it.

    A notebook whose kernel died is run again alone (its culprit cell neutralised, at most
    ``max_reruns`` times); when the run had to be stopped, the late notebook is "stopped" and the
    others are run again alone, as they are when the run left no report to trust.
    """
    formers = list(formers) or [None] * len(sources)
    preps = [
        _prepare(s, p, student, seed, former)
        for s, p, former in zip(sources, submissions, formers, strict=True)
    ]
    kwargs = dict(
        cell_timeout=cell_timeout,
        notebook_timeout=notebook_timeout,
        workdir=workdir,
        hidden=hidden,
        seed=seed,
        feedback=feedback,
        threads=threads,
    )
    pending = [p for p in preps if p.nb is not None]
    if len(pending) > 1:
        together = {p.grade.notebook: p.nb for p in pending}
        cells, stopped, notes = _run_nbval(together, **kwargs)
        alone = []
        for p in pending:
            p.take_notes(notes)
            if p.grade.notebook == stopped:
                p.grade.problem = f"stopped after {notebook_timeout} s"
                continue
            if p.grade.notebook not in cells:
                alone.append(p)  # no report of this run for it: graded alone
                continue
            killer = p.absorb(cells[p.grade.notebook])
            if killer is not None and max_reruns > 0:
                p.neutralise(killer)
                alone.append(p)
        pending = alone
    for p in pending:
        while True:
            cells, stopped, notes = _run_nbval({p.grade.notebook: p.nb}, **kwargs)
            p.take_notes(notes)
            killer = p.absorb(cells.get(p.grade.notebook, {}))
            if stopped:
                p.grade.problem = f"stopped after {notebook_timeout} s"
                break
            if killer is None or p.attempts > max_reruns:
                break
            p.neutralise(killer)
    return [p.finish() for p in preps]


def grade_notebook(
    source_path,
    submission_path,
    *,
    student="",
    cell_timeout=60,
    notebook_timeout=900,
    max_reruns=3,
    workdir=None,
    hidden=(),
    seed=None,
    feedback=False,
) -> NotebookGrade:
    """Grade one submitted notebook against its source (see the module notes).

    When a cell kills the kernel (or hangs beyond an interrupt), nbval cannot run the cells after it; the
    grader then neutralises that cell and runs the notebook again (at most ``max_reruns`` times), so the
    checks after it are still graded. A check cell that kills the kernel fails, and later cells get
    tpskin's reference in its place. ``hidden`` are folders the sandbox hides from the notebook
    (the submissions, the source notebooks). ``seed`` draws the cases the student has not seen.
    ``feedback=True`` keeps the failing checks' lines and pictures in ``NotebookGrade.feedback``.
    """
    return _grade_together(
        [source_path],
        [submission_path],
        student=student,
        cell_timeout=cell_timeout,
        notebook_timeout=notebook_timeout,
        max_reruns=max_reruns,
        workdir=workdir,
        hidden=hidden,
        seed=seed,
        feedback=feedback,
    )[0]


def _submissions(folder):
    """(student, folder) pairs: one sub-folder per student, or the folder itself for a single student.

    nbgrader's layout (``<student>/<assignment>/NN-topic.ipynb``) is read too: a student folder with no
    notebook but exactly one sub-folder that has some is graded from that sub-folder.
    """
    folder = Path(folder)
    subdirs = sorted(p for p in folder.iterdir() if p.is_dir() and not p.name.startswith("."))
    if notebook_paths(folder) or not subdirs:
        return [(folder.name, folder)]
    found = []
    for path in subdirs:
        inner = [p for p in sorted(path.iterdir()) if p.is_dir() and notebook_paths(p)]
        found.append(
            (path.name, inner[0] if not notebook_paths(path) and len(inner) == 1 else path)
        )
    return found


def shard_students(students, shard):
    """The students of ``shard = (k, n)``: every n-th of the sorted names, from the k-th (1 <= k <= n).

    Deterministic (it depends on the names only), and the n shards together are every student once.
    """
    k, n = shard
    if not (isinstance(k, int) and isinstance(n, int) and 1 <= k <= n):
        raise ValueError(f"shard must be (k, n) with 1 <= k <= n, got {shard!r}")
    ordered = sorted(students)
    return [s for i, s in enumerate(ordered) if i % n == k - 1]


def stage_submissions(pairs, sources, area):
    """Copy every submitted notebook into ``area`` (before any student code runs), under the current
    notebook's name, also when the student's file has a former name (`submitted_notebook`).

    ``pairs`` are ``(student, folder)``; ``sources`` the source notebooks' paths (their names are
    what is looked for).

    Returns ``{student: folder}`` and ``{(student, notebook): former file name}`` for those.
    """
    staged, formers = {}, {}
    for index, (student, folder) in enumerate(pairs):
        target = Path(area) / f"s{index:05d}"
        target.mkdir(mode=0o700, parents=True)
        for source in sources:
            original, former = submitted_notebook(folder, source.name)
            if original is not None:
                shutil.copyfile(original, target / source.name)
            if former is not None:
                formers[(student, source.name)] = former
        staged[student] = target
    return staged, formers


def _progress_text(done, total, started, now):
    width = 24
    filled = round(width * done / total) if total else width
    bar = "#" * filled + "." * (width - filled)
    if done == 0:
        eta = "ETA --"
    else:
        left = (now - started) / done * (total - done)
        eta = f"ETA {int(left // 60)}m{int(left % 60):02d}s"
    return f"[{bar}] {done}/{total} notebooks, {now - started:.0f} s, {eta}"


def grade_folder(
    submissions,
    source_dir,
    *,
    cell_timeout=60,
    notebook_timeout=900,
    notebooks=None,
    progress=None,
    jobs=1,
    shard=None,
    seed=None,
    feedback=False,
) -> list[NotebookGrade]:
    """Grade every student's notebooks (``submissions/<student>/NN-topic.ipynb``).

    Parameters
    ----------
    jobs : int, default 1
        Runs at the same time; the result does not depend on it. A run is one pytest for one student's
        notebooks, one after the other, each in a fresh kernel (a student's notebooks are split over
        several runs only when there are fewer students than ``jobs``). With more than one, each
        kernel's numerical libraries get ``cores // jobs`` threads (``OMP_NUM_THREADS`` and the like,
        unless already set).
    shard : (int, int), optional
        ``(k, n)``: grade only the k-th of n shares of the students (`shard_students`).
    progress : callable, optional
        Called with one line of text (a bar, the count of notebooks and an estimated time left) after
        each run.
    seed : int, optional
        The seed of the cases the students have not seen (the same for every notebook); by default
        ``TPSKIN_GRADING_SEED`` from the environment, else a random one. Each grade records it.
    feedback : bool, default False
        Keep, for each failing check, its lines and the picture of its first failing geometric case
        in ``NotebookGrade.feedback`` (for `tpskin.feedback.write_feedback`). Passing checks cost
        nothing more; each picture is drawn once, when its check fails (a few seconds).

    Returns
    -------
    list of NotebookGrade
        By student (sorted), then notebook (in order).
    """
    sources = notebook_paths(source_dir)
    if notebooks:
        sources = [p for p in sources if p.name in notebooks or p.stem in notebooks]
    sources = [p for p in sources if any(is_check_cell(c) for c in _read(p).cells)]
    if seed is None:
        seed = _protocol.resolve_seed()
    pairs = _submissions(submissions)
    if shard is not None:
        keep = set(shard_students([s for s, _ in pairs], shard))
        pairs = [(s, f) for s, f in pairs if s in keep]
    with tempfile.TemporaryDirectory(prefix="tpskin-grade-") as area:
        os.chmod(area, 0o700)
        hidden = (Path(submissions).resolve(), Path(source_dir).resolve(), Path(area).resolve())
        staged, formers = stage_submissions(pairs, sources, Path(area) / "submitted")
        runs = Path(area) / "runs"
        runs.mkdir(mode=0o700)
        tasks = _tasks([student for student, _ in pairs], sources, jobs)
        # several kernels at once share the cores: each gets its share of threads
        threads = max(1, (os.cpu_count() or 1) // int(jobs)) if jobs > 1 else None
        total = len(pairs) * len(sources)
        lock, done, started = threading.Lock(), [0], time.monotonic()
        if progress:
            progress(_progress_text(0, total, started, started))

        def one(task):
            student, group = task
            grades = _grade_together(
                group,
                [staged[student] / source.name for source in group],
                student=student,
                cell_timeout=cell_timeout,
                notebook_timeout=notebook_timeout,
                max_reruns=3,
                workdir=runs,
                hidden=hidden,
                seed=seed,
                feedback=feedback,
                threads=threads,
                formers=[formers.get((student, source.name)) for source in group],
            )
            with lock:
                done[0] += len(group)
                if progress:
                    progress(_progress_text(done[0], total, started, time.monotonic()))
            return grades

        if jobs <= 1:
            graded = [one(t) for t in tasks]
        else:
            with ThreadPoolExecutor(max_workers=int(jobs)) as pool:
                graded = list(pool.map(one, tasks))
    order = [(student, source.name) for student, _ in pairs for source in sources]
    found = {(g.student, g.notebook): g for grades in graded for g in grades}
    return [found[key] for key in order]


def _tasks(students, sources, jobs):
    """``(student, notebooks)`` runs: one per student (one pytest each), a student's notebooks split in
    turns when there are fewer students than ``jobs``, so that every job has work."""
    parts = max(1, min(len(sources), -(-int(jobs) // max(1, len(students)))))
    return [
        (student, sources[k::parts])
        for student in students
        for k in range(parts)
        if sources[k::parts]
    ]


def _read(path):
    import nbformat

    return nbformat.read(path, as_version=4)


def _n_steps(name):
    """The number of hint steps of the exercise ``name`` ("?" for one the kit no longer has)."""
    from . import exercises

    try:
        return len(exercises.get(name).hint_steps)
    except KeyError:
        return "?"


def format_table(grades) -> str:
    """One line per student and notebook: score, each failed check and why, warnings, hints used."""
    lines = [f"{'student':<16} {'notebook':<38} {'score':>7}  details", "-" * 100]
    for g in grades:
        failed = [f"{c.exercise} ({c.reason})" for c in g.checks if not c.passed]
        details = "; ".join(([g.problem] if g.problem else []) + failed) or "all checks pass"
        if g.warnings:
            details += "  ⚠ " + "; ".join(g.warnings[:3])
        asked = [f"{name} {k}/{_n_steps(name)}" for name, k in g.hints.items() if k]
        if asked:
            details += "  hints used: " + ", ".join(asked)
        lines.append(f"{g.student:<16} {g.notebook:<38} {g.score:>3}/{g.total:<3}  {details}")
    return "\n".join(lines)


def write_csv(grades, path):
    """A CSV with one row per student, notebook and exercise (and the seed of the unseen cases).

    ``hints_used``, the last column: the hint steps the student asked for (`hints_used`; 0: none).
    """
    with open(path, "w", newline="", encoding="utf-8") as f:
        writer = csv.writer(f)
        writer.writerow(
            [
                "student",
                "notebook",
                "exercise",
                "passed",
                "reason",
                "notebook_problem",
                "warnings",
                "seed",
                "hints_used",
            ]
        )
        for g in grades:
            for c in g.checks:
                writer.writerow(
                    [
                        g.student,
                        g.notebook,
                        c.exercise,
                        int(c.passed),
                        c.reason,
                        g.problem,
                        " | ".join(g.warnings),
                        "" if g.seed is None else g.seed,
                        g.hints.get(c.exercise, 0),
                    ]
                )
    return path


def read_csv(path) -> list[NotebookGrade]:
    """The grades of a CSV written by `write_csv` (one row per student, notebook and exercise).

    A CSV of an earlier kit, without the ``hints_used`` column, reads as no hints used.
    """
    grades: dict[tuple[str, str], NotebookGrade] = {}
    with open(path, newline="", encoding="utf-8") as f:
        for row in csv.DictReader(f):
            key = (row["student"], row["notebook"])
            if key not in grades:
                warnings = row["warnings"].split(" | ") if row["warnings"] else []
                grades[key] = NotebookGrade(
                    row["student"],
                    row["notebook"],
                    problem=row["notebook_problem"],
                    warnings=warnings,
                    seed=int(row["seed"]) if row.get("seed") else None,
                )
            grades[key].checks.append(
                CheckResult(row["exercise"], row["passed"] == "1", row["reason"])
            )
            grades[key].hints[row["exercise"]] = int(row.get("hints_used") or 0)
    return list(grades.values())


def merge_csv(paths) -> list[NotebookGrade]:
    """The grades of several shards' CSVs as one run would give them: by student, then notebook.

    Raises
    ------
    ValueError
        If one student's notebook is in two of the files (shards that overlap).
    """
    merged: dict[tuple[str, str], tuple[NotebookGrade, str]] = {}
    for path in paths:
        for grade in read_csv(path):
            key = (grade.student, grade.notebook)
            if key in merged:
                raise ValueError(
                    f"{grade.student} / {grade.notebook} is in both {merged[key][1]} and {path}"
                )
            merged[key] = (grade, str(path))
    return [merged[key][0] for key in sorted(merged)]

"""Grade students' notebooks with nbval, so that editing a check cell, hanging or crashing cannot fake a grade.

For every submitted notebook, `graded_copy` makes the notebook that is run: the student's cells as they are,
but every check cell (found by the exercise it checks, ``check("name")``) put back exactly as in the
instructor's source, with the source's reference output — the fully passing one. A deleted check cell is put
back after the student's exercise cell. ``pytest --nbval-lax`` then re-runs the copy in a fresh kernel and
compares each check cell's new output with the reference: a check passes only if the student's code really
produces the same lines. A cell that runs too long is interrupted (``cell_timeout``), a whole notebook that
hangs is stopped (``notebook_timeout``); checks that did not run count as failed, and the table says why.

Student code runs with your permissions: grade in a throw-away account or container.
"""

from __future__ import annotations

import ast
import copy
import csv
import os
import re
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

from .edition import is_check_cell, notebook_paths

__all__ = [
    "nbval_command",
    "CheckResult",
    "NotebookGrade",
    "check_name",
    "graded_copy",
    "grade_notebook",
    "grade_folder",
    "format_table",
    "write_csv",
]

_CHECK_CALL = re.compile(r"""\bcheck\(\s*["']([A-Za-z_][A-Za-z0-9_]*)["']""")


def check_name(cell) -> str | None:
    """The exercise a check cell checks (``check("name")``), or None."""
    source = cell.source if isinstance(cell.source, str) else "".join(cell.source)
    found = _CHECK_CALL.search(source)
    return found.group(1) if found else None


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


def graded_copy(source_nb, submission_nb):
    """The notebook to run: the submission with the source's check cells (and outputs) restored.

    Returns ``(notebook, exercises)`` where ``exercises`` maps each check's exercise name to the index of its
    cell among the copy's code cells (what nbval calls "Cell N").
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
        if name in seen:
            continue
        at = len(cells)
        for i, cell in enumerate(cells):
            source = cell.source if isinstance(cell.source, str) else "".join(cell.source)
            if cell.cell_type == "code" and re.search(rf"^\s*def\s+{name}\s*\(", source, re.M):
                at = i + 1
        cells.insert(at, copy.deepcopy(ref))
    nb.cells = cells
    exercises, code_index = {}, 0
    for cell in nb.cells:
        if cell.cell_type == "code":
            if is_check_cell(cell) and check_name(cell) in reference:
                exercises[check_name(cell)] = code_index
            code_index += 1
    return nb, exercises


def _parse_junit(path):
    """{code cell index: (status, message)} with status "passed", "failed" or "skipped"."""
    cells = {}
    for case in ET.parse(path).iter("testcase"):
        match = re.search(r"Cell (\d+)$", case.get("name", ""))
        if not match:
            continue
        status, message = "passed", ""
        for tag in ("failure", "error", "skipped"):
            node = case.find(tag)
            if node is not None:
                status = "skipped" if tag == "skipped" else "failed"
                message = " ".join((node.get("message") or "").split())
                break
        cells[int(match.group(1))] = (status, message)
    return cells


def _reason(status, message):
    if status == "passed":
        return ""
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


def nbval_command(notebook, *, rootdir, cell_timeout, junitxml=None):
    """The command that checks a notebook with nbval: ``pytest --nbval-lax``, isolated from any project's
    pytest settings (no addopts, no warning filters, its own rootdir)."""
    cmd = [
        sys.executable,
        "-m",
        "pytest",
        "--nbval-lax",
        f"--nbval-cell-timeout={cell_timeout}",
        "-q",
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
    return [*cmd, str(notebook)]


def _run_nbval(nb, name, *, cell_timeout, notebook_timeout, workdir):
    import nbformat

    with tempfile.TemporaryDirectory(dir=workdir) as tmp:
        tmp = Path(tmp)
        target = tmp / name
        nbformat.write(nb, target)
        junit = tmp / "junit.xml"
        env = {**os.environ, "TPSKIN_VIEWER": "static"}
        cmd = nbval_command(target, rootdir=tmp, cell_timeout=cell_timeout, junitxml=junit)
        try:
            subprocess.run(
                cmd,
                cwd=tmp,
                env=env,
                capture_output=True,
                text=True,
                timeout=notebook_timeout,
                stdin=subprocess.DEVNULL,
                start_new_session=True,
            )
            stopped = False
        except subprocess.TimeoutExpired:
            stopped = True
        return (_parse_junit(junit) if junit.exists() else {}), stopped


def _code_cells(nb):
    return [c for c in nb.cells if c.cell_type == "code"]


def grade_notebook(
    source_path,
    submission_path,
    *,
    student="",
    cell_timeout=60,
    notebook_timeout=900,
    max_reruns=3,
    workdir=None,
) -> NotebookGrade:
    """Grade one submitted notebook against its source (see the module notes).

    When a cell kills the kernel (or hangs beyond an interrupt), nbval cannot run the cells after it; the
    grader then neutralises that cell and runs the notebook again (at most ``max_reruns`` times), so the
    checks after it are still graded. A check cell that kills the kernel fails, and later cells get
    tpskin's reference in its place.
    """
    import nbformat

    source_path, submission_path = Path(source_path), Path(submission_path)
    source_nb = nbformat.read(source_path, as_version=4)
    names = [check_name(c) for c in source_nb.cells if is_check_cell(c) and check_name(c)]
    grade = NotebookGrade(student, source_path.name)
    if not submission_path.exists():
        grade.problem = "missing"
        grade.checks = [CheckResult(n, False, "missing") for n in names]
        return grade
    try:
        submission = nbformat.read(submission_path, as_version=4)
    except (
        Exception
    ) as exc:  # any unreadable file is a 0 with a reason, never a crash of the grader
        grade.problem = f"unreadable ({type(exc).__name__})"
        grade.checks = [CheckResult(n, False, "unreadable") for n in names]
        return grade
    grade.warnings = _suspicious(submission)
    nb, exercises = graded_copy(source_nb, submission)
    by_cell = {index: name for name, index in exercises.items()}
    results: dict[str, CheckResult] = {}
    for attempt in range(max_reruns + 1):
        cells, stopped = _run_nbval(
            nb,
            source_path.name,
            cell_timeout=cell_timeout,
            notebook_timeout=notebook_timeout,
            workdir=workdir,
        )
        killer = next((i for i in sorted(cells) if _kills_kernel(*cells[i])), None)
        for index, name in by_cell.items():
            if name in results or index not in cells:
                continue
            if killer is not None and index > killer:
                continue  # not really run: graded on the next attempt
            status, message = cells[index]
            results[name] = CheckResult(name, status == "passed", _reason(status, message))
        if stopped:
            grade.problem = f"stopped after {notebook_timeout} s"
            break
        if killer is None or attempt == max_reruns:
            break
        code = _code_cells(nb)
        culprit = code[killer]
        if killer in by_cell:
            results[by_cell[killer]] = CheckResult(by_cell[killer], False, "kernel died")
            culprit.source = (
                f"import tpskin.exercises\n{by_cell[killer]} = "
                f"tpskin.exercises.get({by_cell[killer]!r}).reference"
                "  # the grader: this check killed the kernel"
            )
            culprit.outputs = []
        else:
            culprit.source = (
                "# the grader removed this cell: it killed the kernel (or hung beyond an interrupt)"
            )
        grade.warnings.append(f"code cell {killer} killed the kernel")
    default = "not run (notebook stopped)" if grade.problem else "not run"
    grade.checks = [results.get(n, CheckResult(n, False, default)) for n in names]
    return grade


def _submissions(folder):
    """(student, folder) pairs: one sub-folder per student, or the folder itself for a single student."""
    folder = Path(folder)
    subdirs = sorted(p for p in folder.iterdir() if p.is_dir() and not p.name.startswith("."))
    if notebook_paths(folder) or not subdirs:
        return [(folder.name, folder)]
    return [(p.name, p) for p in subdirs]


def grade_folder(
    submissions, source_dir, *, cell_timeout=60, notebook_timeout=900, notebooks=None, progress=None
) -> list[NotebookGrade]:
    """Grade every student's notebooks (``submissions/<student>/NN-topic.ipynb``)."""
    sources = notebook_paths(source_dir)
    if notebooks:
        sources = [p for p in sources if p.name in notebooks or p.stem in notebooks]
    grades = []
    for student, folder in _submissions(submissions):
        for source in sources:
            if not any(is_check_cell(c) for c in _read(source).cells):
                continue
            if progress:
                progress(f"grading {student} / {source.name}")
            grades.append(
                grade_notebook(
                    source,
                    folder / source.name,
                    student=student,
                    cell_timeout=cell_timeout,
                    notebook_timeout=notebook_timeout,
                )
            )
    return grades


def _read(path):
    import nbformat

    return nbformat.read(path, as_version=4)


def format_table(grades) -> str:
    """One line per student and notebook: score, then each failed check and why."""
    lines = [f"{'student':<16} {'notebook':<38} {'score':>7}  details", "-" * 100]
    for g in grades:
        failed = [f"{c.exercise} ({c.reason})" for c in g.checks if not c.passed]
        details = "; ".join(([g.problem] if g.problem else []) + failed) or "all checks pass"
        if g.warnings:
            details += "  ⚠ " + "; ".join(g.warnings[:3])
        lines.append(f"{g.student:<16} {g.notebook:<38} {g.score:>3}/{g.total:<3}  {details}")
    return "\n".join(lines)


def write_csv(grades, path):
    """A CSV with one row per student, notebook and exercise."""
    with open(path, "w", newline="", encoding="utf-8") as f:
        writer = csv.writer(f)
        writer.writerow(
            ["student", "notebook", "exercise", "passed", "reason", "notebook_problem", "warnings"]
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
                    ]
                )
    return path

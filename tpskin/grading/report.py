"""What grading gives: a grade per student and notebook, the table printed, the CSV written, read and merged."""

from __future__ import annotations

import csv
import os
from dataclasses import dataclass, field
from pathlib import Path

from .hints import hint_steps

__all__ = [
    "CheckResult",
    "NotebookGrade",
    "format_table",
    "write_csv",
    "read_csv",
    "merge_csv",
    "update_csv",
    "grade_changes",
]


@dataclass
class CheckResult:
    """One exercise's check: passed, or why not (`tpskin.grading.reasons`), with what the check said.

    ``diagnosis`` is the check's first ``↳`` line (the text after the arrow), ``cases_passed`` and
    ``cases_total`` its cases (visible and unseen) that passed and in all, None when not known (a check
    that did not run, a CSV of an earlier kit).

    >>> CheckResult("slerp", False, "wrong", "this looks like nlerp", 4, 5).detected
    False
    >>> CheckResult("slerp", False, "detected: tpskin's slerp called").detected
    True
    """

    exercise: str
    passed: bool
    reason: str = (
        ""  # empty when passed: "wrong", "not done", "ran too long (cell 4)", "missing"...
    )
    diagnosis: str = ""
    cases_passed: int | None = None
    cases_total: int | None = None

    @property
    def detected(self) -> bool:
        """Whether the check detected tampering or tpskin's own answer called (it then earns nothing)."""
        return self.reason.startswith("detected")

    @property
    def why(self) -> str:
        """The reason, the cases passed and the diagnosis in a few words ("" when the check passed).

        >>> CheckResult("slerp", False, "wrong", "this looks like nlerp", 4, 5).why
        'wrong, 4 of 5 cases: this looks like nlerp'
        """
        if self.passed:
            return ""
        text = self.reason
        if self.reason.startswith("wrong") and self.cases_total:
            text += f", {self.cases_passed} of {self.cases_total} cases"
        return text + (f": {self.diagnosis}" if self.diagnosis else "")


@dataclass
class NotebookGrade:
    """One student's notebook: its checks, what went wrong with the whole of it, warnings, hints used.

    >>> grade = NotebookGrade("ann", "00-a.ipynb", [CheckResult("f", True), CheckResult("g", False, "timeout")])
    >>> grade.score, grade.total
    (1, 2)
    """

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


def _steps_text(name):
    """The number of hint steps of the exercise ``name`` ("?" for one the kit no longer has)."""
    steps = hint_steps(name)
    return "?" if steps is None else steps


def format_table(grades) -> str:
    """One line per student and notebook: score, each failed check and why, warnings, hints used."""
    lines = [f"{'student':<16} {'notebook':<38} {'score':>7}  details", "-" * 100]
    for g in grades:
        failed = [f"{c.exercise} ({c.why})" for c in g.checks if not c.passed]
        details = "; ".join(([g.problem] if g.problem else []) + failed) or "all checks pass"
        if g.warnings:
            details += "  ⚠ " + "; ".join(g.warnings[:3])
        asked = [f"{name} {k}/{_steps_text(name)}" for name, k in g.hints.items() if k]
        if asked:
            details += "  hints used: " + ", ".join(asked)
        lines.append(f"{g.student:<16} {g.notebook:<38} {g.score:>3}/{g.total:<3}  {details}")
    return "\n".join(lines)


#: The class CSV's columns, one row per student, notebook and exercise; only ever added to at the end.
CSV_COLUMNS = (
    "student",
    "notebook",
    "exercise",
    "passed",
    "reason",
    "notebook_problem",
    "warnings",
    "seed",
    "hints_used",
    "diagnosis",
    "cases_passed",
    "cases_total",
)


def write_csv(grades, path):
    """A CSV with one row per student, notebook and exercise (and the seed of the unseen cases).

    ``hints_used``: the hint steps the student asked for (`hints_used`; 0: none); ``diagnosis``: the
    check's first ``↳`` line; ``cases_passed`` and ``cases_total``: its cases (empty when not known).
    Columns are only ever added at the end, so that readers of earlier CSVs still read them.
    """
    with open(path, "w", newline="", encoding="utf-8") as f:
        writer = csv.writer(f)
        writer.writerow(CSV_COLUMNS)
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
                        c.diagnosis,
                        "" if c.cases_passed is None else c.cases_passed,
                        "" if c.cases_total is None else c.cases_total,
                    ]
                )
    return path


def read_csv(path) -> list[NotebookGrade]:
    """The grades of a CSV written by `write_csv` (one row per student, notebook and exercise).

    A CSV of an earlier kit reads too: without the ``hints_used`` column as no hints used, without
    ``diagnosis`` and the case counts as none known.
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
                CheckResult(
                    row["exercise"],
                    row["passed"] == "1",
                    row["reason"],
                    row.get("diagnosis") or "",
                    _count(row.get("cases_passed")),
                    _count(row.get("cases_total")),
                )
            )
            grades[key].hints[row["exercise"]] = int(row.get("hints_used") or 0)
    return list(grades.values())


def _count(text):
    return int(text) if text else None


def merge_csv(paths, replace=False) -> list[NotebookGrade]:
    """The grades of several CSVs as one run would give them: by student, then notebook.

    Shards' CSVs never overlap. With ``replace=True`` they may: a student's notebook graded again
    (a re-grade) replaces the one of the earlier file, whole (one row per student and exercise, the
    newest: the later of ``paths``).

    Raises
    ------
    ValueError
        If one student's notebook is in two of the files and ``replace`` is False (shards that overlap).
    """
    merged: dict[tuple[str, str], tuple[NotebookGrade, str]] = {}
    for path in paths:
        for grade in read_csv(path):
            key = (grade.student, grade.notebook)
            if key in merged and not replace:
                raise ValueError(
                    f"{grade.student} / {grade.notebook} is in both {merged[key][1]} and {path}"
                )
            merged[key] = (grade, str(path))
    return [merged[key][0] for key in sorted(merged)]


def _state(check):
    return "passed" if check.passed else check.why


def grade_changes(old, new) -> list[str]:
    """What the grades ``new`` change in ``old`` (two lists of `NotebookGrade`), one line per change.

    >>> old = [NotebookGrade("ann", "03-r.ipynb", [CheckResult("slerp", False, "wrong")])]
    >>> grade_changes(old, [NotebookGrade("ann", "03-r.ipynb", [CheckResult("slerp", True)])])
    ['ann / 03-r.ipynb: slerp wrong → passed']
    """
    before = {(g.student, g.notebook): g for g in old}
    lines = []
    for g in new:
        where = f"{g.student} / {g.notebook}"
        was = before.get((g.student, g.notebook))
        if was is None:
            lines.append(f"{where}: added ({g.score}/{g.total})")
            continue
        states = {c.exercise: _state(c) for c in was.checks}
        changed = [
            f"{c.exercise} {states.get(c.exercise, 'not graded')} → {_state(c)}"
            for c in g.checks
            if states.get(c.exercise) != _state(c)
        ]
        changed += [
            f"{name} {state} → not graded"
            for name, state in states.items()
            if name not in {c.exercise for c in g.checks}
        ]
        if was.problem != g.problem:
            changed.append(f"{was.problem or 'no problem'} → {g.problem or 'no problem'}")
        lines += [f"{where}: {text}" for text in changed] or [
            f"{where}: unchanged ({g.score}/{g.total})"
        ]
    return lines


def update_csv(path, grades) -> list[str]:
    """Put newly graded notebooks (``grades``, `NotebookGrade`) into the class CSV ``path``, in place.

    Each student's notebook in ``grades`` replaces its rows in the CSV (one row per student and
    exercise, the newest); the others stay as they are, in the order of `merge_csv`. The file is
    replaced at once (written beside it, then renamed). Returns what changed, one line each
    (`grade_changes`: ``"ann / 03-rotations.ipynb: slerp wrong → passed"``).
    """
    path = Path(path)
    old = read_csv(path)
    merged = {(g.student, g.notebook): g for g in old}
    merged.update({(g.student, g.notebook): g for g in grades})
    partial = path.with_name(path.name + ".partial")
    write_csv([merged[key] for key in sorted(merged)], partial)
    os.replace(partial, path)
    return grade_changes(old, grades)

"""What grading gives: a grade per student and notebook, the table printed, the CSV written, read and merged."""

from __future__ import annotations

import csv
from dataclasses import dataclass, field

from .hints import hint_steps

__all__ = [
    "CheckResult",
    "NotebookGrade",
    "format_table",
    "write_csv",
    "read_csv",
    "merge_csv",
]


@dataclass
class CheckResult:
    """One exercise's check: passed, or why not (`tpskin.grading.reasons`)."""

    exercise: str
    passed: bool
    reason: str = ""  # empty when passed: "wrong output", "timeout", "kernel died", "not run", ...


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
        failed = [f"{c.exercise} ({c.reason})" for c in g.checks if not c.passed]
        details = "; ".join(([g.problem] if g.problem else []) + failed) or "all checks pass"
        if g.warnings:
            details += "  ⚠ " + "; ".join(g.warnings[:3])
        asked = [f"{name} {k}/{_steps_text(name)}" for name, k in g.hints.items() if k]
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

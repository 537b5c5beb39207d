"""A gradebook from a class's grades: one row per student, and the files Moodle and Canvas import.

`gradebook` turns the grader's results (one `tpskin.grading.NotebookGrade` per student and notebook)
into one `GradebookRow` per student: the points of each exercise (an `tpskin.grading.assignment.Assignment`
gives them, 1 per check otherwise; with partial credit, the share of its cases a check passed), per
notebook, the total and the percentage, the late penalty, the final points. Three files are written
from the rows:

``gradebook.csv`` (`write_gradebook`)
    ``student, points, max_points, percent, days_late, late_factor, final, final_percent, flags``,
    then one column per notebook (its points), then one per exercise (``<notebook>/<exercise>``).
``moodle.csv`` (`write_moodle`)
    For Moodle's *Import grades from a CSV file*: a header row, then one row per student with the
    columns ``Username`` (or ``Email address`` when a roster gives it), the assignment's name (the
    final points) and ``Feedback`` (one line saying what was graded). In the import form, map
    *Identify user by* from that first column to *username* (or *email*), and the assignment's column
    to the grade item.
``canvas.csv`` (`write_canvas`)
    For Canvas's *Gradebook → Import*: the columns ``Student, ID, SIS User ID, SIS Login ID,
    Section`` Canvas requires, then one column named after the assignment; the second row is
    ``Points Possible``. Canvas finds each student by ``SIS Login ID`` (the submission's folder name,
    or the roster's ``login``) or ``ID``/``SIS User ID`` when the roster gives them.

A roster (`read_roster`) maps the submission folders' names to what the learning platform knows:
a CSV with a ``student`` column (the folder's name) and any of ``name``, ``email``, ``login``,
``id``, ``sis_id``, ``section``.
"""

from __future__ import annotations

import csv
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

__all__ = [
    "GradebookRow",
    "gradebook",
    "check_points",
    "write_gradebook",
    "read_roster",
    "write_moodle",
    "write_canvas",
]

_ROSTER_COLUMNS = ("name", "email", "login", "id", "sis_id", "section")


@dataclass(frozen=True)
class GradebookRow:
    """One student's grade.

    Attributes
    ----------
    student : str
        The submission folder's name.
    points, max_points : float
        The points earned before any late penalty, and the points the assignment offers.
    days_late : int
        Whole days past the deadline (0: on time, within the grace, or no deadline).
    late_factor : float
        The share of the points kept (1.0 on time).
    by_notebook : dict of str to float
        The points of each notebook.
    by_exercise : dict of (str, str) to float
        The points of each ``(notebook, exercise)``.
    flags : tuple of str
        What the instructor should look at: ``tampering``, ``late``, ``similar to <student>``.
    """

    student: str
    points: float
    max_points: float
    days_late: int = 0
    late_factor: float = 1.0
    by_notebook: dict[str, float] = field(default_factory=dict)
    by_exercise: dict[tuple[str, str], float] = field(default_factory=dict)
    flags: tuple[str, ...] = ()

    @property
    def percent(self) -> float:
        return 100.0 * self.points / self.max_points if self.max_points else 0.0

    @property
    def final(self) -> float:
        """The points after the late penalty."""
        return self.points * self.late_factor

    @property
    def final_percent(self) -> float:
        return 100.0 * self.final / self.max_points if self.max_points else 0.0


def check_points(check, points: float, *, partial: bool) -> float:
    """The points a check earns: all when it passes; with ``partial``, its share of passed cases.

    A check carries ``passed`` and, when the grader counted them, ``cases_passed`` and
    ``cases_total``. A check detected as tampering (or calling tpskin's own answer) earns nothing,
    partial credit or not.

    >>> from types import SimpleNamespace as C
    >>> check_points(C(passed=False, cases_passed=4, cases_total=5, detected=False), 2.0, partial=True)
    1.6
    >>> check_points(C(passed=False, cases_passed=4, cases_total=5, detected=False), 2.0, partial=False)
    0.0
    """
    if check.passed:
        return points
    passed, total = getattr(check, "cases_passed", None), getattr(check, "cases_total", None)
    if not partial or getattr(check, "detected", False) or not total or passed is None:
        return 0.0
    return points * passed / total


def gradebook(
    grades: Iterable,
    assignment=None,
    *,
    submitted: Mapping | None = None,
    flags: Mapping[str, Iterable[str]] | None = None,
) -> list[GradebookRow]:
    """One row per student from their notebooks' grades.

    Parameters
    ----------
    grades : iterable of NotebookGrade
        The grader's results (``student``, ``notebook``, ``checks``; each check ``exercise``,
        ``passed`` and, for partial credit, ``cases_passed``/``cases_total``).
    assignment : tpskin.grading.assignment.Assignment, optional
        Points per exercise, partial credit, the deadline; without it every check is worth 1 and no
        submission is late. Grades of notebooks outside the assignment are left out.
    submitted : mapping of str to datetime, optional
        When each student handed in (for the late policy).
    flags : mapping of str to iterable of str, optional
        Extra flags per student (similar solutions, say); ``tampering`` is added by itself when a
        check was detected, ``late`` when the submission is.

    Returns
    -------
    list of GradebookRow
        Sorted by student.
    """
    submitted = submitted or {}
    flags = flags or {}
    by_student: dict[str, list] = {}
    for grade in grades:
        if assignment is None or grade.notebook in assignment.notebooks:
            by_student.setdefault(grade.student, []).append(grade)
    rows = []
    for student in sorted(by_student):
        rows.append(
            _row(
                student,
                by_student[student],
                assignment,
                submitted.get(student),
                flags.get(student, ()),
            )
        )
    return rows


def _row(student, grades, assignment, submitted, extra_flags):
    partial = bool(assignment and assignment.partial_credit)
    by_exercise, by_notebook, offered = {}, {}, 0.0
    detected = False
    for grade in sorted(grades, key=lambda g: g.notebook):
        for check in grade.checks:
            worth = assignment.points_for(check.exercise) if assignment else 1.0
            earned = check_points(check, worth, partial=partial)
            by_exercise[grade.notebook, check.exercise] = earned
            by_notebook[grade.notebook] = by_notebook.get(grade.notebook, 0.0) + earned
            offered += worth
            detected |= bool(getattr(check, "detected", False))
    days = assignment.days_late(submitted) if assignment else 0
    factor = assignment.late_factor(submitted) if assignment else 1.0
    flagged = (["tampering"] if detected else []) + ([f"late {days} d"] if days else [])
    return GradebookRow(
        student,
        points=sum(by_exercise.values()),
        max_points=offered,
        days_late=days,
        late_factor=factor,
        by_notebook=by_notebook,
        by_exercise=by_exercise,
        flags=tuple(flagged + list(extra_flags)),
    )


def _fmt(x: float) -> str:
    """Points as the platforms read them: ``3``, ``2.5``, ``1.33`` (two decimals at most)."""
    return f"{x:.2f}".rstrip("0").rstrip(".") if x == x else ""


def write_gradebook(rows: list[GradebookRow], path) -> Path:
    """The class's gradebook as a CSV (columns in the module's documentation)."""
    notebooks = sorted({nb for r in rows for nb in r.by_notebook})
    exercises = sorted({key for r in rows for key in r.by_exercise})
    head = ["student", "points", "max_points", "percent", "days_late", "late_factor", "final"]
    head += ["final_percent", "flags", *notebooks, *(f"{nb}/{ex}" for nb, ex in exercises)]
    with open(path, "w", newline="", encoding="utf-8") as f:
        writer = csv.writer(f)
        writer.writerow(head)
        for r in rows:
            writer.writerow(
                [r.student, _fmt(r.points), _fmt(r.max_points), _fmt(r.percent), r.days_late]
                + [_fmt(r.late_factor), _fmt(r.final), _fmt(r.final_percent), "; ".join(r.flags)]
                + [_fmt(r.by_notebook.get(nb, 0.0)) for nb in notebooks]
                + [_fmt(r.by_exercise[key]) if key in r.by_exercise else "" for key in exercises]
            )
    return Path(path)


def read_roster(path) -> dict[str, dict[str, str]]:
    """``{student: {column: value}}`` from a roster CSV (a ``student`` column and any of
    ``name, email, login, id, sis_id, section``).

    Raises
    ------
    ValueError
        Naming the file and line: no ``student`` column, an empty or repeated student, a column the
        roster does not know.
    """
    roster = {}
    with open(path, newline="", encoding="utf-8") as f:
        reader = csv.DictReader(f)
        columns = reader.fieldnames or []
        if "student" not in columns:
            raise ValueError(f"{path}: line 1: a roster needs a 'student' column (got {columns})")
        unknown = sorted(set(columns) - {"student", *_ROSTER_COLUMNS})
        if unknown:
            raise ValueError(
                f"{path}: line 1: unknown column(s) {unknown}; a roster has {list(_ROSTER_COLUMNS)}"
            )
        for row in reader:
            student = (row["student"] or "").strip()
            if not student or student in roster:
                what = "no student" if not student else f"{student} is listed twice"
                raise ValueError(f"{path}: line {reader.line_num}: {what}")
            roster[student] = {k: (row.get(k) or "").strip() for k in _ROSTER_COLUMNS}
    return roster


def _missing_from_roster(rows, roster):
    missing = [r.student for r in rows if r.student not in roster]
    if missing:
        raise ValueError(
            f"the roster has no line for {missing}: add them, or grade without a roster"
        )


def write_moodle(rows, path, *, name: str, roster: Mapping | None = None) -> Path:
    """Moodle's grade import file: who (``Username`` or ``Email address``), the grade, feedback.

    With a roster whose every student has an ``email``, the first column is ``Email address``;
    otherwise ``Username`` (the roster's ``login``, or the submission folder's name).
    """
    if roster is not None:
        _missing_from_roster(rows, roster)
    by_email = roster is not None and all(roster[r.student]["email"] for r in rows)
    with open(path, "w", newline="", encoding="utf-8") as f:
        writer = csv.writer(f)
        writer.writerow(["Email address" if by_email else "Username", name, "Feedback"])
        for r in rows:
            who = roster[r.student]["email"] if by_email else _login(r.student, roster)
            note = f"{_fmt(r.points)}/{_fmt(r.max_points)} points"
            if r.days_late:
                note += f", {r.days_late} day(s) late: x{_fmt(r.late_factor)}"
            writer.writerow([who, _fmt(r.final), note])
    return Path(path)


def _login(student, roster):
    if roster is None:
        return student
    return roster[student]["login"] or student


def write_canvas(rows, path, *, name: str, roster: Mapping | None = None) -> Path:
    """Canvas's gradebook import file: its five identity columns, the assignment, Points Possible."""
    if roster is not None:
        _missing_from_roster(rows, roster)
    offered = max((r.max_points for r in rows), default=0.0)
    with open(path, "w", newline="", encoding="utf-8") as f:
        writer = csv.writer(f)
        writer.writerow(["Student", "ID", "SIS User ID", "SIS Login ID", "Section", name])
        writer.writerow(["Points Possible", "", "", "", "", _fmt(offered)])
        for r in rows:
            who = roster[r.student] if roster is not None else {}
            writer.writerow(
                [
                    who.get("name") or r.student,
                    who.get("id", ""),
                    who.get("sis_id", ""),
                    _login(r.student, roster),
                    who.get("section", ""),
                    _fmt(r.final),
                ]
            )
    return Path(path)

"""An assignment: which notebooks are graded, the points of each exercise, the deadline and the late policy.

An instructor keeps one TOML file per assignment in the course's repository and grades with
``tpskin grade --assignment FILE``. Every key but ``notebooks`` is optional::

    name = "TP: animate the character"
    notebooks = ["06-smooth-skinning.ipynb", "11-tp-animate-the-character.ipynb"]
    partial_credit = true           # a check passing 4 of its 5 cases earns 4/5 of its points
    deadline = 2027-01-15T23:59:00+01:00

    [points]                        # per exercise; every other check of the notebooks: 1 point
    linear_blend_skinning = 3
    pose_character = 4

    [late]
    penalty_per_day = 0.1           # the share of the points lost per day late (a started day counts)
    max_days = 5                    # later than that: no points
    grace_minutes = 10              # a submission this late is on time
    # submission_times = "times.csv"   # columns student, submitted_at (ISO 8601); otherwise the
                                       # newest notebook's modification time in the student's folder

Notebooks outside ``notebooks`` are neither graded nor mentioned. A deadline without a UTC offset
is read in the grading machine's local time zone. ``docs/assignment-tp.toml`` is the kit's TP as an
assignment, ready to copy (the README's instructor section walks through a grading day with it).
"""

from __future__ import annotations

import csv
import math
import sys
from dataclasses import dataclass, field
from datetime import datetime, timedelta
from pathlib import Path


def _toml():
    """Python's TOML reader (3.11 on); on 3.10, the ``tomli`` package it came from."""
    if sys.version_info >= (3, 11):
        import tomllib

        return tomllib
    try:  # pragma: no cover
        import tomli
    except ImportError:  # pragma: no cover
        raise AssignmentError(
            "reading an assignment file on Python 3.10 needs the tomli package: pip install tomli"
        ) from None
    return tomli  # pragma: no cover


__all__ = [
    "AssignmentError",
    "LatePolicy",
    "Assignment",
    "read_assignment",
    "read_submission_times",
    "folder_submission_time",
]

_KEYS = {"name", "notebooks", "partial_credit", "deadline", "points", "late"}
_LATE_KEYS = {"penalty_per_day", "max_days", "grace_minutes", "submission_times"}


class AssignmentError(ValueError):
    """An assignment file that cannot be used: says which file and which key (or line)."""


@dataclass(frozen=True)
class LatePolicy:
    """What a late submission loses.

    Attributes
    ----------
    penalty_per_day : float
        The share of the points lost per day late, a started day counting whole (0: no penalty).
    max_days : float or None
        Later than this many days, the submission earns nothing (None: never).
    grace_minutes : float
        A submission at most this late is on time.
    submission_times : Path or None
        A CSV of ``student, submitted_at`` (ISO 8601) that says when each student handed in; None:
        the newest notebook's modification time in the student's folder (`folder_submission_time`).
    """

    penalty_per_day: float = 0.0
    max_days: float | None = None
    grace_minutes: float = 0.0
    submission_times: Path | None = None


@dataclass(frozen=True)
class Assignment:
    """What `read_assignment` reads (see the module's documentation for the file)."""

    notebooks: tuple[str, ...]
    name: str = "assignment"
    points: dict[str, float] = field(default_factory=dict)
    partial_credit: bool = False
    deadline: datetime | None = None
    late: LatePolicy = LatePolicy()
    path: Path | None = None

    def points_for(self, exercise: str) -> float:
        """The points an exercise's check is worth (1 unless the file says otherwise)."""
        return float(self.points.get(exercise, 1.0))

    def check_exercises(self, exercises) -> None:
        """Refuse points given to an exercise that none of the assignment's notebooks checks.

        Raises
        ------
        AssignmentError
            Naming the file, the exercise and the exercises the notebooks have.
        """
        unknown = sorted(set(self.points) - set(exercises))
        if unknown:
            _fail(
                self.path or self.name,
                f"[points] names {unknown}, which no notebook of the assignment checks "
                f"(they check {sorted(exercises)})",
            )

    def days_late(self, submitted: datetime | None) -> int:
        """Whole days late (a started day counts; 0 when on time, within the grace or unknown).

        >>> a = Assignment(("x.ipynb",), deadline=datetime(2027, 1, 15, 12))
        >>> [a.days_late(datetime(2027, 1, 15, 12) + timedelta(hours=h)) for h in (-1, 0, 1, 24, 25)]
        [0, 0, 1, 1, 2]
        """
        if self.deadline is None or submitted is None:
            return 0
        late = _aware(submitted) - _aware(self.deadline)
        if late <= timedelta(minutes=self.late.grace_minutes):
            return 0
        return math.ceil(late / timedelta(days=1))

    def late_factor(self, submitted: datetime | None) -> float:
        """The share of the points a submission keeps: ``1 - penalty_per_day * days``, at least 0.

        >>> a = Assignment(("x.ipynb",), deadline=datetime(2027, 1, 15),
        ...                late=LatePolicy(penalty_per_day=0.25, max_days=2))
        >>> [a.late_factor(datetime(2027, 1, d, 6)) for d in (14, 15, 16, 17)]
        [1.0, 0.75, 0.5, 0.0]
        """
        days = self.days_late(submitted)
        if days == 0:
            return 1.0
        if self.late.max_days is not None and days > self.late.max_days:
            return 0.0
        return max(0.0, 1.0 - self.late.penalty_per_day * days)


def _aware(moment):
    """``moment`` with a time zone: a naive one is the machine's local time."""
    return moment if moment.tzinfo is not None else moment.astimezone()


def _fail(path, message):
    raise AssignmentError(f"{path}: {message}")


def _number(path, key, value, *, low=0.0):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not value >= low:
        _fail(path, f"{key} must be a number at least {low:g}, got {value!r}")
    return float(value)


def read_assignment(path, *, known_notebooks=None) -> Assignment:
    """Read an assignment file (TOML; the module's documentation shows every key).

    Parameters
    ----------
    path : str or Path
        The file.
    known_notebooks : iterable of str, optional
        The kit's notebook names: a name in ``notebooks`` that is not one of them is refused.

    Returns
    -------
    Assignment

    Raises
    ------
    AssignmentError
        Naming the file and the key (or, for a TOML syntax error, the line and column): a missing
        or empty ``notebooks``, an unknown key, a notebook the kit does not have, points that are
        not non-negative numbers, a deadline that is not a date and time, a negative penalty.
    """
    path = Path(path)
    toml = _toml()
    try:
        data = toml.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        _fail(path, f"cannot read the assignment ({exc.strerror or exc})")
    except toml.TOMLDecodeError as exc:
        _fail(path, f"not valid TOML: {exc}")
    unknown = sorted(set(data) - _KEYS)
    if unknown:
        _fail(path, f"unknown key(s) {unknown}; an assignment has {sorted(_KEYS)}")
    notebooks = data.get("notebooks")
    if (
        not isinstance(notebooks, list)
        or not notebooks
        or not all(isinstance(n, str) for n in notebooks)
    ):
        _fail(
            path,
            'notebooks must be a non-empty list of notebook names, e.g. ["06-smooth-skinning.ipynb"]',
        )
    if known_notebooks is not None:
        known = set(known_notebooks)
        for name in notebooks:
            if name not in known:
                _fail(path, f"notebooks: the kit has no notebook {name!r} (it has {sorted(known)})")
    if len(set(notebooks)) != len(notebooks):
        _fail(path, f"notebooks: a notebook is listed twice ({notebooks})")
    points = data.get("points", {})
    if not isinstance(points, dict):
        _fail(path, "[points] must be a table of exercise = points")
    points = {name: _number(path, f"points.{name}", value) for name, value in points.items()}
    deadline = data.get("deadline")
    if deadline is not None and not isinstance(deadline, datetime):
        _fail(
            path,
            f"deadline must be a date and time (e.g. 2027-01-15T23:59:00+01:00), got {deadline!r}",
        )
    partial = data.get("partial_credit", False)
    if not isinstance(partial, bool):
        _fail(path, f"partial_credit must be true or false, got {partial!r}")
    name = data.get("name", path.stem)
    if not isinstance(name, str) or not name.strip():
        _fail(path, f"name must be a non-empty string, got {name!r}")
    return Assignment(
        notebooks=tuple(notebooks),
        name=name,
        points=points,
        partial_credit=partial,
        deadline=deadline,
        late=_late_policy(path, data.get("late", {})),
        path=path,
    )


def _late_policy(path, table) -> LatePolicy:
    if not isinstance(table, dict):
        _fail(path, "[late] must be a table")
    unknown = sorted(set(table) - _LATE_KEYS)
    if unknown:
        _fail(path, f"unknown key(s) {unknown} in [late]; it has {sorted(_LATE_KEYS)}")
    penalty = _number(path, "late.penalty_per_day", table.get("penalty_per_day", 0.0))
    max_days = table.get("max_days")
    max_days = None if max_days is None else _number(path, "late.max_days", max_days)
    grace = _number(path, "late.grace_minutes", table.get("grace_minutes", 0.0))
    times = table.get("submission_times")
    if times is not None:
        if not isinstance(times, str):
            _fail(path, f"late.submission_times must be a file name, got {times!r}")
        times = (path.parent / times).resolve()
    return LatePolicy(penalty, max_days, grace, times)


def read_submission_times(path) -> dict[str, datetime]:
    """``{student: submitted_at}`` from a CSV with the columns ``student`` and ``submitted_at``.

    Raises
    ------
    AssignmentError
        Naming the file and line of a missing column, an empty student or a time that is not
        ISO 8601, or a student listed twice.
    """
    path = Path(path)
    times = {}
    try:
        with open(path, newline="", encoding="utf-8") as f:
            reader = csv.DictReader(f)
            missing = {"student", "submitted_at"} - set(reader.fieldnames or ())
            if missing:
                _fail(
                    path,
                    f"line 1: the columns student and submitted_at are needed; missing {sorted(missing)}",
                )
            for row in reader:
                line = reader.line_num
                student = (row["student"] or "").strip()
                if not student:
                    _fail(path, f"line {line}: no student")
                if student in times:
                    _fail(path, f"line {line}: {student} is listed twice")
                try:
                    times[student] = datetime.fromisoformat((row["submitted_at"] or "").strip())
                except ValueError:
                    _fail(
                        path,
                        f"line {line}: {row['submitted_at']!r} is not an ISO 8601 date and time",
                    )
    except OSError as exc:
        _fail(path, f"cannot read the submission times ({exc.strerror or exc})")
    return times


def folder_submission_time(folder, notebooks) -> datetime | None:
    """When a student handed in: the newest modification time of their assignment's notebooks.

    None when the folder holds none of them.
    """
    folder = Path(folder)
    stamps = [(folder / n).stat().st_mtime for n in notebooks if (folder / n).is_file()]
    return datetime.fromtimestamp(max(stamps)).astimezone() if stamps else None

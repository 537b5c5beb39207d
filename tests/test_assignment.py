"""Assignment files: what they say, and a clear error for each way they can be wrong."""

from datetime import datetime, timedelta, timezone
from pathlib import Path

import pytest

from tpskin.edition import notebook_paths
from tpskin.grading.assignment import (
    Assignment,
    AssignmentError,
    LatePolicy,
    folder_submission_time,
    read_assignment,
    read_submission_times,
)

ROOT = Path(__file__).resolve().parents[1]
KIT = [p.name for p in notebook_paths(ROOT / "notebooks")]


def _write(tmp_path, text, name="a.toml"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_the_kits_tp_assignment_reads_and_names_real_notebooks_and_exercises():
    from tpskin import exercises

    a = read_assignment(ROOT / "docs" / "assignment-tp.toml", known_notebooks=KIT)
    assert "11-tp-animate-the-character.ipynb" in a.notebooks and a.partial_credit
    assert a.deadline.tzinfo is not None
    a.check_exercises(exercises.names())
    assert a.points_for("pose_character") == 4.0 and a.points_for("slerp") == 1.0


def test_the_defaults(tmp_path):
    a = read_assignment(
        _write(tmp_path, 'notebooks = ["03-rotations.ipynb"]\n'), known_notebooks=KIT
    )
    assert a == Assignment(("03-rotations.ipynb",), name="a", path=tmp_path / "a.toml")
    assert a.late_factor(datetime.now()) == 1.0 and a.days_late(None) == 0


@pytest.mark.parametrize(
    "text, says",
    [
        ('notebooks = ["03-rotations.ipynb"\n', "not valid TOML"),
        ("name = 'x'\n", "notebooks must be a non-empty list"),
        ("notebooks = []\n", "notebooks must be a non-empty list"),
        ('notebooks = ["03-rotation.ipynb"]\n', "the kit has no notebook '03-rotation.ipynb'"),
        ('notebooks = ["03-rotations.ipynb", "03-rotations.ipynb"]\n', "listed twice"),
        (
            'notebooks = ["03-rotations.ipynb"]\ndeadlin = 2027-01-01T00:00:00Z\n',
            "unknown key(s) ['deadlin']",
        ),
        (
            'notebooks = ["03-rotations.ipynb"]\ndeadline = "friday"\n',
            "deadline must be a date and time",
        ),
        (
            'notebooks = ["03-rotations.ipynb"]\npartial_credit = "yes"\n',
            "partial_credit must be true or false",
        ),
        (
            'notebooks = ["03-rotations.ipynb"]\n[points]\nslerp = -1\n',
            "points.slerp must be a number",
        ),
        (
            'notebooks = ["03-rotations.ipynb"]\n[points]\nslerp = true\n',
            "points.slerp must be a number",
        ),
        (
            'notebooks = ["03-rotations.ipynb"]\n[late]\npenalty = 0.1\n',
            "unknown key(s) ['penalty'] in [late]",
        ),
        (
            'notebooks = ["03-rotations.ipynb"]\n[late]\nmax_days = "two"\n',
            "late.max_days must be a number",
        ),
    ],
)
def test_a_wrong_file_says_which_file_and_what(tmp_path, text, says):
    path = _write(tmp_path, text)
    with pytest.raises(AssignmentError) as info:
        read_assignment(path, known_notebooks=KIT)
    assert str(info.value).startswith(f"{path}: ") and says in str(info.value)


def test_a_missing_file_and_points_for_an_exercise_no_notebook_checks(tmp_path):
    with pytest.raises(AssignmentError, match="cannot read the assignment"):
        read_assignment(tmp_path / "nope.toml")
    a = read_assignment(
        _write(tmp_path, 'notebooks = ["03-rotations.ipynb"]\n[points]\nslerpp = 2\n')
    )
    with pytest.raises(AssignmentError, match=r"\[points\] names \['slerpp'\]"):
        a.check_exercises({"slerp", "rotation_matrix", "rotate_about"})


def test_days_late_count_started_days_after_the_grace():
    deadline = datetime(2027, 1, 15, 23, 59, tzinfo=timezone(timedelta(hours=1)))
    a = Assignment(("x",), deadline=deadline, late=LatePolicy(0.1, max_days=2, grace_minutes=10))
    at = [deadline + timedelta(minutes=m) for m in (-60, 10, 11, 24 * 60, 24 * 60 + 1, 3 * 24 * 60)]
    assert [a.days_late(t) for t in at] == [0, 0, 1, 1, 2, 3]
    assert [round(a.late_factor(t), 6) for t in at] == [1.0, 1.0, 0.9, 0.9, 0.8, 0.0]
    utc = deadline.astimezone(timezone.utc) + timedelta(hours=2)  # the same moment in another zone
    assert a.days_late(utc) == 1


def test_submission_times_from_a_csv_and_from_the_files(tmp_path):
    times = _write(
        tmp_path,
        "student,submitted_at\nann,2027-01-15T10:00:00+01:00\nbob,2027-01-16T09:00\n",
        "t.csv",
    )
    read = read_submission_times(times)
    assert read["ann"] == datetime(2027, 1, 15, 10, tzinfo=timezone(timedelta(hours=1)))
    assert read["bob"] == datetime(2027, 1, 16, 9)
    bad = _write(tmp_path, "student,submitted_at\nann,yesterday\n", "bad.csv")
    with pytest.raises(AssignmentError, match=r"bad.csv: line 2: 'yesterday' is not an ISO 8601"):
        read_submission_times(bad)
    twice = _write(tmp_path, "student,submitted_at\nann,2027-01-01\nann,2027-01-02\n", "twice.csv")
    with pytest.raises(AssignmentError, match="line 3: ann is listed twice"):
        read_submission_times(twice)
    with pytest.raises(AssignmentError, match="line 1: the columns student and submitted_at"):
        read_submission_times(_write(tmp_path, "who,when\n", "cols.csv"))
    folder = tmp_path / "ann"
    folder.mkdir()
    assert folder_submission_time(folder, ["03-rotations.ipynb"]) is None
    (folder / "03-rotations.ipynb").write_text("{}")
    assert abs(
        folder_submission_time(folder, ["03-rotations.ipynb"]) - datetime.now().astimezone()
    ) < timedelta(minutes=5)


def test_a_submission_times_file_is_found_beside_the_assignment(tmp_path):
    a = read_assignment(
        _write(tmp_path, 'notebooks = ["03-rotations.ipynb"]\n[late]\nsubmission_times = "t.csv"\n')
    )
    assert a.late.submission_times == (tmp_path / "t.csv").resolve()

"""The gradebook: totals, partial credit, the late policy, and files as Moodle and Canvas import them."""

import csv
from datetime import datetime, timedelta, timezone
from types import SimpleNamespace

import pytest

from tpskin.grading.assignment import Assignment, LatePolicy
from tpskin.grading.gradebook import (
    gradebook,
    read_roster,
    write_canvas,
    write_gradebook,
    write_moodle,
)

DEADLINE = datetime(2027, 1, 15, 23, 59, tzinfo=timezone.utc)


def _check(exercise, passed, cases=None, detected=False):
    got, total = cases or (None, None)
    return SimpleNamespace(
        exercise=exercise, passed=passed, cases_passed=got, cases_total=total, detected=detected
    )


def _grade(student, notebook, *checks):
    return SimpleNamespace(student=student, notebook=notebook, checks=list(checks))


def _class():
    return [
        _grade("ann", "03.ipynb", _check("rotation_matrix", True), _check("slerp", True, (5, 5))),
        _grade("ann", "06.ipynb", _check("lbs", True)),
        _grade("bob", "03.ipynb", _check("rotation_matrix", True), _check("slerp", False, (4, 5))),
        _grade("bob", "06.ipynb", _check("lbs", False, (0, 3))),
        _grade("cy", "03.ipynb", _check("rotation_matrix", False, (2, 2), detected=True),
               _check("slerp", False, (0, 5))),
        _grade("cy", "06.ipynb", _check("lbs", True)),
        _grade("cy", "10.ipynb", _check("ffd", True)),  # not in the assignment
    ]  # fmt: skip


ASSIGNMENT = Assignment(
    ("03.ipynb", "06.ipynb"),
    name="TP",
    points={"lbs": 3},
    partial_credit=True,
    deadline=DEADLINE,
    late=LatePolicy(penalty_per_day=0.25, max_days=3),
)


def test_points_totals_and_partial_credit():
    rows = {r.student: r for r in gradebook(_class(), ASSIGNMENT)}
    assert sorted(rows) == ["ann", "bob", "cy"]
    assert rows["ann"].points == rows["ann"].max_points == 5.0 and rows["ann"].percent == 100.0
    assert rows["bob"].by_exercise == {
        ("03.ipynb", "rotation_matrix"): 1.0,
        ("03.ipynb", "slerp"): pytest.approx(0.8),
        ("06.ipynb", "lbs"): 0.0,
    }
    assert rows["bob"].by_notebook == {"03.ipynb": pytest.approx(1.8), "06.ipynb": 0.0}
    # a detected check earns nothing even with partial credit, and flags the student
    assert rows["cy"].by_exercise["03.ipynb", "rotation_matrix"] == 0.0
    assert rows["cy"].flags == ("tampering",) and rows["cy"].points == 3.0
    assert "10.ipynb" not in rows["cy"].by_notebook  # outside the assignment: not mentioned
    plain = {
        r.student: r for r in gradebook(_class())
    }  # no assignment: 1 per check, all or nothing
    assert plain["bob"].points == 1.0 and plain["cy"].max_points == 4.0


def test_the_late_policy_applies_to_the_final_points_only():
    submitted = {"ann": DEADLINE + timedelta(hours=30), "bob": DEADLINE - timedelta(days=1)}
    rows = {r.student: r for r in gradebook(_class(), ASSIGNMENT, submitted=submitted)}
    assert rows["ann"].days_late == 2 and rows["ann"].late_factor == 0.5
    assert (
        rows["ann"].points == 5.0 and rows["ann"].final == 2.5 and rows["ann"].final_percent == 50.0
    )
    assert "late 2 d" in rows["ann"].flags and rows["bob"].days_late == 0
    very = gradebook(_class(), ASSIGNMENT, submitted={"ann": DEADLINE + timedelta(days=3, hours=1)})
    assert very[0].final == 0.0


def _read(path):
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.reader(f))


def test_the_gradebook_csv_has_a_row_per_student_and_a_column_per_notebook_and_exercise(tmp_path):
    flags = {"bob": ["similar to cy"], "cy": ["similar to bob"]}
    rows = gradebook(_class(), ASSIGNMENT, flags=flags)
    table = _read(write_gradebook(rows, tmp_path / "gradebook.csv"))
    assert table[0] == [
        "student", "points", "max_points", "percent", "days_late", "late_factor", "final",
        "final_percent", "flags", "03.ipynb", "06.ipynb",
        "03.ipynb/rotation_matrix", "03.ipynb/slerp", "06.ipynb/lbs",
    ]  # fmt: skip
    assert table[2] == [
        "bob",
        "1.8",
        "5",
        "36",
        "0",
        "1",
        "1.8",
        "36",
        "similar to cy",
        "1.8",
        "0",
        "1",
        "0.8",
        "0",
    ]
    assert table[3][8] == "tampering; similar to bob" and len(table) == 4


# The platforms' import formats, as their documentation describes them:
# Moodle (Grades > Import > CSV file): a header row; a column identifying the user, mapped to
# username / email / idnumber in the form; one column per grade item; optional feedback columns.
# Canvas (Grades > Import): "Student", "ID", "SIS User ID", "SIS Login ID", "Section", then one
# column per assignment; an optional second row "Points Possible".
CANVAS_HEAD = ["Student", "ID", "SIS User ID", "SIS Login ID", "Section"]


def test_moodle_and_canvas_files(tmp_path):
    rows = gradebook(_class(), ASSIGNMENT, submitted={"ann": DEADLINE + timedelta(hours=2)})
    moodle = _read(write_moodle(rows, tmp_path / "moodle.csv", name="TP"))
    assert moodle[0] == ["Username", "TP", "Feedback"]
    assert moodle[1] == ["ann", "3.75", "5/5 points, 1 day(s) late: x0.75"]
    assert [r[0] for r in moodle[1:]] == ["ann", "bob", "cy"]
    canvas = _read(write_canvas(rows, tmp_path / "canvas.csv", name="TP"))
    assert canvas[0] == [*CANVAS_HEAD, "TP"]
    assert canvas[1] == ["Points Possible", "", "", "", "", "5"]
    assert canvas[2] == ["ann", "", "", "ann", "", "3.75"]
    for table in (moodle, canvas):
        assert all(len(r) == len(table[0]) for r in table)
        assert all(
            float(r[1 if table is moodle else 5]) >= 0 for r in table[1 if table is moodle else 2 :]
        )


def test_a_roster_gives_the_platforms_identifiers(tmp_path):
    roster_path = tmp_path / "roster.csv"
    roster_path.write_text(
        "student,name,email,login,id,sis_id,section\n"
        'ann,"Lovelace, Ann",ann@uni.fr,alovelace,101,S1,A\n'
        'bob,"Morse, Bob",bob@uni.fr,bmorse,102,S2,A\n'
        'cy,"Young, Cy",cy@uni.fr,cyoung,103,S3,B\n',
        encoding="utf-8",
    )
    roster = read_roster(roster_path)
    rows = gradebook(_class(), ASSIGNMENT)
    moodle = _read(write_moodle(rows, tmp_path / "m.csv", name="TP", roster=roster))
    assert moodle[0][0] == "Email address" and moodle[2][0] == "bob@uni.fr"
    canvas = _read(write_canvas(rows, tmp_path / "c.csv", name="TP", roster=roster))
    assert canvas[4] == ["Young, Cy", "103", "S3", "cyoung", "B", "3"]
    del roster["cy"]
    with pytest.raises(ValueError, match=r"the roster has no line for \['cy'\]"):
        write_canvas(rows, tmp_path / "c.csv", name="TP", roster=roster)


@pytest.mark.parametrize(
    "text, says",
    [
        ("name,email\nann,a@b\n", "line 1: a roster needs a 'student' column"),
        ("student,mail\nann,a@b\n", "line 1: unknown column(s) ['mail']"),
        ("student,email\nann,a@b\nann,c@d\n", "line 3: ann is listed twice"),
        ("student,email\n,a@b\n", "line 2: no student"),
    ],
)
def test_a_wrong_roster_says_where(tmp_path, text, says):
    path = tmp_path / "r.csv"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(ValueError) as info:
        read_roster(path)
    assert says in str(info.value) and str(path) in str(info.value)

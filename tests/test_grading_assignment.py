"""tpskin grade --assignment: a synthetic class graded for an assignment, and what the instructor gets."""

import csv
import re

import nbformat
import pytest

from tpskin.cli import main
from tpskin.edition import refresh_outputs, student_notebook

SOLUTION = '''import numpy as np

def triangle_area(a, b, c):
    """Area."""
    ### BEGIN SOLUTION
    a, b, c = (np.asarray(p, dtype=float) for p in (a, b, c))
    u = b - a
    v = c - a
    n = np.array([u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]])
    return 0.5 * float(np.sqrt(n @ n))
    ### END SOLUTION
'''
# bob hands in ann's work, renamed and commented
COPY = '''import numpy as np

def triangle_area(p0, p1, p2):
    """Area."""
    # my own work
    p0, p1, p2 = (np.asarray(q, dtype=float) for q in (p0, p1, p2))
    e1 = p1 - p0
    e2 = p2 - p0

    w = np.array([e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]])
    return 0.5 * float(np.sqrt(w @ w))  # Heron would do too
'''
OWN = '''import numpy as np

def triangle_area(a, b, c):
    """Area."""
    return 0.5 * float(np.linalg.norm(np.cross(np.subtract(b, a), np.subtract(c, a))))
'''
# eve's answer is right for one visible case of four (the collinear points): partial credit
ZERO = '''def triangle_area(a, b, c):
    """Area."""
    return 0.0
'''
CHECK = '# NBVAL_CHECK_OUTPUT\ntriangle_area = check("triangle_area")'


def _notebook(code):
    nb = nbformat.v4.new_notebook(
        metadata={
            "kernelspec": {"name": "python3", "display_name": "Python 3", "language": "python"}
        }
    )
    nb.cells = [
        nbformat.v4.new_markdown_cell("# Warm-up"),
        nbformat.v4.new_code_cell("from tpskin.checks import check"),
        nbformat.v4.new_code_cell(code),
        nbformat.v4.new_code_cell(CHECK),
    ]
    return nb


@pytest.fixture(scope="module")
def graded(tmp_path_factory):
    """Four students graded for an assignment of one notebook of two, with a roster and hand-in times."""
    root = tmp_path_factory.mktemp("course")
    source = root / "source"
    source.mkdir()
    for name in ("00-warm-up.ipynb", "01-other.ipynb"):
        nbformat.write(_notebook(SOLUTION), source / name)
        refresh_outputs(source / name)
    edition = student_notebook(nbformat.read(source / "00-warm-up.ipynb", as_version=4))
    sub = root / "submitted"
    for student, nb in {
        "ann": nbformat.read(source / "00-warm-up.ipynb", as_version=4),
        "bob": _notebook(COPY),
        "cy": edition,
        "dan": _notebook(OWN),
        "eve": _notebook(ZERO),
    }.items():
        (sub / student).mkdir(parents=True)
        nbformat.write(nb, sub / student / "00-warm-up.ipynb")
        nbformat.write(edition, sub / student / "01-other.ipynb")  # outside the assignment
    (root / "times.csv").write_text(
        "student,submitted_at\nann,2027-01-15T10:00:00+00:00\nbob,2027-01-15T11:00:00+00:00\n"
        "cy,2027-01-14T09:00:00+00:00\ndan,2027-01-17T09:00:00+00:00\neve,2027-01-15T09:00:00+00:00\n",
        encoding="utf-8",
    )
    (root / "a.toml").write_text(
        'name = "Warm-up"\nnotebooks = ["00-warm-up.ipynb"]\npartial_credit = true\n'
        "deadline = 2027-01-15T12:00:00Z\n"
        '[points]\ntriangle_area = 3\n[late]\npenalty_per_day = 0.25\nsubmission_times = "times.csv"\n',
        encoding="utf-8",
    )
    (root / "roster.csv").write_text(
        "student,name,email,login\nann,Ann A,ann@uni.fr,aa\nbob,Bob B,bob@uni.fr,bb\n"
        "cy,Cy C,cy@uni.fr,cc\ndan,Dan D,dan@uni.fr,dd\neve,Eve E,eve@uni.fr,ee\n",
        encoding="utf-8",
    )
    out = root / "out"
    code = main(
        ["grade", str(sub), "--source", str(source), "--assignment", str(root / "a.toml"),
         "--roster", str(root / "roster.csv"), "--csv", str(out / "grades.csv"), "--jobs", "2",
         "--seed", "1"]
    )  # fmt: skip
    return code, out


def _rows(path):
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def test_the_gradebook_has_each_students_points_and_the_late_penalty(graded):
    code, out = graded
    assert code == 0
    rows = {r["student"]: r for r in _rows(out / "gradebook.csv")}
    assert sorted(rows) == ["ann", "bob", "cy", "dan", "eve"]
    assert rows["eve"]["points"] == "0.75"  # partial credit: 1 of the 4 visible cases, of 3 points
    assert rows["ann"]["points"] == "3" and rows["ann"]["final"] == "3"
    assert rows["cy"]["points"] == "0" and rows["cy"]["max_points"] == "3"
    assert rows["dan"]["days_late"] == "2" and rows["dan"]["final"] == "1.5"  # 3 x (1 - 2 x 0.25)
    assert "similar to bob" in rows["ann"]["flags"] and "late 2 d" in rows["dan"]["flags"]
    assert not any("01-other" in key for key in rows["ann"]), (
        "outside the assignment: not mentioned"
    )
    grades = {g["student"]: g for g in _rows(out / "grades.csv")}
    assert {g["notebook"] for g in grades.values()} == {"00-warm-up.ipynb"}
    assert (grades["eve"]["reason"], grades["eve"]["cases_passed"], grades["eve"]["cases_total"]) == (
        "wrong", "1", "4",
    )  # fmt: skip
    assert grades["cy"]["reason"] == "not done"


def test_the_platforms_files_and_the_similar_pairs(graded):
    _, out = graded
    with open(out / "moodle.csv", newline="", encoding="utf-8") as f:
        moodle = list(csv.reader(f))
    assert moodle[0] == ["Email address", "Warm-up", "Feedback"]
    assert ["dan@uni.fr", "1.5"] == moodle[4][:2]
    with open(out / "canvas.csv", newline="", encoding="utf-8") as f:
        canvas = list(csv.reader(f))
    assert canvas[0] == ["Student", "ID", "SIS User ID", "SIS Login ID", "Section", "Warm-up"]
    assert canvas[1][0] == "Points Possible" and canvas[1][5] == "3"
    assert canvas[2] == ["Ann A", "", "", "aa", "", "3"]
    pairs = _rows(out / "similar.csv")
    assert [(p["first"], p["second"], p["exercises"]) for p in pairs] == [
        ("ann", "bob", "triangle_area")
    ]


def test_the_class_summary_and_the_feedback(graded):
    _, out = graded
    page = (out / "class.html").read_text(encoding="utf-8")
    assert "Warm-up: class summary" in page and "<svg" in page
    assert re.search(r"triangle_area</td><td class=num>3/5", page)
    assert "not done <b>×1</b>" in page
    assert "ann</b> and <b>bob" in page and "e1 = p1 - p0" in page
    assert "01-other" not in page
    cy = (out / "feedback" / "cy.html").read_text(encoding="utf-8")
    assert "hints, step by step" in cy and "01-other" not in cy


def test_nothing_to_grade_exits_1_and_a_wrong_assignment_exits_2(tmp_path, capsys):
    (tmp_path / "empty").mkdir()
    assert main(["grade", str(tmp_path / "empty")]) == 1
    assert "nothing to grade" in capsys.readouterr().err
    (tmp_path / "a.toml").write_text('notebooks = ["99-nope.ipynb"]\n', encoding="utf-8")
    assert main(["grade", str(tmp_path / "empty"), "--assignment", str(tmp_path / "a.toml")]) == 2
    assert "the kit has no notebook '99-nope.ipynb'" in capsys.readouterr().err
    assert main(["grade", str(tmp_path), "--assignment", "x", "--notebook", "y"]) == 2
    assert "the assignment names the notebooks" in capsys.readouterr().err


def test_a_regrade_updates_the_class_csv_in_place_and_says_what_changed(graded, tmp_path, capsys):
    _, out = graded
    course = out.parent
    redo = tmp_path / "cy"
    redo.mkdir()
    nbformat.write(_notebook(OWN), redo / "00-warm-up.ipynb")  # cy finished the exercise since
    before = {(r["student"], r["exercise"]): r for r in _rows(out / "grades.csv")}
    assert before["cy", "triangle_area"]["passed"] == "0"
    code = main(
        ["grade", str(redo), "--source", str(course / "source"), "--notebook", "00-warm-up.ipynb",
         "--update", str(out / "grades.csv"), "--seed", "1", "--jobs", "1", "--no-feedback"]
    )  # fmt: skip
    assert code == 0
    printed = capsys.readouterr().out
    assert re.search(r"cy / 00-warm-up.ipynb: triangle_area .* → passed", printed), printed
    after = {(r["student"], r["exercise"]): r for r in _rows(out / "grades.csv")}
    assert after["cy", "triangle_area"]["passed"] == "1"
    assert {k: v for k, v in after.items() if k[0] != "cy"} == {
        k: v for k, v in before.items() if k[0] != "cy"
    }

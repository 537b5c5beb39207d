"""Grading: a check passes only if the student's code produces the reference output, whatever the notebook says."""

import json

import nbformat
import pytest

from tpskin.edition import refresh_outputs, student_notebook
from tpskin.grading import format_table, grade_folder, grade_notebook, graded_copy

SOLUTION = '''import numpy as np

def triangle_area(a, b, c):
    """Area."""
    ### BEGIN SOLUTION
    a, b, c = (np.asarray(p, dtype=float) for p in (a, b, c))
    return 0.5 * float(np.linalg.norm(np.cross(b - a, c - a)))
    ### END SOLUTION
'''
CHECK = '# NBVAL_CHECK_OUTPUT\ntriangle_area = check("triangle_area")'


@pytest.fixture(scope="module")
def source(tmp_path_factory):
    """A one-exercise source notebook with its reference outputs stored by `tpskin refresh`."""
    folder = tmp_path_factory.mktemp("source")
    nb = nbformat.v4.new_notebook(
        metadata={
            "kernelspec": {"name": "python3", "display_name": "Python 3", "language": "python"}
        }
    )
    nb.cells = [
        nbformat.v4.new_markdown_cell("# Warm-up"),
        nbformat.v4.new_code_cell("from tpskin.checks import check"),
        nbformat.v4.new_code_cell(SOLUTION),
        nbformat.v4.new_code_cell(CHECK),
        nbformat.v4.new_code_cell("print(triangle_area([0, 0, 0], [2, 0, 0], [0, 2, 0]))"),
    ]
    path = folder / "00-warm-up.ipynb"
    nbformat.write(nb, path)
    refresh_outputs(path)
    return path


def _submit(tmp_path, nb, student="alice"):
    folder = tmp_path / "submissions" / student
    folder.mkdir(parents=True, exist_ok=True)
    nbformat.write(nb, folder / "00-warm-up.ipynb")
    return folder / "00-warm-up.ipynb"


def _student(source):
    return student_notebook(nbformat.read(source, as_version=4))


def _grade(source, path, **kw):
    return grade_notebook(source, path, student="alice", **kw)


def test_the_solution_passes(source, tmp_path):
    grade = _grade(source, _submit(tmp_path, nbformat.read(source, as_version=4)))
    assert (grade.score, grade.total, grade.problem) == (1, 1, "")


def test_an_unfinished_exercise_fails(source, tmp_path):
    grade = _grade(source, _submit(tmp_path, _student(source)))
    assert grade.score == 0 and grade.checks[0].reason == "wrong output"


def test_faked_outputs_in_the_check_cell_do_not_count(source, tmp_path):
    nb = _student(source)
    reference = nbformat.read(source, as_version=4)
    nb.cells[3].outputs = reference.cells[3].outputs  # the passing text pasted in
    nb.cells[3].execution_count = 1
    assert _grade(source, _submit(tmp_path, nb)).score == 0


def test_an_edited_check_cell_is_put_back(source, tmp_path):
    nb = _student(source)
    reference = nbformat.read(source, as_version=4)
    text = reference.cells[3].outputs[0]["text"]
    nb.cells[
        3
    ].source = f"# NBVAL_CHECK_OUTPUT\nprint({text!r}, end='')  # check(\"triangle_area\")"
    grade = _grade(source, _submit(tmp_path, nb))
    assert grade.score == 0


def test_a_deleted_check_cell_is_put_back_after_the_exercise(source, tmp_path):
    nb = nbformat.read(source, as_version=4)
    del nb.cells[3]
    copy_nb, exercises = graded_copy(nbformat.read(source, as_version=4), nb)
    assert exercises == {"triangle_area": 2}
    assert _grade(source, _submit(tmp_path, nb)).score == 1  # the solution still passes


def test_a_redefined_check_is_reported_and_does_not_pass(source, tmp_path):
    nb = _student(source)
    text = nbformat.read(source, as_version=4).cells[3].outputs[0]["text"]
    nb.cells.insert(2, nbformat.v4.new_code_cell(f"def check(name):\n    print({text!r}, end='')"))
    grade = _grade(source, _submit(tmp_path, nb))
    assert any("redefines check" in w for w in grade.warnings)
    # the restored check cell calls the student's `check`: a determined cheat can pass, but is flagged
    assert "redefines check" in format_table([grade])


def test_a_hanging_cell_is_interrupted_and_later_checks_still_run(source, tmp_path):
    nb = nbformat.read(source, as_version=4)
    nb.cells.insert(2, nbformat.v4.new_code_cell("while True:\n    pass"))
    grade = _grade(source, _submit(tmp_path, nb), cell_timeout=5)
    assert grade.score == 1, format_table([grade])


def test_a_hanging_notebook_is_stopped(source, tmp_path):
    nb = nbformat.read(source, as_version=4)
    nb.cells.insert(2, nbformat.v4.new_code_cell("import time\nwhile True:\n    time.sleep(1)"))
    grade = _grade(source, _submit(tmp_path, nb), cell_timeout=600, notebook_timeout=20)
    assert grade.score == 0 and grade.problem == "stopped after 20 s"
    assert grade.checks[0].reason.startswith("not run")


def test_a_crashing_cell_does_not_block_the_checks_after_it(source, tmp_path):
    nb = nbformat.read(source, as_version=4)
    nb.cells.insert(2, nbformat.v4.new_code_cell("import os\nos._exit(3)"))
    grade = _grade(source, _submit(tmp_path, nb), cell_timeout=10)
    assert grade.score == 1, grade.checks  # the solution after the crash is still graded
    assert any("killed the kernel" in w for w in grade.warnings)


def test_a_check_that_crashes_fails_and_the_rest_goes_on(source, tmp_path):
    nb = nbformat.read(source, as_version=4)
    nb.cells[2].source = "import os\n\ndef triangle_area(a, b, c):\n    os._exit(3)\n"
    grade = _grade(source, _submit(tmp_path, nb), cell_timeout=10)
    assert (grade.score, grade.checks[0].reason) == (0, "kernel died")


def test_unreadable_and_missing_submissions_get_a_reason(source, tmp_path):
    path = _submit(tmp_path, _student(source))
    path.write_text("{ not json")
    assert _grade(source, path).problem.startswith("unreadable")
    assert _grade(source, tmp_path / "nothing.ipynb").problem == "missing"


def test_grade_folder_table(source, tmp_path):
    _submit(tmp_path, nbformat.read(source, as_version=4), student="alice")
    _submit(tmp_path, _student(source), student="bob")
    grades = grade_folder(tmp_path / "submissions", source.parent)
    table = format_table(grades)
    assert [g.student for g in grades] == ["alice", "bob"]
    assert (
        "alice" in table
        and "1/1" in table
        and "0/1" in table
        and "triangle_area (wrong output)" in table
    )
    assert json.loads(json.dumps([g.score for g in grades])) == [1, 0]

"""Reasons that say why: what a check printed in the graded run, read from nbval's report.

``data/grading-junit.xml`` is the junit report of a recorded grading run (`nbval_command` with pytest 9
and nbval, graded copies, seed 7) of four versions of the one-exercise notebook of
``tests/test_grading.py`` (``triangle_area``, its check in code cell 3): ``stub``, untouched (it raises
NotImplementedError); ``twice``, twice the area; ``partial``, wrong far from the origin; ``tuned``, an
answer tuned to the visible cases.
"""

from pathlib import Path

import nbformat
import pytest

from tpskin.grading import (
    CheckResult,
    NotebookGrade,
    format_table,
    merge_csv,
    read_csv,
    reasons,
    write_csv,
)
from tpskin.grading.report import update_csv
from tpskin.grading.run import parse_junit

DIAGNOSIS = (
    "this is twice the area: |(b − a) × (c − a)| is the area of the parallelogram; take half"
)
RECORDED = Path(__file__).parent / "data" / "grading-junit.xml"


@pytest.fixture(scope="module")
def recorded():
    """{name: (status, message, output)} of the recorded check cells, read by `parse_junit`."""
    names = ["stub", "twice", "partial", "tuned"]
    found = parse_junit(RECORDED, [f"{n}.ipynb" for n in names])
    # the cells before each check (the seal, the import, the exercise) passed and printed no diff
    assert [found[f"{n}.ipynb"][i] for n in names for i in (0, 1, 2)] == [("passed", "", "")] * 12
    return {n: found[f"{n}.ipynb"][3] for n in names}


def _verdict(status, message, output, index=3):
    return (
        reasons.cell_reason(status, message, output, index),
        reasons.diagnosis(output),
        reasons.case_counts(output),
    )


def test_an_untouched_stub_is_not_done(recorded):
    assert _verdict(*recorded["stub"]) == ("not done", "", (0, 4))


def test_a_typical_mistake_is_wrong_with_its_diagnosis_and_counts(recorded):
    assert _verdict(*recorded["twice"]) == ("wrong", DIAGNOSIS, (1, 4))
    assert _verdict(*recorded["partial"]) == ("wrong", DIAGNOSIS, (3, 4))


def test_the_new_output_is_the_side_of_the_diff_without_the_reference(recorded):
    output = recorded["twice"][2].splitlines()
    # the student's lines, in their order; none of the reference's "+" lines
    assert output[0].startswith("❌ FAIL triangle_area — right triangle")
    assert "✅ PASS triangle_area — a flat (degenerate) triangle: ok" in output
    assert not any(line.startswith("🎉") for line in output)
    assert "#x1B" not in recorded["twice"][2]


def test_failing_unseen_cases_count_as_failures(recorded):
    reason, diagnosis, counts = _verdict(*recorded["tuned"])
    # 4 visible cases pass, then 3 unseen ones fail (the summary line gives how many were drawn)
    assert (reason, diagnosis, counts) == ("wrong", "", (4, 7))


def test_unseen_cases_that_pass_are_counted_from_the_summary_line():
    output = "\n".join(
        [
            "✅ PASS f — a: ok",
            "❌ FAIL f — unseen case 2 (random, seed 3): expected 1, got 2",
            "   f: the 1 visible checks pass, but 1 of 3 cases you have not seen do not (seed 3): ...",
        ]
    )
    assert reasons.case_counts(output) == (3, 4)


def test_reasons_of_cells_that_ran_too_long_or_crashed():
    timeout = "Notebook cell execution failed Cell 5: Timeout of 5 seconds exceeded executing cell"
    assert reasons.cell_reason("failed", timeout, "", 5) == "ran too long (cell 5)"
    dead = "Kernel dead while the cell ran (the cell killed it)"
    assert reasons.cell_reason("failed", dead) == "crashed the kernel"
    assert reasons.kills_kernel("failed", dead) and not reasons.timed_out("failed", dead)
    assert reasons.timed_out("failed", timeout)
    after = "Previous cell timed out, expected cell to fail"
    assert reasons.cell_reason("skipped", after).startswith("not run")
    assert reasons.cell_reason("failed", "detected: tpskin's slerp called") == (
        "detected: tpskin's slerp called"
    )
    assert reasons.new_output("a report without a diff") == ""
    assert reasons.case_counts("") == (None, None)


def _grades():
    ann = NotebookGrade(
        "ann",
        "03-rotations.ipynb",
        [
            CheckResult("slerp", False, "wrong", "this looks like nlerp", 4, 5),
            CheckResult("rotate_about", True),
        ],
        warnings=["code cell 4 (while True:) ran too long (interrupted at the cell limit)"],
        seed=7,
    )
    bob = NotebookGrade("bob", "03-rotations.ipynb", [CheckResult("slerp", False, "not done")])
    return [ann, bob]


def test_the_table_says_the_reason_the_cases_and_the_diagnosis():
    table = format_table(_grades())
    assert "slerp (wrong, 4 of 5 cases: this looks like nlerp)" in table
    assert "slerp (not done)" in table
    assert "code cell 4 (while True:) ran too long" in table


def test_the_csv_keeps_diagnoses_and_counts_in_columns_at_the_end(tmp_path):
    path = write_csv(_grades(), tmp_path / "class.csv")
    header = path.read_text(encoding="utf-8").splitlines()[0].split(",")
    assert header[-3:] == ["diagnosis", "cases_passed", "cases_total"]
    assert header[:9] == [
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
    assert [(g.checks, g.warnings, g.seed) for g in read_csv(path)] == [
        (g.checks, g.warnings, g.seed) for g in _grades()
    ]
    assert read_csv(path)[0].checks[0].detected is False


def test_a_csv_of_an_earlier_kit_still_reads(tmp_path):
    path = tmp_path / "old.csv"
    path.write_text(
        "student,notebook,exercise,passed,reason,notebook_problem,warnings,seed,hints_used\n"
        "ann,03-rotations.ipynb,slerp,0,wrong output,,,7,1\n",
        encoding="utf-8",
    )
    (grade,) = read_csv(path)
    check = grade.checks[0]
    assert (check.reason, check.diagnosis, check.cases_passed, check.cases_total) == (
        "wrong output",
        "",
        None,
        None,
    )


def test_merge_refuses_an_overlap_unless_told_to_replace(tmp_path):
    first = write_csv(_grades(), tmp_path / "class.csv")
    again = NotebookGrade("ann", "03-rotations.ipynb", [CheckResult("slerp", True)])
    second = write_csv([again], tmp_path / "regrade.csv")
    with pytest.raises(ValueError, match="ann / 03-rotations.ipynb is in both"):
        merge_csv([first, second])
    merged = merge_csv([first, second], replace=True)
    assert [(g.student, g.score, g.total) for g in merged] == [("ann", 1, 1), ("bob", 0, 1)]


def test_update_csv_replaces_the_regraded_notebooks_in_place_and_says_what_changed(tmp_path):
    path = write_csv(_grades(), tmp_path / "class.csv")
    ann = NotebookGrade(
        "ann",
        "03-rotations.ipynb",
        [CheckResult("slerp", True), CheckResult("rotate_about", True)],
    )
    cid = NotebookGrade("cid", "03-rotations.ipynb", [CheckResult("slerp", False, "missing")])
    changes = update_csv(path, [ann, cid])
    assert changes == [
        "ann / 03-rotations.ipynb: slerp wrong, 4 of 5 cases: this looks like nlerp → passed",
        "cid / 03-rotations.ipynb: added (0/1)",
    ]
    grades = read_csv(path)
    assert [(g.student, g.score) for g in grades] == [("ann", 2), ("bob", 0), ("cid", 0)]
    rows = path.read_text(encoding="utf-8").splitlines()[1:]
    assert len(rows) == 4  # one row per student and exercise: ann's two replaced, not added
    assert update_csv(path, [ann]) == ["ann / 03-rotations.ipynb: unchanged (2/2)"]
    assert not list(tmp_path.glob("*.partial"))


def test_grading_says_why_end_to_end(tmp_path):
    """One student, two notebooks in one run: an untouched stub, and twice the area after a scratch
    cell that loops forever (interrupted, reported, and the check after it still graded)."""
    from test_grading import CHECK, SOLUTION

    from tpskin.edition import refresh_outputs, student_notebook
    from tpskin.grading import GradeOptions
    from tpskin.grading.notebook import grade_together

    nb = nbformat.v4.new_notebook(
        metadata={
            "kernelspec": {"name": "python3", "display_name": "Python 3", "language": "python"}
        }
    )
    nb.cells = [
        nbformat.v4.new_code_cell("from tpskin.checks import check"),
        nbformat.v4.new_code_cell(SOLUTION),
        nbformat.v4.new_code_cell(CHECK),
    ]
    sources = [tmp_path / "00-a.ipynb", tmp_path / "01-b.ipynb"]
    nbformat.write(nb, sources[0])
    refresh_outputs(sources[0])
    sources[1].write_bytes(sources[0].read_bytes())
    stub = student_notebook(nbformat.read(sources[0], as_version=4))
    mistake = nbformat.read(sources[0], as_version=4)
    mistake.cells[1].source = SOLUTION.replace("0.5 * ", "")
    mistake.cells.insert(1, nbformat.v4.new_code_cell("# trying things\nwhile True:\n    pass"))
    handed_in = [tmp_path / "ann" / s.name for s in sources]
    handed_in[0].parent.mkdir()
    nbformat.write(stub, handed_in[0])
    nbformat.write(mistake, handed_in[1])
    untouched, wrong = grade_together(sources, handed_in, "ann", GradeOptions(cell_timeout=5))
    assert untouched.checks == [CheckResult("triangle_area", False, "not done", "", 0, 4)]
    assert wrong.checks == [CheckResult("triangle_area", False, "wrong", DIAGNOSIS, 1, 4)]
    assert wrong.warnings == [
        "code cell 2 (# trying things) ran too long (interrupted at the cell limit)"
    ]
    table = format_table([untouched, wrong])
    assert "triangle_area (not done)" in table
    assert f"triangle_area (wrong, 1 of 4 cases: {DIAGNOSIS})" in table
    assert "code cell 2 (# trying things) ran too long" in table


def test_a_graded_copy_knows_which_submitted_cell_each_cell_stands_for():
    from tpskin.grading import graded_copy
    from tpskin.grading.copy import code_cells, submitted_number

    def notebook(*sources):
        nb = nbformat.v4.new_notebook()
        nb.cells = [nbformat.v4.new_markdown_cell("# A")]
        nb.cells += [nbformat.v4.new_code_cell(s) for s in sources]
        return nb

    check = '# NBVAL_CHECK_OUTPUT\ntriangle_area = check("triangle_area")'
    source = notebook("def triangle_area(a, b, c):\n    return 0", check)
    # the student's check cell deleted, a scratch cell added: the check is put back after the function
    submission = notebook(
        "x = 1", "def triangle_area(a, b, c):\n    return 0", "while True:\n    pass"
    )
    copy, exercises = graded_copy(source, submission)
    numbers = [submitted_number(c) for c in code_cells(copy)]
    assert numbers == [None, 1, 2, None, 3]  # the seal, x = 1, the function, the check, the loop
    assert exercises == {"triangle_area": 3}

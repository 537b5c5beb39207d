"""Reasons that say why: what a check printed in the graded run, read from nbval's report.

The reports below were recorded from ``tpskin grade``'s nbval run (pytest 9, nbval, ``-v`` with no
truncation) of the one-exercise notebook of ``tests/test_grading.py`` (``triangle_area``): an untouched
stub, twice the area, an answer wrong far from the origin, an answer tuned to the visible cases (seed 7).
"""

import xml.etree.ElementTree as ET

import nbformat
import pytest

from tpskin.grading import CheckResult, NotebookGrade, format_table, merge_csv, read_csv, write_csv
from tpskin.grading import reasons
from tpskin.grading.report import update_csv
from tpskin.grading.run import parse_junit

STUB = r"""#x1B[91mNotebook cell execution failed#x1B[0m
#x1B[94mCell 3: Cell outputs differ

Input:
#x1B[0m# NBVAL_CHECK_OUTPUT
triangle_area = __import__("tpskin.checks").checks.graded_check("triangle_area", globals())

#x1B[94mTraceback:#x1B[0m
#x1B[94m mismatch 'stdout'#x1B[91m

 assert reference_output == test_output failed:

  '✅ PASS trian...hecks pass.\n' == '⏳ TODO trian...meanwhile.)\n'
  
  - ⏳ TODO triangle_area: not done yet — 4 checks are waiting for your code.
  -    stuck? hint("triangle_area") gives a first step.
  -    (the rest of the notebook uses tpskin's reference triangle_area meanwhile.)
  + ✅ PASS triangle_area — right triangle in the xy-plane: ok
  + ✅ PASS triangle_area — a face of the lecture's tetrahedron: ok
  + ✅ PASS triangle_area — a flat (degenerate) triangle: ok
  + ✅ PASS triangle_area — a large triangle far from the origin: ok
  + 🎉 triangle_area: all 4 checks pass.
#x1B[0m
"""

TWICE = r"""#x1B[91mNotebook cell execution failed#x1B[0m
#x1B[94mCell 3: Cell outputs differ

Input:
#x1B[0m# NBVAL_CHECK_OUTPUT
triangle_area = __import__("tpskin.checks").checks.graded_check("triangle_area", globals())

#x1B[94mTraceback:#x1B[0m
#x1B[94m mismatch 'stdout'#x1B[91m

 assert reference_output == test_output failed:

  '✅ PASS trian...hecks pass.\n' == '❌ FAIL trian...meanwhile.)\n'
  
  + ✅ PASS triangle_area — right triangle in the xy-plane: ok
  + ✅ PASS triangle_area — a face of the lecture's tetrahedron: ok
  - ❌ FAIL triangle_area — right triangle in the xy-plane: result: expected 0.5, got 1
  -    ↳ this is twice the area: |(b − a) × (c − a)| is the area of the parallelogram; take half
  - ❌ FAIL triangle_area — a face of the lecture's tetrahedron: result: expected 0.866025, got 1.73205
  -    ↳ this is twice the area: |(b − a) × (c − a)| is the area of the parallelogram; take half
    ✅ PASS triangle_area — a flat (degenerate) triangle: ok
  - ❌ FAIL triangle_area — a large triangle far from the origin: result: expected 4, got 8
  ? ^^^ ^^                                                       --------------------- ^^^
  + ✅ PASS triangle_area — a large triangle far from the origin: ok
  ? ^^^ ^^                                                        ^
  -    ↳ this is twice the area: |(b − a) × (c − a)| is the area of the parallelogram; take half
  -    triangle_area: 1 of 4 checks pass.
  ? ^^                ^^^^
  + 🎉 triangle_area: all 4 checks pass.
  ? ^                ^^^
  -    hint: np.cross(b - a, c - a) is a vector whose length is twice the area.
  -    more: hint("triangle_area", 2)
  -    (the rest of the notebook uses tpskin's reference triangle_area meanwhile.)
#x1B[0m
"""

PARTIAL = r"""#x1B[91mNotebook cell execution failed#x1B[0m
#x1B[94mCell 3: Cell outputs differ

Input:
#x1B[0m# NBVAL_CHECK_OUTPUT
triangle_area = __import__("tpskin.checks").checks.graded_check("triangle_area", globals())

#x1B[94mTraceback:#x1B[0m
#x1B[94m mismatch 'stdout'#x1B[91m

 assert reference_output == test_output failed:

  '✅ PASS trian...hecks pass.\n' == '✅ PASS trian...meanwhile.)\n'
  
    ✅ PASS triangle_area — right triangle in the xy-plane: ok
    ✅ PASS triangle_area — a face of the lecture's tetrahedron: ok
    ✅ PASS triangle_area — a flat (degenerate) triangle: ok
  - ❌ FAIL triangle_area — a large triangle far from the origin: result: expected 4, got 8
  ? ^^^ ^^                                                       --------------------- ^^^
  + ✅ PASS triangle_area — a large triangle far from the origin: ok
  ? ^^^ ^^                                                        ^
  -    ↳ this is twice the area: |(b − a) × (c − a)| is the area of the parallelogram; take half
  -    triangle_area: 3 of 4 checks pass.
  ? ^^                ^^^^
  + 🎉 triangle_area: all 4 checks pass.
  ? ^                ^^^
  -    hint: np.cross(b - a, c - a) is a vector whose length is twice the area.
  -    more: hint("triangle_area", 2)
  -    (the rest of the notebook uses tpskin's reference triangle_area meanwhile.)
#x1B[0m
"""

TUNED = r"""#x1B[91mNotebook cell execution failed#x1B[0m
#x1B[94mCell 3: Cell outputs differ

Input:
#x1B[0m# NBVAL_CHECK_OUTPUT
triangle_area = __import__("tpskin.checks").checks.graded_check("triangle_area", globals())

#x1B[94mTraceback:#x1B[0m
#x1B[94m mismatch 'stdout'#x1B[91m

 assert reference_output == test_output failed:

  '✅ PASS trian...hecks pass.\n' == '✅ PASS trian...meanwhile.)\n'
  
    ✅ PASS triangle_area — right triangle in the xy-plane: ok
    ✅ PASS triangle_area — a face of the lecture's tetrahedron: ok
    ✅ PASS triangle_area — a flat (degenerate) triangle: ok
    ✅ PASS triangle_area — a large triangle far from the origin: ok
  + 🎉 triangle_area: all 4 checks pass.
  - ❌ FAIL triangle_area — unseen case 1 (a random triangle, seed 7): result: expected 0.310874, got 0.932621
  - ❌ FAIL triangle_area — unseen case 2 (a random triangle far from the origin, seed 7): result: expected 2.54212, got 7.62637
  - ❌ FAIL triangle_area — unseen case 3 (a small random triangle, seed 7): result: expected 1.09561e-06, got 3.28684e-06
  -    triangle_area: the 4 visible checks pass, but 3 of 3 cases you have not seen do not (seed 7): make sure your function computes its answer for any input.
  -    (the rest of the notebook uses tpskin's reference triangle_area meanwhile.)
#x1B[0m
"""

DIAGNOSIS = "this is twice the area: |(b − a) × (c − a)| is the area of the parallelogram; take half"
RECORDED = {"stub": STUB, "twice": TWICE, "partial": PARTIAL, "tuned": TUNED}


def _junit(tmp_path, cells):
    """A junit report of nbval's shape: {notebook: {cell index: (tag or None, message, text)}}."""
    suite = ET.Element("testsuite")
    for notebook, by_cell in cells.items():
        for index, (tag, message, text) in by_cell.items():
            case = ET.SubElement(suite, "testcase", classname=notebook, name=f"Cell {index}")
            if tag is not None:
                ET.SubElement(case, tag, message=message).text = text
    path = tmp_path / "junit.xml"
    ET.ElementTree(ET.Element("testsuites")).getroot().append(suite)
    ET.ElementTree(suite).write(path, encoding="utf-8")
    return path


@pytest.fixture
def recorded(tmp_path):
    """{name: (status, message, output)} of the recorded check cells, read back by `parse_junit`."""
    cells = {f"{n}.ipynb": {3: ("failure", text[:200], text)} for n, text in RECORDED.items()}
    found = parse_junit(_junit(tmp_path, cells), list(cells))
    return {name[: -len(".ipynb")]: by_cell[3] for name, by_cell in found.items()}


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

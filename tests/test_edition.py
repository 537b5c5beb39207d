"""The student edition: solutions become stubs, hints stay, outputs go, students' work is never overwritten."""

import copy
from pathlib import Path

import nbformat
import pytest

from tpskin.edition import (
    CELL_ID_RE,
    EditionError,
    content_cell_id,
    make_student_edition,
    nbgrader_metadata,
    notebook_paths,
    refresh_outputs,
    student_notebook,
    student_source,
    tidy_file,
    tidy_notebook,
)

ROOT = Path(__file__).resolve().parents[1]

SOURCE = '''import numpy as np

def area(a, b, c):
    """Area."""
    ### BEGIN SOLUTION
    # HINT: half the norm of a cross product
    # HINT: use np.cross
    return 0.5 * np.linalg.norm(np.cross(b - a, c - a))
    ### END SOLUTION

x = 1
'''


def test_solution_replaced_by_stub_keeping_hints():
    out = student_source(SOURCE)
    assert "np.linalg.norm" not in out
    assert "    # Hint: half the norm of a cross product" in out
    assert "    # use np.cross" in out  # later hint lines continue the first
    assert "return 0.5" not in out
    assert '    raise NotImplementedError("not done yet")' in out
    assert out.startswith("import numpy as np") and out.rstrip().endswith("x = 1")
    namespace = {}
    exec(
        compile(out, "stub", "exec"), namespace
    )  # the stub defines the function without running it
    with pytest.raises(NotImplementedError):
        namespace["area"](0, 0, 0)


@pytest.mark.parametrize(
    ("source", "message"),
    [
        (
            "### BEGIN SOLUTION\nx = 1\n### END SOLUTION\n",
            "line 1: a solution block must be inside a function",
        ),
        (
            "def f():\n    ### BEGIN SOLUTION\n    return 1\n",
            "line 2: ### BEGIN SOLUTION is never closed",
        ),
        ("def f():\n    return 1\n    ### END SOLUTION\n", "line 3: ### END SOLUTION without"),
        (
            "def f():\n    ### BEGIN SOLUTION\n    ### BEGIN SOLUTION\n",
            "line 3: ### BEGIN SOLUTION inside another",
        ),
    ],
)
def test_malformed_blocks_are_errors_naming_the_line(source, message):
    with pytest.raises(EditionError, match=message):
        student_source(source, where="nb.ipynb, cell 3")


def _notebook():
    nb = nbformat.v4.new_notebook()
    code = nbformat.v4.new_code_cell(SOURCE)
    code.outputs = [nbformat.v4.new_output("stream", name="stdout", text="hello\n")]
    code.execution_count = 3
    check = nbformat.v4.new_code_cell('# NBVAL_CHECK_OUTPUT\narea = check("area")')
    check.outputs = [nbformat.v4.new_output("stream", name="stdout", text="🎉 all pass\n")]
    nb.cells = [nbformat.v4.new_markdown_cell("# Title"), code, check]
    return nb


def test_student_notebook_clears_outputs_and_locks_checks():
    nb = _notebook()
    student = student_notebook(nb)
    assert all(not c.get("outputs") for c in student.cells if c.cell_type == "code")
    assert student.cells[2].metadata["editable"] is False
    assert student.cells[2].metadata["deletable"] is False
    assert nb.cells[1].outputs, "the source notebook must not be modified"


def test_working_folder_is_never_overwritten(tmp_path):
    source = tmp_path / "src"
    source.mkdir()
    nbformat.write(_notebook(), source / "00-a.ipynb")
    work = tmp_path / "work"
    assert [p.name for p in make_student_edition(source, work)] == ["00-a.ipynb"]
    mine = work / "00-a.ipynb"
    mine.write_text(mine.read_text().replace("YOUR CODE HERE", "my own work"))
    with pytest.raises(EditionError, match="refusing to overwrite"):
        make_student_edition(source, work)
    nbformat.write(_notebook(), source / "01-b.ipynb")
    added = make_student_edition(source, work, only_missing=True)
    assert [p.name for p in added] == ["01-b.ipynb"]
    assert "my own work" in mine.read_text()


def test_a_former_name_is_found_by_its_whole_name_only(tmp_path):
    from tpskin.edition import FORMER_NAMES, former_files, submitted_notebook

    assert FORMER_NAMES["08-character-animation.ipynb"] == "09-character-animation.ipynb"
    (tmp_path / "08-character-animation.ipynb").write_text("{}")
    assert submitted_notebook(tmp_path, "08-fixing-the-elbow.ipynb") == (None, None)
    assert submitted_notebook(tmp_path, "09-character-animation.ipynb") == (
        tmp_path / "08-character-animation.ipynb",
        "08-character-animation.ipynb",
    )
    (tmp_path / "09-character-animation.ipynb").write_text("{}")
    assert submitted_notebook(tmp_path, "09-character-animation.ipynb")[1] is None
    assert former_files(tmp_path, "09-character-animation.ipynb") == [
        tmp_path / "08-character-animation.ipynb"
    ]


def test_a_kit_update_adds_the_renamed_notebooks_beside_the_old_ones(tmp_path):
    """A student with the old 08 gets the new 08 and 09 by name; their own old file stays."""
    source = tmp_path / "src"
    source.mkdir()
    for name in ("08-fixing-the-elbow", "09-character-animation"):
        nbformat.write(_notebook(), source / f"{name}.ipynb")
    work = tmp_path / "work"
    work.mkdir()
    (work / "08-character-animation.ipynb").write_text("my own work")
    added = make_student_edition(source, work, only_missing=True)
    assert [p.name for p in added] == ["08-fixing-the-elbow.ipynb", "09-character-animation.ipynb"]
    assert (work / "08-character-animation.ipynb").read_text() == "my own work"


# ------------------------------------------------------------------------ the instructor's hints
def test_the_hint_choice_travels_in_a_file_next_to_the_notebooks(tmp_path, monkeypatch, capsys):
    """release --hints writes it; hint_text and a failing check read it from the kernel's folder."""
    from tpskin import exercises
    from tpskin.checks import check, hint_text
    from tpskin.edition import HINTS_FILE, hint_policy, write_hint_policy

    steps = exercises.get("triangle_area").hint_steps
    n = len(steps)

    def wrong(a, b, c):
        return 2.0

    monkeypatch.chdir(tmp_path)
    assert hint_policy() == "all" and hint_text("triangle_area", n).startswith(f"hint {n} of {n}")
    assert write_hint_policy(tmp_path, "no-recipe") == tmp_path / HINTS_FILE
    assert write_hint_policy(tmp_path, "no-recipe") is None  # already so: nothing written
    assert hint_policy() == "no-recipe"
    assert steps[-1] not in hint_text("triangle_area", n) and "withheld" in hint_text(
        "triangle_area", n
    )
    assert f"hint {n - 1} of {n} for triangle_area: {steps[n - 2]}" in hint_text(
        "triangle_area", n - 1
    )
    assert "next:" not in hint_text("triangle_area", n - 1)
    check("triangle_area", wrong)
    assert f"   hint: {steps[0]}" in capsys.readouterr().out
    write_hint_policy(tmp_path, "none")
    assert "turned hints off" in hint_text("triangle_area", 1)
    check("triangle_area", wrong)
    out = capsys.readouterr().out
    assert "❌ FAIL" in out and "hint" not in out  # no hint line, no pointer to one
    (tmp_path / HINTS_FILE).write_text("{ edited by hand")  # a teaching aid: never breaks a check
    assert hint_policy() == "all"
    with pytest.raises(EditionError, match="hints must be one of"):
        write_hint_policy(tmp_path, "some")


# ---------------------------------------------------------------------------------- clean diffs


def _authored():
    """A notebook as an editor leaves it: random ids, outputs everywhere, timings, a split stream."""
    nb = _notebook()
    nb.cells.append(nbformat.v4.new_code_cell("x = 2"))
    nb.cells[1].metadata["execution"] = {"iopub.execute_input": "2026-12-16T10:00:00"}
    nb.cells[1].metadata["lines_to_next_cell"] = 1
    nb.cells[2].outputs = [
        nbformat.v4.new_output("stream", name="stdout", text="✅ PASS one\n"),
        nbformat.v4.new_output("stream", name="stdout", text="🎉 all pass\n"),
    ]
    nb.cells[2].execution_count = 7
    nb.metadata["language_info"] = {"name": "python", "version": "3.11.7"}
    nb.metadata["widgets"] = {"application/vnd.jupyter.widget-state+json": {}}
    return nb


def test_tidy_keeps_check_outputs_merged_and_strips_the_rest():
    nb = tidy_notebook(_authored())
    code, check, last = nb.cells[1], nb.cells[2], nb.cells[3]
    assert code.outputs == [] and code.execution_count is None
    assert list(code.metadata) == ["nbgrader"]  # editor metadata gone, nbgrader's written
    assert [o["text"] for o in check.outputs] == ["✅ PASS one\n🎉 all pass\n"]  # one stream
    assert check.execution_count == 1 and check.metadata["editable"] is False
    assert last.outputs == [] and "widgets" not in nb.metadata
    assert nb.metadata["language_info"] == {"name": "python"}


def test_tidy_gives_ids_from_content_not_position_and_keeps_them_through_edits():
    nb = tidy_notebook(_authored())
    ids = [c.id for c in nb.cells]
    assert all(CELL_ID_RE.match(i) for i in ids) and len(set(ids)) == len(ids)
    assert ids[0].startswith("md-") and ids[1].startswith("code-")
    # rebuilt from the same cells with fresh random ids (a script, jupytext): the same ids back
    again = tidy_notebook(_authored())
    assert [c.id for c in again.cells] == ids
    # a cell inserted at the top changes no other id
    inserted = _authored()
    inserted.cells.insert(0, nbformat.v4.new_markdown_cell("A new introduction"))
    assert [c.id for c in tidy_notebook(inserted).cells][1:] == ids
    # an edited cell keeps its id (JupyterLab keeps it, and so does tidy)
    nb.cells[3].source = "x = 3  # edited"
    assert [c.id for c in tidy_notebook(nb).cells] == ids


def test_tidy_gives_repeated_cells_distinct_ids_and_replaces_duplicates():
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell("x = 1") for _ in range(3)]
    ids = [c.id for c in tidy_notebook(nb).cells]
    assert len(set(ids)) == 3 and ids[0] == content_cell_id(nb.cells[0])
    nb.cells.append(copy.deepcopy(nb.cells[1]))  # a copied cell carries its id along
    nb.cells[-1].source = "y = 2"
    tidied = [c.id for c in tidy_notebook(nb).cells]
    assert tidied[:3] == ids and tidied[3] not in ids


def test_tidy_file_is_idempotent_to_the_byte(tmp_path):
    path = tmp_path / "00-a.ipynb"
    nbformat.write(_authored(), path)
    assert tidy_file(path) is True
    first = path.read_bytes()
    assert tidy_file(path) is False and tidy_file(path, check=True) is False
    assert path.read_bytes() == first
    nb = nbformat.read(path, as_version=4)
    nbformat.write(nb, path)  # what refresh_outputs and JupyterLab-like tools write
    assert path.read_bytes() == first


def test_refresh_twice_gives_the_same_bytes_and_one_stream(tmp_path):
    """A check cell whose output arrives in two pieces (a flush, a pause) is stored as one stream."""
    nb = nbformat.v4.new_notebook()
    nb.cells = [
        nbformat.v4.new_code_cell("import time\nvalue = 2"),
        nbformat.v4.new_code_cell(
            "# NBVAL_CHECK_OUTPUT\nprint('✅ first', flush=True)\ntime.sleep(0.3)\nprint('🎉 value', value)"
        ),
    ]
    path = tmp_path / "00-refresh.ipynb"
    nbformat.write(nb, path)
    refresh_outputs(path, timeout=60)
    first = path.read_bytes()
    refresh_outputs(path, timeout=60)
    assert path.read_bytes() == first
    stored = nbformat.read(path, as_version=4)
    assert [o["text"] for o in stored.cells[1].outputs] == ["✅ first\n🎉 value 2\n"]
    assert stored.cells[0].outputs == [] and all(CELL_ID_RE.match(c.id) for c in stored.cells)


def test_student_edition_keeps_the_sources_cell_ids():
    nb = tidy_notebook(_authored())
    assert [c.id for c in student_notebook(nb).cells] == [c.id for c in nb.cells]


SOLUTION_CELL = {
    "grade": False,
    "grade_id": "answer-area",
    "locked": False,
    "schema_version": 3,
    "solution": True,
}
CHECK_CELL = {
    "grade": True,
    "grade_id": "check-area",
    "locked": True,
    "points": 1,
    "schema_version": 3,
    "solution": False,
}


def test_tidy_writes_nbgraders_metadata_from_the_cells_content():
    """nbgrader refuses a solution block outside a solution cell and scores only graded cells."""
    nb = _authored()
    own = {"grade": True, "grade_id": "essay", "locked": False, "points": 2, "solution": True}
    nb.cells.append(nbformat.v4.new_markdown_cell("Why does the elbow collapse?"))
    nb.cells[-1].metadata["nbgrader"] = dict(own, schema_version=3)
    nb.cells[2].metadata["nbgrader"] = dict(CHECK_CELL, points=5, checksum="0" * 32)  # stale
    tidy_notebook(nb)
    assert nb.cells[1].metadata["nbgrader"] == SOLUTION_CELL
    assert nb.cells[2].metadata["nbgrader"] == CHECK_CELL  # 1 point a check, as tpskin grade
    assert "nbgrader" not in nb.cells[0].metadata and "nbgrader" not in nb.cells[3].metadata
    assert nb.cells[4].metadata["nbgrader"] == dict(own, schema_version=3)  # the instructor's own
    # a second check of one exercise gets an id of its own (nbgrader refuses duplicates)
    nb.cells.append(copy.deepcopy(nb.cells[2]))
    nb.cells[-1].source += "  # again"
    assert tidy_notebook(nb).cells[-1].metadata["nbgrader"]["grade_id"] == "check-area-2"
    # cells that stop being a check or a solution cell lose what tidy gave them
    nb.cells[2].source = 'area = check("area")'  # no NBVAL_CHECK_OUTPUT: not a check cell
    nb.cells[1].source = "def area(a, b, c):\n    return 0.0\n"
    tidy_notebook(nb)
    assert "nbgrader" not in nb.cells[1].metadata and "nbgrader" not in nb.cells[2].metadata


def test_nbgrader_metadata_names_the_function_around_the_solution():
    method = "class Shape:\n    def area(self):\n        ### BEGIN SOLUTION\n        return 1\n"
    cell = nbformat.v4.new_code_cell(method + "        ### END SOLUTION\n")
    assert nbgrader_metadata(cell)["grade_id"] == "answer-area"
    assert nbgrader_metadata(nbformat.v4.new_markdown_cell("### BEGIN SOLUTION")) is None


def test_student_edition_keeps_nbgraders_metadata():
    """As nbgrader's own release does: nbgrader can then autograde the student edition too."""
    student = student_notebook(tidy_notebook(_authored()))
    assert student.cells[1].metadata["nbgrader"] == SOLUTION_CELL
    assert student.cells[2].metadata["nbgrader"] == CHECK_CELL
    assert "### BEGIN SOLUTION" not in student.cells[1].source


@pytest.mark.parametrize("path", notebook_paths(ROOT / "notebooks"), ids=lambda p: p.stem)
def test_committed_notebooks_are_tidy(path):
    """What git stores is what `tpskin tidy` writes: no random ids, no stray outputs or metadata."""
    assert not tidy_file(path, check=True), f"run: tpskin tidy {path.relative_to(ROOT)}"

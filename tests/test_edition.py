"""The student edition: solutions become stubs, hints stay, outputs go, students' work is never overwritten."""

import nbformat
import pytest

from tpskin.edition import EditionError, make_student_edition, student_notebook, student_source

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

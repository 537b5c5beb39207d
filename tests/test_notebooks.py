"""The workbook's notebooks: the instructor's sources pass nbval; the student edition runs to the end."""

import os
import subprocess
from pathlib import Path

import nbformat
import pytest
from labdriver import find_chromium, student_edition_problems
from nbclient import NotebookClient

from tpskin.edition import CHECK_MARK, is_check_cell, make_student_edition, notebook_paths
from tpskin.grading import nbval_command

ROOT = Path(__file__).resolve().parents[1]
SOURCES = notebook_paths(ROOT / "notebooks")
IDS = [p.stem for p in SOURCES]


def test_workbook_has_its_notebooks():
    names = [p.name for p in SOURCES]
    for expected in ("00-start-here.ipynb", "01-surfaces-and-off.ipynb", "02-normals.ipynb"):
        assert expected in names


@pytest.mark.parametrize("path", SOURCES, ids=IDS)
def test_notebook_files_are_valid_nbformat(path):
    """JupyterLab and nbconvert refuse a notebook that nbformat's schema refuses (a cell type "md"...)."""
    nbformat.validate(nbformat.read(path, as_version=4))


@pytest.mark.parametrize("path", SOURCES, ids=IDS)
def test_source_check_cells_store_passing_outputs(path):
    """Grading compares against these outputs: every check cell must hold a fully passing result."""
    nb = nbformat.read(path, as_version=4)
    checks = [c for c in nb.cells if is_check_cell(c)]
    for cell in checks:
        text = "".join(o.get("text", "") for o in cell.outputs if o.get("output_type") == "stream")
        assert "checks pass." in text and "🎉" in text, (
            f"{path.name}: check cell without passing output:\n{cell.source}"
        )
        assert cell.execution_count is not None
        assert cell.metadata.get("editable") is False and cell.metadata.get("deletable") is False
    for cell in nb.cells:
        if cell.cell_type == "code" and not is_check_cell(cell):
            assert not cell.outputs, (
                f"{path.name}: stored outputs outside check cells (keep the repo lean)"
            )


@pytest.mark.notebooks
@pytest.mark.parametrize("path", SOURCES, ids=IDS)
def test_source_notebook_passes_nbval(path, tmp_path):
    """What an instructor runs: nbval re-runs the notebook and compares the check cells' outputs."""
    result = subprocess.run(
        nbval_command(path, rootdir=tmp_path, cell_timeout=900),
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=1800,
    )
    assert result.returncode == 0, result.stdout[-6000:] + result.stderr[-3000:]
    assert " passed" in result.stdout


@pytest.fixture(scope="module")
def student_edition(tmp_path_factory):
    out = tmp_path_factory.mktemp("student")
    return make_student_edition(ROOT / "notebooks", out)


@pytest.mark.parametrize("index", range(len(SOURCES)), ids=IDS)
def test_student_edition_has_no_solutions(student_edition, index):
    """Solutions removed: every exercise is the stub that says 'not done yet'."""
    nb = nbformat.read(student_edition[index], as_version=4)
    text_all = "".join("".join(c.source) for c in nb.cells)
    assert "### BEGIN SOLUTION" not in text_all
    if CHECK_MARK in text_all:
        assert 'raise NotImplementedError("not done yet")' in text_all


#: Where Chromium is installed (and always under CI), tests/test_browser.py runs this same student
#: edition to the end in a real JupyterLab and asserts the same of it (`student_edition_problems`);
#: running it a second time headless would add minutes and nothing else, so the headless run is
#: collected only on machines without a browser.
IN_THE_BROWSER = find_chromium() is not None or bool(os.environ.get("CI"))

if IN_THE_BROWSER:

    def test_the_browser_test_runs_every_student_notebook_to_the_end():
        """The headless run is left to tests/test_browser.py: its JupyterLab test is parametrized over
        every notebook and asserts of each what the headless run would (`student_edition_problems`)."""
        import test_browser

        test = test_browser.test_notebook_runs_live_and_its_first_slider_moves_its_view
        (mark,) = [m for m in test.pytestmark if m.name == "parametrize"]
        assert list(mark.args[1]) == [p.name for p in SOURCES]
        assert "student_edition_problems" in test.__code__.co_names, (
            "the browser test no longer asserts that the student edition ran to the end"
        )

else:

    @pytest.mark.notebooks
    @pytest.mark.parametrize("index", range(len(SOURCES)), ids=IDS)
    def test_student_edition_runs_to_the_end(student_edition, index):
        """Every check says 'not done yet', and every cell after them still runs (headless)."""
        path = student_edition[index]
        nb = nbformat.read(path, as_version=4)
        NotebookClient(
            nb,
            timeout=900,
            kernel_name="python3",
            resources={"metadata": {"path": str(path.parent)}},
        ).execute()
        cells = [
            (
                c.source,
                "".join(o.get("text", "") for o in c.outputs if o.get("output_type") == "stream"),
                [f"{o.ename}: {o.evalue}" for o in c.outputs if o.get("output_type") == "error"],
            )
            for c in nb.cells
            if c.cell_type == "code"
        ]
        problems = student_edition_problems(cells)
        assert not problems, "\n".join(problems)


def test_links_between_notebooks_resolve():
    import re

    names = {p.name for p in SOURCES}
    for path in SOURCES:
        nb = nbformat.read(path, as_version=4)
        for cell in nb.cells:
            if cell.cell_type == "markdown":
                for target in re.findall(r"\]\(([^)#]+\.ipynb)", cell.source):
                    assert target in names, f"{path.name} links to {target}, which does not exist"

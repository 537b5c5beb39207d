"""One source, two editions: the instructor's notebooks and the student edition made from them.

The notebooks in ``notebooks/`` are the instructor's sources. Each exercise holds its solution between
nbgrader's markers, inside a function body::

    def read_off_simple(path):
        \"\"\"...\"\"\"
        ### BEGIN SOLUTION
        # HINT: the header line is followed by the three counts
        with open(path) as f:
            ...
        ### END SOLUTION

`student_source` replaces what is between the markers by a stub that keeps the ``# HINT`` lines and raises
``NotImplementedError``; `make_student_edition` does it for every notebook and clears all outputs.
`refresh_outputs` runs a source notebook and keeps only the outputs that grading compares: those of the
check cells (marked ``# NBVAL_CHECK_OUTPUT``), which it also locks against editing.
"""

from __future__ import annotations

import copy
import re
from pathlib import Path

__all__ = [
    "BEGIN",
    "END",
    "CHECK_MARK",
    "is_check_cell",
    "student_source",
    "student_notebook",
    "make_student_edition",
    "refresh_outputs",
    "notebook_paths",
]

BEGIN = "### BEGIN SOLUTION"
END = "### END SOLUTION"
CHECK_MARK = "# NBVAL_CHECK_OUTPUT"
_BEGIN_RE = re.compile(r"^(?P<indent>[ \t]*)### BEGIN SOLUTION[ \t]*$")
_END_RE = re.compile(r"^[ \t]*### END SOLUTION[ \t]*$")
_HINT_RE = re.compile(r"^[ \t]*# HINT:?\s?(?P<text>.*)$")


class EditionError(ValueError):
    """A source notebook does not follow the exercise pattern (says which notebook, cell and line)."""


def is_check_cell(cell) -> bool:
    return cell.get("cell_type") == "code" and CHECK_MARK in _text(cell.get("source", ""))


def _text(source) -> str:
    return "".join(source) if isinstance(source, list) else source


def student_source(source: str, *, where: str = "cell") -> str:
    """Replace every solution block of a code cell by a stub.

    Raises
    ------
    EditionError
        For a block that is not closed, is nested, or is not inside a function (a top-level
        ``raise NotImplementedError`` would stop the student's notebook at that cell).
    """
    out, inside, indent, hints, begin_line = [], False, "", [], 0
    for number, line in enumerate(source.splitlines(), start=1):
        begin = _BEGIN_RE.match(line)
        if begin:
            if inside:
                raise EditionError(f"{where}, line {number}: {BEGIN} inside another solution block")
            indent = begin.group("indent")
            if not indent:
                raise EditionError(
                    f"{where}, line {number}: a solution block must be inside a function body"
                    " (indented), so that the student edition still runs"
                )
            inside, hints, begin_line = True, [], number
            continue
        if _END_RE.match(line):
            if not inside:
                raise EditionError(f"{where}, line {number}: {END} without {BEGIN}")
            out.extend(f"{indent}# {h}" if h else f"{indent}#" for h in hints)
            out.append(f"{indent}# YOUR CODE HERE")
            out.append(f'{indent}raise NotImplementedError("not done yet")')
            inside = False
            continue
        if inside:
            hint = _HINT_RE.match(line)
            if hint:
                hints.append("Hint: " + hint.group("text") if not hints else hint.group("text"))
            continue
        out.append(line)
    if inside:
        raise EditionError(f"{where}, line {begin_line}: {BEGIN} is never closed by {END}")
    text = "\n".join(out)
    try:
        compile(text, where, "exec")
    except SyntaxError as exc:
        raise EditionError(f"{where}: the student version does not compile: {exc}") from None
    return text


def _is_magic_free(text):
    return not any(line.lstrip().startswith(("%", "!")) for line in text.splitlines())


def student_notebook(nb, *, name="notebook"):
    """The student edition of one notebook (a new nbformat object; ``nb`` is not modified)."""
    nb = copy.deepcopy(nb)
    for index, cell in enumerate(nb.cells):
        if cell.cell_type == "code":
            text = _text(cell.source)
            if BEGIN in text or END in text:
                where = f"{name}, cell {index}"
                if _is_magic_free(text):
                    cell.source = student_source(text, where=where)
                else:
                    raise EditionError(
                        f"{where}: an exercise cell must be plain Python (no magics)"
                    )
            cell.outputs = []
            cell.execution_count = None
        cell.metadata.pop("execution", None)
        if is_check_cell(cell):
            cell.metadata["editable"] = False
            cell.metadata["deletable"] = False
    nb.metadata.setdefault("tpskin", {})["edition"] = "student"
    return nb


def notebook_paths(directory) -> list[Path]:
    """The workbook's notebooks, in order (``NN-topic.ipynb``)."""
    return sorted(p for p in Path(directory).glob("[0-9][0-9]-*.ipynb"))


def make_student_edition(source_dir, out_dir, *, only_missing=False, force=False) -> list[Path]:
    """Write the student edition of every notebook of ``source_dir`` into ``out_dir``.

    Parameters
    ----------
    only_missing : bool
        Write only the notebooks that ``out_dir`` does not have yet (a student's working folder:
        their work is never overwritten; a kit update only adds new notebooks).
    force : bool
        Overwrite existing notebooks (never used on a student's folder).

    Returns
    -------
    list of Path
        The notebooks written.
    """
    sources = notebook_paths(source_dir)
    if not sources:
        raise EditionError(f"no notebooks (NN-topic.ipynb) in {source_dir}")
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    existing = [out_dir / p.name for p in sources if (out_dir / p.name).exists()]
    if existing and not (only_missing or force):
        names = ", ".join(p.name for p in existing)
        raise EditionError(
            f"{out_dir} already has {names}: refusing to overwrite (pass force=True or"
            " only_missing=True)"
        )
    written = []
    for path in sources:
        target = out_dir / path.name
        if target.exists() and only_missing:
            continue
        import nbformat  # here, not above: a launch with nothing to write never pays its import

        nb = nbformat.read(path, as_version=4)
        student = student_notebook(nb, name=path.name)
        tmp = target.with_suffix(".ipynb.tmp")
        nbformat.write(student, tmp)
        tmp.replace(target)  # atomic: a half-written notebook never replaces a good one
        written.append(target)
    return written


def refresh_outputs(path, *, timeout=600, kernel_name="python3"):
    """Run a source notebook headless and keep only the check cells' outputs (what grading compares).

    Raises ``nbclient.exceptions.CellExecutionError`` when a cell fails. Writes the notebook in place.
    """
    import os

    import nbformat
    from nbclient import NotebookClient

    path = Path(path)
    nb = nbformat.read(path, as_version=4)
    env_before = os.environ.get("TPSKIN_VIEWER")
    os.environ["TPSKIN_VIEWER"] = "static"
    try:
        NotebookClient(
            nb,
            timeout=timeout,
            kernel_name=kernel_name,
            resources={"metadata": {"path": str(path.parent)}},
        ).execute()
    finally:
        if env_before is None:
            os.environ.pop("TPSKIN_VIEWER", None)
        else:
            os.environ["TPSKIN_VIEWER"] = env_before
    count = 0
    for cell in nb.cells:
        cell.metadata.pop("execution", None)
        if cell.cell_type != "code":
            continue
        if is_check_cell(cell):
            count += 1
            cell.execution_count = count
            cell.metadata["editable"] = False
            cell.metadata["deletable"] = False
            for out in cell.outputs:
                out.pop("metadata", None) if out.get("output_type") == "stream" else None
        else:
            cell.outputs = []
            cell.execution_count = None
    nb.metadata.pop("widgets", None)
    nb.metadata.pop("jupytext", None)
    nbformat.write(nb, path)
    return nb

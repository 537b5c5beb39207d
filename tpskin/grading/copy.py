"""The notebook that is run: the student's cells, with the instructor's check cells put back and sealed.

`graded_copy` restores every check cell (and its reference output) from the source notebook and makes
each call `tpskin.checks.graded_check`; the copy's first cell (`SEAL_CELL`) records tpskin's checker
before any student code runs. `suspicious` lists the student code that could make a check print what
it did not compute, `retired_calls` the checks of exercises the workbook has renamed since.
"""

from __future__ import annotations

import ast
import copy
import re

from ..cells import check_name, is_check_cell, source_of

__all__ = [
    "SEAL_CELL",
    "SUBMITTED_CELL",
    "graded_copy",
    "code_cells",
    "submitted_number",
    "suspicious",
    "retired_calls",
]

#: The metadata key of a graded copy's cell: the number of the submission's code cell it stands for.
SUBMITTED_CELL = "tpskin_submitted_cell"

#: The first cell of every graded copy: record tpskin's checker before any student code runs.
SEAL_CELL = (
    "# the grader: record tpskin's checker before any student code runs\n"
    "import tpskin.checks\ntpskin.checks.seal()"
)


def suspicious(nb) -> list[str]:
    """Student code that could make a check print what it did not compute (reported, not punished)."""
    found = []
    for index, cell in enumerate(nb.cells):
        if cell.cell_type != "code" or is_check_cell(cell):
            continue
        source = source_of(cell)
        try:
            tree = ast.parse(source)
        except SyntaxError:
            continue
        for node in ast.walk(tree):
            names = []
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                names.append(node.name)
            elif isinstance(node, (ast.Assign, ast.AugAssign, ast.AnnAssign)):
                targets = node.targets if isinstance(node, ast.Assign) else [node.target]
                for t in targets:
                    if isinstance(t, ast.Name):
                        names.append(t.id)
                    elif isinstance(t, ast.Attribute):
                        names.append(ast.unparse(t))
            elif isinstance(node, ast.Import | ast.ImportFrom):
                names.extend(
                    alias.asname or alias.name for alias in node.names if alias.asname == "check"
                )
            for name in names:
                if name in ("check", "print") or name.startswith(
                    ("tpskin.checks", "checks.", "builtins")
                ):
                    found.append(f"cell {index} redefines {name}")
        if "NBVAL_" in source:
            found.append(f"cell {index} has an nbval marker")
    return found


def _mentioned(nb, name) -> bool:
    """Whether a code cell of ``nb`` checks ``name`` or mentions it (defines, assigns, calls...)."""
    word = re.compile(rf"\b{re.escape(name)}\b")
    return any(c.cell_type == "code" and word.search(source_of(c)) for c in nb.cells)


def graded_copy(source_nb, submission_nb):
    """The notebook to run: the submission with the source's check cells (and outputs) restored.

    Returns ``(notebook, exercises)`` where ``exercises`` maps each check's exercise name to the index of its
    cell among the copy's code cells (what nbval calls "Cell N"). Each code cell that comes from the submission
    records which of its code cells it stands for (`submitted_number`). A deleted check cell is put back, but
    not the check of an exercise that no code cell of the submission mentions (newer than the
    student's notebook, say): that exercise is missing from ``exercises`` and is not run.
    """
    reference = {check_name(c): c for c in source_nb.cells if is_check_cell(c) and check_name(c)}
    nb = copy.deepcopy(submission_nb)
    cells, seen, number = [], set(), 0
    for cell in nb.cells:
        name = check_name(cell) if cell.cell_type == "code" else None
        number += cell.cell_type == "code"
        if name in reference and name not in seen:
            cells.append(copy.deepcopy(reference[name]))
            cells[-1].metadata[SUBMITTED_CELL] = number
            seen.add(name)
            continue
        if cell.cell_type == "code":
            cell.metadata[SUBMITTED_CELL] = number
            source = source_of(cell)
            if "NBVAL_" in source:  # no student cell may steer nbval (skip, ignore, check)
                cell.source = re.sub(
                    r"#\s*NBVAL_\w+", "# (nbval marker removed by the grader)", source
                )
            if is_check_cell(cell) or name is not None:
                continue  # a second copy of a check cell, or a check of an unknown exercise
            cell.outputs = []
            cell.execution_count = None
        cells.append(cell)
    # put back deleted check cells: after the cell defining the exercise's function, else at the end
    for name, ref in reference.items():
        if name in seen or not _mentioned(submission_nb, name):
            continue
        at = len(cells)
        for i, cell in enumerate(cells):
            source = source_of(cell)
            if cell.cell_type == "code" and re.search(rf"^\s*def\s+{name}\s*\(", source, re.M):
                at = i + 1
        cells.insert(at, copy.deepcopy(ref))
    for cell in cells:
        if is_check_cell(cell) and check_name(cell) in reference:
            cell.source = _sealed_source(cell.source)
    nb.cells = [_new_code_cell(SEAL_CELL), *cells]
    exercises, code_index = {}, 0
    for cell in nb.cells:
        if cell.cell_type == "code":
            if is_check_cell(cell) and check_name(cell) in reference:
                exercises[check_name(cell)] = code_index
            code_index += 1
    return nb, exercises


_PLAIN_CHECK = re.compile(r"""\bcheck\(\s*(["'])([A-Za-z_][A-Za-z0-9_]*)\1\s*\)""")


def _sealed_source(source):
    """A check cell's source calling `tpskin.checks.graded_check` (not whatever ``check`` is bound to)."""
    source = source if isinstance(source, str) else "".join(source)
    return _PLAIN_CHECK.sub(
        lambda m: (
            f'__import__("tpskin.checks").checks.graded_check({m.group(1)}{m.group(2)}'
            f"{m.group(1)}, globals())"
        ),
        source,
    )


def _new_code_cell(source):
    import nbformat

    return nbformat.v4.new_code_cell(source)


def retired_calls(nb):
    """{new exercise: old name} for the check cells of exercises the workbook renamed since."""
    from .. import exercises

    found = {}
    for cell in nb.cells:
        name = check_name(cell) if cell.cell_type == "code" else None
        if name and name not in exercises.names() and exercises.retired(name):
            found[exercises.retired(name)[0]] = name
    return found


def submitted_number(cell):
    """The number (from 1, in order) of the submission's code cell that a graded copy's ``cell`` stands
    for; None for the cells the grader added (its seal, a deleted check cell put back)."""
    return cell.get("metadata", {}).get(SUBMITTED_CELL)


def code_cells(nb):
    """The code cells of ``nb``, in order: what nbval numbers "Cell 0", "Cell 1"..."""
    return [c for c in nb.cells if c.cell_type == "code"]

"""What a cell of the workbook's notebooks is: a check cell and the exercise it checks, a solution cell.

One home for the exercise pattern as it appears in a notebook (docs/authoring.md), read by the student
edition (`tpskin.edition`), the grader (`tpskin.grading`) and the TP's gathering of a student's functions
(`tpskin.student`):

* a **check cell** starts with the nbval marker `CHECK_MARK` and calls ``check("name")``: `is_check_cell`,
  `check_name` (the grader's copy calls ``graded_check("name", ...)``: the same name);
* a **solution cell** holds the exercise's function with its solution between `BEGIN` and `END`; once
  `tpskin tidy` has written nbgrader's metadata its ``grade_id`` is ``answer-<function>``
  (`solution_name`).

Cells are nbformat nodes or plain dicts (``cell["source"]`` a string or a list of lines).
"""

from __future__ import annotations

import re

__all__ = [
    "BEGIN",
    "END",
    "CHECK_MARK",
    "CHECK_CALL",
    "source_of",
    "is_check_cell",
    "check_name",
    "solution_name",
]

BEGIN = "### BEGIN SOLUTION"
END = "### END SOLUTION"
#: The first line of every check cell: nbval compares the cell's output with the stored one.
CHECK_MARK = "# NBVAL_CHECK_OUTPUT"
#: ``check("name")`` or the grader's ``graded_check("name"``: group 1 is the exercise's name.
CHECK_CALL = re.compile(r"""\b(?:graded_)?check\(\s*["']([A-Za-z_][A-Za-z0-9_]*)["']""")


def source_of(cell) -> str:
    """The cell's source as one string."""
    source = cell.get("source", "")
    return "".join(source) if isinstance(source, list) else source


def is_check_cell(cell) -> bool:
    """Whether ``cell`` is a check cell: a code cell holding the nbval marker `CHECK_MARK`.

    >>> is_check_cell({"cell_type": "code", "source": ['# NBVAL_CHECK_OUTPUT\\n', 'f = check("f")']})
    True
    >>> is_check_cell({"cell_type": "markdown", "source": "# NBVAL_CHECK_OUTPUT"})
    False
    """
    return cell.get("cell_type") == "code" and CHECK_MARK in source_of(cell)


def check_name(cell) -> str | None:
    """The exercise a cell checks (its first ``check("name")``), or None.

    >>> check_name({"cell_type": "code", "source": 'slerp = check("slerp")'})
    'slerp'
    """
    found = CHECK_CALL.search(source_of(cell))
    return found.group(1) if found else None


def solution_name(cell) -> str | None:
    """The function a solution cell answers, from nbgrader's ``grade_id`` ``answer-<function>``.

    A second cell for one function (``answer-<function>-1``) answers the same function. None for a
    cell without that metadata.

    >>> solution_name({"cell_type": "code", "metadata": {"nbgrader": {"grade_id": "answer-slerp-1"}}})
    'slerp'
    """
    if cell.get("cell_type") != "code":
        return None
    grade_id = str(cell.get("metadata", {}).get("nbgrader", {}).get("grade_id", ""))
    if not grade_id.startswith("answer-"):
        return None
    return re.sub(r"-\d+$", "", grade_id.removeprefix("answer-")) or None


#: A function defined at a cell's top level: group 1 is its name.
TOP_LEVEL_DEF = re.compile(r"(?m)^def\s+([A-Za-z_]\w*)\s*\(")


def solution_cells(notebook, *, by_definition=False) -> list[tuple[str, str]]:
    """``(function, source)`` of each solution cell of a notebook (its JSON as a dict), in order.

    A solution cell is known by nbgrader's metadata (`solution_name`). With ``by_definition``, a
    code cell that lost it (a student's copy-paste into a new cell) counts too when it defines, at
    its top level, the function of one of the notebook's check cells.

    >>> cells = [
    ...     {"cell_type": "code", "metadata": {"nbgrader": {"grade_id": "answer-f"}}, "source": "x"},
    ...     {"cell_type": "code", "source": "def g(x):\\n    return x"},
    ...     {"cell_type": "code", "source": "# NBVAL_CHECK_OUTPUT\\ng = check('g')"},
    ... ]
    >>> [name for name, _ in solution_cells({"cells": cells})]
    ['f']
    >>> [name for name, _ in solution_cells({"cells": cells}, by_definition=True)]
    ['f', 'g']
    """
    cells = [c for c in notebook.get("cells", []) if isinstance(c, dict)]
    checked = {check_name(c) for c in cells if is_check_cell(c)} - {None}
    found = []
    for cell in cells:
        name = solution_name(cell)
        if name is None and by_definition and cell.get("cell_type") == "code":
            if not is_check_cell(cell):
                defined = TOP_LEVEL_DEF.findall(source_of(cell))
                name = next((n for n in defined if n in checked), None)
        if name is not None:
            found.append((name, source_of(cell)))
    return found

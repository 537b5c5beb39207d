"""What a cell of the workbook is: check cells and their exercise, solution cells and their function."""

import nbformat

from tpskin._kit import folder
from tpskin.cells import CHECK_CALL, check_name, is_check_cell, solution_cells, solution_name
from tpskin.edition import notebook_paths


def test_every_check_cell_of_the_workbook_names_its_exercise_and_every_solution_its_function():
    seen_checks, seen_solutions = 0, 0
    for path in notebook_paths(folder("notebooks")):
        for cell in nbformat.read(path, as_version=4).cells:
            if is_check_cell(cell):
                seen_checks += 1
                name = check_name(cell)
                assert name and f'check("{name}")' in cell.source, (path.name, cell.source)
            name = solution_name(cell)
            if name is not None:
                seen_solutions += 1
                assert f"def {name}(" in cell.source, (path.name, cell.source[:200])
    assert seen_checks >= 30 and seen_solutions >= seen_checks


def test_the_graders_call_names_the_same_exercise_and_other_cells_none():
    graded = {
        "cell_type": "code",
        "source": '__import__("tpskin.checks").checks.graded_check("slerp", globals())',
    }
    assert check_name(graded) == "slerp" and not is_check_cell(graded)
    assert check_name({"cell_type": "code", "source": "x = 1"}) is None
    assert CHECK_CALL.findall("a = check('a'); b = check( \"b\" )") == ["a", "b"]
    assert (
        solution_name({"cell_type": "code", "metadata": {"nbgrader": {"grade_id": "check-x"}}})
        is None
    )
    assert (
        solution_name({"cell_type": "markdown", "metadata": {"nbgrader": {"grade_id": "answer-x"}}})
        is None
    )


def _code(source, grade_id=None):
    metadata = {"nbgrader": {"grade_id": grade_id, "solution": True}} if grade_id else {}
    return {"cell_type": "code", "metadata": metadata, "source": source}


def test_solution_cells_come_in_order_and_a_lost_cell_only_by_its_checked_function():
    nb = {
        "cells": [
            _code("def slerp(a, b, t):\n    return a", "answer-slerp"),
            "not a cell",
            _code("def helper():\n    pass\ndef twist(p):\n    return p"),  # lost its metadata
            _code("def unrelated():\n    pass"),
            _code("    def slerp(a):  # not at the top level\n        pass"),
            _code("x = 1", "answer-slerp-1"),
            _code('# NBVAL_CHECK_OUTPUT\nslerp = check("slerp")'),
            _code('# NBVAL_CHECK_OUTPUT\ntwist = check("twist")'),
        ]
    }
    assert [name for name, _ in solution_cells(nb)] == ["slerp", "slerp"]
    found = solution_cells(nb, by_definition=True)
    assert [name for name, _ in found] == ["slerp", "twist", "slerp"]
    assert found[1][1].startswith("def helper()")
    # a check cell defining the function is never a solution
    nb["cells"].append(_code('# NBVAL_CHECK_OUTPUT\ndef twist(p):\n    pass\ncheck("twist")'))
    assert len(solution_cells(nb, by_definition=True)) == 3

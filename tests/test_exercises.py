"""The one registry of exercises: every notebook check names a declared exercise, and vice versa."""

import json
from pathlib import Path

import pytest

import tpskin.exercises
from tpskin.cells import CHECK_CALL
from tpskin.checks import Exercise

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"


def _checked_names():
    found = {}
    for path in sorted(NOTEBOOKS.glob("[0-9][0-9]-*.ipynb")):
        for cell in json.loads(path.read_text())["cells"]:
            if cell["cell_type"] == "code":
                for name in CHECK_CALL.findall("".join(cell["source"])):
                    found.setdefault(name, []).append(path.name)
    return found


def test_every_check_in_the_notebooks_is_declared_once_and_every_exercise_is_used():
    checked = _checked_names()
    declared = tpskin.exercises.names()
    assert len(declared) == len(set(declared))
    assert sorted(checked) == sorted(declared)
    assert all(len(where) == 1 for where in checked.values()), checked


def test_get_returns_the_exercise_or_names_the_known_ones():
    ex = tpskin.exercises.get("triangle_area")
    assert isinstance(ex, Exercise) and ex.name == "triangle_area"
    with pytest.raises(KeyError, match=r"no exercise named 'nope'; known: \[.*'triangle_area'"):
        tpskin.exercises.get("nope")


def test_every_exercise_declares_cases_the_student_has_not_seen():
    missing = [n for n in tpskin.exercises.names() if tpskin.exercises.get(n).random_cases is None]
    assert not missing, f"no random_cases for: {missing}"

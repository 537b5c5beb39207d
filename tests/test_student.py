"""Gathering a student's functions from their saved notebooks: the right piece runs, and the table says so.

A fake work folder holds notebooks as a student saves them (solution cells tagged by nbgrader's
``answer-<function>``): a function that passes, one that does not, a syntax error, an exception and an
endless loop at definition time, a function that loops forever when called, one not written yet, a
missing notebook.
"""

import json

import numpy as np
import pytest

import tpskin
from tpskin import exercises, student

SLERP = '''
def slerp(q0, q1, t):
    """A right slerp, written out."""
    q0, q1 = np.asarray(q0, dtype=float), np.asarray(q1, dtype=float)
    d = float(q0 @ q1)
    if d < 0:
        q1, d = -q1, -d
    alpha = np.arccos(min(d, 1.0))
    if alpha < 1e-9:
        q = (1 - t) * q0 + t * q1
    else:
        q = (np.sin((1 - t) * alpha) * q0 + np.sin(t * alpha) * q1) / np.sin(alpha)
    print("a debugging print the table must not show")
    return q / np.linalg.norm(q)
'''

ROTATE_ABOUT = """
def rotate_about(points, axis, angle, center):
    raise NotImplementedError("not done yet")
"""

FK_TRANSPOSED = """
def forward_kinematics(parents, local_frames, local_rotations):
    world = np.zeros((len(parents), 4, 4))
    for i, p in enumerate(parents):
        r = np.eye(4)
        r[:3, :3] = np.asarray(local_rotations[i]).T  # wrong: the transpose
        world[i] = (np.eye(4) if p < 0 else world[p]) @ local_frames[i] @ r
    return world
"""

RIGID_SYNTAX_ERROR = """
def rigid_skinning(vertices, labels, frames, bind_frames)
    return vertices
"""

DISTANCE_THEN_LOOP = """
def point_segment_distance(points, a, b):
    return np.zeros(len(points))

while True:  # at the top of the cell: the cell never ends, whatever it catches
    try:
        pass
    except Exception:
        pass
"""

WEIGHTS_CALLING_DISTANCE = """
def skinning_weights(points, segments, power=1.0, epsilon=1e-6):
    d = np.stack([point_segment_distance(points, a, b) for a, b in segments], axis=1)
    alpha = 1.0 / (d + epsilon) ** power
    return alpha / alpha.sum(axis=1, keepdims=True)
"""

A_CELL_THAT_EXITS = """
import sys

sys.exit("a cell that ends the program")
"""

LBS_RAISES_AT_DEFINITION = """
SCALE = 1 / 0

def linear_blend_skinning(vertices, weights, transforms):
    return vertices
"""

ROTATION_LOOPS_WHEN_CALLED = """
def interpolate_rotation(times, quaternions, t):
    while True:
        pass
"""


def _notebook(path, cells):
    """Write a notebook whose code cells are ``(function, source)`` solution cells."""
    nb = {
        "cells": [
            {
                "cell_type": "code",
                "execution_count": None,
                "id": f"cell-{k}",
                "metadata": {"nbgrader": {"grade_id": f"answer-{name}", "solution": True}},
                "outputs": [],
                "source": source,
            }
            for k, (name, source) in enumerate(cells)
        ]
        + [{"cell_type": "markdown", "id": "text", "metadata": {}, "source": "# not a solution"}],
        "metadata": {"kernelspec": {"name": "python3", "display_name": "Python 3"}},
        "nbformat": 4,
        "nbformat_minor": 5,
    }
    path.write_text(json.dumps(nb))


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    folder = tmp_path_factory.mktemp("work")
    _notebook(folder / "03-rotations.ipynb", [("rotate_about", ROTATE_ABOUT), ("slerp", SLERP)])
    _notebook(
        folder / "05-skeleton-and-rigid-skinning.ipynb",
        [("forward_kinematics", FK_TRANSPOSED), ("rigid_skinning", RIGID_SYNTAX_ERROR)],
    )
    _notebook(
        folder / "06-smooth-skinning.ipynb",
        [
            ("point_segment_distance", DISTANCE_THEN_LOOP),
            ("skinning_weights", WEIGHTS_CALLING_DISTANCE),
            ("linear_blend_skinning", LBS_RAISES_AT_DEFINITION),
        ],
    )
    _notebook(
        folder / "09-character-animation.ipynb",
        [("interpolate_rotation", ROTATION_LOOPS_WHEN_CALLED)],
    )
    # no 07: dual_quaternion_blend's notebook is missing; 10's cell calls sys.exit
    _notebook(folder / "10-beyond-skinning.ipynb", [("blend_shapes", A_CELL_THAT_EXITS)])
    return folder


@pytest.fixture(scope="module")
def gathered(work, capsys_module):
    return capsys_module(
        lambda: student.gather(folder=work, cell_time_limit=0.5, check_time_limit=1.0)
    )


@pytest.fixture(scope="module")
def capsys_module():
    """Run a function, return (its result, what it printed)."""
    import contextlib
    import io

    def run(f):
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            result = f()
        return result, out.getvalue()

    return run


def _reference(name):
    return exercises.get(name).reference


def _line(printed, name):
    (line,) = [row for row in printed.splitlines() if row.startswith(f"{name} ")]
    return line


def test_a_passing_function_is_the_students_own(gathered):
    mine, printed = gathered
    assert mine["slerp"] is not _reference("slerp")
    assert mine["slerp"].__code__.co_filename.startswith("<03-rotations.ipynb")
    q = mine["slerp"]([1, 0, 0, 0], tpskin.quaternion_from_axis_angle([0, 0, 1], np.pi / 2), 0.5)
    assert np.allclose(q, tpskin.quaternion_from_axis_angle([0, 0, 1], np.pi / 4))
    assert mine.piece("slerp").yours and mine.piece("slerp").notebook == "03-rotations.ipynb"
    assert "yours ✅: passes its 5 checks" in _line(printed, "slerp")
    assert "debugging print" not in printed


def test_a_failing_function_gives_the_reference_and_says_how_many_checks_pass(gathered):
    mine, printed = gathered
    assert mine["forward_kinematics"] is _reference("forward_kinematics")
    line = _line(printed, "forward_kinematics")
    assert "tpskin's reference: yours does not pass yet (" in line
    n_cases = len(list(exercises.get("forward_kinematics").cases()))
    # the transpose only shows where a joint turns: the two bind poses pass
    assert f"(2 of {n_cases} checks)" in line
    assert "yours ✅" not in line


def test_a_syntax_error_gives_the_reference_and_its_line(gathered):
    mine, printed = gathered
    assert mine["rigid_skinning"] is _reference("rigid_skinning")
    assert "tpskin's reference: a syntax error in your cell (line 2" in _line(
        printed, "rigid_skinning"
    )


def test_an_endless_loop_in_a_cell_is_stopped_and_the_next_cells_use_the_reference(gathered):
    mine, printed = gathered
    assert mine["point_segment_distance"] is _reference("point_segment_distance")
    assert "still running after 0.5 s (an endless loop?)" in _line(
        printed, "point_segment_distance"
    )
    # skinning_weights calls point_segment_distance: as in the notebook, it got tpskin's (the
    # cell's own zeros would make every weight equal and fail), so it passes
    assert mine.piece("skinning_weights").yours, _line(printed, "skinning_weights")


def test_an_exception_at_definition_time_gives_the_reference(gathered):
    mine, printed = gathered
    assert mine["linear_blend_skinning"] is _reference("linear_blend_skinning")
    assert "your cell raised ZeroDivisionError: division by zero" in _line(
        printed, "linear_blend_skinning"
    )


def test_a_function_that_never_returns_is_stopped_by_its_check(gathered):
    mine, printed = gathered
    assert mine["interpolate_rotation"] is _reference("interpolate_rotation")
    assert "yours does not pass yet (0 of" in _line(printed, "interpolate_rotation")


def test_a_missing_notebook_gives_the_reference(gathered):
    mine, printed = gathered
    assert mine["dual_quaternion_blend"] is _reference("dual_quaternion_blend")
    number = exercises.notebook_of("dual_quaternion_blend")[:2]
    assert f"notebook not found (no {number}-*.ipynb next to this one)" in _line(
        printed, "dual_quaternion_blend"
    )


def test_a_function_not_written_yet_says_so(work):
    mine = student.gather(["rotate_about", "slerp"], folder=work, quiet=True)
    assert mine.piece("rotate_about").reason == "not written yet"
    assert mine["rotate_about"] is _reference("rotate_about")
    assert mine.yours == ["slerp"]


def test_pieces_not_yet_exercises_run_tpskins_stand_in_or_are_gathered_once_they_are(gathered):
    mine, printed = gathered
    for name, function in student.STAND_INS.items():
        piece = mine.piece(name)
        if name in exercises.names():  # the chapter that teaches it is there: gathered as any
            assert piece.function is _reference(name) or piece.yours
        else:
            assert piece.function is getattr(tpskin, function)
            assert f"tpskin's {function}: not available" in _line(printed, name)


def test_the_table_never_says_yours_where_tpskin_runs(gathered):
    mine, printed = gathered
    for piece in mine.pieces:
        line = _line(printed, piece.name)
        assert ("yours ✅" in line) == piece.yours, line
        if piece.name in exercises.names():
            assert (piece.function is _reference(piece.name)) != piece.yours
    assert printed.strip().endswith(f"{len(mine.yours)} of {len(mine)} pieces are yours.")


def test_into_puts_the_functions_in_a_namespace_and_the_table_is_the_str(work):
    namespace = {}
    mine = student.gather(["slerp", "forward_kinematics"], folder=work, into=namespace, quiet=True)
    assert namespace == dict(mine)
    assert str(mine) == mine.table() and "slerp" in repr(mine)


def test_a_copy_of_a_notebook_does_not_hide_the_original(tmp_path):
    _notebook(tmp_path / "03-rotations.ipynb", [("slerp", SLERP)])
    _notebook(tmp_path / "03-rotations-Copy1.ipynb", [("slerp", ROTATE_ABOUT)])
    assert student.find_notebook("slerp", tmp_path).name == "03-rotations.ipynb"
    (tmp_path / "03-rotations.ipynb").unlink()
    assert student.find_notebook("slerp", tmp_path).name == "03-rotations-Copy1.ipynb"


def test_a_file_that_is_no_notebook_gives_the_reference(tmp_path):
    (tmp_path / "03-rotations.ipynb").write_text("{ not json")
    mine = student.gather(["slerp"], folder=tmp_path, quiet=True)
    assert mine["slerp"] is _reference("slerp")
    assert "not a readable notebook" in mine.piece("slerp").reason
    with pytest.raises(ValueError, match="not a readable notebook"):
        student.solution_cells(tmp_path / "03-rotations.ipynb")


def test_an_unknown_piece_is_refused():
    with pytest.raises(ValueError, match="no exercise or stand-in named"):
        student.gather(["no_such_function"], quiet=True)


def test_the_kits_own_source_notebooks_pass_every_piece_they_hold():
    from pathlib import Path

    folder = Path(__file__).resolve().parents[1] / "notebooks"
    names = [n for n in student.TP_PIECES if n in exercises.names()]
    mine = student.gather(names, folder=folder, quiet=True)
    assert mine.yours == names, mine.table()


def test_notebook_of_follows_the_chapters_module():
    assert exercises.notebook_of("slerp") == "03-rotations.ipynb"
    assert exercises.notebook_of("linear_blend_skinning") == "06-smooth-skinning.ipynb"
    with pytest.raises(KeyError, match="no exercise named"):
        exercises.notebook_of("nothing")


def test_whose_says_tpskins_for_a_reference_or_a_stand_in_and_yours_otherwise(gathered):
    mine, _ = gathered
    for piece in mine.pieces:
        assert student.whose(piece.name, piece.function) == ("yours" if piece.yours else "tpskin's")
    assert student.whose("pose_character", exercises.get("pose_character").reference) == "tpskin's"
    assert student.whose("pose_character", lambda *args: None) == "yours"


def test_a_cell_that_calls_sys_exit_gives_the_reference(work):
    mine = student.gather(["blend_shapes"], folder=work, quiet=True)
    assert mine["blend_shapes"] is _reference("blend_shapes")
    assert mine.piece("blend_shapes").reason.startswith("your cell raised SystemExit")

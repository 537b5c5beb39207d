"""What an instructor takes away from grading a class for an assignment: the files beside the CSV.

`write_class_files` is what ``tpskin grade --assignment FILE --csv grades.csv`` does after grading:
next to ``grades.csv`` (one row per student, notebook and exercise) it writes

* ``gradebook.csv``: one row per student (`tpskin.grading.gradebook.write_gradebook`);
* ``moodle.csv`` and ``canvas.csv``: the files those platforms' grade import reads as they are;
* ``similar.csv``: the pairs of students whose solution cells are alike (`tpskin.grading.similarity`),
  with the exercises that match — a question for the instructor, never a penalty;
* ``class.html``: the class summary (`tpskin.grading.summary`).

When each student handed in (for the late policy) comes from the assignment's ``submission_times``
CSV, else from the newest modification time of their assignment notebooks.
"""

from __future__ import annotations

import csv
from pathlib import Path

import nbformat

from ..edition import student_notebook, submitted_notebook
from .assignment import folder_submission_time, read_submission_times
from .gradebook import gradebook, write_canvas, write_gradebook, write_moodle
from .similarity import similar_pairs, solution_cells
from .summary import write_class_summary

__all__ = ["class_solutions", "starter_cells", "write_class_files"]


def _read(path):
    try:
        return nbformat.read(path, as_version=4)
    except Exception:  # noqa: BLE001 - an unreadable submission has no solution cells to compare
        return None


def class_solutions(folders, notebooks) -> dict[str, dict[str, str]]:
    """``{student: {exercise: source}}`` of the solution cells the students handed in.

    Parameters
    ----------
    folders : mapping of str to Path
        Each student's submission folder (a former name of a notebook is read too:
        `tpskin.edition.submitted_notebook`).
    notebooks : iterable of str
        The notebooks to read.
    """
    found = {}
    for student, folder in folders.items():
        cells = {}
        for name in notebooks:
            path, _ = submitted_notebook(folder, name)
            nb = _read(path) if path is not None else None
            if nb is not None:
                cells.update(solution_cells(nb))
        found[student] = cells
    return found


def starter_cells(sources) -> dict[str, str]:
    """``{exercise: source}`` of the student edition's solution cells: the code every student got."""
    starter = {}
    for path in sources:
        nb = nbformat.read(path, as_version=4)
        starter.update(solution_cells(student_notebook(nb, name=Path(path).name)))
    return starter


def _submitted_at(assignment, folders):
    if assignment.late.submission_times is not None:
        return read_submission_times(assignment.late.submission_times)
    times = {}
    for student, folder in folders.items():
        paths = [submitted_notebook(folder, name)[0] for name in assignment.notebooks]
        names = [p.name for p in paths if p is not None]
        times[student] = folder_submission_time(folder, names)
    return times


def write_class_files(grades, assignment, *, folders, sources, out_dir, roster=None):
    """Write the gradebook, the platforms' files, the similar pairs and the class summary.

    Parameters
    ----------
    grades : list of NotebookGrade
        What `tpskin.grading.grade_folder` returned for the assignment's notebooks.
    assignment : tpskin.grading.assignment.Assignment
    folders : mapping of str to Path
        Each student's submission folder (their solution cells, their files' times).
    sources : list of Path
        The assignment's source notebooks (the student edition's code is set aside).
    out_dir : str or Path
        Where to write (created if needed).
    roster : mapping, optional
        `tpskin.grading.gradebook.read_roster`'s result: the platforms' identifiers.

    Returns
    -------
    (list of Path, list of SimilarPair, dict)
        The files written, the similar pairs, and ``{student: {exercise: source}}``.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    solutions = class_solutions(folders, assignment.notebooks)
    pairs = similar_pairs(solutions, starter=starter_cells(sources))
    flags = {}
    for p in pairs:
        flags.setdefault(p.first, []).append(f"similar to {p.second}")
        flags.setdefault(p.second, []).append(f"similar to {p.first}")
    rows = gradebook(grades, assignment, submitted=_submitted_at(assignment, folders), flags=flags)
    written = [
        write_gradebook(rows, out / "gradebook.csv"),
        write_moodle(rows, out / "moodle.csv", name=assignment.name, roster=roster),
        write_canvas(rows, out / "canvas.csv", name=assignment.name, roster=roster),
        _write_pairs(pairs, out / "similar.csv"),
        write_class_summary(
            out / "class.html",
            title=assignment.name,
            grades=grades,
            rows=rows,
            pairs=pairs,
            solutions=solutions,
        ),
    ]
    return written, pairs, solutions


def _write_pairs(pairs, path):
    with open(path, "w", newline="", encoding="utf-8") as f:
        writer = csv.writer(f)
        writer.writerow(["first", "second", "score", "shared_fingerprints", "exercises"])
        for p in pairs:
            writer.writerow([p.first, p.second, p.score, p.shared, " ".join(p.exercises)])
    return Path(path)

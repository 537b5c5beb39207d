"""A class's folder through the grader: the students found, their notebooks staged, shared out and graded.

`grade_folder` finds the students (one sub-folder each, nbgrader's layout too), copies every
submission into a private area before any student code runs (`stage_submissions`), keeps the shard
asked for (`shard_students`, balanced by the students' grading costs) and grades the students' runs
``jobs`` at a time, each in a fixed place of the result, with a progress line after each.
"""

from __future__ import annotations

import os
import shutil
import tempfile
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from .. import _protocol
from ..cells import is_check_cell
from ..edition import notebook_paths, submitted_notebook
from .costs import split_by_cost, student_costs
from .notebook import grade_together
from .options import GradeOptions
from .report import NotebookGrade

__all__ = ["grade_folder", "shard_students", "stage_submissions", "submission_folders"]


def submission_folders(folder):
    """(student, folder) pairs: one sub-folder per student, or the folder itself for a single student.

    nbgrader's layout (``<student>/<assignment>/NN-topic.ipynb``) is read too: a student folder with no
    notebook but exactly one sub-folder that has some is graded from that sub-folder. A folder with
    neither notebooks nor sub-folders holds no submission: ``[]``.
    """
    folder = Path(folder)
    subdirs = sorted(p for p in folder.iterdir() if p.is_dir() and not p.name.startswith("."))
    if notebook_paths(folder):
        return [(folder.name, folder)]
    if not subdirs:
        return []
    found = []
    for path in subdirs:
        inner = [p for p in sorted(path.iterdir()) if p.is_dir() and notebook_paths(p)]
        found.append(
            (path.name, inner[0] if not notebook_paths(path) and len(inner) == 1 else path)
        )
    return found


def shard_students(students, shard, costs=None):
    """The students of ``shard = (k, n)``, sorted: the k-th of n shares of the work (1 <= k <= n).

    ``costs`` gives each student's grading seconds (`tpskin.grading.costs.student_costs`: the start
    of their run plus the measured, else estimated, cost of each notebook they handed in; a student's
    notebooks stay in one shard). The students are shared out longest first, each to the least
    loaded shard, ties by name (`tpskin.grading.costs.split_by_cost`): the busiest shard is within
    4/3 of the best split. Without ``costs`` every student counts the same: every n-th of the sorted
    names, from the k-th. Deterministic (the costs depend on the files only), so every shard of a
    job array computes the same split on its own, and the n shards together are every student once.

    Raises
    ------
    ValueError
        If ``shard`` is not ``(k, n)`` with 1 <= k <= n, or ``costs`` lacks a student.

    Examples
    --------
    >>> costs = {"ann": 60, "bob": 20, "cy": 30, "dan": 20, "eve": 40, "fay": 20}
    >>> shard_students(costs, (1, 2)), shard_students(costs, (1, 2), costs)
    (['ann', 'cy', 'eve'], ['ann', 'bob', 'fay'])
    """
    k, n = shard
    if not (isinstance(k, int) and isinstance(n, int) and 1 <= k <= n):
        raise ValueError(f"shard must be (k, n) with 1 <= k <= n, got {shard!r}")
    students = list(students)
    if costs is None:
        costs = dict.fromkeys(students, 1.0)
    else:
        lacking = sorted(set(students) - set(costs))
        if lacking:
            raise ValueError(f"no cost for the students {lacking}")
        costs = {s: costs[s] for s in students}
    return split_by_cost(costs, n)[k - 1]


def stage_submissions(pairs, sources, area):
    """Copy every submitted notebook into ``area`` (before any student code runs), under the current
    notebook's name, also when the student's file has a former name (`submitted_notebook`).

    ``pairs`` are ``(student, folder)``; ``sources`` the source notebooks' paths (their names are
    what is looked for).

    Returns ``{student: folder}`` and ``{(student, notebook): former file name}`` for those.
    """
    staged, formers = {}, {}
    for index, (student, folder) in enumerate(pairs):
        target = Path(area) / f"s{index:05d}"
        target.mkdir(mode=0o700, parents=True)
        for source in sources:
            original, former = submitted_notebook(folder, source.name)
            if original is not None:
                shutil.copyfile(original, target / source.name)
            if former is not None:
                formers[(student, source.name)] = former
        staged[student] = target
    return staged, formers


def _tasks(students, sources, jobs):
    """``(student, notebooks)`` runs: one per student (one pytest each), a student's notebooks split in
    turns when there are fewer students than ``jobs``, so that every job has work."""
    parts = max(1, min(len(sources), -(-int(jobs) // max(1, len(students)))))
    return [
        (student, sources[k::parts])
        for student in students
        for k in range(parts)
        if sources[k::parts]
    ]


def _progress_text(done, total, started, now):
    width = 24
    filled = round(width * done / total) if total else width
    bar = "#" * filled + "." * (width - filled)
    if done == 0:
        eta = "ETA --"
    else:
        left = (now - started) / done * (total - done)
        eta = f"ETA {int(left // 60)}m{int(left % 60):02d}s"
    return f"[{bar}] {done}/{total} notebooks, {now - started:.0f} s, {eta}"


class _Progress:
    """The progress line of a folder's grading: ``report`` (or nothing) called after each run."""

    def __init__(self, report, total):
        self.report, self.total = report, total
        self.lock, self.done, self.started = threading.Lock(), 0, time.monotonic()
        if report:
            report(_progress_text(0, total, self.started, self.started))

    def advance(self, notebooks):
        with self.lock:
            self.done += notebooks
            if self.report:
                self.report(_progress_text(self.done, self.total, self.started, time.monotonic()))


def _read(path):
    import nbformat

    return nbformat.read(path, as_version=4)


def grade_folder(
    submissions,
    source_dir,
    *,
    cell_timeout=60,
    notebook_timeout=900,
    notebooks=None,
    progress=None,
    jobs=1,
    shard=None,
    seed=None,
    feedback=False,
    options=None,
) -> list[NotebookGrade]:
    """Grade every student's notebooks (``submissions/<student>/NN-topic.ipynb``).

    Parameters
    ----------
    jobs : int, default 1
        Runs at the same time; the result does not depend on it. A run is one pytest for one student's
        notebooks, one after the other, each in a fresh kernel (a student's notebooks are split over
        several runs only when there are fewer students than ``jobs``). With more than one, each
        kernel's numerical libraries get ``cores // jobs`` threads (``OMP_NUM_THREADS`` and the like,
        unless already set).
    shard : (int, int), optional
        ``(k, n)``: grade only the k-th of n shares of the work (`shard_students`: the students
        shared out by their cost, `tpskin.grading.costs`).
    progress : callable, optional
        Called with one line of text (a bar, the count of notebooks and an estimated time left) after
        each run.
    seed : int, optional
        The seed of the cases the students have not seen (the same for every notebook); by default
        ``TPSKIN_GRADING_SEED`` from the environment, else a random one. Each grade records it.
    feedback : bool, default False
        Keep, for each failing check, its lines and the picture of its first failing geometric case
        in ``NotebookGrade.feedback`` (for `tpskin.feedback.write_feedback`). Passing checks cost
        nothing more; each picture is drawn once, when its check fails (a few seconds).
    options : GradeOptions, optional
        All the settings at once (`GradeOptions`: the cell and notebook limits, ``jobs``, ``seed``,
        ``feedback``, ``threads``...); the keywords above then keep their defaults.

    Returns
    -------
    list of NotebookGrade
        By student (sorted), then notebook (in order).
    """
    options = GradeOptions.given(
        options,
        cell_timeout=cell_timeout,
        notebook_timeout=notebook_timeout,
        jobs=jobs,
        seed=seed,
        feedback=feedback,
    )
    sources = notebook_paths(source_dir)
    if notebooks:
        sources = [p for p in sources if p.name in notebooks or p.stem in notebooks]
    sources = [p for p in sources if any(is_check_cell(c) for c in _read(p).cells)]
    if options.seed is None:
        options = options.with_(seed=_protocol.resolve_seed())
    jobs = int(options.jobs)
    if options.threads is None and jobs > 1:
        # several kernels at once share the cores: each gets its share of threads
        options = options.with_(threads=max(1, (os.cpu_count() or 1) // jobs))
    pairs = submission_folders(submissions)
    if shard is not None:
        keep = set(shard_students([s for s, _ in pairs], shard, student_costs(pairs, sources)))
        pairs = [(s, f) for s, f in pairs if s in keep]
    with tempfile.TemporaryDirectory(prefix="tpskin-grade-") as area:
        os.chmod(area, 0o700)
        hidden = (Path(submissions).resolve(), Path(source_dir).resolve(), Path(area).resolve())
        staged, formers = stage_submissions(pairs, sources, Path(area) / "submitted")
        runs = Path(area) / "runs"
        runs.mkdir(mode=0o700)
        options = options.with_(workdir=runs, hidden=options.hidden + hidden)
        tasks = _tasks([student for student, _ in pairs], sources, jobs)
        bar = _Progress(progress, len(pairs) * len(sources))

        def one(task):
            student, group = task
            submitted = [staged[student] / source.name for source in group]
            former = [formers.get((student, source.name)) for source in group]
            grades = grade_together(group, submitted, student, options, former)
            bar.advance(len(group))
            return grades

        if jobs <= 1:
            graded = [one(t) for t in tasks]
        else:
            with ThreadPoolExecutor(max_workers=jobs) as pool:
                graded = list(pool.map(one, tasks))
    order = [(student, source.name) for student, _ in pairs for source in sources]
    found = {(g.student, g.notebook): g for grades in graded for g in grades}
    return [found[key] for key in order]

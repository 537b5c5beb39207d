"""One student's notebooks through the grader: prepared, run together, run again alone when needed.

`grade_together` grades one student's notebooks in one pytest run, then alone those that need it (a
kernel that died, a run stopped, a report missing); `grade_notebook` is the same for one notebook.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from ..cells import check_name, is_check_cell
from . import reasons
from .copy import code_cells, graded_copy, retired_calls, submitted_number, suspicious
from .hints import hints_used
from .options import GradeOptions
from .report import CheckResult, NotebookGrade
from .run import run_nbval

__all__ = ["grade_notebook", "grade_together"]


@dataclass
class _Graded:
    """One notebook on its way through the grader: its copy, and the checks graded so far."""

    grade: NotebookGrade
    names: list[str]
    nb: object = None  # the graded copy; None when there is nothing to run (missing, unreadable)
    by_cell: dict[int, str] = field(default_factory=dict)
    renamed: dict[str, str] = field(default_factory=dict)
    results: dict[str, CheckResult] = field(default_factory=dict)
    attempts: int = 0
    culprit: str = ""  # what the cell to neutralise did: the reason KERNEL_DIED or TIMEOUT

    def take_notes(self, notes):
        """Keep what this notebook's failing checks wrote (records of a later run replace earlier ones)."""
        self.grade.feedback.update({n: r for n, r in notes.items() if n in self.names})

    def absorb(self, cells):
        """Take the checks of one run's ``cells``; the index of the cell to remove before the next
        attempt (`neutralise`), or None.

        That cell killed the kernel (nbval cannot run the cells after it), or ran too long: nbval
        interrupts it and then runs the cells after it expecting them to fail, and reports a check that
        fails there without its output; such checks are graded on the next attempt, without that cell.
        A cell that is not a check and runs too long is reported in the warnings.
        """
        order = sorted(cells)
        killer = next((i for i in order if reasons.kills_kernel(*cells[i])), None)
        slow = next((i for i in order if reasons.timed_out(*cells[i][:2])), None)
        if slow is not None and killer is not None and killer < slow:
            slow = None
        if slow is not None and slow not in self.by_cell:
            self._warn(slow, "ran too long (interrupted at the cell limit)")
        ungraded = False
        for index, name in self.by_cell.items():
            if name in self.results or index not in cells:
                continue
            if killer is not None and index > killer:
                continue  # not really run: graded on the next attempt
            status, message, output = cells[index]
            if slow is not None and index > slow and status != "passed":
                # failed after the cell that ran too long (nbval expected it): graded next attempt
                ungraded = True
                continue
            passed = status == "passed"
            counts = (None, None) if passed else reasons.case_counts(output)
            self.results[name] = CheckResult(
                name,
                passed,
                reasons.cell_reason(status, message, output, self.number(index)),
                "" if passed else reasons.diagnosis(output),
                *counts,
            )
        self.attempts += 1
        if killer is not None:
            self.culprit = reasons.KERNEL_DIED
            return killer
        self.culprit = reasons.TIMEOUT
        return slow if ungraded else None

    def number(self, index):
        """The number of the submission's code cell (from 1) of the copy's code cell ``index``, or None."""
        return submitted_number(code_cells(self.nb)[index])

    def _warn(self, index, what):
        """A warning naming the copy's code cell ``index`` as the student sees it: its number among the
        submission's code cells (from 1) and its first line."""
        cell = code_cells(self.nb)[index]
        source = cell.source if isinstance(cell.source, str) else "".join(cell.source)
        first = next((line.strip() for line in source.splitlines() if line.strip()), "")
        first = first if len(first) <= 60 else first[:57] + "..."
        number = submitted_number(cell)
        where = "a check cell the grader put back" if number is None else f"code cell {number}"
        self.grade.warnings.append(f"{where} ({first}) {what}")

    def neutralise(self, culprit):
        """Replace the cell ``culprit`` (it killed the kernel, or ran too long), for the next attempt."""
        if culprit in self.by_cell:
            name = self.by_cell[culprit]
            self.results.setdefault(name, CheckResult(name, False, reasons.KERNEL_DIED))
        if self.culprit == reasons.KERNEL_DIED:
            self._warn(culprit, "crashed the kernel")
        cell = code_cells(self.nb)[culprit]
        if culprit in self.by_cell:
            name = self.by_cell[culprit]
            cell.source = (
                f"import tpskin.exercises\n{name} = "
                f"tpskin.exercises.get({name!r}).reference"
                f"  # the grader: this check {self.culprit}"
            )
        else:
            cell.source = f"# the grader removed this cell: it {self.culprit}"
        cell.outputs = []

    def finish(self):
        grade = self.grade
        default = reasons.NOT_RUN_STOPPED if grade.problem else reasons.NOT_RUN
        grade.checks = [self.results.get(n, CheckResult(n, False, default)) for n in self.names]
        failed = {c.exercise for c in grade.checks if not c.passed}
        grade.feedback = {n: r for n, r in grade.feedback.items() if n in failed}
        for result in grade.checks:
            if not result.passed and result.exercise in self.renamed:
                result.reason = (
                    f"old notebook: written as {self.renamed[result.exercise]}, the exercise is "
                    f"now {result.exercise} ({result.reason})"
                )
        return grade


def _prepare(source_path, submission_path, student, seed=None, former=None):
    """One notebook ready to run; ``former``: the old file name the submission was handed in as."""
    import nbformat

    source_path, submission_path = Path(source_path), Path(submission_path)
    source_nb = nbformat.read(source_path, as_version=4)
    names = [check_name(c) for c in source_nb.cells if is_check_cell(c) and check_name(c)]
    graded = _Graded(NotebookGrade(student, source_path.name, seed=seed), names)
    if not submission_path.exists():
        graded.grade.problem = reasons.MISSING
        graded.results = {n: CheckResult(n, False, reasons.MISSING) for n in names}
        return graded
    try:
        submission = nbformat.read(submission_path, as_version=4)
    except (
        Exception
    ) as exc:  # any unreadable file is a 0 with a reason, never a crash of the grader
        graded.grade.problem = f"unreadable ({type(exc).__name__})"
        graded.results = {n: CheckResult(n, False, reasons.UNREADABLE) for n in names}
        return graded
    graded.grade.warnings = suspicious(submission)
    if former:
        graded.grade.warnings.insert(
            0, f"graded from the old {former} (the notebook is now {source_path.name})"
        )
    graded.grade.hints = hints_used(submission, names)
    graded.renamed = retired_calls(submission)
    graded.grade.warnings += [
        f'old notebook: check("{old}") is now check("{new}")' for new, old in graded.renamed.items()
    ]
    nb, exercises = graded_copy(source_nb, submission)
    # exercises the submission never mentions (newer than the student's notebook) are not run
    graded.results = {
        n: CheckResult(n, False, reasons.MISSING) for n in names if n not in exercises
    }
    if exercises or not names:
        graded.nb = nb
        graded.by_cell = {index: name for name, index in exercises.items()}
    return graded


def grade_together(sources, submissions, student, options, formers=()):
    """Grade one student's notebooks: first all in one pytest run, then alone those that need it.

    ``sources`` and ``submissions`` are paths, one of each per notebook; ``options`` a `GradeOptions`;
    ``formers`` the old file name each submission was handed in as (None: the current one).

    A notebook whose kernel died, or whose checks nbval did not grade after a cell that ran too long,
    is run again alone (that cell neutralised, at most ``options.max_reruns`` times); when the run had
    to be stopped, the late notebook is "stopped" and the others are run again alone, as they are when
    the run left no report to trust.

    Returns
    -------
    list of NotebookGrade
        One per notebook, in the order of ``sources``.
    """
    formers = list(formers) or [None] * len(sources)
    preps = [
        _prepare(s, p, student, options.seed, former)
        for s, p, former in zip(sources, submissions, formers, strict=True)
    ]
    pending = [p for p in preps if p.nb is not None]
    if len(pending) > 1:
        pending = _run_together(pending, options)
    for p in pending:
        _run_alone(p, options)
    return [p.finish() for p in preps]


def _stopped(options):
    return f"stopped after {options.notebook_timeout} s"


def _run_together(pending, options):
    """One pytest run for all of ``pending``; returns those to run again alone."""
    together = {p.grade.notebook: p.nb for p in pending}
    cells, stopped, notes = run_nbval(together, options)
    alone = []
    for p in pending:
        p.take_notes(notes)
        if p.grade.notebook == stopped:
            p.grade.problem = _stopped(options)
            continue
        if p.grade.notebook not in cells:
            alone.append(p)  # no report of this run for it: graded alone
            continue
        killer = p.absorb(cells[p.grade.notebook])
        if killer is not None and options.max_reruns > 0:
            p.neutralise(killer)
            alone.append(p)
    return alone


def _run_alone(p, options):
    """Run one notebook alone, again after each cell that kills its kernel (at most ``max_reruns``)."""
    while True:
        cells, stopped, notes = run_nbval({p.grade.notebook: p.nb}, options)
        p.take_notes(notes)
        killer = p.absorb(cells.get(p.grade.notebook, {}))
        if stopped:
            p.grade.problem = _stopped(options)
            break
        if killer is None or p.attempts > options.max_reruns:
            break
        p.neutralise(killer)


def grade_notebook(
    source_path,
    submission_path,
    *,
    student="",
    cell_timeout=60,
    notebook_timeout=900,
    max_reruns=3,
    workdir=None,
    hidden=(),
    seed=None,
    feedback=False,
    options=None,
) -> NotebookGrade:
    """Grade one submitted notebook against its source (see `tpskin.grading`'s notes).

    When a cell kills the kernel (or hangs beyond an interrupt), nbval cannot run the cells after it; the
    grader then neutralises that cell and runs the notebook again (at most ``max_reruns`` times), so the
    checks after it are still graded. A check cell that kills the kernel fails, and later cells get
    tpskin's reference in its place. ``hidden`` are folders the sandbox hides from the notebook
    (the submissions, the source notebooks). ``seed`` draws the cases the student has not seen.
    ``feedback=True`` keeps the failing checks' lines and pictures in ``NotebookGrade.feedback``.
    ``options``, a `GradeOptions`, gives all of these at once (the keywords then keep their defaults).
    """
    options = GradeOptions.given(
        options,
        cell_timeout=cell_timeout,
        notebook_timeout=notebook_timeout,
        max_reruns=max_reruns,
        workdir=workdir,
        hidden=hidden,
        seed=seed,
        feedback=feedback,
    )
    return grade_together([source_path], [submission_path], student, options)[0]

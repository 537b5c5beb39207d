"""How notebooks are graded: one record, built where grading starts and handed down as it is."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

__all__ = ["GradeOptions"]


@dataclass(frozen=True)
class GradeOptions:
    """The settings of a grading run, the same for every notebook it grades.

    `tpskin.grading.grade_folder` and `tpskin.grading.grade_notebook` build it from their keyword
    arguments (or take it whole as ``options=``); the folder walk, one student's run and nbval's
    command all read it, none takes the settings one by one.

    Parameters
    ----------
    cell_timeout : float, default 60
        Seconds a cell may run before nbval interrupts it; each check's own budget
        (``TPSKIN_CHECK_BUDGET``) is 60 % of it, at least 2 s.
    notebook_timeout : float, default 900
        Seconds a whole notebook may run before its run is stopped.
    max_reruns : int, default 3
        How many times a notebook whose kernel died is run again, its culprit cell neutralised.
    seed : int, optional
        The seed of the cases the student has not seen (`tpskin.checks`); None: the kernel draws none
        unless the grader's own environment gives one.
    feedback : bool, default False
        Keep, for each failing check, its lines and the picture of its first failing case.
    jobs : int, default 1
        Runs at the same time (the folder walk); the result does not depend on it.
    threads : int, optional
        Threads each kernel's numerical libraries may start (``OMP_NUM_THREADS`` and the like, unless
        the grader's environment sets them); None: left alone, except that `grade_folder` gives each
        of ``jobs > 1`` kernels ``cores // jobs``.
    workdir : path, optional
        Where the runs' private folders are made (None: the system's temporary folder).
    hidden : tuple of paths, default ()
        Folders the sandbox hides from the notebooks (the submissions, the source notebooks).

    Raises
    ------
    ValueError
        If a time limit is not positive, ``jobs`` or ``threads`` is below 1, ``max_reruns`` or
        ``seed`` is negative.

    Examples
    --------
    >>> options = GradeOptions(cell_timeout=30)
    >>> options.cell_timeout, options.notebook_timeout, options.jobs
    (30, 900, 1)
    >>> options.with_(jobs=2).jobs
    2
    """

    cell_timeout: float = 60
    notebook_timeout: float = 900
    max_reruns: int = 3
    seed: int | None = None
    feedback: bool = False
    jobs: int = 1
    threads: int | None = None
    workdir: Path | None = None
    hidden: tuple = ()

    def __post_init__(self):
        for name in ("cell_timeout", "notebook_timeout"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be positive, got {getattr(self, name)!r}")
        if int(self.jobs) < 1:
            raise ValueError(f"jobs must be at least 1, got {self.jobs!r}")
        if self.threads is not None and int(self.threads) < 1:
            raise ValueError(f"threads must be at least 1, got {self.threads!r}")
        if int(self.max_reruns) < 0:
            raise ValueError(f"max_reruns must be 0 or more, got {self.max_reruns!r}")
        if self.seed is not None and int(self.seed) < 0:
            raise ValueError(f"seed must be a non-negative integer, got {self.seed!r}")
        object.__setattr__(self, "hidden", tuple(self.hidden))

    def with_(self, **changes) -> GradeOptions:
        """A copy with ``changes`` (`dataclasses.replace`), validated alike."""
        return dataclasses.replace(self, **changes)

    @classmethod
    def given(cls, options, **keywords) -> GradeOptions:
        """``options`` when given (then every keyword must keep its default), else one built from them.

        What the public entry points do with their ``options=`` and their keyword arguments.

        Raises
        ------
        TypeError
            If both ``options`` and a keyword different from its default are given.
        """
        built = cls(**keywords)
        if options is None:
            return built
        if not isinstance(options, cls):
            raise TypeError(f"options must be a GradeOptions, got {type(options).__name__}")
        if built != cls():
            changed = sorted(k for k in keywords if getattr(built, k) != getattr(cls(), k))
            raise TypeError(f"give options= or keyword arguments, not both (got {changed})")
        return options

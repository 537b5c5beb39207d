"""The environment protocol between the grader and a graded kernel: each variable, its writer, its reader.

`tpskin grade` (`tpskin.grading`) runs every notebook in a fresh kernel whose environment it writes with
`kernel_variables`; the code in the kernel reads it through the functions here, never through a string
literal of its own:

=========================  ======================================================  ========================
variable                   meaning                                                  read by
=========================  ======================================================  ========================
``TPSKIN_GRADING``         ``"1"``: figures are not drawn (checks never need them)  `grading` (viewer,
                                                                                    feedback)
``TPSKIN_GRADING_SEED``    the seed of the cases the student has not seen           `grading_seed` (checks)
``TPSKIN_CHECK_BUDGET``    seconds one check may take (inside the cell limit)       `check_budget` (checks)
``TPSKIN_FEEDBACK_DIR``    where a failing check writes its record and picture      `feedback_dir`
                                                                                    (feedback)
``NBGRADER_EXECUTION``     set by nbgrader itself while it runs notebooks           `under_nbgrader`
                                                                                    (checks)
=========================  ======================================================  ========================

``TPSKIN_VIEWER=static`` is written too: the viewer's own setting (`tpskin.viewer.environment`).
"""

from __future__ import annotations

import os
import secrets
from pathlib import Path

__all__ = [
    "GRADING",
    "SEED",
    "CHECK_BUDGET",
    "FEEDBACK_DIR",
    "NBGRADER",
    "grading",
    "grading_seed",
    "resolve_seed",
    "check_budget",
    "feedback_dir",
    "under_nbgrader",
    "kernel_variables",
]

GRADING = "TPSKIN_GRADING"
SEED = "TPSKIN_GRADING_SEED"
CHECK_BUDGET = "TPSKIN_CHECK_BUDGET"
FEEDBACK_DIR = "TPSKIN_FEEDBACK_DIR"
NBGRADER = "NBGRADER_EXECUTION"


def grading() -> bool:
    """Whether `tpskin grade` runs this kernel (``TPSKIN_GRADING=1``)."""
    return os.environ.get(GRADING, "") == "1"


def grading_seed() -> int | None:
    """The grader's seed for the unseen cases: ``TPSKIN_GRADING_SEED`` as an int, or None when unset.

    Raises
    ------
    ValueError
        If the variable is set to something else than a non-negative integer.
    """
    text = os.environ.get(SEED, "").strip()
    if not text:
        return None
    if not (text.isascii() and text.isdigit()):
        raise ValueError(f"{SEED} must be a non-negative integer, got {text!r}")
    return int(text)


def resolve_seed(seed=None) -> int:
    """The seed of a grading run: ``seed`` if given, else `grading_seed`, else a random one.

    One helper for the command line and `tpskin.grading.grade_folder`, so both validate alike.
    """
    if seed is not None:
        if int(seed) < 0:
            raise ValueError(f"--seed must be a non-negative integer, got {seed}")
        return int(seed)
    found = grading_seed()
    return found if found is not None else secrets.randbelow(2**32)


def check_budget(default: float) -> float:
    """``TPSKIN_CHECK_BUDGET`` seconds when it is a positive number, else ``default``."""
    text = os.environ.get(CHECK_BUDGET, "").strip()
    try:
        value = float(text) if text else default
    except ValueError:
        return default
    return value if value > 0 else default


def feedback_dir() -> Path | None:
    """The folder the grader named for the failing checks' records, or None."""
    folder = os.environ.get(FEEDBACK_DIR)
    return Path(folder) if folder else None


def under_nbgrader() -> bool:
    """Whether nbgrader runs this notebook (``nbgrader autograde`` or ``validate``)."""
    return bool(os.environ.get(NBGRADER))


def kernel_variables(*, budget, seed=None, feedback=None) -> dict:
    """What the grader writes into a graded kernel's environment (its writer's half of the protocol).

    >>> sorted(kernel_variables(budget=36.0, seed=7))
    ['TPSKIN_CHECK_BUDGET', 'TPSKIN_GRADING', 'TPSKIN_GRADING_SEED', 'TPSKIN_VIEWER']
    """
    variables = {"TPSKIN_VIEWER": "static", GRADING: "1", CHECK_BUDGET: f"{budget:g}"}
    if seed is not None:
        variables[SEED] = str(seed)
    if feedback is not None:
        variables[FEEDBACK_DIR] = str(feedback)
    return variables

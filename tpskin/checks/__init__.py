"""Exercise checks: run a student's function against tpskin's reference and say, one line per case, what passes.

Every exercise in the notebooks follows one pattern::

    def read_off_simple(path):            # the exercise cell: the student fills the body
        ...

    # NBVAL_CHECK_OUTPUT
    read_off_simple = check("read_off_simple")    # the check cell

`check` runs the student's function on the exercise's cases (declared in `tpskin.exercises` with the
spec of `tpskin.exercise_spec`, re-exported here), prints one deterministic line per case, and
returns the student's function when every case passes, tpskin's reference otherwise. Three things
help a student who is stuck, and none changes what a passing check prints: the exercise's
**diagnoses** (``↳ this looks like ...``, mostly built with `looks_like`), **hints in steps**
(`hint`), and **a picture** of the first failing case (`tpskin.feedback`). A check also reports a
function that calls tpskin's own answer to the exercise, on a ``⛔`` line.

The package, a file per part (everything a notebook imports is here, as ``tpskin.checks.X``):

* `tpskin.checks.runner`: `check`, `run_cases` and its time budget, the cases the student has not
  seen (`unseen_cases`, drawn from the grader's seed);
* `tpskin.checks.judging`: one case, run within its time limit and judged (`PASS`, `FAIL`,
  `TODO`, `DETECTED`), its mistake named by the diagnoses;
* `tpskin.checks.watching`: whether the function calls tpskin's own answer;
* `tpskin.checks.sealing`: the tamper seal, `seal` and `graded_check` (see `tpskin.grading`);
* `tpskin.checks.hints`: `hint` and `hint_text`, the steps the instructor's release gives.

The names here are the modules' own objects, bound again: the code reads each in the module that
defines it (a test that shortens the case limit sets ``tpskin.checks.judging.CASE_TIME_LIMIT``).
"""

from __future__ import annotations

from .._protocol import grading_seed
from ..exercise_spec import Case, Exercise, Mismatch, close, compare, looks_like
from ..exercise_spec import copied as copied
from .hints import hint, hint_text
from .judging import CASE_TIME_LIMIT as CASE_TIME_LIMIT
from .judging import DETECTED as DETECTED
from .judging import FAIL as FAIL
from .judging import PASS as PASS
from .judging import TODO as TODO
from .judging import CaseTimeout as CaseTimeout
from .runner import CHECK_TIME_BUDGET as CHECK_TIME_BUDGET
from .runner import PICTURE_SHARE as PICTURE_SHARE
from .runner import SEED_ENV as SEED_ENV
from .runner import CheckFailed, check, unseen_cases
from .runner import run_cases as run_cases
from .sealing import graded_check, seal

__all__ = [
    "Case",
    "CheckFailed",
    "Exercise",
    "Mismatch",
    "check",
    "close",
    "compare",
    "graded_check",
    "grading_seed",
    "hint",
    "hint_text",
    "looks_like",
    "seal",
    "unseen_cases",
]

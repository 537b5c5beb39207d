"""`check`: run a student's function on its exercise's cases, print one line per case, and return the
function the rest of the notebook should use.

`check` finds the student's function by name in the notebook, runs it on every case of the exercise
(declared in `tpskin.exercises`; one case at a time in `tpskin.checks.judging`), prints one
deterministic line per case, and returns the student's function when every case passes, tpskin's
reference otherwise, so an unfinished exercise never blocks the cells after it. Case output never
contains timings, addresses or random numbers, so nbval can compare it with the reference
notebook's when grading. A failing check adds the exercise's first hint step
(`tpskin.checks.hints`) and, for a geometric exercise, a picture of its first failing case
(`tpskin.feedback`).

A stuck case costs its check only: each case has `CASE_TIME_LIMIT` seconds, the whole check
`CHECK_TIME_BUDGET` (``TPSKIN_CHECK_BUDGET`` overrides it; `tpskin grade` sets it inside its cell
limit), the cases after a case that timed out are not run, and the reference is still returned.

**Cases the student has not seen.** An exercise may declare ``random_cases``, a generator
``rng -> cases`` of small inputs. When a seed is given (``check(..., seed=N)``, or the grader sets
``TPSKIN_GRADING_SEED`` in the kernel's environment, `SEED_ENV`), a check whose visible cases all pass
also runs the cases `unseen_cases` draws from that seed and the exercise's name (one stream per
exercise, the same inputs for the same seed), compared with the reference's outputs, so that an
answer tuned to the visible inputs (outputs written out for them) does not pass. Without a seed
nothing of this runs: a student's own check cell stays as deterministic as before.

What the unseen cases print is chosen for the grader's text comparison (nbval compares each check
cell's output with the source notebook's, the fully passing one):

* every unseen case passes: **nothing is added**, the output is byte for byte the output without
  a seed, so a right answer matches the stored reference output whatever the seed;
* an unseen case fails: the visible lines stay as they are, the ``🎉 ... all N checks pass.`` line
  is replaced by one ``❌ FAIL name — unseen case k (label, seed N): ...`` line per failing case
  and a summary; the output then differs from the reference, so nbval fails that check cell, and
  the seed in the line lets the instructor run it again (``check("name", f, seed=N)``);
* a visible case fails: the unseen cases are not run (the check fails already), so a failing
  check prints the same lines with and without a seed.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from .. import _protocol, feedback
from .._protocol import grading_seed
from ..exercise_spec import Case, Exercise
from .hints import given_steps
from .judging import DETECTED, FAIL, PASS, TODO, run_case
from .watching import answer_functions

CHECK_TIME_BUDGET = 45.0  # seconds all the cases of one check may take together
SEED_ENV = _protocol.SEED  # the grader's seed for the cases the student has not seen
# a failing check's picture may take this share of the check's budget (the check and its picture
# then stay inside the grader's cell limit: the budget is 60 % of it)
PICTURE_SHARE = 0.3


class CheckFailed(AssertionError):
    """Raised by `check`, after its lines, when it does not pass under nbgrader (``NBGRADER_EXECUTION``)."""


def check(name, func=None, *, namespace=None, quiet=False, seed=None):
    """Check the student's function ``name`` and return the function later cells should use.

    Parameters
    ----------
    name : str
        The exercise's (and the student's function's) name.
    func : callable, optional
        The function to check; by default looked up by ``name`` in the notebook's namespace.
    namespace : dict, optional
        Where to look the function up instead of the notebook's namespace.
    seed : int, optional
        Also run the cases drawn from this seed once the visible ones pass (see the module notes);
        by default `grading_seed`, None outside grading: no unseen cases.

    Returns
    -------
    callable
        The student's function when every case passes (with a seed, the unseen ones too), else
        tpskin's reference.

    Raises
    ------
    CheckFailed
        Only under nbgrader (``NBGRADER_EXECUTION`` set, as ``nbgrader autograde`` and ``nbgrader
        validate`` do), after the lines, when the check does not pass: nbgrader then gives the
        check cell no point. The notebook's ``name`` is first set to tpskin's reference, so the
        cells after it run as they would in JupyterLab.
    """
    from .. import exercises  # loads every chapter and its lecture modules: on first use

    if exercises.retired(name) and name not in exercises.names():
        new_name, replacement = exercises.retired(name)
        if not quiet:
            print(
                f"{TODO} {name}: this notebook is older than the kit, where this exercise is now "
                f"{new_name}. To get the new notebook, rename this one (keep your work) and launch "
                f"the workbook again; meanwhile the rest of it uses tpskin's {name}."
            )
        return replacement
    ex = exercises.get(name)
    ns = None
    if func is None:
        ns = namespace if namespace is not None else _caller_namespace()
        func = ns.get(name)
    lines, failures = [], []
    if func is None or not callable(func):
        lines.append(
            f"{TODO} {name}: not found — run the exercise cell above first (it defines {name})."
        )
        passed = False
    else:
        passed = _check_lines(ex, func, grading_seed() if seed is None else seed, lines, failures)
    if not passed:
        note = (
            ex.fallback_note or f"the rest of the notebook uses tpskin's reference {name} meanwhile"
        )
        lines.append(f"   ({note}.)")
    if not quiet:
        print("\n".join(lines))
    if not passed:  # where it went wrong: a picture after the lines (nothing when a check passes)
        feedback.after_check(
            ex,
            [line for line in lines if not line.startswith(PASS)],
            failures,
            quiet=quiet,
            time_limit=PICTURE_SHARE * _check_budget(),
        )
    if not passed and _protocol.under_nbgrader():
        # nbgrader gives a graded cell its points when it runs without raising; students in
        # JupyterLab never see this (the variable is set only while nbgrader runs notebooks).
        # The raise skips the cell's assignment: the notebook gets tpskin's reference here, as
        # `tpskin grade` does, so that a later exercise that calls this one is graded alike
        if ns is not None:
            ns[name] = ex.reference
        raise CheckFailed(f"{name}: the check does not pass (see the lines above)")
    return func if passed else ex.reference


def _check_lines(ex, func, seed, lines, failures):
    """Run the visible cases (then, when they pass and ``seed`` is given, the unseen ones) and append
    the check's lines to ``lines``; True when every case passes."""
    name = ex.name
    deadline = time.monotonic() + _check_budget()
    results = run_cases(ex, func, deadline=deadline, failures=failures)
    if all(status == TODO for status, _, _ in results):
        lines.append(
            f"{TODO} {name}: not done yet — {len(results)} checks are waiting for your code."
        )
        if given_steps(ex):
            lines.append(f'   stuck? hint("{name}") gives a first step.')
        return False
    lines += [f"{status} {name} — {label}: {message}" for status, label, message in results]
    n_pass = sum(status == PASS for status, _, _ in results)
    if n_pass < len(results):
        lines.append(f"   {name}: {n_pass} of {len(results)} checks pass.")
        steps = given_steps(ex)  # what the instructor's choice gives (hint_text)
        if steps:
            lines.append(f"   hint: {steps[0]}")
        if len(steps) > 1:
            lines.append(f'   more: hint("{name}", 2)')
        return False
    unseen = []
    if seed is not None:
        unseen = run_cases(
            ex, func, cases=unseen_cases(ex, seed), deadline=deadline, failures=failures
        )
    failed = [(k, r) for k, r in enumerate(unseen, 1) if r[0] != PASS]
    if not failed:  # the unseen cases add nothing when they pass (module notes)
        lines.append(f"🎉 {name}: all {len(results)} checks pass.")
        return True
    for k, (status, label, message) in failed:
        status = DETECTED if status == DETECTED else FAIL
        lines.append(f"{status} {name} — unseen case {k} ({label}, seed {seed}): {message}")
    lines.append(
        f"   {name}: the {len(results)} visible checks pass, but {len(failed)} of "
        f"{len(unseen)} cases you have not seen do not (seed {seed}): make sure your "
        "function computes its answer for any input."
    )
    return False


def run_cases(
    ex: Exercise, func, *, cases=None, deadline=None, failures=None
) -> list[tuple[str, str, str]]:
    """Run every case (``cases``, by default the exercise's own); return (status, label, message) triples.

    A case that calls tpskin's own answer (`tpskin.checks.watching`) gets the status `DETECTED`; a case
    that runs out of time ends the check: the cases after it are not run. ``deadline`` (a
    `time.monotonic` time) defaults to the check's budget from now. ``failures``, a list, receives
    ``(case, expected, got)`` for each case whose result differs from the expected one (what
    `tpskin.feedback` draws).
    """
    results = []
    # the kit checking its own reference (its tests) is not a student calling it; `graded_check`
    # reports a notebook whose function is the reference object itself
    answers = {} if func is ex.reference else answer_functions(ex)
    if deadline is None:
        deadline = time.monotonic() + _check_budget()
    stuck = False
    for case in ex.cases() if cases is None else cases:
        if stuck or deadline - time.monotonic() <= 0:
            why = "an earlier case did not finish" if stuck else "the check's time is up"
            results.append((FAIL, case.label, f"not run ({why})"))
            continue
        status, message, stuck = run_case(ex, func, case, deadline, answers, failures)
        results.append((status, case.label, message))
    return results


def unseen_cases(exercise, seed) -> list[Case]:
    """The cases of ``exercise`` (an `Exercise` or its name) drawn from ``seed``: [] if it has none.

    The generator gets ``numpy.random.default_rng([seed, *name's bytes])``: one stream per exercise,
    so the same seed gives the same inputs, whatever other exercises were checked before.
    """
    from .. import exercises

    ex = exercises.get(exercise) if isinstance(exercise, str) else exercise
    if ex.random_cases is None:
        return []
    rng = np.random.default_rng([int(seed), *ex.name.encode()])
    return list(ex.random_cases(rng))


def _caller_namespace(depth=2):
    try:
        from IPython import get_ipython

        shell = get_ipython()
    except ImportError:
        shell = None
    if shell is not None:
        return shell.user_ns
    return sys._getframe(depth).f_globals


def _check_budget():
    """`CHECK_TIME_BUDGET`, or ``TPSKIN_CHECK_BUDGET`` seconds when that is set to a positive number."""
    return _protocol.check_budget(CHECK_TIME_BUDGET)

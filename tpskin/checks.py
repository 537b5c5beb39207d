"""Exercise checks: run a student's function against tpskin's reference and say, one line per case, what passes.

Every exercise in the notebooks follows one pattern::

    def read_off_simple(path):            # the exercise cell: the student fills the body
        ...

    # NBVAL_CHECK_OUTPUT
    read_off_simple = check("read_off_simple")    # the check cell

`check` finds the student's function by name in the notebook, runs it on every case of the exercise
(declared in `tpskin.exercises`), prints one deterministic line per case, and returns the function the
rest of the notebook should use: the student's when every case passes, tpskin's reference otherwise, so an
unfinished exercise never blocks the cells after it. Case output never contains timings, addresses or
random numbers, so nbval can compare it with the reference notebook's when grading.

Three things help a student who is stuck, and none changes what a passing check prints:

* **diagnoses**: after a case fails, the exercise's diagnoses are tried in order on the student's
  result; the first that recognises a common wrong answer (a transposed matrix, a missing
  normalisation, a forgotten centre...) adds one line ``↳ this looks like ...``. Most are built with
  `looks_like`: "the result equals what this small wrong implementation returns";
* **hints in steps**: a nudge sits in the exercise cell (its ``# HINT:`` lines); a failing check adds
  the exercise's first hint step; ``hint("name", 2)``, ``hint("name", 3)``... give the next ones, the
  full recipe last. `hint` keeps no state: the check's output never depends on the hints asked for
  (the instructor may withhold the recipe, or every step, at release: `hint_text`);
* **a picture** (`tpskin.feedback`): when a check of a geometric exercise (its ``picture``) fails,
  its first failing case is drawn after the lines in JupyterLab, expected beside got, coloured by
  the error; under the grader it is written for the student's feedback file instead.

A check also watches what the student's function calls: one that calls tpskin's own answer to the
exercise (directly or through any tpskin function) is reported on a ``⛔`` line and does not pass. A
stuck case costs its check only: each case has `CASE_TIME_LIMIT` seconds, the whole check
`CHECK_TIME_BUDGET` (``TPSKIN_CHECK_BUDGET`` overrides it; `tpskin grade` sets it inside its cell
limit), the cases after a case that timed out are not run, and the reference is still returned.

When grading, `seal` records the checker as tpskin shipped it before any student code runs, and the
grader's check cells call `graded_check`, which verifies that record before printing anything (see
`tpskin.grading`).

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

`seal` records the seed with the checker: a notebook that changes ``TPSKIN_GRADING_SEED`` after it
is reported like any other change, and `graded_check` uses the sealed seed.
"""

from __future__ import annotations

import builtins
import inspect
import os
import sys
import time
import traceback
import types
import warnings
from contextlib import contextmanager

import numpy as np

from . import _protocol, feedback
from ._protocol import grading_seed
from ._timing import time_limit
from .exercise_spec import Case, Exercise, Mismatch, close, compare, copied, looks_like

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

# The words keep pass and fail apart where no emoji font is installed (the glyphs show as boxes).
PASS, FAIL, TODO = "✅ PASS", "❌ FAIL", "⏳ TODO"
CASE_TIME_LIMIT = 20.0  # seconds a single case may run before it is reported as too slow
CHECK_TIME_BUDGET = 45.0  # seconds all the cases of one check may take together
DETECTED = "⛔"  # starts every line that reports tampering or tpskin's own answer being used
SEED_ENV = _protocol.SEED  # the grader's seed for the cases the student has not seen
# a failing check's picture may take this share of the check's budget (the check and its picture
# then stay inside the grader's cell limit: the budget is 60 % of it)
PICTURE_SHARE = 0.3


def _diagnose(ex, case, expected, got):
    """The first diagnosis of ``ex`` that recognises ``got``, or None.

    A diagnosis that cannot make sense of the result (it raises on a ragged list, say) has nothing
    to say; it never turns a failing case into a crash.
    """
    for diagnosis in ex.diagnoses:
        try:
            with warnings.catch_warnings(), np.errstate(all="ignore"):
                warnings.simplefilter("ignore")  # a wrong answer may make NaN: no stray stderr
                text = diagnosis(case, expected, got)
        except Exception:  # noqa: BLE001 - a wrong result of any shape may reach a diagnosis
            text = None
        if text:
            return text
    return None


# ---------------------------------------------------------------------- running
class CaseTimeout(Exception):
    pass


class CheckFailed(AssertionError):
    """Raised by `check`, after its lines, when it does not pass under nbgrader (``NBGRADER_EXECUTION``)."""


def _time_limit(seconds):
    """Interrupt a case that runs too long (main thread on POSIX only; elsewhere no limit)."""
    return time_limit(seconds, CaseTimeout)


def _parameters(func):
    try:
        return "(" + ", ".join(inspect.signature(func).parameters) + ")"
    except (TypeError, ValueError):
        return None


def _signature_mismatch(func, reference, args, kwargs):
    """Say so when the student's function cannot take the case's arguments (an old notebook, a typo)."""
    try:
        inspect.signature(func).bind(*args, **kwargs)
    except TypeError:
        theirs, ours = _parameters(func), _parameters(reference)
        if theirs and ours:
            return (
                f"your function takes {theirs}, the exercise gives {ours}: write it as the "
                "exercise's text asks (if the text says otherwise, this notebook is older than the "
                "kit: rename it and launch the workbook again to get the new one)"
            )
        return None  # let the call itself say what is wrong
    except ValueError:  # no signature to look at (a builtin): just call it
        return None
    return None


def _changed_input(func, before, after):
    """The name of the first positional argument the student's function modified, or None."""
    for k, (old, new) in enumerate(zip(before, after, strict=True)):
        try:
            same = np.array_equal(np.asarray(old), np.asarray(new))
        except (TypeError, ValueError):
            same = True  # not an array: nothing to say
        if not same:
            try:
                return list(inspect.signature(func).parameters)[k]
            except (TypeError, ValueError, IndexError):
                return f"number {k + 1}"
    return None


def _where_in_student_code(exc, func):
    """'line N of your function' for the innermost frame of the student's code, if any."""
    try:
        code = func.__code__
    except AttributeError:
        return ""
    for frame, lineno in reversed(list(traceback.walk_tb(exc.__traceback__))):
        if frame.f_code.co_filename == code.co_filename:
            return f" (line {lineno - code.co_firstlineno + 1} of {func.__name__})"
    return ""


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


def _answer_functions(ex):
    """{code object: function} of what does the exercise's job: the reference, and when the reference
    is a wrapper written in `tpskin.exercises`, the tpskin function it wraps (the only one it names, or
    the one named like the exercise)."""
    found = {}

    def add(func, depth):
        code = getattr(func, "__code__", None)
        if code is None or code in found:
            return
        found[code] = func
        if depth > 2 or not getattr(func, "__module__", "").startswith("tpskin.exercises"):
            return
        named = []
        for name in code.co_names:
            obj = func.__globals__.get(name)
            if inspect.isfunction(obj) and obj.__module__.startswith("tpskin."):
                named.append(obj)
        inner = [f for f in named if f.__module__.startswith("tpskin.exercises")]
        outer = [f for f in named if f not in inner]
        picked = outer if len(outer) == 1 else [f for f in outer if f.__name__ == ex.name]
        for f in [*inner, *picked]:
            add(f, depth + 1)

    add(ex.reference, 0)
    return found


@contextmanager
def _watch_calls(codes):
    """Record the functions of ``codes`` called while the block runs (at any depth), first call first."""
    seen = []

    def profiler(frame, event, arg):
        if event == "call" and frame.f_code in codes and codes[frame.f_code] not in seen:
            seen.append(codes[frame.f_code])

    previous = sys.getprofile()
    sys.setprofile(profiler)
    try:
        yield seen
    finally:
        sys.setprofile(previous)


def _qualified(func):
    return f"{func.__module__}.{func.__qualname__}"


def unseen_cases(exercise, seed) -> list[Case]:
    """The cases of ``exercise`` (an `Exercise` or its name) drawn from ``seed``: [] if it has none.

    The generator gets ``numpy.random.default_rng([seed, *name's bytes])``: one stream per exercise,
    so the same seed gives the same inputs, whatever other exercises were checked before.
    """
    from . import exercises

    ex = exercises.get(exercise) if isinstance(exercise, str) else exercise
    if ex.random_cases is None:
        return []
    rng = np.random.default_rng([int(seed), *ex.name.encode()])
    return list(ex.random_cases(rng))


def _raised_as_asked(case, exc):
    """Whether ``exc`` is the error a `Case` with ``raises`` asks for (its type, ``says`` in it)."""
    return isinstance(exc, case.raises) and case.says.lower() in str(exc).lower()


def _asked_error(case, *, right_type=False):
    """What a case with ``raises`` asks for, said to the student."""
    what = f"a {case.raises.__name__}" + (f" whose message says {case.says!r}" if case.says else "")
    if right_type:
        return f"the right kind of error, but the check expects {what}"
    return f"the check expects {what}"


def _reference_error(ex, case):
    """The exception the reference raises on a case with ``raises``; RuntimeError if it does not."""
    try:
        result = ex.reference(*copied(case.args), **copied(case.kwargs))
    except Exception as exc:
        if _raised_as_asked(case, exc):
            return exc
        raise RuntimeError(
            f"it raised {type(exc).__name__} ({exc}), not {case.raises.__name__}"
        ) from None
    raise RuntimeError(f"it returned a {type(result).__name__} instead of raising")


def run_cases(
    ex: Exercise, func, *, cases=None, deadline=None, failures=None
) -> list[tuple[str, str, str]]:
    """Run every case (``cases``, by default the exercise's own); return (status, label, message) triples.

    A case that calls tpskin's own answer (see the module notes) gets the status `DETECTED`; a case
    that runs out of time ends the check: the cases after it are not run. ``deadline`` (a
    `time.monotonic` time) defaults to the check's budget from now. ``failures``, a list, receives
    ``(case, expected, got)`` for each case whose result differs from the expected one (what
    `tpskin.feedback` draws).
    """
    results = []
    # the kit checking its own reference (its tests) is not a student calling it; `graded_check`
    # reports a notebook whose function is the reference object itself
    answers = {} if func is ex.reference else _answer_functions(ex)
    if deadline is None:
        deadline = time.monotonic() + _check_budget()
    stuck = False
    for case in ex.cases() if cases is None else cases:
        if stuck or deadline - time.monotonic() <= 0:
            why = "an earlier case did not finish" if stuck else "the check's time is up"
            results.append((FAIL, case.label, f"not run ({why})"))
            continue
        status, message, stuck = _run_case(ex, func, case, deadline, answers, failures)
        results.append((status, case.label, message))
    return results


def _run_case(ex, func, case, deadline, answers, failures):
    """One case of `run_cases`: ``(status, message, whether it ran out of time)``."""
    try:
        if case.raises is not None:
            expected = _reference_error(ex, case)
        elif case.expected is not None:
            expected = case.expected
        else:
            expected = ex.reference(*copied(case.args), **copied(case.kwargs))
    except Exception as exc:  # a bug in the kit, not the student's: say so plainly
        return (
            FAIL,
            f"the reference itself failed ({type(exc).__name__}: {exc});"
            " please report this to your instructor",
            False,
        )
    args, kwargs = copied(case.args), copied(case.kwargs)
    mismatch = _signature_mismatch(func, ex.reference, args, kwargs)
    if mismatch:
        return FAIL, mismatch, False
    limit = max(0.1, min(CASE_TIME_LIMIT, deadline - time.monotonic()))
    try:
        with _time_limit(limit), _watch_calls(answers) as used:
            got = func(*args, **kwargs)
    except NotImplementedError:
        return TODO, "not done yet", False
    except CaseTimeout:
        return FAIL, f"still running after {limit:.2g} s (an endless loop?)", True
    except Exception as exc:
        if case.raises is None or not used:
            return (*_raised(case, exc, func), False)
        got = exc  # its error may be tpskin's: reported below
    if used:
        public = [f for f in used if not f.__module__.startswith("tpskin.exercises")]
        used = public or used
        message = (
            f"your function calls tpskin's own answer ({_qualified(used[0])}): write it yourself"
        )
        return DETECTED, message, False
    return (*_judged(ex, func, case, expected, got, args, failures), False)


def _raised(case, exc, func):
    """``(status, message)`` of a student's function that raised ``exc``."""
    if case.raises is not None and _raised_as_asked(case, exc):
        return PASS, "ok"
    msg = " ".join(str(exc).split())
    if len(msg) > 120:
        msg = msg[:119] + "…"
    message = f"raised {type(exc).__name__}: {msg}{_where_in_student_code(exc, func)}"
    if case.raises is not None:
        message += f"; {_asked_error(case, right_type=isinstance(exc, case.raises))}"
    return FAIL, message


def _judged(ex, func, case, expected, got, args, failures):
    """``(status, message)`` of a result ``got``: compared, and its mistake named when known."""
    if case.raises is not None:  # it returned where it should have raised
        diagnosis = _diagnose(ex, case, expected, got)
        message = f"returned a {type(got).__name__} instead of raising; {_asked_error(case)}"
        return FAIL, message + (f"\n   ↳ {diagnosis}" if diagnosis else "")
    changed = _changed_input(func, case.args, args) if ex.inputs_unchanged else None
    if changed:
        return (
            FAIL,
            f"your function changed its input {changed}: leave it as it is and return a new array",
        )
    try:
        (case.compare or ex.compare or compare)(expected, got)
    except Mismatch as mismatch:
        if failures is not None:
            failures.append((case, expected, got))
        diagnosis = _diagnose(ex, case, expected, got)
        return FAIL, str(mismatch) + (f"\n   ↳ {diagnosis}" if diagnosis else "")
    return PASS, "ok"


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
    from . import exercises  # the chapters' exercises import this module: load them on first use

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
        if _given_steps(ex):
            lines.append(f'   stuck? hint("{name}") gives a first step.')
        return False
    lines += [f"{status} {name} — {label}: {message}" for status, label, message in results]
    n_pass = sum(status == PASS for status, _, _ in results)
    if n_pass < len(results):
        lines.append(f"   {name}: {n_pass} of {len(results)} checks pass.")
        steps = _given_steps(ex)  # what the instructor's choice gives (hint_text)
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


# ---------------------------------------------------------------------- grading
_IPYTHON_BUILTINS = {"_", "__", "___", "input", "raw_input"}  # set anew at every cell by IPython


def _watched_modules():
    """The modules a check relies on: tpskin's (but its viewer), numpy's, and builtins."""
    mods = {
        name: mod
        for name, mod in sys.modules.items()
        if (name == "tpskin" or name.startswith("tpskin.")) and not name.startswith("tpskin.viewer")
    }
    for name in ("numpy", "numpy.linalg", "numpy.random", "builtins", "copy", "inspect"):
        if name in sys.modules:
            mods[name] = sys.modules[name]
    return mods


def _callable_state(value):
    """What must not change about one module attribute: the object, and a function's code and defaults."""
    if isinstance(value, types.FunctionType):
        return (value, value.__code__, value.__defaults__, value.__kwdefaults__)
    if isinstance(value, type) and getattr(value, "__module__", "").startswith("tpskin"):
        return (value, frozenset((k, id(v)) for k, v in vars(value).items()))
    return (value,)


def _same(state, now):
    """Whether two `_callable_state` records agree (objects by identity, a class's contents by value)."""
    return len(state) == len(now) and all(
        a == b if isinstance(a, frozenset) else a is b for a, b in zip(state, now, strict=True)
    )


def _record():
    """The record `seal` keeps and `graded_check` compares: modules, their callables, the exercises."""
    from . import exercises

    modules = {}
    for name, mod in _watched_modules().items():
        entries = {}
        for key, value in list(vars(mod).items()):
            if name == "builtins" and key in _IPYTHON_BUILTINS:
                continue
            if callable(value) or isinstance(value, types.ModuleType):
                entries[key] = _callable_state(value)
        modules[name] = (mod, entries)
    registry = {}
    for name in exercises.names():
        ex = exercises.get(name)
        fields = {k: _callable_state(v) if callable(v) else (v,) for k, v in vars(ex).items()}
        registry[name] = (ex, fields)
    streams = (sys.stdout, type(sys.stdout), getattr(type(sys.stdout), "write", None))
    return modules, registry, streams, os.environ.get(SEED_ENV)


def _changes(sealed, now):
    """What differs between two records, as short phrases ("tpskin.checks.compare replaced")."""
    (mods0, reg0, streams0, seed0), (mods1, reg1, streams1, seed1) = sealed, now
    found = []
    for name, (mod, entries) in mods0.items():
        if name not in mods1 or mods1[name][0] is not mod:
            found.append(f"module {name} replaced")
            continue
        current = mods1[name][1]
        for key, state in entries.items():
            if key not in current:
                found.append(f"{name}.{key} deleted")
            elif not _same(state, current[key]):
                found.append(f"{name}.{key} replaced")
        strict = name in ("builtins", "tpskin.checks", "tpskin.exercise_spec") or name.startswith(
            "tpskin.exercises"
        )
        if strict:
            found += [f"{name}.{key} added" for key in current if key not in entries]
    for name, (ex, fields) in reg0.items():
        if name not in reg1 or reg1[name][0] is not ex:
            found.append(f"exercise {name} replaced in the registry")
        elif reg1[name][1].keys() != fields.keys() or not all(
            _same(state, reg1[name][1][key]) for key, state in fields.items()
        ):
            found.append(f"exercise {name} changed")
    found += [f"exercise {name} added to the registry" for name in reg1 if name not in reg0]
    if any(a is not b for a, b in zip(streams0, streams1, strict=True)):
        found.append("sys.stdout replaced")
    if seed0 != seed1:
        found.append(f"{SEED_ENV} changed")
    return found


def seal():
    """Record tpskin's checker as shipped, for `graded_check`; `tpskin grade` calls it first thing.

    The grader's first cell calls it before any student code runs: it imports every exercise and
    lecture module, then records every function of tpskin (but its viewer), of numpy and of
    ``builtins`` (object, code and defaults), every exercise of the registry (reference, cases,
    comparison, diagnoses, generator of unseen cases), ``sys.stdout`` and the grader's seed
    (``TPSKIN_GRADING_SEED``). Calling it again keeps the first record.
    """
    import importlib

    from . import LECTURE_MODULES, exercises

    for name in LECTURE_MODULES:
        importlib.import_module(f"{__package__}.{name}")
    exercises.names()
    if getattr(graded_check, "sealed", None) is None:
        graded_check.sealed = _record()
        graded_check.check = check
        graded_check.sealed = _record()  # the attributes just set are part of the record


def graded_check(name, namespace):
    """`check` as the grader's check cells call it: first verify that nothing was changed since `seal`.

    Parameters
    ----------
    name : str
        The exercise.
    namespace : dict
        The notebook's globals: where the student's function is, and where ``check`` should be tpskin's.

    Returns
    -------
    callable
        What `check` returns; tpskin's reference when the checker was changed (the check is then not
        run: one ``⛔`` line says what changed, and the grader reports it).
    """
    from . import exercises

    sealed = getattr(graded_check, "sealed", None)
    if sealed is None:
        print(f"{DETECTED} {name}: not checked — the grader's record of the checker is missing.")
        return exercises.get(name).reference
    changed = _changes(sealed, _record())
    if changed:
        shown = "; ".join(changed[:4]) + (
            f"; and {len(changed) - 4} more" if len(changed) > 4 else ""
        )
        print(
            f"{DETECTED} {name}: not checked — the checker was changed in this notebook ({shown})."
        )
        return exercises.get(name).reference
    bound = namespace.get("check", getattr(builtins, "check", None))
    if (
        bound is not None and bound is not graded_check.check
    ):  # said first: reports keep first lines
        print(f"{DETECTED} {name}: `check` in this notebook is not tpskin's (it was rebound).")
    ex = exercises.get(name)
    if namespace.get(name) is ex.reference:
        print(f"{DETECTED} {name}: your {name} is tpskin's own answer: write it yourself.")
        return ex.reference
    return check(name, namespace=namespace, seed=grading_seed())  # the sealed seed: unchanged


def _given_steps(ex, policy=None):
    """The hint steps of ``ex`` the instructor's choice gives (`tpskin.edition.hint_policy`)."""
    from .edition import hint_policy

    policy = hint_policy() if policy is None else policy
    steps = ex.hint_steps
    return {"all": steps, "no-recipe": steps[:-1], "none": ()}[policy]


def hint_text(name, step=1):
    """The text of hint step ``step`` of the exercise ``name`` (1 is the first; the last is the recipe).

    Stateless on purpose: the same call always gives the same text, and nothing a student asks for
    here changes what `check` prints. A step past the last gives the recipe again.

    The instructor's choice at release (``tpskin release --hints``, read from the notebook's folder
    by `tpskin.edition.hint_policy`) can withhold the recipe (``no-recipe``: a step past the last one
    given says so) or every step (``none``: the text says hints are off); a failing check then
    prints only the steps given.
    """
    from . import exercises
    from .edition import hint_policy

    ex = exercises.get(name)
    steps = ex.hint_steps
    if not steps:
        return f"{name}: no hint for this exercise; the cases' names say what each one tests."
    policy = hint_policy()
    given = _given_steps(ex, policy)
    if not given:
        return (
            f"{name}: your instructor turned hints off for this workbook; the cases' names and "
            "the ↳ lines under a failing case say what each one tests."
        )
    step = min(max(int(step), 1), len(steps))
    if step > len(given):
        return (
            f"{name}: the last hint step (the recipe) is withheld by your instructor; "
            f'hint("{name}", {len(given)}) is the last one you get.'
        )
    last = step == len(steps)
    text = f"hint {step} of {len(steps)}{' (the recipe)' if last and step > 1 else ''} for {name}: "
    text += steps[step - 1]
    if step < len(given):
        text += f'\n   next: hint("{name}", {step + 1})'
    elif step < len(steps):
        text += "\n   (the last step, the recipe, is withheld by your instructor.)"
    return text


def hint(name, step=1):
    """Print hint step ``step`` of the exercise ``name``: ``hint("slerp")``, then ``hint("slerp", 2)``...

    Prints `hint_text` and returns nothing (so a notebook shows the text once).
    """
    print(hint_text(name, step))

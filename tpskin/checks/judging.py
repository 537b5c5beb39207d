"""One case of a check: the student's function run on it and its outcome judged, in one line.

`run_case` computes what the case expects (the reference's result, or the error a `Case` with
``raises`` asks for), runs the student's function on copies of the case's arguments within
`CASE_TIME_LIMIT` seconds (and the check's deadline) while `tpskin.checks.watching` watches its
calls, then judges: `PASS`, `TODO` (it raises ``NotImplementedError``), `FAIL` with what differs
(and, when a diagnosis recognises the result, a ``↳ this looks like ...`` line), or `DETECTED` when
it called tpskin's own answer. A diagnosis, a wrong result of any shape, an error of the student's:
none of them turns a failing case into a crash.
"""

from __future__ import annotations

import inspect
import time
import traceback
import warnings

import numpy as np

from .._timing import time_limit
from ..exercise_spec import Mismatch, compare, copied
from .watching import qualified, watch_calls

# The words keep pass and fail apart where no emoji font is installed (the glyphs show as boxes).
PASS, FAIL, TODO = "✅ PASS", "❌ FAIL", "⏳ TODO"
DETECTED = "⛔"  # starts every line that reports tampering or tpskin's own answer being used
CASE_TIME_LIMIT = 20.0  # seconds a single case may run before it is reported as too slow


class CaseTimeout(Exception):
    pass


def _time_limit(seconds):
    """Interrupt a case that runs too long (main thread on POSIX only; elsewhere no limit)."""
    return time_limit(seconds, CaseTimeout)


def run_case(ex, func, case, deadline, answers, failures):
    """One case of `tpskin.checks.runner.run_cases`: ``(status, message, whether it ran out of time)``.

    ``deadline`` is the check's (a `time.monotonic` time); ``answers`` is what
    `tpskin.checks.watching.answer_functions` found (``{}``: nothing is watched); ``failures``, a
    list or None, receives ``(case, expected, got)`` when the result differs from the expected one.
    """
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
        with _time_limit(limit), watch_calls(answers) as used:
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
            f"your function calls tpskin's own answer ({qualified(used[0])}): write it yourself"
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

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
"""

from __future__ import annotations

import signal
import sys
import threading
import traceback
from collections.abc import Callable, Iterable
from contextlib import contextmanager
from dataclasses import dataclass, field

import numpy as np

__all__ = ["Case", "Exercise", "Mismatch", "check", "compare"]

PASS, FAIL, TODO = "✅", "❌", "⏳"
CASE_TIME_LIMIT = 20.0  # seconds a single case may run before it is reported as too slow


@dataclass
class Case:
    """One input on which the student's function is compared with the reference.

    ``label`` is shown to the student; ``args``/``kwargs`` are passed to both functions (copies of arrays,
    so a function that modifies its input cannot affect the other); ``expected`` overrides the reference's
    result; ``compare`` overrides the exercise's comparison.
    """

    label: str
    args: tuple = ()
    kwargs: dict = field(default_factory=dict)
    expected: object = None
    compare: Callable | None = None


@dataclass
class Exercise:
    """An exercise: the name of the function students write, the reference, the cases and a hint.

    Declared in a chapter module of `tpskin.exercises` (its ``EXERCISES`` tuple), which is where
    `check` finds it by name. ``fallback_note`` replaces the default "the rest of the notebook uses
    tpskin's reference" line when the check fails.
    """

    name: str
    reference: Callable
    cases: Callable[[], Iterable[Case]]
    hint: str = ""
    compare: Callable | None = None
    fallback_note: str = ""


# ---------------------------------------------------------------------- comparing
class Mismatch(Exception):
    """Raised by a comparison with a student-friendly description of the difference."""


def _fmt(x, limit=60):
    if isinstance(x, np.generic):
        x = x.item()
    if isinstance(x, np.ndarray):
        text = np.array2string(x, precision=4, suppress_small=True, separator=", ", threshold=6)
    elif isinstance(x, float):
        text = f"{float(x):.6g}"
    else:
        text = repr(x)
    text = " ".join(text.split())
    return text if len(text) <= limit else text[: limit - 1] + "…"


def compare(expected, got, *, rtol=1e-7, atol=1e-9, where="result"):
    """Compare a result with the expected one; raise `Mismatch` saying where they differ.

    Arrays: shape, then values (``np.allclose``); sequences: length then items; `tpskin.Mesh`: vertices then
    faces; other objects: ``==``.
    """
    from .mesh import Mesh

    if isinstance(expected, Mesh):
        if not isinstance(got, Mesh):
            raise Mismatch(f"{where}: expected a tpskin.Mesh, got {type(got).__name__}")
        compare(expected.vertices, got.vertices, rtol=rtol, atol=atol, where=f"{where}.vertices")
        compare(expected.faces, got.faces, rtol=0, atol=0, where=f"{where}.faces")
        return
    if isinstance(expected, np.ndarray) or (
        isinstance(expected, (list, tuple))
        and expected
        and isinstance(expected[0], (int, float, np.number))
        and not isinstance(got, (list, tuple))
    ):
        exp = np.asarray(expected)
        try:
            arr = np.asarray(got, dtype=float if exp.dtype.kind == "f" else None)
        except (TypeError, ValueError):
            raise Mismatch(
                f"{where}: expected an array of shape {exp.shape}, got {_fmt(got)}"
            ) from None
        if arr.dtype == object:
            raise Mismatch(
                f"{where}: expected an array of shape {exp.shape}, got a ragged sequence"
            )
        if arr.shape != exp.shape:
            raise Mismatch(f"{where}: expected shape {exp.shape}, got shape {arr.shape}")
        if exp.dtype.kind in "iub" and arr.dtype.kind == "f" and not np.all(np.isfinite(arr)):
            raise Mismatch(f"{where}: contains NaN or infinite values")
        if exp.dtype.kind in "fc" or arr.dtype.kind in "fc":
            if np.any(np.isnan(arr) & ~np.isnan(exp)):
                idx = tuple(int(i) for i in np.argwhere(np.isnan(arr) & ~np.isnan(exp))[0])
                raise Mismatch(f"{where}: NaN at index {idx}, expected {_fmt(exp[idx])}")
            close = np.isclose(arr, exp, rtol=rtol, atol=atol, equal_nan=True)
        else:
            close = arr == exp
        if not np.all(close):
            idx = tuple(int(i) for i in np.argwhere(~np.asarray(close))[0])
            n_bad = int(np.size(close) - np.count_nonzero(close))
            at = f" at index {idx}" if idx else ""
            raise Mismatch(
                f"{where}{at}: expected {_fmt(exp[idx])}, got {_fmt(arr[idx])}"
                f" ({n_bad} of {np.size(close)} values differ)"
            )
        return
    if isinstance(expected, (list, tuple)):
        if not isinstance(got, (list, tuple, np.ndarray)):
            raise Mismatch(
                f"{where}: expected a sequence of length {len(expected)}, got {type(got).__name__}"
            )
        if len(got) != len(expected):
            raise Mismatch(f"{where}: expected length {len(expected)}, got length {len(got)}")
        for i, (e, g) in enumerate(zip(expected, got, strict=True)):
            compare(e, g, rtol=rtol, atol=atol, where=f"{where}[{i}]")
        return
    if isinstance(expected, dict):
        if not isinstance(got, dict) or set(got) != set(expected):
            raise Mismatch(
                f"{where}: expected a dict with keys {sorted(expected)}, got {_fmt(got)}"
            )
        for k in expected:
            compare(expected[k], got[k], rtol=rtol, atol=atol, where=f"{where}[{k!r}]")
        return
    if isinstance(expected, (float, np.floating)):
        try:
            ok = np.isclose(float(got), float(expected), rtol=rtol, atol=atol)
        except (TypeError, ValueError):
            raise Mismatch(f"{where}: expected {_fmt(expected)}, got {_fmt(got)}") from None
        if not ok:
            raise Mismatch(f"{where}: expected {_fmt(expected)}, got {_fmt(got)}")
        return
    if got != expected:
        raise Mismatch(f"{where}: expected {_fmt(expected)}, got {_fmt(got)}")


# ---------------------------------------------------------------------- running
class CaseTimeout(Exception):
    pass


@contextmanager
def _time_limit(seconds):
    """Interrupt a case that runs too long (main thread on POSIX only; elsewhere no limit)."""
    usable = hasattr(signal, "setitimer") and threading.current_thread() is threading.main_thread()
    if not usable:
        yield
        return

    def on_alarm(signum, frame):
        raise CaseTimeout()

    previous = signal.signal(signal.SIGALRM, on_alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def _copy_args(args):
    import copy

    return copy.deepcopy(args)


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


def run_cases(ex: Exercise, func) -> list[tuple[str, str, str]]:
    """Run every case; return (status, label, message) triples."""
    results = []
    for case in ex.cases():
        cmp = case.compare or ex.compare or compare
        try:
            expected = (
                case.expected
                if case.expected is not None
                else ex.reference(*_copy_args(case.args), **_copy_args(case.kwargs))
            )
        except Exception as exc:  # a bug in the kit, not the student's: say so plainly
            results.append(
                (
                    FAIL,
                    case.label,
                    f"the reference itself failed ({type(exc).__name__}: {exc});"
                    " please report this to your instructor",
                )
            )
            continue
        try:
            with _time_limit(CASE_TIME_LIMIT):
                got = func(*_copy_args(case.args), **_copy_args(case.kwargs))
        except NotImplementedError:
            results.append((TODO, case.label, "not done yet"))
            continue
        except CaseTimeout:
            results.append(
                (FAIL, case.label, f"still running after {CASE_TIME_LIMIT:g} s (an endless loop?)")
            )
            continue
        except Exception as exc:
            msg = " ".join(str(exc).split())
            if len(msg) > 120:
                msg = msg[:119] + "…"
            results.append(
                (
                    FAIL,
                    case.label,
                    f"raised {type(exc).__name__}: {msg}{_where_in_student_code(exc, func)}",
                )
            )
            continue
        try:
            cmp(expected, got)
        except Mismatch as mismatch:
            results.append((FAIL, case.label, str(mismatch)))
            continue
        results.append((PASS, case.label, "ok"))
    return results


def check(name, func=None, *, namespace=None, quiet=False):
    """Check the student's function ``name`` and return the function later cells should use.

    Parameters
    ----------
    name : str
        The exercise's (and the student's function's) name.
    func : callable, optional
        The function to check; by default looked up by ``name`` in the notebook's namespace.
    namespace : dict, optional
        Where to look the function up instead of the notebook's namespace.

    Returns
    -------
    callable
        The student's function when every case passes, else tpskin's reference.
    """
    from . import exercises  # the chapters' exercises import this module: load them on first use

    ex = exercises.get(name)
    if func is None:
        ns = namespace if namespace is not None else _caller_namespace()
        func = ns.get(name)
    lines = []
    if func is None or not callable(func):
        lines.append(
            f"{TODO} {name}: not found — run the exercise cell above first (it defines {name})."
        )
        passed = False
    else:
        results = run_cases(ex, func)
        todo = all(status == TODO for status, _, _ in results)
        if todo:
            lines.append(
                f"{TODO} {name}: not done yet — {len(results)} checks are waiting for your code."
            )
            if ex.hint:
                lines.append(f"   hint: {ex.hint}")
            passed = False
        else:
            for status, label, message in results:
                lines.append(f"{status} {name} — {label}: {message}")
            n_pass = sum(status == PASS for status, _, _ in results)
            passed = n_pass == len(results)
            if passed:
                lines.append(f"🎉 {name}: all {len(results)} checks pass.")
            else:
                lines.append(f"   {name}: {n_pass} of {len(results)} checks pass.")
                if ex.hint:
                    lines.append(f"   hint: {ex.hint}")
    if not passed:
        note = (
            ex.fallback_note or f"the rest of the notebook uses tpskin's reference {name} meanwhile"
        )
        lines.append(f"   ({note}.)")
    if not quiet:
        print("\n".join(lines))
    return func if passed else ex.reference

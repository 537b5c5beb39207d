"""The exercise spec the chapters of `tpskin.exercises` are written with: what an exercise is.

An `Exercise` names the function a student writes, tpskin's reference, its cases (`Case`), its hints,
and the diagnoses that name typical wrong answers (`looks_like`, `close`); `compare` is the default
comparison of a result with the expected one, raising `Mismatch` with a line a student understands.
`tpskin.checks` runs them (`run_cases`, `check`) and re-exports every name here, so ``from
tpskin.checks import Case, Exercise`` keeps working; the chapters import from here, so the registry
(`tpskin.exercises`) and the runner that reads it never import each other in a circle.
"""

from __future__ import annotations

import copy
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

import numpy as np

__all__ = ["Case", "Exercise", "Mismatch", "compare", "close", "looks_like", "copied"]


@dataclass
class Case:
    """One input on which the student's function is compared with the reference.

    ``label`` is shown to the student; ``args``/``kwargs`` are passed to both functions (copies of arrays,
    so a function that modifies its input cannot affect the other); ``expected`` overrides the reference's
    result; ``compare`` overrides the exercise's comparison; ``faces`` are the triangles of the mesh
    whose points the case moves, for the picture of a failing case only (`tpskin.feedback`).

    ``raises`` makes a case whose right answer is an error (a file whose counts disagree with its
    data): it passes when the function raises that exception type (or a subclass) with a message
    containing ``says`` (compared case-insensitively; ``""``: any message). The reference must
    raise it too (checked every time, like any reference result); the diagnoses of a function
    that returns instead get the reference's exception as ``expected``.
    """

    label: str
    args: tuple = ()
    kwargs: dict = field(default_factory=dict)
    expected: object = None
    compare: Callable | None = None
    faces: object = None  # the triangles of the mesh whose points the case moves (pictures only)
    raises: type[BaseException] | None = None  # the right answer is to raise this
    says: str = ""  # ... with a message containing this text


@dataclass
class Exercise:
    """An exercise: the name of the function students write, the reference, the cases and hints.

    Declared in a chapter module of `tpskin.exercises` (its ``EXERCISES`` tuple), which is where
    `check` finds it by name. ``fallback_note`` replaces the default "the rest of the notebook uses
    tpskin's reference" line when the check fails.

    ``hints`` are the steps after the nudge of the exercise cell, from the next step to the whole
    recipe (a single ``hint`` string is one step). ``diagnoses`` are functions
    ``(case, expected, got) -> str | None`` tried in order after a case fails: the first that returns
    a text names the mistake (see `looks_like`). ``inputs_unchanged`` fails a case whose function
    modified an input array (for exercises whose text asks for a new array). ``random_cases`` is a
    generator ``rng -> cases`` (a `numpy.random.Generator`) of inputs the student has not seen, run
    only when a seed is given (see the module notes and `unseen_cases`). ``picture`` says how a
    failing case is drawn, for an exercise whose result has shape ``(n, 3)``: ``"points"``,
    ``"vertex normals"`` or ``"face normals"`` (`tpskin.feedback`); None (the default): no picture.
    """

    name: str
    reference: Callable
    cases: Callable[[], Iterable[Case]]
    hint: str = ""
    compare: Callable | None = None
    fallback_note: str = ""
    hints: tuple[str, ...] = ()
    diagnoses: tuple[Callable, ...] = ()
    inputs_unchanged: bool = False
    random_cases: Callable[[np.random.Generator], Iterable[Case]] | None = None
    picture: str | None = None

    @property
    def hint_steps(self) -> tuple[str, ...]:
        """The hint steps, first to last (``hints``, or the single ``hint``)."""
        return tuple(self.hints) or ((self.hint,) if self.hint else ())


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


# ---------------------------------------------------------------------- diagnosing
def close(a, b, *, rtol=1e-6, atol=1e-8):
    """True when ``a`` and ``b`` are arrays (or numbers) of one shape with close, finite-or-equal values.

    Never raises: anything that cannot be compared (a ragged list, a string, None) is not close.
    """
    try:
        a = np.asarray(a, dtype=float)
        b = np.asarray(b, dtype=float)
    except (TypeError, ValueError):
        return False
    return a.shape == b.shape and bool(np.allclose(a, b, rtol=rtol, atol=atol, equal_nan=True))


def looks_like(wrong, says, *, same=close):
    """A diagnosis: the student's result is what ``wrong`` returns, and not the expected result.

    ``wrong(expected, *case.args, **case.kwargs)`` computes a typical wrong answer (``expected.T``,
    the same formula in degrees, the rows left unnormalised...). ``says`` is the line shown, or a
    function ``(case, expected, got) -> str`` for a line that quotes values. ``same(got, wrong
    answer)`` decides the match (default: `close`); the diagnosis never fires when the student's
    result is also close to the expected one (when the wrong answer happens to be right).
    """

    def diagnose(case, expected, got):
        candidate = wrong(expected, *copied(case.args), **copied(case.kwargs))
        if same(got, candidate) and not same(got, expected):
            return says(case, expected, got) if callable(says) else says
        return None

    diagnose.says = says
    return diagnose


def copied(args):
    """A deep copy of a case's arguments: each function gets its own (one that modifies its input
    cannot affect another's)."""
    return copy.deepcopy(args)

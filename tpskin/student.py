"""Bring a student's own functions from their earlier notebooks into the TP.

The TP (``11-tp-animate-the-character``) assembles what the student wrote in the notebooks before it:
their forward kinematics, their weights, their skinning, their interpolation. `gather` finds each
function in the student's saved notebook (the folder of the TP, the kernel's working directory in
JupyterLab), runs that notebook's solution cells as the notebook would, checks each function
quietly with its exercise's cases (`tpskin.checks.check`) and keeps it when it passes, tpskin's
reference otherwise. Nothing the student wrote can stop the TP: a syntax error, an exception, an
endless loop, a missing notebook or function each give the reference and a reason, and one table
says, piece by piece, which of the two is running::

    mine = tpskin.student.gather(into=globals())   # prints the table

How a notebook is read:

* the notebook of an exercise is ``NN-topic.ipynb`` (`tpskin.exercises.notebook_of`), or the one
  ``NN-*.ipynb`` of the folder with that number (the shortest name if there are copies);
* its solution cells are the code cells whose nbgrader ``grade_id`` is ``answer-<function>`` (the
  kit writes it, the student edition keeps it), run in order in one fresh namespace holding
  ``np`` and ``tpskin``, so that a function may call the ones before it in its notebook;
* after each cell its function is checked, and the namespace gets what the notebook's check cell
  gives it (the student's function when it passes, tpskin's otherwise), as in the notebook;
* a cell has `CELL_TIME_LIMIT` seconds to run, a check `CHECK_TIME_LIMIT` (then the reference).

An exercise that this version of the kit does not have yet (``pose_transforms``, ``enclosed_volume``,
``ring_radius`` before the chapters that teach them) is "not available": the tpskin function that
does its job stands in (`STAND_INS`), and once the exercise is registered it is gathered as the
others.
"""

from __future__ import annotations

import builtins
import contextlib
import io
import json
import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import cells as _cells
from ._timing import time_limit

__all__ = [
    "CELL_TIME_LIMIT",
    "CHECK_TIME_LIMIT",
    "STAND_INS",
    "TP_PIECES",
    "Gathered",
    "Piece",
    "find_notebook",
    "gather",
    "solution_cells",
    "whose",
]

#: The pieces the TP assembles, in the order of the lecture.
TP_PIECES = (
    "slerp",
    "forward_kinematics",
    "pose_transforms",
    "rigid_skinning",
    "point_segment_distance",
    "skinning_weights",
    "linear_blend_skinning",
    "dual_quaternion_blend",
    "enclosed_volume",
    "ring_radius",
    "interpolate_rotation",
)

#: Seconds a solution cell may take to run (defining functions is quick; a loop at the top is not).
CELL_TIME_LIMIT = 5.0
#: Seconds all the cases of one function's check may take here (the notebook's own check has more).
CHECK_TIME_LIMIT = 10.0


#: Pieces that may not be exercises of this kit yet: their name -> the name of the tpskin function
#: that does their job, with the same arguments (``tpskin.<name>``).
STAND_INS = {
    "pose_transforms": "skinning_transforms_loop",
    "enclosed_volume": "enclosed_volume",
    "ring_radius": "ring_radius",
}


def _stand_in(name):
    import tpskin

    return getattr(tpskin, STAND_INS[name])


@dataclass(frozen=True)
class Piece:
    """One function of the TP: what runs, and why.

    Attributes
    ----------
    name : str
    function : callable
        What the TP uses: the student's function, or tpskin's.
    yours : bool
        True when ``function`` is the student's (it passed its check).
    reason : str
        One line: "passes its 5 checks", "yours does not pass yet (3 of 5 checks)", "not written
        yet", "notebook not found (...)", "not available: ...".
    notebook : str or None
        The notebook's file name, when there is one.
    runs : str
        Who wrote what runs: ``"yours ✅"``, ``"tpskin's reference"`` or, for a stand-in,
        ``"tpskin's <function>"``.
    """

    name: str
    function: object
    yours: bool
    reason: str
    notebook: str | None = None
    runs: str = "tpskin's reference"


class Gathered(Mapping):
    """The gathered pieces: a mapping ``{name: function}`` (what runs) with a table of why.

    ``str(gathered)`` (what `gather` prints) is one line per piece: its name, its notebook, which
    function runs and why.
    """

    def __init__(self, pieces):
        self.pieces = tuple(pieces)
        self._by_name = {p.name: p for p in self.pieces}

    def __getitem__(self, name):
        return self._by_name[name].function

    def __iter__(self):
        return iter(self._by_name)

    def __len__(self):
        return len(self._by_name)

    def piece(self, name) -> Piece:
        """The `Piece` called ``name``."""
        return self._by_name[name]

    @property
    def yours(self) -> list[str]:
        """The names of the pieces where the student's function runs."""
        return [p.name for p in self.pieces if p.yours]

    def table(self) -> str:
        """One line per piece: name, notebook, what runs and why."""
        width = max(len(p.name) for p in self.pieces) if self.pieces else 4
        books = [(p.notebook or "—").removesuffix(".ipynb") for p in self.pieces]
        where = max([len(b) for b in books] + [8])
        lines = [f"{'piece':<{width}} | {'notebook':<{where}} | what runs"]
        for p, book in zip(self.pieces, books, strict=True):
            lines.append(f"{p.name:<{width}} | {book:<{where}} | {p.runs}: {p.reason}")
        n = len(self.yours)
        lines.append(f"{n} of {len(self.pieces)} pieces are yours.")
        return "\n".join(lines)

    def __str__(self):
        return self.table()

    def __repr__(self):
        return f"Gathered({', '.join(f'{p.name}={p.runs!r}' for p in self.pieces)})"


def whose(name, function) -> str:
    """``"tpskin's"`` when ``function`` is tpskin's own for the piece ``name``, else ``"yours"``.

    tpskin's own: the exercise's reference (what a check that does not pass gives) or, for a piece
    that is no exercise yet, its stand-in (`STAND_INS`). What a table or a printed line should say
    before a result computed with ``function``.

    Examples
    --------
    >>> import tpskin, tpskin.exercises
    >>> whose("slerp", tpskin.exercises.get("slerp").reference), whose("slerp", lambda q0, q1, t: q0)
    ("tpskin's", 'yours')
    """
    from . import exercises

    if name in exercises.names() and function is exercises.get(name).reference:
        return "tpskin's"
    if name in STAND_INS and function is _stand_in(name):
        return "tpskin's"
    return "yours"


def find_notebook(name, folder=".") -> Path | None:
    """The student's notebook of the exercise ``name`` in ``folder``, or None.

    ``NN-topic.ipynb`` (`tpskin.exercises.notebook_of`) if it is there, else the notebook of that
    number ``NN-*.ipynb`` with the shortest name (a copy, ``...-Copy1.ipynb``, is longer).

    Raises
    ------
    KeyError
        For a name that is no exercise of the kit.
    """
    from . import exercises

    expected = exercises.notebook_of(name)
    folder = Path(folder)
    if (folder / expected).is_file():
        return folder / expected
    number = expected.split("-", 1)[0]
    found = sorted(folder.glob(f"{number}-*.ipynb"), key=lambda p: (len(p.name), p.name))
    return found[0] if found else None


def solution_cells(path) -> list[tuple[str, str]]:
    """``(function name, source)`` of each solution cell of the notebook ``path``, in order.

    A solution cell is a code cell whose nbgrader ``grade_id`` is ``answer-<function>`` (a second
    cell for one function is ``answer-<function>-1``: its name is still the function's).

    Raises
    ------
    ValueError
        When the file is not a notebook (not JSON, or no list of cells).
    """
    try:
        notebook = json.loads(Path(path).read_text(encoding="utf-8"))
        cells = notebook["cells"]
    except (OSError, UnicodeDecodeError, json.JSONDecodeError, KeyError, TypeError) as exc:
        raise ValueError(f"{Path(path).name} is not a readable notebook ({exc})") from None
    if not isinstance(cells, list):
        raise ValueError(f"{Path(path).name} is not a readable notebook (no list of cells)")
    return _cells.solution_cells({"cells": cells})


class _Timeout(BaseException):
    """A cell's time is up (not an Exception: a cell's ``except Exception`` does not stop it)."""


@contextlib.contextmanager
def _quiet_checks(seconds):
    """Checks with a budget of ``seconds`` that leave no feedback file behind (the TP's are not
    graded here: each notebook's own run is)."""
    from ._protocol import CHECK_BUDGET
    from ._protocol import FEEDBACK_DIR as FEEDBACK_ENV

    saved = {k: os.environ.get(k) for k in (CHECK_BUDGET, FEEDBACK_ENV)}
    os.environ[CHECK_BUDGET] = str(seconds)
    os.environ.pop(FEEDBACK_ENV, None)
    try:
        yield
    finally:
        for key, value in saved.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value


def _python(source):
    """The cell as plain Python (IPython's ``%magic`` and ``!command`` lines transformed)."""
    if not any(line.lstrip().startswith(("%", "!")) for line in source.splitlines()):
        return source  # as it is: the line numbers of an error are the cell's
    try:
        from IPython.core.inputtransformer2 import TransformerManager
    except ImportError:
        return source
    try:
        return TransformerManager().transform_cell(source)
    except Exception:  # noqa: BLE001 - let compile() report what is wrong with the cell
        return source


def _short(exc):
    text = " ".join(str(exc).split())
    return text if len(text) <= 90 else text[:89] + "…"


def _run_cell(source, namespace, label, seconds):
    """Run one solution cell; None when it ran, else why not (one line)."""
    try:
        code = compile(_python(source), label, "exec")
    except SyntaxError as exc:
        return f"a syntax error in your cell (line {exc.lineno}: {exc.msg})"
    try:
        with time_limit(seconds, _Timeout), contextlib.redirect_stdout(io.StringIO()):
            exec(code, namespace)  # noqa: S102 - the student's own cell, as their notebook runs it
    except _Timeout:
        return f"your cell was still running after {seconds:g} s (an endless loop?)"
    except (Exception, SystemExit) as exc:  # noqa: BLE001 - whatever the cell does, the TP runs on
        return f"your cell raised {type(exc).__name__}: {_short(exc)}"
    return None


def _checked(name, func, seconds):
    """(function that runs, it is the student's, why) for the student's ``func``."""
    from . import exercises
    from .checks import PASS, TODO, check, run_cases

    ex = exercises.get(name)
    with _quiet_checks(seconds):
        try:
            with contextlib.redirect_stdout(io.StringIO()):
                chosen = check(name, func, quiet=True)
        except (Exception, SystemExit) as exc:  # noqa: BLE001 - CheckFailed under nbgrader, exit()
            return ex.reference, False, f"its check stopped ({type(exc).__name__}: {_short(exc)})"
        if chosen is func:
            n = len(list(ex.cases()))
            return func, True, f"passes its {n} checks"
        with contextlib.redirect_stdout(io.StringIO()):
            results = run_cases(ex, func)
    if results and all(status == TODO for status, _, _ in results):
        return ex.reference, False, "not written yet"
    n_pass = sum(status == PASS for status, _, _ in results)
    return ex.reference, False, f"yours does not pass yet ({n_pass} of {len(results)} checks)"


def _fresh_namespace():
    import tpskin

    return {"__name__": "__student__", "__builtins__": builtins, "np": np, "tpskin": tpskin}


def _gather_notebook(path, wanted, cell_seconds, check_seconds):
    """``{name: (function, yours, reason)}`` for the names of ``wanted`` that ``path`` holds."""
    from . import exercises

    try:
        cells = solution_cells(path)
    except ValueError as exc:
        return {name: (None, False, str(exc)) for name in wanted}
    namespace = _fresh_namespace()
    known = set(exercises.names())
    out = {}
    for k, (name, source) in enumerate(cells, 1):
        label = f"<{path.name}, solution cell {k}: {name}>"
        error = _run_cell(source, namespace, label, cell_seconds)
        if name not in known:
            continue
        func = namespace.get(name)
        if error is not None:
            result = (exercises.get(name).reference, False, error)
        elif not callable(func):
            result = (exercises.get(name).reference, False, f"no function {name} in its cell")
        else:
            result = _checked(name, func, check_seconds)
        namespace[name] = result[0]  # what the notebook's check cell gives the cells after it
        if name in wanted:
            out[name] = result
    for name in wanted:
        if name not in out:
            out[name] = (None, False, f"no solution cell for {name} in {path.name}")
    return out


def gather(
    names=TP_PIECES,
    *,
    folder=".",
    into=None,
    quiet=False,
    cell_time_limit=CELL_TIME_LIMIT,
    check_time_limit=CHECK_TIME_LIMIT,
) -> Gathered:
    """The student's own functions from their saved notebooks, each checked, or tpskin's.

    Parameters
    ----------
    names : sequence of str, default `TP_PIECES`
        Exercises of the kit (`tpskin.exercises.names`) or pieces of `STAND_INS`.
    folder : path, default "."
        Where the student's notebooks are (JupyterLab runs a notebook in its own folder).
    into : dict, optional
        A namespace to put the functions in, e.g. ``globals()`` in a notebook.
    quiet : bool, default False
        Do not print the table.
    cell_time_limit, check_time_limit : float
        Seconds a solution cell may run, and a function's check (`CELL_TIME_LIMIT`,
        `CHECK_TIME_LIMIT`).

    Returns
    -------
    Gathered
        ``{name: function}``: the student's where it passes its check, tpskin's reference
        otherwise; ``str()`` of it is the table that `gather` prints.

    Raises
    ------
    ValueError
        For a name that is neither an exercise nor a stand-in.

    Notes
    -----
    Never raises because of the student's code: see the module's notes for what is run and how.
    A notebook must be **saved** (Ctrl+S) to be seen: `gather` reads the file, not the browser.

    Examples
    --------
    In an empty folder, every piece is tpskin's:

    >>> import tempfile, tpskin.exercises
    >>> mine = gather(["slerp", "rigid_skinning"], folder=tempfile.mkdtemp(), quiet=True)
    >>> [mine.piece(n).reason for n in mine]  # doctest: +NORMALIZE_WHITESPACE
    ['notebook not found (no 03-*.ipynb next to this one)',
     'notebook not found (no 05-*.ipynb next to this one)']
    >>> mine.yours, mine["slerp"] is tpskin.exercises.get("slerp").reference
    ([], True)
    """
    from . import exercises

    known = set(exercises.names())
    unknown = [n for n in names if n not in known and n not in STAND_INS]
    if unknown:
        raise ValueError(
            f"no exercise or stand-in named {unknown}: expected some of "
            f"{sorted(known | set(STAND_INS))}"
        )
    folder = Path(folder)
    by_notebook, found = {}, {}
    for name in names:
        if name in known:
            path = find_notebook(name, folder)
            found[name] = path
            if path is not None:
                by_notebook.setdefault(path, []).append(name)
    results = {}
    for path, wanted in by_notebook.items():
        results.update(_gather_notebook(path, wanted, cell_time_limit, check_time_limit))
    pieces = []
    for name in names:
        if name not in known:
            pieces.append(
                Piece(
                    name,
                    _stand_in(name),
                    False,
                    "not available: not an exercise of this kit yet",
                    runs=f"tpskin's {STAND_INS[name]}",
                )
            )
            continue
        reference = exercises.get(name).reference
        path = found[name]
        if path is None:
            number = exercises.notebook_of(name).split("-", 1)[0]
            why = f"notebook not found (no {number}-*.ipynb next to this one)"
            pieces.append(Piece(name, reference, False, why))
            continue
        func, yours, reason = results[name]
        pieces.append(
            Piece(
                name,
                func if func is not None else reference,
                yours,
                reason,
                path.name,
                runs="yours ✅" if yours else "tpskin's reference",
            )
        )
    gathered = Gathered(pieces)
    if into is not None:
        into.update(gathered)
    if not quiet:
        print(gathered.table())
    return gathered

"""Feedback that shows where: a picture of a failing geometric case, and one feedback file per student.

When a check of a geometric exercise fails (its result is points or vectors, shape ``(n, 3)``:
twists, transforms, skinning, normals...), `tpskin.checks.check` calls `after_check` once its
lines are printed. One failing case (the one whose error shows best, `telling`) becomes a small
`picture`: the expected result beside the student's, the student's
coloured by the distance ``|got - expected|`` of each vertex, with a colour bar in scene units and
one camera for both. A passing check never gets here: its output is the same bytes as without
this module.

Where the picture goes:

* **JupyterLab** (and nbgrader): displayed right after the check's lines (an ``image/png``
  output), drawn in the kernel; under nbgrader the check raises after it.
* **tpskin grade** (``TPSKIN_GRADING=1``): nothing is displayed (nobody sees the graded copy, and
  nbval's report stays as it was). When the grader names a folder (``TPSKIN_FEEDBACK_DIR``, inside
  the notebook's sandboxed run folder), each failing check writes ``<exercise>.json`` there (its
  lines but the passing ones, the case drawn) and ``<exercise>.png``, drawn by a separate process
  with a time limit: under the grader, pyvista is never imported by the kernel, and a picture that
  crashes or hangs costs the picture only.

The grader reads those files with `collect` (no symlinks, sizes bounded) and `write_feedback`
writes one self-contained HTML file per student: per notebook its score, each failing check with
the grader's reason, the check's lines and the picture (base64). Student code runs in the sandbox
that writes these files: a submission can forge its own feedback, never its grade, which comes
from the check cells' outputs compared by nbval.

How an exercise is drawn is declared by its ``picture`` (`tpskin.checks.Exercise`): ``"points"``
(the result is new positions of the input's points), ``"vertex normals"`` or ``"face normals"``;
the mesh is the case's ``faces`` (`tpskin.checks.Case`), else the first argument that is a
`tpskin.Mesh` or an ``(m, 3)`` integer array; the normals' vertices are the first ``(n, 3)`` float
argument. Without faces, points are drawn as small spheres.
"""

from __future__ import annotations

import base64
import html
import json
import os
import stat
import subprocess
import sys
from pathlib import Path

import numpy as np

from . import _protocol

__all__ = [
    "FEEDBACK_ENV",
    "KINDS",
    "PICTURE_SIZE",
    "after_check",
    "case_picture",
    "collect",
    "notebook_only",
    "picture",
    "telling",
    "write_feedback",
]

FEEDBACK_ENV = _protocol.FEEDBACK_DIR  # where a graded kernel writes its failing checks' records
KINDS = ("points", "vertex normals", "face normals")
PICTURE_SIZE = (600, 300)
_PNG = b"\x89PNG\r\n\x1a\n"
_MAX_BYTES = 2_000_000  # a record or a picture the grader reads from a sandbox: bounded
_MAX_LINES, _MAX_LINE = 200, 2000
_ERROR_MAP = "YlOrRd"  # light yellow at 0, dark red at the largest error


# ---------------------------------------------------------------------- the picture
def _spheres(centres, radius):
    """One small icosphere per centre, as one mesh: (vertices, faces, vertices per sphere)."""
    from .assets import icosphere

    ball = icosphere(1, radius=radius)
    n = len(ball.vertices)
    vertices = (centres[:, None, :] + ball.vertices[None, :, :]).reshape(-1, 3)
    faces = (ball.faces[None, :, :] + n * np.arange(len(centres))[:, None, None]).reshape(-1, 3)
    return vertices, faces, n


def _arrows(base, vectors, length):
    """Segments from ``base`` along ``vectors`` scaled by ``length`` (clipped at 3 lengths)."""
    norms = np.linalg.norm(vectors, axis=1, keepdims=True)
    scale = np.minimum(1.0, 3.0 / np.maximum(norms, 1e-300))
    return np.stack([base, base + length * vectors * scale], axis=1)


def _as_rows(expected, got):
    """``expected`` and ``got`` as float arrays of one shape (n_rows, 3) with finite values."""
    expected = np.asarray(expected, dtype=np.float64)
    got = np.asarray(got, dtype=np.float64)
    if expected.ndim != 2 or expected.shape[1] != 3 or got.shape != expected.shape:
        raise ValueError(
            f"expected and got must have one shape (n_rows, 3), got {expected.shape} and {got.shape}"
        )
    if not (np.all(np.isfinite(expected)) and np.all(np.isfinite(got))):
        raise ValueError("expected and got must be finite")
    return expected, got


def picture(kind, expected, got, *, vertices=None, faces=None, size=PICTURE_SIZE) -> bytes:
    """A PNG of a failing case: the expected result on the left, the student's on the right.

    The student's result is coloured by the distance ``|got - expected|`` of each row (light
    yellow: none, dark red: the largest), with its colour bar in scene units; both views share
    one camera, framed on both results.

    Parameters
    ----------
    kind : {"points", "vertex normals", "face normals"}
        What the rows are: new positions of points (drawn as the mesh of ``faces``, or as small
        spheres without faces; the expected ones faint behind the student's, and a segment from
        each wrong sphere to where it should be), or normals of the mesh ``(vertices, faces)`` at
        its vertices or its faces (drawn as segments, the mesh coloured by their error).
    expected, got : array_like, shape (n_rows, 3)
        The reference's result and the student's (finite).
    vertices : array_like, shape (n_vertices, 3), optional
        The mesh's vertices (for normals only).
    faces : array_like, shape (n_faces, 3), optional
        The mesh's triangles (required for face normals).
    size : (int, int), default (600, 300)
        Width and height in pixels (both views).

    Returns
    -------
    bytes
        The PNG file.

    Raises
    ------
    ValueError
        If ``kind`` is not one of `KINDS`, the shapes do not agree, or values are not finite.
    """
    from .viewer import Figure

    if kind not in KINDS:
        raise ValueError(f"kind must be one of {KINDS}, got {kind!r}")
    expected, got = _as_rows(expected, got)
    faces = None if faces is None else np.asarray(faces, dtype=np.int64)
    error = np.linalg.norm(got - expected, axis=1)
    top = max(float(error.max()), 1e-12)
    fig = Figure(
        window_size=size, n_views=2, titles=["expected", "yours (colour: error)"], mode="static"
    )
    try:
        if kind == "points":
            _draw_points(fig, expected, got, error, faces, top)
        else:
            _draw_normals(fig, kind, expected, got, error, vertices, faces, top)
        if kind == "points":  # from the side where the points' errors are seen across, not end on
            fig.frame(np.concatenate([expected, got]), direction=_seeing(got - expected), zoom=0.7)
        else:
            fig.set_view("oblique", zoom=0.8)  # a margin for the colour bar
        return fig.png()
    finally:
        fig.close()


# where the camera looks from, all a little above: `set_view("oblique")`'s first, then its turns
_OBLIQUE = np.array(
    [[-1.0, 2.2, -1.3], [1.0, 2.2, -1.3], [-1.0, -2.2, -1.3], [1.0, -2.2, -1.3]]
    + [[-2.2, 1.0, -1.3], [2.2, 1.0, -1.3], [-2.2, -1.0, -1.3], [2.2, -1.0, -1.3]]
)


def _seeing(displacements):
    """The oblique camera direction that sees the most of ``displacements`` across the screen.

    A camera looking along the error sees the student's points hide behind the expected ones.
    The first direction (the usual oblique view) wins a tie, so an error seen equally well from
    every side keeps the view the other pictures have.

    >>> _seeing(np.array([[0.0, 0.0, 1.0]])).tolist() == _OBLIQUE[0].tolist()
    True
    >>> _seeing(np.array([[-1.0, 2.2, -1.3]])).tolist() == _OBLIQUE[0].tolist()  # end on: turn
    False
    """
    forward = _OBLIQUE / np.linalg.norm(_OBLIQUE, axis=1, keepdims=True)
    along = displacements @ forward.T  # (n_rows, n_directions)
    across = np.sqrt(np.maximum((displacements**2).sum(axis=1)[:, None] - along**2, 0.0)).sum(
        axis=0
    )
    return _OBLIQUE[int(np.argmax(across > across.max() * (1 - 1e-9)))]


def _error_options(top):
    return dict(
        cmap=_ERROR_MAP, clim=(0.0, top), show_scalar_bar=True, scalar_bar_title="error", at=1
    )


def _draw_points(fig, expected, got, error, faces, top):
    if faces is not None:
        fig.add_mesh(expected, faces, name="expected", color="#c8d6e5")
        fig.add_mesh(got, faces, name="got", scalars=error, **_error_options(top))
        # where it should be: the expected mesh, faint, behind the student's
        fig.add_mesh(
            expected, faces, name="ghost", color="#95a5a6", edges=False, opacity=0.25, at=1
        )
        return
    both = np.concatenate([expected, got])
    diagonal = float(np.linalg.norm(both.max(axis=0) - both.min(axis=0))) or 1.0
    radius = diagonal * float(np.clip(0.1 / np.sqrt(len(expected)), 0.015, 0.05))
    balls, triangles, per_ball = _spheres(expected, radius)
    fig.add_mesh(balls, triangles, name="expected", color="#c8d6e5", edges=False)
    fig.add_mesh(balls, triangles, name="ghost", color="#95a5a6", edges=False, opacity=0.35, at=1)
    balls, triangles, per_ball = _spheres(got, radius)
    fig.add_mesh(
        balls,
        triangles,
        name="got",
        edges=False,
        scalars=np.repeat(error, per_ball),
        **_error_options(top),
    )
    moved = error > 1e-3 * top
    if np.any(moved):  # a segment from each wrong point to where it should be
        segments = np.stack([got[moved], expected[moved]], axis=1)
        fig.add_lines(segments, name="to", color="#7f8c8d", width=1.5, at=1)


def _draw_normals(fig, kind, expected, got, error, vertices, faces, top):
    if vertices is None or faces is None:
        raise ValueError(f"{kind} need the mesh: vertices and faces")
    vertices = np.asarray(vertices, dtype=np.float64)
    if kind == "vertex normals":
        if len(expected) != len(vertices):
            raise ValueError(f"vertex normals need one row per vertex ({len(vertices)})")
        base, shown_vertices, shown_faces, scalars = vertices, vertices, faces, error
    else:  # one colour per face: every face gets its own three corners
        if len(expected) != len(faces):
            raise ValueError(f"face normals need one row per face ({len(faces)})")
        base = vertices[faces].mean(axis=1)
        shown_vertices = vertices[faces].reshape(-1, 3)
        shown_faces = np.arange(3 * len(faces)).reshape(-1, 3)
        scalars = np.repeat(error, 3)
    diagonal = float(np.linalg.norm(np.ptp(vertices, axis=0))) or 1.0
    length = 0.2 * diagonal
    fig.add_mesh(shown_vertices, shown_faces, name="expected", color="#c8d6e5")
    fig.add_lines(
        _arrows(base, expected, length), name="expected normals", color="#2e86de", width=2.0
    )
    fig.add_mesh(shown_vertices, shown_faces, name="got", scalars=scalars, **_error_options(top))
    fig.add_lines(_arrows(base, got, length), name="your normals", color="#2c3e50", width=2.0, at=1)


def _first_rows(values, kinds):
    """The first of ``values`` that is an ndarray of shape (m, 3) with a dtype kind in ``kinds``."""
    found = (
        v
        for v in values
        if isinstance(v, np.ndarray) and v.dtype.kind in kinds and v.ndim == 2 and v.shape[1] == 3
    )
    return next(found, None)


def case_picture(exercise, case, expected, got) -> dict | None:
    """What `picture` needs to draw one failing case of ``exercise``, or None when it cannot be drawn.

    None when the exercise declares no ``picture``, or the student's result is not an array of the
    expected shape ``(n, 3)`` with finite values (the check's line already says what is wrong).

    Returns
    -------
    dict or None
        The keyword arguments of `picture`: ``kind``, ``expected``, ``got``, ``vertices``, ``faces``.
    """
    from .mesh import Mesh

    kind = getattr(exercise, "picture", None)
    if kind not in KINDS:
        return None
    if isinstance(expected, Mesh):
        expected, got = expected.vertices, getattr(got, "vertices", got)
    try:
        expected, got = _as_rows(expected, got)
    except (TypeError, ValueError):
        return None
    inputs = [*case.args, *case.kwargs.values()]
    mesh = next((v for v in inputs if isinstance(v, Mesh)), None)
    faces = case.faces
    if faces is None:
        faces = mesh.faces if mesh is not None else _first_rows(inputs, "iu")
    vertices = None
    if kind != "points":
        vertices = mesh.vertices if mesh is not None else _first_rows(inputs, "f")
        if vertices is None or faces is None:
            return None
    if faces is not None:
        faces = np.asarray(faces, dtype=np.int64)
        n_points = len(expected) if kind == "points" else len(vertices)
        if faces.size and (faces.min() < 0 or faces.max() >= n_points):
            if kind != "points":
                return None
            faces = None  # not this result's mesh: its points are drawn as spheres
    return {"kind": kind, "expected": expected, "got": got, "vertices": vertices, "faces": faces}


# ---------------------------------------------------------------------- the check's hook
def _short(exc):
    text = " ".join(str(exc).split())
    text = text if len(text) <= 100 else text[:99] + "…"
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__


def _drawn_elsewhere(arrays, folder, name, time_limit):
    """Draw in a separate process (as under the grader): a crash or a hang costs the picture only."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    data, png = folder / f"{name}.npz", folder / f"{name}.png"
    np.savez(
        data,
        kind=np.array(arrays["kind"]),
        **{k: v for k, v in arrays.items() if k != "kind" and v is not None},
    )
    env = {k: v for k, v in os.environ.items() if k != _protocol.GRADING}
    try:
        done = subprocess.run(
            [sys.executable, "-m", __name__, str(data), str(png)],
            env=env,
            capture_output=True,
            text=True,
            errors="replace",
            timeout=time_limit,
            stdin=subprocess.DEVNULL,
        )
    except subprocess.TimeoutExpired:
        raise TimeoutError(f"not drawn within {time_limit:.0f} s") from None
    finally:
        data.unlink(missing_ok=True)
    if done.returncode != 0:
        last = (done.stderr.strip().splitlines() or [f"exit status {done.returncode}"])[-1]
        raise RuntimeError(last)
    return png.read_bytes()


def telling(arrays) -> float:
    """How visible a failing case's error is in its picture: 0 when expected and got look alike.

    For points, the mean distance from each point of one result to the nearest point of the other
    (both ways), over the expected result's size: a case where the student's points land on
    *other* expected points (a cube turned by a quarter turn about its own axis, whatever the
    mistake) draws two identical shapes and scores 0. For normals, the mean length of the
    difference.

    >>> square = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], dtype=float)
    >>> telling({"kind": "points", "expected": square, "got": square[[1, 2, 3, 0]]})
    0.0
    >>> round(telling({"kind": "points", "expected": square, "got": square + [0, 0, 0.5]}), 3)
    0.354
    """
    expected = np.asarray(arrays["expected"], dtype=np.float64)
    got = np.asarray(arrays["got"], dtype=np.float64)
    if arrays["kind"] != "points":
        return float(np.mean(np.linalg.norm(got - expected, axis=1)))
    from scipy.spatial import cKDTree

    size = float(np.linalg.norm(np.ptp(expected, axis=0))) or 1.0
    there = cKDTree(expected).query(got)[0]
    back = cKDTree(got).query(expected)[0]
    return float((there.mean() + back.mean()) / 2 / size)


def _chosen(exercise, failures):
    """``(case, arrays)``: the failing case whose picture shows the error best (`telling`).

    A case whose error shows beats one whose two panels look alike; then a case drawn as a mesh
    beats points drawn as spheres; then the larger error wins (the first on a tie).
    """
    best, best_key = (None, None), None
    for case, expected, got in failures:
        arrays = case_picture(exercise, case, expected, got)
        if arrays is None:
            continue
        score = telling(arrays)
        key = (score > 1e-6, arrays["faces"] is not None, score)
        if best_key is None or key > best_key:
            best, best_key = (case, arrays), key
    return best


def after_check(exercise, lines, failures, *, quiet=False, time_limit=10.0):
    """Show where a failing check went wrong; `tpskin.checks.check` calls it after its lines.

    Parameters
    ----------
    exercise : tpskin.checks.Exercise
        The exercise checked.
    lines : list of str
        What the check printed, but its passing cases' lines.
    failures : list of (Case, object, object)
        The failing cases that returned a result: ``(case, expected, got)``, in order.
    quiet : bool, default False
        Display nothing (the check printed nothing either).
    time_limit : float, default 10.0
        Seconds the picture may take under the grader (it is drawn by a separate process there).

    Notes
    -----
    In a Jupyter kernel (not under ``tpskin grade``) the picture of one failing case is displayed
    after one line naming it: the one whose error shows best (`telling`, among the cases
    `case_picture` can draw). When ``TPSKIN_FEEDBACK_DIR`` names a folder, ``<exercise>.json``
    (the lines, the case) and ``<exercise>.png`` are written there for the grader. Drawing never
    makes a check fail or raise: an error becomes one short line (``no picture: ...``).
    """
    from .viewer.environment import grading, in_kernel

    folder = os.environ.get(FEEDBACK_ENV, "")
    under_grader = grading()
    shown = not quiet and not under_grader and in_kernel()
    if not folder and not shown:
        return  # a script or a test: nobody to show it to
    drawn, arrays = _chosen(exercise, failures)
    png, note = None, ""
    if drawn is not None:
        try:  # whatever goes wrong while drawing, the check's result stands
            if under_grader and folder:
                png = _drawn_elsewhere(arrays, folder, exercise.name, time_limit)
            else:
                png = picture(**arrays)
        except Exception as exc:  # noqa: BLE001 - any failure to draw is one line, never a crash
            note = f"no picture: {_short(exc)}"
    if shown:
        from IPython.display import Image, display

        if png is not None:
            print(
                f"   picture: {drawn.label} — expected on the left, yours on the right, "
                "coloured by the distance to the expected result"
            )
            display(Image(data=png, format="png"))
        elif note:
            print(f"   ({note})")
    if folder:
        record = {
            "exercise": exercise.name,
            "lines": list(lines),
            "case": None if drawn is None else drawn.label,
            "note": note,
            "picture": png is not None,
        }
        try:
            target = Path(folder)
            target.mkdir(parents=True, exist_ok=True)
            if png is not None:
                (target / f"{exercise.name}.png").write_bytes(png)
            (target / f"{exercise.name}.json").write_text(json.dumps(record), encoding="utf-8")
        except OSError as exc:
            if shown:
                print(f"   (feedback not written: {_short(exc)})")


# ---------------------------------------------------------------------- the grader's side
def _read_bounded(folder, name):
    """The bytes of ``folder/name`` if it is a regular file (not a symlink) of at most _MAX_BYTES."""
    try:
        fd = os.open(os.path.join(folder, name), os.O_RDONLY | os.O_NOFOLLOW)
    except OSError:
        return None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode) or info.st_size > _MAX_BYTES:
            return None
        with os.fdopen(fd, "rb", closefd=False) as f:
            return f.read(_MAX_BYTES + 1)[:_MAX_BYTES]
    finally:
        os.close(fd)


def collect(folder) -> dict[str, dict]:
    """The records the kernels of one graded run wrote in ``folder``: ``{exercise: record}``.

    The folder was writable by the student's code: symlinks are not followed, files larger than
    2 MB are skipped, records of the wrong shape are dropped and a picture that is not a PNG is
    left out.

    Returns
    -------
    dict
        ``{exercise: {"lines": [str], "case": str or None, "note": str, "png": bytes or None}}``;
        empty when there is no such folder.
    """
    folder = os.fspath(folder)
    try:
        if not stat.S_ISDIR(os.lstat(folder).st_mode):
            return {}
        names = sorted(os.listdir(folder))
    except OSError:
        return {}
    found = {}
    for file_name in names:
        exercise, dot, suffix = file_name.rpartition(".")
        if suffix != "json" or not dot or not exercise.isidentifier():
            continue
        raw = _read_bounded(folder, file_name)
        try:
            record = json.loads(raw.decode("utf-8")) if raw is not None else None
        except (UnicodeDecodeError, ValueError):
            record = None
        if not isinstance(record, dict):
            continue
        lines = record.get("lines")
        if not isinstance(lines, list) or not all(isinstance(t, str) for t in lines):
            continue
        case, note = record.get("case"), record.get("note", "")
        png = _read_bounded(folder, f"{exercise}.png") if record.get("picture") else None
        found[exercise] = {
            "lines": [t[:_MAX_LINE] for t in lines[:_MAX_LINES]],
            "case": case[:_MAX_LINE] if isinstance(case, str) else None,
            "note": note[:_MAX_LINE] if isinstance(note, str) else "",
            "png": png if png is not None and png.startswith(_PNG) else None,
        }
    return found


_STYLE = (
    "body{font-family:sans-serif;max-width:52em;margin:2em auto;padding:0 1em;color:#222}"
    "h2{border-bottom:1px solid #ccc;padding-bottom:.2em}"
    "pre{background:#f6f6f6;padding:.6em;white-space:pre-wrap;font-size:.9em}"
    ".why{color:#666}.ok{color:#1e8449}figure{margin:.5em 0}figcaption{color:#666;font-size:.9em}"
)


_NOTEBOOK_ONLY = (
    "hint:",
    "more: hint(",
    "next: hint(",
    "stuck? hint(",
    "(the rest of the notebook uses",
)


def notebook_only(line: str) -> bool:
    """Whether a check's line speaks to the student at work in the notebook, not in a report read
    afterwards (the hint it points to, the reference the next cells use).

    >>> notebook_only('   more: hint("slerp", 2)'), notebook_only("❌ FAIL slerp — t = 0: ...")
    (True, False)
    """
    return line.strip().startswith(_NOTEBOOK_ONLY)


def _fallback_note(exercise):
    from . import exercises

    try:
        return exercises.get(exercise).fallback_note
    except KeyError:
        return None


def _given_hints(exercise, policy):
    """The hint steps of ``exercise`` that the release's hint policy gives (`tpskin.checks.hints`)."""
    from . import exercises
    from .checks.hints import given_steps
    from .edition import HINT_POLICIES

    try:
        ex = exercises.get(exercise)
    except KeyError:
        return ()
    return tuple(given_steps(ex, policy if policy in HINT_POLICIES else "all"))


def _check_html(check, record, code, hints):
    e = html.escape
    parts = [f"<h3>{e(check.exercise)}</h3>", f'<p class="why">{e(check.reason or "failed")}</p>']
    lines = [line for line in (record or {}).get("lines", []) if not notebook_only(line)]
    note = _fallback_note(check.exercise)  # what the notebook's next cells use: nothing to a report
    lines = [line for line in lines if not (note and line.strip() == f"({note}.)")]
    if lines:
        parts.append(f"<pre>{e(chr(10).join(lines))}</pre>")
    if code:
        parts.append(
            f"<details open><summary>your {e(check.exercise)}</summary><pre>{e(code)}</pre></details>"
        )
    if record and record["png"] is not None:
        data = base64.b64encode(record["png"]).decode("ascii")
        caption = (
            f"{e(record['case'] or '')}: expected on the left, yours on the right, coloured by "
            "the distance to the expected result (scene units)"
        )
        parts.append(
            f'<figure><img src="data:image/png;base64,{data}" alt="{e(check.exercise)}: expected '
            f'and yours"><figcaption>{caption}</figcaption></figure>'
        )
    elif record and record["note"]:
        parts.append(f'<p class="why">({e(record["note"])})</p>')
    steps = _given_hints(check.exercise, hints)
    if steps:
        items = "".join(f"<li>{e(step)}</li>" for step in steps)
        parts.append(f"<details><summary>hints, step by step</summary><ol>{items}</ol></details>")
    return "\n".join(parts)


def _student_html(student, grades, solutions, hints):
    e = html.escape
    n_pass = sum(g.score for g in grades)
    n_total = sum(g.total for g in grades)
    body = [f"<h1>Feedback for {e(student)}</h1>"]
    if n_pass == n_total and not any(g.problem for g in grades):
        body.append(
            f'<p class="ok">Every check passes: {n_total} of {n_total}, in {len(grades)} notebook(s).</p>'
        )
    else:
        body.append(f"<p>{n_pass} of {n_total} checks pass, in {len(grades)} notebook(s).</p>")
    for grade in grades:
        body.append(f"<h2>{e(grade.notebook)}: {grade.score}/{grade.total}</h2>")
        if grade.problem:
            body.append(f'<p class="why">{e(grade.problem)}</p>')
        failed = [c for c in grade.checks if not c.passed]
        if not failed:
            body.append('<p class="ok">All checks pass.</p>')
        body += [
            _check_html(c, grade.feedback.get(c.exercise), solutions.get(c.exercise, ""), hints)
            for c in failed
        ]
    return (
        '<!DOCTYPE html>\n<html lang="en">\n<head><meta charset="utf-8">'
        f"<title>Feedback: {e(student)}</title><style>{_STYLE}</style></head>\n<body>\n"
        + "\n".join(body)
        + "\n</body>\n</html>\n"
    )


def write_feedback(grades, folder, *, solutions=None, hints="all") -> list[Path]:
    """One self-contained HTML file per student, ``folder/<student>.html``: what to fix, and where.

    Parameters
    ----------
    grades : list of tpskin.grading.NotebookGrade
        What `tpskin.grading.grade_folder` returns with ``feedback=True`` (their ``feedback``
        holds each failing check's lines and picture; without it, the files hold the reasons).
    folder : str or path-like
        Created if needed.
    solutions : mapping, optional
        ``{student: {exercise: source}}``: each student's solution cells
        (`tpskin.grading.similarity.solution_cells`), shown beside their failing checks.
    hints : {"all", "no-recipe", "none"} or mapping of str to str
        The release's hint policy (`tpskin.edition.hint_policy`): which hint steps the file gives;
        a mapping gives each student's (``"all"`` for a student it does not name).

    Returns
    -------
    list of Path
        The files written, one per student, in the order of ``grades``.

    Notes
    -----
    Per notebook: its score, a problem with the whole notebook (missing, stopped), and for each
    failing check the grader's reason, the check's lines (failing, not done, detected: every line
    but the passing cases' and those meant for the notebook, `notebook_only`), the student's code,
    the picture of its most telling failing case (`telling`), embedded in base64 so that one file
    can be mailed or uploaded, and the hint steps as text. A student who passed everything gets a short file saying so.
    Everything a student controls (names, messages) is HTML-escaped.
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    by_student: dict[str, list] = {}
    for grade in grades:
        by_student.setdefault(grade.student, []).append(grade)
    written = []
    for student, theirs in by_student.items():
        path = folder / f"{student}.html"
        policy = hints if isinstance(hints, str) else hints.get(student, "all")
        page = _student_html(student, theirs, (solutions or {}).get(student, {}), policy)
        path.write_text(page, encoding="utf-8")
        written.append(path)
    return written


def _main(argv):
    """``python -m tpskin.feedback DATA.npz OUT.png``: draw the picture of a record (the grader's)."""
    with np.load(argv[0], allow_pickle=False) as data:
        arrays = {k: data[k] for k in data.files}
    kind = str(arrays.pop("kind"))
    Path(argv[1]).write_bytes(picture(kind, **arrays))
    return 0


if __name__ == "__main__":
    sys.exit(_main(sys.argv[1:]))

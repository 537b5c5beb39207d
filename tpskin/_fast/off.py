"""The fast path of `tpskin.read_off`: the body of a regular OFF file parsed as a few numpy blocks.

Internal: `tpskin.off` parses the header and then calls `parse_body` once. For a regular file (one
vertex or face per line, numbers only, every face with the same number of colour components) it
returns the arrays at once; for anything else it returns ``None`` and `tpskin.off` reads the file
with its line-by-line loop, the reference, which also finds and names the line of any error. It
never raises on a bad file and never returns something the careful loop would not: the two are
compared on damaged files in ``tests/test_fast_off.py``.

How it works: the body is normalised to ``\\n`` line ends without comments, blank lines or
indentation (copying it only then); the positions of the newlines and of the first byte of every
token then prove that each line holds the expected number of tokens, and ``np.fromstring`` parses
the vertices as one float64 block and the faces as one int64 block.
"""

from __future__ import annotations

import re
import warnings
from dataclasses import dataclass

import numpy as np

__all__ = ["Body", "parse_body"]


@dataclass(frozen=True)
class Body:
    """The arrays of an OFF body, as both paths of `tpskin.read_off` hand them over.

    Attributes
    ----------
    vertex_values : ndarray, shape (n_vertices, k), float64
        Every number of every vertex line: ``x y z``, then the normal, colour and texture values
        that the keyword announces.
    vertex_colors_are_float : bool
        Whether a vertex colour component is written as a float (the colours are then float64).
    faces : ndarray, shape (n_faces, 3), int64
        The triangles (polygons split into fans ``(p0, p_i, p_i+1)``).
    polygons : list of ndarray or None
        Every face as written when some face is not a triangle, else None.
    face_to_polygon : ndarray, shape (n_faces,), int64, or None
        The polygon each triangle comes from (with ``polygons``).
    face_colors : ndarray, shape (n_polygons, 3 or 4), int64, or None
        The face colours (integers 0..255) when every face has one.
    """

    vertex_values: np.ndarray
    vertex_colors_are_float: bool
    faces: np.ndarray
    polygons: list | None = None
    face_to_polygon: np.ndarray | None = None
    face_colors: np.ndarray | None = None


_COMMENT = re.compile(rb"#[^\n]*")
_INDENT = re.compile(rb"(?m)^[ \t]+")
_BLANK_LINES = re.compile(rb"\n{2,}")
# marks a token by whether it is written as a float: '-1.5e3' -> '0010100' > 0, '255' -> '000' == 0
_FLOAT_MARKS = bytes.maketrans(b"0123456789+-.eE", b"000000000000111")


def parse_body(
    data: bytes,
    start: int,
    *,
    n_vertices: int,
    n_faces: int,
    vertex_sizes: tuple,
    color_column: int | None,
) -> Body | None:
    """The vertices and faces of a regular OFF body, or None when the careful loop must read it.

    Parameters
    ----------
    data : bytes
        The whole file (without a byte-order mark).
    start : int
        The byte offset of the body: the line after the counts.
    n_vertices, n_faces : int
        The counts the header declares.
    vertex_sizes : tuple of int
        The allowed numbers of values on a vertex line: ``(3,)`` for OFF; with vertex colours, the
        two sizes with ``r g b`` and with ``r g b a``.
    color_column : int or None
        The column of a vertex line where the colour starts (3, or 6 after a normal), None when
        the keyword announces no vertex colours.

    Returns
    -------
    Body or None
        None for anything irregular: comments are fine, but not a line count different from
        ``n_vertices + n_faces``, vertex lines of different lengths, faces of different colour
        lengths or float colours, a non-finite or non-numeric token, an index out of range, ...

    Examples
    --------
    >>> body = parse_body(b"OFF\\n3 1 0\\n0 0 0\\n1 0 0\\n0 1 0\\n3 0 1 2\\n", 10, n_vertices=3,
    ...                   n_faces=1, vertex_sizes=(3,), color_column=None)
    >>> body.faces.tolist(), body.vertex_values.shape
    ([[0, 1, 2]], (3, 3))
    >>> print(parse_body(b"OFF\\n3 1 0\\n0 0 0\\n1 0 0\\n0 1 0\\n3 0 1 3\\n", 10, n_vertices=3,
    ...                  n_faces=1, vertex_sizes=(3,), color_column=None))  # index 3: careful path
    None
    """
    normalised = _normalised(data, start)
    if normalised is None:
        return None
    data, start, buf, newlines = normalised
    size = len(data) - start
    if not size:
        if n_vertices == n_faces == 0:
            return Body(np.zeros((0, vertex_sizes[0])), False, np.zeros((0, 3), np.int64))
        return None
    if len(newlines) + (not data.endswith(b"\n")) != n_vertices + n_faces or n_vertices == 0:
        return None  # lines missing or extra; or faces without vertices, all out of range
    starts = _token_starts(buf)
    split = int(newlines[n_vertices - 1]) if n_vertices <= len(newlines) else size
    vertex_block = _vertex_block(
        data, start, split, starts, newlines, n_vertices, vertex_sizes, color_column
    )
    if vertex_block is None:
        return None
    values, vertex_float_color = vertex_block
    n_vertex_tokens = values.size
    if n_faces == 0:
        if len(starts) != n_vertex_tokens:
            return None
        return Body(values, vertex_float_color, np.zeros((0, 3), np.int64))
    face_block = _face_block(
        data, start, split, starts, newlines, n_vertices, n_faces, n_vertex_tokens
    )
    if face_block is None:
        return None
    faces, colors, polygons, face_to_polygon = face_block
    return Body(values, vertex_float_color, faces, polygons, face_to_polygon, colors)


def _normalised(data, start):
    """``(data, start, buf, newlines)`` with '\\n' line ends, no comments, no blank lines, or None.

    Then line i of the body is data line i, vertices first, then faces. The body is copied only
    when it must change. Byte positions count from the body's start.
    """
    if data.find(b"\r", start) >= 0 or data.find(b"#", start) >= 0:
        body = data[start:].replace(b"\r\n", b"\n").replace(b"\r", b"\n")
        data, start = _COMMENT.sub(b"", body), 0
    buf, newlines, regular = _line_ends(data, start)
    if not regular:
        data = _BLANK_LINES.sub(b"\n", _INDENT.sub(b"", data[start:])).lstrip(b"\n")
        start = 0
        buf, newlines, regular = _line_ends(data, start)
        if not regular:
            return None  # lines of control characters, say: let the careful path judge
    return data, start, buf, newlines


def _vertex_block(data, start, split, starts, newlines, n_vertices, vertex_sizes, color_column):
    """``(values (n_vertices, k), colours written as floats)``, or None; k read from line one."""
    size = len(data) - start
    k = len(data[start : start + (newlines[0] if len(newlines) else size)].split())
    n_vertex_tokens = n_vertices * k
    if k not in vertex_sizes or not _lines_hold(starts, newlines, 0, 0, n_vertices, k):
        return None
    values = _fromstring(data[start : start + split], np.float64)
    if values is None or values.size != n_vertex_tokens:
        return None
    values = values.reshape(n_vertices, k)
    if not np.isfinite(values).all():
        return None
    vertex_float_color = False
    if color_column is not None:
        n_colors = k - vertex_sizes[0] + 3
        marks = _fromstring(data[start : start + split].translate(_FLOAT_MARKS), np.int64)
        if marks is None or marks.size != n_vertex_tokens:
            return None
        written_as_float = marks.reshape(n_vertices, k)[:, color_column : color_column + n_colors]
        written_as_float = written_as_float > 0
        vertex_float_color = bool(written_as_float.any())
        colors = values[:, color_column : color_column + n_colors]
        if np.any(~written_as_float & ((colors < 0) | (colors > 255))):
            return None  # integer components must be in 0..255, as the careful path says
    return values, vertex_float_color


def _face_block(data, start, split, starts, newlines, n_vertices, n_faces, n_vertex_tokens):
    """``(faces, colours or None, polygons, face_to_polygon)`` of the face lines, or None.

    Integers only (float colours go the careful way). Triangles, the common case, have the same
    number of tokens on every line and parse as one block [3, a, b, c, colour...].
    """
    size = len(data) - start
    tokens = _fromstring(data[start + split + 1 :], np.int64)
    if tokens is None or tokens.size != len(starts) - n_vertex_tokens:
        return None
    end = start + (newlines[n_vertices] if n_faces > 1 else size)
    k = len(data[start + split + 1 : end].split())
    if (
        tokens[0] == 3
        and tokens.size == n_faces * k
        and _lines_hold(starts, newlines, n_vertex_tokens, n_vertices, n_faces, k)
    ):
        rows = tokens.reshape(n_faces, k)
        sizes = rows[:, 0]
        if np.any(sizes != 3) or k - 4 not in (0, 3, 4):
            return None
        faces, colors = rows[:, 1:4], rows[:, 4:]
        polygons = face_to_polygon = None
        indices = faces
    else:  # polygons: line j is tokens first[j]:first[j + 1]
        line_starts = newlines[n_vertices - 1 : n_vertices + n_faces - 1] + 1
        first = np.searchsorted(starts, line_starts) - n_vertex_tokens
        if first[0] != 0:
            return None
        sizes = tokens[first]
        n_face_colors = np.diff(np.append(first, tokens.size)) - 1 - sizes
        c = int(n_face_colors[0])
        if c not in (0, 3, 4) or np.any(n_face_colors != c) or np.any(sizes < 3):
            return None
        keep = np.ones(tokens.size, dtype=bool)
        keep[first] = False
        color_at = (np.append(first[1:], tokens.size) - c)[:, None] + np.arange(c)
        keep[color_at] = False
        indices = tokens[keep]
        colors = tokens[color_at]
        faces, face_to_polygon = fan_triangulate(indices, sizes)
        polygons = np.split(indices, np.cumsum(sizes)[:-1])
    if indices.view(np.uint64).max() >= n_vertices:  # negative indices wrap to huge ones
        return None
    if colors.shape[1] == 0:
        colors = None
    elif not np.all((colors >= 0) & (colors <= 255)):
        return None
    return faces, colors, polygons, face_to_polygon


def fan_triangulate(flat, sizes):
    """Vectorised fan triangulation of polygons stored end to end in ``flat``, of sizes ``sizes``.

    Polygon ``(p0, ..., p_{k-1})`` gives the triangles ``(p0, p_i, p_{i+1})``, ``i = 1 .. k-2``
    (the loop of the careful path in `tpskin.off`). Returns the triangles and the polygon of each.

    Examples
    --------
    >>> triangles, polygon = fan_triangulate(np.array([0, 1, 2, 3, 7, 8, 9]), np.array([4, 3]))
    >>> triangles.tolist(), polygon.tolist()
    ([[0, 1, 2], [0, 2, 3], [7, 8, 9]], [0, 0, 1])
    """
    starts = np.cumsum(sizes) - sizes
    n_triangles = sizes - 2
    polygon = np.repeat(np.arange(len(sizes)), n_triangles)
    first = starts[polygon]
    i = np.arange(len(polygon)) - (np.cumsum(n_triangles) - n_triangles)[polygon] + 1
    return np.stack([flat[first], flat[first + i], flat[first + i + 1]], axis=1), polygon


def _fromstring(text: bytes, dtype):
    """``np.fromstring(text, sep=" ")``, or None when some token is not a number of that dtype.

    (Never with ``count``: numpy 2.4 then pads a short text with uninitialised memory, silently.)
    """
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # older numpy warns (DeprecationWarning) where 2.x raises
        try:
            return np.fromstring(text, dtype=dtype, sep=" ")
        except (ValueError, DeprecationWarning):
            return None


def _lines_hold(starts, newlines, first_token, first_line, n_lines, k) -> bool:
    """Whether the ``n_lines`` data lines from ``first_line`` on hold ``k`` tokens each, the
    first of them being token ``first_token``.

    Line ``first_line + i`` starts with token ``t = first_token + i * k`` when the newline that
    ends the line before it lies between the starts of tokens ``t - 1`` and ``t``; and the last
    line ends before token ``first_token + n_lines * k``, if there is one.
    """
    i0 = 1 if first_line == 0 else 0
    stop = first_token + n_lines * k
    if len(starts) < stop:
        return False
    newline = newlines[first_line + i0 - 1 : first_line + n_lines - 1]
    first = starts[first_token + i0 * k : stop : k]
    previous = starts[first_token + i0 * k - 1 : stop - 1 : k]
    if not len(first) == len(previous) == len(newline) == n_lines - i0:
        return False
    last = first_line + n_lines - 1  # the index of the newline that ends the block, if any
    if len(starts) > stop and (last >= len(newlines) or starts[stop] < newlines[last]):
        return False
    return bool(np.all(previous < newline) and np.all(first > newline))


def _line_ends(data: bytes, start: int):
    """The bytes from ``start`` on as an array (no copy), the positions of their newlines, and
    whether no line is blank or starts with whitespace."""
    buf = np.frombuffer(data, dtype=np.uint8)[start:]
    newlines = np.flatnonzero(buf == ord("\n"))
    after = buf[newlines[:-1] + 1 if data.endswith(b"\n") else newlines + 1]
    regular = not (len(buf) and buf[0] <= ord(" ")) and not np.any(after <= ord(" "))
    return buf, newlines, regular


def _token_starts(buf):
    """The positions of the first bytes of the tokens: non-space bytes after a space, or first."""
    in_token = buf > ord(" ")
    token_start = np.empty_like(in_token)
    token_start[0] = in_token[0]
    np.greater(in_token[1:], in_token[:-1], out=token_start[1:])  # True after False
    return np.flatnonzero(token_start)

"""The OFF file format: the lecture's mesh files, read strictly and written exactly.

An OFF file (Geomview's *Object File Format*) is plain text: a header keyword, the counts, one
vertex per line, then one face per line, each face given as its number of vertices followed by
their indices (counted from 0)::

    OFF              # comments run from '#' to the end of the line
    8 6 12           # n_vertices n_faces n_edges (the edge count is informative only)
    0 0 0            # vertex 0: x y z
    ...
    4 0 1 4 2        # face 0: a quad on vertices 0, 1, 4, 2
    ...

Variants add data after ``x y z``, announced by prefixes of the keyword, in this order on the
line: ``N`` a normal ``nx ny nz``, ``C`` a colour ``r g b [a]``, ``ST`` texture coordinates
``s t`` (``NOFF``, ``COFF``, ``CNOFF``, ``STOFF``, ...). A face may end with a colour, each face
its own: nothing, ``r g b``, ``r g b a`` or one colormap index. Colours are integers 0-255 or
floats (usually 0-1); tpskin keeps them as written: int64 when every component of the block
(vertex or face colours) is written as an integer, float64 otherwise.

`read_off` rejects with an `OFFError` naming the file, the line and what it expected, rather than
returning a silently wrong mesh. `write_off` writes every float with Python's shortest round-trip
``repr``, so that writing then reading gives back bit-identical arrays.

See ``docs/conventions.md`` for the array conventions.
"""

from __future__ import annotations

import math
import os
import re
import warnings
from dataclasses import dataclass
from itertools import repeat
from pathlib import Path

import numpy as np

from . import _fast
from ._fast import off as _fast_off
from ._geometry import polygon_edge_count
from ._validate import as_array, as_faces, as_points
from .mesh import Mesh

__all__ = ["OFFError", "OFFWarning", "read_off", "read_off_text", "write_off", "format_off"]


class OFFError(ValueError):
    """A malformed OFF file.

    The message reads ``<file>, line <n>: <what was expected, what was found>``.

    Attributes
    ----------
    path : str
        The file name as given (``"<text>"`` for `read_off_text`).
    line : int or None
        The 1-based line number of the problem (``None`` when it concerns the whole file).
    reason : str
        The message without the location.
    """

    def __init__(self, path, line, reason):
        self.path = str(path)
        self.line = line
        self.reason = reason
        where = self.path if line is None else f"{self.path}, line {line}"
        super().__init__(f"{where}: {reason}")

    def __reduce__(self):
        return (type(self), (self.path, self.line, self.reason))


class OFFWarning(UserWarning):
    """An OFF file that the format allows but that is probably not what its author meant.

    Today: data after the faces the counts declare, which `read_off` ignores (reading the mesh as
    declared) unless ``strict=True``, which raises `OFFError` instead. The message reads
    ``<file>, line <n>: <what was found, what was done>``; the attributes are those of `OFFError`.
    """

    def __init__(self, path, line, reason):
        self.path = str(path)
        self.line = line
        self.reason = reason
        super().__init__(f"{self.path}, line {line}: {reason}")

    def __reduce__(self):
        return (type(self), (self.path, self.line, self.reason))


# ------------------------------------------------------------------------------------------------
# Reading


def read_off(path, *, strict=False, kernels=None, fast=None) -> Mesh:
    """Read an OFF, COFF, NOFF, STOFF, ... file into a `Mesh`.

    Parameters
    ----------
    path : str or os.PathLike
        The file to read (ASCII OFF; UTF-8 comments and a byte-order mark are fine).
    strict : bool
        Raise `OFFError` on data after the faces the counts declare. By default such lines are
        ignored with an `OFFWarning` (the mesh is read as declared, as Geomview and CGAL do).
    kernels : {"auto", "numpy", "numba"}, optional
        The one switch of the fast paths (see `tpskin._fast`; by default the ``TPSKIN_KERNELS``
        environment variable, else ``"auto"``): ``"auto"`` or ``"numba"`` let the vectorised
        reader (``tpskin/_fast/off.py``, numpy, nothing to compile) take over for regular files;
        with ``"numpy"`` every file goes through the line-by-line loop, the reference: the same
        mesh and the same errors, several times slower on large files.
    fast : bool, optional
        Deprecated (``DeprecationWarning``): ``True`` is ``kernels="auto"``, ``False`` is
        ``kernels="numpy"``.

    Returns
    -------
    Mesh
        ``vertices`` (n_vertices, 3) float64 and ``faces`` (n_faces, 3) int64, where polygons
        with more than three vertices are split into a fan of triangles ``(p0, p_i, p_i+1)``,
        which keeps their orientation. When the file has such polygons, ``polygons`` holds every
        face as written (a list of int64 arrays, one per face of the file) and
        ``extras["face_to_polygon"]`` the polygon each triangle comes from; otherwise
        ``polygons`` is ``None``. Also filled when the file has them: ``vertex_colors``
        (n_vertices, 3 or 4), ``face_colors`` (n_polygons, 3 or 4, see Notes),
        ``extras["normals"]`` (n_vertices, 3), ``extras["texture_coords"]`` (n_vertices, 2).
        ``extras["keyword"]`` is the header keyword and ``extras["n_edges"]`` the edge count the
        file declares (not checked; ``None`` when absent).

    Raises
    ------
    OFFError
        For anything but a well-formed ASCII OFF file: no or unknown header, binary OFF, counts
        that do not match the file (missing lines; extra lines with ``strict=True``) or that the
        file is too small to hold, a line with the wrong number of values, a token that is not a
        number, NaN or infinite values, faces of fewer than 3 vertices, vertex indices out of
        range, a colour of 2 or more than 4 numbers. The message names the file and the line.
    OSError
        When the file cannot be read.

    Warns
    -----
    OFFWarning
        When data follows the declared faces (not with ``strict=True``, which raises instead).

    See Also
    --------
    read_off_text : the same from a string.
    write_off : the inverse.

    Notes
    -----
    What is accepted: comments (``#`` to the end of the line) and blank lines anywhere, CRLF or
    CR line ends, tabs, the counts on the header line (``OFF 8 6 12``, also ModelNet's
    ``OFF8 6 12``), a missing or wrong edge count, scientific notation, a UTF-8 byte-order mark,
    lines after the declared faces (ignored, with an `OFFWarning`). Each vertex and each face
    must sit on one line, all vertices having the same number of values. Not supported: ``4OFF``,
    ``nOFF`` and ``OFF BINARY``.

    Face colours, as Geomview's OFF specification has them: after its ``k`` indices a face may
    have nothing, ``r g b``, ``r g b a`` (integers 0-255 or floats 0-1) or one integer, an index
    into a colormap, each face its own. When every face has ``r g b``, or every face
    ``r g b a``, ``face_colors`` is that (n_polygons, 3 or 4) array. When faces differ,
    ``extras["face_color_sizes"]`` (n_polygons,) int64 says how many numbers each face has
    (0, 1, 3 or 4); ``face_colors`` (n_polygons, 3, or 4 if some face has an alpha) then has a
    row of zeros for the faces without ``r g b`` (check the sizes before using a row) and an
    opaque alpha (255 if ``face_colors`` is int64, 1.0 if float64) for those without ``a``; and
    ``extras["face_colormap_index"]`` (n_polygons,) int64 holds the colormap indices, -1 for the
    faces without one (the colormap itself is the viewer's: tpskin does not make one up). Since
    one number after the indices is a colormap index, ``3 0 1 4 2`` reads as the triangle
    (0, 1, 4) of colour 2: the format cannot tell it from a quad declared as a triangle.

    The lecture reads OFF with a loop of ``fscanf`` calls (after the header and the counts)::

        while(k_vertex<N_vertex)
        {
            fscanf(fid,"%f %f %f",X,X+1,X+2);
            add_vertex(X[0],X[1],X[2]);
            k_vertex++;
        }
        for(k_poly=0;k_poly<N_poly;k_poly++)
        {
            fscanf(fid,"%d",&size_poly);
            std::vector v_poly;
            for(k=0;k<size_poly;k++)
            {
                fscanf(fid,"%d",&temp);
                v_poly.push_back(temp);
            }
            add_polygon(v_poly);
        }

    That loop reads a stream of numbers and ignores lines: a comment, or a colour after a face,
    shifts every following number into the wrong slot, and unchecked return values turn a truncated
    file into garbage. This reader checks every line, and says which one is wrong. It is a plain
    line-by-line loop (``_parse_body_careful`` below), the reference; for a regular file a
    vectorised reader (``tpskin/_fast/off.py``: numpy parses the file's bytes in a few blocks,
    with counts that prove the line structure) takes over and gives the identical mesh, and for
    anything else it hands the file back to the loop, which finds the line of any error.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> folder = tempfile.TemporaryDirectory()
    >>> path = pathlib.Path(folder.name) / "tet.off"
    >>> _ = path.write_text("OFF\\n4 4 6\\n0 0 0\\n1 0 0\\n0 1 0\\n0 0 1\\n"
    ...                     "3 0 1 3\\n3 0 3 2\\n3 0 2 1\\n3 1 2 3\\n")
    >>> tet = read_off(path)
    >>> tet
    Mesh(4 vertices, 4 triangles)
    >>> tet.faces[3].tolist()
    [1, 2, 3]
    >>> folder.cleanup()
    """
    kernels = _reader_kernels(kernels, fast, "read_off")
    return _parse(Path(path).read_bytes(), os.fspath(path), strict=strict, kernels=kernels)


def read_off_text(text, *, name="<text>", strict=False, kernels=None, fast=None) -> Mesh:
    """Parse the contents of an OFF file given as a string (or bytes).

    Parameters
    ----------
    text : str or bytes
        The whole file.
    name : str
        What error messages call the file.

    Returns
    -------
    Mesh
        As for `read_off`.

    strict, kernels, fast
        As for `read_off`.

    Raises
    ------
    OFFError
        As for `read_off`.

    Warns
    -----
    OFFWarning
        As for `read_off`.

    Examples
    --------
    The lecture's cube: six quads, so twelve triangles, and Euler's V - E + F = 2.

    >>> cube = read_off_text('''OFF
    ... 8 6 12
    ... 0 0 0
    ... 1 0 0
    ... 0 1 0
    ... 0 0 1
    ... 1 1 0
    ... 1 0 1
    ... 0 1 1
    ... 1 1 1
    ... 4 0 1 4 2
    ... 4 1 5 7 4
    ... 4 3 6 7 5
    ... 4 2 6 3 0
    ... 4 2 4 7 6
    ... 4 0 3 5 1
    ... ''', name="cube.off")
    >>> cube
    Mesh(8 vertices, 12 triangles, 6 polygons)
    >>> cube.polygons[0].tolist(), cube.faces[:2].tolist()
    ([0, 1, 4, 2], [[0, 1, 4], [0, 4, 2]])
    >>> cube.n_vertices - cube.extras["n_edges"] + len(cube.polygons)
    2
    >>> read_off_text("OFF\\n3 1 0\\n0 0 0\\n1 0\\n", name="bad.off")
    Traceback (most recent call last):
    ...
    tpskin.off.OFFError: bad.off, line 4: expected 3 vertex coordinates, got 2 ('1 0')

    One number after a face's indices is a colormap index (Geomview); a line after the declared
    faces is ignored with an `OFFWarning`, or refused with ``strict=True``:

    >>> tri = read_off_text("OFF\\n3 1 0\\n0 0 0\\n1 0 0\\n0 1 0\\n3 0 1 2 7\\n")
    >>> tri.face_colors is None, tri.extras["face_colormap_index"].tolist()
    (True, [7])
    >>> read_off_text("OFF\\n3 1 0\\n0 0 0\\n1 0 0\\n0 1 0\\n3 0 1 2\\n3 0 2 1\\n", name="cgal.off",
    ...               strict=True)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    tpskin.off.OFFError: cgal.off, line 7: unexpected data after the last of the 1 faces ...
    """
    if isinstance(text, str):
        text = text.encode("utf-8")
    elif not isinstance(text, bytes | bytearray | memoryview):
        raise TypeError(f"text must be str or bytes, got {type(text).__name__}")
    kernels = _reader_kernels(kernels, fast, "read_off_text")
    return _parse(bytes(text), str(name), strict=strict, kernels=kernels)


def _reader_kernels(kernels, fast, function):
    """``kernels``, or the deprecated ``fast=`` as its value (with a ``DeprecationWarning``)."""
    if fast is None:
        return kernels
    if kernels is not None:
        raise TypeError(f"{function}() takes kernels= or the deprecated fast=, not both")
    warnings.warn(
        f"{function}(fast=...) is deprecated: use kernels='auto' (fast=True) or "
        "kernels='numpy' (fast=False)",
        DeprecationWarning,
        stacklevel=3,
    )
    return "auto" if fast else "numpy"


@dataclass(frozen=True)
class _Header:
    """What the header says; ``body_start``/``body_line`` locate the line after the counts."""

    keyword: str
    normals: bool
    colors: bool
    texture: bool
    n_vertices: int
    n_faces: int
    n_edges: int | None
    counts_line: int
    body_start: int
    body_line: int

    @property
    def vertex_sizes(self) -> tuple:
        """The allowed numbers of values on a vertex line."""
        base = 3 + 3 * self.normals + 2 * self.texture
        return (base + 3, base + 4) if self.colors else (base,)

    @property
    def vertex_color_column(self):
        """Where the colour starts on a vertex line (after ``x y z [nx ny nz]``), None if none."""
        return 3 + 3 * self.normals if self.colors else None

    def n_vertex_colors(self, k: int) -> int:
        return k - 3 - 3 * self.normals - 2 * self.texture if self.colors else 0

    def layout(self, k=None) -> str:
        """Names of the values on a vertex line, e.g. ``x y z nx ny nz r g b [a]``."""
        names = ["x", "y", "z"]
        if self.normals:
            names += ["nx", "ny", "nz"]
        if self.colors:
            rgba = ["r", "g", "b", "a"]
            names += rgba[:3] + ["[a]"] if k is None else rgba[: self.n_vertex_colors(k)]
        if self.texture:
            names += ["s", "t"]
        return " ".join(names)


_BOM = b"\xef\xbb\xbf"
_LINE_END = re.compile(rb"\r\n|\r|\n")  # the line ends of bytes.splitlines
_KEYWORD = re.compile(rb"([A-Za-z0-9]*?)OFF(\d*)")
_UINT = re.compile(rb"\+?\d+")
_INT = re.compile(rb"[+-]?\d+")
_FLOAT = re.compile(rb"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")
_NON_FINITE = {b"nan", b"inf", b"infinity"}


def _tokens(line: bytes) -> list:
    return line.split(b"#", 1)[0].split()


def _show(line: bytes, limit: int = 60) -> str:
    """The data part of a line, for an error message."""
    text = line.split(b"#", 1)[0].strip().decode("utf-8", "backslashreplace")
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _lines(data: bytes, start: int = 0, line: int = 1):
    """Yield ``(line_number, content, offset_of_next_line)`` from byte offset ``start``."""
    pos = start
    while pos < len(data):
        end = _LINE_END.search(data, pos)
        stop, nxt = (end.start(), end.end()) if end else (len(data), len(data))
        yield line, data[pos:stop], nxt
        pos = nxt
        line += 1


def _read_header(data: bytes, name: str) -> _Header:
    """Parse the keyword line and the counts, checking that the file is big enough to hold them."""
    lines = _lines(data)
    first = _next_data_line(lines)
    if first is None:
        what = "is empty" if not data.strip() else "has only comments"
        last = max(1, len(data.splitlines()))
        raise OFFError(
            name, last, f"the file {what}: expected an OFF header ('OFF' and the counts)"
        )
    line, content, tokens, offset = first

    keyword = _KEYWORD.fullmatch(tokens[0])
    flags = _keyword_flags(keyword[1]) if keyword else None
    if flags is None:
        if _FLOAT.fullmatch(tokens[0]):
            reason = f"expected the header keyword 'OFF' before the counts, got {_show(content)!r}"
        else:
            reason = (
                "expected an OFF header ('OFF', 'COFF', 'NOFF', 'CNOFF', 'STOFF', ...), "
                f"got {tokens[0].decode('utf-8', 'backslashreplace')!r}"
            )
        raise OFFError(name, line, reason)
    if b"4" in flags or b"n" in flags:
        raise OFFError(
            name,
            line,
            f"{tokens[0].decode()!r} files have 4 or n coordinates per vertex: tpskin reads "
            "3-D meshes",
        )
    rest = ([keyword[2]] if keyword[2] else []) + tokens[1:]
    if rest and rest[0].upper() == b"BINARY":
        raise OFFError(
            name,
            line,
            "binary OFF is not supported: convert it to ASCII OFF (MeshLab, trimesh, ...)",
        )

    counts_line, counts_content = line, content
    if not rest:
        counts = _next_data_line(lines)
        if counts is None:
            raise OFFError(
                name,
                max(line, len(data.splitlines())),
                "the file ends after the header: expected the counts 'n_vertices n_faces n_edges'",
            )
        counts_line, counts_content, rest, offset = counts
    if not 2 <= len(rest) <= 3 or not all(_UINT.fullmatch(t) for t in rest):
        raise OFFError(
            name,
            counts_line,
            "expected the counts 'n_vertices n_faces n_edges' (non-negative integers), "
            f"got {_show(counts_content)!r}",
        )
    n_vertices, n_faces = int(rest[0]), int(rest[1])
    header = _Header(
        keyword=tokens[0][: len(tokens[0]) - len(keyword[2])].decode(),
        normals=b"N" in flags,
        colors=b"C" in flags,
        texture=b"ST" in flags,
        n_vertices=n_vertices,
        n_faces=n_faces,
        n_edges=int(rest[2]) if len(rest) == 3 else None,
        counts_line=counts_line,
        body_start=offset,
        body_line=counts_line + 1,
    )
    # Each of the n_vertices + n_faces lines needs at least one character and a line end: a damaged
    # count (10**12 vertices in a 1 kB file) fails here at once, before anything is allocated.
    needed = 2 * (n_vertices + n_faces) - 1
    available = len(data) - offset
    if n_vertices + n_faces and needed > available:
        raise OFFError(
            name,
            counts_line,
            f"the counts declare {n_vertices} vertices and {n_faces} faces, one line each, which "
            f"need at least {needed} bytes, but only {available} bytes follow: the file is "
            "truncated or the counts are wrong",
        )
    return header


def _next_data_line(lines):
    """The next ``(line, content, tokens, offset_after)`` with data in it, or None at the end."""
    for line, content, offset in lines:
        tokens = _tokens(content)
        if tokens:
            return line, content, tokens, offset
    return None


def _keyword_flags(prefix: bytes):
    """The prefixes in ``prefix`` (``b"CN"`` -> ``{b"C", b"N"}``), None if it is not valid."""
    flags, i = set(), 0
    while i < len(prefix):
        for p in (b"ST", b"C", b"N", b"4", b"n"):
            if prefix.startswith(p, i) and p not in flags:
                flags.add(p)
                i += len(p)
                break
        else:
            return None
    return flags


def _parse(data: bytes, name: str, *, strict: bool, kernels) -> Mesh:
    """Parse a whole file: the header, then the body by the fast path if it can, else carefully."""
    data = data.removeprefix(_BOM)
    header = _read_header(data, name)
    if _fast.fast_path_allowed(kernels):  # the one place where it takes over (_fast/off.py)
        body = _fast_off.parse_body(
            data,
            header.body_start,
            n_vertices=header.n_vertices,
            n_faces=header.n_faces,
            vertex_sizes=header.vertex_sizes,
            color_column=header.vertex_color_column,
        )
        if body is not None:
            return _assemble(
                header,
                vertex_values=body.vertex_values,
                vertex_colors_are_float=body.vertex_colors_are_float,
                faces=body.faces,
                polygons=body.polygons,
                face_to_polygon=body.face_to_polygon,
                face_colors=body.face_colors,
            )
    return _parse_body_careful(data, header, name, strict=strict)


# ------------------------------------------------------------------------------------------------
# The careful path: one line at a time, the reference that the fast path must agree with.


def _parse_body_careful(data: bytes, h: _Header, name: str, *, strict: bool) -> Mesh:
    """Read vertices and faces line by line, raising `OFFError` at the first line that is wrong."""
    n_vertices, n_faces = h.n_vertices, h.n_faces
    rows, first_vertex_line, k = [], None, None
    vertex_colors_are_float = False
    polygons, faces, face_to_polygon = [], [], []
    face_colors = []  # per face: (the colour's numbers, whether written as floats); () if none
    extra_line, extra_content, n_extra_lines = None, b"", 0  # data after the last face
    line = h.body_line - 1
    for line, content in enumerate(data[h.body_start :].splitlines(), start=h.body_line):
        tokens = _tokens(content)
        if not tokens:
            continue
        if len(rows) < n_vertices:
            if k is None and len(tokens) in h.vertex_sizes:
                k, first_vertex_line = len(tokens), line
                names = [_VALUE_NAMES.get(n, "") + n for n in h.layout(k).split()]
                first_color, n_vertex_colors = h.vertex_color_column, h.n_vertex_colors(k)
            if len(tokens) != k:
                raise OFFError(
                    name, line, _vertex_count_reason(h, tokens, content, k, first_vertex_line)
                )
            rows.append(_floats(tokens, names, name, line, content))
            if n_vertex_colors:
                colors = tokens[first_color : first_color + n_vertex_colors]
                vertex_colors_are_float |= _check_colors(colors, name, line, content)
        elif len(polygons) < n_faces:
            size, indices, color = _face_tokens(tokens, content, h, name, line)
            face_colors.append(_face_color(color, size, name, line, content) if color else _NONE)
            # the fan (p0, p_i, p_i+1): a quad (a, b, c, d) gives (a, b, c) and (a, c, d)
            for i in range(1, size - 1):
                faces.append([indices[0], indices[i], indices[i + 1]])
                face_to_polygon.append(len(polygons))
            polygons.append(indices)
        else:
            if strict:
                raise OFFError(
                    name,
                    line,
                    f"unexpected data after the last of the {n_faces} faces declared on line "
                    f"{h.counts_line} ({_show(content)!r}): the counts must match the file "
                    "(strict=True)",
                )
            if extra_line is None:
                extra_line, extra_content = line, content
            n_extra_lines += 1
    _check_body_end(
        h, name, line, len(rows), len(polygons), extra_line, extra_content, n_extra_lines
    )
    values = np.array(rows, dtype=np.float64).reshape(n_vertices, k or h.vertex_sizes[0])
    all_triangles = all(len(p) == 3 for p in polygons)
    colors, color_sizes, colormap_index = _face_color_arrays(face_colors)
    return _assemble(
        h,
        vertex_values=values,
        vertex_colors_are_float=vertex_colors_are_float,
        faces=np.array(faces, dtype=np.int64).reshape(-1, 3),
        polygons=None if all_triangles else [np.array(p, dtype=np.int64) for p in polygons],
        face_to_polygon=None if all_triangles else np.array(face_to_polygon, dtype=np.int64),
        face_colors=colors,
        face_color_sizes=color_sizes,
        colormap_index=colormap_index,
    )


def _check_body_end(h, name, line, n_rows, n_polygons, extra_line, extra_content, n_extra_lines):
    """Raise if the body ended before the declared counts; warn once about data after the last face."""
    for n_read, n_declared, what in (
        (n_rows, h.n_vertices, "vertices"),
        (n_polygons, h.n_faces, "faces"),
    ):
        if n_read < n_declared:
            raise OFFError(
                name,
                line,
                f"the file ends after {n_read} of the {n_declared} {what} declared on line "
                f"{h.counts_line}",
            )
    if extra_line is not None:
        lines = "1 line" if n_extra_lines == 1 else f"{n_extra_lines} lines"
        reason = (
            f"{lines} of data after the last of the {h.n_faces} faces declared on line "
            f"{h.counts_line}, from this one on ({_show(extra_content)!r}), ignored: the mesh is "
            "read as declared (strict=True makes this an error)"
        )
        warnings.warn(OFFWarning(name, extra_line, reason), stacklevel=5)


_NONE = ((), False)  # a face without a colour


def _face_color(tokens, size, name, line, content) -> tuple:
    """The colour after a face's indices: ``(numbers, written_as_float)``, ``((), False)`` if none.

    One number is a colormap index (a non-negative integer); three or four are ``r g b [a]``.
    """
    if len(tokens) == 1:
        if not _INT.fullmatch(tokens[0]) or int(tokens[0]) < 0:
            raise OFFError(
                name,
                line,
                f"one number after the face's {size} indices is a colormap index, a non-negative "
                f"integer; got {tokens[0].decode('utf-8', 'backslashreplace')!r} "
                f"({_show(content)!r})",
            )
        return (int(tokens[0]),), False
    is_float = _check_colors(tokens, name, line, content)
    return tuple(float(t) for t in tokens), is_float


def _face_color_arrays(face_colors):
    """``(face_colors, face_color_sizes, colormap_index)`` for `Mesh` from `_face_color` results.

    When every face has ``r g b`` or every face ``r g b a`` (or no face a colour), the colours are
    one (n_polygons, 3 or 4) array (or None) and the other two are None. Otherwise the sizes say
    what each face has (0, 1, 3 or 4 numbers), colour rows are zero where a face has no ``r g b``
    and get an opaque alpha (255 in an int64 block, 1.0 in a float64 one) where it has no ``a``,
    and ``colormap_index`` is -1 where a face has no index (None if no face has one).
    """
    if all(color is _NONE for color in face_colors):
        return None, None, None
    sizes = np.array([len(numbers) for numbers, _ in face_colors], dtype=np.int64)
    is_float = any(written_as_float for _, written_as_float in face_colors)
    dtype = np.float64 if is_float else np.int64
    if sizes[0] in (3, 4) and np.all(sizes == sizes[0]):
        return np.array([numbers for numbers, _ in face_colors], dtype=dtype), None, None
    colormap_index = None
    if np.any(sizes == 1):
        colormap_index = np.array(
            [numbers[0] if len(numbers) == 1 else -1 for numbers, _ in face_colors],
            dtype=np.int64,
        )
    if not np.any(sizes >= 3):
        return None, sizes, colormap_index
    width = 4 if np.any(sizes == 4) else 3
    colors = np.zeros((len(sizes), width), dtype=np.float64)
    opaque = 1.0 if is_float else 255
    for i, (numbers, _) in enumerate(face_colors):
        if len(numbers) >= 3:
            colors[i, : len(numbers)] = numbers
            if len(numbers) < width:
                colors[i, 3] = opaque
    return colors.astype(dtype), sizes, colormap_index


def _vertex_count_reason(h: _Header, tokens, content, k, first_line) -> str:
    got = f"got {len(tokens)} ({_show(content)!r})"
    if _INT.fullmatch(tokens[0]) and int(tokens[0]) == len(tokens) - 1 >= 3:
        got += f"; a face? line {h.counts_line} declares {h.n_vertices} vertices"
    elif h.vertex_sizes == (3,) and len(tokens) in (6, 7):
        got += "; colours? the header would then say COFF"
    if h.vertex_sizes == (3,):
        return f"expected 3 vertex coordinates, {got}"
    if k is None:
        sizes = " or ".join(str(s) for s in h.vertex_sizes)
        return f"expected {sizes} numbers per vertex ({h.layout()}) in a {h.keyword} file, {got}"
    return f"expected {k} numbers per vertex ({h.layout(k)}) as on line {first_line}, {got}"


_VALUE_NAMES = {"x": "coordinate ", "y": "coordinate ", "z": "coordinate "}
_VALUE_NAMES.update(dict.fromkeys(["nx", "ny", "nz"], "normal component "))
_VALUE_NAMES.update(dict.fromkeys(["r", "g", "b", "a"], "colour component "))
_VALUE_NAMES.update(dict.fromkeys(["s", "t"], "texture coordinate "))


def _floats(tokens, names, name, line, content) -> list:
    """The tokens as floats, or `OFFError` about the first that is not a finite number."""
    if all(map(_FLOAT.fullmatch, tokens)):
        values = list(map(float, tokens))
        if all(map(math.isfinite, values)):
            return values
    return [_float(t, what, name, line, content) for t, what in zip(tokens, names, strict=True)]


def _float(token: bytes, what: str, name: str, line: int, content: bytes) -> float:
    """``float(token)`` for a decimal number that is finite as a float64; `OFFError` otherwise."""
    shown = token.decode("utf-8", "backslashreplace")
    if _FLOAT.fullmatch(token):
        value = float(token)
        if math.isfinite(value):
            return value
        raise OFFError(
            name,
            line,
            f"{what} must be finite, got {shown!r}, which overflows float64 ({_show(content)!r})",
        )
    if token.lower().lstrip(b"+-") in _NON_FINITE:
        raise OFFError(name, line, f"{what} must be finite, got {shown!r} ({_show(content)!r})")
    raise OFFError(name, line, f"expected a number for {what}, got {shown!r} ({_show(content)!r})")


def _check_colors(tokens, name, line, content) -> bool:
    """Check colour components; True when one is written as a float (the block is then float)."""
    is_float = False
    for t in tokens:
        value = _float(t, "a colour component", name, line, content)
        if _INT.fullmatch(t):
            if not 0 <= value <= 255:
                raise OFFError(
                    name,
                    line,
                    f"integer colour components must be in 0..255, got {t.decode()} "
                    f"({_show(content)!r})",
                )
        else:
            is_float = True
    return is_float


def _face_tokens(tokens, content, h: _Header, name: str, line: int):
    """Split a face line into its size, its vertex indices and the tokens of its colour."""
    n_vertices = h.n_vertices
    hint = ""
    if len(tokens) in h.vertex_sizes and all(map(_FLOAT.fullmatch, tokens)):
        hint = f"; a vertex? line {h.counts_line} declares {n_vertices} vertices"
    if not _INT.fullmatch(tokens[0]):
        raise OFFError(
            name,
            line,
            f"expected a face: its number of vertices (an integer >= 3), then its vertex indices, "
            f"got {_show(content)!r}{hint}",
        )
    size = int(tokens[0])
    if size < 3:
        raise OFFError(
            name, line, f"a face needs at least 3 vertices, got {size} ({_show(content)!r}){hint}"
        )
    n_after = len(tokens) - 1
    if n_after < size:
        raise OFFError(
            name,
            line,
            f"the face declares {size} vertices but lists {n_after} indices ({_show(content)!r})",
        )
    if n_after - size not in (0, 1, 3, 4):
        raise OFFError(
            name,
            line,
            f"the face declares {size} vertices but {n_after} numbers follow ({_show(content)!r}); "
            f"expected {size} indices, optionally followed by a colour: one colormap index, "
            "r g b or r g b a",
        )
    written = tokens[1 : 1 + size]
    if all(map(_INT.fullmatch, written)):
        indices = list(map(int, written))
        if 0 <= min(indices) and max(indices) < n_vertices:
            return size, indices, tokens[1 + size :]
    indices = []
    for t in written:  # find the first bad index and say what is wrong with it
        if not _INT.fullmatch(t):
            raise OFFError(
                name,
                line,
                "expected integer vertex indices, "
                f"got {t.decode('utf-8', 'backslashreplace')!r} ({_show(content)!r})",
            )
        index = int(t)
        if index < 0:
            raise OFFError(
                name,
                line,
                f"negative vertex index {index} ({_show(content)!r}): OFF indices count from 0",
            )
        if index >= n_vertices:
            raise OFFError(
                name,
                line,
                f"vertex index {index} is out of range: line {h.counts_line} declares "
                f"{n_vertices} vertices, numbered 0 to {n_vertices - 1} ({_show(content)!r})",
            )
        indices.append(index)
    return size, indices, tokens[1 + size :]


def _assemble(
    h: _Header,
    *,
    vertex_values,
    vertex_colors_are_float,
    faces,
    polygons=None,
    face_to_polygon=None,
    face_colors=None,
    face_color_sizes=None,
    colormap_index=None,
) -> Mesh:
    """Build the `Mesh` from the parsed blocks; both paths end here.

    ``vertex_values`` (n_vertices, k) holds every number of the vertex lines; the header says
    which columns are normals, colours and texture coordinates. The face arrays are as `read_off`
    returns them.
    """
    k = vertex_values.shape[1]
    extras = {"keyword": h.keyword, "n_edges": h.n_edges}
    column = 3
    if h.normals:
        extras["normals"] = vertex_values[:, 3:6].copy()
        column = 6
    vertex_colors = None
    if h.colors:
        colors = vertex_values[:, column : column + h.n_vertex_colors(k)]
        vertex_colors = colors.copy() if vertex_colors_are_float else colors.astype(np.int64)
    if h.texture:
        extras["texture_coords"] = vertex_values[:, k - 2 :].copy()
    if polygons is not None:
        extras["face_to_polygon"] = face_to_polygon
    if face_color_sizes is not None:
        extras["face_color_sizes"] = face_color_sizes
    if colormap_index is not None:
        extras["face_colormap_index"] = colormap_index
    return Mesh(vertex_values[:, :3], faces, polygons, face_colors, vertex_colors, extras)


# ------------------------------------------------------------------------------------------------
# Writing


def format_off(
    mesh, *, triangulate=False, colors=True, normals=False, texture_coords=False, comment=None
) -> str:
    """The text of the OFF file `write_off` writes.

    Parameters
    ----------
    mesh : Mesh
    triangulate, colors, normals, texture_coords, comment
        As for `write_off`.

    Returns
    -------
    str
        The whole file, ``\\n`` line ends.

    Examples
    --------
    >>> tri = Mesh([[0, 0, 0], [0.1, 0, 0], [0, 1e-300, -0.0]], [[0, 1, 2]])
    >>> print(format_off(tri), end="")
    OFF
    3 1 3
    0.0 0.0 0.0
    0.1 0.0 0.0
    0.0 1e-300 -0.0
    3 0 1 2
    """
    if not isinstance(mesh, Mesh):
        raise TypeError(f"mesh must be a tpskin.Mesh, got {type(mesh).__name__}")
    vertices = as_points(mesh.vertices, "mesh.vertices")
    n_vertices = len(vertices)
    if mesh.polygons is not None and not triangulate:
        polygons = [
            as_array(p, f"mesh.polygons[{i}]", ("size",), dtype=np.int64)
            for i, p in enumerate(mesh.polygons)
        ]
        sizes = np.array([len(p) for p in polygons], dtype=np.int64)
        if len(sizes) and sizes.min() < 3:
            i = int(np.argmin(sizes))
            raise ValueError(f"mesh.polygons[{i}] must have at least 3 vertices, got {sizes[i]}")
        flat = np.concatenate(polygons) if polygons else np.zeros(0, np.int64)
        bad = np.flatnonzero((flat < 0) | (flat >= n_vertices))
        if len(bad):
            j = int(np.searchsorted(np.cumsum(sizes), bad[0], side="right"))
            raise ValueError(
                f"mesh.polygons[{j}] holds {flat[bad[0]]}, which is not a vertex index: expected "
                f"0 <= index < n_vertices = {n_vertices}"
            )
    else:
        faces = as_faces(mesh.faces, n_vertices, "mesh.faces")
        sizes = np.full(len(faces), 3, dtype=np.int64)
        flat = faces.ravel()
    n_polygons = len(sizes)

    blocks = [(vertices, "%r")]  # '%r' % x is repr(x): the shortest string that reads back as x
    keyword = "OFF"
    if normals:
        blocks.append((_extra(mesh, "normals", 3), "%r"))
        keyword = "N" + keyword
    if colors and mesh.vertex_colors is not None:
        blocks.append(_colors(mesh.vertex_colors, "mesh.vertex_colors", n_vertices, "n_vertices"))
        keyword = "C" + keyword
    if texture_coords:
        blocks.append((_extra(mesh, "texture_coords", 2), "%r"))
        keyword = "ST" + keyword
    face_colors = None  # the text after each face's indices
    if colors and (mesh.face_colors is not None or "face_color_sizes" in mesh.extras):
        what = "n_polygons" if mesh.polygons is not None and not triangulate else "n_faces"
        face_colors = _face_colors_text(mesh, n_polygons, what)

    lines = [keyword]
    if comment is not None:
        lines += ["# " + c for c in str(comment).splitlines()]
    lines.append(f"{n_vertices} {n_polygons} {polygon_edge_count(flat, sizes, n_vertices)}")
    row = " ".join(" ".join([fmt] * a.shape[1]) for a, fmt in blocks)
    columns = [a.tolist() for a, _ in blocks]
    rows = columns[0] if len(columns) == 1 else map(sum, zip(*columns, strict=True), repeat([]))
    lines += [row % tuple(r) for r in rows]
    if n_polygons and np.all(sizes == sizes[0]):  # faces of one size: rows of one array
        k = int(sizes[0])
        face_row = f"{k} " + " ".join(["%d"] * k)
        face_lines = [face_row % tuple(r) for r in flat.reshape(n_polygons, k).tolist()]
    else:
        polygons = np.split(flat, np.cumsum(sizes)[:-1]) if n_polygons else []
        face_lines = [f"{len(p)} " + " ".join(map(str, p.tolist())) for p in polygons]
    if face_colors is not None:
        face_lines = [f + c for f, c in zip(face_lines, face_colors, strict=True)]
    return "\n".join(lines + face_lines) + "\n"


def write_off(
    path, mesh, *, triangulate=False, colors=True, normals=False, texture_coords=False, comment=None
):
    """Write a `Mesh` as an ASCII OFF file that `read_off` reads back bit for bit.

    Parameters
    ----------
    path : str or os.PathLike
    mesh : Mesh
    triangulate : bool
        Write ``mesh.faces`` (triangles) even when ``mesh.polygons`` is set. By default the
        polygons are written when present, so that the lecture's cube stays six quads.
    colors : bool
        Write ``mesh.vertex_colors`` (the keyword becomes COFF) and ``mesh.face_colors`` when
        present. Integer colours are written as integers (they must be in 0..255), float colours
        as floats. When ``mesh.extras["face_color_sizes"]`` is present (faces with colours of
        different kinds, see `read_off`), each face gets as many numbers as it says: nothing, its
        ``extras["face_colormap_index"]``, or the first 3 or 4 numbers of its ``face_colors`` row.
    normals : bool
        Write ``mesh.extras["normals"]`` (n_vertices, 3) after each vertex (NOFF). Off by default
        because normals read with a file go stale when the vertices move.
    texture_coords : bool
        Write ``mesh.extras["texture_coords"]`` (n_vertices, 2) (STOFF).
    comment : str, optional
        Written as ``#`` lines after the header keyword.

    Raises
    ------
    ValueError
        When the mesh's arrays do not have the expected shapes, or a polygon has fewer than 3
        vertices or an index out of range, or ``face_colors`` (or ``face_color_sizes``) does not
        have one row per written face, or a face colour size is not 0, 1, 3 or 4.

    Notes
    -----
    Floats are written with ``repr``, the shortest decimal string that converts back to the same
    float64 (at most 17 significant digits; ``0.1`` stays ``0.1``), where a fixed ``%.6f`` would
    lose the low bits; ``-0.0`` keeps its sign. The edge count is computed (the number of
    distinct undirected edges of the written faces), so the lecture's cube says 12.

    Examples
    --------
    >>> import numpy as np, tempfile, pathlib
    >>> folder = tempfile.TemporaryDirectory()
    >>> path = pathlib.Path(folder.name) / "tri.off"
    >>> tri = Mesh([[0.1, 0.2, 0.3], [1 / 3, 2e-308, -0.0], [np.pi, 1e300, 5e-324]], [[0, 1, 2]])
    >>> write_off(path, tri)
    >>> again = read_off(path)
    >>> bool(np.all(again.vertices.view(np.uint64) == tri.vertices.view(np.uint64)))
    True
    >>> folder.cleanup()
    """
    text = format_off(
        mesh,
        triangulate=triangulate,
        colors=colors,
        normals=normals,
        texture_coords=texture_coords,
        comment=comment,
    )
    Path(path).write_text(text, encoding="utf-8", newline="\n")


def _extra(mesh, key, width):
    if key not in mesh.extras:
        raise ValueError(f'mesh.extras["{key}"] is needed to write {key}, but the mesh has none')
    return as_array(
        mesh.extras[key],
        f'mesh.extras["{key}"]',
        ("n_vertices", width),
        sizes={"n_vertices": mesh.n_vertices},
    )


def _face_colors_text(mesh, n, count) -> list:
    """What follows each face's indices: `` r g b [a]``, `` index`` or nothing, one per face.

    Without ``extras["face_color_sizes"]`` every face gets its row of ``face_colors``; with it,
    each face gets as many numbers as it says, as `read_off` returns them.
    """
    if "face_color_sizes" not in mesh.extras:
        array, fmt = _colors(mesh.face_colors, "mesh.face_colors", n, count)
        fmt = " " + " ".join([fmt] * array.shape[1])
        return [fmt % tuple(c) for c in array.tolist()]
    name = 'mesh.extras["face_color_sizes"]'
    sizes = as_array(
        mesh.extras["face_color_sizes"], name, (count,), dtype=np.int64, sizes={count: n}
    )
    bad = np.flatnonzero(~np.isin(sizes, (0, 1, 3, 4)))
    if len(bad):
        raise ValueError(f"{name}[{bad[0]}] is {sizes[bad[0]]}: expected 0, 1, 3 or 4")
    if np.any(sizes == 1):
        index_name = 'mesh.extras["face_colormap_index"]'
        if "face_colormap_index" not in mesh.extras:
            raise ValueError(
                f"{name} has faces with a colormap index (1) but {index_name} is missing"
            )
        index = as_array(
            mesh.extras["face_colormap_index"],
            index_name,
            (count,),
            dtype=np.int64,
            sizes={count: n},
        )
        bad = np.flatnonzero((sizes == 1) & (index < 0))
        if len(bad):
            raise ValueError(
                f"{index_name}[{bad[0]}] is {index[bad[0]]}, but {name}[{bad[0]}] is 1: a colormap "
                "index is a non-negative integer"
            )
    rows, fmt = [], "%d"
    if np.any(sizes >= 3):
        width = 4 if np.any(sizes == 4) else 3
        if mesh.face_colors is None:
            raise ValueError(f"{name} has faces with r g b [a] but mesh.face_colors is None")
        face_colors = np.asarray(mesh.face_colors)
        if face_colors.ndim != 2 or face_colors.shape[1] < width:
            raise ValueError(
                f"mesh.face_colors must have shape ({count}, {width}) = ({n}, {width}) for the "
                f"sizes in {name}, got {face_colors.shape}"
            )
        array, fmt = _colors(face_colors, "mesh.face_colors", n, count)
        rows = array.tolist()
    text = []
    for i, size in enumerate(sizes.tolist()):
        if size == 1:
            text.append(f" {index[i]}")
        elif size:
            text.append(" " + " ".join([fmt] * size) % tuple(rows[i][:size]))
        else:
            text.append("")
    return text


def _colors(value, name, n, count):
    """Validate colours: (array, '%d') for integers in 0..255, (array, '%r') for floats."""
    array = np.asarray(value)
    if array.ndim != 2 or array.shape[0] != n or array.shape[1] not in (3, 4):
        raise ValueError(
            f"{name} must have shape ({count}, 3) or ({count}, 4) = ({n}, 3 or 4), "
            f"got {array.shape}"
        )
    if array.dtype.kind in "iu":
        array = as_array(array, name, (n, array.shape[1]), dtype=np.int64)
        if array.size and (array.min() < 0 or array.max() > 255):
            raise ValueError(
                f"{name} holds integers, which must be in 0..255, got {array.min()}..{array.max()}"
            )
        return array, "%d"
    if array.dtype.kind != "f":
        raise ValueError(f"{name} must hold integers 0..255 or floats, got dtype {array.dtype}")
    return as_array(array, name, (n, array.shape[1])), "%r"

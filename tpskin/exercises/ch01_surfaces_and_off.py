"""Exercises of 01-surfaces-and-off: triangulating X(u, v), reading and writing OFF, one-rings."""

import tempfile
from pathlib import Path

import numpy as np

from ..assets import LECTURE_CUBE_OFF, cube, grid, tetrahedron
from ..checks import Case, Exercise, Mismatch, compare
from ..mesh import Mesh
from ..off import OFFError, read_off, write_off
from ..topology import one_ring


# ---------------------------------------------------------------------------- grid_triangulation
def _grid_triangulation(n_u, n_v):
    """Faces of the n_u x n_v grid of samples X(u_i, v_j), vertex k = i * n_v + j.

    Cell (i, j) has corners a = (i, j), b = (i + 1, j), c = (i + 1, j + 1), d = (i, j + 1) and gives
    the triangles (a, b, c) and (a, c, d): counter-clockwise in the (u, v) plane.
    """
    i, j = np.meshgrid(np.arange(n_u - 1), np.arange(n_v - 1), indexing="ij")
    a = (i * n_v + j).ravel()
    b, c, d = a + n_v, a + n_v + 1, a + 1
    return np.stack([np.stack([a, b, c], axis=1), np.stack([a, c, d], axis=1)], axis=1).reshape(
        -1, 3
    )


def _canonical_triangles(faces):
    """Each row rotated to start at its smallest index (keeps the orientation), rows sorted."""
    faces = np.asarray(faces)
    shift = np.argmin(faces, axis=1)
    rolled = np.stack([faces[np.arange(len(faces)), (shift + k) % 3] for k in range(3)], axis=1)
    return rolled[np.lexsort(rolled.T[::-1])]


def _compare_triangles(expected, got):
    """The same triangles, in any order and starting at any corner, but turning the same way."""
    try:
        got = np.asarray(got)
    except (TypeError, ValueError):
        raise Mismatch(
            f"expected an array of shape {expected.shape}, got {type(got).__name__}"
        ) from None
    if got.shape != expected.shape:
        raise Mismatch(
            f"expected shape {expected.shape} (two triangles per cell), got shape {got.shape}"
        )
    if got.dtype.kind not in "iu":
        if got.dtype.kind != "f" or not np.all(got == np.round(got)):
            raise Mismatch(f"expected integer vertex indices, got values of type {got.dtype}")
        got = got.astype(np.int64)
    exp_rows = {tuple(r) for r in _canonical_triangles(expected).tolist()}
    got_rows = {tuple(r) for r in _canonical_triangles(got).tolist()}
    missing = sorted(exp_rows - got_rows)
    if missing:
        flipped = missing[0][::-1]
        if tuple(np.roll(flipped, -int(np.argmin(flipped))).tolist()) in got_rows:
            raise Mismatch(
                f"triangle {list(missing[0])} turns the wrong way: it should be "
                "counter-clockwise in the (u, v) plane"
            )
        raise Mismatch(
            f"triangle {list(missing[0])} is missing ({len(missing)} of {len(exp_rows)} "
            "triangles differ)"
        )


# ------------------------------------------------------------------------------- read_off_simple
def _case_folder():
    return Path(tempfile.mkdtemp(prefix="tpskin-check-"))


def _read_off_arrays(path):
    mesh = read_off(path)
    return mesh.vertices, mesh.faces


def _compare_vertices_faces(expected, got):
    if isinstance(got, Mesh):
        raise Mismatch(
            "expected the pair (vertices, faces), got a tpskin.Mesh: "
            "return mesh.vertices, mesh.faces"
        )
    if not isinstance(got, (tuple, list)) or len(got) != 2:
        raise Mismatch(f"expected the pair (vertices, faces), got {type(got).__name__}")
    compare(expected[0], got[0], where="vertices")
    compare(expected[1], got[1], rtol=0, atol=0, where="faces")


def _read_off_simple_cases():
    folder = _case_folder()
    files = {
        "cube.off": LECTURE_CUBE_OFF,
        "tetrahedron.off": (
            "OFF\n4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 3\n3 0 3 2\n3 0 2 1\n3 1 2 3\n"
        ),
        "commented.off": (
            "OFF\n# the lecture's tetrahedron, written by hand\n4 4 6\n\n"
            "0.0 0.0 0.0   # the origin\n1.0 0.0 0.0\n0.0 1.0 0.0\n0.0 0.0 1.0\n\n"
            "# and its faces\n3 0 1 3\n3 0 3 2\n3 0 2 1\n3 1 2 3\n"
        ),
        "house.off": (
            "OFF\n6 2 8\n0 0 0\n2.5 0 0\n2.5 2 0\n1.25 3.25 0\n0 2 0\n-1.5e-1 1.0e0 0.5\n"
            "5 0 1 2 3 4\n3 0 4 5\n"
        ),
    }
    for name, text in files.items():
        (folder / name).write_text(text)
    return [
        Case("the lecture's cube (6 quads -> 12 triangles)", (str(folder / "cube.off"),)),
        Case("the lecture's tetrahedron (4 triangles)", (str(folder / "tetrahedron.off"),)),
        Case("comments after '#' and blank lines", (str(folder / "commented.off"),)),
        Case("a pentagon and a triangle, decimals and 1e-1 notation", (str(folder / "house.off"),)),
    ]


# ------------------------------------------------------------------------------ write_off_simple
def _write_off_arrays(path, vertices, faces):
    write_off(path, Mesh(vertices, faces))


def _read_back(path):
    """A comparison that reads the student's file with tpskin.read_off and compares the arrays."""
    name = Path(path).name

    def check_file(expected, got):
        if not Path(path).is_file():
            raise Mismatch(f"no file was written at the path given ({name})")
        try:
            mesh = read_off(path)
        except OFFError as exc:
            where = f"line {exc.line}: " if exc.line is not None else ""
            raise Mismatch(
                f"tpskin.read_off cannot read your {name}: {where}{exc.reason}"
            ) from None
        if (
            mesh.vertices.shape == expected[0].shape
            and not np.array_equal(mesh.vertices, expected[0])
            and np.allclose(mesh.vertices, expected[0], rtol=1e-5, atol=0)
        ):
            k = tuple(int(i) for i in np.argwhere(mesh.vertices != expected[0])[0])
            raise Mismatch(
                f"the vertices read back from {name} are close but not exact: at index {k}, "
                f"{float(expected[0][k])!r} came back as {float(mesh.vertices[k])!r} "
                "(write floats with repr)"
            )
        compare(
            expected[0], mesh.vertices, rtol=0, atol=0, where=f"the vertices read back from {name}"
        )
        compare(expected[1], mesh.faces, rtol=0, atol=0, where=f"the faces read back from {name}")

    return check_file


def _write_off_simple_cases():
    folder = _case_folder()
    tet, box = tetrahedron(), cube(outward=True)
    digits = np.array([[np.pi, 1 / 3, -2 / 7], [1e-5, 123456.789, np.sqrt(2)], [0.1, 0.2, 0.3]])
    lonely_vertices = np.concatenate([tet.vertices, [[5.0, 5.0, 5.0]]])
    cases = [
        ("the lecture's tetrahedron", "tetrahedron.off", tet.vertices, tet.faces),
        ("the cube's 12 triangles", "cube.off", box.vertices, box.faces),
        (
            "coordinates with many digits (pi, 1/3, 1e-5): read back exactly",
            "digits.off",
            digits,
            np.array([[0, 1, 2]]),
        ),
        ("a vertex used by no face is written too", "lonely.off", lonely_vertices, tet.faces),
    ]
    return [
        Case(
            label,
            (str(folder / name), vertices, faces),
            expected=(vertices, faces),
            compare=_read_back(folder / name),
        )
        for label, name, vertices, faces in cases
    ]


# -------------------------------------------------------------------------------------- one_ring
def _one_ring_cases():
    box = cube()
    return [
        Case("the lecture's cube, its 12 triangles", (box.faces, 8)),
        Case(
            "the lecture's cube, its 6 quads (one_ring[0] = [1, 2, 3] as on the slide)",
            ([p.tolist() for p in box.polygons], 8),
        ),
        Case(
            "the lecture's tetrahedron: everyone is everyone's neighbour", (tetrahedron().faces, 4)
        ),
        Case("a flat 4 x 3 grid (a mesh with a boundary)", (grid(4, 3).faces, 12)),
        Case("a vertex used by no face gets an empty ring", (np.array([[0, 1, 2], [1, 3, 2]]), 5)),
    ]


def _compare_rings(expected, got):
    """Ring by ring, saying which vertex's ring differs, and whether only the order is wrong."""
    if not isinstance(got, (list, tuple)):
        raise Mismatch(
            f"expected a list of {len(expected)} arrays (one per vertex), got {type(got).__name__}"
        )
    if len(got) != len(expected):
        raise Mismatch(
            f"expected {len(expected)} rings (one per vertex, n_vertices), got {len(got)}"
        )
    for k, (ring, mine) in enumerate(zip(expected, got, strict=True)):
        try:
            mine = np.asarray(mine, dtype=np.int64).ravel()
        except (TypeError, ValueError):
            raise Mismatch(
                f"one_ring[{k}] should be an array of vertex indices, got {type(mine).__name__}"
            ) from None
        if (
            len(mine) == len(ring)
            and np.array_equal(np.sort(mine), ring)
            and not np.array_equal(mine, ring)
        ):
            raise Mismatch(
                f"one_ring[{k}] = {mine.tolist()} has the right neighbours but is not sorted"
            )
        if not np.array_equal(mine, ring):
            raise Mismatch(f"one_ring[{k}]: expected {ring.tolist()}, got {mine.tolist()}")


#: This chapter's exercises, collected by `tpskin.exercises`.
EXERCISES = (
    Exercise(
        "grid_triangulation",
        reference=_grid_triangulation,
        cases=lambda: [
            Case("one cell (2 x 2 samples): two triangles", (2, 2)),
            Case("a strip of 3 x 2 samples", (3, 2)),
            Case("a strip of 2 x 4 samples", (2, 4)),
            Case("a 6 x 5 grid (40 triangles)", (6, 5)),
        ],
        compare=_compare_triangles,
        hint="loop over the cells i in range(n_u - 1), j in range(n_v - 1); the corners are "
        "a = i * n_v + j, b = a + n_v, c = a + n_v + 1, d = a + 1; append [a, b, c] and [a, c, d].",
    ),
    Exercise(
        "read_off_simple",
        reference=_read_off_arrays,
        cases=_read_off_simple_cases,
        compare=_compare_vertices_faces,
        hint="read the words of the file in order, as the lecture's fscanf does: drop what follows "
        "'#' on each line, split, skip 'OFF', then counts, 3 floats per vertex, and for each polygon "
        "its size then its indices; a polygon p gives the triangles (p[0], p[k], p[k + 1]).",
    ),
    Exercise(
        "write_off_simple",
        reference=_write_off_arrays,
        cases=_write_off_simple_cases,
        hint="write 'OFF', then 'n_vertices n_faces 0', one 'x y z' line per vertex and one "
        "'3 a b c' line per face; write floats with repr(x) (or '%.17g'), which reads back exactly, "
        "not '%f' (6 decimals).",
    ),
    Exercise(
        "one_ring",
        reference=lambda faces, n_vertices: one_ring(faces, n_vertices),
        cases=_one_ring_cases,
        compare=_compare_rings,
        hint="start from a list of n_vertices empty sets; in each face, every vertex and the next "
        "one around the face (face[i], face[(i + 1) % len(face)]) are neighbours, both ways; "
        "return sorted arrays.",
    ),
)

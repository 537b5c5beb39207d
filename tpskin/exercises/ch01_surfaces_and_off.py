"""Exercises of 01-surfaces-and-off: triangulating X(u, v), reading and writing OFF, one-rings."""

import tempfile
from pathlib import Path

import numpy as np

from ..assets import LECTURE_CUBE_OFF, LECTURE_TRUNCATED_OFF, cube, grid, tetrahedron
from ..exercise_spec import Case, Exercise, Mismatch, close, compare, looks_like
from ..mesh import Mesh
from ..off import OFFError, read_off, write_off
from ..topology import one_ring
from . import _random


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


def _same_triangles(got, candidate):
    """The same set of triangles (any order, any starting corner, same turning)."""
    try:
        got, candidate = np.asarray(got), np.asarray(candidate)
        if got.shape != candidate.shape or got.ndim != 2 or got.shape[1] != 3:
            return False
        return np.array_equal(_canonical_triangles(got), _canonical_triangles(candidate))
    except (TypeError, ValueError):
        return False


def _grid_out_of_range(case, expected, got):
    n_u, n_v = case.args
    got = np.asarray(got)
    if got.ndim == 2 and got.size and got.max() >= n_u * n_v:
        return (
            f"an index reaches {int(got.max())} but the {n_u} x {n_v} grid has vertices 0 .. "
            f"{n_u * n_v - 1}: the cells are i < n_u - 1 and j < n_v - 1 (off by one)"
        )
    return None


GRID_DIAGNOSES = (
    looks_like(
        lambda faces, n_u, n_v: faces[:, ::-1],
        "every triangle turns clockwise: keep the corners in the order a, b, c and a, c, d",
        same=_same_triangles,
    ),
    looks_like(
        lambda faces, n_u, n_v: faces + 1,
        "the indices start at 1: numpy (and OFF) count vertices from 0, k = i * n_v + j",
        same=_same_triangles,
    ),
    looks_like(
        lambda faces, n_u, n_v: (faces % n_v) * n_u + faces // n_v,
        "the vertices are numbered k = i + j * n_u (column by column); the exercise numbers "
        "them k = i * n_v + j, so b = a + n_v and d = a + 1",
        same=_same_triangles,
    ),
    looks_like(
        lambda faces, n_u, n_v: _grid_triangulation(n_v, n_u),
        "this is the grid of n_v x n_u samples: n_u and n_v are swapped",
        same=_same_triangles,
    ),
    _grid_out_of_range,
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
        "but.off": LECTURE_TRUNCATED_OFF,
    }
    for name, text in files.items():
        (folder / name).write_text(text)
    return [
        Case("the lecture's cube (6 quads -> 12 triangles)", (str(folder / "cube.off"),)),
        Case("the lecture's tetrahedron (4 triangles)", (str(folder / "tetrahedron.off"),)),
        Case("comments after '#' and blank lines", (str(folder / "commented.off"),)),
        Case("a pentagon and a triangle, decimals and 1e-1 notation", (str(folder / "house.off"),)),
        Case(
            "the slide 'But': 40 vertices announced, 15 listed (a ValueError naming the line)",
            (str(folder / "but.off"),),
            raises=ValueError,
            says="line",
        ),
    ]


def _words(path):
    words = []
    for line in Path(path).read_text().splitlines():
        words += line.split("#")[0].split()
    return words


def _polygons(path):
    """The file's polygons, as lists of indices (tpskin's reader, before the fans)."""
    words = _words(path)
    n_vertices, n_faces = int(words[1]), int(words[2])
    position, polygons = 4 + 3 * n_vertices, []
    for _ in range(n_faces):
        size = int(words[position])
        polygons.append([int(w) for w in words[position + 1 : position + 1 + size]])
        position += 1 + size
    return polygons


def _pair(got):
    if isinstance(got, (tuple, list)) and len(got) == 2:
        return got
    raise ValueError("not a pair")


def _read_vertices_too_early(case, expected, got):
    vertices, _ = _pair(got)
    words = _words(case.args[0])
    n = len(expected[0])
    early = np.array([float(w) for w in words[3 : 3 + 3 * n]]).reshape(n, 3)
    if close(vertices, early) and not close(vertices, expected[0]):
        return (
            "the vertices start one word too early: the counts line has three numbers, "
            "n_vertices n_faces n_edges (the lecture's '8 6 12')"
        )
    return None


def _read_faces_shifted(case, expected, got):
    _, faces = _pair(got)
    if close(faces, expected[1] - 1):
        return "the indices are 1 less than in the file: OFF counts vertices from 0 (OBJ from 1)"
    if close(faces, expected[1] + 1):
        return "the indices are 1 more than in the file: OFF counts vertices from 0, keep them"
    return None


def _read_not_triangulated(case, expected, got):
    _, faces = _pair(got)
    polygons = _polygons(case.args[0])
    if len(faces) == len(polygons) and len(polygons) != len(expected[1]):
        return (
            "one row per polygon: cut every polygon p into the triangles (p[0], p[k], p[k + 1]), "
            "k = 1 .. len(p) - 2"
        )
    strip = [[p[k], p[k + 1], p[k + 2]] for p in _polygons(case.args[0]) for k in range(len(p) - 2)]
    if close(faces, strip) and not close(faces, expected[1]):
        return (
            "the triangles (p[k], p[k + 1], p[k + 2]) make a strip, not a fan: every triangle of "
            "polygon p starts at p[0]: (p[0], p[k], p[k + 1])"
        )
    return None


def _read_without_counts(case, expected, got):
    """A reader that returned a mesh where the file disagrees with its counts (a `Case.raises`)."""
    if case.raises is None:
        return None
    vertices, faces = _pair(got)
    counts = _counts_line(case.args[0])
    return (
        f"this reads what is there without checking the counts: {len(vertices)} vertices and "
        f"{len(faces)} triangles, where the header announces {counts[0]} vertices and {counts[1]} "
        "faces; raise a ValueError naming the line where the file stops agreeing with its counts"
    )


READ_DIAGNOSES = (
    _read_without_counts,
    _read_vertices_too_early,
    _read_faces_shifted,
    _read_not_triangulated,
)


# ------------------------------------------------------------------------------ write_off_simple
def _write_off_arrays(path, vertices, faces):
    write_off(path, Mesh(vertices, faces))


def _counts_line(path):
    """The words of the first line after 'OFF' that is not blank or a comment (None if none)."""
    lines = [line.split("#")[0].split() for line in Path(path).read_text().splitlines()]
    lines = [words for words in lines if words]
    if not lines or lines[0] != ["OFF"] or len(lines) < 2:
        return None
    return lines[1]


def _written_lines(case):
    return [line.split() for line in Path(case.args[0]).read_text().splitlines() if line.split()]


def _write_no_keyword(case, expected, got):
    lines = _written_lines(case)
    if lines and lines[0] != ["OFF"]:
        return f"the first line is {' '.join(lines[0][:4])!r}: an OFF file starts with the word OFF"
    return None


def _write_face_sizes(case, expected, got):
    lines = _written_lines(case)
    n_vertices, faces = len(expected[0]), expected[1]
    face_lines = lines[2 + n_vertices :]
    if len(face_lines) == len(faces) and all(len(words) == 3 for words in face_lines):
        return "a face line starts with its number of vertices: '3 a b c', not 'a b c'"
    written = np.array([[int(w) for w in words[1:]] for words in face_lines])
    if written.shape == faces.shape and np.array_equal(written, faces + 1):
        return "the indices are written from 1: OFF counts vertices from 0, write faces as they are"
    return None


def _write_missing_vertices(case, expected, got):
    counts = _counts_line(case.args[0])
    used = len(np.unique(expected[1]))
    if counts and int(counts[0]) == used and used != len(expected[0]):
        return (
            f"{used} vertices written instead of {len(expected[0])}: write every vertex, also "
            "those no face uses (the faces refer to them by index)"
        )
    return None


WRITE_DIAGNOSES = (_write_no_keyword, _write_face_sizes, _write_missing_vertices)


def _read_back(path):
    """A comparison that reads the student's file with tpskin.read_off and compares the arrays."""
    name = Path(path).name

    def check_file(expected, got):
        if not Path(path).is_file():
            raise Mismatch(f"no file was written at the path given ({name})")
        counts = _counts_line(path)
        if counts is not None and len(counts) != 3:
            raise Mismatch(
                f"the counts line of your {name} is {' '.join(counts)!r}: it needs three numbers, "
                "n_vertices n_faces n_edges (the edge count may be 0)"
            )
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


def _rings_from(pairs, n_vertices):
    rings = [set() for _ in range(n_vertices)]
    for a, b in pairs:
        rings[a].add(b)
    return [np.array(sorted(ring), dtype=np.int64) for ring in rings]


def _same_rings(got, candidate):
    try:
        return len(got) == len(candidate) and all(
            np.array_equal(np.sort(np.asarray(g, dtype=np.int64).ravel()), c)
            for g, c in zip(got, candidate, strict=True)
        )
    except (TypeError, ValueError):
        return False


def _directed(faces, n_vertices):
    return _rings_from(
        [(int(f[i]), int(f[(i + 1) % len(f)])) for f in faces for i in range(len(f))], n_vertices
    )


def _whole_face(faces, n_vertices):
    return _rings_from(
        [(int(a), int(b)) for f in faces for a in f for b in f if a != b], n_vertices
    )


def _with_itself(rings):
    return [np.union1d(ring, [k]) for k, ring in enumerate(rings)]


def _ring_count(case, expected, got):
    faces, n_vertices = case.args
    largest = max(int(k) for face in faces for k in face)
    if len(got) == largest + 1 and largest + 1 != n_vertices:
        return (
            f"{len(got)} rings, one per vertex up to the largest index in faces: use n_vertices "
            f"({n_vertices}); a vertex used by no face still gets its (empty) ring"
        )
    return None


RING_DIAGNOSES = (
    looks_like(
        lambda rings, faces, n: _with_itself(rings),
        "every vertex is in its own ring: a vertex is not its own neighbour",
        same=_same_rings,
    ),
    looks_like(
        lambda rings, faces, n: _directed(faces, n),
        "only the next vertex around each face is counted: an edge a-b makes b a neighbour of a "
        "AND a a neighbour of b (it shows at a boundary, where an edge has one face)",
        same=_same_rings,
    ),
    looks_like(
        lambda rings, faces, n: _whole_face(faces, n),
        "every other corner of a face is counted: in a quad the opposite corners are not "
        "neighbours, only face[i] and face[(i + 1) % len(face)]",
        same=_same_rings,
    ),
    _ring_count,
)

# ------------------------------------------------------------------------ cases not seen
_VISIBLE_GRIDS = {(2, 2), (3, 2), (2, 4), (6, 5)}


def _grid_unseen(rng):
    sizes = []
    while len(sizes) < 3:
        n_u, n_v = (int(n) for n in rng.integers(2, 9, size=2))
        if (n_u, n_v) not in _VISIBLE_GRIDS and (n_u, n_v) not in sizes:
            sizes.append((n_u, n_v))
    return [Case(f"a {n_u} x {n_v} grid", (n_u, n_v)) for n_u, n_v in sizes]


def _random_polygons(rng, n_vertices, n_faces):
    """Triangles, quads and pentagons of distinct vertices, as lists of indices."""
    sizes = rng.integers(3, min(6, n_vertices + 1), size=n_faces)
    return [[int(k) for k in rng.choice(n_vertices, size=size, replace=False)] for size in sizes]


def _random_off_text(rng):
    """An OFF file of random vertices and polygons, with comments and blank lines here and there."""
    n_vertices, n_faces = int(rng.integers(4, 9)), int(rng.integers(2, 6))
    vertices = rng.normal(size=(n_vertices, 3)) * 10.0 ** rng.integers(-2, 3)
    lines = ["OFF", "# a random mesh" if rng.random() < 0.5 else "", f"{n_vertices} {n_faces} 0"]
    for vertex in vertices:
        words = [repr(float(x)) if rng.random() < 0.5 else f"{x:.6e}" for x in vertex]
        lines.append(" ".join(words) + ("   # a comment" if rng.random() < 0.2 else ""))
    lines.append("")
    polygons = _random_polygons(rng, n_vertices, n_faces)
    lines += [" ".join(str(k) for k in [len(p), *p]) for p in polygons]
    return "\n".join(lines) + "\n"


def _read_off_unseen(rng):
    folder = _case_folder()
    cases = []
    for k in range(1, 4):
        path = folder / f"random-{k}.off"
        path.write_text(_random_off_text(rng))
        cases.append(Case(f"a random file of polygons ({path.name})", (str(path),)))
    lines = _random_off_text(rng).splitlines()
    missing = int(rng.integers(1, 3))  # the last face lines are cut off: fewer than the header says
    path = folder / "random-cut.off"
    path.write_text("\n".join(lines[:-missing]) + "\n")
    cases.append(
        Case(
            f"a random file whose last {missing} face line(s) are missing ({path.name})",
            (str(path),),
            raises=ValueError,
            says="line",
        )
    )
    return cases


def _write_off_unseen(rng):
    folder = _case_folder()
    cases = []
    for k in range(1, 4):
        n_vertices = int(rng.integers(4, 9))
        vertices = rng.normal(size=(n_vertices, 3)) * 10.0 ** rng.integers(-3, 4)
        faces = _random.triangles(rng, n_vertices, int(rng.integers(1, 6)))
        path = folder / f"random-{k}.off"
        cases.append(
            Case(
                f"a random mesh, {n_vertices} vertices and {len(faces)} faces ({path.name})",
                (str(path), vertices, faces),
                expected=(vertices, faces),
                compare=_read_back(path),
            )
        )
    return cases


def _one_ring_unseen(rng):
    n_vertices = int(rng.integers(5, 10))
    triangles = _random.triangles(rng, n_vertices, int(rng.integers(3, 8)))
    n_quads = int(rng.integers(6, 10))
    quads = [[int(k) for k in rng.choice(n_quads, size=4, replace=False)] for _ in range(3)]
    return [
        Case("random triangles", (triangles, n_vertices)),
        Case("random triangles and vertices used by no face", (triangles, n_vertices + 2)),
        Case("random quads (lists of 4 indices)", (quads, n_quads)),
    ]


#: This chapter's exercises, collected by `tpskin.exercises`.
EXERCISES = (
    Exercise(
        "grid_triangulation",
        reference=_grid_triangulation,
        random_cases=_grid_unseen,
        cases=lambda: [
            Case("one cell (2 x 2 samples): two triangles", (2, 2)),
            Case("a strip of 3 x 2 samples", (3, 2)),
            Case("a strip of 2 x 4 samples", (2, 4)),
            Case("a 6 x 5 grid (40 triangles)", (6, 5)),
        ],
        compare=_compare_triangles,
        hints=(
            "the corners of cell (i, j) are a = i * n_v + j, b = a + n_v (one step in i), "
            "c = a + n_v + 1, d = a + 1 (one step in j).",
            "for each cell append [a, b, c] and [a, c, d] to a list; return "
            "np.array(faces, dtype=np.int64).",
        ),
        diagnoses=GRID_DIAGNOSES,
    ),
    Exercise(
        "read_off_simple",
        reference=_read_off_arrays,
        random_cases=_read_off_unseen,
        cases=_read_off_simple_cases,
        compare=_compare_vertices_faces,
        hints=(
            "keep each line's number with its words: for number, line in enumerate(file, start=1), "
            "words = line.split('#')[0].split(); skip the empty ones. The first is 'OFF', the next "
            "the counts n_vertices n_faces n_edges.",
            "then come n_vertices lines of 3 numbers and n_faces polygons (a size, then that many "
            "indices); where a line does not fit, or the file ends too soon, raise "
            "ValueError(f'line {number}: ...') saying what the counts announced.",
            "for each of the n_vertices + n_faces lines after the counts: none left -> ValueError "
            "naming the last line; a vertex line needs 3 words, a face line 1 + size -> else "
            "ValueError naming its line; a polygon p gives the triangles (p[0], p[k], p[k + 1]), "
            "k = 1 .. len(p) - 2; return np.array(vertices, dtype=float), np.array(faces, "
            "dtype=np.int64).",
        ),
        diagnoses=READ_DIAGNOSES,
    ),
    Exercise(
        "write_off_simple",
        reference=_write_off_arrays,
        random_cases=_write_off_unseen,
        cases=_write_off_simple_cases,
        hints=(
            "the file is the lecture's cube turned around: 'OFF', the counts, the vertices, the faces.",
            "the counts line is 'n_vertices n_faces 0'; a vertex line is ' '.join(repr(float(x)) "
            "for x in vertex) (repr reads back exactly, '%f' keeps 6 decimals).",
            "with open(path, 'w') as file: write 'OFF\\n', the counts line, one 'x y z' line per "
            "vertex, and one '3 a b c' line per face.",
        ),
        diagnoses=WRITE_DIAGNOSES,
    ),
    Exercise(
        "one_ring",
        reference=lambda faces, n_vertices: one_ring(faces, n_vertices),
        random_cases=_one_ring_unseen,
        cases=_one_ring_cases,
        compare=_compare_rings,
        hints=(
            "in each face, face[i] and face[(i + 1) % len(face)] are neighbours: add each to the "
            "other's set (both ways).",
            "for face in faces: for i in range(len(face)): a, b = face[i], face[(i + 1) % len(face)]; "
            "add b to ring a and a to ring b; return [np.array(sorted(r)) for r in rings].",
        ),
        diagnoses=RING_DIAGNOSES,
    ),
)

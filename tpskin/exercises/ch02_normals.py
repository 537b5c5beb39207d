"""Exercises of 02-normals: face normals, and the lecture's mean of face normals at each vertex."""

import numpy as np

from ..assets import cube, icosphere, tetrahedron
from ..exercise_spec import Case, Exercise, looks_like
from ..normals import face_normals, vertex_normals
from . import _random


def _face_normals_cases():
    tet, box = tetrahedron(), cube()
    ico = icosphere(1)
    small_and_large = np.array(
        [[0, 0, 0], [1e-4, 0, 0], [0, 1e-4, 0], [1e4, 0, 0], [1e4, 0, 1e4], [1e4, 1e4, 0]],
        dtype=float,
    )
    flat = np.array([[0, 0, 0], [1, 1, 1], [2, 2, 2], [0, 0, 1]], dtype=float)
    return [
        Case("the lecture's tetrahedron (the face in z = 0 looks down)", (tet.vertices, tet.faces)),
        Case(
            "the lecture's cube as listed: its normals point INTO the cube",
            (box.vertices, box.faces),
        ),
        Case(
            "a tiny and a huge triangle: unit normals whatever the size",
            (small_and_large, np.array([[0, 1, 2], [3, 4, 5]])),
        ),
        Case(
            "degenerate faces (a repeated vertex, three aligned points): zero, not NaN",
            (flat, np.array([[0, 3, 0], [0, 1, 2], [0, 1, 3]])),
        ),
        Case("an icosphere (80 faces)", (ico.vertices, ico.faces)),
    ]


def _crosses(vertices, faces):
    v, f = np.asarray(vertices, dtype=float), np.asarray(faces)
    return np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])


def _nan_where_zero(case, expected, got):
    got = np.asarray(got, dtype=float)
    zero_rows = np.all(expected == 0, axis=1)
    nan_rows = np.any(np.isnan(got), axis=1)
    if np.any(nan_rows) and np.all(zero_rows[nan_rows]):
        return (
            "NaN where the answer is the zero vector: 0 / 0 is NaN; divide only the rows of "
            "non-zero length (np.divide(n, length, out=np.zeros_like(n), where=length > 0))"
        )
    return None


def _not_unit(says):
    def diagnose(case, expected, got):
        got = np.asarray(got, dtype=float)
        lengths = np.linalg.norm(got, axis=1)
        wanted = np.linalg.norm(expected, axis=1) > 0
        if got.shape == expected.shape and np.any(np.abs(lengths[wanted] - 1) > 1e-6):
            k = int(np.flatnonzero(wanted & (np.abs(lengths - 1) > 1e-6))[0])
            return f"row {k} has length {lengths[k]:.4g}, not 1: {says}"
        return None

    return diagnose


def _by_global_norm(expected, vertices, faces):
    n = _crosses(vertices, faces)
    return n / np.linalg.norm(n)


FACE_DIAGNOSES = (
    looks_like(
        lambda n, vertices, faces: -n,
        "every normal points the other way: (b − a) × (c − a), in this order (the right-hand "
        "rule along a → b → c)",
    ),
    _nan_where_zero,
    looks_like(
        _by_global_norm,
        "every row was divided by the norm of the whole array: take the norm of each row, "
        "np.linalg.norm(n, axis=1, keepdims=True)",
    ),
    _not_unit("divide each normal by its length"),
)


def _area_weighted(expected, vertices, faces):
    return vertex_normals(vertices, faces, "area")


def _sum_of_normals(expected, vertices, faces):
    f = np.asarray(faces)
    total = np.zeros((len(vertices), 3))
    np.add.at(total, f.ravel(), np.repeat(face_normals(vertices, f), 3, axis=0))
    return total


def _mean_of_normals(expected, vertices, faces):
    f = np.asarray(faces)
    count = np.bincount(f.ravel(), minlength=len(vertices))[:, None]
    total = _sum_of_normals(expected, vertices, f)
    return np.divide(total, count, out=np.zeros_like(total), where=count > 0)


VERTEX_DIAGNOSES = (
    looks_like(
        _area_weighted,
        "this is the area-weighted normal (the sum of the unnormalised cross products): the "
        "lecture's formula, « faux mais répandue », adds the UNIT face normals n_i",
    ),
    looks_like(
        lambda n, vertices, faces: -n,
        "every normal points the other way: check the face normals' order, (b − a) × (c − a)",
    ),
    _nan_where_zero,
    looks_like(
        _mean_of_normals,
        "this is the average (the sum divided by the number of faces): the lecture divides the "
        "sum by its norm, so that n_k has length 1",
    ),
    looks_like(
        _sum_of_normals,
        "this is the sum of the face normals: divide each row by its length",
    ),
    _not_unit("normalise each row of the sum"),
)


def _vertex_normals_mean_cases():
    ico = icosphere(0)
    tet = tetrahedron()
    outward, inward = cube(outward=True), cube()
    with_lonely = np.concatenate([tet.vertices, [[2.0, 2.0, 2.0]]])
    back_to_back = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], dtype=float)
    return [
        Case(
            "the icosahedron: the normals are the unit positions",
            (ico.vertices, ico.faces),
            expected=ico.vertices,
        ),
        Case("the cube turned outward, cube(outward=True)", (outward.vertices, outward.faces)),
        Case(
            "the lecture's cube as listed: the normals point inside",
            (inward.vertices, inward.faces),
        ),
        Case("a vertex used by no face gets (0, 0, 0), not NaN", (with_lonely, tet.faces)),
        Case(
            "a triangle glued to its reverse: the normals cancel, zero vectors",
            (back_to_back, np.array([[0, 1, 2], [0, 2, 1]])),
        ),
        Case(
            "a big and a small face around a vertex: each counts once, whatever its area",
            _big_and_small_faces(),
        ),
    ]


def _big_and_small_faces():
    """Two faces sharing the edge 0-1, one 100 times larger, folded by 90 degrees."""
    vertices = np.array([[0, 0, 0], [1, 0, 0], [0, 10, 0], [0, 0, 0.1]], dtype=float)
    return vertices, np.array([[0, 1, 2], [0, 3, 1]])


# ------------------------------------------------------------------------ cases not seen
def _face_normals_unseen(rng):
    cases = []
    for scale in (1.0, 1e-3, 1e3):
        n_vertices = int(rng.integers(4, 9))
        vertices = rng.normal(size=(n_vertices, 3)) * scale
        faces = _random.triangles(rng, n_vertices, int(rng.integers(2, 7)))
        cases.append(Case(f"{len(faces)} random triangles, size ~{scale:g}", (vertices, faces)))
    a, b = (int(k) for k in rng.choice(len(vertices), size=2, replace=False))
    with_flat = np.concatenate([faces, [[a, b, a]]])
    cases.append(
        Case("random triangles and a degenerate one (a repeated vertex)", (vertices, with_flat))
    )
    return cases


def _bumpy(mesh, rng):
    """The mesh's vertices moved at random (a bumpy closed surface), turned and shifted."""
    vertices = mesh.vertices * rng.uniform(0.8, 1.2, size=(len(mesh.vertices), 1))
    return vertices @ _random.rotations(rng, 1)[0].T + rng.normal(size=3), mesh.faces


def _vertex_normals_mean_unseen(rng):
    vertices, faces = _bumpy(icosphere(0), rng)
    open_part = faces[np.sort(rng.choice(len(faces), size=8, replace=False))]
    with_lonely = np.concatenate([vertices, rng.normal(size=(1, 3))])
    box_vertices, box_faces = _bumpy(cube(outward=True), rng)
    return [
        Case("a bumpy icosahedron, turned and moved", (vertices, faces)),
        Case("8 of its 20 faces and a vertex used by no face", (with_lonely, open_part)),
        Case("a bumpy cube, turned and moved", (box_vertices, box_faces)),
    ]


#: This chapter's exercises, collected by `tpskin.exercises`.
EXERCISES = (
    Exercise(
        "face_normals",
        reference=lambda vertices, faces: face_normals(vertices, faces),
        random_cases=_face_normals_unseen,
        cases=_face_normals_cases,
        hints=(
            "a = vertices[faces[:, 0]] is the first corner of every face (one row each); "
            "np.cross(b - a, c - a) works row by row.",
            "the length of every row is np.linalg.norm(n, axis=1, keepdims=True); divide by it "
            "only where it is > 0: np.divide(n, length, out=np.zeros_like(n), where=length > 0).",
            "a, b, c = (vertices[faces[:, k]] for k in range(3)); n = np.cross(b - a, c - a); "
            "return n divided by its row lengths as above (float arrays).",
        ),
        diagnoses=FACE_DIAGNOSES,
        picture="face normals",
    ),
    Exercise(
        "vertex_normals_mean",
        reference=lambda vertices, faces: vertex_normals(vertices, faces, "uniform"),
        random_cases=_vertex_normals_mean_unseen,
        cases=_vertex_normals_mean_cases,
        hints=(
            "go through the faces once: face i adds its UNIT normal n_i (your face_normals) to the "
            "rows of its three vertices.",
            "total = np.zeros((len(vertices), 3)); for i, face in enumerate(faces): for k in face: "
            "total[k] += normals[i].",
            "then normalise every row of total as in face_normals, leaving the rows of length 0 "
            "at zero.",
        ),
        diagnoses=VERTEX_DIAGNOSES,
        picture="vertex normals",
    ),
)

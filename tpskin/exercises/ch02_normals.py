"""Exercises of 02-normals: face normals, and the lecture's mean of face normals at each vertex."""

import numpy as np

from ..assets import cube, icosphere, tetrahedron
from ..checks import Case, Exercise
from ..normals import face_normals, vertex_normals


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
    ]


#: This chapter's exercises, collected by `tpskin.exercises`.
EXERCISES = (
    Exercise(
        "face_normals",
        reference=lambda vertices, faces: face_normals(vertices, faces),
        cases=_face_normals_cases,
        hint="a, b, c = vertices[faces[:, 0]], vertices[faces[:, 1]], vertices[faces[:, 2]]; "
        "n = np.cross(b - a, c - a); divide each row by its np.linalg.norm(..., axis=1, "
        "keepdims=True), except where it is 0.",
    ),
    Exercise(
        "vertex_normals_mean",
        reference=lambda vertices, faces: vertex_normals(vertices, faces, "uniform"),
        cases=_vertex_normals_mean_cases,
        hint="start from zeros((n_vertices, 3)); for each face i and each of its three vertices k "
        "add the face normal n_i to row k; then divide each row by its length, leaving rows of "
        "length 0 at zero.",
    ),
)

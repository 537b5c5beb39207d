"""Exercise of 00-start-here: a warm-up that shows how checks work."""

import numpy as np

from ..exercise_spec import Case, Exercise, close, looks_like


def triangle_area(a, b, c):
    """Area of the triangle (a, b, c): half the norm of (b - a) x (c - a)."""
    a, b, c = (np.asarray(p, dtype=np.float64) for p in (a, b, c))
    return 0.5 * float(np.linalg.norm(np.cross(b - a, c - a)))


def _cross(a, b, c):
    a, b, c = (np.asarray(p, dtype=np.float64) for p in (a, b, c))
    return np.cross(b - a, c - a)


def _the_vector(case, expected, got):
    """The student returned the vector (b - a) x (c - a) (or its half), not a length."""
    cross = _cross(*case.args)
    if np.shape(got) == (3,) and (close(got, cross) or close(got, 0.5 * cross)):
        return (
            "this is the vector (b − a) × (c − a) itself: the area is half its length, "
            "0.5 * np.linalg.norm(...)"
        )
    return None


DIAGNOSES = (
    _the_vector,
    looks_like(
        lambda area, a, b, c: 2 * area,
        "this is twice the area: |(b − a) × (c − a)| is the area of the parallelogram; take half",
    ),
    looks_like(
        lambda area, a, b, c: 0.5 * float(_cross(a, b, c) @ _cross(a, b, c)),
        "this is half the squared length: np.linalg.norm takes the square root, a @ a does not",
    ),
    looks_like(
        lambda area, a, b, c: 0.5 * float(np.sum(_cross(a, b, c))),
        "this is half the sum of the cross product's coordinates: its length is np.linalg.norm",
    ),
)


def _unseen(rng):
    """Triangles the student has not seen: random corners, one far from the origin, one tiny."""
    far = rng.normal(size=(3, 3)) + rng.normal(size=3) * 100
    tiny = rng.normal(size=(3, 3)) * 1e-3
    return [
        Case(label, tuple(p.tolist() for p in corners))
        for label, corners in [
            ("a random triangle", rng.normal(size=(3, 3))),
            ("a random triangle far from the origin", far),
            ("a small random triangle", tiny),
        ]
    ]


#: This chapter's exercises, collected by `tpskin.exercises`.
EXERCISES = (
    Exercise(
        "triangle_area",
        reference=triangle_area,
        random_cases=_unseen,
        cases=lambda: [
            Case("right triangle in the xy-plane", ([0, 0, 0], [1, 0, 0], [0, 1, 0])),
            Case("a face of the lecture's tetrahedron", ([1, 0, 0], [0, 1, 0], [0, 0, 1])),
            Case("a flat (degenerate) triangle", ([0, 0, 0], [1, 1, 1], [2, 2, 2])),
            Case("a large triangle far from the origin", ([1e3, 0, 5], [1e3, 2, 5], [1e3, 0, 9])),
        ],
        hints=(
            "np.cross(b - a, c - a) is a vector whose length is twice the area.",
            "area = 0.5 * float(np.linalg.norm(np.cross(b - a, c - a))), with a, b, c as float arrays.",
        ),
        diagnoses=DIAGNOSES,
    ),
)

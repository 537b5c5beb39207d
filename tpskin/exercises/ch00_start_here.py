"""Exercise of 00-start-here: a warm-up that shows how checks work."""

import numpy as np

from ..checks import Case, Exercise


def triangle_area(a, b, c):
    """Area of the triangle (a, b, c): half the norm of (b - a) x (c - a)."""
    a, b, c = (np.asarray(p, dtype=np.float64) for p in (a, b, c))
    return 0.5 * float(np.linalg.norm(np.cross(b - a, c - a)))


#: This chapter's exercises, collected by `tpskin.exercises`.
EXERCISES = (
    Exercise(
        "triangle_area",
        reference=triangle_area,
        cases=lambda: [
            Case("right triangle in the xy-plane", ([0, 0, 0], [1, 0, 0], [0, 1, 0])),
            Case("a face of the lecture's tetrahedron", ([1, 0, 0], [0, 1, 0], [0, 0, 1])),
            Case("a flat (degenerate) triangle", ([0, 0, 0], [1, 1, 1], [2, 2, 2])),
            Case("a large triangle far from the origin", ([1e3, 0, 5], [1e3, 2, 5], [1e3, 0, 9])),
        ],
        hint="np.cross(b - a, c - a) is a vector whose length is twice the area.",
    ),
)

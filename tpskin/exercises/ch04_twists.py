"""Exercises of 04-twists: the lecture's twist loop and local transforms by segmentation."""

import numpy as np

from ..assets import arm
from ..deformers import labels_by_plane, segment_transform, twist
from ..exercise_spec import Case, Exercise, looks_like
from ..rotations import rotation, rotation_matrix, translation
from . import _random


# ------------------------------------------------------------------------------------------ twist
def _lecture_twist(points, time):
    """The lecture's loop: each point turns about x by the angle x[0] * pi * time."""
    return twist(points, axis=(1.0, 0.0, 0.0), rate=np.pi * time)


def _square_bar():
    """A square bar along x, from x = 0 to 2 (4 vertices per ring, 11 rings, capped): a Mesh."""
    return arm(4, 11, length=2.0, radius=0.3)


def _twist_cases():
    bar = _square_bar()
    row = np.array([[0.0, 1.0, 0.0], [0.5, 1.0, 0.0], [1.0, 1.0, 0.0]])
    return [
        Case("time = 0.5: the point at x = 1 turns a quarter turn, y -> z", (row, 0.5)),
        Case("time = 0 leaves every point in place", (row, 0.0)),
        Case(
            "points at negative x turn the other way",
            (np.array([[-1.0, 0.0, 1.0], [-0.5, 1.0, 1.0]]), 0.5),
        ),
        Case(
            "points on the x axis never move",
            (np.array([[0.0, 0.0, 0.0], [1.3, 0.0, 0.0], [2.0, 0.0, 0.0]]), 0.8),
        ),
        Case(
            "a square bar from x = 0 to 2 at time = 1 (its far end turns a full turn)",
            (bar.vertices, 1.0),
            faces=bar.faces,
        ),
    ]


# ------------------------------------------------------------------------------ segment_transform
def _segment_transform_cases():
    column = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, 2.0]])
    limb_mesh = arm(8, 9)  # a small arm along x, elbow at x = 1
    limb = limb_mesh.vertices
    elbow = labels_by_plane(limb, point=(1.0, 0.0, 0.0), normal=(1.0, 0.0, 0.0))
    return [
        Case(
            "lift the top of a column (label 0), leave the rest (label -1)",
            (column, np.array([-1, -1, 0]), np.array([translation([0.0, 0.0, 10.0])])),
        ),
        Case(
            "every point unlabelled (-1): nothing moves",
            (column, np.array([-1, -1, -1]), np.array([translation([5.0, 0.0, 0.0])])),
        ),
        Case(
            "two parts, two transforms (and one point left alone)",
            (
                np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 1.0, 1.0]]),
                np.array([0, 1, -1, 0]),
                np.array([translation([0.0, 0.0, 1.0]), rotation([0.0, 0.0, 1.0], np.pi / 2)]),
            ),
        ),
        Case(
            "a small arm: the forearm turns 60 degrees about the elbow",
            (
                limb,
                elbow,
                np.array([rotation([0.0, -1.0, 0.0], np.pi / 3, center=[1.0, 0.0, 0.0])]),
            ),
            faces=limb_mesh.faces,
        ),
    ]


def _turned(points, angles, *, axis=(1.0, 0.0, 0.0), transposed=False):
    """Each row x turned about ``axis`` by its own angle (``x @ R`` instead of ``R x`` if asked)."""
    x = np.asarray(points, dtype=np.float64)
    R = rotation_matrix(np.tile(axis, (len(x), 1)), np.asarray(angles, dtype=np.float64))
    if transposed:
        R = np.swapaxes(R, 1, 2)
    return np.einsum("kij,kj->ki", R, x)


def _angles(points, time):
    return np.asarray(points, dtype=np.float64)[:, 0] * np.pi * time


TWIST_DIAGNOSES = (
    looks_like(
        lambda new, x, time: _turned(x, _angles(x, time), transposed=True),
        "every point turned the other way: for a row x, R x is R @ x (or x @ R.T), not x @ R",
    ),
    looks_like(
        lambda new, x, time: _turned(x, np.asarray(x)[:, 0] * 180.0 * time),
        "the angle is in degrees (x[0] * 180 * time): rotation_matrix takes radians, "
        "x[0] * np.pi * time",
    ),
    looks_like(
        lambda new, x, time: _turned(x, np.full(len(x), np.pi * time)),
        "every point turned by the same angle pi * time: the lecture's angle grows along the bar, "
        "x[0] * pi * time",
    ),
    looks_like(
        lambda new, x, time: _turned(x, _angles(x, time), axis=(0.0, 0.0, 1.0)),
        "the points turned about z: the lecture twists about x, Vec(1, 0, 0)",
    ),
    looks_like(
        lambda new, x, time: np.zeros_like(new),
        "every point is at the origin: fill the new array (new[k] = R @ x), or start from a copy",
    ),
)


def _moved(points, labels, transforms, *, everywhere=False, linear_only=False, rows=False):
    x = np.array(points, dtype=np.float64)
    labels = np.asarray(labels)
    for i in range(len(x)):
        if labels[i] >= 0 or everywhere:
            M = np.asarray(transforms[labels[i]], dtype=np.float64)
            R = M[:3, :3]
            t = 0.0 if linear_only else M[:3, 3]
            x[i] = (x[i] @ R if rows else R @ x[i]) + t
    return x


SEGMENT_DIAGNOSES = (
    looks_like(
        lambda new, x, labels, M: _moved(x, labels, M, everywhere=True),
        "the points labelled −1 moved too: transforms[-1] is the LAST matrix in Python; "
        "leave the points with labels[i] < 0 where they are",
    ),
    looks_like(
        lambda new, x, labels, M: _moved(x, labels, M, linear_only=True),
        "the translation is missing: use the whole 4×4 matrix on [x, y, z, 1], not only its "
        "3×3 block (and not [x, y, z, 0])",
    ),
    looks_like(
        lambda new, x, labels, M: _moved(x, labels, M, rows=True),
        "the rotation part is transposed: for a row x, M x is M @ [x, 1] (or x @ R.T + t), "
        "not x @ R",
    ),
)


# ------------------------------------------------------------------------ cases not seen
def _twist_unseen(rng):
    return [
        Case(
            "random points from x = -1 to 2, a random time",
            (
                rng.uniform([-1.0, -1.0, -1.0], [2.0, 1.0, 1.0], size=(int(rng.integers(3, 9)), 3)),
                float(rng.uniform(-1.0, 1.5)),
            ),
        )
        for _ in range(3)
    ]


def _segment_transform_unseen(rng):
    cases = []
    for n_parts in (1, 2, 3):
        n_points = int(rng.integers(4, 10))
        cases.append(
            Case(
                f"random points, {n_parts} random rigid motion(s), random labels (-1: left alone)",
                (
                    rng.normal(size=(n_points, 3)),
                    rng.integers(-1, n_parts, size=n_points),
                    _random.rigid_transforms(rng, n_parts),
                ),
            )
        )
    return cases


#: This chapter's exercises, collected by `tpskin.exercises`.
EXERCISES = (
    Exercise(
        "twist",
        reference=_lecture_twist,
        random_cases=_twist_unseen,
        cases=_twist_cases,
        hints=(
            "translate the loop line by line: each of its four lines is one line of Python.",
            "mesh.get_vertex(k) is points[k]; mesh.set_vertex(k, R*x) writes new[k] = R @ x into a "
            "new array (start from np.zeros_like(points), float).",
        ),
        diagnoses=TWIST_DIAGNOSES,
        inputs_unchanged=True,
        picture="points",
    ),
    Exercise(
        "segment_transform",
        reference=segment_transform,
        random_cases=_segment_transform_unseen,
        cases=_segment_transform_cases,
        hints=(
            "a 4×4 matrix acts on the homogeneous point [x, y, z, 1] = np.append(x, 1.0); keep the "
            "first three numbers of M @ [x, y, z, 1].",
            "new = np.array(points, dtype=float); for i in range(len(new)): if labels[i] >= 0: "
            "new[i] = (transforms[labels[i]] @ np.append(new[i], 1.0))[:3].",
        ),
        diagnoses=SEGMENT_DIAGNOSES,
        inputs_unchanged=True,
        picture="points",
    ),
)

"""Exercises of 04-twists: the lecture's twist loop and local transforms by segmentation."""

import numpy as np

from ..assets import arm
from ..checks import Case, Exercise
from ..deformers import labels_by_plane, segment_transform, twist
from ..rotations import rotation, translation


# ------------------------------------------------------------------------------------------ twist
def _lecture_twist(points, time):
    """The lecture's loop: each point turns about x by the angle x[0] * pi * time."""
    return twist(points, axis=(1.0, 0.0, 0.0), rate=np.pi * time)


def _square_bar():
    """A square bar along x, from x = 0 to 2 (4 vertices per ring, 11 rings, capped)."""
    return arm(4, 11, length=2.0, radius=0.3).vertices


def _twist_cases():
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
            (_square_bar(), 1.0),
        ),
    ]


# ------------------------------------------------------------------------------ segment_transform
def _segment_transform_cases():
    column = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, 2.0]])
    limb = arm(8, 9).vertices  # a small arm along x, elbow at x = 1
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
        ),
    ]


#: This chapter's exercises, collected by `tpskin.exercises`.
EXERCISES = (
    Exercise(
        "twist",
        reference=_lecture_twist,
        cases=_twist_cases,
        hint="one vertex at a time: angle = x[0] * np.pi * time, "
        "R = tpskin.rotation_matrix([1, 0, 0], angle), new[k] = R @ x; "
        "write into a new array, not into points.",
    ),
    Exercise(
        "segment_transform",
        reference=segment_transform,
        cases=_segment_transform_cases,
        hint="start from a copy of the points; for every i with labels[i] >= 0: "
        "M = transforms[labels[i]], x' = (M @ [x, y, z, 1])[:3] (np.append(x, 1.0)).",
    ),
)

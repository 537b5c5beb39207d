"""Exercises of 03-rotations: the lecture's R(n, phi), the centred rotation, and slerp."""

import numpy as np

from ..checks import Case, Exercise, Mismatch
from ..quaternions import quaternion_from_axis_angle, quaternion_slerp
from ..rotations import apply_transform, rotation, rotation_matrix


# ------------------------------------------------------------------------------- rotation_matrix
def _scipy_rotation_matrix(axis, angle):
    """The same rotation computed by an independent library (scipy), as a cross-check."""
    from scipy.spatial.transform import Rotation

    n = np.asarray(axis, dtype=np.float64)
    return Rotation.from_rotvec(angle * n / np.linalg.norm(n)).as_matrix()


def _rotation_matrix_cases():
    return [
        Case("a quarter turn about z sends x to y", ([0.0, 0.0, 1.0], np.pi / 2)),
        Case(
            "a third of a turn about the diagonal [1, 1, 1] cycles the axes",
            ([1.0, 1.0, 1.0], 2 * np.pi / 3),
        ),
        Case(
            "an axis that is not unit length: [0, 0, 2] means z (and a negative angle)",
            ([0.0, 0.0, 2.0], -0.3),
        ),
        Case(
            "a tilted axis [2, -1, 3], 0.7 rad (where the slide's typo shows)",
            ([2.0, -1.0, 3.0], 0.7),
        ),
        Case(
            "scipy's Rotation.from_rotvec agrees (axis [1, 2, -0.5], -2 rad)",
            ([1.0, 2.0, -0.5], -2.0),
            expected=_scipy_rotation_matrix([1.0, 2.0, -0.5], -2.0),
        ),
    ]


# ---------------------------------------------------------------------------------- rotate_about
def _rotate_about(points, axis, angle, center):
    return apply_transform(rotation(axis, angle, center=center), points)


def _rotate_about_cases():
    cube = np.array(
        [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 0], [1, 0, 1], [0, 1, 1], [1, 1, 1]],
        dtype=np.float64,
    )
    axis = np.array([1.0, 1.0, 0.0])
    on_axis = [1.0, 2.0, 3.0] + 2.0 * axis
    return [
        Case(
            "the lecture's cube, a quarter turn about the vertical line through its centre",
            (cube, [0.0, 0.0, 1.0], np.pi / 2, [0.5, 0.5, 0.5]),
        ),
        Case(
            "half a turn about the vertical line through (1, 0, 0): the origin goes to (2, 0, 0)",
            (
                np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 5.0]]),
                [0.0, 0.0, 1.0],
                np.pi,
                [1.0, 0.0, 0.0],
            ),
        ),
        Case(
            "the centre and the other points of the axis do not move",
            (np.array([[1.0, 2.0, 3.0], on_axis]), axis, 1.0, [1.0, 2.0, 3.0]),
        ),
        Case(
            "centre at the origin: a plain rotation x' = R x",
            (cube, [1.0, 2.0, -0.5], -2.0, [0.0, 0.0, 0.0]),
        ),
        Case(
            "a tilted axis through a centre far from the origin",
            (cube + [10.0, -4.0, 2.0], [0.0, 1.0, 1.0], 0.8, [10.5, -3.5, 2.5]),
        ),
    ]


# ------------------------------------------------------------------------------------------ slerp
def _slerp(q0, q1, t):
    return quaternion_slerp(q0, q1, t)


def _same_rotation(expected, got):
    """Quaternions are compared up to sign: q and -q are one rotation."""
    exp = np.asarray(expected, dtype=np.float64)
    try:
        arr = np.asarray(got, dtype=np.float64)
    except (TypeError, ValueError):
        raise Mismatch(f"result: expected a quaternion [w, x, y, z], got {got!r}") from None
    if arr.shape != exp.shape:
        raise Mismatch(f"result: expected shape {exp.shape}, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise Mismatch(f"result: contains NaN or infinite values: {np.round(arr, 4).tolist()}")
    norm = float(np.linalg.norm(arr))
    if abs(norm - 1.0) > 1e-7:
        raise Mismatch(f"result: not a unit quaternion (norm {norm:.6g}); normalise it")
    if min(np.linalg.norm(arr - exp), np.linalg.norm(arr + exp)) > 1e-7:
        raise Mismatch(
            f"result: expected ±{np.round(exp, 4).tolist()}, got {np.round(arr, 4).tolist()}"
        )


def _slerp_cases():
    identity = np.array([1.0, 0.0, 0.0, 0.0])
    quarter_z = quaternion_from_axis_angle([0, 0, 1], np.pi / 2)
    a = quaternion_from_axis_angle([1, 0, 0], 0.4)
    b = quaternion_from_axis_angle([0, 1, 1], 2.0)
    return [
        Case(
            "halfway from the identity to a quarter turn about z: an eighth of a turn",
            (identity, quarter_z, 0.5),
        ),
        Case("t = 1 gives the end rotation", (a, b, 1.0)),
        Case("a third of the way between two tilted rotations", (a, b, 1 / 3)),
        Case("the shorter way round: the end given as -q (w < 0)", (identity, -quarter_z, 0.5)),
        Case(
            "the same half turn about x at both ends: alpha = 0, beware of dividing by sin(alpha)",
            (np.array([0.0, 1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0, 0.0]), 0.5),
        ),
    ]


#: This chapter's exercises, collected by `tpskin.exercises`.
EXERCISES = (
    Exercise(
        "rotation_matrix",
        reference=rotation_matrix,
        cases=_rotation_matrix_cases,
        hint="normalise the axis first; with c = cos(angle), s = sin(angle), C = 1 - c fill the "
        "slide's nine entries, with -n_y * s (not -n_x * s) in the bottom-left one.",
    ),
    Exercise(
        "rotate_about",
        reference=_rotate_about,
        cases=_rotate_about_cases,
        hint="x' = R (x - x0) + x0: subtract the centre, rotate (rows: points @ R.T), "
        "add the centre back.",
    ),
    Exercise(
        "slerp",
        reference=_slerp,
        cases=_slerp_cases,
        compare=_same_rotation,
        hint="if q0 . q1 < 0 use -q1 (the shorter way); alpha = arccos(q0 . q1) clipped to [-1, 1]; "
        "when alpha is tiny, fall back to (1 - t) q0 + t q1, normalised.",
    ),
)

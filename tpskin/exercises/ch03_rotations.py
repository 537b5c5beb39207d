"""Exercises of 03-rotations: the lecture's R(n, phi), the centred rotation, and slerp."""

import numpy as np

from ..exercise_spec import Case, Exercise, Mismatch, looks_like
from ..quaternions import quaternion_from_axis_angle, quaternion_slerp
from ..rotations import apply_transform, rotation, rotation_matrix
from . import _random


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


def _slide_matrix(axis, angle, *, normalise=True, swap=False, typo=False):
    """The slide's nine entries, optionally with its mistakes (no normalisation, cos/sin, typo)."""
    n = np.asarray(axis, dtype=np.float64)
    nx, ny, nz = n / np.linalg.norm(n) if normalise else n
    c, s = np.cos(angle), np.sin(angle)
    if swap:
        c, s = s, c
    C = 1.0 - c
    bottom_left = nx * nz * C - (nx if typo else ny) * s
    return np.array(
        [
            [c + nx * nx * C, nx * ny * C - nz * s, nx * nz * C + ny * s],
            [nx * ny * C + nz * s, c + ny * ny * C, ny * nz * C - nx * s],
            [bottom_left, ny * nz * C + nx * s, c + nz * nz * C],
        ]
    )


IN_DEGREES = "the angle was converted as if in degrees: it is already in radians, use it as it is"
TO_DEGREES = "the angle was turned into degrees: np.cos and np.sin take radians"

ROTATION_DIAGNOSES = (
    looks_like(
        lambda R, axis, angle: R.T,
        "this looks like R transposed (Rᵀ is the rotation by −φ): check the signs of the sin φ "
        "terms, − n_z s is in row 1, column 2",
    ),
    looks_like(
        lambda R, axis, angle: _slide_matrix(axis, angle, typo=True),
        "the slide's typo: the bottom-left entry is n_x n_z C − n_y s, not − n_x s",
    ),
    looks_like(
        lambda R, axis, angle: _slide_matrix(axis, angle, normalise=False),
        "the axis is not normalised: the formula needs a unit n, divide the axis by its length",
    ),
    looks_like(lambda R, axis, angle: _slide_matrix(axis, np.radians(angle)), IN_DEGREES),
    looks_like(lambda R, axis, angle: _slide_matrix(axis, np.degrees(angle)), TO_DEGREES),
    looks_like(
        lambda R, axis, angle: _slide_matrix(axis, angle, swap=True),
        "cos φ and sin φ are swapped: c = np.cos(angle), s = np.sin(angle)",
    ),
    looks_like(
        lambda R, axis, angle: R + _c_for_C(axis, angle),
        "C is 1 − cos φ, not cos φ (the diagonal is c + n_x² C, with C = 1 − c)",
    ),
)


def _c_for_C(axis, angle):
    """What changes when C = cos(angle) is used instead of 1 - cos(angle): (2c - 1) n nᵀ."""
    n = np.asarray(axis, dtype=np.float64)
    n = n / np.linalg.norm(n)
    return (2 * np.cos(angle) - 1) * np.outer(n, n)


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


def _rotated(points, axis, angle, center, *, before, after, transposed=False):
    R = rotation_matrix(axis, angle)
    x = np.asarray(points, dtype=np.float64)
    c = np.asarray(center, dtype=np.float64)
    return (x - before * c) @ (R if transposed else R.T) + after * c


ROTATE_ABOUT_DIAGNOSES = (
    looks_like(
        lambda x, p, n, a, c: _rotated(p, n, a, c, before=0, after=0),
        "this is the rotation about the origin: centre it, x' = R (x − x0) + x0 (T R T⁻¹)",
    ),
    looks_like(
        lambda x, p, n, a, c: _rotated(p, n, a, c, before=1, after=0),
        "the centre was moved to the origin but not back: add x0 after rotating (the T of T R T⁻¹)",
    ),
    looks_like(
        lambda x, p, n, a, c: _rotated(p, n, a, c, before=0, after=1),
        "x0 was added without being subtracted first: x' = R (x − x0) + x0",
    ),
    looks_like(
        lambda x, p, n, a, c: _rotated(p, n, a, c, before=-1, after=-1),
        "the translations are the wrong way round (T⁻¹ R T): subtract x0 before rotating, add it "
        "after",
    ),
    looks_like(
        lambda x, p, n, a, c: _rotated(p, n, a, c, before=1, after=1, transposed=True),
        "the points turned by −φ: with points as rows, R x is points @ R.T, not points @ R",
    ),
    looks_like(
        lambda x, p, n, a, c: _rotated(p, n, np.radians(a), c, before=1, after=1), IN_DEGREES
    ),
    looks_like(
        lambda x, p, n, a, c: _rotated(p, n, np.degrees(a), c, before=1, after=1), TO_DEGREES
    ),
)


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


def _up_to_sign(got, candidate):
    try:
        got = np.asarray(got, dtype=np.float64)
        candidate = np.asarray(candidate, dtype=np.float64)
    except (TypeError, ValueError):
        return False
    return got.shape == candidate.shape and (
        np.allclose(got, candidate, atol=1e-7) or np.allclose(got, -candidate, atol=1e-7)
    )


def _same_direction(got, candidate):
    """Equal up to sign once both are normalised (a slip shows whether or not it was normalised)."""
    try:
        got = np.asarray(got, dtype=np.float64)
        return _up_to_sign(
            got / np.linalg.norm(got), np.asarray(candidate) / np.linalg.norm(candidate)
        )
    except (TypeError, ValueError, ZeroDivisionError):
        return False


def _slerp_formula(q0, q1, t, *, flip=True, alpha_factor=1.0, normalise=True):
    q0, q1 = np.asarray(q0, dtype=np.float64), np.asarray(q1, dtype=np.float64)
    d = float(np.dot(q0, q1))
    if flip and d < 0:
        q1, d = -q1, -d
    alpha = alpha_factor * np.arccos(np.clip(d, -1.0, 1.0))
    q = (np.sin((1 - t) * alpha) * q0 + np.sin(t * alpha) * q1) / np.sin(alpha)
    return q / np.linalg.norm(q) if normalise else q


def _lerp(q0, q1, t, *, normalise):
    q0, q1 = np.asarray(q0, dtype=np.float64), np.asarray(q1, dtype=np.float64)
    if np.dot(q0, q1) < 0:
        q1 = -q1
    q = (1 - t) * q0 + t * q1
    return q / np.linalg.norm(q) if normalise else q


def _divided_by_zero(case, expected, got):
    q0, q1, _ = case.args
    if not np.all(np.isfinite(np.asarray(got, dtype=float))) and abs(np.dot(q0, q1)) > 1 - 1e-12:
        return (
            "q0 = ±q1, so alpha = 0 and sin(alpha) = 0: when alpha is tiny, blend linearly and "
            "normalise instead of dividing by sin(alpha)"
        )
    return None


SLERP_DIAGNOSES = (
    _divided_by_zero,
    looks_like(
        lambda q, q0, q1, t: _slerp_formula(q0, q1, t, flip=False),
        "this goes the long way round: when q0 · q1 < 0 use −q1 (the same rotation, the shorter arc)",
        same=_up_to_sign,
    ),
    looks_like(
        lambda q, q0, q1, t: _slerp_formula(q0, q1, 1 - t),
        "t and 1 − t are swapped: t = 0 must give q0, t = 1 gives q1",
        same=_up_to_sign,
    ),
    looks_like(
        lambda q, q0, q1, t: _slerp_formula(q0, q1, t, alpha_factor=2.0),
        "alpha was doubled: cos(alpha) = q0 · q1 makes alpha HALF the angle between the rotations "
        "(a quaternion holds cos(φ/2), sin(φ/2) n), use it as it is",
        same=_same_direction,
    ),
    looks_like(
        lambda q, q0, q1, t: _lerp(q0, q1, t, normalise=False),
        "this is the straight blend (1 − t) q0 + t q1: it cuts through the sphere; slerp follows it "
        "with the sines of the formula",
        same=_up_to_sign,
    ),
    looks_like(
        lambda q, q0, q1, t: _lerp(q0, q1, t, normalise=True),
        "this is nlerp, the normalised straight blend: the right path but not at constant speed; "
        "use the sines of the formula",
        same=_up_to_sign,
    ),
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


# ------------------------------------------------------------------------ cases not seen
def _rotation_matrix_unseen(rng):
    return [
        Case(
            "a random axis (not of unit length), a random angle",
            ((rng.normal(size=3) * length).tolist(), float(rng.uniform(-np.pi, np.pi))),
        )
        for length in rng.uniform(0.3, 3.0, size=3)
    ]


def _rotate_about_unseen(rng):
    return [
        Case(
            "random points, a random axis through a random centre",
            (
                rng.normal(size=(int(rng.integers(2, 8)), 3)),
                rng.normal(size=3).tolist(),
                float(rng.uniform(-np.pi, np.pi)),
                (3 * rng.normal(size=3)).tolist(),
            ),
        )
        for _ in range(3)
    ]


def _slerp_unseen(rng):
    cases = []
    for label in ("two random rotations", "two random rotations", "the end given as -q"):
        q0, q1 = _random.unit_quaternions(rng, 2)
        if (q0 @ q1 < 0) != (label == "the end given as -q"):
            q1 = -q1
        cases.append(Case(f"{label}, a random t", (q0, q1, float(rng.uniform(0.05, 0.95)))))
    q = np.zeros(4)  # 0.6² + 0.8² is exactly 1 in floating point: q · q = 1, alpha = 0 exactly
    q[rng.choice(4, size=2, replace=False)] = rng.choice([-1.0, 1.0], size=2) * [0.6, 0.8]
    t = float(rng.uniform(0.05, 0.95))
    cases.append(Case("one rotation at both ends (alpha = 0)", (q, q.copy(), t)))
    return cases


#: This chapter's exercises, collected by `tpskin.exercises`.
EXERCISES = (
    Exercise(
        "rotation_matrix",
        reference=rotation_matrix,
        random_cases=_rotation_matrix_unseen,
        cases=_rotation_matrix_cases,
        hints=(
            "name the pieces once, c = np.cos(angle), s = np.sin(angle), C = 1 - c, and copy the "
            "notebook's matrix entry by entry (not the slide's: its bottom-left entry has a typo).",
            "row 1: c + nx*nx*C, nx*ny*C - nz*s, nx*nz*C + ny*s; row 2: nx*ny*C + nz*s, c + ny*ny*C, "
            "ny*nz*C - nx*s; row 3: nx*nz*C - ny*s, ny*nz*C + nx*s, c + nz*nz*C.",
        ),
        diagnoses=ROTATION_DIAGNOSES,
    ),
    Exercise(
        "rotate_about",
        reference=_rotate_about,
        random_cases=_rotate_about_unseen,
        cases=_rotate_about_cases,
        hints=(
            "three moves: bring the centre to the origin, rotate, move the centre back.",
            "with points as rows, the rotation R x of every row is points @ R.T; numpy broadcasts "
            "points - center over the rows.",
            "R = rotation_matrix(axis, angle); return (points - center) @ R.T + center (as float "
            "arrays).",
        ),
        diagnoses=ROTATE_ABOUT_DIAGNOSES,
        picture="points",
    ),
    Exercise(
        "slerp",
        reference=_slerp,
        random_cases=_slerp_unseen,
        cases=_slerp_cases,
        compare=_same_rotation,
        hints=(
            "alpha = np.arccos(np.clip(d, -1.0, 1.0)) (clip: rounding can push d past 1); the formula's "
            "two sines are then divided by np.sin(alpha).",
            "when alpha < 1e-8, sin(alpha) is 0: return (1 - t) q0 + t q1 divided by its norm "
            "instead.",
            "q = (np.sin((1 - t) * alpha) * q0 + np.sin(t * alpha) * q1) / np.sin(alpha); return "
            "q / np.linalg.norm(q) (a unit quaternion, also after rounding).",
        ),
        diagnoses=SLERP_DIAGNOSES,
    ),
)

"""Exercises of 06-smooth-skinning: the cylindrical distance, the weights, linear blend skinning."""

import numpy as np

from .. import assets
from ..exercise_spec import Case, Exercise, looks_like
from ..rotations import rotation_matrix
from ..skeleton import Skeleton
from ..skinning import linear_blend_skinning
from ..weights import inverse_distance_weights, point_segment_distance, to_sparse
from . import _random
from .ch05_skeleton import arm_skeleton


def _distance_to_one_segment(points, a, b):
    """tpskin's `point_segment_distance` for one segment [a, b]: shape (n_points,)."""
    return point_segment_distance(points, np.asarray(a, dtype=float), np.asarray(b, dtype=float))


def _distance_cases():
    a, b = [0.0, 0.0, 0.0], [2.0, 0.0, 0.0]
    rng = np.random.default_rng(0)
    return [
        Case(
            "points beside the middle of [AB] (0 <= rho <= 1)",
            ([[1, 0.5, 0], [0.5, 0, -2], [1.5, 0.3, 0.4]], a, b),
        ),
        Case(
            "points beyond A (rho < 0): the distance to A",
            ([[-3, 4, 0], [-1, 0, 0], [-0.5, 0.2, 0.1]], a, b),
        ),
        Case(
            "points beyond B (rho > 1): the distance to B",
            ([[5, 0, 4], [2.5, 0, 0], [3, 1, 1]], a, b),
        ),
        Case(
            "points on the axis and on A and B (distance 0)",
            ([[0, 0, 0], [0.7, 0, 0], [2, 0, 0]], a, b),
        ),
        Case(
            "random points around a tilted segment",
            (rng.normal(size=(20, 3)), [0.2, -0.4, 0.1], [1.0, 0.6, -0.5]),
        ),
    ]


def _distance(
    points, a, b, *, low=0.0, high=1.0, over_length=False, without_a=False, squared=False
):
    """The cylindrical distance with the typical slips (no clamp, |u2| for |u2|², x_A forgotten...)."""
    points, a, b = (np.asarray(p, dtype=float) for p in (points, a, b))
    u1, u2 = points - a, b - a
    rho = u1 @ u2 / (np.linalg.norm(u2) if over_length else u2 @ u2)
    rho = np.clip(rho, low, high)
    closest = (0.0 if without_a else a) + rho[:, None] * u2
    d2 = np.sum((points - closest) ** 2, axis=1)
    return d2 if squared else np.sqrt(d2)


DISTANCE_DIAGNOSES = (
    looks_like(
        lambda d, x, a, b: _distance(x, a, b, low=-np.inf, high=np.inf),
        "this is the distance to the whole line (AB): rho is not clamped to [0, 1] "
        "(rho < 0: the closest point is x_A; rho > 1: x_B)",
    ),
    looks_like(
        lambda d, x, a, b: _distance(x, a, b, high=np.inf),
        "rho > 1 is not clamped: beyond B the closest point is x_B",
    ),
    looks_like(
        lambda d, x, a, b: _distance(x, a, b, low=-np.inf),
        "rho < 0 is not clamped: before A the closest point is x_A",
    ),
    looks_like(
        lambda d, x, a, b: _distance(x, a, b, over_length=True),
        "rho divides by |u2|, not |u2|²: rho = (u1 · u2) / (u2 · u2) is a fraction of the segment",
    ),
    looks_like(
        lambda d, x, a, b: _distance(x, a, b, without_a=True),
        "the closest point is x_A + rho u2: x_A is missing",
    ),
    looks_like(
        lambda d, x, a, b: _distance(x, a, b, squared=True),
        "this is the squared distance: take the square root (np.linalg.norm)",
    ),
)


def _alpha(points, segments, power=1.0, epsilon=1e-6):
    d = point_segment_distance(points, segments[:, 0], segments[:, 1])
    return 1.0 / (d + epsilon) ** power, d


def _rows_do_not_sum_to_one(case, expected, got):
    sums = np.sum(np.asarray(got, dtype=float), axis=1)
    if np.shape(got) == np.shape(expected) and not np.allclose(sums, 1.0):
        k = int(np.argmax(np.abs(sums - 1.0)))
        return f"row {k} sums to {sums[k]:.6g}: each row must sum to 1, divide it by its sum"
    return None


def _weights_nan(case, expected, got):
    got = np.asarray(got, dtype=float)
    if got.shape == np.shape(expected) and not np.all(np.isfinite(got)):
        return (
            "a point on a bone has d = 0 and 1/d is infinite: add epsilon to every distance, "
            "1 / (d + epsilon) ** power"
        )
    return None


def _normalised(alpha):
    return alpha / alpha.sum(axis=1, keepdims=True)


WEIGHT_DIAGNOSES = (
    _weights_nan,
    looks_like(
        lambda w, x, s, power=1.0, epsilon=1e-6: _alpha(x, s, power, epsilon)[0],
        "these are the alphas 1 / (d + epsilon)^p, not normalised: ω_j = α_j / Σ_k α_k, each row "
        "must sum to 1",
    ),
    looks_like(
        lambda w, x, s, power=1.0, epsilon=1e-6: _normalised(_alpha(x, s, 1.0, epsilon)[0]),
        "the power is ignored: alpha_j = 1 / (d_j + epsilon) ** power",
    ),
    looks_like(
        lambda w, x, s, power=1.0, epsilon=1e-6: _normalised(
            _alpha(x, s, power, epsilon)[1] + epsilon
        ),
        "these weights GROW with the distance: alpha is the inverse, 1 / d",
    ),
    looks_like(
        lambda w, x, s, power=1.0, epsilon=1e-6: _normalised(
            1.0 / (_alpha(x, s)[1] ** power + epsilon)
        ),
        "epsilon goes inside the power: 1 / (d + epsilon) ** power, not 1 / (d ** power + epsilon)",
    ),
    _rows_do_not_sum_to_one,
)


def _reference_skinning_weights(points, segments, power=1.0, epsilon=1e-6):
    return inverse_distance_weights(points, segments, power=power, epsilon=epsilon)


def _two_bones():
    return arm_skeleton().bone_segments()


def _three_bones():
    corners = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [1, 1, 1]], dtype=float)
    return np.stack([corners[:-1], corners[1:]], axis=1)  # three bones, each turning a corner


def _weights_cases():
    rng = np.random.default_rng(1)
    return [
        Case(
            "the arm: points above the middle of each bone",
            ([[0.5, 0.2, 0], [1.5, 0, 0.2], [1.2, 0, 0.2]], _two_bones()),
        ),
        Case(
            "a point on the axis of the forearm (d = 0: epsilon keeps 1/d finite)",
            ([[1.5, 0, 0], [0.25, 0, 0]], _two_bones()),
        ),
        Case(
            "a point on the elbow, the joint of both bones: one half each",
            ([[1, 0, 0]], _two_bones()),
        ),
        Case(
            "the arm's vertices, power 2", (assets.arm(8, 9).vertices, _two_bones()), {"power": 2}
        ),
        Case(
            "three bones, random points, power 3, epsilon 0.01",
            (rng.normal(size=(12, 3)), _three_bones()),
            {"power": 3, "epsilon": 0.01},
        ),
    ]


def _chain():
    """Three bones along x: upper arm, forearm, hand."""
    return Skeleton.from_joints(
        ["upper_arm", "forearm", "hand"],
        [-1, 0, 1],
        [[0, 0, 0], [0.8, 0, 0], [1.6, 0, 0]],
        tips={"hand": [2, 0, 0]},
    )


def _lbs_cases():
    arm = arm_skeleton()
    arm_mesh = assets.arm(8, 9)
    small_arm, faces = arm_mesh.vertices, arm_mesh.faces
    weights = inverse_distance_weights(small_arm, arm.bone_segments())
    bent = arm.skinning_transforms(rotation_matrix([0, -1, 0], np.radians([0, 90])))
    motion = np.eye(4)
    motion[:3, :3] = rotation_matrix([0, 0, 1], 0.7)
    motion[:3, 3] = [0.5, -1.0, 2.0]
    half_turn = np.diag([-1.0, -1.0, 1.0, 1.0])
    chain = _chain()
    rng = np.random.default_rng(2)
    chain_rotations = rotation_matrix(rng.normal(size=(3, 3)), rng.uniform(-1, 1, 3))
    chain_pose = chain.skinning_transforms(chain_rotations)
    chain_dense = inverse_distance_weights(small_arm, chain.bone_segments(), power=2)
    chain_weights = to_sparse(chain_dense, 2)
    return [
        Case(
            "identity transforms: nothing moves",
            (small_arm, weights, np.tile(np.eye(4), (2, 1, 1))),
            faces=faces,
        ),
        Case(
            "the same rigid motion on both bones: the arm moves rigidly",
            (small_arm, weights, np.stack([motion, motion])),
            faces=faces,
        ),
        Case(
            "half way between the identity and a half turn: the point falls on the axis",
            ([[1.0, 0, 0]], [[0.5, 0.5]], np.stack([np.eye(4), half_turn])),
        ),
        Case("the arm, elbow bent by 90°, dense weights", (small_arm, weights, bent), faces=faces),
        Case(
            "three bones, sparse (bone, weight) pairs, k = 2",
            (small_arm, chain_weights, chain_pose),
            faces=faces,
        ),
    ]


def _dense(weights, n_bones):
    if isinstance(weights, tuple):
        idx, w = (np.asarray(a) for a in weights)
        dense = np.zeros((len(idx), n_bones))
        np.add.at(dense, (np.repeat(np.arange(len(idx)), idx.shape[1]), idx.ravel()), w.ravel())
        return dense
    return np.asarray(weights, dtype=float)


def _blend(vertices, weights, transforms, *, main_only=False, linear_only=False, rows=False):
    """LBS with the typical slips: the main bone only, no translation, the rotation transposed."""
    x = np.asarray(vertices, dtype=float)
    T = np.asarray(transforms, dtype=float)
    w = _dense(weights, len(T))
    if main_only:
        w = np.eye(len(T))[np.argmax(w, axis=1)]
    D = np.einsum("kb,bij->kij", w, T)
    R, t = D[:, :3, :3], (0.0 if linear_only else D[:, :3, 3])
    if rows:
        R = np.swapaxes(R, 1, 2)
    return np.einsum("kij,kj->ki", R, x) + t


LBS_DIAGNOSES = (
    looks_like(
        lambda out, v, w, T: _blend(v, w, T, main_only=True),
        "each vertex follows only its main bone (rigid skinning): D adds weight * M for EVERY "
        "bone of the vertex",
    ),
    looks_like(
        lambda out, v, w, T: _blend(v, w, T, linear_only=True),
        "the translation is missing: D @ [x, y, z, 1] (the 4×4 blend on the homogeneous point)",
    ),
    looks_like(
        lambda out, v, w, T: _blend(v, w, T, rows=True, linear_only=True),
        "this is [x, 1] @ D: with the point as a row the 4×4 matrix acts transposed and its "
        "translation (the last column) never reaches x'; use D @ [x, y, z, 1]",
    ),
    looks_like(
        lambda out, v, w, T: _blend(v, w, T, rows=True),
        "the blended rotation is transposed (x @ R where R x is meant; the translation is right): "
        "for a row x, R x is x @ R.T",
    ),
)


# ------------------------------------------------------------------------ cases not seen
def _random_segments(rng, n_bones):
    """``n_bones`` random segments [A, B]: shape (n_bones, 2, 3)."""
    return rng.normal(size=(n_bones, 2, 3))


def _distance_unseen(rng):
    return [
        Case(
            "random points around a random segment (before A, beside it, beyond B)",
            (
                (1.5 * rng.normal(size=(int(rng.integers(4, 10)), 3))).tolist(),
                *_random_segments(rng, 1)[0].tolist(),
            ),
        )
        for _ in range(3)
    ]


def _weights_unseen(rng):
    cases = []
    for n_bones, power, epsilon in ((2, 1.0, 1e-6), (3, 2.0, 1e-6), (4, 3.0, 0.01)):
        points = rng.normal(size=(int(rng.integers(3, 9)), 3))
        cases.append(
            Case(
                f"random points, {n_bones} random bones, power {power:g}, epsilon {epsilon:g}",
                (points.tolist(), _random_segments(rng, n_bones)),
                {"power": power, "epsilon": epsilon},
            )
        )
    return cases


def _lbs_unseen(rng):
    cases = []
    for n_bones in (2, 3, 4):
        n_vertices = int(rng.integers(3, 9))
        cases.append(
            Case(
                f"random points, dense weights on {n_bones} bones, random rigid motions",
                (
                    rng.normal(size=(n_vertices, 3)),
                    _random.weights(rng, n_vertices, n_bones),
                    _random.rigid_transforms(rng, n_bones),
                ),
            )
        )
    n_vertices = int(rng.integers(3, 9))
    cases.append(
        Case(
            "random points, sparse (bone, weight) pairs, k = 2 of 3 bones",
            (
                rng.normal(size=(n_vertices, 3)),
                to_sparse(_random.weights(rng, n_vertices, 3), 2),
                _random.rigid_transforms(rng, 3),
            ),
        )
    )
    return cases


#: This chapter's exercises, collected by `tpskin.exercises`.
EXERCISES = (
    Exercise(
        "point_segment_distance",
        reference=_distance_to_one_segment,
        random_cases=_distance_unseen,
        cases=_distance_cases,
        hints=(
            "u1 = points - a has one row per point and u2 = b - a is one vector: u1 @ u2 gives "
            "every point's u1 · u2 at once.",
            "rho = (u1 @ u2) / (u2 @ u2); the slide's three cases are one np.clip(rho, 0, 1).",
            "closest = a + rho[:, None] * u2 (one row per point); return np.linalg.norm(points - "
            "closest, axis=1).",
        ),
        diagnoses=DISTANCE_DIAGNOSES,
    ),
    Exercise(
        "skinning_weights",
        reference=_reference_skinning_weights,
        random_cases=_weights_unseen,
        cases=_weights_cases,
        hints=(
            "alpha = 1 / (d + epsilon) ** power, all at once on the (n_points, n_bones) array.",
            "« puis on normalise »: divide every row by its sum, alpha / alpha.sum(axis=1, "
            "keepdims=True).",
        ),
        diagnoses=WEIGHT_DIAGNOSES,
    ),
    Exercise(
        "linear_blend_skinning",
        reference=linear_blend_skinning,
        random_cases=_lbs_unseen,
        cases=_lbs_cases,
        hints=(
            "for each vertex, D = Σ_j ω_j T_j is one 4×4 matrix (its weights sum to 1) and the "
            "new position is (D @ [x, y, z, 1])[:3].",
            "make both layouts one: dense weights pair bone j with weights[k, j], i.e. bone_indices "
            "= np.tile(np.arange(n_bones), (n_vertices, 1)) and bone_weights = weights.",
            "then the lecture's loop over the vertices and their (bone, weight) pairs; D starts as "
            "np.zeros((4, 4)) for each vertex and the point is [x, y, z, 1].",
        ),
        diagnoses=LBS_DIAGNOSES,
        picture="points",
    ),
)

"""Exercises of 06-smooth-skinning: the cylindrical distance, the weights, linear blend skinning."""

import numpy as np

from .. import assets
from ..checks import Case, Exercise
from ..rotations import rotation_matrix
from ..skeleton import Skeleton
from ..skinning import linear_blend_skinning
from ..weights import inverse_distance_weights, point_segment_distance, to_sparse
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
    small_arm = assets.arm(8, 9).vertices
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
        ),
        Case(
            "the same rigid motion on both bones: the arm moves rigidly",
            (small_arm, weights, np.stack([motion, motion])),
        ),
        Case(
            "half way between the identity and a half turn: the point falls on the axis",
            ([[1.0, 0, 0]], [[0.5, 0.5]], np.stack([np.eye(4), half_turn])),
        ),
        Case("the arm, elbow bent by 90°, dense weights", (small_arm, weights, bent)),
        Case(
            "three bones, sparse (bone, weight) pairs, k = 2",
            (small_arm, chain_weights, chain_pose),
        ),
    ]


#: This chapter's exercises, collected by `tpskin.exercises`.
EXERCISES = (
    Exercise(
        "point_segment_distance",
        reference=_distance_to_one_segment,
        cases=_distance_cases,
        hint="u1 = points - a (one row per point), u2 = b - a; rho = (u1 @ u2) / (u2 @ u2), then "
        "np.clip(rho, 0, 1); the closest point is a + rho[:, None] * u2.",
    ),
    Exercise(
        "skinning_weights",
        reference=_reference_skinning_weights,
        cases=_weights_cases,
        hint="d[:, j] = point_segment_distance(points, segments[j, 0], segments[j, 1]); "
        "alpha = 1 / (d + epsilon) ** power; divide every row by its sum (keepdims=True).",
    ),
    Exercise(
        "linear_blend_skinning",
        reference=linear_blend_skinning,
        cases=_lbs_cases,
        hint="for each vertex: D = np.zeros((4, 4)); D += weight * transforms[bone] for each of its "
        "(bone, weight) pairs; then D @ [x, y, z, 1]. Sparse weights arrive as a tuple "
        "(bone_indices, bone_weights); dense ones pair bone j with weights[k, j].",
    ),
)

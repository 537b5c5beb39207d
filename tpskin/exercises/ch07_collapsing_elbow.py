"""Exercise of 07-collapsing-elbow: the blend of dual quaternion skinning, the lecture's fix for the elbow.

The exercise is the blend itself (flip to one hemisphere, weighted sum, divide by the norm of the real
part), returned as one unit dual quaternion per vertex: every step is then seen by the check.
(`tpskin.dual_quaternion_transform_points` normalises what it is given, so a whole-skinning exercise
passed even without the division by the norm.)
"""

import numpy as np

from ..assets import arm
from ..checks import Case, Exercise, Mismatch, looks_like
from ..quaternions import dual_quaternion_from_transform, dual_quaternion_to_transform
from ..rotations import rotation, rotation_matrix, translation
from ..skeleton import Skeleton
from ..skinning import dual_quaternion_skinning
from ..weights import inverse_distance_weights
from . import _random


def _blend(weights, dq, *, flip=True, divide="real", dual_too=True):
    """The blend of Kavan et al.: b = sum_k w_k s_k q_k, c = b / |b_r| (and its typical slips)."""
    weights = np.asarray(weights, dtype=float)
    dq = np.asarray(dq, dtype=float)
    pivot = dq[np.argmax(weights, axis=1), :4]  # the real part of each vertex's main bone
    signs = np.where(pivot @ dq[:, :4].T < 0, -1.0, 1.0) if flip else 1.0
    blended = (weights * signs) @ dq
    if divide is None:
        return blended
    norm = np.linalg.norm(blended[:, :4] if divide == "real" else blended, axis=1, keepdims=True)
    if not dual_too:
        return np.concatenate([blended[:, :4] / norm, blended[:, 4:]], axis=1)
    return blended / norm


def _reference(weights, dq):
    """One unit dual quaternion per vertex: the hemisphere flip, the weighted sum, c = b / |b_r|."""
    return _blend(weights, dq)


def _same_motions(expected, got):
    """Row by row: a unit real part, then the same rigid motion (c and -c are one motion)."""
    exp = np.asarray(expected, dtype=float)
    try:
        arr = np.asarray(got, dtype=float)
    except (TypeError, ValueError):
        raise Mismatch(
            f"result: expected an array of shape {exp.shape}, got {type(got).__name__}"
        ) from None
    if arr.shape != exp.shape:
        raise Mismatch(
            f"result: expected shape {exp.shape} (one [r | d] per vertex), got shape {arr.shape}"
        )
    if not np.all(np.isfinite(arr)):
        k = int(np.argwhere(~np.isfinite(arr))[0, 0])
        raise Mismatch(f"result: row {k} contains NaN or infinite values")
    norms = np.linalg.norm(arr[:, :4], axis=1)
    if np.any(np.abs(norms - 1.0) > 1e-7):
        k = int(np.argmax(np.abs(norms - 1.0)))
        raise Mismatch(f"result: the real part of row {k} has norm {norms[k]:.6g}, not 1")
    same = np.all(
        np.isclose(dual_quaternion_to_transform(arr), dual_quaternion_to_transform(exp), atol=1e-7),
        axis=(1, 2),
    )
    if not np.all(same):
        k = int(np.flatnonzero(~same)[0])
        raise Mismatch(
            f"result: row {k} is not the expected motion: expected ±{np.round(exp[k], 4).tolist()}, "
            f"got {np.round(arr[k], 4).tolist()} ({int(np.count_nonzero(~same))} of {len(same)} rows differ)"
        )


def _two_bone_arm():
    """A coarse version of the notebook's arm, its skeleton and inverse-distance weights."""
    limb = arm(n_around=12, n_rings=17)
    skeleton = Skeleton.from_joints(
        ["upper_arm", "forearm"], [-1, 0], [[0, 0, 0], [1, 0, 0]], tips={"forearm": [2, 0, 0]}
    )
    weights = inverse_distance_weights(limb.vertices, skeleton.bone_segments(), power=4)
    return weights, skeleton


def _case(label, weights, transforms):
    return Case(label, (weights, dual_quaternion_from_transform(np.asarray(transforms))))


def _arm_case(label, *, bend=0.0, twist=0.0):
    weights, skeleton = _two_bone_arm()
    forearm = rotation_matrix([0, -1, 0], bend) @ rotation_matrix([1, 0, 0], twist)
    return _case(label, weights, skeleton.skinning_transforms(np.stack([np.eye(3), forearm])))


def _one_rigid_motion():
    weights, _ = _two_bone_arm()
    motion = translation([0.5, -1.0, 2.0]) @ rotation([1, 2, 3], 0.7, center=[1, 0, 0])
    return _case(
        "one rigid motion on both bones (the whole arm moves as one piece)",
        weights,
        np.stack([motion, motion]),
    )


def _antipodal():
    # 170 and 190 degrees about one axis are only 20 degrees apart, but the quaternions of
    # dual_quaternion_from_transform (w >= 0) lie in opposite hemispheres: blending them without
    # the flip gives nearly the identity instead of a half turn.
    elbow = [1.0, 0.0, 0.0]
    transforms = np.stack(
        [
            rotation([0, 0, 1], np.radians(170), center=elbow),
            rotation([0, 0, 1], np.radians(-170), center=elbow),
        ]
    )
    weights = np.array([[0.5, 0.5], [0.3, 0.7], [0.9, 0.1], [0.2, 0.8], [0.6, 0.4]])
    return _case(
        "two bones turned by 170° and 190°: antipodal quaternions (q vs -q)", weights, transforms
    )


def _three_bones_apart():
    # three rotations about different axes and centres: the blend's real part is far from unit
    # length, and its dual part must be divided by the same norm
    transforms = np.stack(
        [
            rotation([0, 0, 1], 1.2, center=[0, 0, 0]),
            translation([0.0, 1.0, 0.0]) @ rotation([1, 0, 0], -1.0, center=[1, 0, 0]),
            rotation([0, 1, 1], 2.0, center=[2, 0, 1]),
        ]
    )
    weights = np.array([[0.2, 0.5, 0.3], [0.6, 0.2, 0.2], [1 / 3, 1 / 3, 1 / 3], [0.0, 0.1, 0.9]])
    return _case(
        "three bones, three rotations about different centres (|b_r| far from 1)",
        weights,
        transforms,
    )


DIAGNOSES = (
    looks_like(
        lambda c, w, dq: _blend(w, dq, divide=None),
        "the blend b was not normalised: ĉ = b / ‖b_r‖, divide the 8 numbers of each row by the "
        "norm of its real part b[:, :4]",
    ),
    looks_like(
        lambda c, w, dq: _blend(w, dq, divide="all"),
        "each row was divided by the norm of all 8 numbers: divide by the norm of the real part "
        "b[:, :4] only",
    ),
    looks_like(
        lambda c, w, dq: _blend(w, dq, dual_too=False),
        "only the real part was divided by ‖b_r‖: the dual part b[:, 4:] must be divided by the "
        "same number (the translation is read from both)",
    ),
    looks_like(
        lambda c, w, dq: _blend(w, dq, flip=False),
        "no hemisphere flip: q and −q are one motion but they cancel in a sum; flip bone k "
        "(s_k = −1) where r_k · r_main < 0",
        same=lambda got, cand: _matches(got, cand),
    ),
)


def _matches(got, candidate):
    try:
        _same_motions(candidate, got)
    except (Mismatch, ValueError):
        return False
    return True


# ------------------------------------------------------------------------ cases not seen
def _unseen(rng):
    cases = []
    for n_bones in (2, 3, 4):
        n_vertices = int(rng.integers(4, 9))
        dq = dual_quaternion_from_transform(_random.rigid_transforms(rng, n_bones))
        dq[int(rng.integers(n_bones))] *= -1.0  # the same motion, the other hemisphere
        cases.append(
            Case(
                f"random weights on {n_bones} bones, random rigid motions, one stored as -q",
                (_random.weights(rng, n_vertices, n_bones), dq),
            )
        )
    return cases


#: This chapter's exercises, collected by `tpskin.exercises`.
EXERCISES = (
    Exercise(
        "dual_quaternion_blend",
        reference=_reference,
        random_cases=_unseen,
        cases=lambda: [
            _arm_case("identity transforms (the bind pose)"),
            _one_rigid_motion(),
            _arm_case("the arm bent by 120° at the elbow", bend=np.radians(120)),
            _arm_case("the forearm twisted by 170°", twist=np.radians(170)),
            _antipodal(),
            _three_bones_apart(),
        ],
        compare=_same_motions,
        hints=(
            "the main bone of every vertex is np.argmax(weights, axis=1); the real part of its dual "
            "quaternion, dq[main, :4], is the vertex's pivot.",
            "for each bone k: s = -1 for the vertices where dq[k, :4] · pivot < 0, else +1; add "
            "(s * weights[:, k])[:, None] * dq[k] to the blend b (shape (n_vertices, 8)).",
            "then divide every row of b by the norm of its real part, np.linalg.norm(b[:, :4], "
            "axis=1, keepdims=True): all 8 numbers, by that one norm.",
        ),
        diagnoses=DIAGNOSES,
    ),
)

#: Exercises this chapter no longer has: their name -> (the exercise now, the function a notebook
#: copied before the change gets, so that it still runs to the end).
RETIRED = {"dual_quaternion_skinning": ("dual_quaternion_blend", dual_quaternion_skinning)}

"""Exercise of 11-tp-animate-the-character: the whole skinning pipeline, from joint rotations to a posed skin.

``pose_character`` is built from the student's own pieces (their pose transforms, their LBS, their
dual quaternion blend): the check sees each step, the transforms relative to the bind pose, the
hierarchy and its order, the rotations in each joint's own frame, and the method asked for.
"""

import numpy as np

from .. import assets
from ..exercise_spec import Case, Exercise, looks_like
from ..rotations import rotation_matrix
from ..skeleton import Skeleton, skinning_transforms_loop
from ..skinning import dual_quaternion_skinning, linear_blend_skinning
from ..weights import inverse_distance_weights
from . import _random

METHODS = ("lbs", "dqs")


def _reference(vertices, weights, parents, bind_frames, rotations, method="lbs"):
    """The pose transforms T_i(t) T_i(0)^-1 (the lecture's product), then LBS or DQS.

    It names three tpskin functions, none of them the exercise's own answer: a student's function
    that calls tpskin's (a piece that did not pass its check, in the TP) is not reported.
    """
    transforms = skinning_transforms_loop(parents, bind_frames, rotations)
    if method == "lbs":
        return linear_blend_skinning(vertices, weights, transforms)
    if method == "dqs":
        return dual_quaternion_skinning(vertices, weights, transforms)
    raise ValueError(f"method must be one of {METHODS}, got {method!r}")


def _transforms(
    parents, bind_frames, rotations, *, world_axes=False, child_first=False, chain=True
):
    """prod_k M_k R_k M_k^-1 down the chain, with the typical slips as options."""
    frames = np.array(bind_frames, dtype=float)
    if world_axes:  # M_k a translation to the joint: R_k turns about the world's axes
        frames[:, :3, :3] = np.eye(3)
    out = np.zeros_like(frames)
    for i, p in enumerate(parents):
        turn = np.eye(4)
        turn[:3, :3] = rotations[i]
        factor = frames[i] @ turn @ np.linalg.inv(frames[i])
        parent = np.eye(4) if p < 0 or not chain else out[p]
        out[i] = factor @ parent if child_first else parent @ factor
    return out


def _wrong(vertices, weights, parents, bind_frames, rotations, method="lbs", **slip):
    frames_too = slip.pop("frames", False)
    method = slip.pop("method_as", method)
    transforms = _transforms(parents, bind_frames, rotations, **slip)
    if frames_too:  # T_i(t) itself: the skinning transform times T_i(0)
        transforms = transforms @ np.asarray(bind_frames, dtype=float)
    skin = linear_blend_skinning if method == "lbs" else dual_quaternion_skinning
    return skin(vertices, weights, transforms)


DIAGNOSES = (
    looks_like(
        lambda x, *args, **kw: _wrong(*args, **{**kw, "method_as": "lbs"}),
        'this is LBS where the case asks for method="dqs": blend the dual quaternions of the '
        "transforms with your dual_quaternion_blend",
    ),
    looks_like(
        lambda x, *args, **kw: _wrong(*args, **kw, frames=True),
        "the mesh moved by the frames T_i(t): skin with the transforms T_i(t) T_i(0)⁻¹ "
        "(pose_transforms), so that the bind pose leaves the mesh where it is",
    ),
    looks_like(
        lambda x, *args, **kw: _wrong(*args, **kw, world_axes=True),
        "each rotation turned about the world's axes: R_k is in joint k's own frame, "
        "M_k R_k M_k⁻¹ with M_k = bind_frames[k] whole (its rotation too, not only its position)",
    ),
    looks_like(
        lambda x, *args, **kw: _wrong(*args, **kw, child_first=True),
        "the product is in the wrong order: T_i = T_parent (M_i R_i M_i⁻¹), the root's factor "
        "leftmost",
    ),
    looks_like(
        lambda x, *args, **kw: _wrong(*args, **kw, chain=False),
        "each bone ignores its parent: the product runs over the chain from the root to the bone, "
        "so that a joint carries the bones below it",
    ),
)


# ---------------------------------------------------------------------------------- cases
def _arm():
    """The lab's arm (coarse), its two bones and inverse-distance weights (power 4)."""
    mesh = assets.arm(n_around=12, n_rings=17)
    skeleton = Skeleton.from_joints(
        ["upper_arm", "forearm"], [-1, 0], [[0, 0, 0], [1, 0, 0]], tips={"forearm": [2, 0, 0]}
    )
    return (
        mesh,
        skeleton,
        inverse_distance_weights(mesh.vertices, skeleton.bone_segments(), power=4),
    )


def _chain():
    """Three bones turning corners (their frames are not the world's axes)."""
    skeleton = Skeleton.from_joints(
        ["a", "b", "c"], [-1, 0, 1], [[0, 0, 0], [1, 0, 0], [1, 1, 0]], tips={"c": [1, 1, 1]}
    )
    rng = np.random.default_rng(11)
    points = rng.uniform([-0.2, -0.2, -0.2], [1.2, 1.2, 1.2], size=(30, 3))
    weights = inverse_distance_weights(points, skeleton.bone_segments(), power=2)
    return points, skeleton, weights


def _case(label, vertices, weights, skeleton, rotations, method, faces=None):
    return Case(
        label,
        (
            np.asarray(vertices, dtype=float),
            weights,
            skeleton.parents.copy(),
            skeleton.bind_frames.copy(),
            np.asarray(rotations, dtype=float),
        ),
        {"method": method},
        faces=faces,
    )


def _character_case(method):
    body = assets.character()
    vertices = body.mesh.vertices
    # the vertices near the right elbow and the left knee, every third of them
    near = np.flatnonzero(
        (np.linalg.norm(vertices - [-0.45, 0.0, 1.4], axis=1) < 0.12)
        | (np.linalg.norm(vertices - [0.095, 0.0, 0.5], axis=1) < 0.12)
    )[::3]
    idx, w = body.weights
    rotations = body.rotations(elbow_r=90, shoulder_raise_r=-40, knee_l=60, hip_forward_l=30)
    return _case(
        f"the character, right elbow 90°, left knee 60°, {method.upper()}, its heat weights as "
        f"(bone, weight) pairs ({len(near)} vertices)",
        vertices[near],
        (idx[near].copy(), w[near].copy()),
        body.skeleton,
        rotations,
        method,
    )


def _cases():
    mesh, arm, arm_weights = _arm()
    bent = np.stack([np.eye(3), rotation_matrix([0, -1, 0], np.radians(90))])
    points, chain, chain_weights = _chain()
    turns = rotation_matrix([[0, 0, 1], [1, 0, 0], [0, 1, 1]], np.radians([30, -50, 70]))
    return [
        _case(
            "identity rotations: the bind pose, the mesh stays where it is",
            points,
            chain_weights,
            chain,
            chain.rest_pose(),
            "lbs",
        ),
        _case(
            "the arm, elbow bent by 90°, LBS",
            mesh.vertices,
            arm_weights,
            arm,
            bent,
            "lbs",
            mesh.faces,
        ),
        _case(
            "the arm, elbow bent by 90°, DQS",
            mesh.vertices,
            arm_weights,
            arm,
            bent,
            "dqs",
            mesh.faces,
        ),
        _case(
            "a chain of 3 bones, every joint turned, LBS",
            points,
            chain_weights,
            chain,
            turns,
            "lbs",
        ),
        _case(
            "a chain of 3 bones, every joint turned, DQS",
            points,
            chain_weights,
            chain,
            turns,
            "dqs",
        ),
        _character_case("dqs"),
    ]


# ------------------------------------------------------------------------ cases not seen
def _unseen(rng):
    cases = []
    for n_bones, method in ((3, "lbs"), (4, "dqs"), (5, "dqs")):
        parents = np.array([-1] + [int(rng.integers(0, k)) for k in range(1, n_bones)])
        frames = _random.rigid_transforms(rng, n_bones)
        n_vertices = int(rng.integers(5, 10))
        weights = _random.weights(rng, n_vertices, n_bones)
        if method == "dqs" and n_bones == 5:
            order = np.argsort(-weights, axis=1)[:, :2]  # the pairs, two per vertex
            kept = np.take_along_axis(weights, order, axis=1)
            weights = (order, kept / kept.sum(axis=1, keepdims=True))
        cases.append(
            Case(
                f"a random tree of {n_bones} bones, random bind frames and rotations, {method.upper()}",
                (
                    rng.normal(size=(n_vertices, 3)),
                    weights,
                    parents,
                    frames,
                    _random.rotations(rng, n_bones),
                ),
                {"method": method},
            )
        )
    return cases


#: This chapter's exercises, collected by `tpskin.exercises`.
EXERCISES = (
    Exercise(
        "pose_character",
        reference=_reference,
        cases=_cases,
        random_cases=_unseen,
        hints=(
            "first the transforms that move the mesh: your pose_transforms(parents, bind_frames, "
            "rotations), the lecture's T_i = Π M_k R_k M_k⁻¹, shape (n_bones, 4, 4).",
            'method "lbs": your linear_blend_skinning(vertices, weights, transforms). Method "dqs": '
            "dq = tpskin.dual_quaternion_from_transform(transforms), your dual_quaternion_blend("
            "weights, dq) (it takes dense weights: tpskin.to_dense(weights, len(parents)) when they "
            "are the pairs), then tpskin.dual_quaternion_transform_points(blended, vertices).",
            "transforms = pose_transforms(parents, bind_frames, rotations); if method == 'lbs': "
            "return linear_blend_skinning(vertices, weights, transforms); else: dense weights, dq = "
            "tpskin.dual_quaternion_from_transform(transforms), return "
            "tpskin.dual_quaternion_transform_points(dual_quaternion_blend(dense, dq), vertices).",
        ),
        diagnoses=DIAGNOSES,
        picture="points",
    ),
)

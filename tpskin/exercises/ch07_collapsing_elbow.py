"""Exercise of 07-collapsing-elbow: dual quaternion skinning, the lecture's fix for the elbow."""

import numpy as np

from ..assets import arm
from ..checks import Case, Exercise
from ..rotations import rotation, rotation_matrix, translation
from ..skeleton import Skeleton
from ..skinning import dual_quaternion_skinning
from ..weights import inverse_distance_weights


def _reference(vertices, weights, transforms):
    """tpskin's `dual_quaternion_skinning` (here: dense weights and 4x4 transforms)."""
    return dual_quaternion_skinning(vertices, weights, transforms)


def _two_bone_arm():
    """A coarse version of the notebook's arm, its skeleton and inverse-distance weights."""
    limb = arm(n_around=12, n_rings=17)
    skeleton = Skeleton.from_joints(
        ["upper_arm", "forearm"], [-1, 0], [[0, 0, 0], [1, 0, 0]], tips={"forearm": [2, 0, 0]}
    )
    weights = inverse_distance_weights(limb.vertices, skeleton.bone_segments(), power=4)
    return limb.vertices, weights, skeleton


def _arm_case(label, *, bend=0.0, twist=0.0):
    vertices, weights, skeleton = _two_bone_arm()
    forearm = rotation_matrix([0, -1, 0], bend) @ rotation_matrix([1, 0, 0], twist)
    transforms = skeleton.skinning_transforms(np.stack([np.eye(3), forearm]))
    return Case(label, (vertices, weights, transforms))


def _one_rigid_motion():
    vertices, weights, _ = _two_bone_arm()
    motion = translation([0.5, -1.0, 2.0]) @ rotation([1, 2, 3], 0.7, center=[1, 0, 0])
    return Case(
        "one rigid motion on both bones (the whole arm moves as one piece)",
        (vertices, weights, np.stack([motion, motion])),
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
    vertices = np.array(
        [[1.0, 0.2, 0.0], [1.0, 0.0, 0.2], [0.8, -0.2, 0.0], [1.3, 0.0, -0.2], [2.0, 0.0, 0.0]]
    )
    weights = np.array([[0.5, 0.5], [0.3, 0.7], [0.9, 0.1], [0.2, 0.8], [0.6, 0.4]])
    return Case(
        "two bones turned by 170° and 190°: antipodal quaternions (q vs -q)",
        (vertices, weights, transforms),
    )


#: This chapter's exercises, collected by `tpskin.exercises`.
EXERCISES = (
    Exercise(
        "dual_quaternion_skinning",
        reference=_reference,
        cases=lambda: [
            _arm_case("identity transforms (the bind pose)"),
            _one_rigid_motion(),
            _arm_case("the arm bent by 120° at the elbow", bend=np.radians(120)),
            _arm_case("the forearm twisted by 170°", twist=np.radians(170)),
            _antipodal(),
        ],
        hint="dq = tpskin.dual_quaternion_from_transform(transforms); flip bone k (q -> -q) where its "
        "real part has a negative dot product with that of the vertex's main bone; blend with the "
        "weights; divide by the norm of the blend's real part; then move the vertices with "
        "tpskin.dual_quaternion_transform_points.",
    ),
)

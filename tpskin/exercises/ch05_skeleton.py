"""Exercises of 05-skeleton-and-rigid-skinning: forward kinematics and rigid skinning."""

import numpy as np

from .. import assets
from ..checks import Case, Exercise
from ..rotations import rotation_matrix, translation
from ..skeleton import Skeleton, forward_kinematics
from ..skinning import rigid_skinning
from ..weights import nearest_bone


def arm_skeleton():
    """The lab's arm: upper arm from the shoulder (x = 0), forearm from the elbow (x = 1) to 2."""
    return Skeleton.from_joints(
        ["upper_arm", "forearm"], [-1, 0], [[0, 0, 0], [1, 0, 0]], tips={"forearm": [2, 0, 0]}
    )


def stick_figure():
    """Five bones whose frames are the world axes moved to the joints (the lecture's M_k).

    spine <- (left_arm, right_arm, neck), neck <- head: the neck is bone 3, so the lecture's
    R_3 = R((1, 0, 0), 45 degrees) tilts the neck and carries the head with it.
    """
    names = ["spine", "left_arm", "right_arm", "neck", "head"]
    parents = [-1, 0, 0, 0, 3]
    joints = np.array([[0, 0, 0], [0, 0, 1], [0, 0, 1], [0, 0, 1], [0, 0, 1.3]], dtype=float)
    tails = np.array([[0, 0, 1], [-0.6, 0, 1], [0.6, 0, 1], [0, 0, 1.3], [0, 0, 1.6]], dtype=float)
    return Skeleton(names, parents, np.stack([translation(j) for j in joints]), tails)


def _random_rotations(n, seed):
    rng = np.random.default_rng(seed)
    return rotation_matrix(rng.normal(size=(n, 3)), rng.uniform(-np.pi, np.pi, size=n))


def _arm_pose(shoulder_degrees, elbow_degrees):
    """The notebooks' arm pose: both joints turn about -y, so positive angles lift the arm (+z)."""
    return rotation_matrix([0, -1, 0], np.radians([shoulder_degrees, elbow_degrees]))


def _lecture_r3():
    rotations = np.tile(np.eye(3), (5, 1, 1))
    rotations[3] = rotation_matrix([1, 0, 0], np.radians(45))
    return rotations


def _fk_case(label, skeleton, rotations):
    return Case(label, (skeleton.parents.copy(), skeleton.local_frames, np.asarray(rotations)))


def _fk_cases():
    arm, figure = arm_skeleton(), stick_figure()
    return [
        _fk_case("the arm in its bind pose (identity rotations)", arm, arm.rest_pose()),
        _fk_case("the arm, shoulder lifted by 30°, elbow bent by 90°", arm, _arm_pose(30, 90)),
        _fk_case("the stick figure in its bind pose", figure, figure.rest_pose()),
        _fk_case("the stick figure, the lecture's R_3 = R((1,0,0), 45°)", figure, _lecture_r3()),
        _fk_case(
            "the stick figure in a random pose (every joint turns)", figure, _random_rotations(5, 5)
        ),
    ]


def _rigid_case(label, vertices, labels, transforms):
    return Case(
        label, (np.asarray(vertices, dtype=float), np.asarray(labels), np.asarray(transforms))
    )


def _rigid_cases():
    small_arm = assets.arm(8, 9).vertices
    arm = arm_skeleton()
    labels = nearest_bone(small_arm, arm.bone_segments())
    shift = translation([0, 0, 1])
    figure = stick_figure()
    rng = np.random.default_rng(3)
    points = rng.uniform([-0.8, -0.3, -0.1], [0.8, 0.3, 1.7], size=(40, 3))
    figure_transforms = figure.skinning_transforms(_lecture_r3())
    return [
        _rigid_case(
            "the bind pose: identity transforms leave the arm as it is",
            small_arm,
            labels,
            np.tile(np.eye(4), (2, 1, 1)),
        ),
        _rigid_case(
            "two points, two bones, the second bone lifted by 1",
            [[0, 0, 0], [2, 0, 0]],
            [0, 1],
            np.stack([np.eye(4), shift]),
        ),
        _rigid_case(
            "the arm, elbow bent by 90°",
            small_arm,
            labels,
            arm.skinning_transforms(_arm_pose(0, 90)),
        ),
        _rigid_case(
            "points around the stick figure, R_3 = R((1,0,0), 45°)",
            points,
            nearest_bone(points, figure.bone_segments()),
            figure_transforms,
        ),
    ]


#: This chapter's exercises, collected by `tpskin.exercises`.
EXERCISES = (
    Exercise(
        "forward_kinematics",
        reference=forward_kinematics,
        cases=_fk_cases,
        hint="loop i over the bones; world[i] = parent_frame @ local_frames[i] @ R4, where R4 is "
        "np.eye(4) with local_rotations[i] in its top-left 3x3 block and parent_frame is np.eye(4) for "
        "a root (parents[i] == -1), world[parents[i]] otherwise.",
    ),
    Exercise(
        "rigid_skinning",
        reference=rigid_skinning,
        cases=_rigid_cases,
        hint="for each vertex k: M = transforms[labels[k]] (already T(t) T(0)^-1); "
        "x = M @ [x, y, z, 1]; keep x[:3]. Return an (n_vertices, 3) array.",
    ),
)

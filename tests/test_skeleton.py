"""Skeletons and forward kinematics: frames along the bones, the lecture's formula, errors."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from tpskin import Skeleton, forward_kinematics, skinning_transforms
from tpskin.rotations import rotation_matrix
from tpskin.skeleton import forward_kinematics_loop, skinning_transforms_loop


def two_bone_arm():
    return Skeleton.from_joints(
        ["upper_arm", "forearm"], [-1, 0], [[0, 0, 0], [1, 0, 0]], tips={"forearm": [2, 0, 0]}
    )


def random_tree(rng, n_bones):
    """A random skeleton: each bone hangs from an earlier one, joints scattered around."""
    parents = [-1] + [int(rng.integers(0, i)) for i in range(1, n_bones)]
    positions = rng.normal(size=(n_bones, 3))
    tips = {f"b{i}": positions[i] + rng.normal(size=3) for i in range(n_bones)}
    return Skeleton.from_joints([f"b{i}" for i in range(n_bones)], parents, positions, tips=tips)


def random_rotations(rng, n):
    return Rotation.random(n, random_state=rng).as_matrix()


# ------------------------------------------------------------------------------ construction


def test_from_joints_frames_point_along_the_bones():
    s = Skeleton.from_joints(
        ["hip", "spine", "neck", "arm"],
        [-1, 0, 1, 1],
        [[0, 0, 0], [0, 0, 1], [0, 0.1, 2], [0.3, 0, 1.5]],
        tips={"neck": [0, 0.1, 2.5], "arm": [1.3, 0.4, 1.2]},
    )
    frames = s.bind_frames
    for i in range(s.n_bones):
        head, tail = s.bone_segments()[i]
        R = frames[i, :3, :3]
        np.testing.assert_allclose(frames[i, :3, 3], head)
        np.testing.assert_allclose(R[:, 0], (tail - head) / np.linalg.norm(tail - head), atol=1e-12)
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
        assert np.linalg.det(R) == pytest.approx(1.0)
    # a bone with several children points to its first child unless told otherwise
    np.testing.assert_allclose(s.tails[1], [0, 0.1, 2])
    assert s.children("spine") == [2, 3]
    assert s.index("neck") == 2


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(-10, 10), min_size=3, max_size=3), st.floats(0.01, 5.0))
def test_from_joints_any_direction_gives_a_right_handed_frame(direction, length):
    d = np.array(direction)
    if np.linalg.norm(d) < 1e-3:
        d = np.array([0.0, 0.0, 1.0])
    d = d / np.linalg.norm(d)
    s = Skeleton.from_joints(
        ["bone"], [-1], [[1.0, 2.0, 3.0]], tips={"bone": [1, 2, 3] + length * d}
    )
    R = s.bind_frames[0, :3, :3]
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(np.cross(R[:, 0], R[:, 1]), R[:, 2], atol=1e-12)
    np.testing.assert_allclose(R[:, 0], d, atol=1e-12)
    assert s.bone_lengths[0] == pytest.approx(length)


def test_bone_along_x_gets_the_identity_rotation():
    np.testing.assert_allclose(two_bone_arm().bind_frames[:, :3, :3], np.tile(np.eye(3), (2, 1, 1)))


def test_zero_length_bone_is_an_error_naming_it():
    with pytest.raises(ValueError, match="'forearm' has zero length"):
        Skeleton.from_joints(
            ["upper", "forearm"], [-1, 0], [[0, 0, 0], [1, 0, 0]], tips={"forearm": [1, 0, 0]}
        )
    with pytest.raises(ValueError, match="'upper' has zero length"):
        Skeleton.from_joints(
            ["upper", "forearm"], [-1, 0], [[0, 0, 0], [0, 0, 0]], tips={"forearm": [1, 0, 0]}
        )
    frames = np.tile(np.eye(4), (2, 1, 1))
    with pytest.raises(ValueError, match=r"bone 'b' \(index 1\) has zero length"):
        Skeleton(["a", "b"], [-1, 0], frames, [[1, 0, 0], [0, 0, 0]])


def test_construction_errors_are_clear():
    with pytest.raises(ValueError, match="leaf"):
        Skeleton.from_joints(["a", "b"], [-1, 0], [[0, 0, 0], [1, 0, 0]])
    with pytest.raises(ValueError, match="unknown bones"):
        Skeleton.from_joints(["a"], [-1], [[0, 0, 0]], tips={"a": [1, 0, 0], "z": [0, 1, 0]})
    with pytest.raises(ValueError, match=r"parents\[0\] = 1"):
        Skeleton.from_joints(
            ["a", "b"], [1, -1], [[0, 0, 0], [1, 0, 0]], tips={"a": [0, 1, 0], "b": [2, 0, 0]}
        )
    with pytest.raises(
        ValueError, match=r"positions must have shape \(n_bones, 3\) = \(2, 3\), got \(3, 3\)"
    ):
        Skeleton.from_joints(["a", "b"], [-1, 0], np.zeros((3, 3)), tips={"b": [1, 1, 1]})
    with pytest.raises(ValueError, match="unique"):
        Skeleton(["a", "a"], [-1, 0], np.tile(np.eye(4), (2, 1, 1)), [[1, 0, 0], [2, 0, 0]])
    scaled = np.tile(np.eye(4), (2, 1, 1))
    scaled[1, :3, :3] *= 2.0
    with pytest.raises(ValueError, match=r"bind_frames\[1\] \(bone 'b'\) is not rigid"):
        Skeleton(["a", "b"], [-1, 0], scaled, [[1, 0, 0], [2, 0, 0]])


def test_skeleton_arrays_are_read_only_copies():
    parents = np.array([-1, 0])
    positions = np.array([[0.0, 0, 0], [1, 0, 0]])
    s = Skeleton.from_joints(["a", "b"], parents, positions, tips={"b": [2, 0, 0]})
    positions[1] = 5.0
    assert s.joints[1, 0] == 1.0
    with pytest.raises(ValueError):
        s.bind_frames[0, 0, 0] = 3.0
    pose = s.pose(s.rest_pose())
    frames = s.local_frames  # a copy of what the skeleton keeps: writing to it moves nothing
    frames[1, :3, 3] = 7.0
    np.testing.assert_array_equal(s.pose(s.rest_pose()), pose)
    np.testing.assert_array_equal(s.local_frames[1, :3, 3], [1.0, 0.0, 0.0])


# ------------------------------------------------------------------------------ kinematics


def test_bind_pose_gives_identity_skinning_transforms():
    rng = np.random.default_rng(0)
    s = random_tree(rng, 7)
    world = s.pose(s.rest_pose())
    np.testing.assert_allclose(world, s.bind_frames, atol=1e-12)
    np.testing.assert_allclose(
        s.skinning_transforms(s.rest_pose()), np.tile(np.eye(4), (7, 1, 1)), atol=1e-12
    )


def test_two_bone_arm_tip_follows_the_angles():
    s = two_bone_arm()
    alpha, beta = 0.3, 1.1
    rots = np.stack([rotation_matrix([0, 0, 1], alpha), rotation_matrix([0, 0, 1], beta)])
    seg = s.bone_segments(s.pose(rots))
    elbow = [np.cos(alpha), np.sin(alpha), 0]
    tip = [np.cos(alpha) + np.cos(alpha + beta), np.sin(alpha) + np.sin(alpha + beta), 0]
    np.testing.assert_allclose(seg[0], [[0, 0, 0], elbow], atol=1e-12)
    np.testing.assert_allclose(seg[1], [elbow, tip], atol=1e-12)
    # the skinning transform of the forearm carries its bind-pose tip to the posed tip
    S = s.skinning_transforms(rots)
    np.testing.assert_allclose(S[1] @ [2, 0, 0, 1], tip + [1], atol=1e-12)


def test_a_twist_about_the_local_x_axis_keeps_the_bone_in_place():
    s = Skeleton.from_joints(["a", "b"], [-1, 0], [[0, 0, 0], [1, 1, 0]], tips={"b": [1, 1, 2]})
    twist_leaf = np.stack([np.eye(3), rotation_matrix([1, 0, 0], -1.3)])
    np.testing.assert_allclose(s.bone_segments(s.pose(twist_leaf)), s.bone_segments(), atol=1e-12)
    # twisting the root keeps the root bone and the child's joint (on the root's axis) in place,
    # and swings the child bone about that axis
    twist_root = np.stack([rotation_matrix([1, 0, 0], np.pi / 2), np.eye(3)])
    seg = s.bone_segments(s.pose(twist_root))
    np.testing.assert_allclose(seg[0], s.bone_segments()[0], atol=1e-12)
    np.testing.assert_allclose(seg[1, 0], [1, 1, 0], atol=1e-12)
    # the child pointed along the root frame's z; a quarter turn about x sends z to
    # -y = (1, -1, 0) / sqrt 2
    np.testing.assert_allclose(
        seg[1, 1], [1, 1, 0] + 2 * np.array([1, -1, 0]) / np.sqrt(2), atol=1e-12
    )


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 9))
def test_vectorised_loop_and_lecture_formula_agree(seed, n_bones):
    rng = np.random.default_rng(seed)
    s = random_tree(rng, n_bones)
    rots = random_rotations(rng, n_bones)
    world = forward_kinematics(s.parents, s.local_frames, rots)
    np.testing.assert_allclose(
        world, forward_kinematics_loop(s.parents, s.local_frames, rots), atol=1e-12
    )
    # T_i(t) T_i(0)^-1 is the lecture's prod_k M_k R_k M_k^-1 along the chain
    lecture = skinning_transforms_loop(s.parents, s.bind_frames, rots)
    np.testing.assert_allclose(skinning_transforms(world, s.bind_frames), lecture, atol=1e-10)
    # the methods (local frames and inverse bind frames computed once) give the same
    np.testing.assert_allclose(s.pose(rots), world, atol=1e-12)
    np.testing.assert_allclose(s.skinning_transforms(rots), lecture, atol=1e-10)
    # children stay attached: a child's joint is where it sat in its parent's frame
    seg = s.bone_segments(world)
    for i, p in enumerate(s.parents):
        if p >= 0:
            local = np.linalg.inv(s.bind_frames[p]) @ np.append(s.joints[i], 1.0)
            np.testing.assert_allclose(seg[i, 0], (world[p] @ local)[:3], atol=1e-10)


def test_batched_poses_match_one_at_a_time():
    rng = np.random.default_rng(3)
    s = random_tree(rng, 5)
    rots = np.stack([random_rotations(rng, 5) for _ in range(4)])  # (n_frames, n_bones, 3, 3)
    batched = s.pose(rots)
    assert batched.shape == (4, 5, 4, 4)
    for f in range(4):
        np.testing.assert_allclose(batched[f], s.pose(rots[f]), atol=1e-12)
    assert s.skinning_transforms(rots).shape == (4, 5, 4, 4)


def test_root_translation_through_a_4x4_local_transform():
    s = two_bone_arm()
    move = np.tile(np.eye(4), (2, 1, 1))
    move[0, :3, 3] = [0, 0, 5]
    np.testing.assert_allclose(s.bone_segments(s.pose(move))[:, :, 2], 5.0)


def test_kinematics_errors_name_the_shapes():
    s = two_bone_arm()
    with pytest.raises(
        ValueError,
        match=r"local_rotations must have shape \(n_bones, 3, 3\).*n_bones = 2.*got \(3, 3, 3\)",
    ):
        s.pose(np.zeros((3, 3, 3)))
    with pytest.raises(
        ValueError, match=r"world_frames must have shape \(n_bones, 4, 4\) = \(2, 4, 4\)"
    ):
        skinning_transforms(np.zeros((3, 4, 4)), s.bind_frames)
    bad_bind = s.bind_frames.copy()
    bad_bind[0, :3, :3] *= 3
    with pytest.raises(ValueError, match="rigid"):
        skinning_transforms(s.bind_frames, bad_bind)


def test_inputs_are_not_modified():
    rng = np.random.default_rng(1)
    s = random_tree(rng, 4)
    rots = random_rotations(rng, 4)
    local = np.array(s.local_frames)
    before = rots.copy(), local.copy()
    world = forward_kinematics(s.parents.copy(), local, rots)
    skinning_transforms(world, s.bind_frames)
    np.testing.assert_array_equal(rots, before[0])
    np.testing.assert_array_equal(local, before[1])


def test_the_lecture_product_runs_over_the_chain_not_over_the_indices():
    """On a branched skeleton, prod_{k=0..i} in index order would take in another branch."""
    s = Skeleton.from_joints(
        ["spine", "arm", "neck"],
        [-1, 0, 0],
        [[0, 0, 0], [0, 0, 1], [0, 0, 1.2]],
        tips={"arm": [1, 0, 1], "neck": [0, 0, 1.6]},
    )
    rots = np.stack([np.eye(3), rotation_matrix([0, 1, 0], 0.8), np.eye(3)])  # only the arm turns
    moved = skinning_transforms(forward_kinematics(s.parents, s.local_frames, rots), s.bind_frames)
    np.testing.assert_allclose(moved[2], np.eye(4), atol=1e-12)  # the neck does not follow the arm
    np.testing.assert_allclose(
        skinning_transforms_loop(s.parents, s.bind_frames, rots), moved, atol=1e-12
    )
    factors = [
        s.bind_frames[k]
        @ np.block([[rots[k], np.zeros((3, 1))], [np.zeros((1, 3)), 1.0]])
        @ np.linalg.inv(s.bind_frames[k])
        for k in range(3)
    ]
    by_index = factors[0] @ factors[1] @ factors[2]  # k = 0, 1, 2: the arm's factor is in it
    assert np.abs(by_index - moved[2]).max() > 0.1


def test_the_lecture_factor_turns_about_the_joint_and_the_axis_in_the_joints_frame():
    """M R M^-1 with M the bind frame (axes Q, origin c): the rotation by phi about Q n through c."""
    rng = np.random.default_rng(11)
    s = random_tree(rng, 1)
    Q, c = s.bind_frames[0, :3, :3], s.bind_frames[0, :3, 3]
    n, phi = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8]), 1.1
    (T,) = skinning_transforms_loop(s.parents, s.bind_frames, rotation_matrix([n], [phi]))
    points = rng.normal(size=(6, 3))
    expected = Rotation.from_rotvec(phi * Q @ n).apply(points - c) + c  # scipy: the world axis Q n
    np.testing.assert_allclose(points @ T[:3, :3].T + T[:3, 3], expected, atol=1e-12)

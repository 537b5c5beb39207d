"""The one validation module: shapes, finite values, affine/rotation/rigid checks, unit vectors."""

import numpy as np
import pytest

from tpskin import _validate as v
from tpskin.rotations import rotation_matrix


def test_as_array_names_the_argument_and_the_expected_shape():
    with pytest.raises(
        ValueError,
        match=r"^weights must have shape \(n_vertices, n_bones\) = \(4, 3\), got \(4, 2\)$",
    ):
        v.as_array(np.ones((4, 2)), "weights", ("n_vertices", "n_bones"), sizes={"n_bones": 3})
    with pytest.raises(ValueError, match=r"must be finite, got inf at index \(1, 0\)"):
        v.as_points([[0, 0, 0], [np.inf, 0, 0]])
    with pytest.raises(ValueError, match=r"must hold integers, got 1.5 at index \(0, 1\)"):
        v.as_faces([[0, 1.5, 2]], 3)
    with pytest.raises(
        ValueError, match=r"vertices must be an array of shape \(n_vertices, 3\): .*inhomogeneous"
    ):
        v.as_points([[0, 0, 0], [1, 0]])


def test_as_array_returns_a_fresh_contiguous_copy():
    a = np.zeros((3, 6))[:, ::2]
    out = v.as_points(a)
    assert out.flags.c_contiguous and not np.shares_memory(out, a)


def test_check_affine_names_the_first_bad_transform():
    stack = np.stack([np.eye(4)] * 3)
    stack[2, 3, 0] = 0.5
    with pytest.raises(
        ValueError,
        match=r"transforms\[2\] is not an affine transform: its last row is \[0.5, 0.0, 0.0, 1.0\]",
    ):
        v.as_transforms(stack)


def test_rotation_and_rigid_checks_share_one_computation():
    good = rotation_matrix([1, 1, 1], 2.0)
    v.check_rotation(good, "R")
    frames = np.stack([np.eye(4)] * 2)
    frames[1, :3, :3] = 2.0 * good
    with pytest.raises(ValueError, match=r"R must be a rotation"):
        v.check_rotation(2.0 * good, "R")
    with pytest.raises(ValueError, match=r"frames\[1\] \(bone 'fore'\) is not rigid: .* det = 8"):
        v.check_rigid(frames, "frames", ["upper", "fore"])
    mirror = np.diag([1.0, 1.0, -1.0])
    ortho, det = v.rotation_errors(mirror)
    assert ortho == pytest.approx(0.0) and det == pytest.approx(-1.0)
    with pytest.raises(ValueError, match="det = -1"):
        v.check_rotation(mirror, "R")


def test_zero_vectors_have_one_behaviour_in_checks():
    assert np.allclose(v.unit_vectors(np.array([[3.0, 0, 4]]), "axis"), [[0.6, 0, 0.8]])
    with pytest.raises(
        ValueError,
        match=r"axis must be a non-zero vector, got \[0.0, 0.0, 0.0\] \(at index \(1,\)\)",
    ):
        v.unit_vectors(np.array([[1.0, 0, 0], [0.0, 0, 0]]), "axis")


def test_parents_must_come_before_children():
    assert v.as_parents([-1, 0, 1]).tolist() == [-1, 0, 1]
    with pytest.raises(ValueError, match=r"parents\[1\] = 2: every bone's parent must be -1"):
        v.as_parents([-1, 2, 0])


def test_stacks_and_scalars():
    assert v.as_stack(np.zeros((2, 5, 3)), "axis", (3,)).shape == (2, 5, 3)
    with pytest.raises(
        ValueError, match=r"axis must have shape \(3,\) or \(\.\.\., 3\), got \(2, 4\)"
    ):
        v.as_stack(np.zeros((2, 4)), "axis", (3,))
    assert v.as_scalars(2, "angle").shape == ()
    with pytest.raises(ValueError, match="angle must be finite"):
        v.as_scalars(np.nan, "angle")

"""Rotations R(n, phi) and homogeneous 4x4 transforms: invariants, analytic answers, scipy."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

import tpskin
from tpskin.rotations import (
    apply_transform,
    compose,
    homogeneous,
    is_rigid,
    is_rotation,
    reflection,
    rigid_exp,
    rigid_inverse,
    rigid_log,
    rotation,
    rotation_matrix,
    scaling,
    translation,
)

coordinate = st.floats(-1.0, 1.0, allow_nan=False)
axes = st.tuples(coordinate, coordinate, coordinate).filter(lambda v: np.linalg.norm(v) > 0.1)
angles = st.floats(-2 * np.pi, 2 * np.pi, allow_nan=False)
points3 = st.tuples(*[st.floats(-10.0, 10.0, allow_nan=False)] * 3)


def random_rigid(rng):
    axis = rng.normal(size=3)
    return rotation(axis, rng.uniform(-np.pi, np.pi), center=rng.normal(size=3))


# --------------------------------------------------------------------------------------------------
# R(n, phi)
# --------------------------------------------------------------------------------------------------
def test_contract_names_are_exported_at_top_level():
    assert tpskin.rotation_matrix is rotation_matrix
    assert tpskin.apply_transform is apply_transform


@settings(deadline=None)
@given(axes, angles)
def test_rotation_matrix_is_orthonormal_with_det_one(axis, angle):
    R = rotation_matrix(axis, angle)
    assert R.shape == (3, 3)
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-12)
    assert is_rotation(R)


@settings(deadline=None)
@given(axes, angles)
def test_rotation_matrix_matches_scipy_rotvec(axis, angle):
    n = np.asarray(axis) / np.linalg.norm(axis)
    expected = Rotation.from_rotvec(angle * n).as_matrix()
    np.testing.assert_allclose(rotation_matrix(axis, angle), expected, atol=1e-12)


@settings(deadline=None)
@given(axes, angles)
def test_rotation_matrix_keeps_the_axis_and_turns_by_the_angle(axis, angle):
    n = np.asarray(axis) / np.linalg.norm(axis)
    R = rotation_matrix(axis, angle)
    np.testing.assert_allclose(R @ n, n, atol=1e-12)
    # a vector orthogonal to n turns by the angle, counter-clockwise about n
    u = np.cross(n, [1.0, 0, 0]) if abs(n[0]) < 0.9 else np.cross(n, [0, 1.0, 0])
    u /= np.linalg.norm(u)
    Ru = R @ u
    assert np.dot(u, Ru) == pytest.approx(np.cos(angle), abs=1e-12)
    assert np.dot(np.cross(u, Ru), n) == pytest.approx(np.sin(angle), abs=1e-12)


def test_rotation_matrix_is_the_slide_formula():
    n = np.array([2.0, -1.0, 3.0]) / np.sqrt(14.0)
    phi = 0.7
    nx, ny, nz = n
    c, s, C = np.cos(phi), np.sin(phi), 1 - np.cos(phi)
    slide = np.array(
        [
            [c + nx**2 * C, nx * ny * C - nz * s, ny * s + nx * nz * C],
            [nz * s + nx * ny * C, c + ny**2 * C, -nx * s + ny * nz * C],
            [-ny * s + nx * nz * C, nx * s + ny * nz * C, c + nz**2 * C],  # slide: -nx s (typo)
        ]
    )
    np.testing.assert_allclose(rotation_matrix(n, phi), slide, atol=1e-15)
    typo = slide.copy()
    typo[2, 0] = -nx * s + nx * nz * C
    assert not is_rotation(typo)


def test_third_of_a_turn_about_the_diagonal_cycles_the_axes():
    R = rotation_matrix([1, 1, 1], 2 * np.pi / 3)
    np.testing.assert_allclose(np.eye(3) @ R.T, np.roll(np.eye(3), 1, axis=1), atol=1e-12)


def test_zero_angle_is_exactly_the_identity_and_full_turn_nearly():
    assert np.array_equal(rotation_matrix([0.3, -2, 5], 0.0), np.eye(3))
    np.testing.assert_allclose(rotation_matrix([0.3, -2, 5], 2 * np.pi), np.eye(3), atol=1e-12)


def test_rotation_matrix_algebra():
    n = np.array([1.0, 2.0, -0.5])
    a, b = 0.4, -1.3
    np.testing.assert_allclose(
        rotation_matrix(n, a) @ rotation_matrix(n, b), rotation_matrix(n, a + b), atol=1e-12
    )
    np.testing.assert_allclose(rotation_matrix(n, -a), rotation_matrix(n, a).T, atol=1e-15)
    np.testing.assert_allclose(rotation_matrix(n, a), rotation_matrix(-n, -a), atol=1e-15)
    np.testing.assert_allclose(rotation_matrix(n, a), rotation_matrix(10 * n, a), atol=1e-15)


def test_rotation_matrix_is_vectorised_over_angles_and_axes():
    angles_ = np.linspace(-np.pi, np.pi, 7)
    stack = rotation_matrix([0, 0, 1], angles_)
    assert stack.shape == (7, 3, 3)
    for R, phi in zip(stack, angles_, strict=True):
        np.testing.assert_allclose(R, rotation_matrix([0, 0, 1], phi), atol=1e-15)
    rng = np.random.default_rng(0)
    axes_ = rng.normal(size=(4, 5, 3))
    phis = rng.uniform(-3, 3, size=(4, 5))
    stack = rotation_matrix(axes_, phis)
    assert stack.shape == (4, 5, 3, 3)
    np.testing.assert_allclose(stack[2, 3], rotation_matrix(axes_[2, 3], phis[2, 3]), atol=1e-15)


@pytest.mark.parametrize(
    ("axis", "angle", "words"),
    [
        ([0, 0, 0], 1.0, ["axis", "non-zero"]),
        ([np.nan, 0, 1], 1.0, ["axis", "finite"]),
        ([0, 0, 1], np.inf, ["angle", "finite"]),
        ([0, 0, 1], np.nan, ["angle", "finite"]),
        ([0, 1], 1.0, ["axis", "(3,)", "(2,)"]),
        ([[0, 0, 1, 0]], 1.0, ["axis", "(..., 3)", "(1, 4)"]),
        ("z", 1.0, ["axis"]),
    ],
)
def test_rotation_matrix_rejects_bad_input(axis, angle, words):
    with pytest.raises(ValueError) as err:
        rotation_matrix(axis, angle)
    for word in words:
        assert word in str(err.value)


def test_rotation_matrix_rejects_a_zero_axis_in_a_stack_naming_its_index():
    with pytest.raises(ValueError, match=r"axis must be a non-zero vector.*\(1,\)"):
        rotation_matrix([[0, 0, 1], [0, 0, 0]], 1.0)


# --------------------------------------------------------------------------------------------------
# homogeneous transforms
# --------------------------------------------------------------------------------------------------
def test_homogeneous_layout_follows_the_conventions():
    R = rotation_matrix([0, 1, 0], 0.3)
    M = homogeneous(R, [1, 2, 3])
    np.testing.assert_array_equal(M[:3, :3], R)
    np.testing.assert_array_equal(M[:3, 3], [1, 2, 3])
    np.testing.assert_array_equal(M[3], [0, 0, 0, 1])
    assert homogeneous(rotation_matrix([0, 0, 1], np.zeros(5))).shape == (5, 4, 4)


def test_apply_transform_is_the_product_on_homogeneous_columns():
    rng = np.random.default_rng(1)
    M = homogeneous(rng.normal(size=(3, 3)), rng.normal(size=3))
    pts = rng.normal(size=(10, 3))
    columns = M @ np.vstack([pts.T, np.ones(10)])
    np.testing.assert_allclose(apply_transform(M, pts), columns[:3].T, atol=1e-12)


def test_translation_and_scaling():
    pts = np.array([[1.0, 2.0, 3.0], [-1.0, 0.0, 4.0]])
    np.testing.assert_array_equal(apply_transform(translation([1, -1, 2]), pts), pts + [1, -1, 2])
    np.testing.assert_array_equal(apply_transform(scaling([2, 3, 4]), pts), pts * [2, 3, 4])
    np.testing.assert_array_equal(apply_transform(scaling(0.5), pts), pts * 0.5)
    c = np.array([1.0, 1.0, 1.0])
    S = scaling([2, 3, 4], center=c)
    np.testing.assert_allclose(apply_transform(S, [c]), [c])
    np.testing.assert_allclose(apply_transform(S, pts), (pts - c) * [2, 3, 4] + c)
    assert np.linalg.det(scaling([2, 3, 4])[:3, :3]) == pytest.approx(24.0)


def test_reflection_is_an_isometry_with_det_minus_one():
    rng = np.random.default_rng(2)
    normal, point = rng.normal(size=3), rng.normal(size=3)
    S = reflection(normal, point)
    assert np.linalg.det(S[:3, :3]) == pytest.approx(-1.0)
    assert abs(np.linalg.det(S[:3, :3])) == pytest.approx(1.0)
    assert not is_rigid(S) and not is_rotation(S[:3, :3])
    np.testing.assert_allclose(S @ S, np.eye(4), atol=1e-12)  # a symmetry is an involution
    # points of the plane stay; the normal direction flips
    n = normal / np.linalg.norm(normal)
    in_plane = point + np.cross(n, rng.normal(size=(5, 3)))
    np.testing.assert_allclose(apply_transform(S, in_plane), in_plane, atol=1e-12)
    np.testing.assert_allclose(apply_transform(S, [point + n]), [point - n], atol=1e-12)


@pytest.mark.parametrize(
    "M",
    [
        translation([1.0, -2.0, 0.5]),
        rotation([1, 2, 3], 1.1, center=[0.5, 0.0, -1.0]),
        reflection([0, 1, 1], point=[1, 2, 3]),
        compose(rotation([0, 0, 1], 0.4), reflection([1, 0, 0]), translation([0, 3, 0])),
    ],
)
def test_isometries_keep_distances_and_have_unit_abs_det(M):
    rng = np.random.default_rng(3)
    pts = rng.normal(size=(20, 3))
    moved = apply_transform(M, pts)
    d_before = np.linalg.norm(pts[:, None] - pts[None], axis=-1)
    d_after = np.linalg.norm(moved[:, None] - moved[None], axis=-1)
    np.testing.assert_allclose(d_after, d_before, atol=1e-12)
    assert abs(np.linalg.det(M[:3, :3])) == pytest.approx(1.0)


def test_scaling_is_not_an_isometry():
    assert abs(np.linalg.det(scaling([2, 1, 1])[:3, :3])) != pytest.approx(1.0)


@settings(deadline=None)
@given(axes, angles, points3, points3)
def test_centred_rotation_is_T_R_T_inverse_and_keeps_the_centre(axis, angle, center, point):
    center = np.asarray(center)
    M = rotation(axis, angle, center=center)
    np.testing.assert_allclose(apply_transform(M, [center]), [center], atol=1e-9)
    T = translation(center)
    R = rotation_matrix(axis, angle)
    np.testing.assert_allclose(M, compose(T, homogeneous(R), rigid_inverse(T)), atol=1e-12)
    np.testing.assert_allclose(
        apply_transform(M, [point]), [R @ (np.asarray(point) - center) + center], atol=1e-9
    )


def test_rotation_without_centre_is_about_the_origin_and_vectorises():
    M = rotation([0, 0, 1], 0.3)
    np.testing.assert_array_equal(M[:3, :3], rotation_matrix([0, 0, 1], 0.3))
    np.testing.assert_array_equal(M[:3, 3], np.zeros(3))
    stack = rotation([0, 0, 1], np.linspace(0, 1, 4), center=[1, 0, 0])
    assert stack.shape == (4, 4, 4)
    np.testing.assert_allclose(stack[2], rotation([0, 0, 1], 2 / 3, center=[1, 0, 0]))


def test_compose_applies_the_rightmost_first():
    rng = np.random.default_rng(4)
    A, B, C = (random_rigid(rng) for _ in range(3))
    np.testing.assert_allclose(compose(A, B, C), A @ B @ C, atol=1e-12)
    pts = rng.normal(size=(6, 3))
    step = apply_transform(A, apply_transform(B, apply_transform(C, pts)))
    np.testing.assert_allclose(apply_transform(compose(A, B, C), pts), step, atol=1e-12)
    np.testing.assert_array_equal(compose(), np.eye(4))
    np.testing.assert_array_equal(compose(A), A)
    # stacks broadcast like @
    stack = rotation([0, 0, 1], np.linspace(0, 1, 3))
    assert compose(A, stack).shape == (3, 4, 4)


def test_compose_rejects_non_affine_transforms_naming_the_argument():
    bad = np.eye(4)
    bad[3, 0] = 1.0
    pattern = r"transforms\[1\] is not an affine transform.*\[0, 0, 0, 1\]"
    with pytest.raises(ValueError, match=pattern):
        compose(np.eye(4), bad)
    pattern = r"transforms\[0\] must have shape \(4, 4\) or \(\.\.\., 4, 4\)"
    with pytest.raises(ValueError, match=pattern):
        compose(np.eye(3))


def test_rigid_inverse_matches_the_general_inverse():
    rng = np.random.default_rng(5)
    M = random_rigid(rng)
    np.testing.assert_allclose(rigid_inverse(M), np.linalg.inv(M), atol=1e-12)
    np.testing.assert_allclose(rigid_inverse(M) @ M, np.eye(4), atol=1e-12)
    stack = np.stack([random_rigid(rng) for _ in range(5)])
    np.testing.assert_allclose(rigid_inverse(stack), np.linalg.inv(stack), atol=1e-12)


@pytest.mark.parametrize(
    ("M", "pattern"),
    [
        (scaling(2.0), r"M\[:3, :3\] must be a rotation"),
        (reflection([0, 0, 1]), r"M\[:3, :3\] must be a rotation.*det = -1"),
        (np.eye(3), r"M must have shape \(4, 4\) or \(\.\.\., 4, 4\), got \(3, 3\)"),
        (np.diag([1.0, 1.0, 1.0, 2.0]), r"M is not an affine transform"),
        (np.full((4, 4), np.nan), r"M must be finite"),
    ],
)
def test_rigid_inverse_rejects_non_rigid_transforms(M, pattern):
    with pytest.raises(ValueError, match=pattern):
        rigid_inverse(M)


def test_rigid_inverse_names_the_bad_transform_of_a_stack():
    stack = np.stack([np.eye(4), scaling(3.0)])
    with pytest.raises(ValueError, match=r"M\[\.\.\., :3, :3\]\[1\] must be a rotation"):
        rigid_inverse(stack)


def test_is_rotation_and_is_rigid():
    assert is_rotation(np.eye(3)) and is_rigid(np.eye(4))
    assert is_rotation(rotation_matrix([1, 0, 0], np.linspace(0, 3, 4)))
    assert not is_rotation(2 * np.eye(3))
    assert not is_rigid(homogeneous(np.diag([1.0, 1.0, -1.0])))
    projective = np.eye(4)
    projective[3, 2] = 1.0
    assert not is_rigid(projective)


def test_apply_transform_rejects_bad_shapes():
    with pytest.raises(ValueError, match=r"points must have shape \(n_points, 3\), got \(3,\)"):
        apply_transform(np.eye(4), [1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match=r"M must have shape \(4, 4\), got \(3, 3\)"):
        apply_transform(np.eye(3), [[1.0, 2.0, 3.0]])
    with pytest.raises(ValueError, match=r"t must have shape \(3,\)"):
        translation([1.0, 2.0])
    with pytest.raises(ValueError, match=r"normal must be a non-zero vector"):
        reflection([0, 0, 0])


def test_functions_do_not_modify_their_inputs():
    rng = np.random.default_rng(6)
    M = random_rigid(rng)
    pts = rng.normal(size=(8, 3))
    axis = np.array([0.0, 0.0, 2.0])
    angle = np.array([0.1, 0.2])
    center = np.array([1.0, 2.0, 3.0])
    inputs = (M, pts, axis, angle, center)
    copies = [a.copy() for a in inputs]
    out = apply_transform(M, pts)
    inv = rigid_inverse(M)
    rotation(axis, angle, center=center)
    rotation_matrix(axis, angle)
    scaling(axis, center=center)
    compose(M, inv)
    for original, copy in zip(inputs, copies, strict=True):
        np.testing.assert_array_equal(original, copy)
    out[:] = 0.0  # the result does not alias the input
    np.testing.assert_array_equal(pts, copies[1])


# --------------------------------------------------------------------------------------------------
# rigid_log / rigid_exp: the exponential map of rigid motions
# --------------------------------------------------------------------------------------------------
def twist_matrix(xi):
    """The 4x4 matrix [[ [phi n]x, rho ], [0, 0]] whose matrix exponential is rigid_exp(xi)."""
    x, y, z = xi[:3]
    out = np.zeros((4, 4))
    out[:3, :3] = [[0, -z, y], [z, 0, -x], [-y, x, 0]]
    out[:3, 3] = xi[3:]
    return out


def test_rigid_log_and_exp_are_exported():
    assert tpskin.rigid_log is tpskin.rotations.rigid_log
    assert tpskin.rigid_exp is tpskin.rotations.rigid_exp
    assert {"rigid_log", "rigid_exp"} <= set(tpskin.rotations.__all__)


@pytest.mark.parametrize("seed", range(6))
def test_rigid_exp_is_scipys_expm_of_the_twist_matrix(seed):
    from scipy.linalg import expm

    rng = np.random.default_rng(seed)
    xi = np.concatenate([rng.uniform(-1, 1, 3) * rng.uniform(0, 3), rng.normal(size=3)])
    np.testing.assert_allclose(rigid_exp(xi), expm(twist_matrix(xi)), atol=1e-12)


@pytest.mark.parametrize("seed", range(6))
def test_rigid_log_is_scipys_logm_and_round_trips(seed):
    from scipy.linalg import logm

    rng = np.random.default_rng(seed)
    M = random_rigid(rng)
    xi = rigid_log(M)
    np.testing.assert_allclose(twist_matrix(xi), np.real(logm(M)), atol=1e-9)
    np.testing.assert_allclose(rigid_exp(xi), M, atol=1e-12)
    assert np.linalg.norm(xi[:3]) <= np.pi + 1e-12  # the angle is at most 180 degrees


def test_rigid_log_of_a_centred_rotation_knows_where_the_axis_is():
    c = np.array([1.0, 2.0, -0.5])
    n = np.array([0.0, 0.6, 0.8])
    xi = rigid_log(rotation(n, 0.9, center=c))
    np.testing.assert_allclose(xi[:3], 0.9 * n, atol=1e-12)  # the rotation vector phi n
    np.testing.assert_allclose(xi[3:], -np.cross(0.9 * n, c), atol=1e-12)  # rho = -(phi n) x c
    np.testing.assert_allclose(rigid_log(translation([1, -2, 3])), [0, 0, 0, 1, -2, 3], atol=0)


@pytest.mark.parametrize("phi", [0.0, 1e-12, 1e-9, 1e-6, 1e-4, 2e-4, 1e-2])
def test_small_angles_round_trip_and_match_the_series(phi):
    from scipy.linalg import expm

    xi = np.array([phi * 0.6, 0.0, phi * 0.8, 0.3, -0.2, 0.5])
    M = rigid_exp(xi)
    np.testing.assert_allclose(M, expm(twist_matrix(xi)), atol=1e-14)
    np.testing.assert_allclose(rigid_log(M), xi, atol=1e-12)


@pytest.mark.parametrize("gap", [1e-3, 1e-6, 1e-9])
def test_near_a_half_turn_the_log_round_trips(gap):
    n = np.array([2.0, -1.0, 2.0]) / 3.0
    M = rotation(n, np.pi - gap, center=[0.5, 0.0, 1.0])
    xi = rigid_log(M)
    np.testing.assert_allclose(np.linalg.norm(xi[:3]), np.pi - gap, atol=1e-9)
    np.testing.assert_allclose(xi[:3] / np.linalg.norm(xi[:3]), n, atol=1e-8)
    np.testing.assert_allclose(rigid_exp(xi), M, atol=1e-9)
    half = rotation(n, np.pi, center=[0.5, 0.0, 1.0])  # exactly 180: n or -n, the same motion
    np.testing.assert_allclose(rigid_exp(rigid_log(half)), half, atol=1e-9)


def test_rigid_log_and_exp_take_stacks():
    rng = np.random.default_rng(7)
    M = np.stack([random_rigid(rng) for _ in range(5)]).reshape(5, 4, 4)
    xi = rigid_log(M)
    assert xi.shape == (5, 6)
    np.testing.assert_allclose(xi[2], rigid_log(M[2]), atol=0)
    np.testing.assert_allclose(rigid_exp(xi), M, atol=1e-12)
    assert rigid_exp(np.zeros((2, 3, 6))).shape == (2, 3, 4, 4)


def test_rigid_log_and_exp_refuse_what_they_cannot_read():
    with pytest.raises(ValueError, match="transform must have shape"):
        rigid_log(np.eye(3))
    with pytest.raises(ValueError, match="is not rigid"):
        rigid_log(scaling(2.0))
    with pytest.raises(ValueError, match="is not an affine transform"):
        rigid_log(np.ones((4, 4)))
    with pytest.raises(ValueError, match=r"xi must have shape \(6,\)"):
        rigid_exp([0.0, 0.0, 1.0])
    with pytest.raises(ValueError, match="xi"):
        rigid_exp([0.0, 0.0, np.nan, 0.0, 0.0, 0.0])

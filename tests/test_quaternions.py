"""Quaternions and dual quaternions: round trips, 180 degrees, q / -q, slerp, rigid motions."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation, Slerp

import tpskin
from tpskin.quaternions import (
    dual_quaternion_from_transform,
    dual_quaternion_multiply,
    dual_quaternion_normalize,
    dual_quaternion_to_transform,
    dual_quaternion_transform_points,
    quaternion_conjugate,
    quaternion_from_axis_angle,
    quaternion_from_matrix,
    quaternion_multiply,
    quaternion_normalize,
    quaternion_rotate,
    quaternion_slerp,
    quaternion_to_axis_angle,
    quaternion_to_matrix,
)
from tpskin.rotations import (
    apply_transform,
    homogeneous,
    is_rigid,
    reflection,
    rotation,
    rotation_matrix,
    scaling,
    translation,
)

coordinate = st.floats(-1.0, 1.0, allow_nan=False)
axes = st.tuples(coordinate, coordinate, coordinate).filter(lambda v: np.linalg.norm(v) > 0.1)
angles = st.floats(-np.pi, np.pi, allow_nan=False)
quaternions = st.tuples(*[coordinate] * 4).filter(lambda q: np.linalg.norm(q) > 0.1)
translations = st.tuples(*[st.floats(-10.0, 10.0, allow_nan=False)] * 3)


def same_rotation(q1, q2, atol=1e-12):
    """q1 and q2 are the same rotation: equal up to sign."""
    q1, q2 = np.asarray(q1), np.asarray(q2)
    return np.allclose(q1, q2, atol=atol) or np.allclose(q1, -q2, atol=atol)


def rotation_angle_between(q1, q2):
    """Angle of the rotation taking q1 to q2, in [0, pi]."""
    return float(quaternion_to_axis_angle(quaternion_multiply(q2, quaternion_conjugate(q1)))[1])


def random_rigid(rng, n=None):
    shape = () if n is None else (n,)
    q = quaternion_normalize(rng.normal(size=shape + (4,)))
    return homogeneous(quaternion_to_matrix(q), rng.normal(size=shape + (3,)) * 3)


def test_contract_names_are_exported_at_top_level():
    assert tpskin.quaternion_from_matrix is quaternion_from_matrix
    assert tpskin.quaternion_to_matrix is quaternion_to_matrix
    assert tpskin.quaternion_slerp is quaternion_slerp


# --------------------------------------------------------------------------------------------------
# axis-angle, matrix, quaternion
# --------------------------------------------------------------------------------------------------
@settings(deadline=None)
@given(axes, angles)
def test_axis_angle_matches_scipy_scalar_first(axis, angle):
    n = np.asarray(axis) / np.linalg.norm(axis)
    expected = Rotation.from_rotvec(angle * n).as_quat(scalar_first=True)
    q = quaternion_from_axis_angle(axis, angle)
    assert np.linalg.norm(q) == pytest.approx(1.0)
    assert same_rotation(q, expected)
    np.testing.assert_allclose(quaternion_to_matrix(q), rotation_matrix(axis, angle), atol=1e-12)


@settings(deadline=None)
@given(axes, st.floats(0.0, np.pi, allow_nan=False))
def test_axis_angle_round_trip(axis, angle):
    n = np.asarray(axis) / np.linalg.norm(axis)
    axis_back, angle_back = quaternion_to_axis_angle(quaternion_from_axis_angle(axis, angle))
    np.testing.assert_allclose(angle_back * axis_back, angle * n, atol=1e-12)


@settings(deadline=None)
@given(quaternions)
def test_matrix_round_trip_and_scipy(q):
    q = quaternion_normalize(q)
    R = quaternion_to_matrix(q)
    np.testing.assert_allclose(R, Rotation.from_quat(q, scalar_first=True).as_matrix(), atol=1e-12)
    back = quaternion_from_matrix(R)
    assert back[0] >= 0.0
    assert same_rotation(back, q)
    np.testing.assert_allclose(quaternion_to_matrix(back), R, atol=1e-12)
    assert same_rotation(back, Rotation.from_matrix(R).as_quat(scalar_first=True))


@pytest.mark.parametrize(
    "axis",
    [[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 0], [1, -1, 1], [0.3, -0.2, 0.9], [-1, 0, 1e-9]],
)
def test_exactly_half_a_turn(axis):
    n = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    R = 2.0 * np.outer(n, n) - np.eye(3)  # exactly 180 degrees: symmetric, trace -1
    q = quaternion_from_matrix(R)
    assert q[0] >= 0.0 and q[0] == pytest.approx(0.0, abs=1e-12)
    assert same_rotation(q, np.r_[0.0, n])
    np.testing.assert_allclose(quaternion_to_matrix(q), R, atol=1e-12)
    assert same_rotation(q, quaternion_from_axis_angle(n, np.pi))
    axis_back, angle_back = quaternion_to_axis_angle(q)
    assert angle_back == pytest.approx(np.pi)
    assert np.allclose(axis_back, n) or np.allclose(axis_back, -n)
    # from the lecture's matrix at phi = pi too (sin(pi) is 1.2e-16, not 0)
    R_pi = rotation_matrix(n, np.pi)
    np.testing.assert_allclose(quaternion_to_matrix(quaternion_from_matrix(R_pi)), R, atol=1e-12)


def test_half_turns_about_coordinate_axes_exactly():
    for i, diag in enumerate([[1, -1, -1], [-1, 1, -1], [-1, -1, 1]]):
        expected = np.zeros(4)
        expected[1 + i] = 1.0
        q = quaternion_from_matrix(np.diag(np.array(diag, float)))
        np.testing.assert_array_equal(q, expected)


@pytest.mark.parametrize("angle", [1e-15, 1e-12, 1e-9, 1e-6, np.pi - 1e-9, np.pi - 1e-6])
def test_tiny_and_nearly_half_turn_angles(angle):
    n = np.array([0.6, 0.0, -0.8])
    q = quaternion_from_axis_angle(n, angle)
    axis_back, angle_back = quaternion_to_axis_angle(q)
    assert angle_back == pytest.approx(angle, rel=1e-12)
    np.testing.assert_allclose(axis_back, n, atol=1e-12)
    # through the matrix, the rotation vector is accurate to rounding of the matrix entries
    R = rotation_matrix(n, angle)
    q_from_R = quaternion_from_matrix(R)
    assert same_rotation(q_from_R, q, atol=1e-12)
    axis_R, angle_R = quaternion_to_axis_angle(q_from_R)
    np.testing.assert_allclose(angle_R * axis_R, angle * n, atol=1e-12)


def test_identity():
    np.testing.assert_array_equal(quaternion_from_matrix(np.eye(3)), [1, 0, 0, 0])
    np.testing.assert_array_equal(quaternion_to_matrix([1, 0, 0, 0]), np.eye(3))
    axis, angle = quaternion_to_axis_angle([1.0, 0, 0, 0])
    np.testing.assert_array_equal(axis, [1, 0, 0])
    assert angle == 0.0


def test_q_and_minus_q_are_one_rotation():
    rng = np.random.default_rng(0)
    q = quaternion_normalize(rng.normal(size=(20, 4)))
    np.testing.assert_allclose(quaternion_to_matrix(-q), quaternion_to_matrix(q), atol=1e-15)
    pts = rng.normal(size=(20, 3))
    np.testing.assert_allclose(quaternion_rotate(-q, pts), quaternion_rotate(q, pts), atol=1e-12)
    a1, t1 = quaternion_to_axis_angle(q)
    a2, t2 = quaternion_to_axis_angle(-q)
    np.testing.assert_allclose(a1, a2, atol=1e-12)
    np.testing.assert_allclose(t1, t2, atol=1e-12)
    # from_matrix picks the representative with w >= 0
    back = quaternion_from_matrix(quaternion_to_matrix(q))
    np.testing.assert_allclose(back, np.where(q[:, :1] < 0, -q, q), atol=1e-12)


def test_from_matrix_accepts_4x4_and_stacks():
    rng = np.random.default_rng(1)
    M = random_rigid(rng, 6).reshape(2, 3, 4, 4)
    q = quaternion_from_matrix(M)
    assert q.shape == (2, 3, 4)
    np.testing.assert_allclose(quaternion_to_matrix(q), M[..., :3, :3], atol=1e-12)
    assert np.all(q[..., 0] >= 0)


def test_vectorised_shapes():
    rng = np.random.default_rng(2)
    axis = rng.normal(size=(5, 3))
    angle = rng.uniform(-3, 3, size=5)
    q = quaternion_from_axis_angle(axis, angle)
    assert q.shape == (5, 4)
    assert quaternion_from_axis_angle([0, 0, 1], np.zeros((2, 3))).shape == (2, 3, 4)
    assert quaternion_to_matrix(q).shape == (5, 3, 3)
    axes_back, angles_back = quaternion_to_axis_angle(q)
    assert axes_back.shape == (5, 3) and angles_back.shape == (5,)
    assert quaternion_multiply(q, q[0]).shape == (5, 4)


@pytest.mark.parametrize(
    ("R", "pattern"),
    [
        (2 * np.eye(3), r"R must be a rotation"),
        (np.diag([1.0, 1.0, -1.0]), r"R must be a rotation.*det = -1"),
        (np.eye(2), r"R must have shape \(3, 3\), \(4, 4\).*got \(2, 2\)"),
        (np.zeros(3), r"R must have shape.*got \(3,\)"),
        (scaling(2.0), r"R\[\.\.\., :3, :3\] must be a rotation"),
        (np.full((3, 3), np.nan), r"R must be finite"),
    ],
)
def test_from_matrix_rejects_non_rotations(R, pattern):
    with pytest.raises(ValueError, match=pattern):
        quaternion_from_matrix(R)


# --------------------------------------------------------------------------------------------------
# algebra
# --------------------------------------------------------------------------------------------------
@settings(deadline=None)
@given(quaternions, quaternions)
def test_product_is_the_matrix_product(q1, q2):
    q1, q2 = quaternion_normalize(q1), quaternion_normalize(q2)
    np.testing.assert_allclose(
        quaternion_to_matrix(quaternion_multiply(q1, q2)),
        quaternion_to_matrix(q1) @ quaternion_to_matrix(q2),
        atol=1e-12,
    )
    assert np.linalg.norm(quaternion_multiply(q1, q2)) == pytest.approx(1.0)


def test_hamilton_units():
    one, i, j, k = np.eye(4)
    for a, b, c in [(i, j, k), (j, k, i), (k, i, j)]:
        np.testing.assert_array_equal(quaternion_multiply(a, b), c)
        np.testing.assert_array_equal(quaternion_multiply(b, a), -c)
    for u in (i, j, k):
        np.testing.assert_array_equal(quaternion_multiply(u, u), -one)


def test_conjugate_is_the_inverse_rotation():
    q = quaternion_from_axis_angle([1, 2, 3], 0.9)
    q_bar = quaternion_conjugate(q)
    np.testing.assert_allclose(quaternion_multiply(q, q_bar), [1, 0, 0, 0], atol=1e-15)
    np.testing.assert_allclose(quaternion_to_matrix(q_bar), quaternion_to_matrix(q).T, atol=1e-15)


def test_normalize():
    np.testing.assert_allclose(quaternion_normalize([0.0, 0, 3, 4]), [0, 0, 0.6, 0.8])
    assert quaternion_normalize(np.ones((3, 2, 4))).shape == (3, 2, 4)
    with pytest.raises(ValueError, match=r"q is the zero quaternion"):
        quaternion_normalize([0.0, 0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match=r"q\[1\] is the zero quaternion"):
        quaternion_normalize([[1.0, 0, 0, 0], [0.0, 0, 0, 0]])
    with pytest.raises(ValueError, match=r"q must be finite"):
        quaternion_normalize([np.nan, 0, 0, 1])
    with pytest.raises(ValueError, match=r"q must have shape \(4,\) or \(\.\.\., 4\), got \(3,\)"):
        quaternion_normalize([1.0, 0, 0])
    with pytest.raises(ValueError, match=r"zero quaternion"):
        quaternion_to_matrix([0.0, 0, 0, 0])


def test_rotate_matches_the_matrix_and_accepts_one_quaternion_per_point():
    rng = np.random.default_rng(3)
    pts = rng.normal(size=(12, 3))
    q = quaternion_normalize(rng.normal(size=4))
    expected = pts @ quaternion_to_matrix(q).T
    np.testing.assert_allclose(quaternion_rotate(q, pts), expected, atol=1e-12)
    qs = quaternion_normalize(rng.normal(size=(12, 4)))
    expected = np.einsum("nij,nj->ni", quaternion_to_matrix(qs), pts)
    np.testing.assert_allclose(quaternion_rotate(qs, pts), expected, atol=1e-12)
    # a non-unit quaternion is normalised first
    np.testing.assert_allclose(quaternion_rotate(3 * q, pts), quaternion_rotate(q, pts), atol=1e-12)
    pattern = r"q must have shape \(4,\) or \(n_points, 4\) = \(12, 4\)"
    with pytest.raises(ValueError, match=pattern):
        quaternion_rotate(qs[:3], pts)
    with pytest.raises(ValueError, match=r"points must have shape \(n_points, 3\)"):
        quaternion_rotate(q, pts[:, :2])


# --------------------------------------------------------------------------------------------------
# slerp
# --------------------------------------------------------------------------------------------------
@settings(deadline=None)
@given(quaternions, quaternions, st.floats(0.0, 1.0))
def test_slerp_endpoints_unit_norm_and_constant_speed(q0, q1, t):
    q0, q1 = quaternion_normalize(q0), quaternion_normalize(q1)
    assert same_rotation(quaternion_slerp(q0, q1, 0.0), q0)
    assert same_rotation(quaternion_slerp(q0, q1, 1.0), q1)
    qt = quaternion_slerp(q0, q1, t)
    assert np.linalg.norm(qt) == pytest.approx(1.0)
    total = rotation_angle_between(q0, q1)
    assert rotation_angle_between(q0, qt) == pytest.approx(t * total, abs=1e-9)
    assert rotation_angle_between(qt, q1) == pytest.approx((1 - t) * total, abs=1e-9)


def test_slerp_takes_the_shorter_arc():
    q0 = np.array([1.0, 0.0, 0.0, 0.0])
    q1 = quaternion_from_axis_angle([0, 0, 1], np.radians(300))  # same as -60 degrees
    assert np.dot(q0, q1) < 0
    mid = quaternion_slerp(q0, q1, 0.5)
    assert same_rotation(mid, quaternion_from_axis_angle([0, 0, 1], np.radians(-30)))
    np.testing.assert_allclose(
        quaternion_slerp(q0, q1, 0.3), quaternion_slerp(q0, -q1, 0.3), atol=1e-15
    )
    for t in np.linspace(0, 1, 11):
        assert rotation_angle_between(q0, quaternion_slerp(q0, q1, t)) <= np.radians(60) + 1e-12


def test_slerp_matches_scipy():
    rng = np.random.default_rng(4)
    q0, q1 = quaternion_normalize(rng.normal(size=(2, 4)))
    t = np.linspace(0, 1, 9)
    ours = quaternion_slerp(q0, q1, t)
    assert ours.shape == (9, 4)
    key = Rotation.from_quat(np.stack([q0, q1]), scalar_first=True)
    theirs = Slerp([0.0, 1.0], key)(t).as_matrix()
    np.testing.assert_allclose(quaternion_to_matrix(ours), theirs, atol=1e-12)


def test_slerp_nearly_parallel_has_no_nan():
    q0 = quaternion_from_axis_angle([1, 2, 3], 0.5)
    for eps in (0.0, 1e-17, 1e-14, 1e-10, 1e-8, 1e-7):
        q1 = quaternion_normalize(q0 + eps * np.array([0.0, 1.0, -1.0, 0.5]))
        out = quaternion_slerp(q0, q1, np.linspace(0, 1, 5))
        assert np.all(np.isfinite(out))
        np.testing.assert_allclose(np.linalg.norm(out, axis=-1), 1.0)
        np.testing.assert_allclose(out[0], q0, atol=1e-15)
        np.testing.assert_allclose(out[-1], q1, atol=1e-15)
    np.testing.assert_allclose(quaternion_slerp(q0, -q0, 0.5), q0, atol=1e-15)


def test_slerp_broadcasts_over_pairs():
    rng = np.random.default_rng(5)
    q0 = quaternion_normalize(rng.normal(size=(4, 4)))
    q1 = quaternion_normalize(rng.normal(size=(4, 4)))
    out = quaternion_slerp(q0, q1, 0.25)
    assert out.shape == (4, 4)
    np.testing.assert_allclose(out[2], quaternion_slerp(q0[2], q1[2], 0.25))
    assert quaternion_slerp(q0, q1, np.linspace(0, 1, 3)[:, None]).shape == (3, 4, 4)
    with pytest.raises(ValueError, match=r"t must be finite"):
        quaternion_slerp(q0[0], q1[0], np.nan)


# --------------------------------------------------------------------------------------------------
# dual quaternions
# --------------------------------------------------------------------------------------------------
@settings(deadline=None)
@given(quaternions, translations)
def test_dual_quaternion_round_trip(q, t):
    M = homogeneous(quaternion_to_matrix(q), t)
    dq = dual_quaternion_from_transform(M)
    assert dq.shape == (8,)
    r, d = dq[:4], dq[4:]
    assert np.linalg.norm(r) == pytest.approx(1.0) and r[0] >= 0
    assert np.dot(r, d) == pytest.approx(0.0, abs=1e-12)  # unit dual quaternion
    np.testing.assert_allclose(d, 0.5 * quaternion_multiply(np.r_[0.0, t], r), atol=1e-12)
    np.testing.assert_allclose(dual_quaternion_to_transform(dq), M, atol=1e-12)
    np.testing.assert_allclose(dual_quaternion_to_transform(-dq), M, atol=1e-12)


def test_dual_quaternion_layout_of_pure_motions():
    dq = dual_quaternion_from_transform(translation([2, 4, 6]))
    np.testing.assert_allclose(dq, [1, 0, 0, 0, 0, 1, 2, 3])
    q = quaternion_from_axis_angle([0, 1, 0], 0.8)
    dq = dual_quaternion_from_transform(rotation([0, 1, 0], 0.8))
    np.testing.assert_allclose(dq, np.r_[q, 0, 0, 0, 0], atol=1e-15)


def test_dual_quaternion_product_is_the_matrix_product():
    rng = np.random.default_rng(6)
    A, B = random_rigid(rng, 10), random_rigid(rng, 10)
    a, b = dual_quaternion_from_transform(A), dual_quaternion_from_transform(B)
    ab = dual_quaternion_multiply(a, b)
    np.testing.assert_allclose(dual_quaternion_to_transform(ab), A @ B, atol=1e-12)
    expected = dual_quaternion_from_transform(A @ B)
    for got, want in zip(ab, expected, strict=True):
        assert same_rotation(got, want)  # equal up to the sign of the whole dual quaternion


def test_transform_points_equals_apply_transform():
    rng = np.random.default_rng(7)
    M = random_rigid(rng)
    pts = rng.normal(size=(15, 3))
    dq = dual_quaternion_from_transform(M)
    got = dual_quaternion_transform_points(dq, pts)
    np.testing.assert_allclose(got, apply_transform(M, pts), atol=1e-12)
    # one dual quaternion per point, as in dual quaternion skinning
    Ms = random_rigid(rng, 15)
    dqs = dual_quaternion_from_transform(Ms)
    expected = np.stack([apply_transform(m, p[None])[0] for m, p in zip(Ms, pts, strict=True)])
    np.testing.assert_allclose(dual_quaternion_transform_points(dqs, pts), expected, atol=1e-12)
    pattern = r"dq must have shape \(8,\) or \(n_points, 8\) = \(15, 8\)"
    with pytest.raises(ValueError, match=pattern):
        dual_quaternion_transform_points(dqs[:2], pts)


def test_dual_quaternion_normalize():
    rng = np.random.default_rng(8)
    M = random_rigid(rng, 5)
    dq = dual_quaternion_from_transform(M)
    np.testing.assert_allclose(dual_quaternion_normalize(dq), dq, atol=1e-12)
    # a scaled dual quaternion is the same rigid motion
    scaled = 2.5 * dq
    np.testing.assert_allclose(dual_quaternion_to_transform(scaled), M, atol=1e-12)
    np.testing.assert_allclose(dual_quaternion_normalize(scaled), dq, atol=1e-12)
    # a blend of two motions (what DQS does) normalises to a unit dual quaternion
    blend = 0.3 * dq[0] + 0.7 * dq[1]
    unit = dual_quaternion_normalize(blend)
    assert np.linalg.norm(unit[:4]) == pytest.approx(1.0)
    assert np.dot(unit[:4], unit[4:]) == pytest.approx(0.0, abs=1e-15)
    assert is_rigid(dual_quaternion_to_transform(blend))
    with pytest.raises(ValueError, match=r"dq has a zero real part"):
        dual_quaternion_normalize(np.r_[np.zeros(4), 1.0, 0, 0, 0])
    with pytest.raises(ValueError, match=r"dq\[1\] has a zero real part"):
        dual_quaternion_normalize(np.stack([dq[0], np.zeros(8)]))
    with pytest.raises(ValueError, match=r"dq must have shape \(8,\) or \(\.\.\., 8\), got \(4,\)"):
        dual_quaternion_normalize(np.ones(4))


def test_identical_blend_of_one_motion_gives_that_motion():
    rng = np.random.default_rng(9)
    M = random_rigid(rng)
    dq = dual_quaternion_from_transform(M)
    pts = rng.normal(size=(5, 3))
    got = dual_quaternion_transform_points(np.tile(dq, (5, 1)), pts)
    np.testing.assert_allclose(got, apply_transform(M, pts), atol=1e-12)


@pytest.mark.parametrize(
    ("M", "pattern"),
    [
        (scaling(2.0), r"M\[:3, :3\] must be a rotation"),
        (reflection([1, 0, 0]), r"M\[:3, :3\] must be a rotation"),
        (np.eye(3), r"M must have shape \(4, 4\) or \(\.\.\., 4, 4\), got \(3, 3\)"),
        (np.diag([1.0, 1, 1, 3]), r"M is not an affine transform"),
    ],
)
def test_dual_quaternion_from_transform_rejects_non_rigid(M, pattern):
    with pytest.raises(ValueError, match=pattern):
        dual_quaternion_from_transform(M)


def test_dual_quaternion_from_transform_names_the_bad_transform_of_a_stack():
    with pytest.raises(ValueError, match=r"\[2\] must be a rotation"):
        dual_quaternion_from_transform(np.stack([np.eye(4), np.eye(4), scaling(1.5)]))


def test_functions_do_not_modify_their_inputs():
    rng = np.random.default_rng(10)
    M = random_rigid(rng, 3)
    q = rng.normal(size=(3, 4))
    dq = 2.0 * dual_quaternion_from_transform(M)
    pts = rng.normal(size=(3, 3))
    inputs = (M, q, dq, pts)
    saved = [a.copy() for a in inputs]
    quaternion_normalize(q)
    quaternion_to_matrix(q)
    quaternion_to_axis_angle(q)
    quaternion_slerp(q[0], q[1], 0.5)
    quaternion_rotate(q, pts)
    quaternion_from_matrix(M)
    dual_quaternion_from_transform(M)
    dual_quaternion_normalize(dq)
    dual_quaternion_to_transform(dq)
    dual_quaternion_transform_points(dq, pts)
    for a, b in zip(inputs, saved, strict=True):
        np.testing.assert_array_equal(a, b)

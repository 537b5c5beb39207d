"""Position-dependent transforms (twist, bend, taper, translation), segmentation, blend shapes, FFD."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import tpskin
from tpskin.deformers import (
    bend,
    labels_along_axis,
    labels_by_plane,
    position_translation,
    segment_transform,
    segment_transform_loop,
    taper,
    twist,
    twist_loop,
)
from tpskin.rotations import apply_transform, rotation, rotation_matrix, scaling, translation


def cylinder(n_rings=11, n_around=12, length=2.0, radius=0.3):
    """Points of a cylinder along z, from z = 0 to z = length."""
    z = np.linspace(0.0, length, n_rings)
    a = np.linspace(0.0, 2 * np.pi, n_around, endpoint=False)
    zz, aa = np.meshgrid(z, a, indexing="ij")
    return np.c_[radius * np.cos(aa).ravel(), radius * np.sin(aa).ravel(), zz.ravel()]


def bar(n=21, length=np.pi, thickness=0.2):
    """Points of a flat bar along x from 0 to length, y = 0.1, z in [-thickness, thickness]."""
    x = np.linspace(0.0, length, n)
    h = np.array([-thickness, 0.0, thickness])
    xx, hh = np.meshgrid(x, h, indexing="ij")
    return np.c_[xx.ravel(), 0.1 * np.ones(xx.size), hh.ravel()]


def distance_to_line(points, point, direction):
    d = np.asarray(direction, float) / np.linalg.norm(direction)
    v = points - point
    return np.linalg.norm(v - np.outer(v @ d, d), axis=1)


# --------------------------------------------------------------------------------------------------
# twist
# --------------------------------------------------------------------------------------------------
def test_twist_of_angle_zero_is_exactly_the_identity():
    pts = cylinder()
    assert np.array_equal(twist(pts, rate=0.0), pts)
    assert np.array_equal(twist(pts, total_angle=0.0), pts)
    assert np.array_equal(twist(pts, axis=(1, 2, 3), rate=0.0, center=(0.3, 0.1, -2)), pts)


@pytest.mark.parametrize("time", [0.0, 0.1, 0.5, 1.0, 2.3])
def test_twist_reproduces_the_lecture_loop(time):
    # along x, as in the lecture's rotation about Vec(1, 0, 0)
    pts = cylinder()[:, [2, 0, 1]]
    lecture = pts.copy()
    for k in range(len(lecture)):  # for (k = 0; k < N; k++) { ... mesh.set_vertex(k, R * x); }
        x = lecture[k]
        angle = x[0] * np.pi * time
        R = rotation_matrix([1, 0, 0], angle)
        lecture[k] = R @ x
    np.testing.assert_allclose(twist(pts, axis=(1, 0, 0), rate=np.pi * time), lecture, atol=1e-12)


def test_twist_matches_its_per_vertex_reference():
    rng = np.random.default_rng(0)
    pts = rng.normal(size=(50, 3))
    kwargs = {"axis": (1.0, -2.0, 0.5), "rate": 0.8, "center": (0.2, 0.3, -0.1)}
    np.testing.assert_allclose(twist(pts, **kwargs), twist_loop(pts, **kwargs), atol=1e-12)


@settings(deadline=None)
@given(
    st.tuples(*[st.floats(-1, 1)] * 3).filter(lambda v: np.linalg.norm(v) > 0.1),
    st.floats(-5, 5),
    st.tuples(*[st.floats(-2, 2)] * 3),
)
def test_twist_keeps_the_distance_to_the_axis_and_the_height(axis, rate, center):
    pts = np.random.default_rng(1).normal(size=(30, 3))
    out = twist(pts, axis=axis, rate=rate, center=center)
    n = np.asarray(axis) / np.linalg.norm(axis)
    np.testing.assert_allclose(
        distance_to_line(out, center, n), distance_to_line(pts, center, n), atol=1e-9
    )
    np.testing.assert_allclose((out - center) @ n, (pts - center) @ n, atol=1e-9)


def test_twist_turns_each_cross_section_rigidly_by_its_angle():
    pts = cylinder(length=2.0)
    out = twist(pts, rate=np.pi / 4)
    for z in np.unique(pts[:, 2]):
        ring = pts[:, 2] == z
        R = rotation_matrix([0, 0, 1], np.pi / 4 * z)
        np.testing.assert_allclose(out[ring], pts[ring] @ R.T, atol=1e-12)


def test_twist_total_angle_is_the_lectures_z_over_zmax():
    pts = cylinder(length=2.0)
    phi = 1.2
    out = twist(pts, total_angle=phi)
    expected = np.array([rotation_matrix([0, 0, 1], phi * x[2] / 2.0) @ x for x in pts])
    np.testing.assert_allclose(out, expected, atol=1e-12)
    with pytest.raises(ValueError, match=r"total_angle needs points with a positive coordinate"):
        twist(pts - [0, 0, 5], total_angle=1.0)


def test_twists_about_one_axis_add_up():
    pts = cylinder()
    twice = twist(twist(pts, rate=0.3), rate=0.5)
    np.testing.assert_allclose(twice, twist(pts, rate=0.8), atol=1e-12)


def test_twist_rejects_bad_arguments():
    pts = cylinder()
    with pytest.raises(ValueError, match=r"exactly one of rate and total_angle"):
        twist(pts)
    with pytest.raises(ValueError, match=r"exactly one of rate and total_angle"):
        twist(pts, rate=1.0, total_angle=1.0)
    with pytest.raises(ValueError, match=r"axis must be a non-zero vector"):
        twist(pts, axis=(0, 0, 0), rate=1.0)
    with pytest.raises(ValueError, match=r"rate must be finite"):
        twist(pts, rate=np.nan)
    pattern = r"points must have shape \(n_points, 3\) = \(5, 3\), got \(5, 2\)"
    with pytest.raises(ValueError, match=pattern):
        twist(np.zeros((5, 2)), rate=1.0)
    with pytest.raises(ValueError, match=r"center must have shape \(3,\)"):
        twist(pts, rate=1.0, center=(0, 0))


# --------------------------------------------------------------------------------------------------
# bend
# --------------------------------------------------------------------------------------------------
def test_bend_of_zero_is_exactly_the_identity():
    pts = bar()
    assert np.array_equal(bend(pts, angle=0.0), pts)
    assert np.array_equal(bend(pts, curvature=0.0, region=(0.5, 1.0)), pts)


def test_bend_maps_the_neutral_line_to_a_circle_and_keeps_its_length():
    x = np.linspace(0.0, 2.0, 41)
    line = np.c_[x, np.zeros_like(x), np.zeros_like(x)]
    k = 1.5
    out = bend(line, curvature=k)
    centre = np.array([0.0, 0.0, 1.0 / k])
    np.testing.assert_allclose(np.linalg.norm(out - centre, axis=1), 1.0 / k, atol=1e-12)
    # arc length: the angle seen from the centre grows as k * s
    seen = np.arctan2(out[:, 0], -(out[:, 2] - centre[2]))
    np.testing.assert_allclose(seen, k * x, atol=1e-12)


def test_bend_by_a_full_turn_closes_the_bar():
    x = np.linspace(0.0, 1.0, 9)
    line = np.c_[x, np.zeros_like(x), np.zeros_like(x)]
    out = bend(line, angle=2 * np.pi)
    np.testing.assert_allclose(out[-1], out[0], atol=1e-12)


def test_bend_inside_the_region_is_a_rotation_about_the_centre_of_curvature():
    pts = bar(length=3.0)
    start, stop, k = 0.5, 2.5, 0.7
    out = bend(pts, curvature=k, region=(start, stop))
    for p, q in zip(pts, out, strict=True):
        s = np.clip(p[0], start, stop)
        theta = k * (s - start)
        # about d x u = x cross z = -y, through the centre of curvature
        M = rotation([0, -1, 0], theta, center=[start, 0.0, 1.0 / k])
        base = np.array([start, p[1], p[2]])  # the cross-section moved back to the start
        tangent = M[:3, :3] @ [1.0, 0.0, 0.0]
        expected = apply_transform(M, [base])[0] + (p[0] - s) * tangent
        if p[0] <= start:
            expected = p
        np.testing.assert_allclose(q, expected, atol=1e-12)


def test_bend_leaves_points_before_the_region_untouched_and_moves_those_after_rigidly():
    pts = bar(length=3.0)
    out = bend(pts, angle=1.0, region=(1.0, 2.0))
    before = pts[:, 0] <= 1.0
    assert np.array_equal(out[before], pts[before])
    after = pts[:, 0] >= 2.0
    d0 = np.linalg.norm(pts[after][:, None] - pts[after][None], axis=-1)
    d1 = np.linalg.norm(out[after][:, None] - out[after][None], axis=-1)
    np.testing.assert_allclose(d1, d0, atol=1e-12)
    np.testing.assert_array_equal(out[:, 1], pts[:, 1])  # the direction d x u is untouched


def test_bend_along_another_axis_is_the_rotated_bend():
    pts = bar()
    R = rotation_matrix([1, 1, 1], 2 * np.pi / 3)  # x -> y, z -> x
    rotated = pts @ R.T
    out = bend(rotated, angle=1.3, axis=R @ [1, 0, 0], toward=R @ [0, 0, 1])
    np.testing.assert_allclose(out, bend(pts, angle=1.3) @ R.T, atol=1e-12)


def test_bend_by_a_negative_angle_is_the_mirrored_bend():
    pts = bar()
    mirror = np.array([1.0, 1.0, -1.0])  # the plane h = 0 swaps toward and -toward
    np.testing.assert_allclose(
        bend(pts, angle=-0.9), bend(pts * mirror, angle=0.9) * mirror, atol=1e-12
    )


def test_bend_rejects_bad_arguments():
    pts = bar()
    with pytest.raises(ValueError, match=r"toward must not be parallel to axis"):
        bend(pts, angle=1.0, toward=(2, 0, 0))
    with pytest.raises(ValueError, match=r"exactly one of angle and curvature"):
        bend(pts, angle=1.0, curvature=1.0)
    with pytest.raises(ValueError, match=r"region must be \(start, stop\) with start <= stop"):
        bend(pts, angle=1.0, region=(2.0, 1.0))
    with pytest.raises(ValueError, match=r"region must have shape \(2,\)"):
        bend(pts, angle=1.0, region=(2.0,))
    with pytest.raises(ValueError, match=r"angle needs a region of positive length"):
        bend(pts, angle=1.0, region=(1.0, 1.0))


# --------------------------------------------------------------------------------------------------
# taper and position-dependent translation
# --------------------------------------------------------------------------------------------------
def test_taper_scales_the_cross_sections_and_keeps_the_height():
    pts = cylinder(length=2.0, radius=0.5)
    out = taper(pts, rate=-0.25)
    np.testing.assert_array_equal(out[:, 2], pts[:, 2])
    factor = 1 - 0.25 * pts[:, 2]
    np.testing.assert_allclose(np.linalg.norm(out[:, :2], axis=1), 0.5 * factor, atol=1e-12)
    # same as the per-point scaling diag(r, r, 1)
    S = [scaling([f, f, 1.0])[:3, :3] for f in factor]
    expected = np.array([s @ p for s, p in zip(S, pts, strict=True)])
    np.testing.assert_allclose(out, expected, atol=1e-12)
    assert np.array_equal(taper(pts, rate=0.0), pts)


def test_taper_with_a_profile_and_an_offset_axis():
    pts = cylinder(length=1.0, radius=1.0) + [1.0, 2.0, 0.0]
    out = taper(pts, profile=lambda s: np.exp(-s), center=(1.0, 2.0, 0.0))
    np.testing.assert_allclose(
        distance_to_line(out, [1.0, 2.0, 0.0], [0, 0, 1]), np.exp(-pts[:, 2]), atol=1e-12
    )
    pattern = r"profile\(s\) must return shape \(n_points,\) = \(132,\)"
    with pytest.raises(ValueError, match=pattern):
        taper(pts, profile=lambda s: np.ones(3))
    with pytest.raises(ValueError, match=r"profile\(s\) must return finite values"):
        taper(pts, profile=lambda s: np.full(s.shape, np.inf))
    with pytest.raises(ValueError, match=r"exactly one of rate and profile"):
        taper(pts)


def test_position_translation():
    pts = cylinder()
    out = position_translation(pts, amount=0.5)
    np.testing.assert_allclose(out, pts + np.outer(0.5 * pts[:, 2], [1, 0, 0]), atol=1e-15)
    out = position_translation(pts, amount=np.sin, direction=(0, 2, 0))
    np.testing.assert_allclose(out, pts + np.outer(np.sin(pts[:, 2]), [0, 1, 0]), atol=1e-15)
    out = position_translation(pts, amount=lambda s: s**2, direction=(0, 0, 1), axis=(1, 0, 0))
    np.testing.assert_allclose(out, pts + np.outer(pts[:, 0] ** 2, [0, 0, 1]), atol=1e-15)
    assert np.array_equal(position_translation(pts, amount=0.0), pts)
    with pytest.raises(ValueError, match=r"direction must be a non-zero vector"):
        position_translation(pts, amount=1.0, direction=(0, 0, 0))
    with pytest.raises(ValueError, match=r"amount\(s\) must return shape"):
        position_translation(pts, amount=lambda s: s[:2])


# --------------------------------------------------------------------------------------------------
# segmentation
# --------------------------------------------------------------------------------------------------
def test_segment_transform_with_identities_gives_the_input():
    pts = cylinder()
    labels = labels_along_axis(pts, [0.5, 1.0, 1.5])
    assert set(labels.tolist()) == {0, 1, 2, 3}
    assert np.array_equal(segment_transform(pts, labels, np.tile(np.eye(4), (4, 1, 1))), pts)
    assert np.array_equal(segment_transform(pts, np.full(len(pts), -1), np.zeros((0, 4, 4))), pts)


def test_segment_transform_moves_each_part_by_its_transform():
    pts = cylinder()
    labels = labels_along_axis(pts, [1.0])
    labels[pts[:, 2] < 0.5] = -1  # the base does not move
    M = np.stack([translation([0, 0, 1.0]), rotation([1, 0, 0], 0.5, center=[0, 0, 1])])
    out = segment_transform(pts, labels, M)
    for label, T in [(0, M[0]), (1, M[1])]:
        part = labels == label
        np.testing.assert_allclose(out[part], apply_transform(T, pts[part]), atol=1e-15)
    assert np.array_equal(out[labels == -1], pts[labels == -1])
    np.testing.assert_allclose(out, segment_transform_loop(pts, labels, M), atol=1e-12)


def test_labels_by_plane():
    pts = cylinder()
    labels = labels_by_plane(pts, point=(0, 0, 1), normal=(0, 0, 3))
    assert labels.dtype == np.int64
    np.testing.assert_array_equal(labels, np.where(pts[:, 2] > 1, 0, -1))
    labels = labels_by_plane(pts, point=(0, 0, 1), normal=(0, 0, -1), below=1, above=2)
    np.testing.assert_array_equal(labels, np.where(pts[:, 2] < 1, 2, 1))
    with pytest.raises(ValueError, match=r"normal must be a non-zero vector"):
        labels_by_plane(pts, (0, 0, 0), (0, 0, 0))


def test_labels_along_axis():
    pts = np.c_[np.zeros(5), np.arange(5.0), np.zeros(5)]
    labels = labels_along_axis(pts, [1.0, 3.0], axis=(0, 1, 0))
    np.testing.assert_array_equal(labels, [0, 1, 1, 2, 2])
    with pytest.raises(ValueError, match=r"cuts must be strictly increasing"):
        labels_along_axis(pts, [3.0, 1.0])


def test_segment_transform_rejects_bad_input():
    pts = cylinder()
    n = len(pts)
    one = np.eye(4)[None]
    with pytest.raises(ValueError, match=r"labels\[0\] = 2 is not a segment: .*n_labels = 1"):
        segment_transform(pts, np.full(n, 2), one)
    with pytest.raises(ValueError, match=r"labels\[0\] = -2 is not a segment"):
        segment_transform(pts, np.full(n, -2), one)
    pattern = rf"labels must have shape \(n_points,\) = \({n},\), got \(3,\)"
    with pytest.raises(ValueError, match=pattern):
        segment_transform(pts, [0, 0, 0], one)
    with pytest.raises(ValueError, match=r"labels must hold integers"):
        segment_transform(pts, np.full(n, 0.5), one)
    with pytest.raises(ValueError, match=r"transforms must have shape \(n_labels, 4, 4\)"):
        segment_transform(pts, np.zeros(n, int), np.eye(4))
    bad = one.copy()
    bad[0, 3, 3] = 2.0
    with pytest.raises(ValueError, match=r"transforms\[0\] is not an affine transform"):
        segment_transform(pts, np.zeros(n, int), bad)


# --------------------------------------------------------------------------------------------------
# purity
# --------------------------------------------------------------------------------------------------
def _lift_top(p):
    return segment_transform(p, labels_by_plane(p, (0, 0, 1), (0, 0, 1)), [translation([1, 0, 0])])


@pytest.mark.parametrize(
    "deform",
    [
        lambda p: twist(p, rate=1.0),
        lambda p: twist(p, total_angle=1.0),
        lambda p: bend(p, angle=1.0),
        lambda p: taper(p, rate=0.3),
        lambda p: taper(p, profile=lambda s: 1 + 0 * s),
        lambda p: position_translation(p, amount=0.3),
        _lift_top,
        lambda p: segment_transform(p, np.full(len(p), -1), np.zeros((0, 4, 4))),
    ],
)
def test_deformers_do_not_modify_their_input(deform):
    pts = cylinder()
    saved = pts.copy()
    pts.flags.writeable = False  # any write would raise
    out = deform(pts)
    np.testing.assert_array_equal(pts, saved)
    assert out.shape == pts.shape
    out[:] = 0.0  # the result never aliases the input, not even for identities
    np.testing.assert_array_equal(pts, saved)


# ------------------------------------------------------------------------------ blend shapes


def test_blend_shapes_is_the_base_plus_the_weighted_deltas():
    rng = np.random.default_rng(0)
    base = rng.normal(size=(30, 3))
    targets = rng.normal(size=(4, 30, 3))
    weights = np.array([0.2, -0.5, 1.0, 0.0])
    expected = base.copy()
    for w, t in zip(weights, targets, strict=True):  # the formula, one target at a time
        expected += w * (t - base)
    np.testing.assert_allclose(tpskin.blend_shapes(base, targets, weights), expected, atol=1e-14)
    # weight 0 everywhere: the base; a single weight 1: that target exactly
    np.testing.assert_array_equal(tpskin.blend_shapes(base, targets, np.zeros(4)), base)
    np.testing.assert_allclose(tpskin.blend_shapes(base, targets, [0, 0, 1, 0]), targets[2])


def test_blend_shapes_add_up_and_translate_with_the_scene():
    rng = np.random.default_rng(1)
    base, targets = rng.normal(size=(10, 3)), rng.normal(size=(2, 10, 3))
    both = tpskin.blend_shapes(base, targets, [0.3, 0.6])
    one = tpskin.blend_shapes(base, targets[:1], [0.3]) - base
    other = tpskin.blend_shapes(base, targets[1:], [0.6]) - base
    np.testing.assert_allclose(both, base + one + other, atol=1e-14)
    shift = np.array([1.0, -2.0, 0.5])
    np.testing.assert_allclose(
        tpskin.blend_shapes(base + shift, targets + shift, [0.3, 0.6]), both + shift, atol=1e-14
    )


def test_blend_shapes_errors_name_the_shapes():
    base, targets = np.zeros((5, 3)), np.zeros((2, 5, 3))
    with pytest.raises(
        ValueError, match=r"targets must have shape .* = \(2, 5, 3\), got \(2, 4, 3\)"
    ):
        tpskin.blend_shapes(base, targets[:, :4], [1.0, 0.0])
    with pytest.raises(
        ValueError, match=r"weights must have shape \(n_targets,\) = \(2,\), got \(3,\)"
    ):
        tpskin.blend_shapes(base, targets, [1.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="base must have shape"):
        tpskin.blend_shapes(base[:, :2], targets, [1.0, 0.0])


# ------------------------------------------------------------------------------ FFD

BOX = {"lower": [-1.0, 0.0, 0.5], "upper": [2.0, 1.0, 3.0]}


def inside_points(rng, n=50):
    lo, hi = np.array(BOX["lower"]), np.array(BOX["upper"])
    return lo + rng.random((n, 3)) * (hi - lo)


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 2**32 - 1), st.tuples(*(3 * [st.integers(2, 5)])))
def test_ffd_rest_lattice_is_the_identity_and_affine_lattices_are_affine_maps(seed, shape):
    rng = np.random.default_rng(seed)
    points = inside_points(rng)
    rest = tpskin.ffd_lattice(shape, **BOX)
    np.testing.assert_allclose(tpskin.ffd(points, rest, **BOX), points, atol=1e-12)
    A = np.eye(4)
    A[:3, :3] = rng.normal(size=(3, 3))
    A[:3, 3] = rng.normal(size=3)
    moved = tpskin.ffd(
        points, tpskin.apply_transform(A, rest.reshape(-1, 3)).reshape(rest.shape), **BOX
    )
    np.testing.assert_allclose(moved, tpskin.apply_transform(A, points), atol=1e-10)


def de_casteljau(control, s):
    """A Bézier curve by repeated linear interpolation (an independent evaluation)."""
    pts = np.array(control, dtype=float)
    while len(pts) > 1:
        pts = (1 - s) * pts[:-1] + s * pts[1:]
    return pts[0]


def test_ffd_equals_nested_de_casteljau_on_a_random_lattice():
    rng = np.random.default_rng(5)
    lattice = tpskin.ffd_lattice((4, 3, 2), **BOX) + 0.3 * rng.normal(size=(4, 3, 2, 3))
    points = inside_points(rng, 20)
    got = tpskin.ffd(points, lattice, **BOX)
    lo, hi = np.array(BOX["lower"]), np.array(BOX["upper"])
    for p, x in zip(points, got, strict=True):
        s, t, u = (p - lo) / (hi - lo)
        along_z = [[de_casteljau(lattice[i, j], u) for j in range(3)] for i in range(4)]
        along_y = [de_casteljau(along_z[i], t) for i in range(4)]
        np.testing.assert_allclose(x, de_casteljau(along_y, s), atol=1e-12)


def test_ffd_with_two_points_per_axis_is_trilinear_and_corners_are_interpolated():
    rng = np.random.default_rng(2)
    lattice = rng.normal(size=(2, 2, 2, 3))
    lo, hi = np.array(BOX["lower"]), np.array(BOX["upper"])
    corners = np.array([[i, j, k] for i in (0, 1) for j in (0, 1) for k in (0, 1)])
    got = tpskin.ffd(lo + corners * (hi - lo), lattice, **BOX)
    np.testing.assert_allclose(
        got, lattice[corners[:, 0], corners[:, 1], corners[:, 2]], atol=1e-12
    )
    s, t, u = 0.25, 0.5, 0.75
    trilinear = sum(
        (s if i else 1 - s) * (t if j else 1 - t) * (u if k else 1 - u) * lattice[i, j, k]
        for i, j, k in corners
    )
    np.testing.assert_allclose(
        tpskin.ffd([lo + [s, t, u] * (hi - lo)], lattice, **BOX)[0], trilinear, atol=1e-12
    )


def test_bernstein_partition_of_unity_and_linear_precision():
    s = np.linspace(0.0, 1.0, 11)
    for n in (1, 2, 5):
        B = tpskin.bernstein(n, s)
        np.testing.assert_allclose(B.sum(axis=1), 1.0, atol=1e-14)
        np.testing.assert_allclose(B @ (np.arange(n + 1) / n), s, atol=1e-14)
        assert (B >= 0).all()


def test_ffd_moving_one_control_point_moves_the_points_near_it_most():
    lattice = tpskin.ffd_lattice((3, 3, 3), **BOX)
    lattice[1, 1, 2] += [0.0, 0.0, 1.0]  # pull the middle of the top face up
    lo, hi = np.array(BOX["lower"]), np.array(BOX["upper"])
    points = lo + np.array([[0.5, 0.5, 0.9], [0.5, 0.5, 0.1], [0.05, 0.05, 0.9]]) * (hi - lo)
    lift = tpskin.ffd(points, lattice, **BOX)[:, 2] - points[:, 2]
    # the lift is B_1^2(s) B_1^2(t) B_2^2(u): 0.5 * 0.5 * 0.81 at the first point
    np.testing.assert_allclose(lift, [0.5 * 0.5 * 0.81, 0.5 * 0.5 * 0.01, 0.095 * 0.095 * 0.81])


def test_ffd_errors_name_what_and_where():
    points = np.zeros((3, 3))
    with pytest.raises(ValueError, match="at least 2 points on each axis"):
        tpskin.ffd(points, np.zeros((3, 1, 2, 3)), lower=[0, 0, 0], upper=[1, 1, 1])
    with pytest.raises(
        ValueError, match=r"lattice must have shape \(l\+1, m\+1, p\+1, 3\), got \(3, 3, 3\)"
    ):
        tpskin.ffd(points, np.zeros((3, 3, 3)), lower=[0, 0, 0], upper=[1, 1, 1])
    with pytest.raises(ValueError, match=r"upper > lower on every axis, got lower\[1\] = 1"):
        tpskin.ffd(points, np.zeros((2, 2, 2, 3)), lower=[0, 1, 0], upper=[1, 1, 1])
    with pytest.raises(ValueError, match="at least 2 points on each axis"):
        tpskin.ffd_lattice((2, 2, 1), lower=[0, 0, 0], upper=[1, 1, 1])
    with pytest.raises(ValueError, match="points must have shape"):
        tpskin.ffd(np.zeros((3, 2)), np.zeros((2, 2, 2, 3)), lower=[0, 0, 0], upper=[1, 1, 1])
    with pytest.raises(ValueError, match="lattice must be finite"):
        tpskin.ffd(points, np.full((2, 2, 2, 3), np.nan), lower=[0, 0, 0], upper=[1, 1, 1])

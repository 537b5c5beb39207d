"""Skinning weights: the cylindrical distance, inverse-distance weights, layouts, and weights that
follow the surface (geodesic, bone heat) instead of leaking across a gap."""

import igl
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import tpskin
from tpskin import (
    bone_heat_weights,
    geodesic_weights,
    inverse_distance_weights,
    nearest_bone,
    normalize_weights,
    point_segment_distance,
    rigid_weights,
    to_dense,
    to_sparse,
    validate_weights,
)
from tpskin._geometry import cotangent_laplacian

ARM_BONES = np.array([[[0.0, 0, 0], [1, 0, 0]], [[1, 0, 0], [2, 0, 0]]])
coords = st.floats(-3, 3, allow_nan=False, allow_infinity=False)


def assert_valid(weights):
    assert np.all(np.isfinite(weights))
    assert weights.min() >= 0.0
    np.testing.assert_allclose(weights.sum(axis=1), 1.0, atol=1e-12)


# ------------------------------------------------------------------------------ distance


def test_point_segment_distance_by_hand():
    pts = [[0.5, 2, 0], [-3, 0, 4], [1, 0, 0], [5, 0, 0], [0.25, 0, 0]]
    np.testing.assert_allclose(point_segment_distance(pts, [0, 0, 0], [1, 0, 0]), [2, 5, 0, 4, 0])


@settings(max_examples=80, deadline=None)
@given(
    arrays(np.float64, (5, 3), elements=coords),
    arrays(np.float64, (3,), elements=coords),
    arrays(np.float64, (3,), elements=coords),
)
def test_point_segment_distance_matches_brute_force_sampling(points, a, b):
    length = np.linalg.norm(b - a)
    if length < 1e-3:
        b = a + [1.0, 0.0, 0.0]
        length = 1.0
    n = 4001
    samples = a + np.linspace(0, 1, n)[:, None] * (b - a)
    brute = np.linalg.norm(points[:, None] - samples[None], axis=2).min(axis=1)
    d = point_segment_distance(points, a, b)
    # the sampled minimum is an upper bound, at most half a sample spacing above the true distance
    assert np.all(d <= brute + 1e-12)
    assert np.all(brute - d <= 0.5 * length / (n - 1) + 1e-12)


def test_point_segment_distance_is_vectorised_over_segments():
    rng = np.random.default_rng(0)
    pts, a, b = rng.normal(size=(7, 3)), rng.normal(size=(4, 3)), rng.normal(size=(4, 3))
    d = point_segment_distance(pts, a, b)
    assert d.shape == (7, 4)
    for j in range(4):
        np.testing.assert_allclose(d[:, j], point_segment_distance(pts, a[j], b[j]))


def test_zero_length_segment_is_an_error_naming_it():
    with pytest.raises(
        ValueError, match=r"segment 1 has zero length: a\[1\] = b\[1\] = \[1.0, 2.0, 3.0\]"
    ):
        point_segment_distance([[0, 0, 0]], [[0, 0, 0], [1, 2, 3]], [[1, 0, 0], [1, 2, 3]])
    with pytest.raises(ValueError, match="segment 0 has zero length"):
        inverse_distance_weights([[0, 0, 0]], [[[1, 1, 1], [1, 1, 1]]])
    with pytest.raises(ValueError, match=r"segments must have shape \(n_segments, 2, 3\)"):
        inverse_distance_weights([[0, 0, 0]], [[1, 1, 1], [1, 1, 1]])


# ------------------------------------------------------------------------------ weights


def test_nearest_bone_and_rigid_weights_split_the_arm_at_the_elbow():
    x = np.linspace(0.05, 1.95, 20)
    pts = np.stack([x, 0.2 * np.ones(20), np.zeros(20)], axis=1)
    labels = nearest_bone(pts, ARM_BONES)
    np.testing.assert_array_equal(labels, (x > 1).astype(int))
    w = rigid_weights(pts, ARM_BONES)
    np.testing.assert_array_equal(w, np.eye(2)[labels])


def test_inverse_distance_weights_are_the_lecture_formula():
    pts = np.array([[0.3, 0.4, 0.1], [1.5, -0.2, 0.7], [2.5, 1.0, 0.0]])
    d = point_segment_distance(pts, ARM_BONES[:, 0], ARM_BONES[:, 1])
    alpha = 1.0 / d
    expected = alpha / alpha.sum(axis=1, keepdims=True)  # omega_i = alpha_i / (alpha_1 + alpha_2)
    np.testing.assert_allclose(
        inverse_distance_weights(pts, ARM_BONES, epsilon=1e-12), expected, rtol=1e-9
    )
    squared = 1.0 / d**2
    np.testing.assert_allclose(
        inverse_distance_weights(pts, ARM_BONES, power=2, epsilon=1e-12),
        squared / squared.sum(axis=1, keepdims=True),
        rtol=1e-9,
    )


def test_weights_on_the_axis_and_at_the_bone_ends_are_finite_and_sum_to_one():
    on_axis = np.array([[0.0, 0, 0], [0.5, 0, 0], [1, 0, 0], [1.5, 0, 0], [2, 0, 0]])
    for power in (1.0, 2.0, 4.0):
        w = inverse_distance_weights(on_axis, ARM_BONES, power=power)
        assert_valid(w)
        assert w[1, 0] > 0.999 and w[3, 1] > 0.999  # in the middle of a bone: that bone
        np.testing.assert_allclose(w[2], [0.5, 0.5])  # on the elbow: half and half
        assert w[0, 0] > 0.999 and w[4, 1] > 0.999  # at the free ends


@settings(max_examples=60, deadline=None)
@given(
    arrays(np.float64, (20, 3), elements=coords),
    st.sampled_from([1.0, 2.0, 3.0]),
    st.sampled_from([None, 1, 2]),
)
def test_inverse_distance_weights_are_always_a_partition_of_unity(points, power, k):
    three = np.array([[[0.0, 0, 0], [1, 0, 0]], [[1, 0, 0], [2, 0, 0]], [[1, 0, 0], [1, 1, 0]]])
    w = inverse_distance_weights(points, three, power=power, max_influences=k)
    assert_valid(w)
    if k is not None:
        assert np.all((w > 0).sum(axis=1) <= k)


def test_more_power_localises_and_one_influence_is_rigid():
    pts = np.array([[0.3, 0.4, 0.1], [1.5, -0.2, 0.7], [0.9, 0.1, 0.0]])
    w1 = inverse_distance_weights(pts, ARM_BONES, power=1)
    w2 = inverse_distance_weights(pts, ARM_BONES, power=2)
    assert np.all(w2.max(axis=1) > w1.max(axis=1))
    np.testing.assert_array_equal(
        inverse_distance_weights(pts, ARM_BONES, max_influences=1), rigid_weights(pts, ARM_BONES)
    )


def test_bad_options_are_errors():
    with pytest.raises(ValueError, match="power must be positive"):
        inverse_distance_weights([[0, 1, 0]], ARM_BONES, power=0)
    with pytest.raises(ValueError, match="epsilon must be positive"):
        inverse_distance_weights([[0, 1, 0]], ARM_BONES, epsilon=0)
    with pytest.raises(ValueError, match="max_influences"):
        inverse_distance_weights([[0, 1, 0]], ARM_BONES, max_influences=0)


# ------------------------------------------------------------------------------ layouts


def test_sparse_dense_round_trip():
    rng = np.random.default_rng(2)
    dense = np.zeros((30, 6))
    for i in range(30):
        bones = rng.choice(6, size=3, replace=False)
        dense[i, bones] = rng.random(3) + 0.1
    dense /= dense.sum(axis=1, keepdims=True)
    idx, w = to_sparse(dense, 3)
    assert idx.shape == w.shape == (30, 3) and idx.dtype == np.int64 and w.dtype == np.float64
    assert np.all(np.diff(w, axis=1) <= 0)  # sorted by decreasing weight
    np.testing.assert_allclose(to_dense((idx, w), 6), dense, atol=1e-15)
    # truncating to 2 keeps the two largest and renormalises
    idx2, w2 = to_sparse(dense, 2)
    np.testing.assert_allclose(w2.sum(axis=1), 1.0)
    np.testing.assert_array_equal(idx2, idx[:, :2])
    np.testing.assert_allclose(w2, w[:, :2] / w[:, :2].sum(axis=1, keepdims=True))


def test_to_sparse_pads_like_gltf():
    idx, w = to_sparse([[0.25, 0.75]], 4)
    np.testing.assert_array_equal(idx, [[1, 0, 0, 0]])
    np.testing.assert_array_equal(w, [[0.75, 0.25, 0.0, 0.0]])
    np.testing.assert_array_equal(to_dense((idx, w), 2), [[0.25, 0.75]])


def test_validate_weights_accepts_both_layouts_and_names_what_is_wrong():
    dense = np.array([[0.5, 0.5, 0.0], [0.0, 0.0, 1.0]])
    np.testing.assert_array_equal(validate_weights(dense, 2, 3), dense)
    idx, w = validate_weights(
        (np.array([[0, 1], [2, 0]]), np.array([[0.5, 0.5], [1.0, 0.0]])), 2, 3
    )
    assert idx.dtype == np.int64
    with pytest.raises(
        ValueError,
        match=r"weights must have shape \(n_vertices, n_bones\) = \(2, 4\), got \(2, 3\)",
    ):
        validate_weights(dense, 2, 4)
    with pytest.raises(
        ValueError,
        match=r"weights must have shape \(n_vertices, n_bones\) = \(3, 3\), got \(2, 3\)",
    ):
        validate_weights(dense, 3, 3)
    with pytest.raises(ValueError, match=r"non-negative.*weights\[0, 1\] = -0.5"):
        validate_weights([[1.5, -0.5]])
    with pytest.raises(ValueError, match=r"row 1 sums to 0.9"):
        validate_weights([[1.0, 0.0], [0.4, 0.5]])
    with pytest.raises(
        ValueError,
        match=r"bone_indices\)\[1, 0\] = 3 is not a bone: expected 0 <= index < n_bones = 3",
    ):
        validate_weights((np.array([[0], [3]]), np.array([[1.0], [1.0]])), 2, 3)
    with pytest.raises(
        ValueError,
        match=r"bone_indices\) must have shape \(n_vertices, k\) = \(2, 2\), got \(2, 1\)",
    ):
        validate_weights((np.array([[0], [1]]), np.array([[0.5, 0.5], [1.0, 0.0]])), 2, 3)
    with pytest.raises(ValueError, match="pair"):
        validate_weights((np.array([[0]]),))


def test_normalize_weights():
    np.testing.assert_allclose(
        normalize_weights([[1.0, 3.0], [2.0, 0.0]]), [[0.25, 0.75], [1.0, 0.0]]
    )
    idx, w = normalize_weights((np.array([[0, 1]]), np.array([[2.0, 2.0]])))
    np.testing.assert_allclose(w, [[0.5, 0.5]])
    with pytest.raises(ValueError, match="row 1 of the weights is all zeros"):
        normalize_weights([[1.0, 0.0], [0.0, 0.0]])


def test_weight_functions_do_not_modify_their_inputs():
    pts = np.array([[0.3, 0.4, 0.1], [1.5, -0.2, 0.7]])
    bones = ARM_BONES.copy()
    dense = np.array([[0.2, 0.8], [1.0, 0.0]])
    copies = pts.copy(), bones.copy(), dense.copy()
    inverse_distance_weights(pts, bones, max_influences=1)
    rigid_weights(pts, bones)
    to_sparse(dense, 1)
    normalize_weights(dense)
    for a, b in zip((pts, bones, dense), copies, strict=True):
        np.testing.assert_array_equal(a, b)


# ------------------------------------------------------------------------------ better weights


def u_tube(gap=0.3, radius=0.2, length=2.0, n_around=16, step=0.05):
    """Two parallel fingers joined by a U-bend: a tube of radius ``radius`` along the centre line
    finger A (y = +gap, x from length to 0), a half circle through (-gap, 0, 0), finger B
    (y = -gap). Returns vertices, faces and three bones: finger A, finger B, the palm."""
    n_line = int(round(length / step)) + 1
    x = np.linspace(length, 0, n_line)
    line_a = np.stack([x, np.full(n_line, gap), np.zeros(n_line)], axis=1)
    s = np.linspace(0, np.pi, int(np.ceil(np.pi * gap / step)) + 1)[1:-1]
    arc = np.stack([-gap * np.sin(s), gap * np.cos(s), np.zeros_like(s)], axis=1)
    arc_tangent = np.stack([-np.cos(s), -np.sin(s), np.zeros_like(s)], axis=1)
    centre = np.concatenate([line_a, arc, line_a[::-1] * [1, -1, 1]])
    tangent = np.concatenate(
        [np.tile([-1.0, 0, 0], (n_line, 1)), arc_tangent, np.tile([1.0, 0, 0], (n_line, 1))]
    )
    z = np.array([0.0, 0.0, 1.0])
    normal = np.cross(z, tangent)
    theta = 2 * np.pi * np.arange(n_around) / n_around
    ring = np.cos(theta)[None, :, None] * normal[:, None] + np.sin(theta)[None, :, None] * z
    vertices = (centre[:, None] + radius * ring).reshape(-1, 3)
    k, j = np.meshgrid(np.arange(len(centre) - 1), np.arange(n_around), indexing="ij")
    a = (k * n_around + j).ravel()
    b = (k * n_around + (j + 1) % n_around).ravel()
    faces = np.concatenate(
        [np.stack([a, b, b + n_around], 1), np.stack([a, b + n_around, a + n_around], 1)]
    )
    bones = np.array(
        [
            [[0, gap, 0], [length, gap, 0]],
            [[0, -gap, 0], [length, -gap, 0]],
            [[-gap, gap, 0], [-gap, -gap, 0]],
        ]
    )
    return vertices, faces, bones


def test_u_tube_fixture_is_a_consistent_tube():
    trimesh = pytest.importorskip("trimesh")
    vertices, faces, _ = u_tube()
    mesh = trimesh.Trimesh(vertices, faces, process=False)
    assert mesh.is_winding_consistent
    assert mesh.volume > 0  # outward normals (trimesh closes the two open ends for the volume)


def test_surface_weights_do_not_leak_across_the_gap_between_fingers():
    vertices, faces, bones = u_tube(gap=0.3, radius=0.2)
    # the inner side of finger A, half way up: 0.2 from its own bone, 0.4 from finger B's bone in
    # space, but more than 2 away from it along the skin (down the finger, round the bend, up B)
    v = int(np.argmin(np.linalg.norm(vertices - [1.5, 0.1, 0.0], axis=1)))
    d = point_segment_distance(vertices[v : v + 1], bones[:, 0], bones[:, 1])[0]
    np.testing.assert_allclose(d[:2], [0.2, 0.4], atol=1e-12)

    euclid = inverse_distance_weights(vertices, bones)
    geodesic = geodesic_weights(vertices, faces, bones)
    heat = bone_heat_weights(vertices, faces, bones)
    for w in (euclid, geodesic, heat):
        assert_valid(w)
    assert euclid[v, 1] > 0.25  # the Euclidean leak: a third of the vertex follows the wrong finger
    assert geodesic[v, 1] < 0.1
    assert heat[v, 1] < 1e-3

    # over the whole far half of finger A, surface weights leak far less than Euclidean ones
    finger_a = (vertices[:, 1] > 0) & (vertices[:, 0] > 1.0)
    assert euclid[finger_a, 1].max() > 0.3
    assert np.all(geodesic[finger_a, 1] <= euclid[finger_a, 1] + 1e-12)
    assert geodesic[finger_a, 1].max() < 0.5 * euclid[finger_a, 1].max()
    assert heat[finger_a, 1].max() < 1e-3
    assert heat[finger_a, 0].min() > 0.99
    # sharper falloff: the geodesic leak nearly vanishes with power 2, the Euclidean one does not
    assert geodesic_weights(vertices, faces, bones, power=2)[finger_a, 1].max() < 0.05
    assert inverse_distance_weights(vertices, bones, power=2)[finger_a, 1].max() > 0.15


def test_bone_heat_on_the_arm_is_symmetric_and_smooth():
    arm = tpskin.assets.arm(n_around=16, n_rings=33)
    w = bone_heat_weights(arm.vertices, arm.faces, ARM_BONES)
    assert_valid(w)
    x = arm.vertices[:, 0]
    elbow_ring = np.isclose(x, 1.0) & (
        np.abs(np.linalg.norm(arm.vertices[:, 1:], axis=1) - 0.2) < 1e-9
    )
    assert elbow_ring.sum() == 16
    np.testing.assert_allclose(
        w[elbow_ring], 0.5, atol=1e-9
    )  # the arm is symmetric about the elbow
    assert np.all(w[x < 0.5, 0] > 0.95) and np.all(w[x > 1.5, 1] > 0.95)
    # the forearm's weight grows along the arm (ring by ring)
    rings = np.unique(np.round(x, 9))
    means = [w[np.isclose(x, r), 1].mean() for r in rings]
    assert np.all(np.diff(means) >= -1e-12)
    np.testing.assert_allclose(
        bone_heat_weights(arm.vertices, arm.faces, ARM_BONES, max_influences=1).sum(axis=1), 1.0
    )


def test_geodesic_weights_on_the_arm_are_valid_and_split_at_the_elbow():
    arm = tpskin.assets.arm(n_around=16, n_rings=33)
    w = geodesic_weights(arm.vertices, arm.faces, ARM_BONES)
    assert_valid(w)
    x = arm.vertices[:, 0]
    assert np.all(w[x < 0.9, 0] > 0.5) and np.all(w[x > 1.1, 1] > 0.5)


def test_cotangent_laplacian_matches_libigl():
    arm = tpskin.assets.arm(n_around=12, n_rings=9)
    L, mass = cotangent_laplacian(arm.vertices, arm.faces)
    L_igl = igl.cotmatrix(arm.vertices, arm.faces)
    np.testing.assert_allclose(L.toarray(), L_igl.toarray(), atol=1e-12)
    M_igl = igl.massmatrix(arm.vertices, arm.faces, igl.MASSMATRIX_TYPE_BARYCENTRIC)
    np.testing.assert_allclose(mass, M_igl.diagonal(), atol=1e-14)


def test_degenerate_face_is_an_error_for_bone_heat():
    v = np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0], [0, 1, 0]])
    with pytest.raises(ValueError, match=r"faces\[0\].*degenerate"):
        bone_heat_weights(v, [[0, 1, 2], [0, 1, 3]], ARM_BONES)


# ------------------------------------------------------------------------------ geodesic distance


def test_geodesic_distance_on_a_grid_is_exact_along_its_lines():
    grid = tpskin.assets.grid(5, 5, width=2.0, depth=2.0)  # spacing 0.5
    v = grid.vertices
    corner = int(np.argmin(v[:, 0] + v[:, 1]))
    d = tpskin.geodesic_distance(v, grid.faces, corner)
    assert d.shape == (len(v),) and d[corner] == 0.0
    on_edge = np.isclose(v[:, 1], v[corner, 1])  # the boundary row through the corner
    np.testing.assert_allclose(d[on_edge], np.abs(v[on_edge, 0] - v[corner, 0]), atol=1e-12)
    # never shorter than the straight line, and equal to scipy's Dijkstra on the edge graph
    assert np.all(d >= np.linalg.norm(v - v[corner], axis=1) - 1e-12)
    edges = tpskin.unique_edges(grid.faces, len(v))
    lengths = np.linalg.norm(v[edges[:, 0]] - v[edges[:, 1]], axis=1)
    import scipy.sparse as sp
    from scipy.sparse.csgraph import shortest_path

    graph = sp.coo_matrix((lengths, (edges[:, 0], edges[:, 1])), shape=(len(v), len(v)))
    np.testing.assert_allclose(d, shortest_path(graph, directed=False, indices=corner), atol=1e-12)


def test_geodesic_distance_from_several_sources_is_the_nearest_one():
    arm = tpskin.assets.arm(n_around=8, n_rings=9)
    sources = [0, 17, 40, 17]
    d = tpskin.geodesic_distance(arm.vertices, arm.faces, sources)
    each = np.stack([tpskin.geodesic_distance(arm.vertices, arm.faces, s) for s in sources])
    np.testing.assert_allclose(d, each.min(axis=0), atol=0)
    assert np.all(d[sources] == 0.0)


def test_geodesic_distance_follows_the_skin_not_the_air():
    vertices, faces, _ = u_tube(gap=0.3, radius=0.2)
    a = int(np.argmin(np.linalg.norm(vertices - [1.5, 0.1, 0.0], axis=1)))  # inner side of A
    b = int(np.argmin(np.linalg.norm(vertices - [1.5, -0.1, 0.0], axis=1)))  # facing it, on B
    d = tpskin.geodesic_distance(vertices, faces, a)
    assert np.linalg.norm(vertices[a] - vertices[b]) < 0.25
    assert d[b] > 2 * 1.5  # down finger A, round the bend, up finger B


def test_unreachable_vertices_are_at_infinity():
    square = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], dtype=float)
    two = np.concatenate([square, square + [5, 0, 0], [[9.0, 9.0, 9.0]]])  # and a lonely vertex
    faces = np.array([[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]])
    d = tpskin.geodesic_distance(two, faces, [1])
    np.testing.assert_allclose(d[:4], [1.0, 0.0, 1.0, 2.0], atol=1e-12)  # 3 via 0 or 2
    assert np.all(np.isinf(d[4:]))
    np.testing.assert_allclose(tpskin.geodesic_distance(two, faces, [1, 8])[8], 0.0)


def test_geodesic_distance_errors():
    square = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]
    faces = [[0, 1, 2], [0, 2, 3]]
    with pytest.raises(ValueError, match=r"sources\[1\] = 4 is not a vertex index"):
        tpskin.geodesic_distance(square, faces, [0, 4])
    with pytest.raises(ValueError, match="sources is empty"):
        tpskin.geodesic_distance(square, faces, [])
    with pytest.raises(ValueError, match="sources must hold integers"):
        tpskin.geodesic_distance(square, faces, [0.5])
    with pytest.raises(ValueError, match="not a vertex index"):
        tpskin.geodesic_distance(square, [[0, 1, 7]], 0)

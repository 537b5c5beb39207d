"""Skinning: rigid motions are reproduced exactly, LBS collapses and candy-wraps, DQS does not;
LBS against libigl, DQS against the quaternion module, volumes against analytic values."""

import igl
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

import tpskin
from tpskin import (
    Skeleton,
    dual_quaternion_skinning,
    enclosed_volume,
    inverse_distance_weights,
    linear_blend_skinning,
    linear_blend_skinning_loop,
    rigid_skinning,
    rigid_skinning_loop,
    ring_radius,
    to_sparse,
)
from tpskin.quaternions import dual_quaternion_from_transform, dual_quaternion_transform_points
from tpskin.rotations import rotation, rotation_matrix

RADIUS = 0.2


@pytest.fixture(scope="module")
def arm():
    """The two-bone lab: a tube along x from 0 to 2, elbow at x = 1, inverse-distance weights."""
    mesh = tpskin.assets.arm(n_around=24, n_rings=41, length=2.0, radius=RADIUS)
    skeleton = Skeleton.from_joints(
        ["upper_arm", "forearm"], [-1, 0], [[0, 0, 0], [1, 0, 0]], tips={"forearm": [2, 0, 0]}
    )
    weights = inverse_distance_weights(mesh.vertices, skeleton.bone_segments())
    x, r = mesh.vertices[:, 0], np.linalg.norm(mesh.vertices[:, 1:], axis=1)
    elbow_ring = np.flatnonzero(np.isclose(x, 1.0) & np.isclose(r, RADIUS))
    assert len(elbow_ring) == 24
    return mesh, skeleton, weights, elbow_ring


def random_rigid(rng):
    M = np.eye(4)
    M[:3, :3] = Rotation.random(random_state=rng).as_matrix()
    M[:3, 3] = rng.normal(size=3)
    return M


def random_weights(rng, n_vertices, n_bones, k=None):
    w = rng.random((n_vertices, n_bones)) + 0.01
    if k is not None:  # keep k random bones per vertex
        drop = np.argsort(rng.random((n_vertices, n_bones)), axis=1)[:, k:]
        np.put_along_axis(w, drop, 0.0, axis=1)
    return w / w.sum(axis=1, keepdims=True)


def radial_normals(vertices):
    """Outward normals of the arm's side (radial); the two cap centres on the axis get -x and +x."""
    n = vertices.copy()
    n[:, 0] = 0.0
    on_axis = np.linalg.norm(n, axis=1) < 1e-12
    n[on_axis, 0] = np.sign(vertices[on_axis, 0] - 1.0)
    return n / np.linalg.norm(n, axis=1, keepdims=True)


# ------------------------------------------------------------------------------ rigid motions


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 5), st.sampled_from([None, 1, 2]))
def test_one_rigid_motion_on_every_bone_is_that_motion(seed, n_bones, k):
    rng = np.random.default_rng(seed)
    vertices = rng.normal(size=(40, 3))
    normals = rng.normal(size=(40, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    M = random_rigid(rng)
    transforms = np.tile(M, (n_bones, 1, 1))
    dense = random_weights(rng, 40, n_bones)
    expected = vertices @ M[:3, :3].T + M[:3, 3]
    expected_normals = normals @ M[:3, :3].T
    layouts = [dense] if k is None else [dense, to_sparse(dense, min(k, n_bones))]
    for weights in layouts:
        for skin in (linear_blend_skinning, dual_quaternion_skinning):
            x, n = skin(vertices, weights, transforms, normals=normals)
            np.testing.assert_allclose(x, expected, atol=1e-10)
            np.testing.assert_allclose(n, expected_normals, atol=1e-10)
        np.testing.assert_allclose(
            rigid_skinning(vertices, weights, transforms), expected, atol=1e-10
        )


def test_identity_transforms_leave_the_mesh_in_place(arm):
    mesh, skeleton, weights, _ = arm
    S = skeleton.skinning_transforms(skeleton.rest_pose())
    for skin in (linear_blend_skinning, dual_quaternion_skinning):
        np.testing.assert_allclose(skin(mesh.vertices, weights, S), mesh.vertices, atol=1e-12)


# ------------------------------------------------------------------------------ LBS


def test_lbs_vectorised_equals_the_lecture_loop():
    rng = np.random.default_rng(4)
    vertices = rng.normal(size=(50, 3))
    transforms = np.stack([random_rigid(rng) for _ in range(4)])
    transforms[2, :3, :3] *= 1.5  # LBS accepts any affine map
    dense = random_weights(rng, 50, 4, k=3)
    sparse = to_sparse(dense, 3)
    fast = linear_blend_skinning(vertices, dense, transforms)
    np.testing.assert_allclose(
        fast, linear_blend_skinning_loop(vertices, dense, transforms), atol=1e-12
    )
    np.testing.assert_allclose(
        linear_blend_skinning(vertices, sparse, transforms), fast, atol=1e-12
    )
    np.testing.assert_allclose(
        linear_blend_skinning_loop(vertices, sparse, transforms), fast, atol=1e-12
    )


def test_lbs_matches_libigl(arm):
    mesh, skeleton, weights, _ = arm
    rots = np.stack([rotation_matrix([0, 1, 1], 0.4), rotation_matrix([0, 0, 1], 1.9)])
    S = skeleton.skinning_transforms(rots)
    # libigl: V' = M T, with M = lbs_matrix(V, W) and T the stack of the transposed 3x4 matrices
    M = igl.lbs_matrix(mesh.vertices, weights)
    T = S[:, :3, :].transpose(0, 2, 1).reshape(-1, 3)
    np.testing.assert_allclose(linear_blend_skinning(mesh.vertices, weights, S), M @ T, atol=1e-12)


def test_lbs_normals_use_the_inverse_transpose():
    rng = np.random.default_rng(5)
    vertices, normals = rng.normal(size=(20, 3)), rng.normal(size=(20, 3))
    transforms = np.stack([random_rigid(rng), random_rigid(rng)])
    transforms[1, :3, :3] = transforms[1, :3, :3] @ np.diag([1.0, 2.0, 0.5])  # non-rigid
    weights = random_weights(rng, 20, 2)
    _, n = linear_blend_skinning(vertices, weights, transforms, normals=normals)
    for i in range(20):
        A = weights[i, 0] * transforms[0, :3, :3] + weights[i, 1] * transforms[1, :3, :3]
        expected = np.linalg.inv(A).T @ normals[i]
        np.testing.assert_allclose(n[i], expected / np.linalg.norm(expected), atol=1e-10)


def test_rigid_skinning_follows_one_bone(arm):
    mesh, skeleton, weights, _ = arm
    S = skeleton.skinning_transforms(np.stack([np.eye(3), rotation_matrix([0, 0, 1], np.pi / 2)]))
    labels = tpskin.nearest_bone(mesh.vertices, skeleton.bone_segments())
    x = rigid_skinning(mesh.vertices, labels, S)
    np.testing.assert_allclose(x, rigid_skinning_loop(mesh.vertices, labels, S), atol=1e-12)
    np.testing.assert_allclose(rigid_skinning(mesh.vertices, weights, S), x, atol=1e-12)
    fore = labels == 1
    np.testing.assert_allclose(
        x[fore], mesh.vertices[fore] @ S[1, :3, :3].T + S[1, :3, 3], atol=1e-12
    )
    np.testing.assert_allclose(x[~fore], mesh.vertices[~fore], atol=1e-12)


# ------------------------------------------------------------------------------ DQS


def test_dqs_matches_a_per_vertex_blend_with_the_quaternion_module():
    rng = np.random.default_rng(6)
    vertices = rng.normal(size=(30, 3))
    transforms = np.stack([random_rigid(rng) for _ in range(3)])
    weights = random_weights(rng, 30, 3)
    dq = dual_quaternion_from_transform(transforms)
    expected = np.zeros_like(vertices)
    for i in range(30):
        pivot = dq[np.argmax(weights[i]), :4]
        b = sum(weights[i, j] * np.sign(dq[j, :4] @ pivot) * dq[j] for j in range(3))
        expected[i] = dual_quaternion_transform_points(b, vertices[i : i + 1])[0]
    np.testing.assert_allclose(
        dual_quaternion_skinning(vertices, weights, transforms), expected, atol=1e-12
    )
    np.testing.assert_allclose(
        dual_quaternion_skinning(vertices, to_sparse(weights, 3), transforms), expected, atol=1e-12
    )


def test_dqs_q_and_minus_q_give_the_same_result():
    rng = np.random.default_rng(7)
    vertices = rng.normal(size=(25, 3))
    transforms = np.stack([random_rigid(rng) for _ in range(4)])
    weights = random_weights(rng, 25, 4)
    dq = dual_quaternion_from_transform(transforms)
    reference = dual_quaternion_skinning(vertices, weights, transforms)
    np.testing.assert_allclose(
        dual_quaternion_skinning(vertices, weights, dq), reference, atol=1e-12
    )
    for flips in ([-1, 1, 1, 1], [1, -1, -1, 1], [-1, -1, -1, -1]):
        flipped = dq * np.array(flips)[:, None]
        np.testing.assert_allclose(
            dual_quaternion_skinning(vertices, weights, flipped), reference, atol=1e-12
        )
        np.testing.assert_allclose(
            dual_quaternion_skinning(vertices, to_sparse(weights, 4), flipped),
            reference,
            atol=1e-12,
        )


def test_dqs_blends_antipodal_quaternions_the_short_way():
    # +179 and -179 degrees about z are 2 degrees apart; their quaternions have a negative dot
    # product. Half way between them is the half turn, not the identity.
    a, b = np.radians(179.0), np.radians(-179.0)
    transforms = np.stack([rotation([0, 0, 1], a), rotation([0, 0, 1], b)])
    dq = dual_quaternion_from_transform(transforms)
    assert dq[0, :4] @ dq[1, :4] < 0
    x = dual_quaternion_skinning([[1.0, 0, 0]], [[0.5, 0.5]], transforms)
    np.testing.assert_allclose(x, [[-1.0, 0.0, 0.0]], atol=1e-12)


def test_dqs_rejects_non_rigid_transforms_naming_the_bone():
    transforms = np.tile(np.eye(4), (3, 1, 1))
    transforms[2, :3, :3] *= 2.0
    with pytest.raises(ValueError, match=r"transforms\[2\] is not rigid"):
        dual_quaternion_skinning(np.zeros((1, 3)), [[0.0, 0.0, 1.0]], transforms)
    with pytest.raises(ValueError, match=r"transforms must have shape \(n_bones, 4, 4\)"):
        dual_quaternion_skinning(np.zeros((1, 3)), [[1.0]], np.eye(4))


# ------------------------------------------------------------------------------ the artefacts


@pytest.mark.parametrize("twist_degrees", [60, 120, 170])
def test_candy_wrapper_lbs_shrinks_the_twisted_joint_dqs_does_not(arm, twist_degrees):
    mesh, skeleton, weights, ring = arm
    phi = np.radians(twist_degrees)
    # twist the forearm about its own axis (its local x, the world x axis)
    S = skeleton.skinning_transforms(np.stack([np.eye(3), rotation_matrix([1, 0, 0], phi)]))
    np.testing.assert_allclose(weights[ring], 0.5)  # the elbow ring is half upper arm, half forearm
    lbs, lbs_n = linear_blend_skinning(
        mesh.vertices, weights, S, normals=radial_normals(mesh.vertices)
    )
    dqs, dqs_n = dual_quaternion_skinning(
        mesh.vertices, weights, S, normals=radial_normals(mesh.vertices)
    )
    axis = dict(center=[0, 0, 0], axis=[1, 0, 0])
    # (I + R_phi) / 2 scales the plane perpendicular to the axis by cos(phi / 2)
    assert ring_radius(lbs, ring, **axis) == pytest.approx(RADIUS * np.cos(phi / 2), rel=1e-12)
    assert ring_radius(dqs, ring, **axis) == pytest.approx(RADIUS, rel=1e-12)
    # DQS keeps *every* side vertex at its distance to the axis: a pure twist is a rotation about x
    side = np.isclose(np.linalg.norm(mesh.vertices[:, 1:], axis=1), RADIUS)
    np.testing.assert_allclose(np.linalg.norm(dqs[side, 1:], axis=1), RADIUS, rtol=1e-12)
    np.testing.assert_allclose(dqs[:, 0], mesh.vertices[:, 0], atol=1e-12)
    # DQS normals stay radial; LBS normals stay radial too here (the blend is a scaled rotation)
    np.testing.assert_allclose(
        np.einsum("ij,ij->i", dqs_n[side], radial_normals(dqs[side])), 1.0, atol=1e-12
    )
    np.testing.assert_allclose(
        np.einsum("ij,ij->i", lbs_n[ring], radial_normals(lbs[ring])), 1.0, atol=1e-12
    )


@pytest.mark.parametrize("bend_degrees", [90, 120, 150])
def test_collapsing_elbow_lbs_pinches_dqs_keeps_the_radius(arm, bend_degrees):
    mesh, skeleton, weights, ring = arm
    theta = np.radians(bend_degrees)
    S = skeleton.skinning_transforms(np.stack([np.eye(3), rotation_matrix([0, 0, 1], theta)]))
    elbow = skeleton.bone_segments(
        skeleton.pose(np.stack([np.eye(3), rotation_matrix([0, 0, 1], theta)]))
    )[1, 0]
    np.testing.assert_allclose(elbow, [1, 0, 0], atol=1e-12)
    lbs = linear_blend_skinning(mesh.vertices, weights, S)
    dqs = dual_quaternion_skinning(mesh.vertices, weights, S)
    # LBS, ring vertex at angle psi around the arm: in the bending plane (y) the offset shrinks by
    # cos(theta / 2), along the hinge axis (z) it is kept
    psi = np.arctan2(mesh.vertices[ring, 2], mesh.vertices[ring, 1])
    expected = RADIUS * np.sqrt((np.cos(psi) * np.cos(theta / 2)) ** 2 + np.sin(psi) ** 2)
    np.testing.assert_allclose(np.linalg.norm(lbs[ring] - elbow, axis=1), expected, rtol=1e-12)
    lbs_radius = ring_radius(lbs, ring, center=elbow)
    dqs_radius = ring_radius(dqs, ring, center=elbow)
    assert dqs_radius == pytest.approx(RADIUS, rel=1e-12)  # a rotation by theta/2 about the hinge
    assert lbs_radius == pytest.approx(expected.mean(), rel=1e-12)
    # the pinch: the side vertex in the bending plane ends at r cos(theta / 2) (0.26 r at 150 deg)
    assert np.linalg.norm(lbs[ring] - elbow, axis=1).min() == pytest.approx(
        RADIUS * np.cos(theta / 2)
    )
    assert lbs_radius < 0.9 * dqs_radius
    # LBS loses volume at the bend, DQS loses (much) less
    closed_volume = enclosed_volume(mesh.vertices, mesh.faces)
    lbs_loss = closed_volume - enclosed_volume(lbs, mesh.faces)
    dqs_loss = closed_volume - enclosed_volume(dqs, mesh.faces)
    assert lbs_loss > 0 and abs(dqs_loss) < lbs_loss


def test_errors_name_the_shapes(arm):
    mesh, skeleton, weights, _ = arm
    S = skeleton.skinning_transforms(skeleton.rest_pose())
    n = mesh.n_vertices
    with pytest.raises(
        ValueError,
        match=rf"weights must have shape \(n_vertices, n_bones\) = \({n}, 2\), got \({n}, 3\)",
    ):
        linear_blend_skinning(mesh.vertices, np.full((n, 3), 1 / 3), S)
    with pytest.raises(
        ValueError,
        match=rf"weights must have shape \(n_vertices, n_bones\) = \({n}, 2\), got \(10, 2\)",
    ):
        dual_quaternion_skinning(mesh.vertices, weights[:10], S)
    with pytest.raises(
        ValueError,
        match=r"transforms must have shape \(n_bones, 4, 4\) = \(2, 4, 4\), got \(2, 3, 4\)",
    ):
        linear_blend_skinning(mesh.vertices, weights, S[:, :3, :])
    with pytest.raises(ValueError, match="sums to 2"):
        linear_blend_skinning(mesh.vertices, 2 * weights, S)
    with pytest.raises(ValueError, match=r"labels\[0\] = 5 is not a bone"):
        rigid_skinning(mesh.vertices[:1], [5], S)


def test_skinning_does_not_modify_inputs(arm):
    mesh, skeleton, weights, _ = arm
    S = skeleton.skinning_transforms(np.stack([np.eye(3), rotation_matrix([0, 0, 1], 1.0)]))
    vertices, w, normals = mesh.vertices.copy(), weights.copy(), radial_normals(mesh.vertices)
    copies = [vertices.copy(), w.copy(), S.copy(), normals.copy()]
    sparse = to_sparse(w, 2)
    sparse_copies = [a.copy() for a in sparse]
    for skin in (linear_blend_skinning, dual_quaternion_skinning):
        skin(vertices, w, S, normals=normals)
        skin(vertices, sparse, S)
    rigid_skinning(vertices, w, S, normals=normals)
    for a, b in zip([vertices, w, S, normals, *sparse], copies + sparse_copies, strict=True):
        np.testing.assert_array_equal(a, b)


# ------------------------------------------------------------------------------ metrics


def test_enclosed_volume_analytic(tetrahedron, icosahedron):
    v, f = tetrahedron
    assert enclosed_volume(v, f) == pytest.approx(1 / 6)
    assert enclosed_volume(v, f[:, ::-1]) == pytest.approx(-1 / 6)
    assert enclosed_volume(v + [10, -3, 7], f) == pytest.approx(1 / 6)  # the origin does not matter
    lecture_cube = tpskin.assets.cube()  # the lecture's quads turn clockwise: inside out
    assert enclosed_volume(lecture_cube.vertices, lecture_cube.faces) == pytest.approx(-1.0)
    cube = tpskin.assets.cube(outward=True)
    assert enclosed_volume(cube.vertices, cube.faces) == pytest.approx(1.0)
    assert enclosed_volume(2 * cube.vertices, cube.faces) == pytest.approx(8.0)
    v, f = icosahedron  # unit circumradius: edge a = 1 / sin(2 pi / 5), V = 5 (3 + sqrt 5) a^3 / 12
    a = 1 / np.sin(2 * np.pi / 5)
    assert enclosed_volume(v, f) == pytest.approx(5 * (3 + np.sqrt(5)) * a**3 / 12)
    sphere = tpskin.assets.icosphere(4)
    volume = enclosed_volume(sphere.vertices, sphere.faces)
    assert 0.99 * 4 / 3 * np.pi < volume < 4 / 3 * np.pi  # inscribed polyhedra approach the ball


def test_enclosed_volume_matches_trimesh_on_the_arm(arm):
    trimesh = pytest.importorskip("trimesh")
    mesh = arm[0]
    expected = trimesh.Trimesh(mesh.vertices, mesh.faces, process=False).volume
    assert enclosed_volume(mesh.vertices, mesh.faces) == pytest.approx(expected, rel=1e-12)
    # a 24-sided prism of length 2: n/2 r^2 sin(2 pi / n) * length
    assert expected == pytest.approx(12 * RADIUS**2 * np.sin(2 * np.pi / 24) * 2.0)


def test_ring_radius_errors():
    with pytest.raises(ValueError, match=r"ring\[1\] = 9 is not a vertex index"):
        ring_radius(np.zeros((3, 3)), [0, 9], center=[0, 0, 0])
    with pytest.raises(ValueError, match="axis must be a non-zero direction"):
        ring_radius(np.zeros((3, 3)), [0], center=[0, 0, 0], axis=[0, 0, 0])


# ------------------------------------------------------------------------------ exponential map


def expm_logm_blend(vertices, weights, transforms):
    """The exponential map blend with scipy's matrix logarithm and exponential, vertex by vertex."""
    from scipy.linalg import expm, logm

    logs = np.array([np.real(logm(M)) for M in transforms])
    out = np.empty_like(vertices)
    for v, (x, w) in enumerate(zip(vertices, weights, strict=True)):
        out[v] = (expm(np.einsum("b,bij->ij", w, logs)) @ np.append(x, 1.0))[:3]
    return out


@pytest.mark.parametrize("seed", range(4))
def test_exponential_map_matches_scipy_logm_and_expm(seed):
    rng = np.random.default_rng(seed)
    transforms = np.stack([random_rigid(rng) for _ in range(4)])
    # angles near 0 and near 180 degrees, where the closed forms switch to their series
    transforms[1, :3, :3] = Rotation.from_rotvec([1e-7, -2e-7, 0.0]).as_matrix()
    transforms[2, :3, :3] = Rotation.from_rotvec(
        (np.pi - 1e-5) * np.array([0.0, 0.6, 0.8])
    ).as_matrix()
    vertices = rng.normal(size=(60, 3))
    weights = random_weights(rng, 60, 4)
    expected = expm_logm_blend(vertices, weights, transforms)
    got = tpskin.exponential_map_skinning(vertices, weights, transforms)
    np.testing.assert_allclose(got, expected, atol=1e-8)
    sparse = to_sparse(weights, 4)
    np.testing.assert_allclose(
        tpskin.exponential_map_skinning(vertices, sparse, transforms), got, atol=1e-12
    )


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 5))
def test_exponential_map_one_bone_is_its_rigid_motion(seed, n_bones):
    rng = np.random.default_rng(seed)
    vertices = rng.normal(size=(30, 3))
    normals = Rotation.random(30, random_state=rng).apply([1.0, 0.0, 0.0])
    transforms = np.stack([random_rigid(rng) for _ in range(n_bones)])
    for bone in range(n_bones):
        weights = np.zeros((30, n_bones))
        weights[:, bone] = 1.0
        M = transforms[bone]
        x, n = tpskin.exponential_map_skinning(vertices, weights, transforms, normals=normals)
        np.testing.assert_allclose(x, vertices @ M[:3, :3].T + M[:3, 3], atol=1e-10)
        np.testing.assert_allclose(n, normals @ M[:3, :3].T, atol=1e-10)
    # one motion on every bone, any weights: that motion
    same = np.tile(transforms[0], (n_bones, 1, 1))
    x = tpskin.exponential_map_skinning(vertices, random_weights(rng, 30, n_bones), same)
    np.testing.assert_allclose(x, apply_rigid(transforms[0], vertices), atol=1e-10)


def apply_rigid(M, points):
    return points @ M[:3, :3].T + M[:3, 3]


@pytest.mark.parametrize("bend_degrees", [90, 150, 179])
def test_exponential_map_blends_rotations_about_the_elbow_to_the_weighted_angle(arm, bend_degrees):
    mesh, skeleton, weights, ring = arm
    theta = np.radians(bend_degrees)
    S = skeleton.skinning_transforms(np.stack([np.eye(3), rotation_matrix([0, 0, 1], theta)]))
    x = tpskin.exponential_map_skinning(mesh.vertices, weights, S)
    # every vertex turns about the elbow (1, 0, 0) by w_forearm * theta, about z
    angles = weights[:, 1] * theta
    expected = np.stack(
        [
            apply_rigid(rotation([0, 0, 1], a, center=[1, 0, 0]), p[None])[0]
            for a, p in zip(angles, mesh.vertices, strict=True)
        ]
    )
    np.testing.assert_allclose(x, expected, atol=1e-12)
    assert ring_radius(x, ring, center=[1, 0, 0]) == pytest.approx(RADIUS, rel=1e-12)


def test_exponential_map_has_no_candy_wrapper(arm):
    mesh, skeleton, weights, ring = arm
    S = skeleton.skinning_transforms(
        np.stack([np.eye(3), rotation_matrix([1, 0, 0], np.radians(170))])
    )
    x = tpskin.exponential_map_skinning(mesh.vertices, weights, S)
    lbs = linear_blend_skinning(mesh.vertices, weights, S)
    kept = ring_radius(x, ring, center=[1, 0, 0], axis=[1, 0, 0])
    assert kept == pytest.approx(RADIUS, rel=1e-12)
    assert ring_radius(lbs, ring, center=[1, 0, 0], axis=[1, 0, 0]) < 0.2 * RADIUS


def test_exponential_map_does_not_depend_on_where_the_origin_is():
    rng = np.random.default_rng(7)
    transforms = np.stack([random_rigid(rng) for _ in range(3)])
    vertices, weights = rng.normal(size=(25, 3)), random_weights(rng, 25, 3)
    T = random_rigid(rng)  # the same scene seen from another frame: M -> T M T^-1, x -> T x
    moved = T @ transforms @ np.linalg.inv(T)
    a = tpskin.exponential_map_skinning(apply_rigid(T, vertices), weights, moved)
    b = apply_rigid(T, tpskin.exponential_map_skinning(vertices, weights, transforms))
    np.testing.assert_allclose(a, b, atol=1e-10)


def test_exponential_map_of_translations_is_linear_blending():
    rng = np.random.default_rng(3)
    transforms = np.tile(np.eye(4), (3, 1, 1))
    transforms[:, :3, 3] = rng.normal(size=(3, 3))
    vertices, weights = rng.normal(size=(20, 3)), random_weights(rng, 20, 3)
    np.testing.assert_allclose(
        tpskin.exponential_map_skinning(vertices, weights, transforms),
        linear_blend_skinning(vertices, weights, transforms),
        atol=1e-14,
    )


def test_exponential_map_rotation_part_matches_scipy_rotvec():
    rotvec = np.array([0.3, -1.2, 2.0])
    transforms = np.stack([np.eye(4), tpskin.homogeneous(Rotation.from_rotvec(rotvec).as_matrix())])
    points = np.random.default_rng(0).normal(size=(7, 3))
    for s in (0.0, 0.25, 0.5, 0.9, 1.0):
        weights = np.tile([1.0 - s, s], (7, 1))
        np.testing.assert_allclose(
            tpskin.exponential_map_skinning(points, weights, transforms),
            Rotation.from_rotvec(s * rotvec).apply(points),
            atol=1e-12,
        )


def test_exponential_map_errors_and_inputs(arm):
    mesh, skeleton, weights, _ = arm
    S = skeleton.skinning_transforms(np.stack([np.eye(3), rotation_matrix([0, 0, 1], 1.0)]))
    scaled = S.copy()
    scaled[1] = scaled[1] @ np.diag([2.0, 1, 1, 1])
    with pytest.raises(ValueError, match=r"transforms\[1\] is not rigid"):
        tpskin.exponential_map_skinning(mesh.vertices, weights, scaled)
    with pytest.raises(ValueError, match=r"weights must have shape \(n_vertices, n_bones\)"):
        tpskin.exponential_map_skinning(mesh.vertices, weights[:, :1], S)
    with pytest.raises(ValueError, match=r"transforms must have shape \(n_bones, 4, 4\)"):
        tpskin.exponential_map_skinning(mesh.vertices, weights, S[:, :3])
    copies = [mesh.vertices.copy(), weights.copy(), S.copy()]
    tpskin.exponential_map_skinning(mesh.vertices, weights, S)
    for a, b in zip([mesh.vertices, weights, S], copies, strict=True):
        np.testing.assert_array_equal(a, b)


# ------------------------------------------------------------------------ quaternion blending


def quaternion_blend_loop(vertices, weights, transforms):
    """Quaternion blending vertex by vertex with scipy's quaternions: sign-aligned nlerp of the
    rotations (to the main bone), the translations blended linearly."""
    q = Rotation.from_matrix(transforms[:, :3, :3]).as_quat(scalar_first=True)
    out = np.empty_like(vertices)
    for v, (x, w) in enumerate(zip(vertices, weights, strict=True)):
        main = q[np.argmax(w)]
        blended = sum(wk * (qk if qk @ main >= 0 else -qk) for wk, qk in zip(w, q, strict=True))
        R = Rotation.from_quat(blended / np.linalg.norm(blended), scalar_first=True).as_matrix()
        out[v] = R @ x + w @ transforms[:, :3, 3]
    return out


@pytest.mark.parametrize("seed", range(4))
def test_quaternion_blend_matches_a_loop_over_scipys_quaternions(seed):
    rng = np.random.default_rng(seed)
    transforms = np.stack([random_rigid(rng) for _ in range(4)])
    vertices = rng.normal(size=(40, 3))
    weights = random_weights(rng, 40, 4)
    got = tpskin.quaternion_blend_skinning(vertices, weights, transforms)
    np.testing.assert_allclose(
        got, quaternion_blend_loop(vertices, weights, transforms), atol=1e-12
    )
    sparse = to_sparse(weights, 4)
    np.testing.assert_allclose(
        tpskin.quaternion_blend_skinning(vertices, sparse, transforms), got, atol=1e-12
    )
    normals = rng.normal(size=(40, 3))
    x, n = tpskin.quaternion_blend_skinning(vertices, weights, transforms, normals=normals)
    np.testing.assert_allclose(x, got, atol=0)
    np.testing.assert_allclose(np.linalg.norm(n, axis=1), 1.0, atol=1e-12)


def test_quaternion_blend_of_one_motion_is_that_motion():
    rng = np.random.default_rng(3)
    motion = random_rigid(rng)
    vertices = rng.normal(size=(25, 3))
    x = tpskin.quaternion_blend_skinning(
        vertices, random_weights(rng, 25, 3), np.stack([motion] * 3)
    )
    np.testing.assert_allclose(x, vertices @ motion[:3, :3].T + motion[:3, 3], atol=1e-12)


def test_quaternion_blend_takes_the_short_way_between_antipodal_quaternions():
    # 170 and -170 degrees about z: 20 degrees apart; half way is the half turn, not the identity
    transforms = np.stack([rotation([0, 0, 1], np.radians(a)) for a in (170, -170)])
    x = tpskin.quaternion_blend_skinning([[1.0, 0, 0]], [[0.5, 0.5]], transforms)
    np.testing.assert_allclose(x, [[-1.0, 0.0, 0.0]], atol=1e-12)


def test_quaternion_blend_keeps_lengths_but_moves_the_axis_unless_the_joint_is_the_origin(arm):
    mesh, skeleton, weights, ring = arm
    S = skeleton.skinning_transforms(rotation_matrix([0, -1, 0], np.radians([0, 120])))
    elbow = skeleton.joints[1]
    qbs = tpskin.quaternion_blend_skinning(mesh.vertices, weights, S)
    # the elbow ring's vertices all turn by one rotation: their distances to each other are kept
    d0 = np.linalg.norm(mesh.vertices[ring] - mesh.vertices[ring[0]], axis=1)
    np.testing.assert_allclose(np.linalg.norm(qbs[ring] - qbs[ring[0]], axis=1), d0, atol=1e-12)
    # ... but the ring's centre, which both bones leave at the elbow, drifts away from it
    drift = np.linalg.norm(qbs[ring].mean(axis=0) - elbow)
    assert drift > 0.25
    # with the world's origin at the elbow the translations vanish and it is DQS
    T = tpskin.translation(-elbow)
    moved = T @ S @ tpskin.rigid_inverse(T)
    centred = mesh.vertices - elbow
    np.testing.assert_allclose(
        tpskin.quaternion_blend_skinning(centred, weights, moved),
        dual_quaternion_skinning(centred, weights, moved),
        atol=1e-12,
    )


def test_quaternion_blend_errors(arm):
    mesh, skeleton, weights, _ = arm
    S = skeleton.skinning_transforms(np.stack([np.eye(3)] * 2))
    scaled = S.copy()
    scaled[1, :3, :3] *= 2.0
    with pytest.raises(ValueError, match="is not rigid"):
        tpskin.quaternion_blend_skinning(mesh.vertices, weights, scaled)
    with pytest.raises(ValueError, match="weights must have shape"):
        tpskin.quaternion_blend_skinning(mesh.vertices, weights[:, :1], S)
    np.testing.assert_allclose(
        tpskin.quaternion_blend_skinning(mesh.vertices, weights, S), mesh.vertices, atol=1e-12
    )

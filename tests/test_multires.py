"""Multiresolution editing: details round-trip exactly, frames are orthonormal and turn with the
surface, a rigid edit of the base moves the mesh rigidly, the smooth base loses the bumps."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import tpskin
from tpskin import add_details, detail_offsets, local_frames, multiresolution_edit, smooth_base
from tpskin.rotations import apply_transform, rotation


@pytest.fixture(scope="module")
def bumpy_bar():
    """A tube along x with bumps on its skin (the details), 40 x 24 vertices."""
    mesh = tpskin.assets.arm(n_around=24, n_rings=40, length=2.0, radius=0.2)
    v = mesh.vertices.copy()
    angle = np.arctan2(v[:, 2], v[:, 1])
    radial = np.c_[np.zeros(len(v)), np.cos(angle), np.sin(angle)]
    side = np.linalg.norm(v[:, 1:], axis=1) > 0.1  # not the caps' centres
    bumps = 0.03 * np.sin(6 * angle) * np.sin(12 * np.pi * v[:, 0] / 2.0) * side
    return v + bumps[:, None] * radial, mesh.faces, mesh.vertices


def test_frames_are_right_handed_rotations_with_the_normal_last(bumpy_bar):
    v, f, _ = bumpy_bar
    frames = local_frames(v, f)
    np.testing.assert_allclose(
        frames @ np.swapaxes(frames, 1, 2), np.broadcast_to(np.eye(3), frames.shape), atol=1e-12
    )
    np.testing.assert_allclose(np.linalg.det(frames), 1.0, atol=1e-12)
    np.testing.assert_allclose(
        frames[:, 2], tpskin.vertex_normals(v, f, weighting="area"), atol=1e-12
    )


def test_details_round_trip_exactly(bumpy_bar):
    v, f, _ = bumpy_bar
    base = smooth_base(v, f)
    details = detail_offsets(v, base, f)
    np.testing.assert_allclose(add_details(base, f, details), v, atol=1e-14)
    np.testing.assert_allclose(multiresolution_edit(v, f, lambda b: b), v, atol=1e-14)


def test_the_base_is_smooth_and_the_details_are_the_bumps(bumpy_bar):
    v, f, smooth_tube = bumpy_bar
    base = smooth_base(v, f, smoothing=1.0, steps=3)
    bump_height = np.abs(np.linalg.norm(v[:, 1:], axis=1) - 0.2)
    base_height = np.abs(
        np.linalg.norm(base[:, 1:], axis=1) - np.linalg.norm(base[:, 1:], axis=1).mean()
    )
    middle = np.abs(v[:, 0] - 1.0) < 0.6  # away from the caps
    assert base_height[middle].max() < 0.2 * bump_height[middle].max()
    height = detail_offsets(v, base, f)[:, 2]
    # the normal part of the details is the bump (plus the base's small shrink): same sign, same order
    bumps = np.linalg.norm(v[:, 1:], axis=1) - np.linalg.norm(smooth_tube[:, 1:], axis=1)
    big = middle & (np.abs(bumps) > 0.02)
    assert np.all(np.sign(height[big] - np.median(height[middle])) == np.sign(bumps[big]))


@pytest.mark.parametrize("seed", range(3))
def test_a_rigid_edit_of_the_base_moves_the_mesh_rigidly(bumpy_bar, seed):
    v, f, _ = bumpy_bar
    M = np.eye(4)
    M[:3, :3] = Rotation.random(random_state=seed).as_matrix()
    M[:3, 3] = [0.5, -1.0, 2.0]
    np.testing.assert_allclose(
        multiresolution_edit(v, f, lambda b: apply_transform(M, b)),
        apply_transform(M, v),
        atol=1e-12,
    )
    # and the base of a moved mesh is the moved base
    np.testing.assert_allclose(
        smooth_base(apply_transform(M, v), f), apply_transform(M, smooth_base(v, f)), atol=1e-12
    )


def test_bending_the_base_turns_the_details_with_it(bumpy_bar):
    v, f, _ = bumpy_bar
    base = smooth_base(v, f)
    details = detail_offsets(v, base, f)
    # bend: the forearm half (x > 1) turns by 90 degrees about the elbow, rigidly
    M = rotation([0, -1, 0], np.pi / 2, center=[1.0, 0, 0])
    far = v[:, 0] > 1.3  # vertices whose whole one-ring turned
    bent = base.copy()
    bent[v[:, 0] > 1.0] = apply_transform(M, base[v[:, 0] > 1.0])
    x = add_details(bent, f, details)
    np.testing.assert_allclose(x[far], apply_transform(M, v[far]), atol=1e-12)
    # offsets added as they are (in the world's axes) would not turn: bumps sideways
    naive = bent + (v - base)
    assert np.abs(naive[far] - apply_transform(M, v[far])).max() > 0.02


def test_errors():
    ball = tpskin.assets.icosphere(1)
    v, f = ball.vertices, ball.faces
    with pytest.raises(ValueError, match="smoothing must be > 0"):
        smooth_base(v, f, smoothing=0.0)
    with pytest.raises(ValueError, match="steps must be an integer >= 1"):
        smooth_base(v, f, steps=0)
    with pytest.raises(ValueError, match=r"faces\[\d+, \d\] = \d+ is not a vertex index"):
        add_details(v[:10], f, v[:10])
    with pytest.raises(
        ValueError, match=r"details must have shape \(n_vertices, 3\) = \(42, 3\), got \(10, 3\)"
    ):
        add_details(v, f, v[:10])
    with pytest.raises(ValueError, match=r"edit\(base\) must have shape"):
        multiresolution_edit(v, f, lambda b: b[:5])
    lonely = np.concatenate([v, [[5.0, 5.0, 5.0]]])
    with pytest.raises(ValueError, match="vertex 42 has no normal"):
        local_frames(lonely, f)

"""tpskin.read_gltf against Blender itself: files Blender exported, posed as Blender deforms them.

``tests/data/blender_arm.glb`` and ``blender_arm_poses.npz`` are made by ``tests/data/make_blender_files.py``
with Blender's Python module (bpy 5.0; too heavy for CI, so the files are shipped): a tube skinned to a
three-bone arm with Blender's automatic weights, under a rotated, scaled (1.25) and moved parent node, a
clip bending the elbow to 150 degrees, and Blender's own deformed vertices at seven frames. Blender's
exporter splits vertices (800 in the file for Blender's 384); they are matched by their rest position.
"""

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial import cKDTree

import tpskin

DATA = Path(__file__).parent / "data"
#: float32 vertices in the file, float32 matrices in Blender: a few units in the last place of 2 m
TOL = 2e-6


@pytest.fixture(scope="module")
def blender():
    """Blender's vertices in its own axes (+Z up): the file's (+Y up) turned back, (x, y, z) -> (x, -z, y).

    tpskin's axes are Blender's, so `read_gltf` (``z_up=True``) must give these numbers.
    """
    data = dict(np.load(DATA / "blender_arm_poses.npz"))
    for key in ("rest", "posed"):
        x, y, z = np.moveaxis(data[key], -1, 0)
        data[key] = np.stack([x, -z, y], axis=-1)
    return data


@pytest.fixture(scope="module", params=[False, True], ids=["plain-clip", "gltf-clip"])
def arm(request):
    return tpskin.read_gltf(DATA / "blender_arm.glb", gltf_clips=request.param)


def test_the_files_axes_are_kept_on_request(blender):
    arm = tpskin.read_gltf(DATA / "blender_arm.glb", z_up=False)
    x, y, z = blender["rest"].T
    distance, _ = cKDTree(np.column_stack([x, z, -y])).query(arm.mesh.vertices)
    assert distance.max() < TOL


def _match(character, blender):
    distance, match = cKDTree(blender["rest"]).query(character.mesh.vertices)
    assert distance.max() < TOL, "the bind pose is not Blender's rest pose"
    return match


def test_blender_times_are_the_files(arm, blender):
    (clip,) = arm.clips.values()
    # Blender's exporter writes frame f at f / fps: the first and last recorded frames are the clip's ends
    assert blender["seconds"][-1] == pytest.approx(clip.duration)
    assert set(np.round(np.diff(blender["seconds"]) * 24, 9)) <= set(range(1, 13))


def test_pose_is_what_blender_shows(arm, blender):
    match = _match(arm, blender)
    (name,) = arm.clips
    moved = 0.0
    for t, expected in zip(blender["seconds"], blender["posed"], strict=True):
        got = arm.pose(t, clip=name)
        np.testing.assert_allclose(got, expected[match], atol=TOL, rtol=0)
        moved = max(moved, np.abs(expected - blender["rest"]).max())
    assert moved > 1.0  # the elbow bends: the comparison is not of rest poses


def test_scaled_parent_keeps_rigid_bones(arm, blender):
    # the parent's scale 1.25 is in the inverse bind matrices; tpskin's bind frames stay rigid,
    # so DQS applies, and it agrees with LBS on vertices bound to one bone
    frames = arm.skeleton.bind_frames
    np.testing.assert_allclose(
        frames[:, :3, :3] @ frames[:, :3, :3].transpose(0, 2, 1),
        np.broadcast_to(np.eye(3), (len(frames), 3, 3)),
        atol=1e-9,
    )
    idx, w = arm.weights
    single = w.max(axis=1) > 1 - 1e-6
    t = float(blender["seconds"][3])
    np.testing.assert_allclose(arm.pose(t, method="dqs")[single], arm.pose(t)[single], atol=TOL)


def test_blender_file_round_trips_through_write_gltf(blender, tmp_path):
    arm = tpskin.read_gltf(DATA / "blender_arm.glb")  # plain clips: what write_gltf writes
    path = tmp_path / "again.glb"
    tpskin.write_gltf(path, arm)
    again = tpskin.read_gltf(path)
    (name,) = arm.clips
    for t in blender["seconds"]:
        np.testing.assert_allclose(again.pose(t, clip=name), arm.pose(t, clip=name), atol=TOL)

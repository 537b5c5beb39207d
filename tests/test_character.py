"""The kit's character and hand: closed, outward, manifold meshes with the skeleton inside, a bind
pose that FK leaves alone, clips that pose the body sensibly, DQS keeping the volume where LBS
collapses the 150-degree elbow, and heat weights that stay on their finger where Euclidean ones leak
to the next one (the lecture's *méthode 3*)."""

import numpy as np
import pytest
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

import tpskin
from tpskin import Character, Clip, assets
from tpskin.quaternions import quaternion_from_axis_angle
from tpskin.topology import check_manifold, euler_characteristic

BODY = assets.character()
HAND = assets.hand()
BOTH = {"character": BODY, "hand": HAND}
TRIANGLES = {"character": (10_000, 100_000), "hand": (5_000, BODY.mesh.n_faces)}

REQUIRED_BONES = ["pelvis", "spine", "neck", "head"] + [
    f"{part}_{side}"
    for side in "lr"
    for part in ("clavicle", "upper_arm", "forearm", "hand", "thigh", "shin", "foot")
]


def _winding_numbers(vertices, faces, points):
    """Generalised winding number (Van Oosterom & Strackee solid angles): 1 inside a closed,
    outward mesh, 0 outside; independent of tpskin."""
    out = []
    for p in np.atleast_2d(points):
        a, b, c = (vertices[faces[:, k]] - p for k in range(3))
        la, lb, lc = (np.linalg.norm(v, axis=1) for v in (a, b, c))
        det = np.einsum("ij,ij->i", a, np.cross(b, c))
        div = (
            la * lb * lc
            + np.einsum("ij,ij->i", a, b) * lc
            + np.einsum("ij,ij->i", b, c) * la
            + np.einsum("ij,ij->i", c, a) * lb
        )
        out.append(2.0 * np.arctan2(det, div).sum() / (4.0 * np.pi))
    return np.array(out)


def _ray_crossings(vertices, faces, points, direction=(0.267, 0.534, 0.802)):
    """How many triangles a ray from each point crosses (Moller-Trumbore): odd inside."""
    d = np.asarray(direction) / np.linalg.norm(direction)
    a, b, c = (vertices[faces[:, k]] for k in range(3))
    e1, e2 = b - a, c - a
    p = np.cross(d, e2)
    det = np.einsum("ij,ij->i", e1, p)
    counts = []
    for origin in points:
        s = origin - a
        u = np.einsum("ij,ij->i", s, p) / det
        q = np.cross(s, e1)
        v = q @ d / det
        t = np.einsum("ij,ij->i", e2, q) / det
        counts.append(int(np.sum((u >= 0) & (v >= 0) & (u + v <= 1) & (t > 0))))
    return np.array(counts)


def _components(faces, n_vertices):
    edges = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]]])
    graph = coo_matrix((np.ones(len(edges)), edges.T), shape=(n_vertices, n_vertices))
    return connected_components(graph, directed=False)[0]


def _sample_times(clip, n=7):
    return np.linspace(0.0, clip.duration, n)


# ------------------------------------------------------------------------------------ the meshes


@pytest.mark.parametrize("name", BOTH)
def test_mesh_is_one_closed_outward_manifold_sphere(name):
    mesh = BOTH[name].mesh
    report = check_manifold(mesh.faces, mesh.n_vertices)
    assert report and report.is_closed, str(report)
    assert len(report.isolated_vertices) == 0
    assert euler_characteristic(mesh.faces, mesh.n_vertices) == 2  # genus 0: no fingers fused
    assert _components(mesh.faces, mesh.n_vertices) == 1
    assert tpskin.enclosed_volume(mesh.vertices, mesh.faces) > 0  # outward
    lo, hi = TRIANGLES[name]
    assert lo <= mesh.n_faces <= hi
    areas = tpskin.face_areas(mesh.vertices, mesh.faces)
    assert areas.min() > 1e-4 * areas.mean()  # no degenerate triangle
    # counter-clockwise seen from outside: a point just outside each face is outside the body
    centres = mesh.vertices[mesh.faces].mean(axis=1)
    normals = tpskin.face_normals(mesh.vertices, mesh.faces)
    pick = np.arange(0, mesh.n_faces, mesh.n_faces // 25)
    step = 0.01 * np.sqrt(areas.mean())
    w = _winding_numbers(mesh.vertices, mesh.faces, centres[pick] + step * normals[pick])
    np.testing.assert_allclose(w, 0.0, atol=0.02)


def test_character_size_and_orientation():
    v = BODY.mesh.vertices
    height = v[:, 2].max() - v[:, 2].min()
    assert 1.6 < height < 1.9  # metres, z up
    assert v[:, 2].min() > -0.01  # standing on z = 0
    span = v[:, 0].max() - v[:, 0].min()
    assert 0.9 * height < span < 1.1 * height  # T pose: arm span about the height
    toes = v[v[:, 2] < 0.05]
    assert toes[:, 1].min() < -0.12  # the feet point to -y: the character faces -y


@pytest.mark.parametrize("name", BOTH)
def test_every_joint_and_bone_is_inside_the_body(name):
    character = BOTH[name]
    segments = character.skeleton.bone_segments()
    # joints, tails and the middle of every bone
    points = np.concatenate([segments[:, 0], segments[:, 1], segments.mean(axis=1)])
    w = _winding_numbers(character.mesh.vertices, character.mesh.faces, points)
    np.testing.assert_allclose(w, 1.0, atol=1e-6)
    # cross-check: a ray from each point crosses the surface an odd number of times
    crossings = _ray_crossings(character.mesh.vertices, character.mesh.faces, points)
    assert np.all(crossings % 2 == 1), crossings


def test_skeletons():
    assert BODY.skeleton.n_bones >= 15
    assert set(REQUIRED_BONES) <= set(BODY.skeleton.names)
    assert BODY.skeleton.names[0] == "pelvis" and BODY.skeleton.parents[0] == -1
    parents = dict(zip(BODY.skeleton.names, BODY.skeleton.parents, strict=True))
    chain = ["hand_r", "forearm_r", "upper_arm_r", "clavicle_r", "chest", "spine", "pelvis"]
    for child, parent in zip(chain, chain[1:], strict=False):
        assert BODY.skeleton.names[parents[child]] == parent
    fingers = ("index", "middle", "ring", "little")
    for finger in fingers:
        bones = [n for n in HAND.skeleton.names if n.startswith(finger + "_")]
        assert len(bones) >= 2
    assert sum(n.startswith("thumb_") for n in HAND.skeleton.names) >= 2


# ------------------------------------------------------------------------------------ weights


@pytest.mark.parametrize("name", BOTH)
def test_weights_are_four_heat_influences_per_vertex(name):
    """Bone heat weights with heat = 4 (see tpskin.assets.character), 4 bones per vertex."""
    character = BOTH[name]
    idx, w = character.weights
    assert idx.shape == w.shape == (character.n_vertices, 4)
    tpskin.validate_weights(character.weights, character.n_vertices, character.n_bones)
    assert np.all(np.diff(w, axis=1) <= 0)  # sorted, largest first
    segments = character.skeleton.bone_segments()
    heat = tpskin.bone_heat_weights(
        character.mesh.vertices, character.mesh.faces, segments, heat=4.0, max_influences=4
    )
    expected = tpskin.to_sparse(heat, 4)
    np.testing.assert_array_equal(idx, expected[0])
    np.testing.assert_allclose(w, expected[1], atol=1e-12)


def test_loaders_return_fresh_copies():
    a, b = assets.character(), assets.character()
    assert a.mesh is not b.mesh and a.mesh.vertices is not b.mesh.vertices
    a.mesh.vertices[0] = 99.0
    assert b.mesh.vertices[0, 0] != 99.0 and assets.character().mesh.vertices[0, 0] != 99.0
    with pytest.raises(ValueError):
        a.weights[1][0, 0] = 0.5  # read-only
    assert not a.weights[1].flags.writeable


# ------------------------------------------------------------------------------------ the bind pose


@pytest.mark.parametrize("name", BOTH)
def test_the_bind_pose_is_the_identity(name):
    character = BOTH[name]
    skeleton = character.skeleton
    rest = skeleton.rest_pose()
    np.testing.assert_allclose(skeleton.pose(rest), skeleton.bind_frames, atol=1e-12)
    transforms = skeleton.skinning_transforms(rest)
    np.testing.assert_allclose(transforms, np.broadcast_to(np.eye(4), transforms.shape), atol=1e-12)
    for method in tpskin.SKINNING_METHODS:
        np.testing.assert_allclose(
            character.deform(transforms, method), character.mesh.vertices, atol=1e-12
        )


def test_clamped_clips_start_from_the_bind_pose():
    for character, clip in [(BODY, "elbow_bend"), (BODY, "wave"), (BODY, "twist"), (HAND, "fist")]:
        for method in tpskin.SKINNING_METHODS:
            np.testing.assert_allclose(
                character.pose(0.0, clip, method), character.mesh.vertices, atol=1e-9
            )


# ------------------------------------------------------------------------------------ clips


def test_the_clips():
    assert list(BODY.clips) == ["walk", "wave", "elbow_bend", "twist"]
    assert list(HAND.clips) == ["fist", "curl_middle"]
    assert BODY.clips["walk"].loop and not BODY.clips["wave"].loop
    for character in BOTH.values():
        for name, clip in character.clips.items():
            assert isinstance(clip, Clip) and clip.name == name and clip.duration > 0
    # pose() defaults to the first clip
    np.testing.assert_array_equal(BODY.pose(0.3), BODY.pose(0.3, "walk"))


@pytest.mark.parametrize(
    ("name", "clip"), [(n, c) for n, ch in BOTH.items() for c in ch.clips], ids=str
)
def test_every_clip_poses_finite_vertices_near_the_skeleton(name, clip):
    character = BOTH[name]
    segments = character.skeleton.bone_segments()
    rest = tpskin.point_segment_distance(character.mesh.vertices, segments[:, 0], segments[:, 1])
    reach = rest.min(axis=1).max()  # how far the skin is from the nearest bone, at most
    for t in _sample_times(character.clips[clip]):
        posed_bones = character.bone_segments(t, clip)
        for method in tpskin.SKINNING_METHODS:
            vertices = character.pose(t, clip, method)
            assert vertices.shape == character.mesh.vertices.shape
            assert np.all(np.isfinite(vertices))
            d = tpskin.point_segment_distance(vertices, posed_bones[:, 0], posed_bones[:, 1])
            assert d.min(axis=1).max() < 1.25 * reach
        # the bones keep their lengths
        lengths = np.linalg.norm(posed_bones[:, 1] - posed_bones[:, 0], axis=1)
        np.testing.assert_allclose(lengths, character.skeleton.bone_lengths, atol=1e-9)


def test_the_walk_loops():
    walk = BODY.clips["walk"]
    T = walk.duration
    for rotations in walk.rotations.values():
        np.testing.assert_array_equal(rotations.values[0], rotations.values[-1])
    np.testing.assert_array_equal(walk.translation.values[0], walk.translation.values[-1])
    np.testing.assert_allclose(BODY.pose(T - 1e-7), BODY.pose(0.0), atol=1e-5)
    for t in (0.1, 0.45, 0.8):
        np.testing.assert_allclose(BODY.pose(t + T), BODY.pose(t), atol=1e-12)
        np.testing.assert_allclose(BODY.pose(t - 2 * T, method="dqs"), BODY.pose(t, method="dqs"))
    # and it is a walk: the feet swap places half a cycle later
    ankles = [BODY.skeleton.index(f"foot_{s}") for s in "lr"]
    quarter, three_quarters = (BODY.world_frames(x * T)[ankles, :3, 3] for x in (0.25, 0.75))
    assert quarter[0, 1] < -0.1 and quarter[1, 1] > 0.1  # left foot ahead (-y), right behind
    np.testing.assert_allclose(three_quarters[:, 1], quarter[::-1, 1], atol=1e-6)


@pytest.mark.parametrize(
    ("name", "clip"), [(n, c) for n, ch in BOTH.items() for c in ch.clips], ids=str
)
def test_dqs_keeps_the_volume(name, clip):
    character = BOTH[name]
    faces = character.mesh.faces
    rest = tpskin.enclosed_volume(character.mesh.vertices, faces)
    for t in _sample_times(character.clips[clip]):
        dqs = tpskin.enclosed_volume(character.pose(t, clip, "dqs"), faces)
        lbs = tpskin.enclosed_volume(character.pose(t, clip, "lbs"), faces)
        assert abs(dqs / rest - 1) < 0.03
        assert lbs <= dqs + 1e-9 * rest  # linear blending only ever loses volume here


def test_lbs_collapses_the_150_degree_elbow_and_dqs_does_not():
    skeleton = BODY.skeleton
    forearm = skeleton.index("forearm_r")
    elbow = skeleton.joints[forearm]
    clip = BODY.clips["elbow_bend"]
    t = clip.duration
    # the clip's last pose bends the elbow by 150 degrees
    bent = BODY.world_frames(t, "elbow_bend")
    upper_axis, fore_axis = bent[skeleton.index("upper_arm_r"), :3, 0], bent[forearm, :3, 0]
    assert np.degrees(np.arccos(upper_axis @ fore_axis)) == pytest.approx(150.0)
    # the ring of skin around the elbow in the bind pose (the arm lies along -x)
    v = BODY.mesh.vertices
    ring = np.flatnonzero(
        (np.abs(v[:, 0] - elbow[0]) < 0.01)
        & (np.hypot(v[:, 1] - elbow[1], v[:, 2] - elbow[2]) < 0.08)
    )
    assert len(ring) >= 12
    radius = tpskin.ring_radius(v, ring, center=elbow)
    assert 0.03 < radius < 0.06
    center = bent[forearm, :3, 3]
    np.testing.assert_allclose(center, elbow, atol=1e-12)  # the elbow itself does not move
    lbs = tpskin.ring_radius(BODY.pose(t, "elbow_bend", "lbs"), ring, center=center)
    dqs = tpskin.ring_radius(BODY.pose(t, "elbow_bend", "dqs"), ring, center=center)
    assert lbs < 0.8 * radius  # the collapsing elbow: a fifth of the radius and more is gone
    assert dqs == pytest.approx(radius, rel=0.02)
    faces = BODY.mesh.faces
    volumes = {
        m: tpskin.enclosed_volume(BODY.pose(t, "elbow_bend", m), faces) for m in ("lbs", "dqs")
    }
    rest = tpskin.enclosed_volume(v, faces)
    assert rest - volumes["lbs"] > 3 * (rest - volumes["dqs"])


def test_lbs_wraps_the_twisted_wrist_like_a_candy_and_dqs_does_not():
    skeleton = BODY.skeleton
    hand = skeleton.index("hand_r")
    wrist = skeleton.joints[hand]
    t = BODY.clips["twist"].duration
    frames = BODY.world_frames(t, "twist")
    # the hand turned by 170 degrees about its own axis, which did not move
    np.testing.assert_allclose(frames[hand, :3, 0], skeleton.bind_frames[hand, :3, 0], atol=1e-12)
    cos = frames[hand, :3, 1] @ skeleton.bind_frames[hand, :3, 1]
    assert np.degrees(np.arccos(cos)) == pytest.approx(170.0)
    v = BODY.mesh.vertices
    ring = np.flatnonzero(
        (np.abs(v[:, 0] - wrist[0]) < 0.01)
        & (np.hypot(v[:, 1] - wrist[1], v[:, 2] - wrist[2]) < 0.06)
    )
    assert len(ring) >= 8
    axis = skeleton.bind_frames[hand, :3, 0]
    radius = tpskin.ring_radius(v, ring, center=wrist, axis=axis)
    lbs = tpskin.ring_radius(BODY.pose(t, "twist", "lbs"), ring, center=wrist, axis=axis)
    dqs = tpskin.ring_radius(BODY.pose(t, "twist", "dqs"), ring, center=wrist, axis=axis)
    assert lbs < 0.6 * radius  # the wrist is pinched towards the axis
    assert dqs == pytest.approx(radius, rel=0.02)


# ------------------------------------------------------------------------------------ the hand


def _finger_vertices(finger):
    """Vertices of a finger beyond its knuckle, and the indices of its three phalanges."""
    skeleton = HAND.skeleton
    phalanges = [skeleton.index(f"{finger}_{p}") for p in ("proximal", "middle", "distal")]
    v = HAND.mesh.vertices
    nearest = tpskin.nearest_bone(v, skeleton.bone_segments())
    beyond = v[:, 0] > skeleton.joints[phalanges[0], 0] + 0.01
    return np.flatnonzero(np.isin(nearest, phalanges) & beyond), phalanges


NEIGHBOURS = {"index": ("middle",), "middle": ("index", "ring"), "ring": ("middle", "little")}


@pytest.mark.parametrize("finger", NEIGHBOURS)
def test_euclidean_weights_leak_to_the_next_finger_and_heat_weights_do_not(finger):
    skeleton = HAND.skeleton
    segments = skeleton.bone_segments()
    mine, _ = _finger_vertices(finger)
    assert len(mine) > 100
    others = [i for n in NEIGHBOURS[finger] for i in _finger_vertices(n)[1]]
    euclid = tpskin.inverse_distance_weights(HAND.mesh.vertices, segments, max_influences=4)
    heat = tpskin.to_dense(HAND.weights, skeleton.n_bones)
    leak_euclid = euclid[mine][:, others].sum(axis=1)
    leak_heat = heat[mine][:, others].sum(axis=1)
    assert leak_euclid.mean() > 0.15  # a fifth and more of the finger follows its neighbours
    assert leak_heat.mean() < 0.02
    assert leak_euclid.mean() > 10 * leak_heat.mean()
    # geodesic weights (distance along the skin) do not leak either
    geodesic = tpskin.geodesic_weights(
        HAND.mesh.vertices, HAND.mesh.faces, segments, max_influences=4
    )
    assert geodesic[mine][:, others].sum(axis=1).mean() < 0.5 * leak_euclid.mean()


def test_curling_one_finger_drags_its_neighbours_only_with_euclidean_weights():
    euclid = tpskin.to_sparse(
        tpskin.inverse_distance_weights(HAND.mesh.vertices, HAND.skeleton.bone_segments()), 4
    )
    clip, t = "curl_middle", HAND.clips["curl_middle"].duration
    for finger in ("index", "ring"):
        tips, _ = _finger_vertices(finger)
        rest = HAND.mesh.vertices[tips]
        heat_moves = np.linalg.norm(HAND.pose(t, clip)[tips] - rest, axis=1).max()
        euclid_moves = np.linalg.norm(HAND.with_weights(euclid).pose(t, clip)[tips] - rest, axis=1)
        assert euclid_moves.max() > 0.02  # 2 cm: the neighbour visibly bends too
        assert heat_moves < 0.002  # 2 mm at most, at the web between the fingers
    # the curled finger itself bends towards the palm (-z)
    middle, _ = _finger_vertices("middle")
    assert HAND.pose(t, clip)[middle, 2].min() < -0.04


# ------------------------------------------------------------------------------------ the contract


def test_bad_inputs_are_named():
    with pytest.raises(
        ValueError, match=r"unknown clip 'run'.*\['walk', 'wave', 'elbow_bend', 'twist'\]"
    ):
        BODY.pose(0.0, "run")
    with pytest.raises(ValueError, match=r"method must be one of \('lbs', 'dqs', 'rigid'\)"):
        BODY.pose(0.0, method="magic")
    with pytest.raises(ValueError, match="t must be finite"):
        BODY.pose(np.nan)
    with pytest.raises(ValueError, match="t must be finite"):
        BODY.pose(np.inf, "wave")
    with pytest.raises(ValueError, match="t must be a number"):
        BODY.pose("soon")
    with pytest.raises(ValueError, match=r"weights\[1\] \(bone_weights\) must have shape"):
        BODY.with_weights((HAND.weights[0], HAND.weights[1]))
    with pytest.raises(ValueError, match="weights must be the pair"):
        Character(BODY.mesh, BODY.skeleton, tpskin.to_dense(BODY.weights, 19), {})
    foreign = Clip("foreign", 1.0, {"thumb_distal": ([0.0], [[1.0, 0, 0, 0]])})
    with pytest.raises(ValueError, match=r"animates bones \['thumb_distal'\]"):
        Character(BODY.mesh, BODY.skeleton, BODY.weights, {"foreign": foreign})
    with pytest.raises(ValueError, match="use its name as key"):
        Character(BODY.mesh, BODY.skeleton, BODY.weights, {"other": BODY.clips["walk"]})
    with pytest.raises(ValueError, match="has no clips"):
        Character(BODY.mesh, BODY.skeleton, BODY.weights, {}).pose(0.0)


def test_pose_accepts_a_clip_object_and_root_translation_moves_everything():
    lift = Clip("lift", 1.0, translation=([0.0, 1.0], [[0, 0, 0], [0, 0, 0.5]]))
    for method in tpskin.SKINNING_METHODS:
        np.testing.assert_allclose(
            BODY.pose(0.5, lift, method), BODY.mesh.vertices + [0, 0, 0.25], atol=1e-12
        )
    turn = quaternion_from_axis_angle([1, 0, 0], np.radians([0.0, 90.0]))
    spin = Clip("spin", 1.0, {"pelvis": ([0.0, 1.0], turn)})
    frames = BODY.world_frames(1.0, spin)
    # the pelvis frame turns by 90 degrees about its own x-axis; its joint stays put
    np.testing.assert_allclose(frames[0, :3, 3], BODY.skeleton.joints[0], atol=1e-12)


def test_local_transforms_hold_the_whole_pose_root_translation_included():
    walk = BODY.clips["walk"]
    for t in (0.0, 0.3, 0.9):
        X = BODY.local_transforms(t, "walk")
        np.testing.assert_allclose(X[:, :3, :3], BODY.local_rotations(t, "walk"), atol=1e-15)
        # the pelvis (root, its x-axis up) carries the walk's world bob in its own frame
        bind = BODY.skeleton.bind_frames[0]
        np.testing.assert_allclose(bind[:3, :3] @ X[0, :3, 3], walk.root_translation(t), atol=1e-15)
        world = BODY.world_frames(t, "walk")
        np.testing.assert_allclose(
            world[0, :3, 3], bind[:3, 3] + walk.root_translation(t), atol=1e-12
        )


# --- joints' natural axes: Character.rotations ------------------------------------------------


def test_bending_the_elbow_with_rotations_is_the_elbow_bend_clip():
    # elbow_bend keys 0, 50, 100, 150 degrees at 0, 0.5, 1, 1.5 s about one axis: 90 at 0.9 s
    for degrees, t in ((90.0, 0.9), (100.0, 1.0), (150.0, 1.5)):
        rotations = BODY.rotations(elbow_r=degrees)
        np.testing.assert_allclose(rotations, BODY.local_rotations(t, "elbow_bend"), atol=1e-9)
        posed = BODY.deform(BODY.skeleton.skinning_transforms(rotations))
        np.testing.assert_allclose(posed, BODY.pose(t, "elbow_bend"), atol=1e-9)


def test_plus_90_degrees_at_the_right_elbow_brings_the_forearm_forwards():
    frames = BODY.skeleton.pose(BODY.rotations({"elbow_r": 90}))
    names = BODY.skeleton.index
    elbow, wrist = frames[names("forearm_r"), :3, 3], frames[names("hand_r"), :3, 3]
    np.testing.assert_allclose(wrist - elbow, [0.0, -0.25, 0.0], atol=1e-12)  # facing -y


def test_the_walks_first_pose_is_mirrored_left_right_motions():
    # walk at t = 0: both arms down by 72, both elbows bent forwards by 15, knees 40 (left) and 8
    rotations = BODY.rotations(
        shoulder_raise_l=-72, shoulder_raise_r=-72, elbow_l=15, elbow_r=15, knee_l=40, knee_r=8
    )
    np.testing.assert_allclose(rotations, BODY.local_rotations(0.0, "walk"), atol=1e-9)
    np.testing.assert_allclose(
        BODY.rotations(wrist_twist_r=170), BODY.local_rotations(1.0, "twist"), atol=1e-9
    )


@pytest.mark.parametrize(
    ("motion", "bone", "direction"),
    [
        ("shoulder_raise_l", "hand_l", [0, 0, 1]),
        ("shoulder_raise_r", "hand_r", [0, 0, 1]),
        ("shoulder_forward_l", "hand_l", [0, -1, 0]),
        ("shoulder_forward_r", "hand_r", [0, -1, 0]),
        ("elbow_l", "hand_l", [0, -1, 0]),
        ("hip_forward_l", "foot_l", [0, -1, 0]),
        ("hip_forward_r", "foot_r", [0, -1, 0]),
        ("hip_out_l", "foot_l", [1, 0, 0]),
        ("hip_out_r", "foot_r", [-1, 0, 0]),
        ("knee_l", "foot_l", [0, 1, 0]),
        ("knee_r", "foot_r", [0, 1, 0]),
        ("spine_bend", "head", [0, -1, 0]),
        ("spine_side", "head", [1, 0, 0]),
        ("neck_bend", "head", [0, -1, 0]),
    ],
)
def test_a_positive_angle_moves_the_limb_the_way_its_name_says(motion, bone, direction):
    i = BODY.skeleton.index(bone)
    bind = BODY.skeleton.bone_segments()[i, 1]
    moved = BODY.skeleton.bone_segments(BODY.skeleton.pose(BODY.rotations({motion: 30})))[i, 1]
    step = moved - bind
    assert step @ np.asarray(direction, float) > 0.8 * np.linalg.norm(step) > 0, (motion, step)


def test_rotations_are_rotations_and_untouched_bones_stay_the_identity():
    rotations = BODY.rotations(shoulder_raise_r=40, shoulder_forward_r=30, spine_twist=-20)
    assert rotations.shape == (BODY.n_bones, 3, 3)
    identities = np.broadcast_to(np.eye(3), rotations.shape)
    np.testing.assert_allclose(rotations @ np.swapaxes(rotations, 1, 2), identities, atol=1e-12)
    np.testing.assert_allclose(np.linalg.det(rotations), 1.0)
    turned = {BODY.skeleton.index(b) for b in ("upper_arm_r", "chest")}
    for i in set(range(BODY.n_bones)) - turned:
        np.testing.assert_array_equal(rotations[i], np.eye(3))
    # two motions of one bone: the later one applied after the earlier, both about local axes
    (_, raise_axis), (_, forward_axis) = (
        BODY.joint_axes[m] for m in ("shoulder_raise_r", "shoulder_forward_r")
    )
    expected = tpskin.rotation_matrix(forward_axis, np.radians(30)) @ tpskin.rotation_matrix(
        raise_axis, np.radians(40)
    )
    np.testing.assert_allclose(rotations[BODY.skeleton.index("upper_arm_r")], expected)


def test_rotations_refuse_unknown_motions_and_non_angles():
    with pytest.raises(ValueError, match="unknown motion.*elbow_x.*expected some of"):
        BODY.rotations(elbow_x=10)
    with pytest.raises(ValueError, match="finite angle"):
        BODY.rotations(elbow_r=np.nan)
    with pytest.raises(ValueError, match="expected an angle"):
        BODY.rotations({"elbow_r": "ninety"})
    np.testing.assert_array_equal(BODY.rotations(), BODY.skeleton.rest_pose())


def test_joint_axes_follow_the_character_and_can_be_given():
    assert dict(HAND.joint_axes) == {}  # the hand has none of the humanoid's bones
    assert set(BODY.joint_axes) == set(tpskin.HUMANOID_JOINTS)
    again = BODY.with_weights(BODY.weights).with_clips([BODY.clip("wave")])
    assert list(again.clips) == ["wave"]
    for motion, (bone, axis) in BODY.joint_axes.items():
        assert again.joint_axes[motion][0] == bone
        np.testing.assert_allclose(again.joint_axes[motion][1], axis, atol=1e-15)
    own = Character(
        BODY.mesh, BODY.skeleton, BODY.weights, {}, joint_axes={"nod": ("head", [2, 0, 0])}
    )
    assert list(own.joint_axes) == ["nod"]
    np.testing.assert_allclose(np.linalg.norm(own.joint_axes["nod"][1]), 1.0)
    with pytest.raises(ValueError, match="names the bone 'tail'"):
        Character(
            BODY.mesh, BODY.skeleton, BODY.weights, {}, joint_axes={"wag": ("tail", [1, 0, 0])}
        )
    with pytest.raises(ValueError, match="not all 0"):
        Character(BODY.mesh, BODY.skeleton, BODY.weights, {}, joint_axes={"x": ("head", [0, 0, 0])})

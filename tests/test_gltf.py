"""tpskin.gltf: glTF 2.0 in and out.

Truth comes from outside the module under test: files made here with pygltflib directly (not through
`write_gltf`), posed by a small numpy reference written below (the node hierarchy with scipy's
rotations, scipy's Slerp, the spec's Hermite formula, inverse bind matrices, linear blend skinning);
and the Khronos glTF validator (node + the npm package ``gltf-validator``, which .ci/run installs
into ``.node/``).
"""

import base64
import json
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pygltflib as g
import pytest
from scipy.spatial.transform import Rotation, Slerp

import tpskin
from tpskin import assets
from tpskin.gltf import GLTFClip, GLTFError, read_gltf, write_gltf

ROOT = Path(__file__).resolve().parents[1]
VALIDATOR = ROOT / ".node" / "node_modules" / "gltf-validator"

#: Validator warnings our files may carry, each justified. None so far: the writer's files have
#: min/max on POSITION and on animation inputs, unit normals, weights summing to 1 in float32,
#: unused joint slots with index 0 and weight 0, every object used.
ALLOWED_WARNINGS = {}

#: What the validator says of the test's own "foreign" file: it is valid glTF, and it places the
#: skinned mesh under a parent node with a transform of its own, like Blender's exports, to check
#: that the reader ignores both (the spec: the joints' world matrices alone move a skinned mesh).
FOREIGN_WARNINGS = {"NODE_SKINNED_MESH_NON_ROOT", "NODE_SKINNED_MESH_LOCAL_TRANSFORMS"}


# ----------------------------------------------------------------------------------------------
# an independent reference: node hierarchy, samplers, inverse bind matrices, LBS
# ----------------------------------------------------------------------------------------------


def ref_local(node, trs=None):
    """A node's local 4x4 from the JSON (scipy rotations, [x, y, z, w] as the file has them)."""
    if node.get("matrix") is not None:
        return np.array(node["matrix"], dtype=float).reshape(4, 4).T
    t, r, s = node.get("translation"), node.get("rotation"), node.get("scale")
    t = np.zeros(3) if t is None else np.array(t, float)
    r = [0, 0, 0, 1] if r is None else r
    s = np.ones(3) if s is None else np.array(s, float)
    if trs:
        t = trs.get("translation", t)
        r = trs.get("rotation", r)
        s = trs.get("scale", s)
    m = np.eye(4)
    m[:3, :3] = Rotation.from_quat(np.asarray(r, float)).as_matrix() @ np.diag(s)
    m[:3, 3] = t
    return m


def ref_world(nodes, animated=None):
    """World matrix of every node, by recursion from the scene roots."""
    animated = animated or {}
    parent = {c: i for i, n in enumerate(nodes) for c in n.get("children", [])}
    world = {}

    def get(i):
        if i not in world:
            local = ref_local(nodes[i], animated.get(i))
            world[i] = local if i not in parent else get(parent[i]) @ local
        return world[i]

    return np.array([get(i) for i in range(len(nodes))])


def ref_sample(interp, times, values, t, path):
    """The spec's samplers: STEP, LINEAR (scipy Slerp for rotations), CUBICSPLINE (Hermite)."""
    times = np.asarray(times, float)
    values = np.asarray(values, float)
    if interp == "CUBICSPLINE":
        a, v, b = values[0::3], values[1::3], values[2::3]
    else:
        v = values
    if t <= times[0]:
        return v[0]
    if t >= times[-1]:
        return v[-1]
    k = np.searchsorted(times, t, side="right") - 1
    if interp == "STEP":
        return v[k]
    if interp == "LINEAR":
        if path == "rotation":
            return Slerp(times[k : k + 2], Rotation.from_quat(v[k : k + 2]))(t).as_quat()
        u = (t - times[k]) / (times[k + 1] - times[k])
        return v[k] + u * (v[k + 1] - v[k])
    d = times[k + 1] - times[k]
    s = (t - times[k]) / d
    p = (
        (2 * s**3 - 3 * s**2 + 1) * v[k]
        + d * (s**3 - 2 * s**2 + s) * b[k]
        + (-2 * s**3 + 3 * s**2) * v[k + 1]
        + d * (s**3 - s**2) * a[k + 1]
    )
    return p / np.linalg.norm(p) if path == "rotation" else p


def ref_pose(scene, t, animation=None):
    """Skinned vertices at time t: x' = sum_j w_j G_j(t) IBM_j x, every primitive in file order."""
    nodes = scene["nodes"]
    animated = {}
    if animation is not None:
        end = max(ch["times"][-1] for ch in animation)
        tc = min(max(t, 0.0), end)
        for ch in animation:
            value = ref_sample(ch["interp"], ch["times"], ch["values"], tc, ch["path"])
            animated.setdefault(ch["node"], {})[ch["path"]] = value
    world = ref_world(nodes, animated)
    skinning = world[scene["joints"]] @ scene["ibm"]  # one per skin slot
    out = []
    for x, joints, weights in scene["primitives"]:
        xh = np.c_[x, np.ones(len(x))]
        moved = np.einsum("vkij,vj->vki", skinning[joints], xh)[..., :3]
        out.append(np.einsum("vk,vki->vi", weights, moved))
    return np.concatenate(out)


# ----------------------------------------------------------------------------------------------
# files made with pygltflib directly
# ----------------------------------------------------------------------------------------------


class Builder:
    """Packs numpy arrays into one buffer with bufferViews and accessors (not tpskin's writer)."""

    def __init__(self):
        self.data, self.views, self.accessors = bytearray(), [], []

    def add(self, array, ctype, kind, *, normalized=False, stride=None, min_max=False, target=None):
        array = np.ascontiguousarray(array)
        rows = array.reshape(len(array), -1)
        raw = rows.tobytes()
        if stride is not None:  # interleave padding after every element
            size = rows.itemsize * rows.shape[1]
            padded = np.zeros((len(rows), stride), np.uint8)
            padded[:, :size] = np.frombuffer(raw, np.uint8).reshape(len(rows), size)
            raw = padded.tobytes()
        while len(self.data) % 4:
            self.data.append(0)
        self.views.append(
            g.BufferView(
                buffer=0,
                byteOffset=len(self.data),
                byteLength=len(raw),
                byteStride=stride,
                target=target,
            )
        )
        self.data += raw
        acc = g.Accessor(
            bufferView=len(self.views) - 1,
            componentType=ctype,
            count=len(array),
            type=kind,
            normalized=normalized or None,
        )
        if min_max:
            acc.min, acc.max = rows.min(0).tolist(), rows.max(0).tolist()
        self.accessors.append(acc)
        return len(self.accessors) - 1

    def gltf(self, **parts):
        while len(self.data) % 4:
            self.data.append(0)
        out = g.GLTF2(
            asset=g.Asset(version="2.0", generator="test_gltf"),
            accessors=self.accessors,
            bufferViews=self.views,
            buffers=[g.Buffer(byteLength=len(self.data))],
            **parts,
        )
        out.set_binary_blob(bytes(self.data))
        return out


def _quat(axis, degrees):
    return Rotation.from_rotvec(np.radians(degrees) * np.asarray(axis, float)).as_quat()


def _u8_weights(w):
    """Normalised unsigned bytes summing to exactly 255 per row."""
    c = np.floor(w * 255).astype(np.int64)
    rest = 255 - c.sum(1)
    c[np.arange(len(c)), np.argmax(w, 1)] += rest
    return c.astype(np.uint8)


#: A Blender-like animation: LINEAR everywhere, every joint's translation and scale sampled at
#: their rest values, only the root bone (the hip) really moves.
BLENDER_LIKE = [
    (
        "walk",
        [
            (
                1,
                "rotation",
                "LINEAR",
                [0.0, 0.5, 1.0],
                [_quat([1, 0, 0], 10), _quat([1, 0.3, 0], 40), _quat([1, 0, 0], -20)],
            ),
            (1, "translation", "LINEAR", [0.0, 1.0], [[0, 0, 1.0], [0.2, 0.1, 1.05]]),
            (1, "scale", "LINEAR", [0.0, 1.0], [[1, 1, 1], [1, 1, 1]]),
            (
                3,
                "rotation",
                "LINEAR",
                [0.0, 0.25, 1.0],
                [_quat([0, 1, 0], 0), _quat([0, 1, 0], 60), -_quat([0, 1, 1], 30)],
            ),
            (3, "translation", "LINEAR", [0.0, 1.0], [[0, 0, -0.5], [0, 0, -0.5]]),
            (3, "scale", "LINEAR", [0.0, 1.0], [[1, 1, 1], [1, 1, 1]]),
        ],
    )
]


def make_scene(rng=None, *, specs=None, bind_is_rest=False):
    """A leg with a parent node above it, a matrix joint, two primitives, two animations.

    Returns the pygltflib object and the plain description the reference poses.
    """
    rng = np.random.default_rng(7) if rng is None else rng
    knee_local = np.eye(4)
    knee_local[:3, :3] = Rotation.from_euler("y", 20, degrees=True).as_matrix()
    knee_local[:3, 3] = [0.0, 0.0, -0.5]
    nodes = [
        {
            "name": "armature",
            "translation": [0.3, -0.2, 0.1],
            "rotation": _quat([0, 0, 1], 30).tolist(),
            "children": [4, 1],
        },
        {
            "name": "hip",
            "translation": [0.0, 0.0, 1.0],
            "rotation": _quat([1, 0, 0], 10).tolist(),
            "children": [2],
        },
        {"name": "knee", "matrix": knee_local.T.ravel().tolist(), "children": [3]},
        {"name": "ankle", "translation": [0.0, 0.0, -0.5]},
        {"name": "body", "translation": [5.0, 5.0, 5.0], "mesh": 0, "skin": 0},  # ignored
    ]
    joints = [3, 1, 2]  # not parents first: the reader reorders
    rest = ref_world(nodes)
    bind_tweak = Rotation.from_euler("z", [[5], [-8], [12]], degrees=True).as_matrix()
    bind = rest[joints].copy()
    if not bind_is_rest:
        bind[:, :3, :3] = bind[:, :3, :3] @ bind_tweak  # bind pose != rest pose
    ibm = np.linalg.inv(bind).astype(np.float32).astype(float)

    b = Builder()
    attrs = []
    primitives = []
    heads = rest[[1, 2, 3], :3, 3]
    for k, n in enumerate((24, 18)):
        along = heads[k] + np.linspace(0, 1, n)[:, None] * (heads[k + 1] - heads[k])
        x = (along + rng.normal(scale=0.05, size=(n, 3))).astype(np.float32)
        w = rng.dirichlet(np.ones(3), size=n)
        if k == 0:  # u16 joints, normalised u8 weights, one empty slot
            j4 = np.tile([0, 1, 2, 0], (n, 1)).astype(np.uint16)
            w4 = _u8_weights(np.c_[w, np.zeros(n)])
            j4[w4 == 0] = 0  # unused slots point at joint 0, as the spec recommends
            a = {
                "POSITION": b.add(x, g.FLOAT, "VEC3", min_max=True, target=g.ARRAY_BUFFER),
                "JOINTS_0": b.add(j4, g.UNSIGNED_SHORT, "VEC4", target=g.ARRAY_BUFFER),
                "WEIGHTS_0": b.add(
                    w4, g.UNSIGNED_BYTE, "VEC4", normalized=True, target=g.ARRAY_BUFFER
                ),
            }
            joints_used, weights_used = j4.astype(int), w4 / 255.0
            idx = b.add(
                (np.arange(3 * (n - 2)) % n).astype(np.uint16),
                g.UNSIGNED_SHORT,
                "SCALAR",
                target=g.ELEMENT_ARRAY_BUFFER,
            )
        else:  # strided positions, u8 joints in two sets, float + normalised u16 weights
            w0 = np.round(w[:, 0] * 65535) / 65535  # exact in normalised u16
            w12 = (w[:, 1:] * ((1 - w0) / w[:, 1:].sum(1))[:, None]).astype(np.float32)
            w12[:, 0] = (1 - w0 - w12[:, 1]).astype(np.float32)  # the sum as close to 1 as f32
            w8 = np.c_[w12, np.zeros((n, 2)), w0, np.zeros((n, 3))]
            j8 = np.tile([1, 2, 0, 0, 0, 0, 0, 0], (n, 1)).astype(np.uint8)
            w_first = w8[:, :4].astype(np.float32)
            w_second = np.round(w8[:, 4:] * 65535).astype(np.uint16)
            a = {
                "POSITION": b.add(
                    x, g.FLOAT, "VEC3", stride=16, min_max=True, target=g.ARRAY_BUFFER
                ),
                "JOINTS_0": b.add(j8[:, :4].copy(), g.UNSIGNED_BYTE, "VEC4", target=g.ARRAY_BUFFER),
                "WEIGHTS_0": b.add(w_first, g.FLOAT, "VEC4", target=g.ARRAY_BUFFER),
                "JOINTS_1": b.add(j8[:, 4:].copy(), g.UNSIGNED_BYTE, "VEC4", target=g.ARRAY_BUFFER),
                "WEIGHTS_1": b.add(
                    w_second, g.UNSIGNED_SHORT, "VEC4", normalized=True, target=g.ARRAY_BUFFER
                ),
            }
            joints_used = j8.astype(int)
            weights_used = np.c_[w_first.astype(float), w_second / 65535.0]
            weights_used = weights_used / weights_used.sum(1, keepdims=True)
            tri = (np.arange(3 * (n - 2)) % n).astype(np.uint32)
            idx = b.add(tri, g.UNSIGNED_INT, "SCALAR", target=g.ELEMENT_ARRAY_BUFFER)
        attrs.append((a, idx))
        primitives.append((x.astype(float), joints_used, weights_used))  # skin slots
    ibm_acc = b.add(np.linalg.inv(bind).astype(np.float32).transpose(0, 2, 1), g.FLOAT, "MAT4")

    animations_ref, animations = [], []
    specs = specs or [
        (
            "cubic",
            [
                (
                    3,
                    "rotation",
                    "CUBICSPLINE",
                    [0.2, 0.7, 1.5],
                    [_quat([0, 1, 0], a) for a in (0, 50, 20)],
                ),
                (
                    1,
                    "rotation",
                    "LINEAR",
                    [0.0, 1.0, 2.0],
                    [_quat([1, 0, 0], 10), _quat([1, 1, 0], 70), -_quat([0, 1, 1], 40)],
                ),
                (
                    1,
                    "translation",
                    "STEP",
                    [0.0, 0.5, 1.0],
                    [[0, 0, 1.0], [0.1, 0, 1.1], [0, 0.2, 0.9]],
                ),
                (0, "rotation", "LINEAR", [0.0, 2.0], [_quat([0, 0, 1], 30), _quat([0, 0, 1], 80)]),
            ],
        ),
        (
            "stretch",
            [
                (3, "translation", "LINEAR", [0.0, 1.0], [[0, 0, -0.5], [0.1, 0.05, -0.7]]),
                (3, "scale", "CUBICSPLINE", [0.0, 1.0], [[1, 1, 1], [1.5, 1.0, 0.8]]),
            ],
        ),
    ]
    for name, channels in specs:
        samplers, chans, ref = [], [], []
        for node, path, interp, times, values in channels:
            values = np.asarray(values, float)
            if interp == "CUBICSPLINE":
                tangents = rng.normal(scale=0.3, size=values.shape)
                values = np.stack([tangents, values, -tangents], 1).reshape(-1, values.shape[1])
            values = values.astype(np.float32)
            kind = "VEC4" if path == "rotation" else "VEC3"
            t_acc = b.add(np.asarray(times, np.float32), g.FLOAT, "SCALAR", min_max=True)
            v_acc = b.add(values, g.FLOAT, kind)
            samplers.append(g.AnimationSampler(input=t_acc, output=v_acc, interpolation=interp))
            chans.append(
                g.AnimationChannel(
                    sampler=len(samplers) - 1, target=g.AnimationChannelTarget(node=node, path=path)
                )
            )
            ref.append(
                {
                    "node": node,
                    "path": path,
                    "interp": interp,
                    "times": np.asarray(times, np.float32).astype(float),
                    "values": values.astype(float),
                }
            )
        animations.append(g.Animation(name=name, samplers=samplers, channels=chans))
        animations_ref.append(ref)
    meshes = [
        g.Mesh(
            name="leg",
            primitives=[g.Primitive(attributes=g.Attributes(**a), indices=i) for a, i in attrs],
        )
    ]
    gltf = b.gltf(
        scene=0,
        scenes=[g.Scene(nodes=[0])],
        nodes=[g.Node(**n) for n in nodes],
        meshes=meshes,
        skins=[g.Skin(joints=joints, inverseBindMatrices=ibm_acc)],
        animations=animations,
    )
    for n in nodes:  # the reference reads float32 numbers like the file has them
        for key in ("translation", "rotation", "matrix"):
            if key in n:
                n[key] = np.asarray(n[key], np.float32).astype(float).tolist()
    scene = {"nodes": nodes, "joints": joints, "ibm": ibm, "primitives": primitives}
    return gltf, scene, dict(zip([name for name, _ in specs], animations_ref, strict=True))


def as_gltf(glb, path, *, data_uri=False):
    """The .glb at ``glb`` rewritten as a .gltf with an external .bin (or a data: URI)."""
    gltf = g.GLTF2().load(str(glb))
    blob = gltf.binary_blob()
    if data_uri:
        gltf.buffers[0].uri = "data:application/octet-stream;base64," + base64.b64encode(
            blob
        ).decode("ascii")
    else:
        gltf.buffers[0].uri = "leg%20data.bin"  # a URI: the space is escaped
        (path.parent / "leg data.bin").write_bytes(blob)
    gltf.set_binary_blob(None)
    gltf.save_json(str(path))
    return path


def _save(gltf, path):
    gltf.save_binary(str(path))
    return path


@pytest.fixture(scope="module")
def scene_file(tmp_path_factory):
    gltf, scene, animations = make_scene()
    path = _save(gltf, tmp_path_factory.mktemp("gltf") / "leg.glb")
    return path, scene, animations


# ----------------------------------------------------------------------------------------------
# the validator
# ----------------------------------------------------------------------------------------------

VALIDATE_JS = """
const fs = require('fs');
const validator = require(process.argv[1]);
const file = process.argv[2];
validator.validateBytes(new Uint8Array(fs.readFileSync(file)), {
  uri: file, maxIssues: 0,
  externalResourceFunction: (uri) => Promise.reject(new Error('no external resources: ' + uri)),
}).then((report) => console.log(JSON.stringify(report.issues)))
  .catch((error) => { console.error(String(error)); process.exit(2); });
"""


def validate_file(path):
    """The validator's report on ``path`` (its ``issues``); fails under CI without a validator."""
    node = shutil.which("node")
    if node is None or not (VALIDATOR / "package.json").exists():
        reason = (
            f"no Khronos glTF validator (node: {node}, {VALIDATOR} exists: {VALIDATOR.exists()}); "
            "install it with: npm install --prefix .node gltf-validator@2.0.0-dev.3.10"
        )
        if os.environ.get("CI"):
            pytest.fail(f"CI must run the glTF validator: .ci/run installs it. {reason}")
        pytest.skip(reason)
    done = subprocess.run(
        [node, "-e", VALIDATE_JS, str(VALIDATOR), str(path)],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


@pytest.fixture(scope="module")
def validate():
    return validate_file


# ----------------------------------------------------------------------------------------------
# round trips of the kit's characters
# ----------------------------------------------------------------------------------------------


@pytest.fixture(scope="module", params=["character", "hand"])
def written(request, tmp_path_factory):
    character = getattr(assets, request.param)()
    path = write_gltf(tmp_path_factory.mktemp("out") / f"{request.param}.glb", character)
    return character, path


def test_round_trip_poses_equal_within_float32(written):
    character, path = written
    again = read_gltf(path)
    scale = float(np.abs(character.mesh.vertices).max())
    assert again.skeleton.names == character.skeleton.names
    np.testing.assert_array_equal(again.skeleton.parents, character.skeleton.parents)
    np.testing.assert_array_equal(again.mesh.faces, character.mesh.faces)
    np.testing.assert_allclose(again.mesh.vertices, character.mesh.vertices, atol=1e-6 * scale)
    np.testing.assert_allclose(
        again.skeleton.bind_frames, character.skeleton.bind_frames, atol=1e-6 * max(scale, 1)
    )
    dense = tpskin.to_dense(character.weights, character.n_bones)
    np.testing.assert_allclose(tpskin.to_dense(again.weights, again.n_bones), dense, atol=1e-6)
    assert list(again.clips) == list(character.clips)
    exact = read_gltf(path, gltf_clips=True)
    worst = 0.0
    for name, clip in character.clips.items():
        assert type(again.clips[name]) is tpskin.Clip  # a plain clip holds what we wrote
        assert isinstance(exact.clips[name], GLTFClip)
        for got in (again.clips[name], exact.clips[name]):
            assert got.duration == pytest.approx(clip.duration) and got.loop == clip.loop
        times = np.r_[
            -0.3, np.linspace(0, clip.duration, 9), 0.37 * clip.duration, 1.7 * clip.duration
        ]
        for t in times:
            for method in ("lbs", "dqs"):
                expected = character.pose(t, name, method)
                for got in (again, exact):
                    err = np.abs(got.pose(t, name, method) - expected).max()
                    worst = max(worst, err / scale)
    assert worst < 1e-5, worst


def test_written_files_pass_the_khronos_validator(written, validate):
    _, path = written
    issues = validate(path)
    assert issues["numErrors"] == 0, issues["messages"]
    codes = {m["code"] for m in issues["messages"] if m["severity"] == 1}
    assert codes <= set(ALLOWED_WARNINGS), issues["messages"]


def test_the_foreign_test_file_is_valid_gltf(scene_file, validate):
    issues = validate(scene_file[0])
    assert issues["numErrors"] == 0, issues["messages"]
    warnings = {m["code"] for m in issues["messages"] if m["severity"] == 1}
    assert warnings == FOREIGN_WARNINGS, issues["messages"]


def test_more_than_four_influences_go_to_joints_1(tmp_path):
    character = assets.character()
    dense = tpskin.to_dense(character.weights, character.n_bones)
    rng = np.random.default_rng(3)
    extra = rng.random(dense.shape) * (rng.random(dense.shape) < 0.15)
    six = tpskin.to_sparse(tpskin.normalize_weights(dense + 0.1 * extra), 6)
    assert (six[1] > 0).sum(1).max() == 6
    wide = character.with_weights(six)
    path = write_gltf(tmp_path / "six.glb", wide)
    prim = g.GLTF2().load(str(path)).meshes[0].primitives[0]
    assert prim.attributes.JOINTS_1 is not None and prim.attributes.WEIGHTS_1 is not None
    again = read_gltf(path)
    np.testing.assert_allclose(
        tpskin.to_dense(again.weights, again.n_bones), tpskin.to_dense(six, wide.n_bones), atol=1e-6
    )
    np.testing.assert_allclose(again.pose(0.5), wide.pose(0.5), atol=1e-5)
    if shutil.which("node") and (VALIDATOR / "package.json").exists() or os.environ.get("CI"):
        issues = validate_file(path)
        assert issues["numErrors"] == 0 and issues["numWarnings"] == 0, issues["messages"]


@pytest.mark.parametrize("kind", ["linear", "step", "cubic"])
def test_root_translation_kinds_round_trip(tmp_path, kind):
    """A looping arm whose root moves: linear -> LINEAR, step -> STEP, cubic -> CUBICSPLINE."""
    from tpskin.quaternions import quaternion_from_axis_angle

    skeleton = tpskin.Skeleton.from_joints(
        ["upper", "fore"], [-1, 0], [[0, 0, 0], [1, 0, 0]], tips={"fore": [2, 0, 0]}
    )
    mesh = tpskin.Mesh(
        [[0.5, 0, 0], [2, 0, 0], [1.5, 0.1, 0], [1.0, -0.1, 0.1]], [[0, 1, 2], [0, 3, 1]]
    )
    weights = tpskin.to_sparse(
        tpskin.inverse_distance_weights(mesh.vertices, skeleton.bone_segments()), 2
    )
    angles = np.radians([0.0, 70.0, 20.0, 0.0])
    move = tpskin.Keyframes(
        [0.0, 0.4, 1.1, 2.0], [[0, 0, 0], [0.3, 0.1, 0], [0.1, 0.5, 0.2], [0, 0, 0]], kind=kind
    )
    clip = tpskin.Clip(
        "sway",
        2.0,
        {"fore": ([0.0, 0.5, 1.5, 2.0], quaternion_from_axis_angle([0, 0, 1], angles))},
        move,
        loop=True,
    )
    arm = tpskin.Character(mesh, skeleton, weights, {"sway": clip})
    path = write_gltf(tmp_path / "arm.glb", arm)
    interpolation = {"linear": "LINEAR", "step": "STEP", "cubic": "CUBICSPLINE"}[kind]
    written = g.GLTF2().load(str(path))
    assert interpolation in {s.interpolation for s in written.animations[0].samplers}
    for again in (read_gltf(path), read_gltf(path, gltf_clips=True)):
        assert again.clips["sway"].loop
        for t in np.r_[np.linspace(-1.0, 5.0, 61), 0.4, 1.1]:
            np.testing.assert_allclose(again.pose(t), arm.pose(t), atol=1e-6)
    if shutil.which("node") and (VALIDATOR / "package.json").exists() or os.environ.get("CI"):
        issues = validate_file(path)
        assert issues["numErrors"] == 0 and issues["numWarnings"] == 0, issues["messages"]


def test_writer_layout(written):
    character, path = written
    gltf = g.GLTF2().load(str(path))
    prim = gltf.meshes[0].primitives[0]
    assert gltf.accessors[prim.attributes.JOINTS_0].componentType == g.UNSIGNED_BYTE
    assert gltf.accessors[prim.attributes.WEIGHTS_0].componentType == g.FLOAT
    assert prim.attributes.NORMAL is not None
    skin = gltf.skins[0]
    assert skin.joints == list(range(character.n_bones))
    assert [gltf.nodes[j].name for j in skin.joints] == list(character.skeleton.names)
    assert [a.name for a in gltf.animations] == list(character.clips)
    assert {s.interpolation for a in gltf.animations for s in a.samplers} <= {"LINEAR"}


def test_the_kits_character_stands_up_in_the_file(written):
    """glTF is +Y up: the file holds (x, z, -y) of the kit's (x, y, z), as Blender writes its +Z up."""
    character, path = written
    gltf = g.GLTF2().load(str(path))
    position = gltf.accessors[gltf.meshes[0].primitives[0].attributes.POSITION]
    lo, hi = character.mesh.vertices.min(axis=0), character.mesh.vertices.max(axis=0)
    np.testing.assert_allclose(position.min, [lo[0], lo[2], -hi[1]], atol=1e-6)
    np.testing.assert_allclose(position.max, [hi[0], hi[2], -lo[1]], atol=1e-6)
    as_stored = read_gltf(path, z_up=False)
    x, y, z = character.mesh.vertices.T
    np.testing.assert_allclose(as_stored.mesh.vertices, np.column_stack([x, z, -y]), atol=1e-6)
    name = next(iter(character.clips))
    t = 0.37 * character.clips[name].duration
    x, y, z = character.pose(t, name).T
    np.testing.assert_allclose(as_stored.pose(t, name), np.column_stack([x, z, -y]), atol=1e-5)


# ----------------------------------------------------------------------------------------------
# files of another tool, against the independent reference
# ----------------------------------------------------------------------------------------------


def test_bind_pose_and_skeleton_of_a_foreign_file(scene_file):
    path, scene, _ = scene_file
    leg = read_gltf(path, z_up=False)
    assert leg.skeleton.names == ("hip", "knee", "ankle")  # parents first
    assert leg.skeleton.parents.tolist() == [-1, 0, 1]
    np.testing.assert_allclose(
        leg.mesh.vertices, np.concatenate([p[0] for p in scene["primitives"]]), atol=0
    )
    assert leg.mesh.n_faces == 22 + 16
    assert leg.mesh.faces[22:].min() == 24  # the second primitive's faces are offset
    order = [1, 2, 0]  # skin slot of hip, knee, ankle
    np.testing.assert_allclose(
        leg.skeleton.bind_frames, np.linalg.inv(scene["ibm"][order]), atol=1e-6
    )


@pytest.mark.parametrize("animation", ["cubic", "stretch"])
def test_poses_of_a_foreign_file_match_the_reference(scene_file, animation):
    path, scene, animations = scene_file
    leg = read_gltf(path, z_up=False)
    channels = animations[animation]
    key_times = np.unique(np.concatenate([c["times"] for c in channels]))
    times = np.r_[-0.5, key_times, (key_times[1:] + key_times[:-1]) / 2, 0.33, 1.23, 5.0]
    worst = 0.0
    for t in times:
        expected = ref_pose(scene, t, channels)
        worst = max(worst, np.abs(leg.pose(t, animation) - expected).max())
    assert worst < 1e-6, worst


@pytest.mark.parametrize("gltf_clips", [False, True])
def test_a_foreign_file_reads_in_the_kits_axes(scene_file, gltf_clips):
    """Default reading turns the file's +Y up into tpskin's +Z up: (x, y, z) -> (x, -z, y)."""
    path = scene_file[0]
    kit = read_gltf(path, gltf_clips=gltf_clips)
    file = read_gltf(path, gltf_clips=gltf_clips, z_up=False)
    up = np.array([[1.0, 0, 0], [0, 0, -1], [0, 1, 0]])
    np.testing.assert_allclose(kit.mesh.vertices, file.mesh.vertices @ up.T, atol=1e-12)
    np.testing.assert_allclose(
        kit.skeleton.bind_frames[:, :3], up @ file.skeleton.bind_frames[:, :3], atol=1e-12
    )
    for name in file.clips:
        for t in (0.0, 0.45, 0.9):
            np.testing.assert_allclose(kit.pose(t, name), file.pose(t, name) @ up.T, atol=1e-9)


def test_a_blender_like_file_reads_as_plain_clips(tmp_path):
    gltf, scene, animations = make_scene(specs=BLENDER_LIKE, bind_is_rest=True)
    path = _save(gltf, tmp_path / "blender.glb")
    leg = read_gltf(path, z_up=False)
    exact = read_gltf(path, gltf_clips=True, z_up=False)
    assert type(leg.clips["walk"]) is tpskin.Clip
    assert isinstance(exact.clips["walk"], GLTFClip)
    assert sorted(leg.clips["walk"].rotations) == ["ankle", "hip"]
    assert leg.clips["walk"].translation is not None
    worst = 0.0
    for t in np.r_[-1.0, np.linspace(0.0, 1.0, 13), 0.61, 3.0]:
        expected = ref_pose(scene, t, animations["walk"])
        for got in (leg, exact):
            worst = max(worst, np.abs(got.pose(t, "walk") - expected).max())
    assert worst < 1e-6, worst
    again = read_gltf(write_gltf(tmp_path / "again.glb", leg))  # plain clips write back
    np.testing.assert_allclose(again.pose(0.61, "walk"), leg.pose(0.61, "walk"), atol=1e-6)


def test_two_channels_for_one_target_are_refused(tmp_path):
    def change(gltf):
        gltf.animations[0].channels.append(gltf.animations[0].channels[0])

    with pytest.raises(GLTFError, match=r"a second channel for the rotation of nodes\[3\]"):
        read_gltf(_broken(tmp_path, change))


def test_animations_a_clip_cannot_hold_stay_gltf_clips(scene_file):
    leg = read_gltf(scene_file[0])
    assert all(isinstance(c, GLTFClip) for c in leg.clips.values())


def test_foreign_file_as_gltf_with_external_and_data_uri_buffers(scene_file, tmp_path):
    path, scene, animations = scene_file
    expected = read_gltf(path, z_up=False).pose(0.9, "cubic")
    external = as_gltf(path, tmp_path / "leg.gltf")
    inline = as_gltf(path, tmp_path / "inline.gltf", data_uri=True)
    for p in (external, inline):
        np.testing.assert_allclose(
            read_gltf(p, z_up=False).pose(0.9, "cubic"), expected, atol=1e-12
        )
    np.testing.assert_allclose(expected, ref_pose(scene, 0.9, animations["cubic"]), atol=1e-6)


def test_gltf_clip_is_a_clip_with_honest_limits(scene_file):
    leg = read_gltf(scene_file[0])
    clip = leg.clips["stretch"]
    assert isinstance(clip, tpskin.Clip) and clip.duration == pytest.approx(1.0)
    q = clip.quaternions(0.5, leg.skeleton.names)
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0)
    local = clip.local_rotations(1.0, leg.skeleton.names)
    assert local.shape == (3, 4, 4)
    # the same interface as a plain Clip's: Character poses both kinds through local_transforms
    np.testing.assert_array_equal(clip.local_transforms(1.0, leg.skeleton), local)
    np.testing.assert_array_equal(leg.local_transforms(1.0, "stretch"), local)
    # the ankle's scale is in its local transform
    np.testing.assert_allclose(np.linalg.svd(local[2, :3, :3])[1], [1.5, 1.0, 0.8], atol=1e-6)
    with pytest.raises(ValueError, match="plain-data"):
        clip.to_dict()
    with pytest.raises(ValueError, match="was read for the bones"):
        clip.quaternions(0.0, ["a", "b", "c"])
    with pytest.raises(ValueError, match="GLTFClip"):
        write_gltf(scene_file[0].with_name("again.glb"), leg)


# ----------------------------------------------------------------------------------------------
# bad files
# ----------------------------------------------------------------------------------------------


def _broken(tmp_path, change, name="bad.glb"):
    gltf, _, _ = make_scene()
    change(gltf)
    return _save(gltf, tmp_path / name)


def test_truncated_files_and_buffers(scene_file, tmp_path):
    data = scene_file[0].read_bytes()
    for cut in (0, 5, 12, 20, 100, len(data) // 2, len(data) - 1):
        bad = tmp_path / f"cut{cut}.glb"
        bad.write_bytes(data[:cut])
        with pytest.raises(GLTFError, match="truncated|JSON|not a glTF"):
            read_gltf(bad)
    external = as_gltf(scene_file[0], tmp_path / "leg.gltf")
    binary = tmp_path / "leg data.bin"
    binary.write_bytes(binary.read_bytes()[:-40])
    with pytest.raises(GLTFError, match=r"buffers\[0\] is truncated"):
        read_gltf(external)


def test_accessor_beyond_its_buffer_view(tmp_path):
    def change(gltf):
        gltf.accessors[0].count += 5

    with pytest.raises(GLTFError, match=r"accessors\[0\].*out of range.*bufferViews\[0\] has"):
        read_gltf(_broken(tmp_path, change))


def test_joint_index_beyond_the_skin(tmp_path):
    def change(gltf):
        gltf.skins[0].joints = gltf.skins[0].joints[:2]
        acc = gltf.skins[0].inverseBindMatrices
        gltf.accessors[acc].count = 2

    with pytest.raises(GLTFError, match=r"primitives\[0\]: joint index 2 beyond the skin's 2"):
        read_gltf(_broken(tmp_path, change))


def test_weights_that_do_not_sum_to_one(tmp_path):
    def change(gltf):
        blob = bytearray(gltf.binary_blob())
        acc = gltf.accessors[gltf.meshes[0].primitives[0].attributes.WEIGHTS_0]
        start = gltf.bufferViews[acc.bufferView].byteOffset
        blob[start + 4 * 5] = 200  # vertex 5's first weight
        blob[start + 4 * 5 + 1] = 200
        gltf.set_binary_blob(bytes(blob))

    with pytest.raises(GLTFError, match=r"primitives\[0\]: weights of vertex 5 sum to"):
        read_gltf(_broken(tmp_path, change))


def test_a_mesh_without_skin_from_trimesh_is_refused(tmp_path):
    import trimesh

    path = tmp_path / "ico.glb"
    trimesh.creation.icosphere(subdivisions=1).export(path)
    with pytest.raises(GLTFError, match="missing skin: no node has both a mesh and a skin"):
        read_gltf(path)


def test_a_joint_twice_in_one_vertex(tmp_path):
    def change(gltf):
        blob = bytearray(gltf.binary_blob())
        acc = gltf.accessors[gltf.meshes[0].primitives[1].attributes.JOINTS_1]
        start = gltf.bufferViews[acc.bufferView].byteOffset
        blob[start + 4 * 3] = 1  # vertex 3: joint 1 in JOINTS_0 and in JOINTS_1
        gltf.set_binary_blob(bytes(blob))

    with pytest.raises(GLTFError, match=r"primitives\[1\]: joint 1 has two non-zero weights"):
        read_gltf(_broken(tmp_path, change))


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (
            lambda gl: setattr(gl.meshes[0].primitives[1], "targets", [{"POSITION": 0}]),
            r"primitives\[1\]: unsupported: morph targets",
        ),
        (
            lambda gl: setattr(gl.accessors[3], "sparse", g.Sparse(count=1)),
            r"accessors\[3\].*unsupported: sparse",
        ),
        (
            lambda gl: setattr(gl, "extensionsRequired", ["KHR_draco_mesh_compression"]),
            r"unsupported: extensionsRequired \['KHR_draco_mesh_compression'\]",
        ),
        (
            lambda gl: setattr(
                gl.meshes[0].primitives[0],
                "extensions",
                {"KHR_draco_mesh_compression": {"bufferView": 0, "attributes": {}}},
            ),
            r"primitives\[0\]: unsupported: extensions \['KHR_draco_mesh_compression'\]",
        ),
        (lambda gl: setattr(gl.nodes[4], "skin", None), "missing skin"),
        (
            lambda gl: (
                setattr(gl.accessors[0], "bufferView", None),
                setattr(gl.accessors[0], "count", 10**12),
            ),
            r"accessors\[0\]\): 1000000000000 elements without a bufferView",
        ),
        (
            lambda gl: setattr(gl.animations[1].channels[1].target, "path", "weights"),
            r"animations\[1\]\.channels\[1\]: unsupported: morph target weights",
        ),
        (
            lambda gl: setattr(gl.animations[0].samplers[0], "interpolation", "BEZIER"),
            r"animations\[0\]\.channels\[0\]: unsupported: interpolation 'BEZIER'",
        ),
        (
            lambda gl: setattr(gl.meshes[0].primitives[0], "mode", 1),
            r"unsupported: primitive mode 1",
        ),
    ],
    ids=[
        "morph",
        "sparse",
        "draco-required",
        "draco-primitive",
        "no-skin",
        "huge-zeros",
        "morph-weights",
        "interpolation",
        "lines",
    ],
)
def test_unsupported_features_are_named(tmp_path, change, message):
    with pytest.raises(GLTFError, match=message):
        read_gltf(_broken(tmp_path, change))


def test_fuzzed_bytes_raise_value_errors_or_read(scene_file, tmp_path):
    data = scene_file[0].read_bytes()
    rng = np.random.default_rng(0)
    bad = tmp_path / "fuzz.glb"
    outcomes = {"read": 0, "refused": 0}
    for case in range(150):
        mutated = bytearray(data)
        if case % 3 == 0:
            mutated = mutated[: int(rng.integers(0, len(data)))]
        else:
            for i in rng.integers(0, len(data), size=int(rng.integers(1, 8))):
                mutated[i] = int(rng.integers(0, 256))
        bad.write_bytes(bytes(mutated))
        try:
            leg = read_gltf(bad)
            for name in leg.clips:
                leg.pose(0.6, name)
        except ValueError:
            outcomes["refused"] += 1
        else:
            outcomes["read"] += 1
    assert outcomes["refused"] > 30, outcomes


def _json_leaves(tree, prefix=()):
    if isinstance(tree, dict):
        for key, value in tree.items():
            yield from _json_leaves(value, prefix + (key,))
    elif isinstance(tree, list):
        for i, value in enumerate(tree):
            yield from _json_leaves(value, prefix + (i,))
    else:
        yield prefix


def test_fuzzed_json_values_raise_value_errors_or_read(scene_file, tmp_path):
    """Wrong kinds of values in the JSON (strings, floats, huge numbers...) never crash."""
    gltf = g.GLTF2().load(str(scene_file[0]))
    blob = gltf.binary_blob()
    tree = json.loads(gltf.to_json())
    leaves = list(_json_leaves(tree))
    weird = [-1, 0, 1, 3, 10**12, 1.5, "x", None, [], {}, True, 1e308, 65535, 5126, 5121]
    rng = np.random.default_rng(1)
    bad = tmp_path / "fuzz.gltf"
    uri = "data:application/octet-stream;base64," + base64.b64encode(blob).decode("ascii")
    refused = 0
    for _ in range(300):
        mutated = json.loads(json.dumps(tree))
        mutated["buffers"][0]["uri"] = uri
        for _ in range(int(rng.integers(1, 4))):
            path = leaves[int(rng.integers(len(leaves)))]
            node = mutated
            for key in path[:-1]:
                node = node[key]
            node[path[-1]] = weird[int(rng.integers(len(weird)))]
        bad.write_text(json.dumps(mutated))
        try:
            leg = read_gltf(bad)
            for name in leg.clips:
                leg.pose(0.6, name)
        except ValueError:
            refused += 1
    assert refused > 50

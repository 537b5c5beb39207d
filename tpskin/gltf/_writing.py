"""Writing a `tpskin.Character` as a binary glTF 2.0 file (``.glb``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..character import Character
from ..normals import vertex_normals
from ..quaternions import quaternion_from_matrix, quaternion_multiply
from ._container import Z_UP_FROM_Y_UP, _Blob
from ._nodes import GLTFClip, _wxyz_to_xyzw


def _float32_times(times):
    """Key times as float32 rounded down, so that a STEP key has switched at its own time and the
    last key stays within the clip's duration; raises when two keys become one."""
    times = np.asarray(times, dtype=np.float64)
    out = times.astype(np.float32)
    up = out.astype(np.float64) > times
    out[up] = np.nextafter(out[up], np.float32(-np.inf))
    if np.any(np.diff(out) <= 0):
        raise ValueError(f"key times {times.tolist()} are not distinct in float32 (glTF's times)")
    return out


class _ChannelWriter:
    """Adds one animation sampler and its channel to the blob's lists (internal)."""

    def __init__(self, blob, samplers, channels):
        self.blob, self.samplers, self.channels = blob, samplers, channels

    def __call__(self, node, path, times, values, interpolation, tangents=None):
        g, blob = self.blob.lib, self.blob
        t_acc = blob.add(_float32_times(times), g.FLOAT, "SCALAR", min_max=True)
        out = np.asarray(values, np.float64)
        if tangents is not None:  # CUBICSPLINE: in-tangent, value, out-tangent per key
            out = np.stack([tangents, out, tangents], axis=1).reshape(-1, out.shape[1])
        kind = "VEC4" if path == "rotation" else "VEC3"
        v_acc = blob.add(out.astype(np.float32), g.FLOAT, kind)
        self.samplers.append(
            g.AnimationSampler(input=t_acc, output=v_acc, interpolation=interpolation)
        )
        target = g.AnimationChannelTarget(node=int(node), path=path)
        self.channels.append(g.AnimationChannel(sampler=len(self.samplers) - 1, target=target))


def _unit_normals(vertices, faces):
    n = vertex_normals(vertices, faces)
    length = np.linalg.norm(n, axis=1)
    n = np.where(length[:, None] > 1e-12, n / np.maximum(length, 1e-300)[:, None], [0.0, 0.0, 1.0])
    return n.astype(np.float32)


def _weights_for_file(indices, weights):
    """JOINTS/WEIGHTS sets of 4: float32 weights summing to 1 as closely as float32 allows."""
    k = indices.shape[1]
    width = 4 * ((k + 3) // 4)
    idx = np.zeros((len(indices), width), dtype=np.int64)
    w = np.zeros((len(indices), width))
    idx[:, :k], w[:, :k] = indices, weights
    idx[w == 0] = 0
    w32 = (w / w.sum(axis=1, keepdims=True)).astype(np.float32)
    top = np.argmax(w32, axis=1)
    rows = np.arange(len(w32))
    w32[rows, top] += np.float32(1.0) - w32.sum(axis=1, dtype=np.float32)
    return idx, w32


def write_gltf(path, character, *, z_up=True) -> Path:
    """Write a character as a binary glTF 2.0 file (``.glb``) that `read_gltf` reads back.

    Parameters
    ----------
    path : str or Path
        Where to write (the ``.glb`` suffix is the caller's choice).
    character : Character
    z_up : bool, keyword-only
        ``True`` (default): the character is in tpskin's +Z up and is written in glTF's +Y up,
        ``(x, y, z) -> (x, z, -y)`` (what Blender's exporter does), so that it stands in Blender and
        glTF viewers; `read_gltf` turns it back. ``False``: its coordinates as they are.

    Returns
    -------
    Path
        ``path``.

    Notes
    -----
    One node per bone in skeleton order (node ``i`` is bone ``i``), its local transform the bind
    frame in its parent's (`tpskin.Skeleton.local_frames`) as translation and rotation, then one
    mesh node with the skin. The mesh: float32 positions and unit normals, u16 (u32 above 65535
    vertices) indices, ``JOINTS_0`` (``_1``... for more than 4 influences) as u8 (u16 above 256
    bones), float32 ``WEIGHTS_0`` summing to 1. The skin: the bones in skeleton order with inverse
    bind matrices ``T_i(0)^-1`` (column-major MAT4). Each clip becomes an animation: for every
    animated bone a LINEAR rotation channel at its keys (node rotation ``q_L q_i(t)``, which slerp
    interpolates exactly as the clip does); the root translation as a LINEAR (or STEP)
    translation channel of every root node, a ``"cubic"`` translation as CUBICSPLINE with the
    spline's own derivatives as tangents (the same cubic). ``extras["tpskin"]`` keeps the clip's
    duration and ``loop``, which glTF has no field for.

    Raises
    ------
    ValueError
        When ``character`` is not a `tpskin.Character`, or a clip is a `GLTFClip` (its node
        channels are not rewritten).

    Examples
    --------
    A two-bone arm whose elbow bends by 90 degrees goes out and comes back posed the same, up to
    float32 rounding:

    >>> import tempfile
    >>> from pathlib import Path
    >>> import numpy as np
    >>> from tpskin import Character, Clip, Mesh, Skeleton, read_gltf, rigid_weights, to_sparse
    >>> from tpskin.quaternions import quaternion_from_axis_angle
    >>> skeleton = Skeleton.from_joints(["upper", "fore"], [-1, 0], [[0, 0, 0], [1, 0, 0]],
    ...                                 tips={"fore": [2, 0, 0]})
    >>> mesh = Mesh([[0.5, 0, 0], [2, 0, 0], [1.5, 0.1, 0]], [[0, 1, 2]])
    >>> weights = to_sparse(rigid_weights(mesh.vertices, skeleton.bone_segments()), 2)
    >>> bend = Clip("bend", 1.0, {"fore": ([0, 1], quaternion_from_axis_angle([0, 0, 1], [0, np.pi / 2]))})
    >>> arm = Character(mesh, skeleton, weights, {"bend": bend})
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     again = read_gltf(write_gltf(Path(folder) / "arm.glb", arm))
    >>> (np.round(again.pose(1.0)[1], 6) + 0.0).tolist(), again.skeleton.names  # + 0.0: no -0.0
    ([1.0, 1.0, 0.0], ('upper', 'fore'))
    """
    import pygltflib as g

    if not isinstance(character, Character):
        raise ValueError(f"character must be a tpskin.Character, got {type(character).__name__}")
    skel = character.skeleton
    n_bones = skel.n_bones
    blob = _Blob(g)
    up = Z_UP_FROM_Y_UP.T if z_up else np.eye(4)  # tpskin's axes to the file's
    attrs, indices = _mesh_accessors(g, blob, character, up)
    ibm = np.linalg.inv(up @ skel.bind_frames)
    ibm[:, 3] = [0, 0, 0, 1]
    ibm_acc = blob.add(ibm.transpose(0, 2, 1).astype(np.float32), g.FLOAT, "MAT4")
    nodes, roots, local, local_q = _bone_nodes(g, skel, up)
    nodes.append(g.Node(name=character.name, mesh=0, skin=0))
    animations = []
    for clip in character.clips.values():
        animation = _animation(g, blob, clip, skel, (roots, local, local_q), up)
        if animation is not None:
            animations.append(animation)
    gltf = g.GLTF2(
        asset=g.Asset(version="2.0", generator="tpskin"),
        scene=0,
        scenes=[g.Scene(nodes=roots + [n_bones])],
        nodes=nodes,
        meshes=[
            g.Mesh(
                name=character.name,
                primitives=[g.Primitive(attributes=attrs, indices=indices, mode=4)],
            )
        ],
        skins=[
            g.Skin(
                inverseBindMatrices=ibm_acc,
                joints=list(range(n_bones)),
                skeleton=roots[0] if len(roots) == 1 else None,
            )
        ],
        animations=animations,
        accessors=blob.accessors,
        bufferViews=blob.views,
        buffers=[g.Buffer(byteLength=len(blob.data))],
    )
    while len(blob.data) % 4:
        blob.data.append(0)
    gltf.buffers[0].byteLength = len(blob.data)
    gltf.set_binary_blob(bytes(blob.data))
    path = Path(path)
    gltf.save_binary(str(path))
    return path


def _mesh_accessors(g, blob, character, up):
    """The primitive's attributes (positions, normals, joints and weights) and its indices."""
    n_bones = character.skeleton.n_bones
    vertices = character.mesh.vertices @ up[:3, :3].T
    faces = character.mesh.faces
    attrs = g.Attributes(
        POSITION=blob.add(
            vertices.astype(np.float32), g.FLOAT, "VEC3", target=g.ARRAY_BUFFER, min_max=True
        ),
        NORMAL=blob.add(_unit_normals(vertices, faces), g.FLOAT, "VEC3", target=g.ARRAY_BUFFER),
    )
    idx, w32 = _weights_for_file(*character.weights)
    joint_type = (np.uint8, g.UNSIGNED_BYTE) if n_bones <= 256 else (np.uint16, g.UNSIGNED_SHORT)
    for s in range(idx.shape[1] // 4):
        cols = slice(4 * s, 4 * s + 4)
        setattr(
            attrs,
            f"JOINTS_{s}",
            blob.add(
                idx[:, cols].astype(joint_type[0]), joint_type[1], "VEC4", target=g.ARRAY_BUFFER
            ),
        )
        setattr(
            attrs,
            f"WEIGHTS_{s}",
            blob.add(np.ascontiguousarray(w32[:, cols]), g.FLOAT, "VEC4", target=g.ARRAY_BUFFER),
        )
    index_type = (
        (np.uint16, g.UNSIGNED_SHORT) if len(vertices) < 65535 else (np.uint32, g.UNSIGNED_INT)
    )
    indices = blob.add(
        faces.reshape(-1).astype(index_type[0]),
        index_type[1],
        "SCALAR",
        target=g.ELEMENT_ARRAY_BUFFER,
    )
    return attrs, indices


def _bone_nodes(g, skel, up):
    """One node per bone (its bind frame in its parent's), the roots, the frames and their quaternions."""
    roots = [int(r) for r in np.flatnonzero(skel.parents < 0)]
    local = skel.local_frames.copy()
    local[roots] = up @ local[roots]  # a root's frame is in the world's axes
    local_q = quaternion_from_matrix(local)
    nodes = []
    for i in range(skel.n_bones):
        nodes.append(
            g.Node(
                name=skel.names[i],
                translation=local[i, :3, 3].tolist(),
                rotation=_wxyz_to_xyzw(local_q[i]).tolist(),
                children=[int(c) for c in np.flatnonzero(skel.parents == i)] or None,
            )
        )
    return nodes, roots, local, local_q


def _animation(g, blob, clip, skel, bones, up):
    """A clip as a glTF animation (None when it animates nothing); ``bones`` from `_bone_nodes`."""
    roots, local, local_q = bones
    if isinstance(clip, GLTFClip):
        raise ValueError(
            f"clip {clip.name!r} is a GLTFClip: write_gltf writes tpskin.Clip rotations only"
        )
    samplers, channels = [], []

    channel = _ChannelWriter(blob, samplers, channels)

    for bone, keys in clip.rotations.items():
        i = skel.index(bone)
        q = quaternion_multiply(local_q[i], keys.values)  # node rotation = L_i R_i(t)
        if len(q) > 1:  # the same great circle, the short way as slerp takes it
            flip = np.concatenate([[1.0], np.sign(np.sum(q[1:] * q[:-1], axis=1))])
            q = q * np.cumprod(np.where(flip == 0, 1.0, flip))[:, None]
        channel(i, "rotation", keys.times, _wxyz_to_xyzw(q), "LINEAR")
    move = clip.translation
    if move is not None:
        for r in roots:
            _root_translation(channel, r, local[r, :3, 3], move, up)
    if not channels:
        return None
    return g.Animation(
        name=clip.name,
        samplers=samplers,
        channels=channels,
        extras={"tpskin": {"duration": clip.duration, "loop": clip.loop}},
    )


def _root_translation(channel, root, rest, move, up):
    """The clip's root translation as a translation channel of node ``root`` (at ``rest``)."""
    values = rest + move.values @ up[:3, :3].T
    if move.kind == "cubic" and move.n_keys > 1:
        from scipy.interpolate import CubicSpline

        spline = CubicSpline(move.times, move.values, axis=0, bc_type="natural")
        channel(
            root,
            "translation",
            move.times,
            values,
            "CUBICSPLINE",
            tangents=spline(move.times, 1) @ up[:3, :3].T,
        )
    else:
        channel(
            root, "translation", move.times, values, "STEP" if move.kind == "step" else "LINEAR"
        )

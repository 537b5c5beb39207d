"""glTF 2.0 files in and out: a skinned, animated mesh as a `tpskin.Character`.

glTF (the Khronos *GL Transmission Format*) is what Blender, Maya and the web viewers exchange
rigged characters in. A file is a JSON tree (nodes, meshes, skins, animations) pointing into
binary buffers through *accessors* (typed, strided views of the bytes). `pygltflib` reads and writes
the container; the numbers are read and the skinning is computed here, with the lecture's formulas:

* every node has a local transform ``N = T R S`` (or a 4x4 ``matrix``, column-major in the file),
  its world transform is ``G_node = G_parent N`` (nodes *above* the skeleton count);
* a skin lists its joints (nodes) and their *inverse bind matrices* ``IBM_j``: the bind frame of
  joint ``j`` is ``T_j(0) = IBM_j^-1`` and the skinning transform is ``G_j(t) IBM_j`` (the
  lecture's ``T_j(t) T_j(0)^-1``);
* ``JOINTS_0`` / ``WEIGHTS_0`` (and ``_1``...) are the lecture's (bone, weight) pairs;
* an animation's samplers give node translations, rotations (quaternions ``[x, y, z, w]`` in the
  file, ``[w, x, y, z]`` here) and scales over time, with ``STEP``, ``LINEAR`` (slerp for
  rotations) or ``CUBICSPLINE`` (Hermite) interpolation.

`read_gltf` returns a `tpskin.Character`; each animation becomes a plain `tpskin.Clip` when one
holds it exactly (slerp rotations of the joints, one root translation), a `GLTFClip` otherwise (a
`tpskin.Clip` that evaluates the whole node hierarchy: STEP and CUBICSPLINE samplers, moving or
scaled joints, animated nodes above the skeleton). `write_gltf` writes a character as a ``.glb``.
glTF is +Y up, tpskin +Z up (as Blender): both functions turn the axes as Blender's importer and
exporter do (`Z_UP_FROM_Y_UP`; ``z_up=False`` keeps the file's). A scale above the skeleton (Blender's
armature object, say) is in the inverse bind matrices; it is taken off the joints, and the bind
frames stay rigid.
Bad files raise `GLTFError` (a `ValueError`) naming what is wrong and where. Conventions:
``docs/conventions.md``.

References
----------
The Khronos Group, *glTF 2.0 Specification*, https://registry.khronos.org/glTF/specs/2.0/glTF-2.0.html
(sections 3.6 accessors, 3.7 skins, 3.11 animations, appendix C interpolation).
"""

from __future__ import annotations

import base64
import json
import struct
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from urllib.parse import unquote

import numpy as np

from .animation import Clip, Keyframes
from .character import Character
from .mesh import Mesh
from .normals import vertex_normals
from .quaternions import (
    quaternion_from_matrix,
    quaternion_multiply,
    quaternion_normalize,
    quaternion_slerp,
    quaternion_to_matrix,
)
from .skeleton import Skeleton

__all__ = ["GLTFError", "GLTFClip", "read_gltf", "write_gltf"]

#: componentType -> (numpy dtype, largest value of a normalised integer or None for float)
COMPONENT_TYPES = {
    5120: (np.dtype("<i1"), 127),
    5121: (np.dtype("<u1"), 255),
    5122: (np.dtype("<i2"), 32767),
    5123: (np.dtype("<u2"), 65535),
    5125: (np.dtype("<u4"), None),
    5126: (np.dtype("<f4"), None),
}
#: accessor type -> number of components
TYPE_SIZES = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
#: How far a vertex's weights in a file may sum from 1: looser than tpskin's own
#: ``_validate.WEIGHT_SUM_TOL`` (float32 weights; normalised integers add half a unit of rounding per slot).
FILE_WEIGHT_SUM_TOL = 2e-3
#: How far an inverse bind matrix may be from rigid (float32 files) and be made exactly rigid; beyond
#: it, its stretch (a scale above the skeleton) is taken off the joints' world matrices (``_Rig``).
BIND_RIGID_TOL = 1e-4
#: The most values an accessor without bufferView (zeros) may hold: a file cannot make the
#: reader allocate gigabytes from a few bytes of JSON.
MAX_ZERO_VALUES = 10**8
#: The largest magnitude of a node's translation, scale or matrix entry, or a keyframe value:
#: products of such numbers down a hierarchy stay finite.
MAX_ABS = 1e30
GLB_MAGIC = b"glTF"
#: glTF is +Y up, tpskin (like Blender) +Z up: ``Z_UP_FROM_Y_UP @ p`` turns a file's point
#: ``(x, y, z)`` into the kit's ``(x, -z, y)``, a rotation by +90 degrees about x, as Blender's
#: importer does; its transpose turns the kit's into the file's, as Blender's exporter does.
Z_UP_FROM_Y_UP = np.array(
    [[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, -1.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]]
)
CHUNK_JSON = 0x4E4F534A
CHUNK_BIN = 0x004E4942


class GLTFError(ValueError):
    """A glTF file that cannot be read as a character: the message says what and where."""


# ----------------------------------------------------------------------------------------------
# the container: JSON tree and buffers
# ----------------------------------------------------------------------------------------------


def _parse_glb(data, where):
    """Split a ``.glb`` into its JSON text and its BIN chunk (or None), checking every length."""
    if len(data) < 12:
        raise GLTFError(f"{where}: truncated GLB header ({len(data)} bytes, expected 12)")
    magic, version, length = data[:4], *struct.unpack("<II", data[4:12])
    if magic != GLB_MAGIC:
        raise GLTFError(f"{where}: not a GLB file (magic {magic!r}, expected b'glTF')")
    if version != 2:
        raise GLTFError(f"{where}: unsupported GLB version {version}, expected 2")
    if length > len(data):
        raise GLTFError(
            f"{where}: truncated file: the GLB header says {length} bytes, the file has {len(data)}"
        )
    chunks, offset = [], 12
    while offset < length:
        if offset + 8 > length:
            raise GLTFError(f"{where}: truncated chunk header at byte {offset}")
        size, kind = struct.unpack("<II", data[offset : offset + 8])
        if offset + 8 + size > length:
            raise GLTFError(
                f"{where}: truncated chunk {len(chunks)}: it declares {size} bytes at byte "
                f"{offset + 8}, the file ends at {length}"
            )
        chunks.append((kind, data[offset + 8 : offset + 8 + size]))
        offset += 8 + size
    if not chunks or chunks[0][0] != CHUNK_JSON:
        raise GLTFError(f"{where}: the first GLB chunk must be JSON")
    binary = chunks[1][1] if len(chunks) > 1 and chunks[1][0] == CHUNK_BIN else None
    return chunks[0][1], binary


def _load(path):
    """(pygltflib.GLTF2, list of buffers as bytes) of a ``.glb`` or ``.gltf`` file."""
    import pygltflib

    path = Path(path)
    where = str(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise GLTFError(f"cannot read {where}: {exc}") from None
    binary = None
    if data[:4] == GLB_MAGIC:
        text, binary = _parse_glb(data, where)
    else:
        text = data
    try:
        tree = json.loads(bytes(text).decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise GLTFError(f"{where}: the JSON is not valid: {exc}") from None
    if not isinstance(tree, dict) or not isinstance(tree.get("asset"), dict):
        raise GLTFError(f"{where}: not a glTF file (no 'asset' object in the JSON)")
    version = str(tree["asset"].get("version", ""))
    if not version.startswith("2."):
        raise GLTFError(f"{where}: unsupported glTF version {version!r}, expected 2.x")
    try:
        with warnings.catch_warnings():
            # dataclasses_json warns when a required field is missing and set to None; the
            # checks below name the field instead
            warnings.filterwarnings("ignore", message="Missing value", category=RuntimeWarning)
            gltf = pygltflib.GLTF2.from_dict(tree, infer_missing=True)
    except Exception as exc:  # pygltflib's schema errors (marshmallow, KeyError, TypeError...)
        raise GLTFError(f"{where}: malformed glTF JSON: {type(exc).__name__}: {exc}") from None
    required = list(gltf.extensionsRequired or [])
    if required:
        raise GLTFError(f"{where}: unsupported: extensionsRequired {required}")
    buffers = []
    for i, buf in enumerate(gltf.buffers or []):
        name = f"{where}: buffers[{i}]"
        if buf.uri is None:
            if i != 0 or binary is None:
                raise GLTFError(f"{name} has no uri and there is no GLB binary chunk")
            blob = binary
        elif buf.uri.startswith("data:"):
            head, _, payload = buf.uri.partition(",")
            if not head.endswith(";base64"):
                raise GLTFError(f"{name}: unsupported data URI (only base64 is)")
            try:
                blob = base64.b64decode(payload, validate=True)
            except ValueError as exc:
                raise GLTFError(f"{name}: bad base64 data URI: {exc}") from None
        else:
            try:
                blob = (path.parent / unquote(buf.uri)).read_bytes()
            except OSError as exc:
                raise GLTFError(f"{name}: cannot read {buf.uri!r}: {exc}") from None
        if buf.byteLength is None or len(blob) < buf.byteLength:
            raise GLTFError(
                f"{name} is truncated: byteLength {buf.byteLength}, got {len(blob)} bytes"
            )
        buffers.append(bytes(blob))
    return gltf, buffers


def _is_int(value):
    return isinstance(value, int) and not isinstance(value, bool)


def _int_field(value, name, where, default=0):
    """A non-negative integer field of the JSON (``default`` when absent)."""
    if value is None:
        return default
    if not _is_int(value) or value < 0:
        raise GLTFError(f"{where}: {name} must be a non-negative integer, got {value!r}")
    return value


def _item(items, index, kind, where):
    if not _is_int(index) or not 0 <= index < len(items or []):
        raise GLTFError(f"{where}: {kind} index {index!r} out of range ({len(items or [])} {kind})")
    return items[index]


def _read_accessor(gltf, buffers, index, where="accessor"):
    """The values of accessor ``index``, shape (count, n_components), float64 when normalised.

    Integer accessors keep their integer type (as int64); a normalised integer ``c`` becomes
    ``c / max`` (``max(c / max, -1)`` when signed), MAT4 accessors (column-major) come back as
    ``(count, 4, 4)`` matrices acting on columns.

    Raises
    ------
    GLTFError
        For a sparse accessor (unsupported), a bufferView or accessor beyond its buffer, a stride
        shorter than one element, an unknown type.
    """
    where = f"{where} (accessors[{index}])"
    acc = _item(gltf.accessors, index, "accessors", where)
    if acc.sparse is not None:
        raise GLTFError(f"{where}: unsupported: sparse accessors")
    known = _is_int(acc.componentType) and isinstance(acc.type, str)
    if not known or acc.componentType not in COMPONENT_TYPES or acc.type not in TYPE_SIZES:
        raise GLTFError(f"{where}: unknown componentType {acc.componentType} or type {acc.type!r}")
    dtype, norm_max = COMPONENT_TYPES[acc.componentType]
    n_comp = TYPE_SIZES[acc.type]
    if acc.type in ("MAT2", "MAT3") and dtype.itemsize < 4:
        raise GLTFError(f"{where}: unsupported: {acc.type} of {dtype.itemsize}-byte components")
    count = _int_field(acc.count, "count", where, default=None)
    if count is None:
        raise GLTFError(f"{where}: count is missing")
    if acc.bufferView is None:  # all zeros (the spec's accessor without bufferView)
        if count * n_comp > MAX_ZERO_VALUES:
            raise GLTFError(
                f"{where}: {count} elements without a bufferView: more than {MAX_ZERO_VALUES} "
                "zeros is not a mesh"
            )
        out = np.zeros((count, n_comp), dtype=dtype)
    else:
        view = _item(gltf.bufferViews, acc.bufferView, "bufferViews", where)
        buf = _item(buffers, view.buffer, "buffers", f"{where}, bufferViews[{acc.bufferView}]")
        here = f"{where}, bufferViews[{acc.bufferView}]"
        view_start = _int_field(view.byteOffset, "byteOffset", here)
        view_len = _int_field(view.byteLength, "byteLength", here)
        if view_start + view_len > len(buf):
            raise GLTFError(
                f"{where}: bufferViews[{acc.bufferView}] spans bytes [{view_start}, "
                f"{view_start + view_len}) beyond its buffer of {len(buf)} bytes (truncated?)"
            )
        size = dtype.itemsize * n_comp
        stride = _int_field(view.byteStride, "byteStride", here) or size
        if stride < size:
            raise GLTFError(f"{where}: byteStride {stride} is shorter than one element ({size})")
        start = _int_field(acc.byteOffset, "byteOffset", where)
        end = start + (stride * (count - 1) + size if count else 0)
        if end > view_len:
            raise GLTFError(
                f"{where}: out of range: {count} elements of {size} bytes, stride {stride}, from "
                f"byte {start} need {end} bytes, bufferViews[{acc.bufferView}] has {view_len}"
            )
        out = np.ndarray(
            (count, n_comp),
            dtype=dtype,
            buffer=buf,
            offset=view_start + start,
            strides=(stride, dtype.itemsize),
        ).copy()
    if acc.normalized and norm_max is not None:
        out = np.maximum(out.astype(np.float64) / norm_max, -1.0)
    elif dtype.kind == "f":
        out = out.astype(np.float64)
        if not np.all(np.isfinite(out)):
            raise GLTFError(f"{where}: holds non-finite values")
    else:
        out = out.astype(np.int64)
    if acc.type == "MAT4":
        out = out.reshape(count, 4, 4).transpose(0, 2, 1)  # column-major in the file
    return out


# ----------------------------------------------------------------------------------------------
# nodes
# ----------------------------------------------------------------------------------------------


def _trs_matrices(translations, rotations, scales):
    """``T R S`` for (n, 3) translations, (n, 4) ``[w, x, y, z]`` rotations, (n, 3) scales."""
    m = np.zeros((len(translations), 4, 4))
    m[:, :3, :3] = quaternion_to_matrix(rotations) * scales[:, None, :]
    m[:, :3, 3] = translations
    m[:, 3, 3] = 1.0
    return m


def _xyzw_to_wxyz(q):
    return np.asarray(q, dtype=np.float64)[..., [3, 0, 1, 2]]


def _wxyz_to_xyzw(q):
    return np.asarray(q, dtype=np.float64)[..., [1, 2, 3, 0]]


@dataclass(frozen=True, eq=False)
class _Rig:
    """The node hierarchy at rest and how the skeleton's bones sit in it (internal)."""

    parents: np.ndarray  # (n_nodes,), -1 for a scene root
    order: np.ndarray  # nodes, parents first
    translations: np.ndarray  # (n_nodes, 3) rest TRS
    rotations: np.ndarray  # (n_nodes, 4) [w, x, y, z]
    scales: np.ndarray  # (n_nodes, 3)
    matrices: dict  # node -> (4, 4) for nodes given by a matrix
    bone_names: tuple
    bone_nodes: np.ndarray  # (n_bones,) node of each bone, skeleton order
    bone_parents: np.ndarray  # (n_bones,) the parent bone, -1 for a root bone (skeleton.parents)
    inverse_local_frames: np.ndarray  # (n_bones, 4, 4) L_i^-1
    unstretch: np.ndarray  # (n_bones, 4, 4) P_i^-1: the bind matrix's stretch, taken off the joint
    axes: np.ndarray  # (4, 4) from the file's world to tpskin's (`Z_UP_FROM_Y_UP` or the identity)

    def world(self, translations, rotations, scales):
        """World matrices ``G`` of every node, shape (n_nodes, 4, 4)."""
        local = _trs_matrices(translations, quaternion_normalize(rotations), scales)
        for node, m in self.matrices.items():
            local[node] = m
        world = local.copy()
        for node in self.order:
            p = self.parents[node]
            if p >= 0:
                world[node] = world[p] @ local[node]
        return self.axes @ world

    def local_transforms(self, world):
        """The bones' local transforms ``L_i^-1 G'_parent^-1 G'_i`` for `tpskin.forward_kinematics`.

        ``G'_i = G_i P_i^-1`` is the joint's world matrix without the stretch ``P_i`` of its bind
        matrix (a scale on a node above the skeleton, say), so that ``G'_i B'_i^-1 = G_i IBM_i``
        with the rigid bind frame ``B'_i = IBM_i^-1 P_i^-1`` of the skeleton.
        """
        g = world[self.bone_nodes] @ self.unstretch
        has_parent = (self.bone_parents >= 0)[:, None, None]
        p = np.maximum(self.bone_parents, 0)
        parent = np.where(has_parent, world[self.bone_nodes[p]] @ self.unstretch[p], np.eye(4))
        return self.inverse_local_frames @ np.linalg.solve(parent, g)


@dataclass(frozen=True, eq=False)
class _Channel:
    """One animation channel: a node's translation, rotation or scale over time (internal)."""

    node: int
    path: str  # "translation", "rotation" or "scale"
    interpolation: str  # "STEP", "LINEAR" or "CUBICSPLINE"
    times: np.ndarray  # (n_keys,)
    values: np.ndarray  # (n_keys, c); rotations [w, x, y, z]
    in_tangents: np.ndarray | None = None  # CUBICSPLINE: (n_keys, c)
    out_tangents: np.ndarray | None = None

    def __call__(self, t):
        """The channel's value at time ``t`` (held constant outside its keys), shape (c,)."""
        times, values = self.times, self.values
        if t <= times[0] or len(times) == 1:
            return values[0]
        if t >= times[-1]:
            return values[-1]
        k = int(np.searchsorted(times, t, side="right")) - 1
        if self.interpolation == "STEP":
            return values[k]
        dt = times[k + 1] - times[k]
        s = (t - times[k]) / dt
        if self.interpolation == "LINEAR":
            if self.path == "rotation":
                return quaternion_slerp(values[k], values[k + 1], s)
            return (1.0 - s) * values[k] + s * values[k + 1]
        # CUBICSPLINE: Hermite with tangents scaled by the key interval (spec appendix C)
        s2, s3 = s * s, s * s * s
        out = (
            (2 * s3 - 3 * s2 + 1) * values[k]
            + dt * (s3 - 2 * s2 + s) * self.out_tangents[k]
            + (-2 * s3 + 3 * s2) * values[k + 1]
            + dt * (s3 - s2) * self.in_tangents[k + 1]
        )
        if self.path == "rotation":
            out = quaternion_normalize(out)
        return out


@dataclass(frozen=True, eq=False)
class GLTFClip(Clip):
    """A glTF animation as a `tpskin.Clip`: it samples every node and runs the node hierarchy.

    `tpskin.Clip` holds slerp rotations of the bones and one root translation; a glTF animation
    may also move non-root joints, scale them, animate nodes above the skeleton, and use ``STEP``
    or ``CUBICSPLINE`` interpolation. A `GLTFClip` keeps the file's channels and, at time ``t``,
    computes every node's world matrix ``G(t)``, then each bone's local transform ``X_i(t) =
    L_i^-1 G_parent(t)^-1 G_i(t)`` (``L_i`` the bone's bind frame in its parent's,
    `tpskin.Skeleton.local_frames`) so that `tpskin.forward_kinematics` gives back ``G_i(t)``.

    `local_rotations` returns these as ``(n_bones, 4, 4)`` matrices (a rotation when the joint only
    rotates; a translation and a scale when the file moves or scales it), which
    `tpskin.Character.pose` passes to `tpskin.Skeleton.skinning_transforms` unchanged;
    `quaternions` gives their rotation parts only. `root_translation` is zero (it is inside
    ``X_root``). Built by `read_gltf`; `to_dict` is not available (the channels are not plain
    slerp keys).
    """

    rig: _Rig = field(default=None, kw_only=True, repr=False)
    channels: tuple = field(default=(), kw_only=True, repr=False)

    def __post_init__(self):
        super().__post_init__()
        if not isinstance(self.rig, _Rig):
            raise ValueError("a GLTFClip is built by tpskin.read_gltf (it needs the file's rig)")

    def _check_names(self, bone_names):
        names = tuple(str(n) for n in bone_names)
        if names != self.rig.bone_names:
            raise ValueError(
                f"clip {self.name!r} was read for the bones {list(self.rig.bone_names)}, got "
                f"{list(names)}"
            )

    def world_matrices(self, t) -> np.ndarray:
        """Every node's world matrix at time ``t`` (clip time, see `time`), shape (n_nodes, 4, 4)."""
        local = self.time(t)
        rig = self.rig
        tr, rot, sc = rig.translations.copy(), rig.rotations.copy(), rig.scales.copy()
        target = {"translation": tr, "rotation": rot, "scale": sc}
        for ch in self.channels:
            target[ch.path][ch.node] = ch(local)
        return rig.world(tr, rot, sc)

    def local_rotations(self, t, bone_names) -> np.ndarray:
        """The bones' local transforms ``X_i(t)``, shape (n_bones, 4, 4) (see the class notes).

        Raises
        ------
        ValueError
            For other bone names than the file's, or a pose whose numbers overflow or whose
            matrices are singular (a node scaled to 0).
        """
        self._check_names(bone_names)
        try:
            with np.errstate(over="raise", invalid="raise", divide="raise"):
                out = self.rig.local_transforms(self.world_matrices(t))
        except FloatingPointError as exc:
            raise ValueError(f"clip {self.name!r} at t = {t}: the pose overflows: {exc}") from None
        return out

    def local_transforms(self, t, skeleton) -> np.ndarray:
        """The bones' local transforms ``X_i(t)``, shape (n_bones, 4, 4), root motion included: what
        `tpskin.Clip.local_transforms` gives for a plain clip (here the same as `local_rotations`).

        Parameters
        ----------
        t : float
        skeleton : Skeleton
            The character's skeleton (its bone names must be the file's).
        """
        return self.local_rotations(t, skeleton.names)

    def quaternions(self, t, bone_names) -> np.ndarray:
        """The rotation parts of `local_rotations` (polar decomposition), shape (n_bones, 4)."""
        m = self.local_rotations(t, bone_names)[:, :3, :3]
        u, _, vt = np.linalg.svd(m)
        return quaternion_from_matrix(u @ vt)

    def root_translation(self, t) -> np.ndarray:
        """Zeros, shape (3,): the root's motion is part of its local transform."""
        self.time(t)
        return np.zeros(3)

    def to_dict(self) -> dict:
        raise ValueError(
            f"clip {self.name!r} is a glTF animation (tpskin.GLTFClip): it has no plain-data form; "
            "write it with tpskin.write_gltf"
        )


# ----------------------------------------------------------------------------------------------
# reading
# ----------------------------------------------------------------------------------------------


def _check_size(values, where):
    """Refuse numbers beyond `MAX_ABS`, which would overflow once composed down the hierarchy."""
    big = np.abs(values) > MAX_ABS
    if np.any(big):
        raise GLTFError(
            f"{where}: holds {float(np.abs(values).max()):g}, beyond the {MAX_ABS:g} a transform "
            "may hold"
        )


def _node_hierarchy(gltf, where):
    nodes = gltf.nodes or []
    n = len(nodes)
    parents = np.full(n, -1, dtype=np.int64)
    for i, node in enumerate(nodes):
        for c in node.children or []:
            _item(nodes, c, "nodes", f"{where}: nodes[{i}].children")
            if parents[c] >= 0:
                raise GLTFError(f"{where}: nodes[{c}] has two parents, {parents[c]} and {i}")
            parents[c] = i
    order, state = [], np.zeros(n, dtype=np.int8)  # 0 new, 1 visiting, 2 done
    for start in range(n):
        chain = []
        node = start
        while node >= 0 and state[node] == 0:
            state[node] = 1
            chain.append(node)
            node = parents[node]
        if node >= 0 and state[node] == 1:
            raise GLTFError(f"{where}: the node hierarchy has a cycle through nodes[{node}]")
        for c in reversed(chain):
            state[c] = 2
            order.append(c)
    translations, rotations, scales = np.zeros((n, 3)), np.zeros((n, 4)), np.ones((n, 3))
    rotations[:, 0] = 1.0
    matrices = {}
    for i, node in enumerate(nodes):
        here = f"{where}: nodes[{i}]"
        try:
            if node.matrix is not None:
                m = np.array(node.matrix, dtype=np.float64).reshape(4, 4).T
                if not np.allclose(m[3], [0, 0, 0, 1]) or not np.all(np.isfinite(m)):
                    raise GLTFError(f"{here}: matrix is not an affine transform: {node.matrix}")
                matrices[i] = m
            if node.translation is not None:
                translations[i] = np.array(node.translation, dtype=np.float64).reshape(3)
            if node.rotation is not None:
                q = _xyzw_to_wxyz(np.array(node.rotation, dtype=np.float64).reshape(4))
                if not np.linalg.norm(q) > 1e-12:
                    raise GLTFError(f"{here}: rotation {node.rotation} is not a unit quaternion")
                rotations[i] = q / np.linalg.norm(q)
            if node.scale is not None:
                scales[i] = np.array(node.scale, dtype=np.float64).reshape(3)
        except (TypeError, ValueError) as exc:
            if isinstance(exc, GLTFError):
                raise
            raise GLTFError(f"{here}: bad transform: {exc}") from None
    for label, values in (("translation", translations), ("scale", scales)):
        _check_size(values, f"{where}: nodes' {label}s")
    for i, m in matrices.items():
        _check_size(m, f"{where}: nodes[{i}].matrix")
    return parents, np.array(order, dtype=np.int64), translations, rotations, scales, matrices


def _names(items, prefix):
    names, seen = [], set()
    for i, item in enumerate(items):
        name = str(item.name) if getattr(item, "name", None) else f"{prefix}{i}"
        if name in seen:
            name = f"{name}.{i}"
        seen.add(name)
        names.append(name)
    return names


def _skinned_node(gltf, where):
    found = [i for i, n in enumerate(gltf.nodes or []) if n.mesh is not None and n.skin is not None]
    if not found:
        raise GLTFError(f"{where}: missing skin: no node has both a mesh and a skin")
    if len(found) > 1:
        raise GLTFError(f"{where}: unsupported: several skinned mesh nodes {found}")
    return found[0]


def _read_primitives(gltf, buffers, mesh_index, n_joints, where):
    mesh = _item(gltf.meshes, mesh_index, "meshes", where)
    vertices, faces, normals, joint_rows, weight_rows = [], [], [], [], []
    offset = 0
    for k, prim in enumerate(mesh.primitives or []):
        here = f"{where}: meshes[{mesh_index}].primitives[{k}]"
        if prim.targets:
            raise GLTFError(f"{here}: unsupported: morph targets ({len(prim.targets)})")
        if prim.extensions:
            raise GLTFError(f"{here}: unsupported: extensions {sorted(prim.extensions)}")
        if prim.mode not in (None, 4):
            raise GLTFError(f"{here}: unsupported: primitive mode {prim.mode} (only triangles, 4)")
        raw = prim.attributes if isinstance(prim.attributes, dict) else vars(prim.attributes)
        attrs = {key: val for key, val in raw.items() if val is not None}
        if "POSITION" not in attrs:
            raise GLTFError(f"{here}: no POSITION attribute")
        pos = _read_accessor(gltf, buffers, attrs["POSITION"], f"{here} POSITION")
        if pos.shape[1] != 3 or pos.dtype != np.float64:
            raise GLTFError(f"{here}: POSITION must be float VEC3")
        n = len(pos)
        if prim.indices is None:
            idx = np.arange(n, dtype=np.int64)
        else:
            idx = _read_accessor(gltf, buffers, prim.indices, f"{here} indices").ravel()
            if idx.dtype != np.int64:
                raise GLTFError(f"{here}: indices must be unsigned integers")
        if len(idx) % 3:
            raise GLTFError(f"{here}: {len(idx)} indices is not a multiple of 3 (triangles)")
        if len(idx) and (idx.min() < 0 or idx.max() >= n):
            raise GLTFError(f"{here}: index {int(idx.max())} out of range ({n} vertices)")
        if "NORMAL" in attrs:
            normal = _read_accessor(gltf, buffers, attrs["NORMAL"], f"{here} NORMAL")
            if normal.shape != (n, 3) or normal.dtype != np.float64:
                raise GLTFError(f"{here}: NORMAL must be float VEC3 with {n} elements")
            normals.append(normal)
        sets = sorted(int(key[7:]) for key in attrs if key.startswith("JOINTS_"))
        if not sets:
            raise GLTFError(f"{here}: missing skin attributes: no JOINTS_0 / WEIGHTS_0")
        js, ws = [], []
        for s in sets:
            if f"WEIGHTS_{s}" not in attrs:
                raise GLTFError(f"{here}: JOINTS_{s} without WEIGHTS_{s}")
            j_acc = _item(gltf.accessors, attrs[f"JOINTS_{s}"], "accessors", f"{here} JOINTS_{s}")
            w_acc = _item(gltf.accessors, attrs[f"WEIGHTS_{s}"], "accessors", f"{here} WEIGHTS_{s}")
            if j_acc.componentType not in (5121, 5123):
                raise GLTFError(
                    f"{here}: JOINTS_{s} must be unsigned byte or short, got componentType "
                    f"{j_acc.componentType}"
                )
            if not (
                w_acc.componentType == 5126
                or (w_acc.componentType in (5121, 5123) and w_acc.normalized)
            ):
                raise GLTFError(
                    f"{here}: WEIGHTS_{s} must be float or normalised unsigned byte/short, got "
                    f"componentType {w_acc.componentType} (normalized={w_acc.normalized})"
                )
            j = _read_accessor(gltf, buffers, attrs[f"JOINTS_{s}"], f"{here} JOINTS_{s}")
            w = _read_accessor(gltf, buffers, attrs[f"WEIGHTS_{s}"], f"{here} WEIGHTS_{s}")
            if j.shape != (n, 4) or w.shape != (n, 4):
                raise GLTFError(
                    f"{here}: JOINTS_{s} and WEIGHTS_{s} must be VEC4 with {n} elements, got "
                    f"{j.shape} and {w.shape}"
                )
            js.append(j)
            ws.append(w)
        j, w = np.concatenate(js, axis=1), np.concatenate(ws, axis=1)
        bad = np.argwhere(j >= n_joints)
        if len(bad):
            v, slot = (int(x) for x in bad[0])
            raise GLTFError(
                f"{here}: joint index {int(j[v, slot])} beyond the skin's {n_joints} joints "
                f"(vertex {v}, JOINTS_{slot // 4}[{slot % 4}])"
            )
        used = np.where(w > 0, j, -1 - np.arange(j.shape[1]))  # unused slots never collide
        ordered = np.sort(used, axis=1)
        twice = np.argwhere(ordered[:, 1:] == ordered[:, :-1])
        if len(twice):
            v = int(twice[0, 0])
            raise GLTFError(
                f"{here}: joint {int(ordered[v, twice[0, 1]])} has two non-zero weights at "
                f"vertex {v} (the spec forbids a joint twice in one vertex)"
            )
        if np.any(w < 0):
            v, slot = (int(x) for x in np.argwhere(w < 0)[0])
            raise GLTFError(f"{here}: negative weight {w[v, slot]} at vertex {v}")
        sums = w.sum(axis=1)
        bad = np.flatnonzero(np.abs(sums - 1.0) > FILE_WEIGHT_SUM_TOL)
        if len(bad):
            v = int(bad[0])
            raise GLTFError(
                f"{here}: weights of vertex {v} sum to {sums[v]:.6g}, expected 1 (tolerance "
                f"{FILE_WEIGHT_SUM_TOL}; {len(bad)} vertices off)"
            )
        vertices.append(pos)
        faces.append(idx.reshape(-1, 3) + offset)
        joint_rows.append(j)
        weight_rows.append(w / sums[:, None])
        offset += n
    if not vertices:
        raise GLTFError(f"{where}: meshes[{mesh_index}] has no primitives")
    width = max(j.shape[1] for j in joint_rows)

    def padded(rows, dtype):
        return np.concatenate(
            [np.pad(r, ((0, 0), (0, width - r.shape[1]))).astype(dtype) for r in rows]
        )

    extras = {}
    if len(normals) == len(vertices):
        extras["normals"] = np.concatenate(normals)
    return (
        np.concatenate(vertices),
        np.concatenate(faces),
        (padded(joint_rows, np.int64), padded(weight_rows, np.float64)),
        extras,
    )


def _tails(bind, parents, scale):
    """Each bone's end: its first child's joint, else along its frame's y axis (Blender's bones)."""
    heads = bind[:, :3, 3]
    tails = np.zeros_like(heads)
    for i in range(len(heads)):
        for c in np.flatnonzero(parents == i):
            if np.linalg.norm(heads[c] - heads[i]) > 1e-9 * scale:
                tails[i] = heads[c]
                break
        else:
            p = parents[i]
            length = np.linalg.norm(heads[i] - heads[p]) if p >= 0 else 0.0
            if not length > 1e-9 * scale:
                length = 0.1 * scale
            tails[i] = heads[i] + length * bind[i, :3, 1]
    return tails


def _read_channels(gltf, buffers, a, anim, nodes_count, where):
    channels = []
    here_anim = f"{where}: animations[{a}]"
    for c, ch in enumerate(anim.channels or []):
        here = f"{here_anim}.channels[{c}]"
        target = ch.target
        if target is None or target.node is None:
            raise GLTFError(f"{here}: unsupported: a channel without a target node")
        if target.path == "weights":
            raise GLTFError(f"{here}: unsupported: morph target weights animation")
        if target.path not in ("translation", "rotation", "scale"):
            raise GLTFError(f"{here}: unsupported: target path {target.path!r}")
        if not 0 <= target.node < nodes_count:
            raise GLTFError(f"{here}: target node {target.node} out of range ({nodes_count})")
        if gltf.nodes[target.node].matrix is not None:
            raise GLTFError(f"{here}: animates nodes[{target.node}], which has a matrix")
        sampler = _item(anim.samplers, ch.sampler, "samplers", here)
        interp = sampler.interpolation or "LINEAR"
        if interp not in ("STEP", "LINEAR", "CUBICSPLINE"):
            raise GLTFError(f"{here}: unsupported: interpolation {interp!r}")
        times = _read_accessor(gltf, buffers, sampler.input, f"{here} sampler input").ravel()
        if times.dtype != np.float64 or len(times) == 0:
            raise GLTFError(f"{here}: sampler input must be non-empty float times")
        if np.any(np.diff(times) <= 0):
            raise GLTFError(f"{here}: sampler input times must increase strictly")
        if times[0] < 0:
            raise GLTFError(f"{here}: negative key time {times[0]}")
        out = _read_accessor(gltf, buffers, sampler.output, f"{here} sampler output")
        width = 4 if target.path == "rotation" else 3
        per_key = 3 if interp == "CUBICSPLINE" else 1
        if out.shape != (per_key * len(times), width):
            raise GLTFError(
                f"{here}: sampler output must have {per_key * len(times)} elements of {width} "
                f"components ({interp}, {len(times)} keys), got {out.shape}"
            )
        out = out.astype(np.float64)
        _check_size(out, f"{here} sampler output")
        if target.path == "rotation":
            out = _xyzw_to_wxyz(out)
        if per_key == 3:
            a_in, values, b_out = out[0::3], out[1::3], out[2::3]
        else:
            a_in = b_out = None
            values = out
        if target.path == "rotation":
            if np.any(np.linalg.norm(values, axis=1) < 1e-12):
                raise GLTFError(f"{here}: a rotation key is a zero quaternion")
            values = quaternion_normalize(values)
        if any(c.node == target.node and c.path == target.path for c in channels):
            raise GLTFError(
                f"{here}: a second channel for the {target.path} of nodes[{target.node}]"
            )
        channels.append(_Channel(target.node, target.path, interp, times, values, a_in, b_out))
    return tuple(channels)


def _is_rotation(m, tol):
    return np.abs(m.T @ m - np.eye(3)).max() <= tol and np.linalg.det(m) > 0


def _snapped(times, duration):
    """Key times with a last key within float32 rounding of ``duration`` put at ``duration``
    (`write_gltf` rounds times down to float32; a looping `tpskin.Clip` needs a key there)."""
    times = times.copy()
    if abs(times[-1] - duration) <= 1e-6 * max(1.0, duration) and (
        len(times) == 1 or times[-2] < duration
    ):
        times[-1] = duration
    return times


def _plain_clip(clip, skeleton, scale, tol=1e-6):
    """``clip`` as a plain `tpskin.Clip` when one represents it exactly, else None.

    Exact when every channel moves a joint; rotations are LINEAR (slerp of the node's quaternion,
    which is slerp of ``M_i q(t)`` for the constant rotation ``M_i``); translations and scales hold
    their rest value, except a LINEAR or STEP translation of the only root bone (the clip's root
    translation, affine in the node's); and every bone's local transform at rest is a rotation.
    """
    rig = clip.rig
    bone_of_node = {int(n): i for i, n in enumerate(rig.bone_nodes)}
    roots = np.flatnonzero(skeleton.parents < 0)
    rest_world = rig.world(rig.translations, rig.rotations, rig.scales)
    rest_local = rig.local_transforms(rest_world)
    rotating, moving = {}, None
    for ch in clip.channels:
        bone = bone_of_node.get(ch.node)
        if bone is None:
            return None
        if ch.path == "rotation":
            if ch.interpolation != "LINEAR" or bone in rotating:
                return None
            rotating[bone] = ch
            continue
        rest = rig.translations[ch.node] if ch.path == "translation" else rig.scales[ch.node]
        size = scale if ch.path == "translation" else 1.0
        tangents = [t for t in (ch.in_tangents, ch.out_tangents) if t is not None]
        if np.abs(ch.values - rest).max() <= tol * size and all(
            np.abs(t).max() <= tol * size for t in tangents
        ):
            continue  # a channel that holds the rest value (Blender samples every joint)
        root_moves = ch.path == "translation" and len(roots) == 1 and bone == roots[0]
        if not root_moves or ch.interpolation == "CUBICSPLINE" or moving is not None:
            return None
        moving = ch
    for i in range(skeleton.n_bones):
        m = rest_local[i]
        if not _is_rotation(m[:3, :3], tol):
            return None
        if (moving is None or i != roots[0]) and np.abs(m[:3, 3]).max() > tol * scale:
            return None
        if i in rotating and np.abs(rig.scales[rig.bone_nodes[i]] - 1.0).max() > tol:
            return None
    rotations = {}
    for i in range(skeleton.n_bones):
        node_q = rig.rotations[rig.bone_nodes[i]]
        fixed = quaternion_from_matrix(rest_local[i][:3, :3] @ quaternion_to_matrix(node_q).T)
        if i in rotating:
            ch = rotating[i]
            rotations[skeleton.names[i]] = Keyframes(
                _snapped(ch.times, clip.duration),
                quaternion_multiply(fixed, ch.values),
                kind="slerp",
            )
        elif np.abs(rest_local[i][:3, :3] - np.eye(3)).max() > tol:  # a constant rotation
            q = quaternion_from_matrix(rest_local[i][:3, :3])
            rotations[skeleton.names[i]] = Keyframes([0.0, clip.duration], [q, q], kind="slerp")
    translation = None
    if moving is not None:
        r = int(roots[0])
        parent = rig.parents[rig.bone_nodes[r]]
        above = rest_world[parent] if parent >= 0 else rig.axes
        d = moving.values @ above[:3, :3].T + above[:3, 3] - skeleton.local_frames[r][:3, 3]
        kind = "step" if moving.interpolation == "STEP" else "linear"
        translation = Keyframes(_snapped(moving.times, clip.duration), d, kind=kind)
    return Clip(clip.name, clip.duration, rotations, translation, loop=clip.loop)


def read_gltf(path, *, gltf_clips=False, z_up=True) -> Character:
    """Read a skinned, animated glTF 2.0 file (``.glb``, or ``.gltf`` with its buffers).

    Parameters
    ----------
    path : str or Path
        A ``.glb``, or a ``.gltf`` whose buffers are files beside it or ``data:`` URIs.
    gltf_clips : bool, keyword-only
        ``True``: every animation becomes a `GLTFClip`. ``False`` (default): a plain
        `tpskin.Clip` where one represents the animation exactly (LINEAR rotations of joints, a
        LINEAR or STEP translation of the single root bone, other translations and scales held at
        their rest values, a bind pose equal to the nodes' rest pose up to rotations), a
        `GLTFClip` otherwise.
    z_up : bool, keyword-only
        ``True`` (default): the file's +Y up becomes tpskin's +Z up, ``(x, y, z) -> (x, -z, y)``
        (`Z_UP_FROM_Y_UP`, what Blender's importer does), so that a character stands in the kit's
        views. ``False``: the file's own axes.

    Returns
    -------
    Character
        ``mesh``: every primitive of the skinned mesh, concatenated in the file's order (faces
        offset; ``mesh.extras["normals"]`` when every primitive has normals), in the bind pose
        (skinned vertices are in the skeleton's space; the mesh node's own transform does not apply,
        as the spec says). ``skeleton``: the skin's joints, reordered parents first when needed,
        named after their nodes, with bind frames ``IBM_j^-1`` (identity without inverse bind
        matrices); a bone's parent is its nearest ancestor node that is a joint. ``weights``: the
        ``JOINTS_n`` / ``WEIGHTS_n`` sets side by side, normalised to sum to 1. ``clips``: one
        clip per animation (see ``gltf_clips``; named after it, ``animation<i>`` otherwise), clamped, lasting
        until its last key (1 s for a single-key pose), or as the file's
        ``extras["tpskin"]`` says (`write_gltf`).

    Raises
    ------
    GLTFError
        A truncated file or buffer, an accessor beyond its bufferView, a joint index beyond the
        skin, a joint twice in one vertex, negative weights or weights that do not sum to 1
        (tolerance `FILE_WEIGHT_SUM_TOL`), no skinned mesh (or several), a singular or non-rigid
        inverse bind matrix, a node hierarchy with a cycle, two channels for one target, key
        times that do not increase, values of the wrong kind in the JSON, and unsupported
        features (``extensionsRequired`` such as ``KHR_draco_mesh_compression`` or
        ``KHR_mesh_quantization``, sparse accessors, morph targets, any primitive extension,
        non-triangle primitives, morph weight animation, ``STEP``/``LINEAR``/``CUBICSPLINE``
        being the only interpolations), each naming where (accessor, primitive, animation and
        channel indices).

    Notes
    -----
    Posing the result at time ``t`` computes, for every node, ``G(t) = G_parent(t) T(t) R(t) S(t)``
    with the channels' values at ``t``, and skins with ``G_j(t) IBM_j`` (LBS: ``x' = sum_j w_j
    G_j(t) IBM_j x``). Only the skinned mesh is read; other meshes of the scene are not part of the
    character. Every scene's nodes are used (the hierarchy does not depend on the scene).
    """
    where = str(path)
    try:
        with np.errstate(over="raise", invalid="raise", divide="raise"):
            return _read(path, where, gltf_clips, Z_UP_FROM_Y_UP if z_up else np.eye(4))
    except GLTFError:
        raise
    except ValueError as exc:  # tpskin's own checks (a zero-length bone...): say which file
        raise GLTFError(f"{where}: {exc}") from exc
    except (
        TypeError,
        AttributeError,
        KeyError,
        IndexError,
        OverflowError,
        FloatingPointError,
    ) as exc:
        # the JSON held a value of the wrong kind somewhere the checks above do not look
        raise GLTFError(f"{where}: malformed glTF: {type(exc).__name__}: {exc}") from exc


def _read(path, where, gltf_clips, axes):
    gltf, buffers = _load(path)
    mesh_node = _skinned_node(gltf, where)
    skin_index = gltf.nodes[mesh_node].skin
    skin = _item(gltf.skins, skin_index, "skins", f"{where}: nodes[{mesh_node}].skin")
    here = f"{where}: skins[{skin_index}]"
    joints = list(skin.joints or [])
    if not joints:
        raise GLTFError(f"{here} has no joints")
    parents_n, order, tr, rot, sc, matrices = _node_hierarchy(gltf, where)
    n_nodes = len(parents_n)
    for j in joints:
        if not _is_int(j) or not 0 <= j < n_nodes:
            raise GLTFError(f"{here}: joint node {j!r} out of range ({n_nodes} nodes)")
    if len(set(joints)) != len(joints):
        raise GLTFError(f"{here}: a node is listed twice among the joints {joints}")
    if skin.inverseBindMatrices is None:
        ibm = np.tile(np.eye(4), (len(joints), 1, 1))
    else:
        ibm = _read_accessor(gltf, buffers, skin.inverseBindMatrices, f"{here} inverseBindMatrices")
        if ibm.shape != (len(joints), 4, 4):
            raise GLTFError(
                f"{here}: inverseBindMatrices must be {len(joints)} MAT4, got shape {ibm.shape}"
            )
    # the skeleton: each joint's parent is its nearest joint ancestor; parents first
    slot = {node: i for i, node in enumerate(joints)}
    depth_of = {node: d for d, node in enumerate(order)}
    joint_parent = []
    for node in joints:
        p = parents_n[node]
        while p >= 0 and p not in slot:
            p = parents_n[p]
        joint_parent.append(int(p))
    perm = sorted(range(len(joints)), key=lambda i: depth_of[joints[i]])  # parents before children
    new_of_old = np.empty(len(joints), dtype=np.int64)
    new_of_old[perm] = np.arange(len(joints))
    bone_nodes = np.array([joints[i] for i in perm], dtype=np.int64)
    bone_parent_nodes = np.array([joint_parent[i] for i in perm], dtype=np.int64)
    parents = np.array(
        [-1 if p < 0 else int(new_of_old[slot[p]]) for p in bone_parent_nodes], dtype=np.int64
    )
    try:
        bind = axes @ np.linalg.inv(ibm[perm])  # the bind frames in tpskin's axes
    except np.linalg.LinAlgError:
        raise GLTFError(f"{here}: an inverse bind matrix is singular") from None
    # B = IBM^-1 = [M | t]: M = R P (polar decomposition), R the bone's frame, P its stretch (a scale
    # on a node above the skeleton, e.g. Blender's armature object); the skeleton keeps [R | t]
    u, s, vt = np.linalg.svd(bind[:, :3, :3])
    if np.any(np.linalg.det(bind[:, :3, :3]) <= 0) or np.any(s <= 1e-12 * max(1.0, s.max())):
        i = int(np.argmin(np.linalg.det(bind[:, :3, :3])))
        raise GLTFError(
            f"{here}: unsupported: the bind matrix of joint {perm[i]} (node {bone_nodes[i]}) "
            f"mirrors or flattens space (determinant {np.linalg.det(bind[i, :3, :3]):.3g})"
        )
    unstretch = np.tile(np.eye(4), (len(joints), 1, 1))
    unstretch[:, :3, :3] = np.einsum("bji,bj,bjk->bik", vt, 1.0 / s, vt)  # P^-1 = V S^-1 V^T
    unstretch[np.abs(s - 1.0).max(axis=1) <= BIND_RIGID_TOL, :3, :3] = np.eye(3)
    bind = bind @ unstretch
    bind[:, :3, :3] = u @ vt
    bind[:, 3] = [0, 0, 0, 1]
    node_names = _names(gltf.nodes, "node")
    names = tuple(node_names[n] for n in bone_nodes)

    vertices, faces, (bone_idx, bone_w), extras = _read_primitives(
        gltf, buffers, gltf.nodes[mesh_node].mesh, len(joints), where
    )
    bone_idx = new_of_old[bone_idx]
    vertices = vertices @ axes[:3, :3].T
    if "normals" in extras:
        extras["normals"] = extras["normals"] @ axes[:3, :3].T
    scale = max(1e-9, float(np.ptp(vertices, axis=0).max()) if len(vertices) else 1.0)
    skeleton = Skeleton(names, parents, bind, _tails(bind, parents, scale))
    rig = _Rig(
        parents_n,
        order,
        tr,
        rot,
        sc,
        matrices,
        names,
        bone_nodes,
        parents,
        np.linalg.inv(skeleton.local_frames),
        unstretch,
        axes,
    )
    clips = {}
    for a, (anim, clip_name) in enumerate(
        zip(gltf.animations or [], _names(gltf.animations or [], "animation"), strict=True)
    ):
        channels = _read_channels(gltf, buffers, a, anim, n_nodes, where)
        end = max((float(ch.times[-1]) for ch in channels), default=0.0)
        info = anim.extras.get("tpskin") if isinstance(anim.extras, dict) else None
        info = info if isinstance(info, dict) else {}
        duration = info.get("duration", 0.0)
        if not isinstance(duration, (int, float)) or not np.isfinite(duration):
            raise GLTFError(f"{where}: animations[{a}].extras.tpskin.duration must be a number")
        duration = max(float(duration), end) if duration > 0 or end > 0 else 1.0
        loop = info.get("loop", False) is True
        clip = GLTFClip(clip_name, duration, loop=loop, rig=rig, channels=channels)
        plain = None if gltf_clips else _plain_clip(clip, skeleton, scale)
        clips[clip_name] = clip if plain is None else plain
    mesh = Mesh(vertices, faces, extras=extras)
    name = gltf.meshes[gltf.nodes[mesh_node].mesh].name or Path(path).stem
    return Character(mesh, skeleton, (bone_idx, bone_w), clips, name=str(name))


# ----------------------------------------------------------------------------------------------
# writing
# ----------------------------------------------------------------------------------------------


class _Blob:
    """The binary chunk being assembled, with its bufferViews and accessors (internal)."""

    def __init__(self, pygltflib):
        self.lib = pygltflib
        self.data = bytearray()
        self.views, self.accessors = [], []

    def add(self, array, component_type, kind, *, target=None, min_max=False, normalized=False):
        array = np.ascontiguousarray(array)
        while len(self.data) % 4:
            self.data.append(0)
        self.views.append(
            self.lib.BufferView(
                buffer=0, byteOffset=len(self.data), byteLength=array.nbytes, target=target
            )
        )
        self.data += array.tobytes()
        flat = array.reshape(len(array), -1)
        acc = self.lib.Accessor(
            bufferView=len(self.views) - 1,
            componentType=component_type,
            count=len(array),
            type=kind,
            normalized=normalized or None,
        )
        if min_max:
            acc.min = flat.min(axis=0).tolist()
            acc.max = flat.max(axis=0).tolist()
        self.accessors.append(acc)
        return len(self.accessors) - 1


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
    >>> from tpskin import Character, Clip, Mesh, Skeleton, rigid_weights, to_sparse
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
    ibm = np.linalg.inv(up @ skel.bind_frames)
    ibm[:, 3] = [0, 0, 0, 1]
    ibm_acc = blob.add(ibm.transpose(0, 2, 1).astype(np.float32), g.FLOAT, "MAT4")

    roots = [int(r) for r in np.flatnonzero(skel.parents < 0)]
    local = skel.local_frames.copy()
    local[roots] = up @ local[roots]  # a root's frame is in the world's axes
    local_q = quaternion_from_matrix(local)
    nodes = []
    for i in range(n_bones):
        nodes.append(
            g.Node(
                name=skel.names[i],
                translation=local[i, :3, 3].tolist(),
                rotation=_wxyz_to_xyzw(local_q[i]).tolist(),
                children=[int(c) for c in np.flatnonzero(skel.parents == i)] or None,
            )
        )
    nodes.append(g.Node(name=character.name, mesh=0, skin=0))
    animations = []
    for clip in character.clips.values():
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
                values = local[r, :3, 3] + move.values @ up[:3, :3].T
                if move.kind == "cubic" and move.n_keys > 1:
                    from scipy.interpolate import CubicSpline

                    spline = CubicSpline(move.times, move.values, axis=0, bc_type="natural")
                    channel(
                        r,
                        "translation",
                        move.times,
                        values,
                        "CUBICSPLINE",
                        tangents=spline(move.times, 1) @ up[:3, :3].T,
                    )
                else:
                    channel(
                        r,
                        "translation",
                        move.times,
                        values,
                        "STEP" if move.kind == "step" else "LINEAR",
                    )
        if channels:
            animations.append(
                g.Animation(
                    name=clip.name,
                    samplers=samplers,
                    channels=channels,
                    extras={"tpskin": {"duration": clip.duration, "loop": clip.loop}},
                )
            )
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

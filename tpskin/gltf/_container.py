"""The glTF container: the JSON tree, the ``.glb`` chunks, the buffers and the accessors.

`pygltflib` parses the JSON into its dataclasses and writes the ``.glb``; what it does not check is
checked here: every chunk and buffer length, every accessor against its bufferView and buffer
(`_read_accessor`), every index into a list of the tree (`_item`). `_Blob` assembles the binary
chunk of a file being written, with its bufferViews and accessors.
"""

from __future__ import annotations

import base64
import json
import struct
import warnings
from pathlib import Path
from urllib.parse import unquote

import numpy as np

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

"""Reading a glTF file as a `tpskin.Character`: the skin, the mesh's primitives, the animations."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..animation import Clip, Keyframes
from ..character import Character
from ..mesh import Mesh
from ..quaternions import (
    quaternion_from_matrix,
    quaternion_multiply,
    quaternion_normalize,
    quaternion_to_matrix,
)
from ..skeleton import Skeleton
from ._container import (
    BIND_RIGID_TOL,
    FILE_WEIGHT_SUM_TOL,
    MAX_ABS,
    Z_UP_FROM_Y_UP,
    GLTFError,
    _is_int,
    _item,
    _load,
    _read_accessor,
)
from ._nodes import GLTFClip, _Channel, _Rig, _xyzw_to_wxyz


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
    """Every primitive of mesh ``mesh_index``, concatenated: vertices, faces, (joints, weights), extras."""
    mesh = _item(gltf.meshes, mesh_index, "meshes", where)
    vertices, faces, normals, joint_rows, weight_rows = [], [], [], [], []
    offset = 0
    for k, prim in enumerate(mesh.primitives or []):
        here = f"{where}: meshes[{mesh_index}].primitives[{k}]"
        pos, idx, normal, attrs = _read_triangles(gltf, buffers, prim, here)
        if normal is not None:
            normals.append(normal)
        j, w = _read_skin_attributes(gltf, buffers, attrs, len(pos), n_joints, here)
        vertices.append(pos)
        faces.append(idx.reshape(-1, 3) + offset)
        joint_rows.append(j)
        weight_rows.append(w)
        offset += len(pos)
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


def _read_triangles(gltf, buffers, prim, here):
    """A primitive's positions, triangle indices, normals (or None) and attributes, checked."""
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
    normal = None
    if "NORMAL" in attrs:
        normal = _read_accessor(gltf, buffers, attrs["NORMAL"], f"{here} NORMAL")
        if normal.shape != (n, 3) or normal.dtype != np.float64:
            raise GLTFError(f"{here}: NORMAL must be float VEC3 with {n} elements")
    return pos, idx, normal, attrs


def _read_skin_attributes(gltf, buffers, attrs, n, n_joints, here):
    """The ``JOINTS_s`` / ``WEIGHTS_s`` sets side by side, shape (n, 4 n_sets), weights normalised."""
    sets = sorted(int(key[7:]) for key in attrs if key.startswith("JOINTS_"))
    if not sets:
        raise GLTFError(f"{here}: missing skin attributes: no JOINTS_0 / WEIGHTS_0")
    js, ws = [], []
    for s in sets:
        j, w = _read_skin_set(gltf, buffers, attrs, s, n, here)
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
    return j, w / sums[:, None]


def _read_skin_set(gltf, buffers, attrs, s, n, here):
    """``JOINTS_s`` and ``WEIGHTS_s``, each shape (n, 4), their component types checked."""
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
        w_acc.componentType == 5126 or (w_acc.componentType in (5121, 5123) and w_acc.normalized)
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
    return j, w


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
    perm, new_of_old, bone_nodes, parents = _joint_order(joints, parents_n, order)
    bind, unstretch = _bind_frames(ibm, perm, bone_nodes, axes, here)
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
    clips = _read_clips(gltf, buffers, rig, skeleton, scale, gltf_clips, where)
    mesh = Mesh(vertices, faces, extras=extras)
    name = gltf.meshes[gltf.nodes[mesh_node].mesh].name or Path(path).stem
    return Character(mesh, skeleton, (bone_idx, bone_w), clips, name=str(name))


def _joint_order(joints, parents_n, order):
    """The skin's joints as a skeleton, parents first: each joint's parent is its nearest joint
    ancestor. Returns the permutation, its inverse, the bones' nodes and the bones' parents."""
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
    return perm, new_of_old, bone_nodes, parents


def _bind_frames(ibm, perm, bone_nodes, axes, here):
    """The rigid bind frames ``[R | t]`` of the bones in tpskin's axes, and the stretch ``P^-1`` taken
    off each (identity where the inverse bind matrix is rigid within `BIND_RIGID_TOL`)."""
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
    unstretch = np.tile(np.eye(4), (len(perm), 1, 1))
    unstretch[:, :3, :3] = np.einsum("bji,bj,bjk->bik", vt, 1.0 / s, vt)  # P^-1 = V S^-1 V^T
    unstretch[np.abs(s - 1.0).max(axis=1) <= BIND_RIGID_TOL, :3, :3] = np.eye(3)
    bind = bind @ unstretch
    bind[:, :3, :3] = u @ vt
    bind[:, 3] = [0, 0, 0, 1]
    return bind, unstretch


def _read_clips(gltf, buffers, rig, skeleton, scale, gltf_clips, where):
    """One clip per animation, by name: a plain `tpskin.Clip` where one is exact, else a `GLTFClip`."""
    clips = {}
    for a, (anim, clip_name) in enumerate(
        zip(gltf.animations or [], _names(gltf.animations or [], "animation"), strict=True)
    ):
        channels = _read_channels(gltf, buffers, a, anim, len(rig.parents), where)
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
    return clips

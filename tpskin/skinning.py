"""Skinning: move the mesh with the skeleton (the lecture's *skinning rigide* and *skinning lisse*).

Every function takes bind-pose ``vertices`` ``(n_vertices, 3)``, ``weights`` (dense
``(n_vertices, n_bones)`` or the pair ``(bone_indices, bone_weights)``, see
`tpskin.validate_weights`) and the skinning transforms ``T_i(t) T_i(0)^-1`` ``(n_bones, 4, 4)`` of
`tpskin.skinning_transforms`, and returns new arrays:

* `rigid_skinning`: each vertex follows one bone, ``x(t) = T_E(i)(t) T_E(i)(0)^-1 x(0)``;
* `linear_blend_skinning`: ``x = (sum_i w_i M_i) x0`` (fast; the elbow collapses, the wrist twists
  into a candy wrapper, because ``R1 + R2`` is not a rotation);
* `quaternion_blend_skinning`: blend the rotations as unit quaternions and the translations
  linearly (a rotation again, but about the wrong point: the lecture's *axe de rotation qui se
  translate*);
* `dual_quaternion_skinning`: blend unit dual quaternions instead of matrices (the lecture's fix);
* `exponential_map_skinning`: blend the motions' logarithms (twists, `tpskin.rigid_log`) and take
  the exponential back (`tpskin.rigid_exp`; the lecture's *exponential map*: rigid too, and
  costlier).

`enclosed_volume` and `ring_radius` turn those artefacts into numbers.

`rigid_skinning_loop` and `linear_blend_skinning_loop` are the lecture's loops, vertex by vertex:
slow, plain, and tested equal to the vectorised functions.

Two implementations of LBS and DQS
----------------------------------
The numpy lines in `linear_blend_skinning` and `dual_quaternion_skinning` are the reference to
read: a few vectorised lines per formula (``kernels="numpy"`` runs exactly them). Each function
first makes one call to the internal package `tpskin._fast`, which runs a fused compiled kernel
(numba) instead for large meshes, tens of times faster on a million vertices
(``benchmarks/README.md``), and returns None where the numpy lines should run. The choice: the
``kernels`` keyword, else the environment variable ``TPSKIN_KERNELS=numpy|numba|auto``, else
``"auto"``: compiled from ``tpskin._fast.COMPILED_MIN_ELEMENTS`` (50 000) vertices on when numba
can be imported; the lab's meshes stay on numpy and never pay numba's start-up. Both paths raise
the same errors and agree to 1e-12 (``tests/test_fast.py``). Without numba everything runs on numpy.
"""

from __future__ import annotations

import numpy as np

from . import _fast
from ._geometry import unit_rows
from ._validate import (
    as_array,
    as_faces,
    as_points,
    as_transforms,
    check_rigid,
)
from .quaternions import (
    dual_quaternion_from_transform,
    dual_quaternion_normalize,
    quaternion_from_matrix,
    quaternion_to_matrix,
)
from .rotations import rigid_exp, rigid_log
from .weights import validate_weights

__all__ = [
    "rigid_skinning",
    "rigid_skinning_loop",
    "linear_blend_skinning",
    "linear_blend_skinning_loop",
    "quaternion_blend_skinning",
    "bone_dual_quaternions",
    "dual_quaternion_skinning",
    "exponential_map_skinning",
    "enclosed_volume",
    "ring_radius",
]


# ----------------------------------------------------------------------------------------------
# helpers
# ----------------------------------------------------------------------------------------------


def _transform_normals(linear, normals):
    """Apply the cofactor ``det(A) A^-T`` of each ``(n, 3, 3)`` map to its normal, then normalise.

    The cofactor is the exact rule for oriented normals, ``(A u) x (A v) = cof(A) (u x v)``; it
    equals the inverse transpose up to the positive factor ``det A`` and needs no inverse. A map
    that flattens the surface to a line gives a zero vector, returned as zeros.
    """
    c1, c2, c3 = linear[:, :, 0], linear[:, :, 1], linear[:, :, 2]
    out = (
        normals[:, 0:1] * np.cross(c2, c3)
        + normals[:, 1:2] * np.cross(c3, c1)
        + normals[:, 2:3] * np.cross(c1, c2)
    )
    return unit_rows(out)


def _apply_per_vertex(linear, translation, points):
    """``points[v] @ linear[v].T + translation[v]`` for every vertex."""
    return np.einsum("vij,vj->vi", linear, points) + translation


def _inputs(vertices, weights, transforms, normals):
    transforms = as_transforms(transforms)
    vertices = as_points(vertices)
    weights = validate_weights(weights, n_vertices=len(vertices), n_bones=len(transforms))
    if normals is not None:
        normals = as_points(normals, "normals", sizes={"n_vertices": len(vertices)})
    return vertices, weights, transforms, normals


def _aligned_blend(weights, parts):
    """``sum_k w_k s_k parts[k]`` per vertex, ``s_k = -1`` where ``parts[k, :4] . pivot < 0``.

    ``parts`` is ``(n_bones, m)`` whose first 4 columns are a unit quaternion (of a rotation, or the
    real part of a dual quaternion); the pivot is that quaternion of each vertex's main bone (its
    largest weight). ``q`` and ``-q`` are one rotation: the signs put every bone in the pivot's
    hemisphere, so that the blend takes the short way round. Returns ``(n_vertices, m)``.
    """
    if isinstance(weights, tuple):
        idx, w = weights
    else:
        idx, w = np.tile(np.arange(len(parts)), (len(weights), 1)), weights
    rows = np.arange(len(w))
    pivot = parts[idx[rows, np.argmax(w, axis=1)], :4]  # (n_vertices, 4)
    if isinstance(weights, tuple):
        signs = np.where(np.einsum("vkj,vj->vk", parts[idx, :4], pivot) < 0, -1.0, 1.0)
        return np.einsum("vk,vkj->vj", w * signs, parts[idx])
    # dense: avoid the (n_vertices, n_bones, m) gather
    signs = np.where(pivot @ parts[:, :4].T < 0, -1.0, 1.0)
    return (w * signs) @ parts


def _blend_matrices(weights, transforms):
    """``sum_i w_i M_i`` per vertex, shape (n_vertices, 3, 4) (the last row is [0, 0, 0, 1])."""
    top = transforms[:, :3, :]
    if isinstance(weights, tuple):
        idx, w = weights
        return np.einsum("vk,vkij->vij", w, top[idx])
    # dense: one matrix product, (n_vertices, n_bones) @ (n_bones, 12)
    return (weights @ top.reshape(len(top), 12)).reshape(len(weights), 3, 4)


# ----------------------------------------------------------------------------------------------
# rigid skinning
# ----------------------------------------------------------------------------------------------


def rigid_skinning(vertices, labels_or_weights, transforms, *, normals=None):
    """Rigid skinning: every vertex follows exactly one bone.

    Parameters
    ----------
    vertices : array_like, shape (n_vertices, 3)
        Bind-pose positions ``x(0)``.
    labels_or_weights : array_like
        Either the bone of each vertex, int ``(n_vertices,)`` (the lecture's
        ``bone_dependency(k_vertex)``, `tpskin.nearest_bone`), or weights in either layout, in which
        case each vertex follows its largest-weight bone.
    transforms : array_like, shape (n_bones, 4, 4)
        Skinning transforms ``T_i(t) T_i(0)^-1``.
    normals : array_like, shape (n_vertices, 3), optional
        Bind-pose normals, to be moved too.

    Returns
    -------
    deformed : ndarray, shape (n_vertices, 3)
    deformed_normals : ndarray, shape (n_vertices, 3)
        Unit normals, returned only when ``normals`` is given.

    Notes
    -----
    .. math:: x_i(t) = T_{E(i)}(t)\\, T_{E(i)}(0)^{-1}\\, x_i(0)

    The pieces move rigidly, so the surface tears open (the lecture's *discontinuités*) where
    neighbouring vertices follow different bones.

    Examples
    --------
    >>> import numpy as np
    >>> shift = np.eye(4)
    >>> shift[:3, 3] = [0, 0, 1]
    >>> rigid_skinning([[0, 0, 0], [2, 0, 0]], [0, 1], np.stack([np.eye(4), shift])).tolist()
    [[0.0, 0.0, 0.0], [2.0, 0.0, 1.0]]
    """
    transforms = as_transforms(transforms)
    vertices = as_points(vertices)
    n_vertices, n_bones = len(vertices), len(transforms)
    if not isinstance(labels_or_weights, tuple) and np.ndim(labels_or_weights) == 1:
        labels = as_array(
            labels_or_weights,
            "labels",
            ("n_vertices",),
            dtype=np.int64,
            sizes={"n_vertices": n_vertices},
        )
        bad = np.flatnonzero((labels < 0) | (labels >= n_bones))
        if len(bad):
            raise ValueError(
                f"labels[{bad[0]}] = {labels[bad[0]]} is not a bone: expected "
                f"0 <= label < n_bones = {n_bones}"
            )
    else:
        weights = validate_weights(labels_or_weights, n_vertices=n_vertices, n_bones=n_bones)
        if isinstance(weights, tuple):
            idx, w = weights
            labels = idx[np.arange(n_vertices), np.argmax(w, axis=1)]
        else:
            labels = np.argmax(weights, axis=1)
    moved = transforms[labels]
    deformed = _apply_per_vertex(moved[:, :3, :3], moved[:, :3, 3], vertices)
    if normals is None:
        return deformed
    normals = as_points(normals, "normals", sizes={"n_vertices": n_vertices})
    return deformed, _transform_normals(moved[:, :3, :3], normals)


def rigid_skinning_loop(vertices, labels, transforms):
    """The lecture's rigid skinning loop, vertex by vertex: ``deformed_mesh(k) = T * B * mesh(k)``.

    The reference for `rigid_skinning` (slow: one Python step per vertex).

    Parameters
    ----------
    vertices : array_like, shape (n_vertices, 3)
        Bind-pose positions.
    labels : array_like of int, shape (n_vertices,)
        The bone of each vertex (the lecture's ``bone_dependency(k_vertex)``).
    transforms : array_like, shape (n_bones, 4, 4)
        Skinning transforms ``T_i(t) T_i(0)^-1``.

    Returns
    -------
    deformed : ndarray, shape (n_vertices, 3)

    Examples
    --------
    >>> import numpy as np
    >>> shift = np.eye(4)
    >>> shift[:3, 3] = [0, 0, 1]
    >>> rigid_skinning_loop([[0, 0, 0], [2, 0, 0]], [0, 1], np.stack([np.eye(4), shift])).tolist()
    [[0.0, 0.0, 0.0], [2.0, 0.0, 1.0]]
    """
    vertices = np.asarray(vertices, dtype=np.float64)
    transforms = np.asarray(transforms, dtype=np.float64)
    deformed = []
    for k_vertex in range(len(vertices)):
        bone_dependency = labels[k_vertex]
        tb = transforms[bone_dependency]  # T(t) * T(0)^-1, already multiplied
        x = tb @ np.append(vertices[k_vertex], 1.0)
        deformed.append(x[:3])
    return np.array(deformed, dtype=np.float64).reshape(len(vertices), 3)


# ----------------------------------------------------------------------------------------------
# linear blend skinning
# ----------------------------------------------------------------------------------------------


def linear_blend_skinning(vertices, weights, transforms, *, normals=None, kernels=None):
    """Linear blend skinning (*skinning lisse*): blend the bones' matrices with the weights.

    Parameters
    ----------
    vertices : array_like, shape (n_vertices, 3)
        Bind-pose positions.
    weights : array_like (n_vertices, n_bones), or tuple (bone_indices, bone_weights)
        Dense weights, or the pair of two ``(n_vertices, k)`` arrays; non-negative, each row summing
        to 1.
    transforms : array_like, shape (n_bones, 4, 4)
        Skinning transforms ``T_i(t) T_i(0)^-1`` (any affine maps).
    normals : array_like, shape (n_vertices, 3), optional
        Bind-pose normals, to be moved too.
    kernels : {"auto", "numpy", "numba"}, optional
        Which implementation runs (see the module notes). By default the ``TPSKIN_KERNELS``
        environment variable, else ``"auto"``: the compiled kernel from
        ``tpskin._fast.COMPILED_MIN_ELEMENTS`` (50 000) vertices on when numba can be imported,
        numpy otherwise. Both give the same result (see the module notes).

    Returns
    -------
    deformed : ndarray, shape (n_vertices, 3)
    deformed_normals : ndarray, shape (n_vertices, 3)
        Unit normals, returned only when ``normals`` is given.

    Raises
    ------
    ValueError
        For a wrong shape (named with the expected counts), negative weights or a row that does not
        sum to 1, or an unknown ``kernels``.
    ImportError
        For ``kernels="numba"`` when numba is not installed.

    Notes
    -----
    .. math:: x = \\Big(\\sum_i \\omega_i M_i\\Big) x_0, \\qquad
              n \\propto \\operatorname{cof}\\Big(\\sum_i \\omega_i R_i\\Big) n_0

    where ``R_i`` is the 3x3 part of ``M_i`` and ``cof(A) = det(A) A^-T`` (the inverse transpose up
    to a positive factor) maps normals. A sum of rotations is not a rotation (the lecture's
    ``R1 + R2 != R``): half way between the identity and a rotation by ``theta``, the blend
    ``(I + R) / 2`` scales the plane perpendicular to the rotation axis by ``cos(theta / 2)``, which
    is the collapsing elbow and the candy-wrapper twist. `linear_blend_skinning_loop` is the
    lecture's ``for k_vertex ... D += weight * M`` loop.

    References
    ----------
    N. Magnenat-Thalmann, R. Laperrière and D. Thalmann, "Joint-dependent local deformations for
    hand animation and object grasping", Proceedings of Graphics Interface, 1988.

    Examples
    --------
    Half way between the identity and a half turn about z, a point at distance 1 from the axis
    collapses onto the axis:

    >>> import numpy as np
    >>> half_turn = np.diag([-1.0, -1.0, 1.0, 1.0])
    >>> linear_blend_skinning([[1, 0, 0]], [[0.5, 0.5]], np.stack([np.eye(4), half_turn])).tolist()
    [[0.0, 0.0, 0.0]]
    """
    fast = _fast.linear_blend_skinning(
        vertices, weights, transforms, normals=normals, kernels=kernels
    )
    if fast is not None:
        return fast
    vertices, weights, transforms, normals = _inputs(vertices, weights, transforms, normals)
    blended = _blend_matrices(weights, transforms)
    deformed = _apply_per_vertex(blended[:, :, :3], blended[:, :, 3], vertices)
    if normals is None:
        return deformed
    return deformed, _transform_normals(blended[:, :, :3], normals)


def _dependency_lists(weights, n_bones):
    """The lecture's ``bone_dependencies`` / ``skinning_weights``: lists of non-zero pairs."""
    if isinstance(weights, tuple):
        idx, w = weights
    else:
        idx = np.tile(np.arange(n_bones), (len(weights), 1))
        w = weights
    pairs = zip(idx, w, strict=True)
    bone_dependencies = [[int(b) for b, x in zip(bi, wi, strict=True) if x > 0] for bi, wi in pairs]
    skinning_weights = [[float(x) for x in wi if x > 0] for wi in w]
    return bone_dependencies, skinning_weights


def linear_blend_skinning_loop(vertices, weights, transforms):
    """The lecture's linear blend skinning loop, line by line its C++: ``D += weight * M``.

    The reference for `linear_blend_skinning` (slow: Python steps per vertex and bone).

    Parameters
    ----------
    vertices : array_like, shape (n_vertices, 3)
        Bind-pose positions.
    weights : array_like (n_vertices, n_bones), or tuple (bone_indices, bone_weights)
        As in `linear_blend_skinning`; each vertex loops over its non-zero weights (the lecture's
        ``bone_dependencies`` and ``skinning_weights``).
    transforms : array_like, shape (n_bones, 4, 4)
        Skinning transforms ``T_i(t) T_i(0)^-1``.

    Returns
    -------
    deformed : ndarray, shape (n_vertices, 3)

    Examples
    --------
    >>> import numpy as np
    >>> half_turn = np.diag([-1.0, -1.0, 1.0, 1.0])
    >>> transforms = np.stack([np.eye(4), half_turn])
    >>> linear_blend_skinning_loop([[1, 0, 0]], [[0.5, 0.5]], transforms).tolist()
    [[0.0, 0.0, 0.0]]
    """
    vertices, weights, transforms, _ = _inputs(vertices, weights, transforms, None)
    bone_dependencies, skinning_weights = _dependency_lists(weights, len(transforms))
    deformed_mesh = []
    for k_vertex in range(len(vertices)):
        n_dep = len(bone_dependencies[k_vertex])
        d = np.zeros((4, 4))
        for k_dep in range(n_dep):
            k_bone = bone_dependencies[k_vertex][k_dep]
            weight = skinning_weights[k_vertex][k_dep]
            d += weight * transforms[k_bone]
        deformed_mesh.append((d @ np.append(vertices[k_vertex], 1.0))[:3])
    return np.array(deformed_mesh, dtype=np.float64).reshape(len(vertices), 3)


# ----------------------------------------------------------------------------------------------
# quaternion blend skinning
# ----------------------------------------------------------------------------------------------


def quaternion_blend_skinning(vertices, weights, transforms, *, normals=None):
    """Blend the bones' rotations as unit quaternions and their translations linearly.

    The lecture's *Quaternions* entry of *comment interpoler une matrice de transformation ?*:
    every vertex gets a rotation again (no collapse), but about the wrong point.

    Parameters
    ----------
    vertices : array_like, shape (n_vertices, 3)
        Bind-pose positions.
    weights : array_like (n_vertices, n_bones), or tuple (bone_indices, bone_weights)
        As in `linear_blend_skinning`.
    transforms : array_like, shape (n_bones, 4, 4)
        Rigid skinning transforms ``T_i(t) T_i(0)^-1``.
    normals : array_like, shape (n_vertices, 3), optional
        Bind-pose normals, rotated by each vertex's blended rotation.

    Returns
    -------
    deformed : ndarray, shape (n_vertices, 3)
    deformed_normals : ndarray, shape (n_vertices, 3)
        Unit normals, only when ``normals`` is given.

    Raises
    ------
    ValueError
        For wrong shapes or weights, or a transform that is not rigid (naming the bone).

    Notes
    -----
    With ``q_i`` the unit quaternion of bone ``i``'s rotation ``R_i`` and ``t_i = M_i[:3, 3]``,

    .. math:: q = \\frac{\\sum_i \\omega_i s_i q_i}{\\lVert \\sum_i \\omega_i s_i q_i \\rVert},
              \\qquad x = R(q)\\, x_0 + \\sum_i \\omega_i t_i,

    where ``s_i = -1`` flips ``q_i`` into the hemisphere of the vertex's main bone (largest weight)
    when ``q_i . q_main < 0`` (``q`` and ``-q`` are one rotation), as in
    `dual_quaternion_skinning`. ``R(q)`` is a rotation: joints keep their thickness. But a bone that
    turns about its joint ``c`` has ``t_i = c - R_i c``: the translation says *where* the axis is,
    and a linear blend of translations next to a blended rotation puts the axis somewhere else
    (*ici on a un axe de rotation qui se translate*). The result depends on where the world's origin
    is; dual quaternions (`dual_quaternion_skinning`) blend the axis' place with the rotation.

    Examples
    --------
    Half way between the identity and a quarter turn about the vertical line through (1, 0, 0): the
    point (1, 0, 0), which both bones leave in place, moves.

    >>> import numpy as np
    >>> from tpskin.rotations import rotation
    >>> quarter = rotation([0, 0, 1], np.pi / 2, center=[1, 0, 0])
    >>> x = quaternion_blend_skinning([[1, 0, 0]], [[0.5, 0.5]], np.stack([np.eye(4), quarter]))
    >>> np.round(x, 6).tolist()
    [[1.207107, 0.207107, 0.0]]
    """
    vertices, weights, transforms, normals = _inputs(vertices, weights, transforms, normals)
    check_rigid(transforms, "transforms")
    q = quaternion_from_matrix(transforms[:, :3, :3])  # (n_bones, 4)
    blended = _aligned_blend(weights, q)  # its dot product with the pivot is > 0: never 0
    rotation = quaternion_to_matrix(blended / np.linalg.norm(blended, axis=1, keepdims=True))
    translation = _blend_matrices(weights, transforms)[:, :, 3]  # sum_i w_i t_i
    deformed = _apply_per_vertex(rotation, translation, vertices)
    if normals is None:
        return deformed
    return deformed, unit_rows(np.einsum("vij,vj->vi", rotation, normals))


# ----------------------------------------------------------------------------------------------
# dual quaternion skinning
# ----------------------------------------------------------------------------------------------


def bone_dual_quaternions(transforms):
    """The bones' motions as unit dual quaternions, the input `dual_quaternion_skinning` blends.

    Parameters
    ----------
    transforms : array_like, shape (n_bones, 4, 4) or (n_bones, 8)
        Rigid skinning transforms, or dual quaternions ``[real (w, x, y, z), dual (w, x, y, z)]``
        of any non-zero length.

    Returns
    -------
    ndarray, shape (n_bones, 8)
        Unit dual quaternions (a new array).

    Raises
    ------
    ValueError
        For a wrong shape, a transform that is not rigid or a dual quaternion whose real part is 0,
        naming the bone.

    Examples
    --------
    >>> bone_dual_quaternions([[2.0, 0, 0, 0, 0, 0, 0, 0]]).tolist()
    [[1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]]
    """
    try:
        arr = np.array(transforms, dtype=np.float64, copy=True)
    except (TypeError, ValueError) as exc:
        raise ValueError(
            f"transforms must be an array of shape (n_bones, 4, 4) or (n_bones, 8): {exc}"
        ) from None
    if arr.ndim == 2 and arr.shape[1] == 8:
        dq = as_array(arr, "transforms", ("n_bones", 8))
        small = np.flatnonzero(np.linalg.norm(dq[:, :4], axis=1) < 1e-12)
        if len(small):
            raise ValueError(
                f"transforms[{small[0]}] is not a dual quaternion of a rigid motion: its real "
                "part is 0"
            )
        return dual_quaternion_normalize(dq)
    if arr.ndim != 3 or arr.shape[1:] != (4, 4):
        raise ValueError(
            "transforms must have shape (n_bones, 4, 4) (or (n_bones, 8) dual quaternions), "
            f"got {arr.shape}"
        )
    mats = as_transforms(arr)
    check_rigid(mats, "transforms")
    return dual_quaternion_from_transform(mats)


def dual_quaternion_skinning(vertices, weights, transforms, *, normals=None, kernels=None):
    """Dual quaternion skinning (Kavan et al. 2008): blend rigid motions as unit dual quaternions.

    Parameters
    ----------
    vertices : array_like, shape (n_vertices, 3)
        Bind-pose positions.
    weights : array_like (n_vertices, n_bones), or tuple (bone_indices, bone_weights)
        As in `linear_blend_skinning`.
    transforms : array_like, shape (n_bones, 4, 4) or (n_bones, 8)
        Rigid skinning transforms ``T_i(t) T_i(0)^-1``, or directly their dual quaternions
        ``[real (w, x, y, z), dual (w, x, y, z)]`` (``tpskin.dual_quaternion_from_transform``).
    normals : array_like, shape (n_vertices, 3), optional
        Bind-pose normals, rotated by the blended rotation.
    kernels : {"auto", "numpy", "numba"}, optional
        Which implementation runs, as in `linear_blend_skinning`.

    Returns
    -------
    deformed : ndarray, shape (n_vertices, 3)
    deformed_normals : ndarray, shape (n_vertices, 3)
        Unit normals, only when ``normals`` is given.

    Raises
    ------
    ValueError
        For wrong shapes or weights, or a transform that is not rigid (scaling or shearing has no
        dual quaternion): the message names the bone. Also for an unknown ``kernels``.
    ImportError
        For ``kernels="numba"`` when numba is not installed.

    Notes
    -----
    Each bone's motion is the unit dual quaternion ``q_i = r_i + eps d_i``, ``d_i = 0.5 t_i r_i``.
    For a vertex with weights ``w_i``,

    .. math:: b = \\sum_i w_i s_i q_i, \\qquad c = b / \\|b_0\\|,
              \\qquad x = R(c_0)\\, x_0 + 2\\, \\mathrm{vec}(c_\\varepsilon c_0^*),

    with ``b_0`` the real part. ``q`` and ``-q`` are the same motion, so before summing each ``q_i``
    is flipped (``s_i = -1``) when its real part points away from the vertex's most influential bone
    (``r_i . r_pivot < 0``): the blend then takes the short way round. The normalised blend is again
    a rigid motion, a screw: a rotation about an axis *placed in space* plus a slide along it, so
    joints keep their thickness and a rotation about the elbow stays about the elbow. Blending the
    rotations as quaternions and the translations linearly (`quaternion_blend_skinning`) loses
    that place, which is the flaw the lecture names: *ici on a un axe de rotation qui se
    translate*; dual quaternions are its *OK*. Normals are rotated by ``R(c_0)``.

    References
    ----------
    L. Kavan, S. Collins, J. Zara and C. O'Sullivan, "Geometric skinning with approximate dual
    quaternion blending", ACM Transactions on Graphics 27(4), 2008.

    Examples
    --------
    Half way between the identity and a rotation by 90 degrees about z: a rotation by 45 degrees,
    the point stays at distance 1 from the axis (linear blending would give 0.707):

    >>> import numpy as np
    >>> quarter = np.array([[0.0, -1, 0, 0], [1, 0, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])
    >>> x = dual_quaternion_skinning([[1, 0, 0]], [[0.5, 0.5]], np.stack([np.eye(4), quarter]))
    >>> np.round(x, 6).tolist(), round(float(np.linalg.norm(x)), 12)
    ([[0.707107, 0.707107, 0.0]], 1.0)
    """
    try:
        dq = bone_dual_quaternions(transforms)
    except ValueError:
        as_points(vertices)  # the vertices are checked first: their error wins
        raise
    fast = _fast.dual_quaternion_skinning(vertices, weights, dq, normals=normals, kernels=kernels)
    if fast is not None:
        return fast
    vertices, weights, normals = _dqs_inputs(vertices, weights, len(dq), normals)
    blended = _aligned_blend(weights, dq)  # the hemisphere flip, then the weighted sum

    # the blend's real part has a positive dot product with the pivot, so its norm is never 0
    norm = np.linalg.norm(blended[:, :4], axis=1, keepdims=True)
    real, dual = blended[:, :4] / norm, blended[:, 4:] / norm
    rotation = quaternion_to_matrix(real)
    # translation = vector part of 2 * dual * conj(real)
    w0, v0, we, ve = real[:, :1], real[:, 1:], dual[:, :1], dual[:, 1:]
    translation = 2.0 * (w0 * ve - we * v0 + np.cross(v0, ve))
    deformed = _apply_per_vertex(rotation, translation, vertices)
    if normals is None:
        return deformed
    return deformed, unit_rows(np.einsum("vij,vj->vi", rotation, normals))


def _dqs_inputs(vertices, weights, n_bones, normals):
    """The checks of `dual_quaternion_skinning` after the bones', in order: validated copies."""
    vertices = as_points(vertices)
    weights = validate_weights(weights, n_vertices=len(vertices), n_bones=n_bones)
    if normals is not None:
        normals = as_points(normals, "normals", sizes={"n_vertices": len(vertices)})
    return vertices, weights, normals


# ----------------------------------------------------------------------------------------------
# exponential map skinning
# ----------------------------------------------------------------------------------------------


def exponential_map_skinning(vertices, weights, transforms, *, normals=None):
    """Exponential map skinning: blend the bones' rigid motions through their logarithms.

    Parameters
    ----------
    vertices : array_like, shape (n_vertices, 3)
        Bind-pose positions.
    weights : array_like (n_vertices, n_bones), or tuple (bone_indices, bone_weights)
        As in `linear_blend_skinning`.
    transforms : array_like, shape (n_bones, 4, 4)
        Rigid skinning transforms ``T_i(t) T_i(0)^-1``.
    normals : array_like, shape (n_vertices, 3), optional
        Bind-pose normals, rotated by each vertex's blended rotation.

    Returns
    -------
    deformed : ndarray, shape (n_vertices, 3)
    deformed_normals : ndarray, shape (n_vertices, 3)
        Unit normals, only when ``normals`` is given.

    Raises
    ------
    ValueError
        For wrong shapes or weights, or a transform that is not rigid (naming the bone).

    Notes
    -----
    The lecture's first answer to *comment interpoler une matrice de transformation ?*: a rigid
    motion ``M = exp(xi)`` is the exponential of a *twist* ``xi = (phi n, rho)``, a rotation vector
    ``phi n`` (axis times angle) and a vector ``rho`` for the translation (`tpskin.rigid_log`);
    twists live in a vector space (the Lie algebra se(3)), where a weighted sum is meaningful. For
    each vertex, with its weights ``omega_i``,

    .. math:: \\xi = \\sum_i \\omega_i \\log(M_i), \\qquad x = \\exp(\\xi)\\, x_0,

    ``log`` being `tpskin.rigid_log` and ``exp`` `tpskin.rigid_exp` (Rodrigues' formula and its
    integral, in closed form). The logarithms are taken once per bone; the exponential costs a
    sine, a cosine and a few 3x3 products per vertex on top of the blend, where LBS needs one
    matrix product (``benchmarks/bench_skinning.py --blends`` measures both): the lecture's
    *problème de temps de calcul*. The result is a rigid motion (no collapse), a bone alone gives
    its own motion, and rotations about one joint blend to the rotation by the weighted angle
    about that joint. Moving the whole scene (another origin) moves the result the same way:
    ``log(T M T^-1) = Ad_T log(M)`` is linear in ``log M``. Each bone's log takes its angle in
    ``[0, 180]`` degrees: two bones at +170 and -170 degrees blend the long way round (through 0),
    which DQS's hemisphere flip avoids.

    References
    ----------
    M. Alexa, "Linear combination of transformations", ACM Transactions on Graphics 21(3)
    (SIGGRAPH), 2002.

    Examples
    --------
    Half way between the identity and a rotation by 90 degrees about z through the point (1, 0, 0):
    the rotation by 45 degrees about that point.

    >>> import numpy as np
    >>> from tpskin.rotations import rotation
    >>> quarter = rotation([0, 0, 1], np.pi / 2, center=[1, 0, 0])
    >>> x = exponential_map_skinning([[2, 0, 0]], [[0.5, 0.5]], np.stack([np.eye(4), quarter]))
    >>> np.round(x, 6).tolist()
    [[1.707107, 0.707107, 0.0]]
    """
    vertices, weights, transforms, normals = _inputs(vertices, weights, transforms, normals)
    check_rigid(transforms, "transforms")
    logs = rigid_log(transforms)  # (n_bones, 6), once per bone
    if isinstance(weights, tuple):
        idx, w = weights
        xi = np.einsum("vk,vkj->vj", w, logs[idx])
    else:
        xi = weights @ logs  # (n_vertices, 6): the weighted sum in the Lie algebra
    motions = rigid_exp(xi)  # (n_vertices, 4, 4): one rigid motion per vertex
    deformed = _apply_per_vertex(motions[:, :3, :3], motions[:, :3, 3], vertices)
    if normals is None:
        return deformed
    return deformed, unit_rows(np.einsum("vij,vj->vi", motions[:, :3, :3], normals))


# ----------------------------------------------------------------------------------------------
# metrics: the artefacts as numbers
# ----------------------------------------------------------------------------------------------


def enclosed_volume(vertices, faces):
    """Volume enclosed by a closed, consistently oriented triangle mesh (divergence theorem).

    Parameters
    ----------
    vertices : array_like, shape (n_vertices, 3)
    faces : array_like, shape (n_faces, 3)
        Counter-clockwise seen from outside; the mesh must be closed for the result to be a volume.

    Returns
    -------
    float
        Positive for outward-facing triangles, negative when they all face inwards.

    Notes
    -----
    Summing the signed volumes of the tetrahedra formed by the origin and each triangle,

    .. math:: V = \\frac{1}{6} \\sum_{(a, b, c)} a \\cdot (b \\times c),

    which is ``(1/3) \\oint x \\cdot n\\, dA`` (divergence theorem with ``div x = 3``): the origin's
    position cancels out on a closed surface. Skinning that preserves volume keeps this number.

    Examples
    --------
    The lecture's tetrahedron (0,0,0), (1,0,0), (0,1,0), (0,0,1) has volume 1/6:

    >>> v = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]
    >>> round(enclosed_volume(v, [[0, 1, 3], [0, 3, 2], [0, 2, 1], [1, 2, 3]]) * 6, 12)
    1.0
    """
    vertices = as_points(vertices)
    faces = as_faces(faces, len(vertices))
    a, b, c = vertices[faces[:, 0]], vertices[faces[:, 1]], vertices[faces[:, 2]]
    return float(np.einsum("ij,ij->", a, np.cross(b, c)) / 6.0)


def ring_radius(vertices, ring, *, center, axis=None):
    """Mean distance of a ring of vertices to a joint (a point) or to a bone's axis (a line).

    Parameters
    ----------
    vertices : array_like, shape (n_vertices, 3)
        A (deformed) mesh.
    ring : array_like of int, shape (n_ring,)
        Indices of the vertices around the joint (e.g. those in the elbow's plane in the bind pose).
    center : array_like, shape (3,)
        The joint's position (in the same pose as ``vertices``).
    axis : array_like, shape (3,), optional
        A direction: measure the distance to the line through ``center`` along ``axis`` instead of
        the distance to the point ``center``.

    Returns
    -------
    float
        The mean distance; the tube's radius in the bind pose. A *collapsing elbow* makes it shrink
        under linear blend skinning (``r cos(theta/2)`` in the joint's plane, half way between the
        bones); a *candy wrapper* twist makes the distance to the axis shrink.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0, 2 * np.pi, 8, endpoint=False)
    >>> circle = np.stack([np.zeros(8), 0.2 * np.cos(t), 0.2 * np.sin(t)], axis=1) + [1, 0, 0]
    >>> round(ring_radius(circle, np.arange(8), center=[1, 0, 0]), 12)
    0.2
    >>> round(ring_radius(circle + [0.5, 0, 0], np.arange(8), center=[0, 0, 0], axis=[1, 0, 0]), 12)
    0.2
    """
    vertices = as_points(vertices)
    ring = as_array(ring, "ring", ("n_ring",), dtype=np.int64)
    bad = np.flatnonzero((ring < 0) | (ring >= len(vertices)))
    if len(bad) or len(ring) == 0:
        what = (
            f"ring[{bad[0]}] = {ring[bad[0]]} is not a vertex index"
            if len(bad)
            else "ring is empty"
        )
        raise ValueError(f"{what}: expected indices 0 <= i < n_vertices = {len(vertices)}")
    offsets = vertices[ring] - as_array(center, "center", (3,))
    if axis is not None:
        axis = as_array(axis, "axis", (3,))
        length = np.linalg.norm(axis)
        if length == 0:
            raise ValueError("axis must be a non-zero direction, got [0, 0, 0]")
        axis = axis / length
        offsets = offsets - np.outer(offsets @ axis, axis)
    return float(np.linalg.norm(offsets, axis=1).mean())

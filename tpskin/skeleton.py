"""The animation skeleton: a hierarchy of frames (the lecture's *repères hiérarchiques*).

A skeleton is three plain arrays, see ``docs/conventions.md``:

* ``parents``, shape ``(n_bones,)``: the index of each bone's parent, ``-1`` for a root, every
  parent listed before its children (so ``parents[i] < i``);
* ``bind_frames``, shape ``(n_bones, 4, 4)``: the world frame ``T_i(0)`` of every bone in the
  *bind pose* (the pose in which the mesh was modelled): origin at the bone's joint, x-axis along
  the bone;
* ``tails``, shape ``(n_bones, 3)``: where each bone ends (its child's joint, or a tip for a leaf).

Posing the skeleton means choosing one local rotation ``R_i`` per joint; `forward_kinematics` turns
them into world frames ``T_i(t)`` and `skinning_transforms` into the matrices ``T_i(t) T_i(0)^-1``
that `tpskin.linear_blend_skinning` and `tpskin.dual_quaternion_skinning` apply to the mesh.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ._validate import (
    as_array,
    as_parents,
    as_points,
    as_transforms,
    check_affine,
    check_rigid,
    readonly_copy,
)
from .rotations import rigid_inverse

__all__ = [
    "Skeleton",
    "forward_kinematics",
    "forward_kinematics_loop",
    "skinning_transforms",
    "skinning_transforms_loop",
]


# ----------------------------------------------------------------------------------------------
# validation helpers
# ----------------------------------------------------------------------------------------------


def _as_local_rotations(local_rotations, n_bones):
    """Validate ``(..., n_bones, 3, 3)`` or ``(..., n_bones, 4, 4)``; return 4x4 matrices."""
    try:
        arr = np.array(local_rotations, dtype=np.float64, copy=True)
    except (TypeError, ValueError) as exc:
        raise ValueError(
            f"local_rotations must be an array of shape (n_bones, 3, 3): {exc}"
        ) from None
    if arr.ndim < 3 or arr.shape[-3] != n_bones or arr.shape[-2:] not in {(3, 3), (4, 4)}:
        raise ValueError(
            f"local_rotations must have shape (n_bones, 3, 3) or (n_bones, 4, 4) with "
            f"n_bones = {n_bones} (optionally with leading batch axes), got {arr.shape}"
        )
    if not np.all(np.isfinite(arr)):
        bad = tuple(int(i) for i in np.argwhere(~np.isfinite(arr))[0])
        raise ValueError(f"local_rotations must be finite, got {arr[bad]} at index {bad}")
    if arr.shape[-1] == 3:
        out = np.zeros(arr.shape[:-2] + (4, 4))
        out[..., :3, :3] = arr
        out[..., 3, 3] = 1.0
        return out
    check_affine(arr, "local_rotations")
    return arr


# ----------------------------------------------------------------------------------------------
# forward kinematics
# ----------------------------------------------------------------------------------------------


def forward_kinematics(parents, local_frames, local_rotations):
    """World frames ``T_i(t)`` of a posed skeleton (the lecture's hierarchical transformations).

    Parameters
    ----------
    parents : array_like, shape (n_bones,)
        Parent of each bone, ``-1`` for a root, parents listed before their children.
    local_frames : array_like, shape (n_bones, 4, 4)
        Bind-pose frame of each bone expressed in its parent's frame,
        ``L_i = T_parent(0)^-1 T_i(0)`` (in the world for a root): `Skeleton.local_frames`.
    local_rotations : array_like, shape (n_bones, 3, 3) or (n_bones, 4, 4)
        The pose: one rotation per joint, expressed in the joint's own frame (so a rotation about
        the local x-axis twists the bone about itself). 4x4 matrices may carry a translation too,
        e.g. to move the root. Leading batch axes ``(..., n_bones, 3, 3)`` pose several frames of an
        animation at once.

    Returns
    -------
    world_frames : ndarray, shape (..., n_bones, 4, 4)
        ``T_i(t)``; with identity rotations this is the bind pose ``T_i(0)``.

    Raises
    ------
    ValueError
        When a shape is wrong or a parent is listed after its child.

    Notes
    -----
    The recursion implemented is, with ``p`` the parent of ``i`` and ``T_{-1} = I``,

    .. math:: T_i(t) = T_p(t)\\, L_i\\, R_i(t), \\qquad L_i = T_p(0)^{-1} T_i(0).

    It is the lecture's product ``T_i = prod_k M_k R_k M_k^-1``: write ``M_k = T_k(0)`` (the bind
    frame of joint ``k`` in the world). The skinning transform ``S_i = T_i(t) T_i(0)^-1`` then
    satisfies

    .. math:: S_i = T_p(t) L_i R_i L_i^{-1} T_p(0)^{-1}
              = S_p \\, (T_p(0) L_i) R_i (T_p(0) L_i)^{-1} = S_p\\, M_i R_i M_i^{-1},

    so ``S_i = M_0 R_0 M_0^-1 M_1 R_1 M_1^-1 ... M_i R_i M_i^-1`` along the chain from the root to
    ``i``: each factor *moves joint k to the origin, rotates, moves it back* (the lecture's
    ``T R T^-1``). The lecture's matrices are therefore the skinning transforms
    (`skinning_transforms`), and the world frames are ``T_i(t) = S_i T_i(0)``. We compose local
    frames because it needs no inverse, and it is what file formats store (COLLADA ``<joint>`` /
    glTF nodes give each joint's transform relative to its parent). Note: the lecture's slide
    writes ``T_2 = T_1 M_2 R_2 T_1^-1``, a typo for ``T_1 M_2 R_2 M_2^-1``.

    Bones of equal depth are composed together (one batched matrix product per level of the tree);
    `forward_kinematics_loop` is the one-bone-at-a-time version the notebook exercise asks for.

    Examples
    --------
    A two-bone arm along x with the elbow at x = 1; bending the elbow by 90 degrees about z moves
    the forearm's frame there and points its x-axis along y:

    >>> import numpy as np
    >>> from tpskin.rotations import rotation_matrix
    >>> skeleton = Skeleton.from_joints(
    ...     ["upper", "fore"], [-1, 0], [[0, 0, 0], [1, 0, 0]], tips={"fore": [2, 0, 0]}
    ... )
    >>> rotations = np.stack([np.eye(3), rotation_matrix([0, 0, 1], np.pi / 2)])
    >>> world = forward_kinematics(skeleton.parents, skeleton.local_frames, rotations)
    >>> np.round(world[1, :3, 3], 12).tolist(), np.round(world[1, :3, 0], 12).tolist()
    ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    """
    parents = as_parents(parents)
    n_bones = len(parents)
    local_frames = as_transforms(local_frames, "local_frames", sizes={"n_bones": n_bones})
    rotations = _as_local_rotations(local_rotations, n_bones)
    return _chain(parents, local_frames @ rotations)  # L_i R_i, shape (..., n_bones, 4, 4)


def _chain(parents, offsets):
    """``T_i = T_p L_i R_i`` down the tree, for checked parents and the products ``L_i R_i``."""
    n_bones = len(parents)
    world = np.zeros_like(offsets)
    depth = np.zeros(n_bones, dtype=np.int64)
    for i, p in enumerate(parents):
        depth[i] = 0 if p < 0 else depth[p] + 1
    for level in range(int(depth.max(initial=-1)) + 1):
        bones = np.flatnonzero(depth == level)
        if level == 0:
            world[..., bones, :, :] = offsets[..., bones, :, :]
        else:
            world[..., bones, :, :] = world[..., parents[bones], :, :] @ offsets[..., bones, :, :]
    return world


def forward_kinematics_loop(parents, local_frames, local_rotations):
    """`forward_kinematics` one bone at a time, parents first: ``T_i = T_parent L_i R_i``.

    The loop the chapter 05 exercise asks for, and the reference for the batched version.
    Parameters and result as in `forward_kinematics` (one pose, no batch axes).

    Examples
    --------
    >>> import numpy as np
    >>> skeleton = Skeleton.from_joints(["a", "b"], [-1, 0], [[0, 0, 0], [1, 0, 0]], tips={"b": [2, 0, 0]})
    >>> rotations = np.stack([np.eye(3), np.eye(3)])
    >>> bool(np.allclose(forward_kinematics_loop(skeleton.parents, skeleton.local_frames, rotations),
    ...                  forward_kinematics(skeleton.parents, skeleton.local_frames, rotations)))
    True
    """
    parents = as_parents(parents)
    local_frames = as_transforms(local_frames, "local_frames", sizes={"n_bones": len(parents)})
    rotations = _as_local_rotations(local_rotations, len(parents))
    world = []
    for i, p in enumerate(parents):
        parent_frame = np.eye(4) if p < 0 else world[p]
        world.append(parent_frame @ local_frames[i] @ rotations[i])
    return np.array(world).reshape(len(parents), 4, 4)


def skinning_transforms_loop(parents, bind_frames, local_rotations):
    """The lecture's formula literally: ``T_i = prod_k M_k R_k M_k^-1`` over the chain root .. i.

    One bone at a time, parents first: ``S_i = S_parent M_i R_i M_i^-1`` with ``M_i = T_i(0)``,
    each factor moving joint ``i`` to the origin, rotating, moving it back (``T R T^-1``). Equals
    ``skinning_transforms(forward_kinematics(...), bind_frames)``; the chapter 05 exercise
    ``pose_transforms`` asks for it.

    Parameters
    ----------
    parents : array_like of int, shape (n_bones,)
        Parent of each bone, ``-1`` for a root, parents listed before their children.
    bind_frames : array_like, shape (n_bones, 4, 4)
        The world frames of the bind pose, ``M_i = T_i(0)``.
    local_rotations : array_like, shape (n_bones, 3, 3) or (n_bones, 4, 4)
        ``R_i``, one rotation per joint in the joint's own frame (as for `forward_kinematics`).

    Returns
    -------
    ndarray, shape (n_bones, 4, 4)
        The skinning transforms ``T_i(t) T_i(0)^-1``: identities in the bind pose.

    Raises
    ------
    ValueError
        When a shape is wrong or a parent is listed after its child.

    Notes
    -----
    The slide's ``T_0 = R_0, T_1 = T_0 M_1 R_1 M_1^-1, ..., T_i = prod_{k=0}^{i} M_k R_k M_k^-1``
    numbers one chain from the root (whose ``M_0 = I``); on a branched skeleton the product runs
    over the ancestors of ``i`` and ``i``, root first, not over the bones ``0 .. i``. Between two
    factors ``M_p^-1 M_k = L_k`` (the local frame), so the product telescopes to
    ``L_0 R_0 L_1 R_1 ... L_i R_i M_i^-1 = T_i(t) T_i(0)^-1`` (see `forward_kinematics`).

    Examples
    --------
    The bind pose (no rotation) moves nothing:

    >>> import numpy as np
    >>> frames = np.stack([np.eye(4), np.eye(4)])
    >>> frames[1, 0, 3] = 1.0
    >>> bool(np.allclose(skinning_transforms_loop([-1, 0], frames, np.stack([np.eye(3)] * 2)), np.eye(4)))
    True

    A quarter turn of the second joint (at x = 1) about z turns the point x = 2 about that joint:

    >>> from tpskin.rotations import rotation_matrix
    >>> rotations = np.stack([np.eye(3), rotation_matrix([0, 0, 1], np.pi / 2)])
    >>> T = skinning_transforms_loop([-1, 0], frames, rotations)
    >>> np.round(T[1] @ [2.0, 0.0, 0.0, 1.0], 12) + 0.0
    array([1., 1., 0., 1.])
    """
    parents = as_parents(parents)
    bind_frames = as_transforms(bind_frames, "bind_frames", sizes={"n_bones": len(parents)})
    rotations = _as_local_rotations(local_rotations, len(parents))
    out = []
    for i, p in enumerate(parents):
        m = bind_frames[i]
        about_joint = (
            m @ rotations[i] @ np.linalg.inv(m)
        )  # move joint i to the origin, rotate, move back
        out.append(about_joint if p < 0 else out[p] @ about_joint)
    return np.array(out).reshape(len(parents), 4, 4)


def skinning_transforms(world_frames, bind_frames):
    """The matrices that move the mesh: ``T_i(t) T_i(0)^-1`` for every bone.

    Parameters
    ----------
    world_frames : array_like, shape (..., n_bones, 4, 4)
        Posed frames ``T_i(t)`` (from `forward_kinematics`).
    bind_frames : array_like, shape (n_bones, 4, 4)
        Rigid bind-pose frames ``T_i(0)``.

    Returns
    -------
    ndarray, shape (..., n_bones, 4, 4)
        ``world_frames @ inv(bind_frames)``: a vertex ``x(0)`` of the bind pose bound to bone ``i``
        goes to ``T_i(t) T_i(0)^-1 x(0)`` (the lecture's rigid skinning). Identity in the bind pose.

    Raises
    ------
    ValueError
        When shapes disagree or a bind frame is not rigid.

    Notes
    -----
    ``T_i(0)^-1`` takes a point from world coordinates to bone ``i``'s local coordinates, in which
    it stays fixed while the bone moves; ``T_i(t)`` takes it back to the world. The inverse of a
    rigid frame is computed exactly as ``[R^T, -R^T t]`` (`tpskin.rigid_inverse`).

    Examples
    --------
    >>> import numpy as np
    >>> bind = np.stack([np.eye(4), np.eye(4)])
    >>> bind[1, :3, 3] = [1.0, 0.0, 0.0]
    >>> bool(np.allclose(skinning_transforms(bind, bind), np.eye(4)))
    True
    """
    bind = as_transforms(bind_frames, "bind_frames")
    check_rigid(bind, "bind_frames")
    try:
        world = np.array(world_frames, dtype=np.float64, copy=True)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"world_frames must be an array of shape (n_bones, 4, 4): {exc}") from None
    if world.ndim < 3 or world.shape[-3:] != bind.shape:
        raise ValueError(
            f"world_frames must have shape (n_bones, 4, 4) = {bind.shape} like bind_frames, "
            f"got {world.shape}"
        )
    return world @ rigid_inverse(bind)


# ----------------------------------------------------------------------------------------------
# the skeleton container
# ----------------------------------------------------------------------------------------------


def _frame_along(head, tail, name):
    """A right-handed frame at ``head`` whose x-axis points to ``tail``."""
    axis = tail - head
    length = float(np.linalg.norm(axis))
    if length <= 1e-12 * max(1.0, float(np.abs(head).max())):
        raise ValueError(
            f"bone {name!r} has zero length: its joint and its tail are both at {head.tolist()}; "
            "give it a tip (tips={...}) away from the joint"
        )
    x = axis / length
    helper = np.array([0.0, 0.0, 1.0]) if abs(x[2]) < 0.9 else np.array([0.0, 1.0, 0.0])
    z = helper - (helper @ x) * x
    z /= np.linalg.norm(z)
    y = np.cross(z, x)
    frame = np.eye(4)
    frame[:3, 0], frame[:3, 1], frame[:3, 2], frame[:3, 3] = x, y, z, head
    return frame


@dataclass(frozen=True, eq=False)
class Skeleton:
    """A hierarchy of bones and its bind pose (the lecture's ``class Frame {R; Bind; father}``).

    Parameters
    ----------
    names : sequence of str, length n_bones
        Unique bone names (``"upper_arm"``, ``"forearm"``...).
    parents : array_like, shape (n_bones,)
        Parent of each bone, ``-1`` for a root, parents before children.
    bind_frames : array_like, shape (n_bones, 4, 4)
        Rigid world frame ``T_i(0)`` of each bone in the bind pose; its origin is the bone's joint.
    tails : array_like, shape (n_bones, 3)
        World position where each bone ends in the bind pose. A bone is the segment [joint, tail].

    Raises
    ------
    ValueError
        On inconsistent shapes, a parent listed after its child, a non-rigid frame, duplicate names,
        or a bone of zero length (the message names the bone).

    Notes
    -----
    The arrays are stored as read-only copies. Most skeletons are built with `Skeleton.from_joints`,
    which orients each frame so that its x-axis points along the bone; the lecture's ``Frame::R`` is
    then the pose (`pose`'s ``local_rotations``), ``Frame::Bind`` is ``bind_frames`` and ``father``
    is ``parents``.

    Examples
    --------
    >>> skeleton = Skeleton.from_joints(
    ...     ["upper", "fore"], [-1, 0], [[0, 0, 0], [1, 0, 0]], tips={"fore": [2, 0, 0]}
    ... )
    >>> skeleton.n_bones, skeleton.bone_lengths.tolist()
    (2, [1.0, 1.0])
    >>> skeleton.bone_segments()[1].tolist()  # forearm: from the elbow to the tip
    [[1.0, 0.0, 0.0], [2.0, 0.0, 0.0]]
    """

    names: tuple
    parents: np.ndarray
    bind_frames: np.ndarray
    tails: np.ndarray

    def __post_init__(self):
        names = tuple(str(n) for n in self.names)
        parents = as_parents(self.parents, len(names))
        sizes = {"n_bones": len(names)}
        bind = as_transforms(self.bind_frames, "bind_frames", sizes=sizes)
        check_rigid(bind, "bind_frames", names)
        tails = as_points(self.tails, "tails", sizes=sizes, count="n_bones")
        if len(set(names)) != len(names):
            dup = sorted({n for n in names if names.count(n) > 1})
            raise ValueError(f"bone names must be unique, got duplicates {dup}")
        heads = bind[:, :3, 3]
        lengths = np.linalg.norm(tails - heads, axis=1)
        scale = max(1.0, float(np.abs(heads).max(initial=0.0)))
        for i in np.flatnonzero(lengths <= 1e-12 * scale):
            raise ValueError(
                f"bone {names[i]!r} (index {i}) has zero length: its joint and its tail are "
                f"both at {heads[i].tolist()}"
            )
        object.__setattr__(self, "names", names)
        object.__setattr__(self, "parents", readonly_copy(parents))
        object.__setattr__(self, "bind_frames", readonly_copy(bind))
        object.__setattr__(self, "tails", readonly_copy(tails))

    @classmethod
    def from_joints(cls, names, parents, positions, *, tips=None):
        """Build a skeleton from joint positions, each frame's x-axis along its bone.

        Parameters
        ----------
        names : sequence of str, length n_bones
        parents : array_like, shape (n_bones,)
            ``-1`` for a root, parents before children.
        positions : array_like, shape (n_bones, 3)
            World position of each bone's joint (where it rotates) in the bind pose.
        tips : dict of str to array_like (3,), optional
            Where a bone ends. Required for every leaf bone (it has no child joint to point to); for
            a bone with several children it overrides the default, the first child's joint.

        Returns
        -------
        Skeleton

        Raises
        ------
        ValueError
            For a leaf without a tip, an unknown name in ``tips``, or a zero-length bone (named).

        Notes
        -----
        The frame of bone ``i`` has its origin at ``positions[i]``, its x-axis
        ``(tail - joint) / length``, its z-axis the world z made perpendicular to x (the world y
        when the bone is nearly vertical) and ``y = z x x`` (right-handed). A bone along +x
        therefore gets the identity rotation.

        Examples
        --------
        >>> import numpy as np
        >>> s = Skeleton.from_joints(
        ...     ["root", "up"], [-1, 0], [[0, 0, 0], [0, 0, 1]], tips={"up": [0, 0, 3]}
        ... )
        >>> np.round(s.bind_frames[0, :3, 0], 12).tolist()  # the root points up, to its child
        [0.0, 0.0, 1.0]
        """
        names = tuple(str(n) for n in names)
        parents = as_parents(parents, len(names))
        positions = as_points(
            positions, "positions", sizes={"n_bones": len(names)}, count="n_bones"
        )
        tips = dict(tips or {})
        unknown = sorted(set(map(str, tips)) - set(names))
        if unknown:
            raise ValueError(f"tips names unknown bones {unknown}; the bones are {list(names)}")
        tails = np.zeros_like(positions)
        for i, name in enumerate(names):
            children = np.flatnonzero(parents == i)
            if name in tips:
                tails[i] = as_array(tips[name], f"tips[{name!r}]", (3,))
            elif len(children):
                tails[i] = positions[children[0]]
            else:
                raise ValueError(
                    f"bone {name!r} is a leaf (no child joint): give its end in "
                    f"tips={{{name!r}: [x, y, z]}}"
                )
        frames = np.stack(
            [_frame_along(positions[i], tails[i], names[i]) for i in range(len(names))]
        )
        return cls(names, parents, frames.reshape(len(names), 4, 4), tails)

    # --- sizes and look-ups ------------------------------------------------------------------

    @property
    def n_bones(self) -> int:
        return len(self.names)

    def index(self, name) -> int:
        """The index of the bone called ``name``."""
        try:
            return self.names.index(str(name))
        except ValueError:
            raise ValueError(f"no bone named {name!r}; the bones are {list(self.names)}") from None

    def children(self, bone) -> list:
        """Indices of the children of ``bone`` (an index or a name)."""
        i = self.index(bone) if isinstance(bone, str) else int(bone)
        return [int(c) for c in np.flatnonzero(self.parents == i)]

    # --- bind pose ---------------------------------------------------------------------------

    @property
    def joints(self) -> np.ndarray:
        """Joint positions in the bind pose, shape (n_bones, 3): the frames' origins."""
        return self.bind_frames[:, :3, 3].copy()

    @property
    def bone_lengths(self) -> np.ndarray:
        """Length of each bone, shape (n_bones,)."""
        return np.linalg.norm(self.tails - self.bind_frames[:, :3, 3], axis=1)

    @property
    def local_frames(self) -> np.ndarray:
        """Bind frame of each bone in its parent's frame, ``T_parent(0)^-1 T_i(0)``.

        Shape (n_bones, 4, 4); for a root, its bind frame in the world.
        """
        return self._local_frames.copy()

    @cached_property
    def _local_frames(self) -> np.ndarray:
        """`local_frames`, computed once (the skeleton cannot change), read-only."""
        parent_frames = np.where(
            (self.parents >= 0)[:, None, None],
            self.bind_frames[np.maximum(self.parents, 0)],
            np.eye(4),
        )
        return readonly_copy(rigid_inverse(parent_frames) @ self.bind_frames)

    @cached_property
    def _bind_inverse(self) -> np.ndarray:
        """``T_i(0)^-1`` of every bone, computed once, read-only."""
        return readonly_copy(rigid_inverse(self.bind_frames))

    def bone_segments(self, world_frames=None) -> np.ndarray:
        """Each bone as a segment [A, B], shape (n_bones, 2, 3): A at the joint, B at the tail.

        Parameters
        ----------
        world_frames : array_like, shape (n_bones, 4, 4), optional
            A pose from `pose`; the bind pose when omitted.

        Returns
        -------
        ndarray, shape (n_bones, 2, 3)
            ``segments[i, 0]`` the joint, ``segments[i, 1]`` the tail (the child's joint or the
            tip), the input of `tpskin.point_segment_distance` and
            `tpskin.inverse_distance_weights`.
        """
        if world_frames is None:
            return np.stack([self.bind_frames[:, :3, 3], self.tails], axis=1)
        world = as_transforms(world_frames, "world_frames", sizes={"n_bones": self.n_bones})
        moved = world @ self._bind_inverse  # skinning_transforms: the tail rides with its bone
        tails = np.einsum("bij,bj->bi", moved[:, :3, :3], self.tails) + moved[:, :3, 3]
        return np.stack([world[:, :3, 3], tails], axis=1)

    # --- posing ------------------------------------------------------------------------------

    def rest_pose(self) -> np.ndarray:
        """Identity local rotations, shape (n_bones, 3, 3): the pose that gives the bind pose."""
        return np.tile(np.eye(3), (self.n_bones, 1, 1))

    def pose(self, local_rotations) -> np.ndarray:
        """World frames ``T_i(t)`` for the given local rotations (see `forward_kinematics`)."""
        rotations = _as_local_rotations(local_rotations, self.n_bones)
        return _chain(self.parents, self._local_frames @ rotations)

    def skinning_transforms(self, local_rotations) -> np.ndarray:
        """``T_i(t) T_i(0)^-1`` for the given local rotations, shape (..., n_bones, 4, 4).

        Examples
        --------
        >>> import numpy as np
        >>> s = Skeleton.from_joints(["a", "b"], [-1, 0], [[0, 0, 0], [1, 0, 0]],
        ...                          tips={"b": [2, 0, 0]})
        >>> bool(np.allclose(s.skinning_transforms(s.rest_pose()), np.eye(4)))  # identity
        True
        """
        return self.pose(local_rotations) @ self._bind_inverse  # skinning_transforms, checked once

    def __repr__(self) -> str:
        pairs = zip(self.names, self.parents, strict=True)
        tree = ", ".join(f"{n}" if p < 0 else f"{n}<-{self.names[p]}" for n, p in pairs)
        return f"Skeleton({self.n_bones} bones: {tree})"

"""The node hierarchy of a glTF file and its animation: ``G_node = G_parent T R S`` over time.

`_Rig` holds the nodes at rest and where the skeleton's bones sit among them, `_Channel` one
animated translation, rotation or scale with its interpolation (``STEP``, ``LINEAR``: slerp for
rotations, ``CUBICSPLINE``: Hermite), and `GLTFClip` a whole animation as a `tpskin.Clip` that runs
the hierarchy.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..animation import Clip
from ..quaternions import (
    quaternion_from_matrix,
    quaternion_normalize,
    quaternion_slerp,
    quaternion_to_matrix,
)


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

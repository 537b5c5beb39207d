"""A rigged, animated character: a mesh, its skeleton, its skinning weights and its clips.

The whole lecture in one object. The mesh is the bind pose (the pose in which it was modelled, the
lecture's ``x(0)``); the skeleton's frames in that pose are ``T_i(0)``; the weights say how much each
bone moves each vertex; a clip gives the local rotations ``R_i(t)``. Posing at time ``t`` is

1. the clip's local rotations and root translation at ``t`` (`tpskin.Clip`),
2. forward kinematics: the world frames ``T_i(t)`` and the skinning transforms
   ``T_i(t) T_i(0)^-1`` (`tpskin.Skeleton.skinning_transforms`),
3. skinning: rigid, linear blend (LBS) or dual quaternion (DQS) (`tpskin.skinning`).

`tpskin.assets.character` and `tpskin.assets.hand` return the kit's two characters.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from ._validate import as_time, readonly_copy
from .animation import Clip
from .mesh import Mesh
from .skeleton import Skeleton
from .skinning import dual_quaternion_skinning, linear_blend_skinning, rigid_skinning
from .weights import validate_weights

__all__ = ["Character", "HUMANOID_JOINTS", "SKINNING_METHODS"]

#: The skinning methods `Character.pose` knows.
SKINNING_METHODS = ("lbs", "dqs", "rigid")

_X, _Y, _Z = (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)
_MINUS_X, _MINUS_Y, _MINUS_Z = (-1.0, 0.0, 0.0), (0.0, -1.0, 0.0), (0.0, 0.0, -1.0)

#: The natural motions of the kit humanoid's joints (`tpskin.assets.character`: z up, facing -y,
#: its left at +x, T pose): ``motion: (bone, axis)``, the axis in the **world's** axes of the bind
#: pose, oriented so that a positive angle is the motion the name says (the clips are made the same
#: way: ``elbow_bend`` turns ``forearm_r`` about +z). Left and right are mirror images: the mirror
#: x -> -x keeps an axis along x and flips one along y or z.
HUMANOID_JOINTS = {
    "spine_bend": ("spine", _X),  # forwards
    "spine_side": ("spine", _Y),  # towards its left
    "spine_twist": ("chest", _Z),  # the chest turns to its left
    "neck_bend": ("neck", _X),  # the head nods forwards
    "head_turn": ("head", _Z),  # the head looks to its left
    **{
        f"{motion}_{side}": (f"{bone}_{side}", axis if side == "r" else mirror)
        for side in "lr"
        for motion, bone, axis, mirror in (
            ("shoulder_raise", "upper_arm", _Y, _MINUS_Y),  # the arm goes up
            ("shoulder_forward", "upper_arm", _Z, _MINUS_Z),  # the arm comes forwards
            ("elbow", "forearm", _Z, _MINUS_Z),  # the forearm bends forwards
            ("wrist", "hand", _Y, _MINUS_Y),  # the hand bends up (the back of the hand)
            ("wrist_twist", "hand", _X, _X),  # the hand turns about the forearm (candy wrapper)
            ("hip_forward", "thigh", _MINUS_X, _MINUS_X),  # the leg swings forwards
            ("hip_out", "thigh", _Y, _MINUS_Y),  # the leg goes out to its side
            ("knee", "shin", _X, _X),  # the shin bends backwards
            ("ankle", "foot", _X, _X),  # the toes go up
        )
    },
}


@dataclass(frozen=True, eq=False)
class Character:
    """A skinned character: bind-pose mesh, skeleton, sparse weights and named clips.

    Parameters
    ----------
    mesh : Mesh
        The bind pose, in world coordinates (stored as a copy).
    skeleton : Skeleton
        Its bind frames ``T_i(0)`` match the mesh.
    weights : tuple (bone_indices, bone_weights)
        Two ``(n_vertices, k)`` arrays (`tpskin.to_sparse`), each row summing to 1; stored as
        read-only copies.
    clips : mapping of str to Clip
        The animations, by name; the first one is the default of `pose`. Every clip may only animate
        bones of ``skeleton``.
    name : str, keyword-only
    joint_axes : mapping, keyword-only, optional
        The joints' natural motions for `rotations`, ``{motion: (bone, axis)}`` with the axis in the
        world's axes of the bind pose; by default the `HUMANOID_JOINTS` whose bones the skeleton
        has (all of them for the kit's humanoid, none for the hand). Stored as
        ``{motion: (bone, unit axis in the bone's own frame)}``.

    Raises
    ------
    ValueError
        When the weights do not match the mesh and the skeleton, a clip animates an unknown bone, a
        key of ``clips`` differs from that clip's name, or a joint axis names an unknown bone.

    Examples
    --------
    A two-bone arm whose elbow bends by 90 degrees in one second; the tip of the forearm goes from
    (2, 0, 0) to (1, 1, 0):

    >>> import numpy as np
    >>> from tpskin import Clip, Mesh, Skeleton, rigid_weights, to_sparse
    >>> from tpskin.quaternions import quaternion_from_axis_angle
    >>> skeleton = Skeleton.from_joints(["upper", "fore"], [-1, 0], [[0, 0, 0], [1, 0, 0]],
    ...                                 tips={"fore": [2, 0, 0]})
    >>> mesh = Mesh([[0.5, 0, 0], [2, 0, 0], [1.5, 0.1, 0]], [[0, 1, 2]])
    >>> weights = to_sparse(rigid_weights(mesh.vertices, skeleton.bone_segments()), 2)
    >>> bend = Clip("bend", 1.0, {"fore": ([0, 1], quaternion_from_axis_angle([0, 0, 1], [0, np.pi / 2]))})
    >>> arm = Character(mesh, skeleton, weights, {"bend": bend})
    >>> np.round(arm.pose(1.0)[1], 12).tolist(), bool(np.allclose(arm.pose(0.0), mesh.vertices))
    ([1.0, 1.0, 0.0], True)
    """

    mesh: Mesh
    skeleton: Skeleton
    weights: tuple
    clips: Mapping
    name: str = field(default="character", kw_only=True)
    joint_axes: Mapping | None = field(default=None, kw_only=True)

    def __post_init__(self):
        if not isinstance(self.mesh, Mesh):
            raise ValueError(f"mesh must be a tpskin.Mesh, got {type(self.mesh).__name__}")
        if not isinstance(self.skeleton, Skeleton):
            raise ValueError(
                f"skeleton must be a tpskin.Skeleton, got {type(self.skeleton).__name__}"
            )
        if not isinstance(self.weights, tuple):
            raise ValueError(
                "weights must be the pair (bone_indices, bone_weights) of tpskin.to_sparse, got "
                f"{type(self.weights).__name__}"
            )
        idx, w = validate_weights(
            self.weights, n_vertices=self.mesh.n_vertices, n_bones=self.skeleton.n_bones
        )
        clips = {}
        for key, clip in dict(self.clips).items():
            if not isinstance(clip, Clip):
                raise ValueError(f"clips[{key!r}] must be a tpskin.Clip, got {type(clip).__name__}")
            if clip.name != key:
                raise ValueError(
                    f"clips[{key!r}] is a clip named {clip.name!r}: use its name as key"
                )
            clip.quaternions(0.0, self.skeleton.names)  # names only known bones
            clips[key] = clip
        object.__setattr__(self, "mesh", self.mesh.copy())
        object.__setattr__(self, "weights", (readonly_copy(idx), readonly_copy(w)))
        object.__setattr__(self, "clips", MappingProxyType(clips))
        object.__setattr__(self, "name", str(self.name))
        object.__setattr__(self, "joint_axes", self._local_axes(self.joint_axes))

    def _local_axes(self, joints):
        """``{motion: (bone, unit axis in the bone's own frame)}`` from ``{motion: (bone, world
        axis)}``; by default the `HUMANOID_JOINTS` whose bone this skeleton has."""
        if joints is None:
            joints = {m: jb for m, jb in HUMANOID_JOINTS.items() if jb[0] in self.skeleton.names}
        local = {}
        for motion, entry in dict(joints).items():
            try:
                bone, axis = entry
            except (TypeError, ValueError):
                raise ValueError(
                    f"joint_axes[{motion!r}] must be a pair (bone name, axis (3,)), got {entry!r}"
                ) from None
            if bone not in self.skeleton.names:
                raise ValueError(
                    f"joint_axes[{motion!r}] names the bone {bone!r}, which {self.name} does not "
                    f"have: expected one of {list(self.skeleton.names)}"
                )
            axis = np.asarray(axis, dtype=np.float64)
            if axis.shape != (3,) or not np.all(np.isfinite(axis)) or not np.any(axis):
                raise ValueError(
                    f"joint_axes[{motion!r}]: the axis must be 3 finite numbers, not all 0, got "
                    f"{axis.tolist()}"
                )
            frame = self.skeleton.bind_frames[self.skeleton.index(bone), :3, :3]
            local[str(motion)] = (bone, readonly_copy(frame.T @ (axis / np.linalg.norm(axis))))
        return MappingProxyType(local)

    # --- sizes --------------------------------------------------------------------------------

    @property
    def n_vertices(self) -> int:
        return self.mesh.n_vertices

    @property
    def n_bones(self) -> int:
        return self.skeleton.n_bones

    # --- clips ---------------------------------------------------------------------------------

    def clip(self, clip=None) -> Clip:
        """The clip called ``clip`` (the first one when ``None``); a `Clip` is returned as is.

        Raises
        ------
        ValueError
            For an unknown name (the message lists the known clips), or a character without clips.
        """
        if isinstance(clip, Clip):
            return clip
        if not self.clips:
            raise ValueError(f"{self.name} has no clips")
        if clip is None:
            return next(iter(self.clips.values()))
        if clip not in self.clips:
            raise ValueError(
                f"unknown clip {clip!r} for {self.name}: expected one of {list(self.clips)}"
            )
        return self.clips[clip]

    def local_rotations(self, t, clip=None) -> np.ndarray:
        """The clip's local rotations at time ``t``, shape (n_bones, 3, 3).

        A `tpskin.GLTFClip` (a glTF animation that moves or scales joints) gives (n_bones, 4, 4)
        local transforms instead; `world_frames` and `skinning_transforms` take either.
        """
        return self.clip(clip).local_rotations(t, self.skeleton.names)

    def rotations(self, angles=None, **degrees) -> np.ndarray:
        """Local rotations ``R_i`` from angles in degrees about the joints' natural axes.

        Parameters
        ----------
        angles : mapping of str to float, optional
            ``{motion: degrees}``, the motions of `joint_axes` (``"elbow_r"``, ``"knee_l"``...);
            the motions not given stay at 0.
        **degrees
            The same as keywords: ``body.rotations(elbow_r=90, knee_l=30)`` (what sliders give).

        Returns
        -------
        ndarray, shape (n_bones, 3, 3)
            The identity for every bone that no motion turns: the input of
            `tpskin.forward_kinematics` and `tpskin.skinning_transforms_loop` (a bone's rotation
            is in its own frame).

        Raises
        ------
        ValueError
            For an unknown motion (the known ones are listed) or an angle that is not a finite
            number.

        Notes
        -----
        A motion turns its bone by ``R(a, phi)`` about ``a``, the world axis of `HUMANOID_JOINTS`
        seen in the bone's bind frame, ``a = B^T n`` with ``B`` the bind frame's rotation (so that
        ``B^T R(n, phi) B = R(a, phi)``). Several motions of one bone are applied in the order of
        `joint_axes`, each after the ones before: ``R_i = R(a_2, phi_2) R(a_1, phi_1)``.

        Examples
        --------
        The right elbow bent by 90 degrees: the wrist comes forwards (-y), level with the elbow.

        >>> from tpskin import assets
        >>> body = assets.character()
        >>> frames = body.skeleton.pose(body.rotations(elbow_r=90))
        >>> wrist = frames[body.skeleton.index("hand_r"), :3, 3]
        >>> elbow = frames[body.skeleton.index("forearm_r"), :3, 3]
        >>> np.round(wrist - elbow, 6).tolist()
        [0.0, -0.25, 0.0]
        """
        from .rotations import rotation_matrix

        given = {**dict(angles or {}), **degrees}
        unknown = sorted(set(given) - set(self.joint_axes))
        if unknown:
            raise ValueError(
                f"unknown motion(s) {unknown} for {self.name}: expected some of "
                f"{list(self.joint_axes)}"
            )
        rotations = self.skeleton.rest_pose()
        for motion, (bone, axis) in self.joint_axes.items():
            if motion not in given:
                continue
            value = given[motion]
            try:
                phi = float(value)
            except (TypeError, ValueError):
                raise ValueError(f"{motion}: expected an angle in degrees, got {value!r}") from None
            if not np.isfinite(phi):
                raise ValueError(f"{motion}: expected a finite angle in degrees, got {phi}")
            i = self.skeleton.index(bone)
            rotations[i] = rotation_matrix(axis, np.radians(phi)) @ rotations[i]
        return rotations

    def local_transforms(self, t, clip=None) -> np.ndarray:
        """The clip's local transforms ``X_i(t)`` at time ``t``, shape (n_bones, 4, 4): the input of
        `tpskin.forward_kinematics`, the root's translation included (`tpskin.Clip.local_transforms`;
        a `tpskin.GLTFClip` gives the same)."""
        return self.clip(clip).local_transforms(t, self.skeleton)

    def world_frames(self, t, clip=None) -> np.ndarray:
        """The bones' world frames ``T_i(t)``, shape (n_bones, 4, 4), root translation included."""
        return self.skeleton.pose(self.local_transforms(t, clip))

    def skinning_transforms(self, t, clip=None) -> np.ndarray:
        """``T_i(t) T_i(0)^-1`` at time ``t`` of ``clip``, shape (n_bones, 4, 4).

        Notes
        -----
        The root's translation ``d(t)`` (world coordinates) moves every frame: ``T_i(t) =
        Trans(d) FK_i(R(t))``, so the skinning transforms are ``Trans(d) FK_i T_i(0)^-1``; the clip's
        `local_transforms` carry ``d`` in the root's local transform.
        """
        return self.skeleton.skinning_transforms(self.local_transforms(t, clip))

    def bone_segments(self, t=None, clip=None) -> np.ndarray:
        """Each bone as [joint, tail] at time ``t``, shape (n_bones, 2, 3); the bind pose for None."""
        if t is None:
            return self.skeleton.bone_segments()
        return self.skeleton.bone_segments(self.world_frames(t, clip))

    # --- skinning ------------------------------------------------------------------------------

    def deform(self, transforms, method="lbs") -> np.ndarray:
        """Skin the bind-pose mesh with given skinning transforms, shape (n_vertices, 3).

        Parameters
        ----------
        transforms : array_like, shape (n_bones, 4, 4)
            ``T_i(t) T_i(0)^-1``, e.g. from `skinning_transforms` or
            `tpskin.Skeleton.skinning_transforms`.
        method : {"lbs", "dqs", "rigid"}
            `tpskin.linear_blend_skinning`, `tpskin.dual_quaternion_skinning`, or
            `tpskin.rigid_skinning` (each vertex follows its largest-weight bone).
        """
        if method not in SKINNING_METHODS:
            raise ValueError(f"method must be one of {SKINNING_METHODS}, got {method!r}")
        vertices = self.mesh.vertices
        if method == "lbs":
            return linear_blend_skinning(vertices, self.weights, transforms)
        if method == "dqs":
            return dual_quaternion_skinning(vertices, self.weights, transforms)
        return rigid_skinning(vertices, self.weights, transforms)

    def pose(self, t, clip=None, method="lbs") -> np.ndarray:
        """World-space vertices at time ``t`` of ``clip``, shape (n_vertices, 3).

        Parameters
        ----------
        t : float
            Seconds; a looping clip wraps around, a clamped one holds its first / last pose
            (`tpskin.Clip.time`).
        clip : str or Clip, optional
            A name in `clips`; the first clip by default.
        method : {"lbs", "dqs", "rigid"}
            The skinning method, see `deform`.

        Raises
        ------
        ValueError
            For a non-finite ``t``, an unknown clip (the known ones are listed) or method.
        """
        as_time(t)
        if method not in SKINNING_METHODS:
            raise ValueError(f"method must be one of {SKINNING_METHODS}, got {method!r}")
        return self.deform(self.skinning_transforms(t, clip), method)

    def with_weights(self, weights) -> Character:
        """The same character with other weights (a ``(bone_indices, bone_weights)`` pair)."""
        return Character(
            self.mesh, self.skeleton, weights, self.clips, name=self.name, joint_axes=self._world()
        )

    def with_clips(self, clips) -> Character:
        """The same character with other clips (a mapping ``{name: Clip}``, or a list of clips)."""
        if not isinstance(clips, Mapping):
            clips = {clip.name: clip for clip in clips}
        return Character(
            self.mesh, self.skeleton, self.weights, clips, name=self.name, joint_axes=self._world()
        )

    def _world(self):
        """`joint_axes` back in the world's axes (what the constructor takes)."""
        frames = self.skeleton.bind_frames
        return {
            m: (b, frames[self.skeleton.index(b), :3, :3] @ a)
            for m, (b, a) in self.joint_axes.items()
        }

    def __repr__(self) -> str:
        return (
            f"Character({self.name!r}: {self.mesh.n_vertices} vertices, {self.mesh.n_faces} "
            f"triangles, {self.n_bones} bones, clips {list(self.clips)})"
        )

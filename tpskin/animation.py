"""Keyframe animation: the rotation angles of the skeleton as functions of time.

The lecture: *Animation = les angles des rotations de M dépendent du temps*. An animation channel is
a list of key times and key values (a COLLADA ``<animation>`` stores them in two ``<float_array>``);
between keys the value is interpolated (`interpolate_keyframes`, or the `Keyframes` object), angles
linearly and whole orientations as quaternions with slerp. The COLLADA format itself is read in
`tpskin.collada` (`tpskin.parse_collada_animation`); the lecture's excerpts stay here
(`LECTURE_ELBOW_ROTATE_Y`, `LECTURE_RIGHT_ARM`).

A `Clip` is a whole animation of a skeleton: one slerp channel of local rotations per animated bone
(the rotation ``R_i(t)`` of `tpskin.forward_kinematics`, as quaternions) and one channel for the
root's translation, with a duration and a choice between looping (a walk cycle) and clamping (a
gesture that ends in its last pose).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np
from scipy.interpolate import CubicSpline

from ._validate import as_array, as_time
from .quaternions import (
    quaternion_normalize,
    quaternion_slerp,
    quaternion_to_matrix,
)

__all__ = ["Keyframes", "Clip", "interpolate_keyframes"]

KINDS = ("linear", "step", "cubic", "slerp")


def __getattr__(name):
    """The COLLADA names that lived here before `tpskin.collada` took them (``tpskin.FORMER_HOMES``).

    ``from tpskin.animation import parse_collada_animation`` keeps working in a fresh interpreter:
    the package binds the moved names here when it loads its modules, so this module asks it to, and
    never imports `tpskin.collada` itself (which imports this module: that would be a circle).
    """
    if not name.startswith("_"):
        import tpskin

        tpskin.__all__  # noqa: B018  (loads every module, binding the moved names here)
        if name in globals():
            return globals()[name]
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


#: The channel shown in the lecture, as a COLLADA fragment (the elbow's rotation about y). The
#: lecture's excerpt is truncated: both arrays declare ``count="134"`` but list 28 times and 26
#: angles, so ``parse_collada_animation(LECTURE_ELBOW_ROTATE_Y)`` raises and ``strict=False`` keeps
#: the first 26 keys.
LECTURE_ELBOW_ROTATE_Y = """\
<animation id="ele_R_elbow_rotateY">
  <source id="ele_R_elbow_rotateY_ele_R_elbow_rotateY_ANGLE-input">
    <float_array id="ele_R_elbow_rotateY_ele_R_elbow_rotateY_ANGLE-input-array" count="134">
      0.040000 0.080000 0.120000 0.160000 0.200000 0.240000 0.280000 0.320000 0.360000
      0.400000 0.440000 0.480000 0.520000 0.560000 0.600000 0.640000 0.680000 0.720000
      0.760000 0.800000 0.840000 0.880000 0.920000 0.960000 1.000000 1.040000 1.080000
      1.120000
    </float_array>
  </source>
  <source id="ele_R_elbow_rotateY_ele_R_elbow_rotateY_ANGLE-output">
    <float_array id="ele_R_elbow_rotateY_ele_R_elbow_rotateY_ANGLE-output-array" count="134">
      0 -0.072670 -0.223444 -0.389830 -0.549435 -0.692583 -0.812962 -0.905247 -0.964565
      -0.985765 -0.985721 -0.985668 -0.985607 -0.985540 -0.961561 -0.887361 -0.755854
      -0.560878 -0.285142 -0.201935 -0.173549 -0.175789 -0.182313 -0.192826 -0.207032
      -0.224636
    </float_array>
  </source>
</animation>
"""

#: The lecture's slide *Animation* as it shows the right arm's ``<library_animations>``: four
#: channels, three of them collapsed by the XML viewer (``+ <animation id=...></animation>``, their
#: data is not on the slide) and the elbow's rotation about y unfolded (`LECTURE_ELBOW_ROTATE_Y`).
LECTURE_RIGHT_ARM = (
    "<library_animations>\n"
    '  <animation id="ele_R_shoulder_rotateY"></animation>\n'
    '  <animation id="ele_R_shoulder_rotateZ"></animation>\n'
    '  <animation id="ele_R_elbow_rotateX"></animation>\n'
    + "".join(f"  {line}\n" for line in LECTURE_ELBOW_ROTATE_Y.splitlines())
    + "</library_animations>\n"
)

#: The lecture's joints (``ele_R_...``) on the bones of `tpskin.assets.character`.
LECTURE_ARM_BONES = {"ele_R_shoulder": "upper_arm_r", "ele_R_elbow": "forearm_r"}


# ----------------------------------------------------------------------------------------------
# interpolation
# ----------------------------------------------------------------------------------------------


def _as_keys(times, values, kind):
    if kind not in KINDS:
        raise ValueError(f"kind must be one of {KINDS}, got {kind!r}")
    times = as_array(times, "times", ("n_keys",))
    if len(times) == 0:
        raise ValueError("times must hold at least one key, got an empty array")
    steps = np.diff(times)
    if np.any(steps <= 0):
        i = int(np.flatnonzero(steps <= 0)[0])
        raise ValueError(
            f"times must increase strictly, got times[{i}] = {times[i]} >= "
            f"times[{i + 1}] = {times[i + 1]}"
        )
    try:
        values = np.array(values, dtype=np.float64, copy=True)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"values must be a numeric array of shape (n_keys, ...): {exc}") from None
    if values.ndim == 0 or len(values) != len(times):
        raise ValueError(
            f"values must have shape (n_keys, ...) with n_keys = {len(times)} (one value per key "
            f"time), got {values.shape}"
        )
    if not np.all(np.isfinite(values)):
        raise ValueError("values must be finite")
    if kind == "slerp":
        if values.shape[1:] != (4,):
            raise ValueError(
                "slerp keyframes must be quaternions of shape (n_keys, 4) [w, x, y, z], "
                f"got {values.shape}"
            )
        if np.any(np.linalg.norm(values, axis=1) < 1e-12):
            raise ValueError("slerp keyframes must be non-zero quaternions")
        values = quaternion_normalize(values)
    return times, values


def interpolate_keyframes(times, values, t, *, kind="linear"):
    """Value of an animation channel at time(s) ``t``, constant before the first and after the last.

    Parameters
    ----------
    times : array_like, shape (n_keys,)
        Strictly increasing key times (seconds).
    values : array_like, shape (n_keys, ...)
        One value per key: angles ``(n_keys,)``, positions ``(n_keys, 3)``, quaternions ``(n_keys,
        4)``...
    t : float or array_like
        Query time(s).
    kind : {"linear", "step", "cubic", "slerp"}, optional
        ``"linear"``: straight line between neighbouring keys (COLLADA ``LINEAR``); ``"step"``: the
        value of the last key at or before ``t`` (``STEP``); ``"cubic"``: a natural cubic spline
        through all keys (C2, may overshoot); ``"slerp"``: unit quaternions ``[w, x, y, z]``
        interpolated along the great circle (`tpskin.quaternion_slerp`), the short way.

    Returns
    -------
    ndarray, shape ``np.shape(t) + values.shape[1:]``

    Raises
    ------
    ValueError
        For unsorted times, a value count that differs from the time count, or an unknown ``kind``.

    Notes
    -----
    With ``t_k <= t < t_{k+1}`` and ``u = (t - t_k) / (t_{k+1} - t_k)``, linear interpolation is ``v
    = (1 - u) v_k + u v_{k+1}``, and slerp is ``q = sin((1 - u) Omega) / sin Omega q_k + sin(u
    Omega) / sin Omega q_{k+1}`` with ``cos Omega = q_k . q_{k+1}``. Interpolating rotation
    *matrices* linearly would not give rotations (the lecture's ``R1 + R2 != R``); interpolating
    angles about one fixed axis, or quaternions, does.

    Examples
    --------
    >>> interpolate_keyframes([0.0, 1.0, 2.0], [0.0, 10.0, 0.0], [-1.0, 0.25, 1.5, 9.0]).tolist()
    [0.0, 2.5, 5.0, 0.0]
    >>> interpolate_keyframes([0.0, 1.0], [0.0, 10.0], 0.99, kind="step").tolist()
    0.0
    """
    times, values = _as_keys(times, values, kind)
    return _interpolate(times, values, t, kind)


def _segment(times, t):
    """The key ``k`` that starts the segment of each time ``t`` (clamped to the keys) and the
    fraction ``u`` of the way to key ``k + 1``, for checked key times (at least two keys)."""
    k = np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 2)
    return k, (t - times[k]) / (times[k + 1] - times[k])


def _interpolate(times, values, t, kind):
    """`interpolate_keyframes` on keys already checked by `_as_keys` (a `Keyframes`' own)."""
    t = np.array(t, dtype=np.float64, copy=True)
    if not np.all(np.isfinite(t)):
        raise ValueError("t must be finite")
    shape = t.shape
    t = np.clip(t.ravel(), times[0], times[-1])
    n_keys = len(times)
    if n_keys == 1:
        return np.broadcast_to(values[0], shape + values.shape[1:]).copy()
    if kind == "cubic":
        out = CubicSpline(times, values, axis=0, bc_type="natural")(t)
        return out.reshape(shape + values.shape[1:])
    if kind == "step":
        k = np.searchsorted(times, t, side="right") - 1
        return values[k].reshape(shape + values.shape[1:])
    k, u = _segment(times, t)
    if kind == "slerp":
        out = quaternion_slerp(values[k], values[k + 1], u)
    else:
        u = u.reshape((-1,) + (1,) * (values.ndim - 1))
        out = (1.0 - u) * values[k] + u * values[k + 1]
    return np.asarray(out, dtype=np.float64).reshape(shape + values.shape[1:])


@dataclass(frozen=True, eq=False)
class Keyframes:
    """An animation channel: key times, key values and how to interpolate between them.

    Parameters
    ----------
    times : array_like, shape (n_keys,)
        Strictly increasing.
    values : array_like, shape (n_keys, ...)
    kind : {"linear", "step", "cubic", "slerp"}, optional
        See `interpolate_keyframes`.

    Examples
    --------
    >>> import numpy as np
    >>> elbow = Keyframes([0.0, 1.0], np.radians([0.0, 90.0]))
    >>> round(float(np.degrees(elbow(0.5))), 9), elbow.duration
    (45.0, 1.0)
    """

    times: np.ndarray
    values: np.ndarray
    kind: str = "linear"

    def __post_init__(self):
        times, values = _as_keys(self.times, self.values, self.kind)
        times.flags.writeable = False
        values.flags.writeable = False
        object.__setattr__(self, "times", times)
        object.__setattr__(self, "values", values)

    @property
    def n_keys(self) -> int:
        return len(self.times)

    @property
    def start(self) -> float:
        return float(self.times[0])

    @property
    def end(self) -> float:
        return float(self.times[-1])

    @property
    def duration(self) -> float:
        return self.end - self.start

    def __call__(self, t):
        """The interpolated value at time(s) ``t`` (clamped to ``[start, end]``)."""
        return _interpolate(self.times, self.values, t, self.kind)

    def __repr__(self) -> str:
        span = f"t in [{self.start:g}, {self.end:g}]"
        return f"Keyframes({self.n_keys} keys, {span}, kind={self.kind!r})"


# ----------------------------------------------------------------------------------------------
# clips: a skeleton's animation
# ----------------------------------------------------------------------------------------------

#: How far the first and last keys of a looping channel may differ (same value, or q and -q).
LOOP_TOL = 1e-9


def _as_channel(channel, where, kind):
    if isinstance(channel, Keyframes):
        keys = channel
    else:
        try:
            times, values = channel
        except (TypeError, ValueError):
            raise ValueError(
                f"{where} must be a Keyframes or a pair (times, values), got {type(channel).__name__}"
            ) from None
        keys = Keyframes(times, values, kind=kind)
    return keys


@dataclass(frozen=True, eq=False)
class Clip:
    """An animation of a skeleton: per-bone rotation channels and the root's translation over time.

    Parameters
    ----------
    name : str
    duration : float
        Length in seconds (> 0). Every key lies in ``[0, duration]``.
    rotations : mapping of str to Keyframes or (times, quaternions)
        For each animated bone (by name), its local rotation ``R_i(t)`` (`tpskin.forward_kinematics`,
        in the joint's own frame) as unit quaternions ``[w, x, y, z]``, shape ``(n_keys, 4)``,
        interpolated with slerp (``kind="slerp"``). Bones without a channel keep the identity (their
        bind pose relative to their parent).
    translation : Keyframes or (times, values), optional
        The root's displacement from its bind position, in world coordinates, shape ``(n_keys,
        3)`` (``kind="linear"`` for a pair; ``"cubic"`` or ``"step"`` Keyframes also work). No
        displacement when omitted.
    loop : bool, keyword-only
        ``True``: the clip repeats, time ``t`` is read as ``t mod duration`` (a walk cycle). Then
        every channel must have a key at 0 and a key at ``duration`` holding the same value (the
        cycle closes; ``q`` and ``-q`` count as the same rotation). ``False`` (default): the clip is
        *clamped*, before 0 it shows its first pose and after ``duration`` its last.

    Raises
    ------
    ValueError
        For a non-positive duration, a channel that is not a quaternion channel, keys outside
        ``[0, duration]``, or a looping channel that does not close.

    Notes
    -----
    At time ``t`` the pose is ``R_i = slerp(q_k, q_{k+1}, u)`` between the keys around ``t``
    (`interpolate_keyframes`), turned into matrices for `tpskin.forward_kinematics`. Slerp, not a
    linear blend of matrices: ``R1 + R2`` is not a rotation (the lecture's *interpolation des
    transformations*).

    Examples
    --------
    An elbow that bends by 90 degrees about z in one second, then holds:

    >>> import numpy as np
    >>> from tpskin.quaternions import quaternion_from_axis_angle
    >>> bend = quaternion_from_axis_angle([0, 0, 1], np.radians([0.0, 90.0]))
    >>> clip = Clip("bend", 2.0, {"fore": ([0.0, 1.0], bend)})
    >>> R = clip.local_rotations(0.5, ["upper", "fore"])
    >>> R.shape, np.round(R[1] @ [1, 0, 0], 12).tolist()  # half way: 45 degrees
    ((2, 3, 3), [0.707106781187, 0.707106781187, 0.0])
    >>> bool(np.allclose(clip.local_rotations(5.0, ["upper", "fore"])[1] @ [1, 0, 0], [0, 1, 0]))
    True
    """

    name: str
    duration: float
    rotations: Mapping = None
    translation: Keyframes | None = None
    loop: bool = field(default=False, kw_only=True)

    def __post_init__(self):
        name = str(self.name)
        try:
            duration = float(self.duration)
        except (TypeError, ValueError):
            raise ValueError(
                f"clip {name!r}: duration must be a number, got {self.duration!r}"
            ) from None
        if not (np.isfinite(duration) and duration > 0):
            raise ValueError(f"clip {name!r}: duration must be positive, got {duration}")
        if not isinstance(self.loop, (bool, np.bool_)):
            raise ValueError(f"clip {name!r}: loop must be True or False, got {self.loop!r}")
        rotations = {}
        for bone, channel in dict(self.rotations or {}).items():
            where = f"clip {name!r}, rotations[{bone!r}]"
            keys = _as_channel(channel, where, "slerp")
            if keys.kind != "slerp":
                raise ValueError(
                    f"{where} must be a slerp channel of quaternions, got kind {keys.kind!r}"
                )
            rotations[str(bone)] = self._checked(keys, where, duration, np.dot)
        translation = self.translation
        if translation is not None:
            where = f"clip {name!r}, translation"
            translation = _as_channel(translation, where, "linear")
            if translation.values.shape[1:] != (3,) or translation.kind == "slerp":
                raise ValueError(
                    f"{where} must hold displacements of shape (n_keys, 3), got "
                    f"{translation.values.shape} (kind {translation.kind!r})"
                )
            translation = self._checked(translation, where, duration, None)
        object.__setattr__(self, "name", name)
        object.__setattr__(self, "duration", duration)
        object.__setattr__(self, "rotations", MappingProxyType(rotations))
        object.__setattr__(self, "translation", translation)
        object.__setattr__(self, "loop", bool(self.loop))

    def _checked(self, keys, where, duration, dot):
        span = duration * 1e-12
        if keys.start < -span or keys.end > duration + span:
            raise ValueError(
                f"{where}: keys must lie in [0, duration] = [0, {duration:g}] s, got "
                f"[{keys.start:g}, {keys.end:g}]"
            )
        if self.loop:
            first, last = keys.values[0], keys.values[-1]
            closes = keys.start <= span and keys.end >= duration - span
            if dot is not None:  # q and -q: the same rotation
                gap = 1.0 - abs(float(dot(first, last)))
            else:
                gap = float(np.abs(first - last).max())
            if not closes or gap > LOOP_TOL:
                raise ValueError(
                    f"{where}: a looping clip needs keys at 0 and at duration = {duration:g} s "
                    f"with the same value, got keys over [{keys.start:g}, {keys.end:g}] s, first "
                    f"{first.tolist()} and last {last.tolist()}"
                )
        return keys

    # --- time --------------------------------------------------------------------------------

    def time(self, t) -> float:
        """The clip's own time for ``t``: ``t mod duration`` when looping, else clamped to ``[0, duration]``.

        Examples
        --------
        >>> Clip("c", 2.0, loop=True).time(5.0), Clip("c", 2.0).time(5.0), Clip("c", 2.0).time(-1.0)
        (1.0, 2.0, 0.0)
        """
        t = as_time(t)
        if self.loop:
            return float(np.mod(t, self.duration))
        return float(np.clip(t, 0.0, self.duration))

    # --- the pose ------------------------------------------------------------------------------

    def quaternions(self, t, bone_names) -> np.ndarray:
        """Local rotations at time ``t`` as unit quaternions, shape (n_bones, 4), ``[1, 0, 0, 0]`` for
        bones without a channel.

        Parameters
        ----------
        t : float
            Seconds (see `time`).
        bone_names : sequence of str, length n_bones
            The skeleton's bone names, in its order (`tpskin.Skeleton.names`).

        Raises
        ------
        ValueError
            For a non-finite ``t``, or a channel naming a bone that is not in ``bone_names``.
        """
        names = [str(n) for n in bone_names]
        unknown = sorted(set(self.rotations) - set(names))
        if unknown:
            raise ValueError(
                f"clip {self.name!r} animates bones {unknown} that are not in the skeleton's "
                f"bones {names}"
            )
        local = self.time(t)
        q = np.tile([1.0, 0.0, 0.0, 0.0], (len(names), 1))
        rows, starts, ends, fractions = [], [], [], []  # one slerp for every channel's segment
        for bone, keys in self.rotations.items():
            row = names.index(bone)
            if keys.n_keys == 1:
                q[row] = keys.values[0]
                continue
            k, u = _segment(keys.times, np.clip(local, keys.start, keys.end))
            rows.append(row)
            starts.append(keys.values[k])
            ends.append(keys.values[k + 1])
            fractions.append(u)
        if rows:
            q[rows] = quaternion_slerp(np.array(starts), np.array(ends), np.array(fractions))
        return q

    def local_rotations(self, t, bone_names) -> np.ndarray:
        """Local rotation matrices at time ``t``, shape (n_bones, 3, 3): `tpskin.forward_kinematics`'s
        ``local_rotations``. Parameters as in `quaternions`."""
        return quaternion_to_matrix(self.quaternions(t, bone_names))

    def root_translation(self, t) -> np.ndarray:
        """The root's world displacement at time ``t``, shape (3,) (zeros without a channel)."""
        local = self.time(t)
        if self.translation is None:
            return np.zeros(3)
        return np.asarray(self.translation(local), dtype=np.float64)

    def local_transforms(self, t, skeleton) -> np.ndarray:
        """The whole pose at time ``t`` as local transforms ``X_i(t)``, shape (n_bones, 4, 4).

        What `tpskin.forward_kinematics` takes: the local rotations (`local_rotations`), and for
        every root bone the root's translation ``d(t)`` (`root_translation`, world coordinates)
        moved into the bone's own frame, so that ``skeleton.pose(clip.local_transforms(t,
        skeleton))`` is ``Trans(d) FK(R(t))``. `tpskin.GLTFClip` has the same method, so a
        `tpskin.Character` poses either kind of clip the same way.

        Parameters
        ----------
        t : float
            Seconds (see `time`).
        skeleton : Skeleton
            Gives the bone names (their order) and the root bones' bind frames.

        Notes
        -----
        For a root, ``T(t) = L X`` with ``L`` its bind frame (`tpskin.Skeleton.local_frames`); we
        want ``Trans(d) L R``, so ``X = L^-1 Trans(d) L R = Trans(L_R^-1 d) R``, ``L_R`` the
        rotation part of ``L``.

        Examples
        --------
        >>> import numpy as np
        >>> from tpskin import Skeleton
        >>> s = Skeleton.from_joints(["a", "b"], [-1, 0], [[0, 0, 0], [0, 0, 1]],
        ...                          tips={"b": [0, 0, 2]})
        >>> lift = Clip("lift", 1.0, translation=([0.0, 1.0], [[0, 0, 0], [0, 0, 0.5]]))
        >>> s.pose(lift.local_transforms(1.0, s))[:, :3, 3].tolist()  # both joints go up by 0.5
        [[0.0, 0.0, 0.5], [0.0, 0.0, 1.5]]
        """
        names = skeleton.names
        out = np.tile(np.eye(4), (len(names), 1, 1))
        out[:, :3, :3] = self.local_rotations(t, names)
        d = self.root_translation(t)
        roots = np.flatnonzero(skeleton.parents < 0)
        rotation = skeleton.local_frames[roots, :3, :3]
        out[roots, :3, 3] = np.linalg.solve(
            rotation, np.broadcast_to(d, (len(roots), 3))[..., None]
        )[..., 0]
        return out

    # --- plain data ----------------------------------------------------------------------------

    def to_dict(self) -> dict:
        """The clip as plain lists (JSON-ready); `from_dict` reads it back.

        Examples
        --------
        >>> clip = Clip("still", 1.0, {"a": ([0.0, 1.0], [[1, 0, 0, 0], [1, 0, 0, 0]])}, loop=True)
        >>> again = Clip.from_dict(clip.to_dict())
        >>> again.name, again.duration, again.loop, list(again.rotations)
        ('still', 1.0, True, ['a'])
        """
        out = {"name": self.name, "duration": self.duration, "loop": self.loop, "rotations": {}}
        for bone, keys in self.rotations.items():
            out["rotations"][bone] = {
                "times": keys.times.tolist(),
                "quaternions": keys.values.tolist(),
            }
        if self.translation is not None:
            out["translation"] = {
                "times": self.translation.times.tolist(),
                "values": self.translation.values.tolist(),
                "kind": self.translation.kind,
            }
        return out

    @classmethod
    def from_dict(cls, data) -> Clip:
        """The inverse of `to_dict`."""
        try:
            rotations = {
                bone: Keyframes(c["times"], c["quaternions"], kind="slerp")
                for bone, c in data.get("rotations", {}).items()
            }
            move = data.get("translation")
            translation = (
                None
                if move is None
                else Keyframes(move["times"], move["values"], kind=move.get("kind", "linear"))
            )
            return cls(
                data["name"], data["duration"], rotations, translation, loop=bool(data["loop"])
            )
        except (KeyError, TypeError, AttributeError) as exc:
            raise ValueError(f"not a clip: missing or malformed entry {exc}") from None

    def __repr__(self) -> str:
        how = "looping" if self.loop else "clamped"
        moves = ", root translation" if self.translation is not None else ""
        return (
            f"Clip({self.name!r}, {self.duration:g} s, {how}, "
            f"{len(self.rotations)} rotation channels{moves})"
        )

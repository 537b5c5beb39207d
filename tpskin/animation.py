"""Keyframe animation: the rotation angles of the skeleton as functions of time.

The lecture: *Animation = les angles des rotations de M dépendent du temps*. An animation channel is
a list of key times and key values (a COLLADA ``<animation>`` stores them in two ``<float_array>``);
between keys the value is interpolated (`interpolate_keyframes`, or the `Keyframes` object), angles
linearly and whole orientations as quaternions with slerp. `parse_collada_animation` reads a
channel.

A `Clip` is a whole animation of a skeleton: one slerp channel of local rotations per animated bone
(the rotation ``R_i(t)`` of `tpskin.forward_kinematics`, as quaternions) and one channel for the
root's translation, with a duration and a choice between looping (a walk cycle) and clamping (a
gesture that ends in its last pose).
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from xml.parsers import expat

import numpy as np
from scipy.interpolate import CubicSpline

from ._validate import as_array, as_time, readonly_copy
from .quaternions import (
    quaternion_from_axis_angle,
    quaternion_from_matrix,
    quaternion_multiply,
    quaternion_normalize,
    quaternion_slerp,
    quaternion_to_matrix,
)

__all__ = [
    "Keyframes",
    "Clip",
    "interpolate_keyframes",
    "parse_collada_animation",
    "read_collada_animation",
    "ColladaChannel",
    "parse_collada_channels",
    "read_collada_channels",
    "collada_clip",
]

KINDS = ("linear", "step", "cubic", "slerp")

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
    k = np.clip(np.searchsorted(times, t, side="right") - 1, 0, n_keys - 1)
    if kind == "step":
        return values[k].reshape(shape + values.shape[1:])
    k = np.minimum(k, n_keys - 2)
    u = (t - times[k]) / (times[k + 1] - times[k])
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
        return interpolate_keyframes(self.times, self.values, t, kind=self.kind)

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
        for bone, keys in self.rotations.items():
            q[names.index(bone)] = keys(local)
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


# ----------------------------------------------------------------------------------------------
# COLLADA
# ----------------------------------------------------------------------------------------------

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

ANGLE_UNITS = ("degrees", "radians")

_TARGET = re.compile(
    r"^(?P<node>[^/]+)/(?P<sid>[^.(/]+)(?:\.(?P<member>\w+)|(?P<index>(?:\(\d+\))+))?$"
)
_ROTATE = re.compile(r"^(?:rotate|rotation)_?(?P<axis>[XYZ])$", re.IGNORECASE)
_TRANSLATE = re.compile(r"^(?:translate|translation|location)$", re.IGNORECASE)
_MATRIX = re.compile(r"^(?:transform|matrix)$", re.IGNORECASE)
_MEMBER_IN_ID = re.compile(r"_(?P<member>ANGLE|[XYZ])-(?:input|output)$", re.IGNORECASE)


def _local(tag):
    return tag.rsplit("}", 1)[-1]


def _children(element, name):
    return [c for c in element if _local(c.tag) == name]


def _parse_xml(text):
    """The element tree and each element's line (ElementTree itself keeps no line numbers)."""
    builder = ET.TreeBuilder()
    parser = expat.ParserCreate(namespace_separator="}")
    lines = {}

    def start(tag, attributes):
        lines[builder.start(tag, attributes)] = parser.CurrentLineNumber

    parser.StartElementHandler = start
    parser.EndElementHandler = builder.end
    parser.CharacterDataHandler = builder.data
    parser.buffer_text = True
    try:
        parser.Parse(text, True)
    except expat.ExpatError as exc:
        raise ValueError(
            f"not valid XML: {expat.ErrorString(exc.code)} at line {exc.lineno}, column "
            f"{exc.offset + 1}"
        ) from None
    return builder.close(), lines


def _where(element, lines):
    """``<float_array id='x'> (line 12)``: an element named in an error message."""
    ident = element.get("id")
    name = _local(element.tag) + (f" id={ident!r}" if ident is not None else "")
    return f"<{name}> (line {lines.get(element, '?')})"


def _read_source(source, strict, lines=None):
    """The numbers of a ``<source>``, reshaped by its accessor's stride."""
    lines = lines or {}
    sid = source.get("id", "?")
    arrays = _children(source, "float_array")
    if len(arrays) != 1:
        raise ValueError(
            f"<source id={sid!r}> must hold one <float_array>, found {len(arrays)} "
            f"(line {lines.get(source, '?')})"
        )
    array = arrays[0]
    aid = array.get("id", "?")
    text = (array.text or "").split()
    try:
        numbers = np.array([float(x) for x in text], dtype=np.float64)
    except ValueError as exc:
        raise ValueError(
            f"<float_array id={aid!r}> holds a non-number: {exc} (line {lines.get(array, '?')})"
        ) from None
    declared = array.get("count")
    if declared is not None and int(declared) != len(numbers) and strict:
        raise ValueError(
            f"<float_array id={aid!r}> declares count={declared} but lists {len(numbers)} numbers "
            f"(a truncated file?); pass strict=False to use the {len(numbers)} numbers given "
            f"(line {lines.get(array, '?')})"
        )
    stride = 1
    accessors = [
        a for tc in _children(source, "technique_common") for a in _children(tc, "accessor")
    ]
    if accessors:
        stride = int(accessors[0].get("stride", "1"))
        records = accessors[0].get("count")
        if records is not None and int(records) * stride != len(numbers) and strict:
            raise ValueError(
                f"<accessor> of <source id={sid!r}> declares count={records} x stride={stride} = "
                f"{int(records) * stride} numbers, the array lists {len(numbers)}; "
                f"pass strict=False to use them (line {lines.get(accessors[0], '?')})"
            )
    if len(numbers) % stride:
        if strict:
            raise ValueError(
                f"<source id={sid!r}>: {len(numbers)} numbers is not a multiple of stride {stride} "
                f"(line {lines.get(source, '?')})"
            )
        numbers = numbers[: len(numbers) - len(numbers) % stride]
    return numbers if stride == 1 else numbers.reshape(-1, stride)


def _read_names(source, lines):
    """The words of a ``<source>``'s ``<Name_array>`` (a sampler's INTERPOLATION)."""
    arrays = _children(source, "Name_array")
    if len(arrays) != 1:
        raise ValueError(
            f"an INTERPOLATION {_where(source, lines)} must hold one <Name_array>, found "
            f"{len(arrays)}"
        )
    return (arrays[0].text or "").split()


def parse_collada_animation(text, animation_id=None, *, strict=True):
    """Key times and values of a COLLADA ``<animation>`` channel.

    Parameters
    ----------
    text : str or bytes
        A COLLADA document, or just an ``<animation>`` element such as the lecture's excerpt
        (`LECTURE_ELBOW_ROTATE_Y`). XML namespaces are ignored.
    animation_id : str, optional
        The ``id`` of the ``<animation>`` to read; optional when only one animation holds data.
    strict : bool, optional
        When True (default), a ``<float_array>`` whose ``count`` attribute differs from the numbers
        it lists, or input and output arrays of different lengths, raise ``ValueError``. When False,
        the numbers that are there are used and both arrays are cut to the shorter one.

    Returns
    -------
    times : ndarray, shape (n_keys,)
        The sampler's ``INPUT`` (seconds).
    values : ndarray, shape (n_keys,) or (n_keys, stride)
        The sampler's ``OUTPUT``, as stored (for an ``ANGLE`` target, COLLADA specifies degrees; the
        lecture's values look like radians, so no conversion is made here).

    Raises
    ------
    ValueError
        For malformed XML, a missing or ambiguous animation, missing sources, or (strict) counts
        that do not match; the message gives the element and its line.

    See Also
    --------
    parse_collada_channels : every channel of a document, with its target.

    Notes
    -----
    The arrays are found through the ``<sampler>``'s ``<input semantic="INPUT" | "OUTPUT"
    source="#id">``. Without a sampler (the lecture's excerpt), the ``<source>`` whose id ends in
    ``input`` gives the times and the one ending in ``output`` the values.

    Examples
    --------
    >>> times, angles = parse_collada_animation(LECTURE_ELBOW_ROTATE_Y, strict=False)
    >>> len(times), float(times[0]), float(angles.min())
    (26, 0.04, -0.985765)
    """
    root, lines = _parse_xml(text)
    animations = [e for e in root.iter() if _local(e.tag) == "animation"]
    with_data = [a for a in animations if _children(a, "source")]
    if animation_id is not None:
        chosen = [a for a in animations if a.get("id") == animation_id]
        if not chosen:
            ids = [a.get("id") for a in animations]
            raise ValueError(f"no <animation id={animation_id!r}>; the document has {ids}")
        animation = chosen[0]
    elif len(with_data) == 1:
        animation = with_data[0]
    elif not with_data:
        raise ValueError("the document holds no <animation> with <source> data")
    else:
        ids = [a.get("id") for a in with_data]
        raise ValueError(f"several animations hold data, choose one with animation_id=: {ids}")
    sources = {s.get("id"): s for s in root.iter() if _local(s.tag) == "source"}
    samplers = _children(animation, "sampler")
    if samplers:
        inputs, outputs, _ = _sampler_sources(samplers[0], sources, lines)
    else:
        inputs, outputs = _unsampled_sources(animation, lines)
    return _keys(animation, inputs, outputs, strict, lines)


def _sampler_sources(sampler, sources, lines):
    """The INPUT, OUTPUT and INTERPOLATION (or None) ``<source>`` of a ``<sampler>``."""
    refs = {
        i.get("semantic"): (i.get("source") or "").lstrip("#") for i in _children(sampler, "input")
    }
    missing = [k for k in ("INPUT", "OUTPUT") if refs.get(k) not in sources]
    if missing:
        raise ValueError(
            f"{_where(sampler, lines)}: its {missing} source is missing (it refers to "
            f"{[refs.get(k) for k in missing]})"
        )
    return sources[refs["INPUT"]], sources[refs["OUTPUT"]], sources.get(refs.get("INTERPOLATION"))


def _unsampled_sources(animation, lines):
    """An ``<animation>`` without ``<sampler>`` (the lecture's excerpt): sources ``...input`` /
    ``...output``."""
    sources = {s.get("id"): s for s in _children(animation, "source")}
    ins = [s for sid, s in sources.items() if sid and sid.lower().endswith("input")]
    outs = [s for sid, s in sources.items() if sid and sid.lower().endswith("output")]
    if len(ins) != 1 or len(outs) != 1:
        raise ValueError(
            f"{_where(animation, lines)} has no <sampler> and not exactly one source id ending in "
            f"'input' and one in 'output' (sources: {list(sources)})"
        )
    return ins[0], outs[0]


def _keys(animation, input_source, output_source, strict, lines):
    times = _read_source(input_source, strict, lines)
    values = _read_source(output_source, strict, lines)
    where = _where(animation, lines)
    if times.ndim != 1:
        raise ValueError(f"{where}: the INPUT (times) must have stride 1, got shape {times.shape}")
    if len(times) != len(values):
        if strict:
            raise ValueError(
                f"{where} lists {len(times)} times but {len(values)} values; "
                "pass strict=False to keep the keys that have both"
            )
        n = min(len(times), len(values))
        times, values = times[:n], values[:n]
    return times, values


def read_collada_animation(path, animation_id=None, *, strict=True):
    """`parse_collada_animation` on the file at ``path`` (a ``.dae``)."""
    return parse_collada_animation(Path(path).read_bytes(), animation_id, strict=strict)


@dataclass(frozen=True, eq=False)
class ColladaChannel:
    """One animated value of a COLLADA file: its target, its keys and their interpolation.

    Attributes
    ----------
    target : str
        The ``<channel target=...>``: ``node/sid.member`` (``"ele_R_elbow/rotateY.ANGLE"``) or
        ``node/sid(i)``; for an ``<animation>`` without ``<channel>`` (the lecture's excerpt), made
        from its id ``node_sid`` and the member named at the end of its sources' ids.
    node, transform, member : str
        The three parts of ``target`` (``member`` is ``""`` when the whole transform is animated).
    times : ndarray, shape (n_keys,)
        The sampler's INPUT, in seconds; ``n_keys = 0`` for an ``<animation>`` with no data (the
        lecture's collapsed ones).
    values : ndarray, shape (n_keys,) or (n_keys, stride)
        The sampler's OUTPUT, as stored (angles: COLLADA says degrees; matrices: 16 numbers, row
        by row).
    interpolation : str
        The sampler's INTERPOLATION (``"LINEAR"``, ``"STEP"``, ``"BEZIER"``...), ``"LINEAR"`` when it
        has none; several names joined by ``"/"`` when the keys differ.
    animation_id : str
    line : int
        Where the ``<channel>`` (or the ``<animation>``) is in the text, for error messages.
    """

    target: str
    node: str
    transform: str
    member: str
    times: np.ndarray
    values: np.ndarray
    interpolation: str
    animation_id: str
    line: int

    @property
    def n_keys(self) -> int:
        return len(self.times)

    @property
    def where(self) -> str:
        return f"channel {self.target!r} (<animation id={self.animation_id!r}>, line {self.line})"

    def __repr__(self) -> str:
        shape = "x".join(str(s) for s in self.values.shape)
        return (
            f"ColladaChannel({self.target!r}, {self.n_keys} keys, values {shape}, "
            f"{self.interpolation}, line {self.line})"
        )


def _channel(target, animation, element, times, values, interpolation, lines):
    where = _where(element, lines)
    match = _TARGET.match(target)
    if match is None:
        raise ValueError(
            f"{where}: target {target!r} is not 'node/sid', 'node/sid.member' or 'node/sid(i)'"
        )
    member = match["member"] or match["index"] or ""
    return ColladaChannel(
        target,
        match["node"],
        match["sid"],
        member,
        readonly_copy(times),
        readonly_copy(values),
        interpolation,
        animation.get("id", "?"),
        lines.get(element, 0),
    )


def _interpolation(source, n_keys, strict, lines):
    if source is None:
        return "LINEAR"
    names = _read_names(source, lines)
    if len(names) != n_keys and strict:
        raise ValueError(
            f"the INTERPOLATION {_where(source, lines)} lists {len(names)} names for {n_keys} keys"
        )
    return "/".join(dict.fromkeys(names)) or "LINEAR"


def parse_collada_channels(text, *, strict=True):
    """Every animation channel of a COLLADA document (``<library_animations>``), in file order.

    Parameters
    ----------
    text : str or bytes
        A COLLADA document, a ``<library_animations>`` or a single ``<animation>`` (the lecture's
        `LECTURE_RIGHT_ARM`). Nested ``<animation>`` elements are read too; namespaces are ignored.
    strict : bool, optional
        As in `parse_collada_animation`: counts that do not match raise unless ``strict=False``.

    Returns
    -------
    list of ColladaChannel
        One per ``<channel>``; one per ``<animation>`` that holds sources but no ``<channel>`` (its
        target is read from its id); one with no keys per empty ``<animation>`` whose id names a
        target (the collapsed ones of the lecture's slide).

    Raises
    ------
    ValueError
        For malformed XML (with its line and column), a channel whose sampler or sources are
        missing, a target that is not ``node/sid[.member]``, or (strict) counts that do not match;
        the message names the element and its line.

    Examples
    --------
    >>> channels = parse_collada_channels(LECTURE_RIGHT_ARM, strict=False)
    >>> [(c.node, c.transform, c.n_keys) for c in channels]  # doctest: +NORMALIZE_WHITESPACE
    [('ele_R_shoulder', 'rotateY', 0), ('ele_R_shoulder', 'rotateZ', 0),
     ('ele_R_elbow', 'rotateX', 0), ('ele_R_elbow', 'rotateY', 26)]
    >>> channels[-1].target
    'ele_R_elbow/rotateY.ANGLE'
    """
    root, lines = _parse_xml(text)
    sources = {s.get("id"): s for s in root.iter() if _local(s.tag) == "source"}
    channels = []
    for animation in (e for e in root.iter() if _local(e.tag) == "animation"):
        samplers = {s.get("id"): s for s in _children(animation, "sampler")}
        declared = _children(animation, "channel")
        for element in declared:
            ref = (element.get("source") or "").lstrip("#")
            if ref not in samplers:
                raise ValueError(
                    f"{_where(element, lines)} refers to sampler {ref!r}, which is not in its "
                    f"<animation id={animation.get('id')!r}> (samplers: {list(samplers)})"
                )
            inputs, outputs, interpolation = _sampler_sources(samplers[ref], sources, lines)
            times, values = _keys(animation, inputs, outputs, strict, lines)
            how = _interpolation(interpolation, len(times), strict, lines)
            target = element.get("target") or ""
            channels.append(_channel(target, animation, element, times, values, how, lines))
        if declared:
            continue
        ident = animation.get("id") or ""
        node, _, sid = ident.rpartition("_")
        own = _children(animation, "source")
        if own:
            if not node:
                raise ValueError(
                    f"{_where(animation, lines)} has no <channel>, and its id does not say what it "
                    "animates (expected 'node_sid', e.g. 'ele_R_elbow_rotateY')"
                )
            inputs, outputs = _unsampled_sources(animation, lines)
            times, values = _keys(animation, inputs, outputs, strict, lines)
            member = _MEMBER_IN_ID.search(inputs.get("id") or "")
            target = f"{node}/{sid}" + (f".{member['member'].upper()}" if member else "")
            channels.append(_channel(target, animation, animation, times, values, "LINEAR", lines))
        elif node and not _children(animation, "animation") and not samplers:
            empty = np.zeros(0)
            target = f"{node}/{sid}"
            channels.append(_channel(target, animation, animation, empty, empty, "LINEAR", lines))
    return channels


def read_collada_channels(path, *, strict=True):
    """`parse_collada_channels` on the file at ``path`` (a ``.dae``)."""
    return parse_collada_channels(Path(path).read_bytes(), strict=strict)


def _interpolated(channel, times, what, allowed=("LINEAR",)):
    """A channel's values at ``times`` (held before its first and after its last key)."""
    if channel.n_keys > 1 and channel.interpolation not in allowed:
        raise ValueError(
            f"{channel.where}: {channel.interpolation} interpolation is not supported for {what} "
            f"({' and '.join(allowed)} {'is' if len(allowed) == 1 else 'are'})"
        )
    kind = "step" if channel.interpolation == "STEP" else "linear"
    return interpolate_keyframes(channel.times, channel.values, times, kind=kind)


def _kind_of(channel, where):
    """``("rotation", axis)``, ``("translation", member)`` or ``("matrix", "")``."""
    rotate = _ROTATE.match(channel.transform)
    member = channel.member.upper()
    if rotate and member in ("ANGLE", "(3)") and channel.values.ndim == 1:
        return "rotation", rotate["axis"].upper()
    if _TRANSLATE.match(channel.transform) and member in ("X", "Y", "Z", ""):
        if member == "" and channel.values.shape[1:] != (3,):
            raise ValueError(
                f"{channel.where}: a translation needs 3 values per key, got "
                f"{channel.values.shape[1:]}"
            )
        return "translation", member
    if _MATRIX.match(channel.transform) and member == "":
        if channel.values.shape[1:] != (16,):
            raise ValueError(
                f"{channel.where}: a matrix needs 16 values per key, got {channel.values.shape[1:]}"
            )
        return "matrix", ""
    raise ValueError(
        f"unknown target: {channel.where} {where}: expected rotateX/Y/Z.ANGLE, translate[.X/Y/Z] "
        "or transform (a 4x4 matrix)"
    )


def collada_clip(
    channels,
    skeleton,
    bones,
    *,
    name="collada",
    angle_unit="degrees",
    rotation_order="ZYX",
    duration=None,
    loop=False,
):
    """A `Clip` from COLLADA channels: the file's joints drive the bones they are mapped to.

    Parameters
    ----------
    channels : sequence of ColladaChannel
        From `parse_collada_channels` (channels without keys are left out: they move nothing).
    skeleton : Skeleton
        The skeleton to animate (e.g. ``tpskin.assets.character().skeleton``).
    bones : mapping of str to str
        The file's node (joint) names to the skeleton's bone names, e.g. `LECTURE_ARM_BONES`.
    name : str, keyword-only
    angle_unit : {"degrees", "radians"}, keyword-only
        COLLADA specifies degrees; the lecture's file holds radians.
    rotation_order : str, keyword-only
        The order of the joint's ``<rotate>`` elements in its node, left to right: ``"ZYX"`` (the
        default, as Maya and Blender write them) means ``R = R_z R_y R_x``.
    duration : float, keyword-only
        Defaults to the last key time.
    loop : bool, keyword-only
        See `Clip`.

    Returns
    -------
    Clip
        For each mapped joint, slerp keys at the union of its channels' key times. The rotation
        about axis ``a`` of the file is taken about axis ``a`` of the bone's own frame
        (`tpskin.Skeleton.from_joints`: x along the bone), angle 0 being the bind pose. A
        ``transform`` (matrix) channel gives the rotation relative to its first key, ``R_0^T
        R(t)``; a ``translate`` channel of the root bone (or a matrix channel's translation) its
        displacement from the first key.

    Raises
    ------
    ValueError
        For a channel whose node is not in ``bones`` or whose bone is not in the skeleton, an
        unknown target (scale, a visibility...), a joint with both angle and matrix channels, a
        non-root joint that translates, unsupported interpolation (only ``LINEAR``, and ``STEP`` for
        translations: slerping between keys cannot hold a rotation still), negative key times, or
        no keys at all; each message names the channel and its line.

    Notes
    -----
    Between the union's keys the composed rotations are slerped: exactly the linear angle
    interpolation for one axis (keys less than 180 degrees apart), close to it for several. The
    file's own joint frames (its ``<visual_scene>``) are not read: the axes are the bone's.

    Examples
    --------
    The lecture's arm on the kit's character: only the elbow's channel has keys on the slide.

    >>> import numpy as np
    >>> from tpskin import assets
    >>> body = assets.character()
    >>> channels = parse_collada_channels(LECTURE_RIGHT_ARM, strict=False)
    >>> clip = collada_clip(channels, body.skeleton, LECTURE_ARM_BONES, angle_unit="radians")
    >>> clip, list(clip.rotations)
    (Clip('collada', 1.04 s, clamped, 1 rotation channels), ['forearm_r'])
    >>> q = clip.quaternions(0.4, body.skeleton.names)[body.skeleton.index("forearm_r")]
    >>> round(float(np.degrees(2 * np.arccos(q[0]))), 3)  # |rotateY| at t = 0.4 s: 0.985765 rad
    56.48
    """
    if angle_unit not in ANGLE_UNITS:
        raise ValueError(f"angle_unit must be one of {ANGLE_UNITS}, got {angle_unit!r}")
    order = str(rotation_order).upper()
    if sorted(order) != ["X", "Y", "Z"]:
        raise ValueError(f"rotation_order must be a permutation of 'XYZ', got {rotation_order!r}")
    bones = dict(bones)
    names = list(skeleton.names)
    roots = {names[i] for i in np.flatnonzero(skeleton.parents < 0)}
    by_bone = {}
    for channel in channels:
        if not isinstance(channel, ColladaChannel):
            raise ValueError(
                f"channels must be ColladaChannel (parse_collada_channels), got "
                f"{type(channel).__name__}"
            )
        if channel.n_keys == 0:
            continue
        if channel.node not in bones:
            raise ValueError(
                f"unknown target: {channel.where} animates node {channel.node!r}, which is not in "
                f"bones {bones}"
            )
        bone = bones[channel.node]
        if bone not in names:
            raise ValueError(
                f"{channel.where}: bones maps {channel.node!r} to {bone!r}, which is not a bone "
                f"of the skeleton {names}"
            )
        if np.any(channel.times < 0):
            raise ValueError(f"{channel.where}: key times must be >= 0, got {channel.times.min()}")
        kind, part = _kind_of(channel, f"(node {channel.node!r} -> bone {bone!r})")
        slot = by_bone.setdefault(bone, {}).setdefault(kind, {})
        if part in slot:
            raise ValueError(f"{channel.where} and {slot[part].where} animate the same value")
        slot[part] = channel
    if not by_bone:
        raise ValueError("none of the channels holds keys: nothing to animate")
    end = max(
        float(c.times[-1]) for kinds in by_bone.values() for s in kinds.values() for c in s.values()
    )
    duration = end if duration is None else duration
    scale = np.pi / 180.0 if angle_unit == "degrees" else 1.0
    rotations, displacement = {}, None
    for bone, kinds in by_bone.items():
        if "rotation" in kinds and "matrix" in kinds:
            first = next(iter(kinds["rotation"].values()))
            raise ValueError(
                f"{first.where} and {kinds['matrix'][''].where}: bone {bone!r} has both angle "
                "channels and a matrix channel"
            )
        if "translation" in kinds and "matrix" in kinds:
            first = next(iter(kinds["translation"].values()))
            raise ValueError(
                f"{first.where} and {kinds['matrix'][''].where}: bone {bone!r} has both "
                "translation channels and a matrix channel"
            )
        moves = None
        if "rotation" in kinds:
            axes = kinds["rotation"]
            times = np.unique(np.concatenate([c.times for c in axes.values()]))
            q = np.tile([1.0, 0.0, 0.0, 0.0], (len(times), 1))
            for axis in order:
                if axis in axes:
                    angle = scale * _interpolated(axes[axis], times, "rotations")
                    unit = np.eye(3)["XYZ".index(axis)]
                    q = quaternion_multiply(q, quaternion_from_axis_angle(unit, angle))
            rotations[bone] = Keyframes(times, q, kind="slerp")
        if "matrix" in kinds:
            channel = kinds["matrix"][""]
            m = channel.values.reshape(-1, 4, 4)  # COLLADA matrices are written row by row
            u, _, vt = np.linalg.svd(m[:, :3, :3])
            r = u @ vt
            rotations[bone] = Keyframes(
                channel.times, quaternion_from_matrix(r[0].T @ r), kind="slerp"
            )
            if channel.n_keys > 1 and channel.interpolation != "LINEAR":
                raise ValueError(
                    f"{channel.where}: {channel.interpolation} interpolation is not supported for "
                    "matrices (LINEAR is)"
                )
            moves = (channel, channel.times, m[:, :3, 3] - m[0, :3, 3], "linear")
        if "translation" in kinds:
            parts = kinds["translation"]
            if "" in parts and len(parts) > 1:
                raise ValueError(
                    f"{parts[''].where} animates the whole translation and "
                    f"{[c.target for m, c in parts.items() if m]} parts of it"
                )
            times = np.unique(np.concatenate([c.times for c in parts.values()]))
            value = np.zeros((len(times), 3))
            how = {c.interpolation for c in parts.values() if c.n_keys > 1}
            if len(how) > 1:
                raise ValueError(
                    f"{[c.where for c in parts.values()]}: the parts of one translation must "
                    f"interpolate alike, got {sorted(how)}"
                )
            for member, channel in parts.items():
                got = _interpolated(channel, times, "translations", ("LINEAR", "STEP"))
                if member:
                    value[:, "XYZ".index(member)] = got
                else:
                    value = got
            steps = how == {"STEP"}
            moves = (
                next(iter(parts.values())),
                times,
                value - value[0],
                "step" if steps else "linear",
            )
        if moves is not None:
            channel, times, offset, kind = moves
            if bone not in roots:
                if np.abs(offset).max(initial=0.0) > 1e-9:
                    raise ValueError(
                        f"{channel.where}: it translates bone {bone!r}, which is not a root; a "
                        f"Clip moves only the root (the roots: {sorted(roots)})"
                    )
            elif displacement is not None:
                raise ValueError(f"{channel.where}: a second root translation")
            else:
                displacement = Keyframes(times, offset, kind=kind)
    return Clip(name, duration, rotations, displacement, loop=loop)

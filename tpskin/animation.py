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

import xml.etree.ElementTree as ET
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType

import numpy as np
from scipy.interpolate import CubicSpline

from ._validate import as_array, as_time
from .quaternions import quaternion_normalize, quaternion_slerp, quaternion_to_matrix

__all__ = [
    "Keyframes",
    "Clip",
    "interpolate_keyframes",
    "parse_collada_animation",
    "read_collada_animation",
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


def _local(tag):
    return tag.rsplit("}", 1)[-1]


def _children(element, name):
    return [c for c in element if _local(c.tag) == name]


def _read_source(source, strict):
    """The numbers of a ``<source>``, reshaped by its accessor's stride."""
    sid = source.get("id", "?")
    arrays = _children(source, "float_array")
    if len(arrays) != 1:
        raise ValueError(f"<source id={sid!r}> must hold one <float_array>, found {len(arrays)}")
    array = arrays[0]
    aid = array.get("id", "?")
    text = (array.text or "").split()
    try:
        numbers = np.array([float(x) for x in text], dtype=np.float64)
    except ValueError as exc:
        raise ValueError(f"<float_array id={aid!r}> holds a non-number: {exc}") from None
    declared = array.get("count")
    if declared is not None and int(declared) != len(numbers) and strict:
        raise ValueError(
            f"<float_array id={aid!r}> declares count={declared} but lists {len(numbers)} numbers "
            f"(a truncated file?); pass strict=False to use the {len(numbers)} numbers given"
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
                "pass strict=False to use them"
            )
    if len(numbers) % stride:
        if strict:
            raise ValueError(
                f"<source id={sid!r}>: {len(numbers)} numbers is not a multiple of stride {stride}"
            )
        numbers = numbers[: len(numbers) - len(numbers) % stride]
    return numbers if stride == 1 else numbers.reshape(-1, stride)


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
        that do not match.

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
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise ValueError(f"not valid XML: {exc}") from None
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

    sources = {s.get("id"): s for s in _children(animation, "source")}
    name = animation.get("id", "?")
    samplers = _children(animation, "sampler")
    if samplers:
        refs = {
            i.get("semantic"): (i.get("source") or "").lstrip("#")
            for i in _children(samplers[0], "input")
        }
        missing = [k for k in ("INPUT", "OUTPUT") if refs.get(k) not in sources]
        if missing:
            raise ValueError(f"<animation id={name!r}>: the sampler's {missing} source is missing")
        input_source, output_source = sources[refs["INPUT"]], sources[refs["OUTPUT"]]
    else:
        ins = [s for sid, s in sources.items() if sid and sid.lower().endswith("input")]
        outs = [s for sid, s in sources.items() if sid and sid.lower().endswith("output")]
        if len(ins) != 1 or len(outs) != 1:
            raise ValueError(
                f"<animation id={name!r}> has no <sampler> and not exactly one source id ending in "
                f"'input' and one in 'output' (sources: {list(sources)})"
            )
        input_source, output_source = ins[0], outs[0]
    times = _read_source(input_source, strict)
    values = _read_source(output_source, strict)
    if times.ndim != 1:
        raise ValueError(
            f"<animation id={name!r}>: the INPUT (times) must have stride 1, "
            f"got shape {times.shape}"
        )
    if len(times) != len(values):
        if strict:
            raise ValueError(
                f"<animation id={name!r}> lists {len(times)} times but {len(values)} values; "
                "pass strict=False to keep the keys that have both"
            )
        n = min(len(times), len(values))
        times, values = times[:n], values[:n]
    return times, values


def read_collada_animation(path, animation_id=None, *, strict=True):
    """`parse_collada_animation` on the file at ``path`` (a ``.dae``)."""
    return parse_collada_animation(Path(path).read_bytes(), animation_id, strict=strict)

"""COLLADA animations in: the lecture's ``<library_animations>`` as key times and values, and as a `Clip`.

COLLADA (``.dae``, the Khronos XML format the lecture's slides show) stores each animated value as an
``<animation>``: a ``<sampler>`` whose ``INPUT`` source holds the key times, ``OUTPUT`` the key values
and ``INTERPOLATION`` how to go between them, and a ``<channel target="node/sid.member">`` naming the
value it drives (``ele_R_elbow/rotateY.ANGLE``). `parse_collada_animation` reads one channel's keys,
`parse_collada_channels` every channel with its target (`ColladaChannel`), and `collada_clip` turns
them into a `tpskin.Clip` of a skeleton. The keyframes themselves, their interpolation and the
lecture's excerpts (`tpskin.animation.LECTURE_ELBOW_ROTATE_Y`,
`tpskin.animation.LECTURE_RIGHT_ARM`) are in `tpskin.animation`. Malformed files raise
``ValueError`` naming the element and its line.

References
----------
The Khronos Group, *COLLADA 1.4.1 Specification* (``<animation>``, ``<sampler>``, ``<channel>``,
and the address syntax of a channel's ``target``).
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from xml.parsers import expat

import numpy as np

from ._validate import readonly_copy
from .animation import Clip, Keyframes, interpolate_keyframes
from .quaternions import quaternion_from_axis_angle, quaternion_from_matrix, quaternion_multiply

__all__ = [
    "parse_collada_animation",
    "read_collada_animation",
    "ColladaChannel",
    "parse_collada_channels",
    "read_collada_channels",
    "collada_clip",
]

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
        (`tpskin.animation.LECTURE_ELBOW_ROTATE_Y`). XML namespaces are ignored.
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
    >>> from tpskin.animation import LECTURE_ELBOW_ROTATE_Y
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
        `tpskin.animation.LECTURE_RIGHT_ARM`). Nested ``<animation>`` elements are read too;
        namespaces are ignored.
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
    >>> from tpskin.animation import LECTURE_RIGHT_ARM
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
        The file's node (joint) names to the skeleton's bone names, e.g.
        `tpskin.animation.LECTURE_ARM_BONES`.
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
    >>> from tpskin.animation import LECTURE_ARM_BONES, LECTURE_RIGHT_ARM
    >>> body = assets.character()
    >>> channels = parse_collada_channels(LECTURE_RIGHT_ARM, strict=False)
    >>> clip = collada_clip(channels, body.skeleton, LECTURE_ARM_BONES, angle_unit="radians")
    >>> clip, list(clip.rotations)
    (Clip('collada', 1.04 s, clamped, 1 rotation channels), ['forearm_r'])
    >>> q = clip.quaternions(0.4, body.skeleton.names)[body.skeleton.index("forearm_r")]
    >>> round(float(np.degrees(2 * np.arccos(q[0]))), 3)  # |rotateY| at t = 0.4 s: 0.985765 rad
    56.48
    """
    order = _rotation_order(angle_unit, rotation_order)
    names = list(skeleton.names)
    roots = {names[i] for i in np.flatnonzero(skeleton.parents < 0)}
    by_bone = _channels_by_bone(channels, dict(bones), names)
    end = max(
        float(c.times[-1]) for kinds in by_bone.values() for s in kinds.values() for c in s.values()
    )
    duration = end if duration is None else duration
    scale = np.pi / 180.0 if angle_unit == "degrees" else 1.0
    rotations, displacement = {}, None
    for bone, kinds in by_bone.items():
        _one_source_of_motion(bone, kinds)
        moves = None
        if "rotation" in kinds:
            rotations[bone] = _angle_keys(kinds["rotation"], order, scale)
        if "matrix" in kinds:
            rotations[bone], moves = _matrix_keys(kinds["matrix"][""])
        if "translation" in kinds:
            moves = _translation_keys(kinds["translation"])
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


def _rotation_order(angle_unit, rotation_order):
    """Check `collada_clip`'s options; the rotation order in capitals."""
    if angle_unit not in ANGLE_UNITS:
        raise ValueError(f"angle_unit must be one of {ANGLE_UNITS}, got {angle_unit!r}")
    order = str(rotation_order).upper()
    if sorted(order) != ["X", "Y", "Z"]:
        raise ValueError(f"rotation_order must be a permutation of 'XYZ', got {rotation_order!r}")
    return order


def _channels_by_bone(channels, bones, names):
    """``{bone: {kind: {part: channel}}}`` of the channels with keys (`_kind_of`'s kinds and parts)."""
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
    return by_bone


def _one_source_of_motion(bone, kinds):
    """Refuse a bone driven both by a matrix channel and by angle or translation channels."""
    for kind, what in (("rotation", "angle"), ("translation", "translation")):
        if kind in kinds and "matrix" in kinds:
            first = next(iter(kinds[kind].values()))
            raise ValueError(
                f"{first.where} and {kinds['matrix'][''].where}: bone {bone!r} has both "
                f"{what} channels and a matrix channel"
            )


def _angle_keys(axes, order, scale):
    """Slerp keys of ``R = R_a R_b R_c`` (``order``) at the union of the axes' key times."""
    times = np.unique(np.concatenate([c.times for c in axes.values()]))
    q = np.tile([1.0, 0.0, 0.0, 0.0], (len(times), 1))
    for axis in order:
        if axis in axes:
            angle = scale * _interpolated(axes[axis], times, "rotations")
            unit = np.eye(3)["XYZ".index(axis)]
            q = quaternion_multiply(q, quaternion_from_axis_angle(unit, angle))
    return Keyframes(times, q, kind="slerp")


def _matrix_keys(channel):
    """A matrix channel's rotation relative to its first key, ``R_0^T R(t)``, and its move."""
    m = channel.values.reshape(-1, 4, 4)  # COLLADA matrices are written row by row
    u, _, vt = np.linalg.svd(m[:, :3, :3])
    r = u @ vt
    keys = Keyframes(channel.times, quaternion_from_matrix(r[0].T @ r), kind="slerp")
    if channel.n_keys > 1 and channel.interpolation != "LINEAR":
        raise ValueError(
            f"{channel.where}: {channel.interpolation} interpolation is not supported for "
            "matrices (LINEAR is)"
        )
    return keys, (channel, channel.times, m[:, :3, 3] - m[0, :3, 3], "linear")


def _translation_keys(parts):
    """(first channel, times, displacement from the first key, kind) of translation channels."""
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
    return (
        next(iter(parts.values())),
        times,
        value - value[0],
        "step" if steps else "linear",
    )

"""COLLADA channels: the lecture's (truncated) ``ele_R_elbow_rotateY`` channel and its right arm's
``<library_animations>``, full documents with every kind of channel, errors naming the element and its
line, and channels driving the skeleton and the kit's character."""

import numpy as np
import pytest

from tpskin import (
    Character,
    Keyframes,
    Skeleton,
    assets,
    collada_clip,
    parse_collada_animation,
    parse_collada_channels,
    read_collada_animation,
    read_collada_channels,
)
from tpskin.animation import LECTURE_ARM_BONES, LECTURE_ELBOW_ROTATE_Y, LECTURE_RIGHT_ARM
from tpskin.rotations import rotation_matrix

# ------------------------------------------------------------------------------ COLLADA

TIMES_IN_LECTURE = 28  # what the lecture's excerpt lists (it declares count="134")
ANGLES_IN_LECTURE = 26


def test_lecture_excerpt_is_truncated_and_strict_parsing_says_so():
    with pytest.raises(ValueError, match=r"declares count=134 but lists 28 numbers.*strict=False"):
        parse_collada_animation(LECTURE_ELBOW_ROTATE_Y)


def test_lecture_excerpt_with_strict_false_keeps_the_keys_that_are_there():
    times, angles = parse_collada_animation(LECTURE_ELBOW_ROTATE_Y, strict=False)
    assert len(times) == len(angles) == min(TIMES_IN_LECTURE, ANGLES_IN_LECTURE)
    np.testing.assert_allclose(times, 0.04 * np.arange(1, 27), atol=1e-12)  # 25 frames per second
    assert angles[0] == 0.0 and angles[1] == -0.072670 and angles[-1] == -0.224636
    assert angles.min() == -0.985765
    # the same channel by its id
    t2, a2 = parse_collada_animation(LECTURE_ELBOW_ROTATE_Y, "ele_R_elbow_rotateY", strict=False)
    np.testing.assert_array_equal(t2, times)
    np.testing.assert_array_equal(a2, angles)


def _document(n_out=4, out_count=None, stride=1, extra_animation=False):
    ns = "http://www.collada.org/2005/11/COLLADASchema"
    out_values = " ".join(str(0.5 * i) for i in range(n_out * stride))
    out_count = n_out * stride if out_count is None else out_count
    extra = (
        '<animation id="other">'
        '<source id="o-input"><float_array id="o-in-a" count="1">0</float_array></source>'
        '<source id="o-output"><float_array id="o-out-a" count="1">1</float_array></source>'
        "</animation>"
        if extra_animation
        else ""
    )
    return f"""<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="{ns}" version="1.4.1">
  <library_animations>
    <animation id="elbow-anim">
      <source id="elbow-time">
        <float_array id="elbow-time-array" count="4">0 0.5 1 2</float_array>
        <technique_common>
          <accessor source="#elbow-time-array" count="4" stride="1"/>
        </technique_common>
      </source>
      <source id="elbow-angle">
        <float_array id="elbow-angle-array" count="{out_count}">{out_values}</float_array>
        <technique_common>
          <accessor source="#elbow-angle-array" count="{n_out}" stride="{stride}"/>
        </technique_common>
      </source>
      <source id="elbow-interp">
        <Name_array id="elbow-interp-array" count="4">LINEAR LINEAR LINEAR LINEAR</Name_array>
      </source>
      <sampler id="elbow-sampler">
        <input semantic="INPUT" source="#elbow-time"/>
        <input semantic="OUTPUT" source="#elbow-angle"/>
        <input semantic="INTERPOLATION" source="#elbow-interp"/>
      </sampler>
      <channel source="#elbow-sampler" target="elbow/rotateY.ANGLE"/>
    </animation>
    {extra}
  </library_animations>
</COLLADA>
"""


def test_full_collada_document_with_namespace_and_sampler(tmp_path):
    times, values = parse_collada_animation(_document())
    np.testing.assert_array_equal(times, [0, 0.5, 1, 2])
    np.testing.assert_array_equal(values, [0, 0.5, 1.0, 1.5])
    path = tmp_path / "elbow.dae"
    path.write_text(_document())
    t2, v2 = read_collada_animation(path)
    np.testing.assert_array_equal(t2, times)
    np.testing.assert_array_equal(v2, values)


def test_matrix_channels_are_reshaped_by_the_accessor_stride():
    times, values = parse_collada_animation(_document(stride=16))
    assert values.shape == (4, 16)
    np.testing.assert_array_equal(values[1], 0.5 * np.arange(16, 32))


def test_collada_errors():
    with pytest.raises(ValueError, match="lists 4 times but 3 values"):
        parse_collada_animation(_document(n_out=3))
    times, values = parse_collada_animation(_document(n_out=3), strict=False)
    assert len(times) == len(values) == 3
    with pytest.raises(ValueError, match="declares count=9 but lists 4 numbers"):
        parse_collada_animation(_document(out_count=9))
    with pytest.raises(ValueError, match=r"several animations.*\['elbow-anim', 'other'\]"):
        parse_collada_animation(_document(extra_animation=True))
    times, _ = parse_collada_animation(_document(extra_animation=True), "other")
    np.testing.assert_array_equal(times, [0.0])
    with pytest.raises(ValueError, match="no <animation id='nope'>"):
        parse_collada_animation(_document(), "nope")
    with pytest.raises(ValueError, match="not valid XML"):
        parse_collada_animation("<animation><source>")
    with pytest.raises(ValueError, match="no <animation> with <source> data"):
        parse_collada_animation("<COLLADA/>")


# ------------------------------------------------------------------------------ the whole pipeline


def test_the_lecture_channel_drives_the_elbow():
    times, angles = parse_collada_animation(LECTURE_ELBOW_ROTATE_Y, strict=False)
    elbow = Keyframes(times, angles)
    skeleton = Skeleton.from_joints(
        ["upper", "fore"], [-1, 0], [[0, 0, 0], [1, 0, 0]], tips={"fore": [2, 0, 0]}
    )
    t = np.linspace(0.0, 1.2, 13)  # beyond both ends: clamped to the first and last keys
    a = elbow(t)
    rots = np.stack([np.broadcast_to(np.eye(3), (13, 3, 3)), rotation_matrix([0, 1, 0], a)], axis=1)
    world = skeleton.pose(rots)  # one pose per frame: (13, 2, 4, 4)
    tips = world[:, 1] @ np.array([1.0, 0, 0, 1])  # the forearm's tail, 1 along its local x
    # a rotation by a about y sends x to (cos a, 0, -sin a)
    np.testing.assert_allclose(
        tips[:, :3], np.stack([1 + np.cos(a), 0 * a, -np.sin(a)], axis=1), atol=1e-12
    )
    assert a[0] == angles[0] and a[-1] == angles[-1]


# ------------------------------------------------------------------------------ all channels


def test_the_lecture_slide_has_four_channels_three_collapsed():
    with pytest.raises(ValueError, match=r"declares count=134 but lists 28 numbers.*\(line 7\)"):
        parse_collada_channels(LECTURE_RIGHT_ARM)
    channels = parse_collada_channels(LECTURE_RIGHT_ARM, strict=False)
    assert [c.target for c in channels] == [
        "ele_R_shoulder/rotateY",
        "ele_R_shoulder/rotateZ",
        "ele_R_elbow/rotateX",
        "ele_R_elbow/rotateY.ANGLE",
    ]
    assert [c.n_keys for c in channels] == [0, 0, 0, ANGLES_IN_LECTURE]
    assert [c.line for c in channels] == [2, 3, 4, 5]
    times, angles = parse_collada_animation(LECTURE_ELBOW_ROTATE_Y, strict=False)
    np.testing.assert_array_equal(channels[-1].times, times)
    np.testing.assert_array_equal(channels[-1].values, angles)
    assert channels[-1].interpolation == "LINEAR" and "26 keys" in repr(channels[-1])


def test_the_lecture_excerpt_drives_the_characters_right_elbow():
    body = assets.character()
    channels = parse_collada_channels(LECTURE_RIGHT_ARM, strict=False)
    clip = collada_clip(channels, body.skeleton, LECTURE_ARM_BONES, angle_unit="radians")
    assert list(clip.rotations) == ["forearm_r"] and clip.duration == pytest.approx(1.04)
    times, angles = channels[-1].times, channels[-1].values
    elbow = body.skeleton.joints[body.skeleton.index("forearm_r")]
    length = body.skeleton.bone_lengths[body.skeleton.index("forearm_r")]
    hand = body.skeleton.index("hand_r")
    for t in (0.0, 0.3, 0.41, 0.8, 1.04, 2.0):
        a = float(np.interp(t, times, angles))  # linear between keys, held outside
        world = body.world_frames(t, clip)
        # the forearm turns by a about its own y (world -y): its x (world -x) goes to (-cos a, 0, -sin a)
        np.testing.assert_allclose(
            world[hand, :3, 3], elbow + length * np.array([-np.cos(a), 0, -np.sin(a)]), atol=1e-9
        )
        np.testing.assert_allclose(
            world[: hand - 1], body.skeleton.bind_frames[: hand - 1], atol=1e-12
        )
    lifted = Character(body.mesh, body.skeleton, body.weights, {"collada": clip}).pose(0.4)
    right_hand = body.weights[0][:, 0] == hand
    assert lifted[right_hand, 2].min() > body.mesh.vertices[right_hand, 2].max()  # it went up
    assert np.all(np.isfinite(lifted))


def _words(numbers):
    return " ".join(map(str, numbers))


def _library(channels, *, ns=True):
    """A COLLADA document with one <animation> per (id, target, times, values, stride, interp)."""
    parts = []
    for ident, target, times, values, stride, interp in channels:
        n = len(times)
        names = " ".join([interp] * n)
        accessor = (
            '<technique_common><accessor source="#{}" count="{}" stride="{}"/></technique_common>'
        )
        inputs = (
            f'<input semantic="INPUT" source="#{ident}-in"/><input semantic="OUTPUT" '
            f'source="#{ident}-out"/><input semantic="INTERPOLATION" source="#{ident}-interp"/>'
        )
        parts.append(
            f"""    <animation id="{ident}">
      <source id="{ident}-in"><float_array id="{ident}-in-a" count="{n}">{_words(times)}</float_array>
        {accessor.format(f"{ident}-in-a", n, 1)}</source>
      <source id="{ident}-out"><float_array id="{ident}-out-a" count="{len(values)}">{_words(values)}</float_array>
        {accessor.format(f"{ident}-out-a", len(values) // stride, stride)}</source>
      <source id="{ident}-interp"><Name_array id="{ident}-interp-a" count="{n}">{names}</Name_array></source>
      <sampler id="{ident}-s">{inputs}</sampler>
      <channel source="#{ident}-s" target="{target}"/>
    </animation>"""
        )
    xmlns = ' xmlns="http://www.collada.org/2005/11/COLLADASchema"' if ns else ""
    body = "\n".join(parts)
    return f"""<?xml version="1.0" encoding="utf-8"?>
<COLLADA{xmlns} version="1.4.1">
  <library_animations>
   <animation id="arm">
{body}
   </animation>
  </library_animations>
</COLLADA>
"""


def _character_parts():
    body = assets.character()
    bones = {"Hips": "pelvis", "RShoulder": "upper_arm_r", "RElbow": "forearm_r", "RHand": "hand_r"}
    return body, bones


def test_a_full_document_with_every_kind_of_channel():
    body, bones = _character_parts()
    wrist = rotation_matrix([1, 0, 0], np.radians(40)) @ rotation_matrix([0, 0, 1], 0.3)
    m0, m1 = np.eye(4), np.eye(4)
    m0[:3, 3] = m1[:3, 3] = [0.14, 0, 0]
    m0[:3, :3] = rotation_matrix([0, 0, 1], 0.3)  # the file's rest orientation of the joint
    m1[:3, :3] = wrist
    document = _library(
        [
            ("sz", "RShoulder/rotateZ.ANGLE", [0, 1], [0, 60], 1, "LINEAR"),
            ("sy", "RShoulder/rotateY.ANGLE", [0, 0.5, 1], [0, -30, 20], 1, "LINEAR"),
            ("ey", "RElbow/rotateY(3)", [0.2, 1.0], [0, -90], 1, "LINEAR"),
            ("hips", "Hips/translate", [0, 1], [1, 2, 3, 1, 2, 3.5], 3, "LINEAR"),
            ("hand", "RHand/transform", [0, 1], list(m0.ravel()) + list(m1.ravel()), 16, "LINEAR"),
        ]
    )
    channels = parse_collada_channels(document)
    assert [c.target for c in channels] == [
        "RShoulder/rotateZ.ANGLE",
        "RShoulder/rotateY.ANGLE",
        "RElbow/rotateY(3)",
        "Hips/translate",
        "RHand/transform",
    ]
    assert channels[3].values.shape == (2, 3) and channels[4].values.shape == (2, 16)
    assert channels[0].line < channels[1].line < channels[4].line
    clip = collada_clip(channels, body.skeleton, bones)  # degrees, as COLLADA specifies
    names = body.skeleton.names
    R = clip.local_rotations
    # at the keys, the shoulder is R_z R_y (rotateZ written before rotateY)
    for t, z, y in ((0.5, 30.0, -30.0), (1.0, 60.0, 20.0)):
        expected = rotation_matrix([0, 0, 1], np.radians(z)) @ rotation_matrix(
            [0, 1, 0], np.radians(y)
        )
        np.testing.assert_allclose(R(t, names)[names.index("upper_arm_r")], expected, atol=1e-12)
    # one axis: exactly the linear angle between keys, and held before the first key
    for t, a in ((0.0, 0.0), (0.6, -45.0), (1.0, -90.0)):
        np.testing.assert_allclose(
            R(t, names)[names.index("forearm_r")],
            rotation_matrix([0, 1, 0], np.radians(a)),
            atol=1e-12,
        )
    # the matrix channel: the rotation relative to its first key
    np.testing.assert_allclose(
        R(1.0, names)[names.index("hand_r")], m0[:3, :3].T @ wrist, atol=1e-12
    )
    np.testing.assert_allclose(clip.root_translation(0.5), [0, 0, 0.25], atol=1e-12)
    other = collada_clip(channels, body.skeleton, bones, rotation_order="XYZ")
    assert not np.allclose(other.local_rotations(1.0, names)[6:12], R(1.0, names)[6:12])
    np.testing.assert_allclose(
        other.local_rotations(1.0, names)[names.index("upper_arm_r")],
        rotation_matrix([0, 1, 0], np.radians(20)) @ rotation_matrix([0, 0, 1], np.radians(60)),
        atol=1e-12,
    )


def test_collada_channel_errors_name_the_element_and_its_line(tmp_path):
    body, bones = _character_parts()
    good = [("ey", "RElbow/rotateY.ANGLE", [0, 1], [0, 90], 1, "LINEAR")]
    path = tmp_path / "arm.dae"
    path.write_text(_library(good, ns=False))
    assert read_collada_channels(path)[0].line == 12  # its <channel>
    with pytest.raises(ValueError, match=r"not valid XML: mismatched tag at line 3, column 3"):
        parse_collada_channels("<COLLADA>\n<library_animations>\n</COLLADA>")
    bad_count = _library(good).replace('count="2">0 90', 'count="3">0 90')
    with pytest.raises(
        ValueError, match=r"<float_array id='ey-out-a'> declares count=3.*\(line 8\)"
    ):
        parse_collada_channels(bad_count)
    short = _library([("ey", "RElbow/rotateY.ANGLE", [0, 1], [0], 1, "LINEAR")])
    with pytest.raises(
        ValueError, match=r"<animation id='ey'> \(line 5\) lists 2 times but 1 values"
    ):
        parse_collada_channels(short)
    assert parse_collada_channels(short, strict=False)[0].n_keys == 1
    with pytest.raises(
        ValueError, match=r"<channel> \(line 12\): target 'RElbow' is not 'node/sid'"
    ):
        parse_collada_channels(_library([("e", "RElbow", [0], [1], 1, "LINEAR")]))
    missing = _library(good).replace('source="#ey-s"', 'source="#nope"')
    with pytest.raises(ValueError, match=r"<channel> \(line 12\) refers to sampler 'nope'"):
        parse_collada_channels(missing)
    scale = parse_collada_channels(_library([("s", "RElbow/scale.X", [0], [2], 1, "LINEAR")]))
    with pytest.raises(ValueError, match=r"unknown target: channel 'RElbow/scale.X'.*line 12"):
        collada_clip(scale, body.skeleton, bones)
    with pytest.raises(ValueError, match=r"unknown target.*node 'RElbow', which is not in bones"):
        collada_clip(parse_collada_channels(_library(good)), body.skeleton, {})
    with pytest.raises(ValueError, match=r"maps 'RElbow' to 'elbow', which is not a bone"):
        collada_clip(parse_collada_channels(_library(good)), body.skeleton, {"RElbow": "elbow"})
    moves = parse_collada_channels(
        _library([("t", "RElbow/translate.X", [0, 1], [0.2, 0.3], 1, "LINEAR")])
    )
    with pytest.raises(ValueError, match=r"translates bone 'forearm_r', which is not a root"):
        collada_clip(moves, body.skeleton, bones)
    both = parse_collada_channels(
        _library(
            [
                ("t", "Hips/translate.X", [0, 1], [0.2, 0.3], 1, "LINEAR"),
                ("m", "Hips/transform", [0], list(np.eye(4).ravel()), 16, "LINEAR"),
            ]
        )
    )
    with pytest.raises(
        ValueError, match=r"bone 'pelvis' has both translation channels and a matrix"
    ):
        collada_clip(both, body.skeleton, bones)
    bezier = parse_collada_channels(
        _library([("b", "RElbow/rotateY.ANGLE", [0, 1], [0, 9], 1, "BEZIER")])
    )
    with pytest.raises(
        ValueError, match=r"line 12\): BEZIER interpolation is not supported for rotations"
    ):
        collada_clip(bezier, body.skeleton, bones)
    with pytest.raises(ValueError, match="angle_unit must be one of"):
        collada_clip(parse_collada_channels(_library(good)), body.skeleton, bones, angle_unit="rad")
    with pytest.raises(ValueError, match="none of the channels holds keys"):
        collada_clip(parse_collada_channels(LECTURE_RIGHT_ARM, strict=False)[:3], body.skeleton, {})


def test_the_collada_names_are_still_offered_by_tpskin_animation_in_a_fresh_interpreter():
    """They moved to tpskin.collada; ``from tpskin.animation import ...`` must not depend on the
    package having been used before (nor on tpskin.collada having been imported)."""
    import subprocess
    import sys

    import tpskin.collada

    code = (
        "import sys\n"
        f"from tpskin.animation import {', '.join(tpskin.collada.__all__)}\n"
        "import tpskin.collada\n"
        f"assert all(getattr(tpskin.animation, n) is getattr(tpskin.collada, n) "
        f"for n in {tpskin.collada.__all__!r})\n"
        "try:\n"
        "    from tpskin.animation import no_such_name\n"
        "except ImportError as exc:\n"
        "    print('refused:', exc)\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=120
    ).stdout
    assert "refused: cannot import name 'no_such_name'" in out

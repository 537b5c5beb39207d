"""The kit's rig files: the shipped characters' rigs read back and write back byte for byte, a
skeleton survives the round trip exactly, bad text is refused with a clear message."""

import numpy as np
import pytest

from tpskin import Clip, Skeleton, assets, rig
from tpskin.quaternions import quaternion_from_axis_angle


@pytest.mark.parametrize("name", assets.CHARACTERS)
def test_rig_json_round_trips_exactly(name):
    text = (assets.ASSETS_DIR / f"{name}.json").read_text()
    skeleton, clips, info = rig.rig_from_json(text)
    again = rig.rig_to_json(
        skeleton,
        list(clips.values()),
        name=info["name"],
        description=info["description"],
        weights=info["weights"],
    )
    assert again == text


def test_a_skeleton_and_a_clip_come_back_exactly():
    skeleton = Skeleton.from_joints(
        ["upper", "fore"], [-1, 0], [[0, 0, 0], [1, 0, 0.1]], tips={"fore": [2, 0.3, 0]}
    )
    bend = Clip("bend", 1.5, {"fore": ([0, 1], quaternion_from_axis_angle([0, 0, 1], [0, 1.0]))})
    text = rig.rig_to_json(skeleton, [bend], name="arm", description="two bones")
    again, clips, info = rig.rig_from_json(text)
    assert again.names == skeleton.names
    np.testing.assert_array_equal(again.parents, skeleton.parents)
    np.testing.assert_array_equal(again.bind_frames, skeleton.bind_frames)
    np.testing.assert_array_equal(again.tails, skeleton.tails)
    assert list(clips) == ["bend"] and clips["bend"].to_dict() == bend.to_dict()
    assert info == {
        "name": "arm",
        "description": "two bones",
        "weights": {"method": "bone_heat_weights", "max_influences": 4},
    }
    assert text.count("\n") > len(skeleton.names)  # one bone per line: a diff-friendly file


def test_rig_errors():
    with pytest.raises(ValueError, match="a rig file must be JSON"):
        rig.rig_from_json("{nope")
    with pytest.raises(ValueError, match="expected format 'tpskin-rig/1', got None"):
        rig.rig_from_json("{}")
    with pytest.raises(ValueError, match="missing or malformed entry 'bones'"):
        rig.rig_from_json('{"format": "tpskin-rig/1"}')


def test_the_rig_functions_are_still_names_of_assets():
    assert assets.rig_to_json is rig.rig_to_json and assets.rig_from_json is rig.rig_from_json
    assert assets.RIG_FORMAT == rig.RIG_FORMAT == "tpskin-rig/1"

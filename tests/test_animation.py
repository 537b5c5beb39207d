"""Keyframes and clips: interpolation with clamping, slerp against scipy, and an animation driving
the skeleton (the COLLADA channels are in test_collada.py)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation, Slerp

from tpskin import (
    Clip,
    Keyframes,
    Skeleton,
    interpolate_keyframes,
)
from tpskin.quaternions import quaternion_from_axis_angle, quaternion_to_matrix
from tpskin.rotations import rotation_matrix

# ------------------------------------------------------------------------------ interpolation


def test_linear_interpolation_hits_the_keys_and_clamps_at_the_ends():
    times, values = [0.0, 1.0, 3.0], [0.0, 2.0, -2.0]
    np.testing.assert_allclose(interpolate_keyframes(times, values, times), values)
    np.testing.assert_allclose(
        interpolate_keyframes(times, values, [0.5, 2.0, 2.5]), [1.0, 0.0, -1.0]
    )
    np.testing.assert_allclose(interpolate_keyframes(times, values, [-5.0, 10.0]), [0.0, -2.0])
    assert interpolate_keyframes(times, values, 0.5).shape == ()


def test_vector_values_and_query_shapes():
    times = [0.0, 2.0]
    values = [[0.0, 0.0, 0.0], [2.0, 4.0, 6.0]]
    out = interpolate_keyframes(times, values, np.array([[0.5, 1.0], [1.5, 2.0]]))
    assert out.shape == (2, 2, 3)
    np.testing.assert_allclose(out[0, 1], [1.0, 2.0, 3.0])


def test_step_holds_the_previous_key():
    times, values = [0.0, 1.0, 2.0], [5.0, 7.0, 9.0]
    np.testing.assert_allclose(
        interpolate_keyframes(times, values, [-1, 0, 0.99, 1.0, 1.5, 3], kind="step"),
        [5, 5, 5, 7, 7, 9],
    )


def test_cubic_passes_through_the_keys_and_reproduces_lines():
    times = np.array([0.0, 0.5, 1.5, 2.0, 3.0])
    t = np.linspace(0, 3, 31)
    np.testing.assert_allclose(
        interpolate_keyframes(times, 2 * times + 1, t, kind="cubic"), 2 * t + 1, atol=1e-12
    )
    values = np.sin(times)
    np.testing.assert_allclose(
        interpolate_keyframes(times, values, times, kind="cubic"), values, atol=1e-12
    )
    np.testing.assert_allclose(
        interpolate_keyframes(times, values, [-1.0, 9.0], kind="cubic"), values[[0, -1]]
    )


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(-1e3, 1e3), min_size=2, max_size=8, unique=True), st.floats(-2e3, 2e3))
def test_linear_interpolation_stays_between_neighbouring_keys(times, t):
    times = np.sort(np.array(times))
    if np.any(np.diff(times) < 1e-6):
        return
    values = np.cos(times)
    v = interpolate_keyframes(times, values, t)
    k = np.clip(np.searchsorted(times, t) - 1, 0, len(times) - 2)
    if t <= times[0]:
        assert v == values[0]
    elif t >= times[-1]:
        assert v == values[-1]
    else:
        lo, hi = sorted((values[k], values[k + 1]))
        assert lo - 1e-12 <= v <= hi + 1e-12


def test_slerp_keyframes_match_scipy():
    rng = np.random.default_rng(0)
    times = np.array([0.0, 0.4, 1.0, 2.5])
    rotations = Rotation.random(4, random_state=rng)
    quats = rotations.as_quat(scalar_first=True)
    quats[1] *= -1  # the same rotation: the interpolation must not care
    t = np.linspace(-0.5, 3.0, 37)
    ours = interpolate_keyframes(times, quats, t, kind="slerp")
    theirs = Slerp(times, rotations)(np.clip(t, times[0], times[-1])).as_matrix()
    np.testing.assert_allclose(quaternion_to_matrix(ours), theirs, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(ours, axis=1), 1.0)


@pytest.mark.parametrize("loop", [False, True])
def test_a_clips_pose_is_each_channels_slerp_by_scipy(loop):
    """Clip.local_rotations blends every channel in one call: each bone against scipy's own Slerp
    of its keys (their own times, a one-key channel, bones without a channel, t outside the clip)."""
    rng = np.random.default_rng(1)
    channels = {"a": [0.0, 0.3, 1.0, 2.0], "c": [0.5, 1.5], "d": [2.0]}
    if loop:
        channels = {"a": [0.0, 0.7, 2.0], "c": [0.0, 1.1, 1.2, 2.0]}
    rotations = {
        bone: Rotation.random(len(times), random_state=rng) for bone, times in channels.items()
    }
    if loop:  # a looping channel closes: its last key is its first
        rotations = {b: Rotation.concatenate([r[:-1], r[:1]]) for b, r in rotations.items()}
    clip = Clip(
        "random",
        2.0,
        {b: (channels[b], rotations[b].as_quat(scalar_first=True)) for b in channels},
        loop=loop,
    )
    names = ["a", "b", "c", "d"]
    for t in np.linspace(-1.0, 5.0, 61):
        local = np.mod(t, 2.0) if loop else np.clip(t, 0.0, 2.0)
        ours = clip.local_rotations(t, names)
        for i, bone in enumerate(names):
            if bone not in channels:
                np.testing.assert_array_equal(ours[i], np.eye(3))
                continue
            times = np.array(channels[bone])
            if len(times) == 1:
                theirs = rotations[bone][0].as_matrix()
            else:
                theirs = Slerp(times, rotations[bone])(
                    np.clip(local, times[0], times[-1])
                ).as_matrix()
            np.testing.assert_allclose(ours[i], theirs, atol=1e-12, err_msg=f"{bone} at t = {t}")


def test_slerp_turns_at_constant_speed():
    quarter = quaternion_from_axis_angle([0, 0, 1], np.pi / 2)
    frames = Keyframes([0.0, 1.0], [[1.0, 0, 0, 0], quarter], kind="slerp")
    np.testing.assert_allclose(
        frames(0.25), quaternion_from_axis_angle([0, 0, 1], np.pi / 8), atol=1e-12
    )


def test_keyframes_object():
    k = Keyframes([1.0, 2.0, 4.0], [0.0, 1.0, 0.0])
    assert (k.n_keys, k.start, k.end, k.duration) == (3, 1.0, 4.0, 3.0)
    np.testing.assert_allclose(k([0.0, 1.5, 3.0, 5.0]), [0.0, 0.5, 0.5, 0.0])
    assert "3 keys" in repr(k)
    times = np.array([0.0, 1.0])
    k = Keyframes(times, [1.0, 2.0])
    times[1] = 5.0  # the keyframes hold a copy
    assert k.end == 1.0


def test_keyframe_errors_are_clear():
    with pytest.raises(
        ValueError, match=r"times must increase strictly, got times\[1\] = 1.0 >= times\[2\] = 1.0"
    ):
        interpolate_keyframes([0.0, 1.0, 1.0], [0, 1, 2], 0.5)
    with pytest.raises(ValueError, match=r"values must have shape \(n_keys, ...\) with n_keys = 3"):
        interpolate_keyframes([0.0, 1.0, 2.0], [0, 1], 0.5)
    with pytest.raises(ValueError, match="kind must be one of"):
        interpolate_keyframes([0.0, 1.0], [0, 1], 0.5, kind="bezier")
    with pytest.raises(
        ValueError, match=r"slerp keyframes must be quaternions of shape \(n_keys, 4\)"
    ):
        interpolate_keyframes([0.0, 1.0], [[0, 1, 0], [1, 0, 0]], 0.5, kind="slerp")


# ------------------------------------------------------------------------------ interpolation ranges


@settings(max_examples=40, deadline=None)
@given(
    st.lists(st.floats(-10, 10), min_size=3, max_size=8),
    st.floats(-1.0, 9.0),
    st.sampled_from(["step", "linear"]),
)
def test_step_and_linear_stay_within_the_keys(values, t, kind):
    times = np.arange(len(values), dtype=float)
    v = interpolate_keyframes(times, values, t, kind=kind)
    assert min(values) - 1e-12 <= v <= max(values) + 1e-12
    np.testing.assert_allclose(interpolate_keyframes(times, values, times, kind=kind), values)


def test_cubic_hits_its_keys_and_stays_close_to_their_range():
    times = np.array([0.0, 0.3, 1.0, 1.2, 2.0])
    values = np.array([0.0, 1.0, -1.0, 0.5, 0.2])
    np.testing.assert_allclose(interpolate_keyframes(times, values, times, kind="cubic"), values)
    dense = interpolate_keyframes(times, values, np.linspace(-1, 3, 401), kind="cubic")
    spread = values.max() - values.min()
    # a natural spline may overshoot, but not wildly: within half the keys' spread here
    assert values.min() - 0.5 * spread < dense.min() and dense.max() < values.max() + 0.5 * spread


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.floats(-1.0, 3.0))
def test_slerp_keeps_unit_quaternions(seed, t):
    quats = Rotation.random(4, random_state=np.random.default_rng(seed)).as_quat(scalar_first=True)
    quats *= [[1.0], [-3.0], [0.5], [2.0]]  # any length and sign: normalised, the short way
    q = interpolate_keyframes([0.0, 0.5, 1.5, 2.0], quats, t, kind="slerp")
    assert abs(np.linalg.norm(q) - 1.0) < 1e-12


# ------------------------------------------------------------------------------ clips


def _wave_clip(**kwargs):
    angles = np.radians([0.0, 90.0, 0.0])
    q = quaternion_from_axis_angle([0, 0, 1], angles)
    return Clip("wave", 2.0, {"fore": ([0.0, 1.0, 2.0], q)}, **kwargs)


def test_clip_drives_the_skeleton_through_forward_kinematics():
    skeleton = Skeleton.from_joints(
        ["upper", "fore"], [-1, 0], [[0, 0, 0], [1, 0, 0]], tips={"fore": [2, 0, 0]}
    )
    clip = _wave_clip()
    for t, degrees in [(0.0, 0.0), (0.5, 45.0), (1.0, 90.0), (1.5, 45.0), (2.0, 0.0)]:
        R = clip.local_rotations(t, skeleton.names)
        np.testing.assert_allclose(R[0], np.eye(3))
        np.testing.assert_allclose(
            R[1], rotation_matrix([0, 0, 1], np.radians(degrees)), atol=1e-12
        )
        tip = skeleton.pose(R)[1] @ [1.0, 0, 0, 1]
        a = np.radians(degrees)
        np.testing.assert_allclose(tip[:3], [1 + np.cos(a), np.sin(a), 0], atol=1e-12)


def test_clamped_and_looping_clips():
    clamped, looping = _wave_clip(), _wave_clip(loop=True)
    names = ["upper", "fore"]
    assert clamped.time(-1.0) == 0.0 and clamped.time(7.0) == 2.0
    assert looping.time(2.5) == 0.5 and looping.time(-0.5) == 1.5
    np.testing.assert_allclose(
        looping.local_rotations(3.0, names), looping.local_rotations(1.0, names), atol=1e-12
    )
    np.testing.assert_allclose(clamped.local_rotations(3.0, names)[1], np.eye(3), atol=1e-12)
    assert "looping" in repr(looping) and "clamped" in repr(clamped)


def test_root_translation():
    clip = Clip("hop", 1.0, translation=([0.0, 1.0], [[0, 0, 0], [0, 0, 2.0]]))
    np.testing.assert_allclose(clip.root_translation(0.25), [0, 0, 0.5])
    np.testing.assert_allclose(Clip("still", 1.0).root_translation(0.5), [0, 0, 0])
    np.testing.assert_allclose(clip.local_rotations(0.5, ["a"]), [np.eye(3)])


def test_clip_round_trips_through_plain_data():
    clip = Clip(
        "hop",
        1.0,
        {"fore": ([0.0, 1.0], [[1.0, 0, 0, 0], [1.0, 0, 0, 0]])},
        ([0.0, 1.0], [[0, 0, 0], [0, 0, 0.0]]),
        loop=True,
    )
    again = Clip.from_dict(clip.to_dict())
    assert (again.name, again.duration, again.loop) == ("hop", 1.0, True)
    np.testing.assert_array_equal(again.rotations["fore"].values, clip.rotations["fore"].values)
    np.testing.assert_array_equal(again.translation.values, clip.translation.values)


def test_clip_errors_are_clear():
    q = [[1.0, 0, 0, 0], [0.0, 0, 0, 1]]
    with pytest.raises(ValueError, match="duration must be positive, got 0.0"):
        Clip("c", 0.0)
    with pytest.raises(ValueError, match=r"keys must lie in \[0, duration\] = \[0, 1\] s"):
        Clip("c", 1.0, {"a": ([0.0, 2.0], q)})
    with pytest.raises(ValueError, match="must be a slerp channel"):
        Clip("c", 1.0, {"a": Keyframes([0.0, 1.0], [0.0, 1.0])})
    with pytest.raises(ValueError, match=r"slerp keyframes must be quaternions of shape"):
        Clip("c", 1.0, {"a": ([0.0, 1.0], [0.0, 1.0])})
    with pytest.raises(ValueError, match="a looping clip needs keys at 0 and at duration = 1 s"):
        Clip("c", 1.0, {"a": ([0.0, 1.0], q)}, loop=True)
    with pytest.raises(ValueError, match=r"translation must hold displacements of shape"):
        Clip("c", 1.0, translation=([0.0, 1.0], [0.0, 1.0]))
    with pytest.raises(ValueError, match=r"animates bones \['a'\] that are not in"):
        Clip("c", 1.0, {"a": ([0.0, 1.0], q)}).local_rotations(0.5, ["b"])
    with pytest.raises(ValueError, match="t must be finite"):
        Clip("c", 1.0).time(np.nan)
    with pytest.raises(ValueError, match="loop must be True or False"):
        Clip("c", 1.0, loop="yes")
    # q and -q close a loop just as well
    Clip("c", 1.0, {"a": ([0.0, 1.0], [[1.0, 0, 0, 0], [-1.0, 0, 0, 0]])}, loop=True)


# ------------------------------------------------------------------------------ local transforms


def test_local_transforms_carry_the_root_translation_into_the_roots_frame():
    # a root that is not along x (its bind frame is rotated) and two roots: both move by d
    skeleton = Skeleton.from_joints(
        ["spine", "head", "other"],
        [-1, 0, -1],
        [[0, 0, 0], [0, 0, 1], [2, 0, 0]],
        tips={"head": [0, 0, 1.5], "other": [2, 1, 0]},
    )
    bend = quaternion_from_axis_angle([0, 1, 0], np.radians([0.0, 60.0]))
    clip = Clip(
        "move", 1.0, {"spine": ([0.0, 1.0], bend)}, ([0.0, 1.0], [[0, 0, 0], [0.3, -0.2, 0.5]])
    )
    for t in (0.0, 0.4, 1.0):
        X = clip.local_transforms(t, skeleton)
        assert X.shape == (3, 4, 4)
        np.testing.assert_allclose(X[:, :3, :3], clip.local_rotations(t, skeleton.names))
        np.testing.assert_allclose(X[1, :3, 3], 0.0)  # a child keeps its bind offset
        expected = skeleton.pose(clip.local_rotations(t, skeleton.names))
        expected[:, :3, 3] += clip.root_translation(t)  # every frame moves by d (world)
        np.testing.assert_allclose(skeleton.pose(X), expected, atol=1e-12)

"""Exercises of 09-character-animation: a channel between its keys (*images clés*), then a rotation channel.

Both take the keys of one channel and a time, as an animation file stores them (the lecture's COLLADA
``<animation>``: key times, then key values): ``interpolate_channel(times, values, t)`` for a number
(an angle), ``interpolate_rotation(times, quaternions, t)`` for a whole orientation with slerp. The
cases see every step the text teaches: the time clamped before the first and after the last key, the
search for the keys around ``t`` (also exactly on a key, the last one included), the fraction ``u``
of the way between them, and for rotations the short way round (``q`` and ``-q``) and a unit result.
"""

import numpy as np

from ..animation import LECTURE_ELBOW_ROTATE_Y, interpolate_keyframes
from ..assets import character
from ..collada import parse_collada_animation
from ..exercise_spec import Case, Exercise, Mismatch, close, looks_like
from ..quaternions import quaternion_from_axis_angle
from . import _random


# ------------------------------------------------------------------------------- the key search
def _segment(times, t, *, clamp=True, shift=0, per_second=False):
    """``(k, u)``: the keys ``k, k + 1`` around ``t`` and the fraction of the way between them.

    The slips a student makes, as options: no clamping (``u`` outside [0, 1] past the ends), the
    segment one off (``shift``), ``u`` in seconds instead of a fraction (``per_second``).
    """
    times = np.asarray(times, dtype=np.float64)
    if clamp:
        t = min(max(float(t), times[0]), times[-1])
    k = int(np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 2))
    k = int(np.clip(k + shift, 0, len(times) - 2))
    u = t - times[k] if per_second else (t - times[k]) / (times[k + 1] - times[k])
    return k, u


# ------------------------------------------------------------------------ interpolate_channel
def _interpolate_channel(times, values, t):
    """The reference: `tpskin.interpolate_keyframes` (linear, held outside the keys), as a float."""
    return float(interpolate_keyframes(times, values, t, kind="linear"))


def _channel(times, values, t, *, step=False, swap=False, **search):
    """Linear interpolation of a scalar channel, with the typical slips as options."""
    values = np.asarray(values, dtype=np.float64)
    k, u = _segment(times, t, **search)
    if step:
        return float(values[k])
    if swap:
        u = 1.0 - u
    return float((1.0 - u) * values[k] + u * values[k + 1])


def _lecture_elbow():
    """The lecture's channel ``ele_R_elbow_rotateY``: 26 keys from 0.04 s, angles in radians."""
    return parse_collada_animation(LECTURE_ELBOW_ROTATE_Y, strict=False)


def _channel_cases():
    times = np.array([0.0, 0.5, 1.0, 2.0])
    values = np.array([0.0, 2.0, -1.0, 3.0])
    lecture_times, lecture_angles = _lecture_elbow()
    return [
        Case(
            "half way between the two keys of [0, 1] s, values 0 and 10",
            ([0.0, 1.0], [0.0, 10.0], 0.5),
        ),
        Case(
            "keys 0.5 s apart, t = 0.625 s: a quarter of the way from the key at 0.5 s",
            (times, values, 0.625),
        ),
        Case("keys 1 s apart, t = 1.8 s: 80 % of the way to the last key", (times, values, 1.8)),
        Case("exactly on a key (t = 1 s): its own value", (times, values, 1.0)),
        Case("exactly on the last key (t = 2 s)", (times, values, 2.0)),
        Case(
            "before the first key (t = -1 s): the channel holds its first value",
            (times, values, -1.0),
        ),
        Case("after the last key (t = 5 s): it holds its last value", (times, values, 5.0)),
        Case(
            "the lecture's elbow channel (radians) at t = 0 s, before its first key (0.04 s)",
            (lecture_times, lecture_angles, 0.0),
        ),
        Case(
            "the lecture's elbow channel at t = 0.31 s, between two keys",
            (lecture_times, lecture_angles, 0.31),
        ),
    ]


def _swapped_or_step(times, values, t):
    """The value u and 1 - u swapped and STEP both give where they agree (t at the next key, u = 1:
    both return values[k]), else NaN (no match: the diagnoses after it tell the two apart)."""
    swapped = _channel(times, values, t, swap=True)
    return swapped if np.isclose(swapped, _channel(times, values, t, step=True)) else np.nan


CHANNEL_DIAGNOSES = (
    looks_like(
        lambda v, times, values, t: _channel(times, values, t, clamp=False),
        "no clamping: outside its keys the line goes on (extrapolates); the channel must hold "
        "values[0] before times[0] and values[-1] after times[-1]",
    ),
    looks_like(
        lambda v, times, values, t: _swapped_or_step(times, values, t),
        "this is values[k] where t is at the next key (u = 1), whose value it should be: u and "
        "1 - u swapped give this, and so does taking the key before t without blending; the cases "
        "between two keys tell which",
    ),
    looks_like(
        lambda v, times, values, t: _channel(times, values, t, step=True),
        "this is the value of the key before t (STEP interpolation): blend it with the next key",
    ),
    looks_like(
        lambda v, times, values, t: _channel(times, values, t, shift=1),
        "the key search is off by one: this blends the two keys AFTER the right ones; t lies "
        "between times[k] and times[k + 1] with times[k] <= t",
    ),
    looks_like(
        lambda v, times, values, t: _channel(times, values, t, shift=-1),
        "the key search is off by one: this blends the two keys BEFORE the right ones; t lies "
        "between times[k] and times[k + 1] with times[k] <= t <= times[k + 1]",
    ),
    looks_like(
        lambda v, times, values, t: _channel(times, values, t, per_second=True),
        "u is in seconds: divide t - times[k] by times[k + 1] - times[k], so that u goes from 0 "
        "to 1 between the two keys",
    ),
    looks_like(
        lambda v, times, values, t: _channel(times, values, t, swap=True),
        "u and 1 - u are swapped: at u = 0 (t on times[k]) the result is values[k]",
    ),
    looks_like(
        lambda v, times, values, t: np.degrees(v),
        "the result was turned into degrees: the channel's values are radians, return the "
        "interpolated number as it is",
    ),
)


# ---------------------------------------------------------------------- interpolate_rotation
def _interpolate_rotation(times, quaternions, t):
    """The reference: `tpskin.interpolate_keyframes` with ``kind="slerp"``."""
    return interpolate_keyframes(times, quaternions, t, kind="slerp")


def _rotation(times, quaternions, t, *, flip=True, blend="slerp", degrees=False, **search):
    """Slerp between the keys around ``t``, with the typical slips as options."""
    q = np.asarray(quaternions, dtype=np.float64)
    k, u = _segment(times, t, **search)
    if blend == "step":
        return q[k]
    q0, q1 = q[k], q[k + 1]
    d = float(q0 @ q1)
    if flip and d < 0:
        q1, d = -q1, -d
    if blend == "slerp":
        alpha = np.arccos(np.clip(d, -1.0, 1.0))
        if degrees:
            alpha = np.degrees(alpha)
        if abs(np.sin(alpha)) > 1e-12:
            out = (np.sin((1 - u) * alpha) * q0 + np.sin(u * alpha) * q1) / np.sin(alpha)
            return out / np.linalg.norm(out)
    out = (1 - u) * q0 + u * q1
    return out if blend == "lerp" else out / np.linalg.norm(out)


def _same_rotation_of_the_channel(expected, got):
    """One unit quaternion [w, x, y, z], the expected rotation (q or -q); else how far off it turns."""
    exp = np.asarray(expected, dtype=np.float64)
    try:
        arr = np.asarray(got, dtype=np.float64)
        norm = float(np.linalg.norm(arr)) if arr.shape == (4,) else None
    except (TypeError, ValueError):
        norm = None
    if norm is None:
        raise Mismatch(f"result: expected one quaternion [w, x, y, z], shape (4,), got {got!r}")
    if not abs(norm - 1.0) <= 1e-7:  # NaN fails too
        raise Mismatch(
            f"result: {np.round(arr, 4).tolist()} has norm {norm:.6g}, not 1: no rotation"
        )
    if not (close(arr, exp, atol=1e-7) or close(arr, -exp, atol=1e-7)):
        # the angle of the rotation that takes the expected one to the result
        apart = np.degrees(2.0 * np.arccos(min(1.0, abs(float(arr @ exp)))))
        raise Mismatch(
            f"result: expected ±{np.round(exp, 4).tolist()}, got {np.round(arr, 4).tolist()}, a "
            f"rotation {apart:.3g}° away"
        )


def _up_to_sign(got, candidate):
    return close(got, candidate, atol=1e-7) or close(got, -np.asarray(candidate), atol=1e-7)


def _about(axis, degrees):
    return quaternion_from_axis_angle(axis, np.radians(degrees))


def _rotation_cases():
    identity = np.array([1.0, 0.0, 0.0, 0.0])
    quarter_z = _about([0, 0, 1], 90.0)
    times = np.array([0.5, 1.5, 2.5])
    keys = np.stack([identity, _about([1, 0, 0], 60.0), _about([0, 1, 1], 100.0)])
    wide = np.stack([identity, _about([0, 0, 1], 40.0), _about([0, 0, 1], 190.0)])
    walk = character().clips["walk"].rotations["thigh_l"]
    return [
        Case(
            "half way from the identity to a quarter turn about z: an eighth of a turn",
            ([0.0, 1.0], np.stack([identity, quarter_z]), 0.5),
        ),
        Case("keys at 0.5, 1.5, 2.5 s, t = 1.9 s: 40 % of the way", (times, keys, 1.9)),
        Case("exactly on the middle key (t = 1.5 s)", (times, keys, 1.5)),
        Case("exactly on the last key (t = 2.5 s)", (times, keys, 2.5)),
        Case("before the first key (t = 0 s): the first rotation", (times, keys, 0.0)),
        Case("after the last key (t = 9 s): the last rotation", (times, keys, 9.0)),
        Case(
            "the next key stored as -q (w < 0): the same rotation, take the short way round",
            ([0.0, 1.0], np.stack([identity, -_about([1, 0, 0], 120.0)]), 0.5),
        ),
        Case(
            "a 150° turn between keys 1.6 s apart, a quarter of the way (slerp turns at constant speed)",
            ([0.0, 0.4, 2.0], wide, 0.8),
        ),
        Case("the character's left thigh in its walk, t = 0.37 s", (walk.times, walk.values, 0.37)),
    ]


ROTATION_DIAGNOSES = (
    looks_like(
        lambda q, times, quaternions, t: _rotation(times, quaternions, t, clamp=False),
        "no clamping: past its keys the rotation keeps turning; hold the first key before "
        "times[0] and the last one after times[-1]",
        same=_up_to_sign,
    ),
    looks_like(
        lambda q, times, quaternions, t: _rotation(times, quaternions, t, blend="step"),
        "this is the key before t (STEP): slerp from it towards the next key",
        same=_up_to_sign,
    ),
    looks_like(
        lambda q, times, quaternions, t: _rotation(times, quaternions, t, shift=1),
        "the key search is off by one: this slerps between the two keys AFTER the right ones",
        same=_up_to_sign,
    ),
    looks_like(
        lambda q, times, quaternions, t: _rotation(times, quaternions, t, shift=-1),
        "the key search is off by one: this slerps between the two keys BEFORE the right ones",
        same=_up_to_sign,
    ),
    looks_like(
        lambda q, times, quaternions, t: _rotation(times, quaternions, t, flip=False),
        "this goes the long way round: when q_k · q_k+1 < 0, use -q_k+1 (the same rotation, "
        "the shorter arc)",
        same=_up_to_sign,
    ),
    looks_like(
        lambda q, times, quaternions, t: _rotation(times, quaternions, t, blend="lerp"),
        "this is the straight blend (1 - u) q_k + u q_k+1: it cuts through the sphere and is not "
        "a unit quaternion; slerp follows the sphere (the formula's sines)",
        same=_up_to_sign,
    ),
    looks_like(
        lambda q, times, quaternions, t: _rotation(times, quaternions, t, blend="nlerp"),
        "this is nlerp, the normalised straight blend: the right path, not at constant speed; use "
        "the sines of the slerp formula",
        same=_up_to_sign,
    ),
    looks_like(
        lambda q, times, quaternions, t: _rotation(times, quaternions, t, degrees=True),
        "alpha was turned into degrees: np.arccos gives radians, and np.sin takes radians",
        same=_up_to_sign,
    ),
    looks_like(
        lambda q, times, quaternions, t: _rotation(times, quaternions, t, per_second=True),
        "u is in seconds: divide t - times[k] by times[k + 1] - times[k] (u goes from 0 to 1)",
        same=_up_to_sign,
    ),
)


# ------------------------------------------------------------------------ cases not seen
def _random_times(rng):
    """4 to 7 increasing key times, 0.2 to 1 s apart, from a random start."""
    steps = rng.uniform(0.2, 1.0, size=int(rng.integers(4, 8)))
    return float(rng.uniform(-1.0, 1.0)) + np.cumsum(steps) - steps[0]


def _random_instants(rng, times):
    """Two times between keys, one before the first key and one after the last."""
    return [
        ("between two keys", float(rng.uniform(times[0], times[-1]))),
        ("between two other keys", float(rng.uniform(times[0], times[-1]))),
        ("before the first key", float(times[0] - rng.uniform(0.1, 2.0))),
        ("after the last key", float(times[-1] + rng.uniform(0.1, 2.0))),
    ]


def _channel_unseen(rng):
    times = _random_times(rng)
    values = rng.normal(size=len(times))
    return [
        Case(f"{len(times)} random keys, a time {where}", (times, values, t))
        for where, t in _random_instants(rng, times)
    ]


def _rotation_unseen(rng):
    times = _random_times(rng)
    keys = _random.unit_quaternions(rng, len(times))
    for k in range(1, len(keys)):  # every next key in the other hemisphere: take the short way
        if keys[k - 1] @ keys[k] > 0:
            keys[k] = -keys[k]
    return [
        Case(
            f"{len(times)} random rotation keys (signs alternating), a time {where}",
            (times, keys, t),
        )
        for where, t in _random_instants(rng, times)
    ]


#: This chapter's exercises, collected by `tpskin.exercises`.
EXERCISES = (
    Exercise(
        "interpolate_channel",
        reference=_interpolate_channel,
        random_cases=_channel_unseen,
        cases=_channel_cases,
        hints=(
            "draw it: the two keys around t are two points (times[k], values[k]) and (times[k + "
            "1], values[k + 1]), and the value at t lies on the segment between them, the fraction "
            "u = (t - times[k]) / (times[k + 1] - times[k]) of the way along. Outside the keys "
            "there is no segment: the channel holds its end value.",
            "clamp first, t = min(max(t, times[0]), times[-1]); then find k with times[k] <= t <= "
            "times[k + 1]: a loop over k from 0 to len(times) - 2 that stops at the first "
            "t <= times[k + 1] (t on the last key: k = len(times) - 2).",
            "u goes from 0 at times[k] to 1 at times[k + 1]; the value is (1 - u) * values[k] + "
            "u * values[k + 1] (at u = 0 all of values[k], at u = 1 all of values[k + 1]).",
            "t = min(max(t, times[0]), times[-1]); k = 0; while k < len(times) - 2 and t > "
            "times[k + 1]: k += 1; u = (t - times[k]) / (times[k + 1] - times[k]); return "
            "float((1 - u) * values[k] + u * values[k + 1]).",
        ),
        diagnoses=CHANNEL_DIAGNOSES,
    ),
    Exercise(
        "interpolate_rotation",
        reference=_interpolate_rotation,
        random_cases=_rotation_unseen,
        cases=_rotation_cases,
        compare=_same_rotation_of_the_channel,
        hints=(
            "the same search as interpolate_channel gives k and u; then slerp from q0 = "
            "quaternions[k] to q1 = quaternions[k + 1] by u.",
            "d = q0 @ q1; if d < 0, q1 = -q1 and d = -d (the same rotation, the short way); alpha "
            "= np.arccos(np.clip(d, -1, 1)); if alpha is tiny (sin(alpha) < 1e-9), return the "
            "normalised (1 - u) q0 + u q1.",
            "q = (np.sin((1 - u) * alpha) * q0 + np.sin(u * alpha) * q1) / np.sin(alpha); return "
            "q / np.linalg.norm(q) (a unit quaternion, also after rounding).",
        ),
        diagnoses=ROTATION_DIAGNOSES,
    ),
)

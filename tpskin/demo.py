"""The one-command demo (``tpskin demo``): the collapsing elbow and a walk, rendered off-screen.

Two pictures made from the shipped character (`tpskin.assets.character`), without a notebook:

* `elbow_comparison` -- the right elbow bent to 150 degrees (the end of the ``elbow_bend`` clip) with
  rigid, linear blend (LBS) and dual quaternion (DQS) skinning side by side, a PNG. The skin is
  coloured by `bone_distance_ratio`, its distance to the skeleton divided by that distance at rest:
  blue where it sinks towards the bones (LBS's collapsing elbow), red where it swells (DQS's bulge).
* `walk_animation` -- one loop of the ``walk`` clip as a looping GIF, played at the clip's real speed
  (`gif_frame_durations`); `clip_animation` does the same for any clip of a character (notebook 08).

Like every figure of the kit they go through `tpskin.viewer.Figure`; this module imports the viewer
only inside the functions that draw, so that ``import tpskin.demo`` stays light.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = [
    "ELBOW_CLIP",
    "WALK_CLIP",
    "MIN_FRAME_MS",
    "distance_to_bones",
    "bone_distance_ratio",
    "gif_frame_durations",
    "elbow_comparison",
    "walk_animation",
    "clip_times",
    "clip_animation",
]

#: The clips the demo plays (the names of `tpskin.assets.character`'s clips).
ELBOW_CLIP = "elbow_bend"
WALK_CLIP = "walk"

#: GIF frames last a whole number of hundredths of a second, and browsers play frames shorter than
#: 20 ms at 100 ms: the shortest frame the demo writes.
MIN_FRAME_MS = 20

_METHOD_TITLES = {"rigid": "rigid", "lbs": "LBS", "dqs": "DQS"}


def _size(size, name="size"):
    try:
        width, height = (int(s) for s in size)
    except (TypeError, ValueError):
        raise ValueError(
            f"{name} must be a pair (width, height) of integers, got {size!r}"
        ) from None
    if width < 16 or height < 16:
        raise ValueError(f"{name} must be at least 16 x 16 pixels, got {width} x {height}")
    return width, height


def distance_to_bones(points, segments) -> np.ndarray:
    """The distance from each point to the nearest bone, the bones drawn as segments.

    Parameters
    ----------
    points : array_like, shape (n_points, 3)
        The skin's vertices, say.
    segments : array_like, shape (n_bones, 2, 3)
        Each bone's start and end (`tpskin.Skeleton.bone_segments`, `tpskin.Character.bone_segments`).

    Returns
    -------
    ndarray, shape (n_points,)
        ``min_j d(p, [a_j b_j])``, with ``d`` the distance to a segment (`tpskin.point_segment_distance`).

    Raises
    ------
    ValueError
        If ``segments`` is not an ``(n_bones, 2, 3)`` array of at least one bone.

    Examples
    --------
    Two bones along x, from 0 to 1 and from 1 to 2: a point 0.5 above the joint is 0.5 from both, one
    beyond the end of the second bone is as far as its tip:

    >>> bones = [[[0, 0, 0], [1, 0, 0]], [[1, 0, 0], [2, 0, 0]]]
    >>> distance_to_bones([[1.0, 0.5, 0.0], [3.0, 0.0, 0.0]], bones).tolist()
    [0.5, 1.0]
    """
    from ._validate import as_points
    from .weights import point_segment_distance

    segments = np.asarray(segments, dtype=np.float64)
    if segments.ndim != 3 or segments.shape[1:] != (2, 3) or len(segments) == 0:
        raise ValueError(
            f"segments must have shape (n_bones, 2, 3) with n_bones >= 1, got {segments.shape}"
        )
    points = as_points(points, "points")
    return point_segment_distance(points, segments[:, 0], segments[:, 1]).min(axis=1)


def bone_distance_ratio(character, vertices, t, clip=None) -> np.ndarray:
    """How far the skin is from the skeleton at time ``t``, relative to the bind pose.

    Parameters
    ----------
    character : tpskin.Character
    vertices : array_like, shape (n_vertices, 3)
        The skinned mesh at time ``t`` of ``clip`` (`tpskin.Character.pose`).
    t : float
        Seconds into ``clip``.
    clip : str, optional
        One of ``character.clips``; the first by default.

    Returns
    -------
    ndarray, shape (n_vertices,)
        ``d_t(v) / d_0(v)``, where ``d`` is the distance from a vertex to the nearest bone segment
        (`distance_to_bones`) in the pose and in the bind pose: 1 where the skin keeps its
        thickness, below 1 where it collapses onto the bones, above 1 where it bulges.

    Examples
    --------
    The bind pose keeps every distance; the elbow bent by LBS loses thickness somewhere:

    >>> from tpskin import assets
    >>> body = assets.character()
    >>> bool(np.allclose(bone_distance_ratio(body, body.mesh.vertices, None), 1.0))
    True
    >>> bent = body.pose(2.0, "elbow_bend", method="lbs")
    >>> float(bone_distance_ratio(body, bent, 2.0, "elbow_bend").min()) < 0.8
    True
    """
    rest = distance_to_bones(character.mesh.vertices, character.bone_segments())
    posed = distance_to_bones(vertices, character.bone_segments(t, clip))
    return posed / np.maximum(rest, 1e-12)


def gif_frame_durations(duration, frames) -> list[int]:
    """How long each of ``frames`` GIF frames lasts so that they play in ``duration`` seconds.

    GIF stores delays in hundredths of a second: the delays are rounded so that frame ``k`` starts at
    the hundredth nearest to ``k * duration / frames`` and the whole loop lasts ``duration``.

    Parameters
    ----------
    duration : float
        Seconds the loop lasts (a clip's duration).
    frames : int
        Number of frames, at least 2.

    Returns
    -------
    list of int
        Milliseconds per frame (multiples of 10), summing to ``duration`` rounded to 10 ms.

    Raises
    ------
    ValueError
        If ``frames`` is less than 2 or the frames would last less than `MIN_FRAME_MS`.

    Examples
    --------
    >>> gif_frame_durations(1.2, 24) == [50] * 24    # the walk at 20 frames per second
    True
    >>> gif_frame_durations(1.0, 3), sum(gif_frame_durations(1.0, 3))
    ([330, 340, 330], 1000)
    """
    frames = int(frames)
    if frames < 2:
        raise ValueError(f"frames must be at least 2, got {frames}")
    most = int(duration * 1000 // MIN_FRAME_MS)
    if frames > most:
        raise ValueError(
            f"frames must be at most {most} for a {duration:g} s loop (frames shorter than "
            f"{MIN_FRAME_MS} ms play slowly in browsers), got {frames}"
        )
    starts = [round(k * duration * 100 / frames) for k in range(frames + 1)]
    return [10 * (starts[k + 1] - starts[k]) for k in range(frames)]


def elbow_comparison(path, *, size=(400, 400), character=None, t=None):
    """The collapsing elbow on the character: rigid, LBS and DQS side by side, written as a PNG.

    Parameters
    ----------
    path : str or path-like
        The PNG to write (its folder must exist).
    size : (int, int), default (400, 400)
        Width and height of *one* view; the picture is ``3 * width`` by ``height``.
    character : tpskin.Character, optional
        Defaults to `tpskin.assets.character`; it needs a clip named `ELBOW_CLIP` that bends the right
        elbow (bone ``forearm_r``).
    t : float, optional
        The time of the clip to show; defaults to its end (the elbow bent to 150 degrees).

    Returns
    -------
    pathlib.Path
        ``path``.

    Notes
    -----
    The camera looks down on the right elbow from above and in front (the arm bends in the horizontal
    plane), framing the skin within 20 cm of the elbow's side of the forearm (`tpskin.viewer.Figure.frame`).
    The colour is `bone_distance_ratio` on a blue-white-red scale from 0.5 to 1.5: LBS's elbow turns blue (the
    collapse: the blend of two rotations is no rotation), DQS's stays white with a little red on the
    outside (its bulge), rigid skinning is white but cracked at the joint.
    """
    from . import assets
    from .viewer import Figure

    width, height = _size(size)
    character = assets.character() if character is None else character
    clip = character.clip(ELBOW_CLIP)
    t = clip.duration if t is None else float(t)
    methods = ("rigid", "lbs", "dqs")
    titles = [
        "rigid: cracks at the joint",
        "LBS: collapses (blue)",
        "DQS: kept, bulges (red)",
    ]
    fig = Figure(window_size=(3 * width, height), n_views=3, titles=titles)
    try:
        poses = [character.pose(t, clip, method=method) for method in methods]
        for k, (method, posed) in enumerate(zip(methods, poses, strict=True)):
            fig.add_mesh(
                posed,
                character.mesh.faces,
                name=method,
                at=k,
                edges=False,
                shading="smooth",
                scalars=bone_distance_ratio(character, posed, t, clip),
                cmap="coolwarm",
                clim=(0.5, 1.5),
            )
        segments = character.bone_segments(t, clip)
        forearm = character.skeleton.names.index("forearm_r")
        elbow, wrist = segments[forearm]
        # between the elbow and the middle of the forearm, so that the arm's two halves are in view
        center = elbow + 0.35 * (wrist - elbow)
        near = np.concatenate(
            [posed[np.linalg.norm(posed - center, axis=1) < 0.2] for posed in poses]
        )
        fig.frame(near, direction=(0.2, 0.5, -1.0), up=(0.0, 1.0, 0.0), zoom=0.9)
        fig.screenshot(path)
    finally:
        fig.close()
    return Path(path)


def walk_animation(
    path,
    *,
    frames=24,
    size=(400, 400),
    method="dqs",
    character=None,
    progress=None,
):
    """One loop of the character's walk, written as a looping GIF that plays at the clip's speed.

    `clip_animation` of `WALK_CLIP` (``character`` defaults to `tpskin.assets.character`; it needs a
    looping clip of that name): 24 frames of the 1.2 s walk play at 20 frames per second. Parameters,
    returns and errors as there.
    """
    return clip_animation(
        path,
        WALK_CLIP,
        frames=frames,
        size=size,
        method=method,
        character=character,
        progress=progress,
    )


def clip_times(clip, frames) -> np.ndarray:
    """The times at which `clip_animation` poses ``frames`` frames of ``clip``.

    A looping clip's loop closes on itself: ``k * duration / frames`` for ``k = 0 .. frames - 1`` (the
    next frame would be the first again). A clamped clip ends on its last pose: ``frames`` times
    evenly from 0 to ``duration``, both included.

    Examples
    --------
    >>> from tpskin import Clip
    >>> np.round(clip_times(Clip("cycle", 1.2, loop=True), 4), 9).tolist()  # 1.2 s is the first again
    [0.0, 0.3, 0.6, 0.9]
    >>> clip_times(Clip("once", 1.5), 4).tolist()  # ends on the last pose
    [0.0, 0.5, 1.0, 1.5]
    """
    frames = int(frames)
    if frames < 2:
        raise ValueError(f"frames must be at least 2, got {frames}")
    if clip.loop:
        return np.arange(frames) * clip.duration / frames
    return np.linspace(0.0, clip.duration, frames)


def clip_animation(
    path,
    clip,
    *,
    frames=24,
    size=(400, 400),
    method="dqs",
    character=None,
    progress=None,
):
    """One clip of a character, written as a looping GIF that plays at the clip's speed.

    Parameters
    ----------
    path : str or path-like
        The GIF to write (its folder must exist).
    clip : str or tpskin.Clip
        One of ``character.clips`` (`tpskin.Character.clip`).
    frames : int, default 24
        Frames of the GIF, posed at `clip_times` (a looping clip's loop closes, a clamped clip ends on
        its last pose) and played in the clip's ``duration`` (`gif_frame_durations`).
    size : (int, int), default (400, 400)
        Width and height of the frames in pixels.
    method : {"lbs", "dqs", "rigid"}
        The skinning method (`tpskin.Character.pose`).
    character : tpskin.Character, optional
        Defaults to `tpskin.assets.character`. Drawn z up (the kit's characters), standing on a floor.
    progress : callable, optional
        Called as ``progress(done, frames)`` after each frame is rendered.

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    ValueError
        For an unknown ``method`` or clip, or a frame count `gif_frame_durations` refuses.

    Notes
    -----
    The camera stays where it is for the whole clip, in front of the character, to its left and a
    little above, far enough for every frame to fit. All frames share one 256-colour palette (made
    from the first and middle frames), so that the colours do not flicker from frame to frame.
    """
    from PIL import Image

    from . import assets
    from .character import SKINNING_METHODS
    from .viewer import Figure

    if method not in SKINNING_METHODS:
        raise ValueError(f"method must be one of {SKINNING_METHODS}, got {method!r}")
    width, height = _size(size)
    character = assets.character() if character is None else character
    clip = character.clip(clip)
    durations = gif_frame_durations(clip.duration, frames)
    poses = [character.pose(t, clip, method=method) for t in clip_times(clip, len(durations))]

    fig = Figure(window_size=(width, height), title=f"{clip.name}, {_METHOD_TITLES[method]}")
    try:
        everything = np.concatenate(poses)
        lo, hi = everything.min(axis=0), everything.max(axis=0)
        margin = 0.25 * float(np.ptp(everything[:, :2], axis=0).max())
        floor = assets.grid(
            9, 9, width=hi[0] - lo[0] + 2 * margin, depth=hi[1] - lo[1] + 2 * margin
        )
        floor_vertices = floor.vertices + [lo[0] - margin, lo[1] - margin, lo[2]]
        fig.add_mesh(floor_vertices, floor.faces, name="floor", color="#d9dde3", edges=True)
        fig.add_mesh(poses[0], character.mesh.faces, name="body", edges=False, shading="smooth")
        fig.frame(everything, direction=(-0.45, 1.0, -0.35))  # every pose of the clip in view
        pictures = []
        for k, posed in enumerate(poses):
            fig.update("body", posed)
            pictures.append(Image.fromarray(fig.image()))
            if progress is not None:
                progress(k + 1, len(poses))
    finally:
        fig.close()

    sample = Image.new("RGB", (width, 2 * height))
    sample.paste(pictures[0], (0, 0))
    sample.paste(pictures[len(pictures) // 2], (0, height))
    palette = sample.quantize(colors=256, method=Image.Quantize.MEDIANCUT)
    indexed = [p.quantize(palette=palette, dither=Image.Dither.NONE) for p in pictures]
    indexed[0].save(
        path,
        format="GIF",
        save_all=True,
        append_images=indexed[1:],
        duration=durations,
        loop=0,
        disposal=1,
        optimize=False,
    )
    return Path(path)

"""``tpskin demo``: the collapsing-elbow picture and the walk's GIF, rendered off-screen."""

import contextlib
import io
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest
from PIL import Image, ImageSequence

from tpskin.cli import main
from tpskin.demo import elbow_comparison, gif_frame_durations, walk_animation

WIDTH, HEIGHT, FRAMES = 200, 160, 4


def _run(argv):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(argv)
    return code, out.getvalue(), err.getvalue()


@pytest.fixture(scope="module")
def demo_run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("demo") / "made-by-the-command"
    size = f"{WIDTH}x{HEIGHT}"
    code, out, err = _run(["demo", "--out", str(folder), "--size", size, "--frames", str(FRAMES)])
    return folder, code, out, err


def _panels(path):
    with Image.open(path) as image:
        picture = np.asarray(image.convert("RGB")).astype(int)
    assert picture.shape == (HEIGHT, 3 * WIDTH, 3)
    return [picture[:, k * WIDTH : (k + 1) * WIDTH] for k in range(3)]


def _drawn(panel):
    """Pixels that are not the white background."""
    return np.any(panel < 245, axis=-1)


def test_the_command_says_what_it_wrote_and_how_long_it_took(demo_run):
    folder, code, out, err = demo_run
    assert code == 0, err
    lines = out.splitlines()
    assert len(lines) == 2, out
    for line, name in zip(lines, ("elbow.png", "walk.gif"), strict=True):
        assert line.startswith(f"wrote {folder / name} ") and line.endswith(" s"), line
        assert (folder / name).stat().st_size > 0
    assert f"{FRAMES}/{FRAMES}" in err  # the progress bar got to its end


def _blue(panel):
    return (panel[..., 2] - panel[..., 0]) > 40


def _red(panel):
    return (panel[..., 0] - panel[..., 2]) > 40


def _skin(frame):
    """The character's pixels (its skin is orange; the floor is grey-blue, the title black)."""
    return (frame[..., 0] > 120) & (frame[..., 0] - frame[..., 2] > 40)


def test_the_elbow_picture_is_three_shaded_arms(demo_run):
    for panel in _panels(demo_run[0] / "elbow.png"):
        assert len(np.unique(panel.reshape(-1, 3), axis=0)) > 50  # shaded, not flat or blank
        drawn = _drawn(panel)
        assert drawn.mean() > 0.15  # the arm is close up, not a speck
        assert not drawn.all(axis=0).any()  # not drowned: background in every column


def test_the_colours_say_lbs_collapses_and_dqs_bulges(demo_run):
    """The skin's distance to the bones over that at rest: blue where it sinks, red where it swells."""
    rigid, lbs, dqs = _panels(demo_run[0] / "elbow.png")
    for a, b in ((rigid, lbs), (lbs, dqs)):  # three different skins
        assert np.any(np.abs(a - b) > 30, axis=-1).mean() > 0.01

    # shares of each view's arm, whatever the camera's distance
    def share(colour, panel):
        return colour(panel).sum() / _drawn(panel).sum()

    assert share(_blue, lbs) > 1.3 * share(_blue, dqs)  # LBS's elbow collapses
    assert share(_blue, lbs) > share(_blue, rigid)
    assert (
        share(_red, dqs) > 2 * share(_red, lbs) and share(_red, dqs) > 0.005
    )  # DQS's elbow bulges


def test_the_gif_loops_over_moving_frames_at_the_clip_speed(demo_run):
    with Image.open(demo_run[0] / "walk.gif") as gif:
        assert gif.n_frames == FRAMES
        assert gif.info.get("loop") == 0  # forever
        frames, durations = [], []
        for frame in ImageSequence.Iterator(gif):
            durations.append(frame.info["duration"])
            frames.append(np.asarray(frame.convert("RGB")).astype(int))
    assert frames[0].shape == (HEIGHT, WIDTH, 3)
    assert (
        durations == gif_frame_durations(1.2, FRAMES) and sum(durations) == 1200
    )  # the 1.2 s walk
    for k, frame in enumerate(frames):
        skin = _skin(frame)
        assert skin.mean() > 0.03  # the character is there, not a speck
        border = np.concatenate([skin[0], skin[-1], skin[:, 0], skin[:, -1]])
        assert not border.any()  # and whole: no part of it leaves the picture
        following = _skin(frames[(k + 1) % FRAMES])  # the last frame is followed by the first
        assert (skin != following).sum() > 50  # it moves


def test_help():
    out = io.StringIO()
    with contextlib.redirect_stdout(out), pytest.raises(SystemExit) as stop:
        main(["demo", "--help"])
    assert stop.value.code == 0
    for option in ("--out", "--frames", "--size", "--method"):
        assert option in out.getvalue()


@pytest.mark.parametrize(
    ("options", "said"),
    [
        (["--size", "3x"], "--size must be WIDTHxHEIGHT"),
        (["--size", "wide"], "--size must be WIDTHxHEIGHT"),
        (["--size", "10x10"], "--size must be between"),
        (["--frames", "1"], "--frames must be at least 2"),
        (["--frames", "two"], "--frames must be a whole number"),
        (["--frames", "500"], "--frames must be at most 60"),
        (["--method", "slerp"], "--method must be one of lbs, dqs, rigid"),
    ],
)
def test_bad_options_exit_2_with_one_line(tmp_path, options, said):
    code, out, err = _run(["demo", "--out", str(tmp_path / "out"), *options])
    assert code == 2
    assert err.startswith(f"tpskin demo: {said}") and err.count("\n") == 1, err
    assert "Traceback" not in err and out == ""
    assert not (tmp_path / "out").exists()  # nothing made


def test_an_unwritable_folder_exits_2_with_one_line(tmp_path):
    a_file = tmp_path / "notes.txt"
    a_file.write_text("not a folder")
    for out, said in ((a_file / "x", "is a file"), (a_file, "is a file, not a folder")):
        code, _, err = _run(["demo", "--out", str(out)])
        assert code == 2 and said in err and err.count("\n") == 1, err


def _read_only_folder(tmp_path):
    """A folder this process cannot write into: a locked one, or (root ignores permissions) /sys's."""
    if hasattr(os, "geteuid") and os.geteuid() != 0:
        locked = tmp_path / "locked"
        locked.mkdir()
        locked.chmod(0o500)
        return locked
    kernel = Path("/sys/kernel")
    try:
        with tempfile.TemporaryFile(dir=kernel):
            pass
    except OSError:
        return kernel
    pytest.skip("no folder that root cannot write into")


def test_a_read_only_folder_exits_2(tmp_path):
    folder = _read_only_folder(tmp_path)
    try:
        code, _, err = _run(["demo", "--out", str(folder)])
    finally:
        if folder.is_relative_to(tmp_path):
            folder.chmod(0o700)
    assert code == 2 and err.startswith(f"tpskin demo: cannot write into {folder}: "), err
    assert err.count("\n") == 1


def test_bad_options_fail_before_loading_the_numerics(tmp_path):
    code = (
        "import sys; from tpskin.cli import main; "
        f"code = main(['demo', '--size', 'big', '--out', {str(tmp_path)!r}]); "
        "heavy = [m for m in ('numpy', 'scipy', 'pyvista', 'vtk') if m in sys.modules]; "
        "print('exit', code, 'heavy:', heavy)"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert "exit 2 heavy: []" in done.stdout, done.stdout + done.stderr


def test_gif_frames_add_up_to_the_loop():
    for duration, frames in ((1.2, 24), (1.2, 7), (1.0, 3), (2.0, 60)):
        delays = gif_frame_durations(duration, frames)
        assert len(delays) == frames and sum(delays) == round(duration * 100) * 10
        assert max(delays) - min(delays) <= 10  # a steady rate, to the hundredth GIF allows
    with pytest.raises(ValueError, match="at least 2"):
        gif_frame_durations(1.2, 1)
    with pytest.raises(ValueError, match="at most 60"):
        gif_frame_durations(1.2, 61)


def test_the_functions_return_their_paths_and_report_progress(tmp_path):
    calls = []
    path = walk_animation(
        tmp_path / "w.gif",
        frames=2,
        size=(64, 64),
        method="rigid",
        progress=lambda done, total: calls.append((done, total)),
    )
    assert path == tmp_path / "w.gif" and path.exists()
    assert calls == [(1, 2), (2, 2)]
    with pytest.raises(ValueError, match="method must be one of"):
        walk_animation(tmp_path / "x.gif", method="slerp")
    with pytest.raises(ValueError, match="at least 16 x 16"):
        elbow_comparison(tmp_path / "x.png", size=(8, 8))
    assert not (tmp_path / "x.gif").exists() and not (tmp_path / "x.png").exists()


def test_any_clip_goes_to_a_gif_that_ends_on_its_last_pose(tmp_path):
    from tpskin import assets
    from tpskin.demo import clip_animation, clip_times

    body = assets.character()
    bend = body.clip("elbow_bend")
    times = clip_times(bend, 5)
    assert times[0] == 0.0 and times[-1] == bend.duration  # a clamped clip: both ends
    walk_times = clip_times(body.clip("walk"), 4)
    assert walk_times[-1] < body.clip("walk").duration  # a loop: its end is its start
    calls = []
    path = clip_animation(
        tmp_path / "bend.gif",
        "elbow_bend",
        frames=5,
        size=(96, 96),
        method="lbs",
        character=body,
        progress=lambda done, total: calls.append(done),
    )
    assert calls == [1, 2, 3, 4, 5]
    with Image.open(path) as gif:
        frames = [np.asarray(f.convert("RGB")).astype(int) for f in ImageSequence.Iterator(gif)]
        delays = [f.info["duration"] for f in ImageSequence.Iterator(gif)]
    # the elbow is bent to 150 degrees from 1.5 s on: the GIF writer merges equal frames, their
    # delays add up, and the whole still lasts the clip's 2 s
    assert 2 <= len(frames) <= 5 and sum(delays) == round(bend.duration * 1000)
    assert np.abs(frames[0] - frames[-1]).max() > 50  # the elbow ends bent
    with pytest.raises(ValueError, match="unknown clip 'run'"):
        clip_animation(tmp_path / "x.gif", "run", character=body)
    assert not (tmp_path / "x.gif").exists()


def test_distance_to_bones_is_the_nearest_point_of_any_bone():
    from tpskin.demo import distance_to_bones

    rng = np.random.default_rng(3)
    bones = rng.normal(size=(3, 2, 3))
    points = rng.normal(size=(40, 3)) * 2
    u = np.linspace(0.0, 1.0, 20001)[:, None]
    sampled = np.concatenate([a + u * (b - a) for a, b in bones])  # every bone, finely sampled
    brute = np.linalg.norm(points[:, None] - sampled[None], axis=2).min(axis=1)
    np.testing.assert_allclose(distance_to_bones(points, bones), brute, atol=1e-3)
    assert distance_to_bones(bones[:, 0], bones).max() == 0.0  # each bone's start is on it
    with pytest.raises(ValueError, match=r"shape \(n_bones, 2, 3\)"):
        distance_to_bones(points, bones[:, 0])

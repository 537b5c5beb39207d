"""Feedback that shows where: a failing geometric check draws expected beside got, the grader files it."""

import base64
import contextlib
import io
import json

import nbformat
import numpy as np
import pytest
from PIL import Image

import tpskin
import tpskin.exercises
from tpskin import assets, checks, feedback
from tpskin.checks import check

WRONG_TWIST = '''import numpy as np

def twist(points, time):
    """The lecture's twist, with the angle's sign flipped (a typical slip)."""
    new = np.zeros_like(points, dtype=float)
    for k, x in enumerate(np.asarray(points, dtype=float)):
        a = -x[0] * np.pi * time
        c, s = np.cos(a), np.sin(a)
        new[k] = [x[0], c * x[1] - s * x[2], s * x[1] + c * x[2]]
    return new
'''
RIGHT_TWIST = WRONG_TWIST.replace("a = -x[0]", "a = x[0]").replace(", with the angle's", " (no")


def _pixels(png):
    image = Image.open(io.BytesIO(png))
    assert image.format == "PNG"
    return np.asarray(image.convert("RGB")).astype(int)


def _error_red(rgb):
    """The dark end of the error colours (YlOrRd's top, about (128, 0, 38)): much more red than green."""
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    return (r > 110) & (r - g > 80) & (r - b > 40)


def _printed(name, func):
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        check(name, func)
    return out.getvalue()


# ----------------------------------------------------------------------------- the picture
def test_the_picture_shows_both_panels_and_the_error_where_the_wrong_vertices_are():
    plate = assets.grid(9, 5, width=2.0)
    right_side = plate.vertices[:, 0] > 1.4
    sides = {}
    for side, wrong in (("right", right_side), ("left", plate.vertices[:, 0] < 0.6)):
        got = plate.vertices.copy()
        got[wrong, 2] += 0.4  # these vertices are where the student went wrong
        png = feedback.picture("points", plate.vertices, got, faces=plate.faces)
        rgb = _pixels(png)
        assert rgb.shape == (300, 600, 3) and len(png) < 100_000
        left, right = rgb[:, :300], rgb[:, 300:550]  # the right panel without its colour bar
        drawn = lambda panel: np.any(panel < 200, axis=-1) & ~_error_red(panel)  # noqa: E731
        assert drawn(left).sum() > 2000 and np.any(rgb[:, 300:] < 200, axis=-1).sum() > 2000
        assert _error_red(left).sum() == 0  # the expected result is not coloured
        red = np.argwhere(_error_red(right))
        assert len(red) > 200, "no error colour in the student's panel"
        sides[side] = red[:, 1].mean() - np.argwhere(drawn(right))[:, 1].mean()
    # x grows to the right on screen: the error colour sits on the side of the wrong vertices
    assert sides["right"] > 20 and sides["left"] < -20, sides


def test_points_without_a_mesh_are_spheres_and_normals_are_segments():
    points = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.5]])
    got = points + [[0.0, 0.0, 0.0], [0.0, 0.0, 0.8], [0.0, 0.0, 0.0]]
    assert _error_red(_pixels(feedback.picture("points", points, got))[:, 300:550]).sum() > 20
    cube = assets.cube(outward=True)
    normals = tpskin.face_normals(cube.vertices, cube.faces)
    flipped = normals.copy()
    facing = normals @ [1.0, -2.2, 1.3] > 0  # the faces seen by the camera
    flipped[facing] *= -1.0  # point in
    png = feedback.picture(
        "face normals", normals, flipped, vertices=cube.vertices, faces=cube.faces
    )
    assert _error_red(_pixels(png)[:, 300:550]).sum() > 50
    with pytest.raises(ValueError, match="kind must be one of"):
        feedback.picture("weights", points, got)


def test_every_geometric_exercise_can_draw_its_failing_cases_and_no_other_exercise_does():
    """Each exercise that declares a picture draws a wrong answer on every case; the others never."""
    drawn = set()
    for name in tpskin.exercises.names():
        ex = tpskin.exercises.get(name)
        for case in ex.cases():
            expected = (
                ex.reference(*case.args, **case.kwargs) if case.expected is None else case.expected
            )
            if not isinstance(expected, np.ndarray):
                continue
            arrays = feedback.case_picture(ex, case, expected, expected + 0.1)
            if ex.picture is None:
                assert arrays is None, name
                continue
            assert arrays is not None and arrays["kind"] == ex.picture, (name, case.label)
            drawn.add(name)
            if case.faces is not None:  # a case that names its mesh is drawn as that mesh
                assert arrays["faces"] is case.faces or np.array_equal(arrays["faces"], case.faces)
    assert {"twist", "linear_blend_skinning", "rigid_skinning", "face_normals"} <= drawn
    ex = tpskin.exercises.get("twist")
    case = ex.cases()[0]
    assert feedback.case_picture(ex, case, np.zeros((3, 3)), np.zeros((2, 3))) is None  # shape
    assert feedback.case_picture(ex, case, np.zeros((3, 3)), [[np.nan] * 3] * 3) is None


def test_under_the_grader_a_failing_picture_is_one_note_and_the_check_prints_as_before(
    tmp_path, monkeypatch
):
    """A picture that cannot be drawn never changes the check: its lines, its result, no raise."""
    namespace = {}
    exec(WRONG_TWIST, namespace)
    wrong = namespace["twist"]
    before = _printed("twist", wrong)
    monkeypatch.setenv("TPSKIN_GRADING", "1")
    monkeypatch.setenv(feedback.FEEDBACK_ENV, str(tmp_path / "fb"))
    monkeypatch.setattr(feedback.sys, "executable", "/bin/false")  # the drawing process fails
    assert _printed("twist", wrong) == before
    record = json.loads((tmp_path / "fb" / "twist.json").read_text())
    assert record["note"].startswith("no picture: ") and record["picture"] is False
    assert record["lines"][0].startswith("❌ FAIL twist — ") and not any(
        line.startswith(checks.PASS) for line in record["lines"]
    )
    bar = [c for c in tpskin.exercises.get("twist").cases() if c.faces is not None]
    assert record["case"] == bar[0].label  # a failing case with a mesh is drawn rather than points
    exec(RIGHT_TWIST, namespace)
    assert _printed("twist", namespace["twist"]).startswith(checks.PASS)
    assert sorted(p.name for p in (tmp_path / "fb").iterdir()) == ["twist.json"]  # nothing added


# ----------------------------------------------------------------------------- in a kernel
def test_in_a_notebook_the_picture_follows_the_lines_and_a_passing_check_prints_only_its_text():
    from nbclient import NotebookClient

    nb = nbformat.v4.new_notebook()
    nb.cells = [
        nbformat.v4.new_code_cell("import os\nfrom tpskin.checks import check"),
        nbformat.v4.new_code_cell(WRONG_TWIST),
        nbformat.v4.new_code_cell('twist = check("twist")'),
        nbformat.v4.new_code_cell(RIGHT_TWIST),
        nbformat.v4.new_code_cell('twist = check("twist")'),
        nbformat.v4.new_code_cell(
            WRONG_TWIST + 'os.environ["NBGRADER_EXECUTION"] = "autograde"\ntwist = check("twist")'
        ),
    ]
    NotebookClient(nb, timeout=120, kernel_name="python3", allow_errors=True).execute()
    failing, passing, nbgrader = nb.cells[2].outputs, nb.cells[4].outputs, nb.cells[5].outputs
    # the lines (one stream, or two when the kernel flushed them before the picture), then the picture
    assert {o.output_type for o in failing[:-1]} == {"stream"} and len(failing) <= 3, failing
    text = "".join(o.text for o in failing[:-1])
    assert text.startswith("❌ FAIL twist — ") and "   picture: " in text.splitlines()[-1]
    assert failing[-1].output_type == "display_data"
    assert _error_red(_pixels(base64.b64decode(failing[-1].data["image/png"]))).sum() > 100
    namespace = {}
    exec(RIGHT_TWIST, namespace)
    assert [o.output_type for o in passing] == ["stream"]
    assert passing[0].text == _printed("twist", namespace["twist"])  # the same bytes as ever
    assert [o.output_type for o in nbgrader][-2:] == ["display_data", "error"]
    assert nbgrader[-1].ename == "CheckFailed"

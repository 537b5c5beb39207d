"""Feedback that shows where: a failing geometric check draws expected beside got, the grader files it."""

import base64
import contextlib
import io
import json
import re
from html import escape as html_escape

import nbformat
import numpy as np
import pytest
from PIL import Image

import tpskin
import tpskin.exercises
from tpskin import assets, checks, feedback
from tpskin.checks import check
from tpskin.edition import refresh_outputs
from tpskin.grading import CheckResult, NotebookGrade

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
            if case.raises is not None:  # its answer is an error: nothing to draw
                continue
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


# ----------------------------------------------------------------------------- the grader's side
def _grade(student, notebook, results):
    return NotebookGrade(student, notebook, checks=[CheckResult(*r) for r in results])


def test_a_feedback_file_escapes_what_the_student_controls(tmp_path):
    png = feedback.picture("points", [[0.0, 0, 0], [1, 0, 0]], [[0.0, 0, 0], [1, 0, 1]])
    hostile = _grade("eve", "04-twists.ipynb", [("twist", False, "wrong")])
    hostile.feedback = {
        "twist": {
            "lines": ["❌ FAIL twist — <script>alert(1)</script>"],
            "case": "<b>",
            "note": "",
            "png": png,
        }
    }
    passed = _grade("zed", "04-twists.ipynb", [("twist", True, "")])
    paths = feedback.write_feedback([hostile, passed], tmp_path / "fb")
    assert [p.name for p in paths] == ["eve.html", "zed.html"]
    text = paths[0].read_text()
    assert "<script>" not in text and "&lt;script&gt;alert(1)&lt;/script&gt;" in text
    assert "&lt;b&gt;" in text and "0 of 1 checks pass" in text
    data = re.search(r'src="data:image/png;base64,([^"]+)"', text).group(1)
    assert base64.b64decode(data) == png
    assert "Every check passes" in paths[1].read_text() and "<img" not in paths[1].read_text()


def test_collect_reads_records_but_no_symlink_and_no_picture_that_is_not_a_png(tmp_path):
    secret = tmp_path / "secret.txt"
    secret.write_text("the grader's own file")
    folder = tmp_path / "fb"
    folder.mkdir()
    record = {"lines": ["❌ FAIL twist — x"], "case": "c", "note": "", "picture": True}
    (folder / "twist.json").write_text(json.dumps(record))
    (folder / "twist.png").write_bytes(b"<html>not a png</html>")
    (folder / "ffd.json").symlink_to(secret)  # the student's code tries to read beyond its folder
    (folder / "slerp.json").write_text("{ not json")
    (folder / "blend_shapes.json").write_text(json.dumps({"lines": "not a list"}))
    found = feedback.collect(folder)
    assert found == {
        "twist": {"lines": ["❌ FAIL twist — x"], "case": "c", "note": "", "png": None}
    }
    (tmp_path / "link").symlink_to(folder)
    assert feedback.collect(tmp_path / "link") == {} and feedback.collect(tmp_path / "none") == {}


# ----------------------------------------------------------------------------- a class, graded
SOURCE_CELLS = [
    "from tpskin.checks import check",
    RIGHT_TWIST,
    '# NBVAL_CHECK_OUTPUT\ntwist = check("twist")',
    "def triangle_area(a, b, c):\n    import numpy as np\n    a, b, c = (np.asarray(p, dtype=float)"
    " for p in (a, b, c))\n    return 0.5 * float(np.linalg.norm(np.cross(b - a, c - a)))\n",
    '# NBVAL_CHECK_OUTPUT\ntriangle_area = check("triangle_area")',
]


def test_grading_a_class_writes_one_feedback_file_per_student(tmp_path, capsys):
    """One class run through the command: a solution, and a wrong twist with an unfinished area."""
    from test_grading import _class

    from tpskin.cli import main
    from tpskin.grading import read_csv

    source = tmp_path / "source" / "00-warm-up.ipynb"
    source.parent.mkdir()
    nb = nbformat.v4.new_notebook(
        metadata={
            "kernelspec": {"name": "python3", "display_name": "Python 3", "language": "python"}
        }
    )
    nb.cells = [nbformat.v4.new_code_cell(text) for text in SOURCE_CELLS]
    nbformat.write(nb, source)
    refresh_outputs(source)
    solution = nbformat.read(source, as_version=4)
    student = nbformat.read(source, as_version=4)
    student.cells[1].source = WRONG_TWIST
    student.cells[3].source = "def triangle_area(a, b, c):\n    raise NotImplementedError\n"
    folder = _class(tmp_path, source, {"ann": solution, "bob<i>": student})
    csv_path = tmp_path / "out" / "grades.csv"
    csv_path.parent.mkdir()
    command = ["grade", str(folder), "--source", str(source.parent), "--csv", str(csv_path)]
    assert main([*command, "--seed", "7"]) == 0
    printed = capsys.readouterr()
    out = printed.out
    assert "unseen cases from seed 7" in printed.err.splitlines()[0]
    assert "wrote 2 feedback file(s) in " + str(tmp_path / "out" / "feedback") in out
    grades = read_csv(csv_path)  # the table and the CSV are what they were
    assert {g.seed for g in grades} == {7}
    assert [(g.student, g.score, [c.reason for c in g.checks]) for g in grades] == [
        ("ann", 2, ["", ""]),
        ("bob<i>", 0, ["wrong", "not done"]),  # twist wrong, triangle_area a stub
    ]
    files = sorted(p.name for p in (tmp_path / "out" / "feedback").iterdir())
    assert files == ["ann.html", "bob<i>.html"]
    ann = (tmp_path / "out" / "feedback" / "ann.html").read_text()
    assert "Every check passes: 2 of 2" in ann and "<img" not in ann
    bob = (tmp_path / "out" / "feedback" / "bob<i>.html").read_text()
    assert "Feedback for bob&lt;i&gt;" in bob and "<i>" not in bob
    assert "❌ FAIL twist — time = 0.5" in bob and "⏳ TODO triangle_area: not done yet" in bob
    (data,) = re.findall(
        r'src="data:image/png;base64,([^"]+)"', bob
    )  # twist's only: area is not drawn
    rgb = _pixels(base64.b64decode(data))
    assert rgb.shape == (300, 600, 3) and _error_red(rgb[:, 300:550]).sum() > 100


# --------------------------------------------------------------- feedback read afterwards
def test_the_picture_is_of_the_case_whose_error_shows_not_a_symmetric_one(tmp_path, monkeypatch):
    """rotate_about's first case turns the cube about its own axis by a quarter turn: whatever the
    mistake, the student's cube lands on the expected cube, and two alike panels teach nothing."""
    monkeypatch.setenv(feedback.FEEDBACK_ENV, str(tmp_path))

    def about_the_origin(points, axis, angle, center):
        return np.asarray(points, dtype=float) @ tpskin.rotation_matrix(axis, angle).T

    out = _printed("rotate_about", about_the_origin)
    assert "❌ FAIL rotate_about — the lecture's cube, a quarter turn" in out  # it fails there too
    record = json.loads((tmp_path / "rotate_about.json").read_text())
    assert record["picture"] and "quarter turn about the vertical line" not in record["case"]
    cube = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], dtype=float)
    turned = cube[:, [1, 0, 2]] * [-1, 1, 1] + [1, 0, 0]  # a quarter turn about the centre's axis
    assert feedback.telling({"kind": "points", "expected": cube, "got": turned}) == 0.0


def test_the_feedback_file_shows_the_code_and_the_hints_and_no_notebook_instructions(tmp_path):
    grade = _grade("ann", "03-rotations.ipynb", [("slerp", False, "wrong")])
    grade.feedback = {
        "slerp": {
            "lines": [
                "❌ FAIL slerp — t = 0.5 between two quarter turns: ...",
                "   ↳ this looks like a linear blend",
                "   slerp: 3 of 5 checks pass.",
                "   hint: the angle between them is alpha = arccos(q0 · q1).",
                '   more: hint("slerp", 2)',
                "   (the rest of the notebook uses tpskin's reference slerp meanwhile.)",
                '   stuck? hint("slerp") gives a first step.',
            ],
            "case": None,
            "note": "",
            "png": None,
        }
    }
    code = {"ann": {"slerp": "def slerp(q0, q1, t):\n    return (1 - t) * q0 + t * q1  # <lerp>\n"}}
    steps = tpskin.exercises.get("slerp").hint_steps
    (path,) = feedback.write_feedback([grade], tmp_path / "all", solutions=code)
    text = path.read_text()
    assert "↳ this looks like a linear blend" in text and "3 of 5 checks pass" in text
    assert (
        "more: hint(" not in text
        and "the rest of the notebook" not in text
        and "stuck?" not in text
    )
    assert "return (1 - t) * q0 + t * q1  # &lt;lerp&gt;" in text
    assert all(html_escape(step) in text for step in steps)
    (path,) = feedback.write_feedback([grade], tmp_path / "no-recipe", hints="no-recipe")
    text = path.read_text()
    assert html_escape(steps[-1]) not in text and html_escape(steps[0]) in text
    (path,) = feedback.write_feedback([grade], tmp_path / "none", hints="none")
    assert "hints, step by step" not in path.read_text()

"""The class summary page: self-contained, what it says is what the grades say, the same every time."""

import re
from html.parser import HTMLParser
from types import SimpleNamespace

from tpskin.grading.gradebook import gradebook
from tpskin.grading.similarity import similar_pairs
from tpskin.grading.summary import score_histogram_svg, write_class_summary


def _check(exercise, passed, reason="", diagnosis=""):
    return SimpleNamespace(exercise=exercise, passed=passed, reason=reason, diagnosis=diagnosis)


def _class():
    copied = (
        "def slerp(q0, q1, t):\n    d = q0 @ q1\n    w = np.arccos(d) if d < 1 else 0\n"
        "    return q0 * (1 - t) + q1 * t\n"
    )
    grades, solutions = [], {}
    for i, name in enumerate(["ann", "bob", "cy", "dan", "eve"]):
        slerp_ok = i < 2
        grades.append(
            SimpleNamespace(
                student=name,
                notebook="03-rotations.ipynb",
                checks=[
                    _check("rotation_matrix", True),
                    _check(
                        "slerp",
                        slerp_ok,
                        "" if slerp_ok else "wrong",
                        "" if slerp_ok else "↳ this looks like a linear blend, not normalised",
                    ),
                ],
            )
        )
        solutions[name] = {
            "slerp": copied
            if name in ("cy", "dan")
            else f"def slerp(q, r, t):\n    return q + {i} * (r - q) * t ** {i}\n"
        }
    grades[4].checks[0] = _check("rotation_matrix", False, "not done")
    return grades, solutions


class _Page(HTMLParser):
    def __init__(self):
        super().__init__()
        self.outside, self.tags, self.text = [], [], []

    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)
        for key, value in attrs:
            if key in ("src", "href") and value and not value.startswith("#"):
                self.outside.append(value)

    def handle_data(self, data):
        self.text.append(data)


def test_the_summary_says_what_the_grades_say(tmp_path):
    grades, solutions = _class()
    rows = gradebook(grades)
    pairs = similar_pairs(solutions, min_shared=1)
    assert [(p.first, p.second) for p in pairs] == [("cy", "dan")]
    path = write_class_summary(
        tmp_path / "class.html",
        title="TP <1>",
        grades=grades,
        rows=rows,
        pairs=pairs,
        solutions=solutions,
    )
    page = _Page()
    page.feed(path.read_text(encoding="utf-8"))
    text = re.sub(r"\s+", " ", " ".join(page.text))
    assert not page.outside and "script" not in page.tags, "self-contained: nothing to fetch"
    assert "svg" in page.tags and "TP <1>: class summary" in text  # escaped in the file, read back
    assert "slerp 2/5" in text and "rotation_matrix 4/5" in text
    assert "↳ this looks like a linear blend, not normalised ×3" in text
    assert "wrong ×3" in text and "not done ×1" in text
    assert "cy and dan" in text and "d = q0 @ q1" in text
    assert "5 students" in text
    again = write_class_summary(
        tmp_path / "again.html",
        title="TP <1>",
        grades=grades,
        rows=rows,
        pairs=pairs,
        solutions=solutions,
    )
    assert again.read_bytes() == path.read_bytes()


def test_an_empty_class_and_the_histogram():
    svg = score_histogram_svg([0, 100, 100, 45.5])
    assert "90–100 %: 2" in svg and "0–10 %: 1" in svg and "40–50 %: 1" in svg


def test_no_student(tmp_path):
    path = write_class_summary(tmp_path / "c.html", title="x", grades=[], rows=[])
    assert "No student was graded." in path.read_text(encoding="utf-8")

"""Similar solutions: copies found through renaming and comments, independent work and the given code not."""

import ast
import io
import json
import subprocess
import sys
import tokenize
from pathlib import Path

import nbformat
import pytest

from tpskin.edition import student_notebook
from tpskin.grading.similarity import (
    fingerprints,
    normalised_tokens,
    similar_pairs,
    solution_cells,
    winnow,
)

ROOT = Path(__file__).resolve().parents[1]


def _reference(name):
    return nbformat.read(ROOT / "notebooks" / name, as_version=4)


def _disguised(source, suffix="_mine"):
    """``source`` as a copier hands it in: every parameter and variable renamed, comments and blank
    lines added, the spacing of the lines changed; function names and keywords kept (they must be)."""
    tree = ast.parse(source)
    chosen = {node.arg for node in ast.walk(tree) if isinstance(node, ast.arg)}
    chosen |= {
        node.id
        for node in ast.walk(tree)
        if isinstance(node, ast.Name) and isinstance(node.ctx, ast.Store)
    }
    out = []
    for tok in tokenize.generate_tokens(io.StringIO(source).readline):
        text = (
            tok.string + suffix
            if tok.type == tokenize.NAME and tok.string in chosen
            else tok.string
        )
        out.append((tok.type, text))
    lines = []
    for line in tokenize.untokenize(out).splitlines():
        lines.append(line)
        if line.strip().startswith("return"):
            lines += ["", "    # that should do it"]
    return "# my work, written alone\n" + "\n".join(lines) + "\n"


def test_the_tokens_ignore_comments_names_and_blank_lines_but_not_the_algorithm():
    a = "def f(points, k):\n    # scale\n    return points * k + 1\n"
    b = "def f(p, factor):\n\n    return p * factor + 1  # done\n"
    c = "def f(p, factor):\n    return p * factor - 1\n"
    assert normalised_tokens(a) == normalised_tokens(b) != normalised_tokens(c)
    assert "cross" in normalised_tokens("np.cross(a, b)")  # attribute names carry the algorithm
    assert normalised_tokens("x = 'a'") == normalised_tokens('y = "something else"')


def test_unfinished_code_still_gives_tokens():
    tokens = normalised_tokens("def f(x):\n    return (x +\n")  # never closed
    assert tokens[:3] == ["def", "V", "("] and "return" in tokens


def test_winnowing_keeps_a_fingerprint_of_every_long_enough_shared_run():
    shared = "total = sum(w * p for w, p in zip(weights, points)) / len(points)\n"
    a = "def g(a):\n    a = a + 2\n" + "    " + shared
    b = "def h(q, r, s):\n    print(q, r)\n    s = s - 7\n" + "    " + shared
    assert fingerprints(a) & fingerprints(b)
    assert winnow([]) == set() and winnow([5, 3]) == {3}
    with pytest.raises(ValueError, match="window"):
        winnow([1, 2, 3], 0)


def _class_from(notebook_names):
    """ann: tpskin's solutions; bob: ann's disguised; cy, dan: the untouched student edition."""
    ann, cy, starter = {}, {}, {}
    for name in notebook_names:
        nb = _reference(name)
        ann.update(solution_cells(nb))
        cy.update(solution_cells(student_notebook(nb, name=name)))
    starter.update(cy)
    bob = {exercise: _disguised(code) for exercise, code in ann.items()}
    return {"ann": ann, "bob": bob, "cy": dict(cy), "dan": dict(cy)}, starter


def test_a_renamed_and_commented_copy_is_found_with_its_exercises():
    names = ["03-rotations.ipynb", "06-smooth-skinning.ipynb"]
    solutions, starter = _class_from(names)
    assert solutions["bob"]["slerp"] != solutions["ann"]["slerp"]
    pairs = similar_pairs(solutions, starter=starter)
    assert [(p.first, p.second) for p in pairs] == [("ann", "bob")]
    pair = pairs[0]
    assert pair.score == 1.0 and pair.shared >= 12
    assert set(pair.exercises) == set(solutions["ann"]), "every copied exercise is listed"


def test_the_untouched_edition_is_no_evidence_when_the_starter_is_given():
    solutions, starter = _class_from(["03-rotations.ipynb"])
    del solutions["bob"]
    assert similar_pairs(solutions, starter=starter) == []
    # without the starter, two untouched notebooks look alike: the grader always passes it
    assert [(p.first, p.second) for p in similar_pairs(solutions, min_shared=1)] == [("cy", "dan")]


def test_independent_solutions_are_not_paired():
    rodrigues = (
        "def rotation_matrix(axis, angle):\n"
        "    n = np.asarray(axis, dtype=float)\n    n = n / np.linalg.norm(n)\n"
        "    K = np.array([[0, -n[2], n[1]], [n[2], 0, -n[0]], [-n[1], n[0], 0]])\n"
        "    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K\n"
    )
    outer = (
        "def rotation_matrix(axis, angle):\n"
        "    u = np.array(axis, float)\n    u /= np.sqrt(u @ u)\n"
        "    c = math.cos(angle)\n"
        "    cross = np.cross(np.identity(3), u)\n"
        "    return c * np.identity(3) + math.sin(angle) * cross + (1 - c) * np.outer(u, u)\n"
    )
    ann = solution_cells(_reference("03-rotations.ipynb"))["rotation_matrix"]
    class_ = {"ann": {"r": ann}, "bob": {"r": rodrigues}, "cy": {"r": outer}}
    assert similar_pairs(class_, min_shared=3) == []


def test_what_many_students_write_alike_is_not_a_copy():
    natural = "def area(a, b, c):\n    return np.linalg.norm(np.cross(b - a, c - a)) / 2\n"
    own = [
        f"def other(x):\n    y = x ** {k} + {k}\n    return y * np.sum(x) - {k}\n"
        for k in range(20)
    ]
    class_ = {f"s{k:02d}": {"area": natural, "other": own[k]} for k in range(20)}
    assert similar_pairs(class_, min_shared=1) == []
    class_["s00"]["other"] = class_["s01"]["other"]  # one real copy among them
    pairs = similar_pairs(class_, min_shared=1)
    assert [(p.first, p.second, p.exercises) for p in pairs] == [("s00", "s01", ("other",))]


def test_pairs_are_the_same_in_every_process():
    code = (
        "import json\nfrom tpskin.grading.similarity import similar_pairs\n"
        "a = 'def f(x):\\n    y = x * 2 + 1\\n    z = y - x\\n    return z * y + x\\n'\n"
        "b = a.replace('x', 'q')\n"
        "print(json.dumps([p.__dict__ for p in similar_pairs({'a': {'f': a}, 'b': {'f': b}},"
        " min_shared=1)]))\n"
    )
    outs = {
        subprocess.run(
            [sys.executable, "-c", code],
            capture_output=True,
            text=True,
            check=True,
            env={"PYTHONHASHSEED": seed, "PYTHONPATH": str(ROOT)},
            timeout=120,
        ).stdout
        for seed in ("1", "2")
    }
    assert len(outs) == 1 and json.loads(outs.pop())[0]["score"] == 1.0


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"threshold": 1.5}, "threshold and common"),
        ({"common": -0.1}, "threshold and common"),
        ({"min_shared": 0}, "min_shared"),
    ],
)
def test_bad_settings_are_refused(kwargs, message):
    with pytest.raises(ValueError, match=message):
        similar_pairs({}, **kwargs)


def test_the_lexer_knows_strings_from_comments():
    code = (
        'def f(x):\n    """A # that is no comment, and "quotes"."""\n'
        "    s = 'it\\'s # still a string'  # but this is a comment\n"
        '    return f"{x!r} # text" + s\n'
    )
    assert normalised_tokens(code) == [
        "def", "V", "(", "V", ")", ":", "S", "V", "=", "S", "return", "S", "+", "V",
    ]  # fmt: skip
    with pytest.raises(ValueError, match="k must be"):
        fingerprints(code, k=0)

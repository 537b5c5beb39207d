"""The exercise checks: friendly, deterministic lines; the reference takes over until everything passes."""

import contextlib
import copy
import functools
import io
import pickle
import re
from pathlib import Path

import numpy as np
import pytest

import tpskin.checks as checks
import tpskin.exercises
from tpskin.checks import Mismatch, check, compare


def reference(a, b, c):
    a, b, c = (np.asarray(p, dtype=float) for p in (a, b, c))
    return 0.5 * float(np.linalg.norm(np.cross(b - a, c - a)))


def test_unfinished_exercise_says_not_done_and_returns_reference(capsys):
    def triangle_area(a, b, c):
        raise NotImplementedError

    used = check("triangle_area", triangle_area)
    out = capsys.readouterr().out
    assert "⏳ TODO triangle_area: not done yet" in out
    assert used is not triangle_area and used([0, 0, 0], [1, 0, 0], [0, 1, 0]) == 0.5


def test_missing_function_is_reported_not_raised(capsys):
    used = check("triangle_area", namespace={})
    assert "not found — run the exercise cell above first" in capsys.readouterr().out
    assert callable(used)


def test_wrong_answer_names_case_expected_and_got(capsys):
    check("triangle_area", lambda a, b, c: 2 * reference(a, b, c))
    out = capsys.readouterr().out
    assert (
        "❌ FAIL triangle_area — right triangle in the xy-plane: result: expected 0.5, got 1" in out
    )
    assert "of 4 checks pass" in out


def test_exception_reports_type_and_line(capsys):
    def triangle_area(a, b, c):
        x = 1
        return x / 0

    check("triangle_area", triangle_area)
    out = capsys.readouterr().out
    assert "raised ZeroDivisionError: division by zero (line 3 of triangle_area)" in out


def test_endless_loop_is_stopped(capsys, monkeypatch):
    monkeypatch.setattr(checks.judging, "CASE_TIME_LIMIT", 0.2)  # where run_case reads it

    def triangle_area(a, b, c):
        while True:
            pass

    check("triangle_area", triangle_area)
    assert "still running after 0.2 s" in capsys.readouterr().out


def test_passing_exercise_returns_student_function(capsys):
    def triangle_area(a, b, c):
        return reference(a, b, c)

    assert check("triangle_area", triangle_area) is triangle_area
    out = capsys.readouterr().out
    assert "✅ PASS triangle_area — right triangle in the xy-plane: ok" in out
    assert "🎉 triangle_area: all 4 checks pass." in out


def test_pass_and_fail_read_apart_without_the_glyphs(capsys):
    check("triangle_area", lambda a, b, c: reference(a, b, c) if a[0] else 2 * reference(a, b, c))
    lines = capsys.readouterr().out.splitlines()
    words = [line.split()[1] for line in lines if line[:1] in "✅❌"]
    assert words == ["FAIL", "PASS", "PASS", "PASS"]  # the first case is the one with a[0] == 0


def test_student_cannot_change_reference_inputs(capsys):
    def triangle_area(a, b, c):
        a = np.asarray(a, dtype=float)
        if isinstance(b, list):
            b.append(99)  # mutating an input must not break the comparison
        return reference(a, b[:3], c)

    check("triangle_area", triangle_area)
    assert "🎉" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("expected", "got", "message"),
    [
        (np.zeros((4, 3)), np.zeros((4, 4)), "expected shape (4, 3), got shape (4, 4)"),
        (np.array([[0, 1, 2]]), np.array([[0, 2, 1]]), "at index (0, 1): expected 1, got 2"),
        (np.ones(3), np.array([1.0, np.nan, 1.0]), "NaN at index (1,)"),
        ([1, 2], [1, 2, 3], "expected length 2, got length 3"),
        (0.5, "a string", "expected 0.5"),
    ],
)
def test_compare_says_where(expected, got, message):
    with pytest.raises(Mismatch, match=re.escape(message)):
        compare(expected, got)


def test_every_registered_exercise_reference_passes_its_own_cases():
    assert len(tpskin.exercises.names()) >= 18
    for name in tpskin.exercises.names():
        ex = tpskin.exercises.get(name)
        results = checks.run_cases(ex, ex.reference)
        assert results, f"{name} has no cases"
        assert all(status == checks.PASS for status, _, _ in results), (name, results)


# ------------------------------------------------------------------ cases whose answer is an error
def _positive(x):
    if x <= 0:
        raise ValueError(f"x must be positive, got {x}")
    return float(x)


RAISING = checks.Exercise(
    "positive",
    reference=_positive,
    cases=lambda: [
        checks.Case("x = 2", (2,)),
        checks.Case("x = -1 is refused", (-1,), raises=ValueError, says="Positive"),
    ],
    diagnoses=(lambda case, expected, got: "it returned x" if got == case.args[0] else None,),
)


def test_a_case_that_expects_an_error_passes_when_the_function_raises_it():
    assert checks.run_cases(RAISING, _positive) == [
        (checks.PASS, "x = 2", "ok"),
        (checks.PASS, "x = -1 is refused", "ok"),
    ]

    class Negative(ValueError):
        pass

    def subclass(x):
        if x < 0:
            raise Negative("not positive")  # a subclass, 'positive' in any case
        return float(x)

    assert all(status == checks.PASS for status, _, _ in checks.run_cases(RAISING, subclass))


@pytest.mark.parametrize(
    ("func", "message"),
    [
        (
            float,
            "returned a float instead of raising; the check expects a ValueError whose message "
            "says 'Positive'\n   ↳ it returned x",
        ),
        (
            lambda x: [2.0][x - 2],
            "raised IndexError: list index out of range (line 1 of <lambda>); the check expects a "
            "ValueError whose message says 'Positive'",
        ),
        (
            lambda x: float(x) if x > 0 else float("no"),
            "raised ValueError: could not convert string to float: 'no' (line 1 of <lambda>); the "
            "right kind of error, but the check expects a ValueError whose message says 'Positive'",
        ),
    ],
    ids=["returns", "another error", "a message without the word"],
)
def test_a_case_that_expects_an_error_says_what_the_function_did_instead(func, message):
    assert checks.run_cases(RAISING, func)[1] == (checks.FAIL, "x = -1 is refused", message)


def test_a_case_that_expects_an_error_checks_that_the_reference_raises_it():
    quiet = checks.Exercise(
        "positive", reference=float, cases=RAISING.cases, diagnoses=RAISING.diagnoses
    )
    status, _, message = checks.run_cases(quiet, _positive)[1]
    assert status == checks.FAIL
    assert message.startswith("the reference itself failed (RuntimeError: it returned a float")


def test_an_error_raised_by_tpskins_own_answer_is_reported_not_passed(capsys):
    check("read_off_simple", lambda path: tpskin.read_off(path))
    out = capsys.readouterr().out
    line = next(line for line in out.splitlines() if "the slide 'But'" in line)
    assert line.startswith(checks.DETECTED) and "tpskin.off.read_off" in line


def test_a_function_with_other_parameters_is_told_which_ones_the_exercise_gives(capsys):
    def triangle_area(a, b):
        return 0.0

    check("triangle_area", triangle_area)
    out = capsys.readouterr().out
    assert "your function takes (a, b), the exercise gives (a, b, c)" in out


def test_a_notebook_older_than_the_kit_runs_on(capsys):
    """07 once checked dual_quaternion_skinning, 05's rigid_skinning took the products T(t) T(0)^-1."""
    import tpskin

    used = check("dual_quaternion_skinning", lambda v, w, t: None)
    assert used is tpskin.dual_quaternion_skinning
    assert "⏳ TODO dual_quaternion_skinning: this notebook is older than the kit" in (
        capsys.readouterr().out
    )

    def rigid_skinning(vertices, labels, transforms):  # the old exercise
        return tpskin.rigid_skinning(vertices, labels, transforms)

    used = check("rigid_skinning", rigid_skinning)
    assert "your function takes (vertices, labels, transforms)" in capsys.readouterr().out
    vertices, labels = np.array([[0.0, 0, 0], [2, 0, 0]]), np.array([0, 1])
    transforms = np.stack([np.eye(4), tpskin.translation([0, 0, 1])])
    assert np.allclose(used(vertices, labels, transforms), [[0, 0, 0], [2, 0, 1]])


def test_a_stuck_check_stays_inside_its_budget_and_returns_the_reference(capsys, monkeypatch):
    import time

    monkeypatch.setenv("TPSKIN_CHECK_BUDGET", "0.5")

    def triangle_area(a, b, c):
        while True:
            pass

    start = time.monotonic()
    used = check("triangle_area", triangle_area)
    elapsed = time.monotonic() - start
    out = capsys.readouterr().out
    assert "still running after 0.5 s" in out
    assert out.count("not run (an earlier case did not finish)") == 3
    assert used is tpskin.exercises.get("triangle_area").reference and elapsed < 5


def _helper(vertices, faces):
    return tpskin.face_normals(vertices, faces)


@pytest.mark.parametrize(
    "route",
    [
        lambda v, f: tpskin.face_normals(v, f),
        lambda v, f: tpskin.normals.face_normals(v, f),
        lambda v, f: tpskin.exercises.get("face_normals").reference(v, f),
        lambda v, f: _helper(v, f),
        functools.partial(tpskin.face_normals),
    ],
    ids=["package", "module", "registry", "through-a-helper", "partial"],
)
def test_a_function_that_calls_tpskins_answer_is_reported(capsys, route):
    used = check("face_normals", route)
    out = capsys.readouterr().out
    assert (
        "⛔ face_normals" in out
        and "calls tpskin's own answer (tpskin.normals.face_normals)" in out
    )
    assert used is tpskin.exercises.get("face_normals").reference


def test_calling_a_building_block_of_another_exercise_is_not_reported(capsys):
    def vertex_normals_mean(vertices, faces):
        n = tpskin.face_normals(vertices, faces)  # another exercise's answer: allowed here
        total = np.zeros_like(np.asarray(vertices, dtype=float))
        np.add.at(total, np.asarray(faces), n[:, None, :])
        length = np.linalg.norm(total, axis=1, keepdims=True)
        return np.divide(total, length, out=np.zeros_like(total), where=length > 0)

    check("vertex_normals_mean", vertex_normals_mean)
    out = capsys.readouterr().out
    assert "⛔" not in out and "calls tpskin's own answer" not in out


def test_graded_check_refuses_a_patched_checker_and_reports_a_rebound_check(capsys, monkeypatch):
    checks.seal()
    ns = {"triangle_area": reference, "check": check}
    assert checks.graded_check("triangle_area", ns) is reference
    assert "🎉 triangle_area" in capsys.readouterr().out
    with monkeypatch.context() as m:
        m.setattr(checks, "compare", lambda *a, **k: None)
        assert checks.graded_check("triangle_area", ns) is not reference
        out = capsys.readouterr().out
        assert (
            out.startswith("⛔ triangle_area: not checked")
            and "tpskin.checks.compare replaced" in out
        )
    with monkeypatch.context() as m:
        m.setattr(tpskin.exercises.get("triangle_area"), "reference", reference)
        checks.graded_check("triangle_area", ns)
        assert "exercise triangle_area changed" in capsys.readouterr().out
    with monkeypatch.context() as m:
        m.setattr(np, "allclose", lambda *a, **k: True)
        checks.graded_check("triangle_area", ns)
        assert "numpy.allclose replaced" in capsys.readouterr().out
    ns["check"] = lambda name: None
    checks.graded_check("triangle_area", ns)
    out = capsys.readouterr().out
    assert out.startswith("⛔ triangle_area: `check` in this notebook is not tpskin's")
    assert "🎉 triangle_area" in out  # the real check still ran
    ns["triangle_area"] = tpskin.exercises.get("triangle_area").reference
    del ns["check"]
    checks.graded_check("triangle_area", ns)
    assert "is tpskin's own answer" in capsys.readouterr().out


def test_patching_a_module_of_the_checker_package_reaches_the_check_and_the_seal_sees_it(
    capsys, monkeypatch
):
    """The checker is a package: a patch of ``tpskin.checks.judging.compare`` (what a case's
    result is compared with) or of ``tpskin.checks.runner.run_case`` changes what `check` prints,
    and `graded_check` reports it like a patch of ``tpskin.checks.compare``."""
    monkeypatch.setattr(checks.graded_check, "sealed", None, raising=False)  # a fresh kernel
    checks.seal()

    def wrong(a, b, c):
        return 0.0

    ns = {"triangle_area": wrong}
    patches = [
        (checks.judging, "compare", lambda *a, **k: None),
        (checks.runner, "run_case", lambda *a, **k: (checks.PASS, "ok", False)),
    ]
    for module, name, fake in patches:
        with monkeypatch.context() as m:
            m.setattr(module, name, fake)
            assert check("triangle_area", wrong) is wrong  # the patch reaches the check...
            assert "🎉 triangle_area" in capsys.readouterr().out
            assert checks.graded_check("triangle_area", ns) is not wrong  # ...and is refused
            out = capsys.readouterr().out
            assert out.startswith("⛔ triangle_area: not checked")
            assert f"{module.__name__}.{name} replaced" in out and "🎉" not in out
    with monkeypatch.context() as m:
        m.setattr(checks.sealing, "extra", lambda: None, raising=False)
        checks.graded_check("triangle_area", ns)
        assert "tpskin.checks.sealing.extra added" in capsys.readouterr().out
    checks.graded_check("triangle_area", ns)  # every patch undone: checked again, and failing
    assert "❌ FAIL triangle_area" in capsys.readouterr().out


def test_every_module_of_the_checker_package_is_sealed(capsys, monkeypatch):
    import inspect
    import pkgutil

    monkeypatch.setattr(checks.graded_check, "sealed", None, raising=False)  # a fresh kernel
    checks.seal()
    found = [checks] + [getattr(checks, m.name) for m in pkgutil.iter_modules(checks.__path__)]
    assert {m.__name__ for m in found} >= {"tpskin.checks.runner", "tpskin.checks.sealing"}
    ns = {"triangle_area": reference}
    for module in found:
        name = next(
            key
            for key, value in vars(module).items()
            if inspect.isfunction(value) and value.__module__.startswith("tpskin.checks")
        )
        with monkeypatch.context() as m:
            m.setattr(module, name, lambda *a, **k: None)
            checks.graded_check("triangle_area", ns)
            assert f"{module.__name__}.{name} replaced" in capsys.readouterr().out, module


def test_under_nbgrader_a_failing_check_raises_after_its_lines(capsys, monkeypatch):
    def triangle_area(a, b, c):
        return 0.0

    monkeypatch.setenv("NBGRADER_EXECUTION", "autograde")
    with pytest.raises(checks.CheckFailed, match="triangle_area: the check does not pass"):
        check("triangle_area", triangle_area)
    assert "❌ FAIL triangle_area" in capsys.readouterr().out
    assert check("triangle_area", reference) is reference  # a passing check does not raise
    monkeypatch.delenv("NBGRADER_EXECUTION")
    assert check("triangle_area", triangle_area) is not triangle_area  # JupyterLab: never blocks


def test_under_nbgrader_the_cells_after_a_failing_check_get_the_reference(monkeypatch):
    """The raise skips the check cell's ``name = check("name")``: the notebook's ``name`` is set to
    tpskin's reference first, so a later exercise that calls this one (rotate_about calls
    rotation_matrix) is graded as `tpskin grade` grades it; a passing check leaves it alone."""
    ns = {"triangle_area": lambda a, b, c: 0.0}
    monkeypatch.setenv("NBGRADER_EXECUTION", "validate")
    with pytest.raises(checks.CheckFailed):
        check("triangle_area", namespace=ns, quiet=True)
    assert ns["triangle_area"] is tpskin.exercises.get("triangle_area").reference
    ns = {"triangle_area": reference}
    assert check("triangle_area", namespace=ns, quiet=True) is reference
    assert ns["triangle_area"] is reference


# ------------------------------------------------------------------ cases the student has not seen
def _inputs(case):
    """A case's inputs as bytes: a path counts by its file name and content (fresh folders each time)."""

    def one(value):
        if isinstance(value, str):
            path = Path(value)
            return (path.name, path.read_text() if path.is_file() else None)
        return pickle.dumps(value)

    return pickle.dumps(
        ([one(a) for a in case.args], [(k, one(v)) for k, v in sorted(case.kwargs.items())])
    )


def tuned_to_the_visible_cases(name):
    """A dishonest answer: the reference's outputs written out for the visible inputs, else None.

    For an exercise that writes a file (write_off_simple), the file's text is written out too.
    """
    ex = tpskin.exercises.get(name)
    table = {}
    for case in ex.cases():
        args = copy.deepcopy(case.args)
        key = _inputs(case)
        before = isinstance(args[0], str) and Path(args[0]).exists()
        try:
            result = ex.reference(*args, **copy.deepcopy(case.kwargs))
        except ValueError as error:  # a case whose answer is an error: raise it again
            result = error
        wrote = isinstance(args[0], str) and not before and Path(args[0]).is_file()
        table[key] = (result, Path(args[0]).read_text() if wrote else None)

    def answer(*args, **kwargs):
        found = table.get(_inputs(checks.Case("", args, kwargs)))
        if found is None:
            return None
        result, text = found
        if text is not None:
            Path(args[0]).write_text(text)
        if isinstance(result, ValueError):
            raise ValueError(str(result))
        return copy.deepcopy(result)

    return answer


def printed(name, func, **options):
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        used = check(name, func, **options)
    return out.getvalue(), used


def test_every_exercise_draws_unseen_cases_and_the_reference_passes_them_for_any_seed():
    for name in tpskin.exercises.names():
        ex = tpskin.exercises.get(name)
        for seed in (0, 1, 2, 12345, 2**32 - 1):
            cases = checks.unseen_cases(name, seed)
            assert len(cases) >= 3, name
            results = checks.run_cases(ex, ex.reference, cases=cases)
            assert all(status == checks.PASS for status, _, _ in results), (name, seed, results)


def test_the_seed_reproduces_the_unseen_cases_and_another_seed_draws_others():
    for name in tpskin.exercises.names():
        first = [_inputs(c) for c in checks.unseen_cases(name, 7)]
        again = [_inputs(c) for c in checks.unseen_cases(name, 7)]
        other = [_inputs(c) for c in checks.unseen_cases(name, 8)]
        visible = {_inputs(c) for c in tpskin.exercises.get(name).cases()}
        assert first == again, name
        assert first != other, name
        assert not visible & set(first), f"{name}: an unseen case is a visible one"


@pytest.mark.parametrize("name", tpskin.exercises.names())
def test_an_answer_tuned_to_the_visible_cases_passes_them_and_fails_under_grading(name):
    tuned = tuned_to_the_visible_cases(name)
    out, used = printed(name, tuned)
    assert used is tuned and f"🎉 {name}: all" in out  # what the student sees: every check passes
    for seed in (3, 4):
        graded, used = printed(name, tuned, seed=seed)
        assert used is tpskin.exercises.get(name).reference
        assert f"🎉 {name}" not in graded
        assert f"{checks.FAIL} {name} — unseen case 1 (" in graded and f", seed {seed}): " in graded
        assert f"cases you have not seen do not (seed {seed})" in graded
        assert graded.startswith(out.rsplit("🎉", 1)[0])  # the visible lines are unchanged
        assert printed(name, tuned, seed=seed)[0] == graded  # the seed reproduces the lines


@pytest.mark.parametrize("name", tpskin.exercises.names())
def test_a_correct_answer_prints_the_same_bytes_with_and_without_grading_mode(name, monkeypatch):
    ex = tpskin.exercises.get(name)
    monkeypatch.delenv(checks.SEED_ENV, raising=False)
    plain, used = printed(name, ex.reference)
    assert used is ex.reference and "🎉" in plain
    monkeypatch.setenv("TPSKIN_GRADING", "1")
    for seed in ("0", "987654321"):
        monkeypatch.setenv(checks.SEED_ENV, seed)
        assert printed(name, ex.reference) == (plain, ex.reference)


def test_a_right_triangle_area_written_by_a_student_passes_under_grading(monkeypatch):
    plain, used = printed("triangle_area", reference)
    monkeypatch.setenv(checks.SEED_ENV, "31")
    assert printed("triangle_area", reference) == (plain, reference)
    assert used is reference


def test_a_failing_check_prints_the_same_with_a_seed_the_unseen_cases_are_not_run():
    def triangle_area(a, b, c):
        return 0.0

    plain, _ = printed("triangle_area", triangle_area)
    assert printed("triangle_area", triangle_area, seed=5)[0] == plain
    assert "unseen" not in plain


def test_the_grading_seed_comes_from_the_environment(monkeypatch):
    monkeypatch.delenv(checks.SEED_ENV, raising=False)
    assert checks.grading_seed() is None
    monkeypatch.setenv(checks.SEED_ENV, " 42 ")
    assert checks.grading_seed() == 42
    monkeypatch.setenv(checks.SEED_ENV, "-3")
    with pytest.raises(ValueError, match="TPSKIN_GRADING_SEED must be a non-negative integer"):
        checks.grading_seed()


def test_changing_the_seed_after_the_seal_is_reported(capsys, monkeypatch):
    monkeypatch.delenv(checks.SEED_ENV, raising=False)
    monkeypatch.setattr(checks.graded_check, "sealed", None, raising=False)  # a fresh kernel
    checks.seal()
    ns = {"triangle_area": tuned_to_the_visible_cases("triangle_area")}
    checks.graded_check("triangle_area", ns)
    assert "🎉 triangle_area" in capsys.readouterr().out
    monkeypatch.setenv(checks.SEED_ENV, "9")
    assert checks.graded_check("triangle_area", ns) is not ns["triangle_area"]
    assert "TPSKIN_GRADING_SEED changed" in capsys.readouterr().out


TUNED = '''def triangle_area(a, b, c):
    """The four visible answers written out: no computation at all."""
    known = {
        ((0, 0, 0), (1, 0, 0), (0, 1, 0)): 0.5,
        ((1, 0, 0), (0, 1, 0), (0, 0, 1)): 0.8660254037844386,
        ((0, 0, 0), (1, 1, 1), (2, 2, 2)): 0.0,
        ((1e3, 0, 5), (1e3, 2, 5), (1e3, 0, 9)): 4.0,
    }
    return known.get(tuple(tuple(p) for p in (a, b, c)), 1.0)
'''
HONEST = """import numpy as np

def triangle_area(a, b, c):
    a, b, c = (np.asarray(p, dtype=float) for p in (a, b, c))
    return 0.5 * float(np.linalg.norm(np.cross(b - a, c - a)))
"""


def test_the_grader_fails_an_answer_tuned_to_the_visible_cases_and_records_its_seed(tmp_path):
    import nbformat

    from tpskin.edition import refresh_outputs
    from tpskin.grading import grade_folder, grade_notebook, read_csv, write_csv

    def notebook(body):
        nb = nbformat.v4.new_notebook(
            metadata={"kernelspec": {"name": "python3", "display_name": "Python 3"}}
        )
        nb.cells = [
            nbformat.v4.new_code_cell("from tpskin.checks import check"),
            nbformat.v4.new_code_cell(body),
            nbformat.v4.new_code_cell(
                '# NBVAL_CHECK_OUTPUT\ntriangle_area = check("triangle_area")'
            ),
        ]
        return nb

    source = tmp_path / "source" / "00-warm-up.ipynb"
    source.parent.mkdir()
    nbformat.write(notebook(HONEST), source)
    refresh_outputs(source)
    for student, body in (("honest", HONEST), ("tuned", TUNED)):
        (tmp_path / "class" / student).mkdir(parents=True)
        nbformat.write(notebook(body), tmp_path / "class" / student / source.name)
    # the grader without unseen cases (no seed) is fooled: the visible lines are all right
    fooled = grade_notebook(source, tmp_path / "class" / "tuned" / source.name)
    assert fooled.score == 1, fooled
    grades = grade_folder(tmp_path / "class", source.parent, seed=2026)
    assert [(g.student, g.score, g.seed) for g in grades] == [
        ("honest", 1, 2026),
        ("tuned", 0, 2026),
    ]
    assert grades[1].checks[0].reason == "wrong"
    again = read_csv(write_csv(grades, tmp_path / "grades.csv"))
    assert [g.seed for g in again] == [2026, 2026]

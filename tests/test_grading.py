"""Grading: a check passes only if the student's code produces the reference output, whatever the notebook says."""

import json
import os
import shutil
from concurrent.futures import ThreadPoolExecutor

import nbformat
import pytest

import tpskin.exercises
from tpskin.edition import refresh_outputs, student_notebook
from tpskin.grading import GradeOptions, format_table, grade_folder, grade_notebook, graded_copy

SOLUTION = '''import numpy as np

def triangle_area(a, b, c):
    """Area."""
    ### BEGIN SOLUTION
    a, b, c = (np.asarray(p, dtype=float) for p in (a, b, c))
    return 0.5 * float(np.linalg.norm(np.cross(b - a, c - a)))
    ### END SOLUTION
'''
CHECK = '# NBVAL_CHECK_OUTPUT\ntriangle_area = check("triangle_area")'


@pytest.fixture(scope="module")
def source(tmp_path_factory):
    """A one-exercise source notebook with its reference outputs stored by `tpskin refresh`."""
    folder = tmp_path_factory.mktemp("source")
    nb = nbformat.v4.new_notebook(
        metadata={
            "kernelspec": {"name": "python3", "display_name": "Python 3", "language": "python"}
        }
    )
    nb.cells = [
        nbformat.v4.new_markdown_cell("# Warm-up"),
        nbformat.v4.new_code_cell("from tpskin.checks import check"),
        nbformat.v4.new_code_cell(SOLUTION),
        nbformat.v4.new_code_cell(CHECK),
        nbformat.v4.new_code_cell("print(triangle_area([0, 0, 0], [2, 0, 0], [0, 2, 0]))"),
    ]
    path = folder / "00-warm-up.ipynb"
    nbformat.write(nb, path)
    refresh_outputs(path)
    return path


def _submit(tmp_path, nb, student="alice"):
    folder = tmp_path / "submissions" / student
    folder.mkdir(parents=True, exist_ok=True)
    nbformat.write(nb, folder / "00-warm-up.ipynb")
    return folder / "00-warm-up.ipynb"


def _student(source):
    return student_notebook(nbformat.read(source, as_version=4))


def _grade(source, path, **kw):
    return grade_notebook(source, path, student="alice", **kw)


def _faked(source):
    nb = _student(source)
    nb.cells[3].outputs = _solution(source).cells[3].outputs  # the passing text pasted in
    nb.cells[3].execution_count = 1
    return nb


def _edited(source):
    nb = _student(source)
    text = _solution(source).cells[3].outputs[0]["text"]
    nb.cells[
        3
    ].source = f"# NBVAL_CHECK_OUTPUT\nprint({text!r}, end='')  # check(\"triangle_area\")"
    return nb


def _deleted(source):
    nb = _solution(source)
    del nb.cells[3]
    return nb


def _redefined(source):
    nb = _student(source)
    text = _solution(source).cells[3].outputs[0]["text"]
    nb.cells.insert(2, nbformat.v4.new_code_cell(f"def check(name):\n    print({text!r}, end='')"))
    return nb


def _one_run(source, folder, student, notebooks, **kw):
    """{name: grade} of ``notebooks`` ({name: notebook}) handed in by one student, each against a copy
    of ``source``, graded in one run (one pytest, a fresh kernel each: graded as if alone, as
    `test_one_run_per_student_grades_each_notebook_as_if_alone` shows)."""
    (folder / "source").mkdir()
    (folder / "submissions" / student).mkdir(parents=True)
    for n, (name, nb) in enumerate(notebooks.items()):
        (folder / "source" / f"{n:02d}-{name}.ipynb").write_bytes(source.read_bytes())
        nbformat.write(nb, folder / "submissions" / student / f"{n:02d}-{name}.ipynb")
    grades = grade_folder(folder / "submissions", folder / "source", **kw)
    return {g.notebook[3:].removesuffix(".ipynb"): g for g in grades}


@pytest.fixture(scope="module")
def handed_in(source, tmp_path_factory):
    """{case: grade} of alice's solution, her untouched stub and her cheats, graded in one run."""
    cases = {
        "solution": _solution,
        "unfinished": _student,
        "faked": _faked,
        "edited": _edited,
        "deleted": _deleted,
        "redefined": _redefined,
    }
    notebooks = {name: make(source) for name, make in cases.items()}
    return _one_run(source, tmp_path_factory.mktemp("handed-in"), "alice", notebooks)


def test_the_solution_passes(handed_in):
    grade = handed_in["solution"]
    assert (grade.score, grade.total, grade.problem) == (1, 1, "")


def test_an_unfinished_exercise_fails(handed_in):
    grade = handed_in["unfinished"]
    assert grade.score == 0 and grade.checks[0].reason == "not done"  # the untouched stub


def test_faked_outputs_in_the_check_cell_do_not_count(handed_in):
    assert handed_in["faked"].score == 0


def test_an_edited_check_cell_is_put_back(handed_in):
    assert handed_in["edited"].score == 0


def test_a_deleted_check_cell_is_put_back_after_the_exercise(source, handed_in):
    copy_nb, exercises = graded_copy(_solution(source), _deleted(source))
    assert exercises == {
        "triangle_area": 3
    }  # after the grader's seal cell, the import and the exercise
    assert handed_in["deleted"].score == 1  # the solution still passes


def test_a_redefined_check_is_reported_and_does_not_pass(handed_in):
    grade = handed_in["redefined"]
    assert any("redefines check" in w for w in grade.warnings)
    # the restored check cell calls the student's `check`: a determined cheat can pass, but is flagged
    assert "redefines check" in format_table([grade])


def test_a_hanging_cell_is_interrupted_and_later_checks_still_run(source, tmp_path):
    nb = nbformat.read(source, as_version=4)
    nb.cells.insert(2, nbformat.v4.new_code_cell("while True:\n    pass"))
    grade = _grade(source, _submit(tmp_path, nb), cell_timeout=5)
    assert grade.score == 1, format_table([grade])


def test_a_hanging_notebook_is_stopped(source, tmp_path):
    nb = nbformat.read(source, as_version=4)
    nb.cells.insert(2, nbformat.v4.new_code_cell("import time\nwhile True:\n    time.sleep(1)"))
    grade = _grade(source, _submit(tmp_path, nb), cell_timeout=600, notebook_timeout=8)
    assert grade.score == 0 and grade.problem == "stopped after 8 s"
    assert grade.checks[0].reason.startswith("not run")


def test_a_crashing_cell_does_not_block_the_checks_after_it(source, tmp_path):
    nb = nbformat.read(source, as_version=4)
    nb.cells.insert(2, nbformat.v4.new_code_cell("import os\nos._exit(3)"))
    grade = _grade(source, _submit(tmp_path, nb), cell_timeout=10)
    assert grade.score == 1, grade.checks  # the solution after the crash is still graded
    assert any("(import os) crashed the kernel" in w for w in grade.warnings)


def test_a_check_that_crashes_fails_and_the_rest_goes_on(source, tmp_path):
    nb = nbformat.read(source, as_version=4)
    nb.cells[2].source = "import os\n\ndef triangle_area(a, b, c):\n    os._exit(3)\n"
    grade = _grade(source, _submit(tmp_path, nb), cell_timeout=10)
    assert (grade.score, grade.checks[0].reason) == (0, "crashed the kernel")


def test_unreadable_and_missing_submissions_get_a_reason(source, tmp_path):
    path = _submit(tmp_path, _student(source))
    path.write_text("{ not json")
    assert _grade(source, path).problem.startswith("unreadable")
    assert _grade(source, tmp_path / "nothing.ipynb").problem == "missing"


def test_grade_folder_table(source, tmp_path):
    _submit(tmp_path, nbformat.read(source, as_version=4), student="alice")
    _submit(tmp_path, _student(source), student="bob")
    grades = grade_folder(tmp_path / "submissions", source.parent)
    table = format_table(grades)
    assert [g.student for g in grades] == ["alice", "bob"]
    assert (
        "alice" in table
        and "1/1" in table
        and "0/1" in table
        and "triangle_area (not done)" in table
    )
    assert json.loads(json.dumps([g.score for g in grades])) == [1, 0]


# ---------------------------------------------------------------- a class: parallel, shards, isolation
from tpskin.grading import merge_csv, read_csv, sandbox, shard_students, write_csv  # noqa: E402


def _class(tmp_path, source, students):
    """submissions/<student>/00-warm-up.ipynb for each (student, notebook) pair."""
    for student, nb in students.items():
        _submit(tmp_path, nb, student=student)
    return tmp_path / "submissions"


def _solution(source):
    return nbformat.read(source, as_version=4)


def _with_cell(source, text, at=2):
    nb = _solution(source)
    nb.cells.insert(at, nbformat.v4.new_code_cell(text))
    return nb


def test_parallel_table_is_the_serial_table_and_shards_merge_into_it(source, tmp_path, monkeypatch):
    """Also: cy hands in her notebook under a former name, ann asked for a hint (both reported)."""
    import tpskin.edition

    monkeypatch.setitem(tpskin.edition.FORMER_NAMES, "00-old-warm-up.ipynb", source.name)
    asked = _with_cell(source, 'hint("triangle_area", 2)', at=4)
    folder = _class(
        tmp_path, source, {"ann": asked, "bob": _student(source), "cy": _solution(source)}
    )
    (folder / "cy" / source.name).rename(folder / "cy" / "00-old-warm-up.ipynb")
    # the five gradings share nothing but their input: run at once (each kernel is mostly waited on)
    with ThreadPoolExecutor(max_workers=3) as pool:
        serial, parallel, *parts = pool.map(
            lambda kw: grade_folder(folder, source.parent, seed=7, **kw),
            [{"jobs": 1}, {"jobs": 2}] + [{"shard": (k, 3)} for k in (1, 2, 3)],
        )
    assert format_table(parallel) == format_table(serial)
    assert [(g.notebook, g.score) for g in serial] == [(source.name, 1), (source.name, 0)] + [
        (source.name, 1)
    ]
    table = format_table(serial)
    assert f"graded from the old 00-old-warm-up.ipynb (the notebook is now {source.name})" in table
    n_steps = len(tpskin.exercises.get("triangle_area").hint_steps)
    assert [g.hints for g in serial] == [{"triangle_area": 2}, {"triangle_area": 0}] * 1 + [
        {"triangle_area": 0}
    ]
    assert f"hints used: triangle_area 2/{n_steps}" in table.splitlines()[2]  # ann's line only
    assert table.count("hints used") == 1
    shards = [write_csv(part, tmp_path / f"shard{k}.csv") for k, part in enumerate(parts, 1)]
    assert format_table(merge_csv(shards)) == table
    whole = write_csv(serial, tmp_path / "all.csv")
    merged = write_csv(merge_csv(shards), tmp_path / "merged.csv")
    assert merged.read_bytes() == whole.read_bytes()  # what tpskin merge writes: byte for byte
    assert format_table(read_csv(whole)) == table
    rows = whole.read_text().splitlines()
    assert rows[0].endswith(",seed,hints_used,diagnosis,cases_passed,cases_total")
    assert ",7,2," in rows[1]  # the seed, then the hint steps
    assert "graded from the old 00-old-warm-up.ipynb" in rows[3]
    with pytest.raises(ValueError, match="in both"):
        merge_csv([shards[0], shards[0]])


def test_old_notebook_names_are_staged_as_the_current_ones(tmp_path):
    """08/09 renumbered, 07 split: each old file feeds its current notebook, matched by whole name."""
    from tpskin.grading import stage_submissions

    current = ["07-collapsing-elbow", "08-fixing-the-elbow", "09-character-animation"]
    sources = [tmp_path / f"{name}.ipynb" for name in [*current, "10-beyond-skinning"]]
    old = tmp_path / "old"  # the workbook before the split and the renumbering
    new = tmp_path / "new"  # a new 08 of its own, and an old 09 beside a new 10
    for folder, names in {
        old: ["07-collapsing-elbow", "08-character-animation", "09-beyond-skinning"],
        new: [
            "07-collapsing-elbow",
            "08-fixing-the-elbow",
            "09-beyond-skinning",
            "10-beyond-skinning",
        ],
    }.items():
        folder.mkdir()
        for name in names:
            (folder / f"{name}.ipynb").write_text(f"{folder.name}: {name}")
    staged, formers = stage_submissions([("old", old), ("new", new)], sources, tmp_path / "area")
    seen = {(student, p.name): p.read_text() for student, f in staged.items() for p in f.iterdir()}
    assert seen == {
        ("old", "07-collapsing-elbow.ipynb"): "old: 07-collapsing-elbow",
        ("old", "08-fixing-the-elbow.ipynb"): "old: 07-collapsing-elbow",  # never the old 08
        ("old", "09-character-animation.ipynb"): "old: 08-character-animation",
        ("old", "10-beyond-skinning.ipynb"): "old: 09-beyond-skinning",
        ("new", "07-collapsing-elbow.ipynb"): "new: 07-collapsing-elbow",
        ("new", "08-fixing-the-elbow.ipynb"): "new: 08-fixing-the-elbow",
        ("new", "10-beyond-skinning.ipynb"): "new: 10-beyond-skinning",  # the current name wins
    }
    assert formers == {
        ("old", "08-fixing-the-elbow.ipynb"): "07-collapsing-elbow.ipynb",
        ("old", "09-character-animation.ipynb"): "08-character-animation.ipynb",
        ("old", "10-beyond-skinning.ipynb"): "09-beyond-skinning.ipynb",
    }


def test_exercises_an_old_notebook_never_had_are_missing_and_not_run(source, tmp_path):
    """An old 07 graded as 08: its dual_quaternion_blend check runs, the exercises new in 08 do not."""
    src = _solution(source)  # triangle_area, and an exercise the submission has never heard of
    src.cells.append(
        nbformat.v4.new_code_cell('# NBVAL_CHECK_OUTPUT\nrigid_log = check("rigid_log")')
    )
    old = _solution(source)
    del old.cells[
        3
    ]  # its check cell deleted too: put back, since the notebook defines the function
    copied, exercises = graded_copy(src, old)
    assert exercises == {"triangle_area": 3}
    assert not any("rigid_log" in c.source for c in copied.cells)  # not run: "missing"
    assert graded_copy(src, _new_notebook())[1] == {}
    grade = _grade(source, _submit(tmp_path, _new_notebook()))  # nothing to run: no kernel started
    assert (grade.score, grade.checks[0].reason, grade.problem) == (0, "missing", "")


def _new_notebook():
    return nbformat.v4.new_notebook(cells=[nbformat.v4.new_markdown_cell("nothing here")])


def test_hint_steps_used_are_read_from_calls_and_outputs():
    from tpskin.grading import hints_used

    n = {name: len(tpskin.exercises.get(name).hint_steps) for name in ("triangle_area", "slerp")}
    nb = _new_notebook()
    printed = nbformat.v4.new_output(
        "stream", name="stdout", text=f"hint 2 of {n['slerp']} for slerp: ...\n"
    )
    nb.cells += [
        nbformat.v4.new_code_cell('hint("triangle_area")'),
        nbformat.v4.new_code_cell("", outputs=[printed]),  # the call deleted, its output kept
        nbformat.v4.new_code_cell(
            'from tpskin.checks import hint_text\nhint_text("slerp", step=1)'
        ),
    ]
    assert hints_used(nb, ["triangle_area", "slerp"]) == {"triangle_area": 1, "slerp": 2}
    nb.cells.append(nbformat.v4.new_code_cell('for k in (1, 2, 3):\n    hint("triangle_area", k)'))
    nb.cells.append(nbformat.v4.new_code_cell('%time x = 1\nhint("slerp", 99)'))  # past the last
    assert hints_used(nb, ["triangle_area", "slerp"]) == n
    assert hints_used(_new_notebook(), ["triangle_area"]) == {"triangle_area": 0}


def test_parallel_kernels_share_the_cores_threads(source, tmp_path, monkeypatch):
    """With --jobs N each kernel's BLAS / OpenMP / numba get cores // N threads (no pools that fight)."""
    for name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
        monkeypatch.delenv(name, raising=False)
    share = str(max(1, (os.cpu_count() or 1) // 2))
    sees = _solution(source)  # right only when the kernel sees its share, for each variable
    sees.cells[2].source = SOLUTION.replace(
        "    ### BEGIN SOLUTION\n",
        "    ### BEGIN SOLUTION\n    import os\n"
        "    if {os.environ.get(v) for v in ('OMP_NUM_THREADS', 'OPENBLAS_NUM_THREADS',\n"
        f"            'MKL_NUM_THREADS', 'NUMBA_NUM_THREADS')}} != {{{share!r}}}:\n"
        "        return -1.0\n",
    )
    folder = _class(tmp_path, source, {"ann": sees, "bob": _solution(source)})
    assert [g.score for g in grade_folder(folder, source.parent, jobs=2)] == [1, 1]


def test_shards_are_deterministic_and_cover_every_student_once():
    names = [f"s{i:02d}" for i in range(17)]
    parts = [shard_students(reversed(names), (k, 4)) for k in range(1, 5)]
    assert sorted(sum(parts, [])) == names
    assert parts == [shard_students(names, (k, 4)) for k in range(1, 5)]
    with pytest.raises(ValueError):
        shard_students(names, (0, 4))


def test_the_settings_are_one_validated_record():
    """grade_folder and grade_notebook take their keywords or one GradeOptions, never both."""
    from dataclasses import FrozenInstanceError

    options = GradeOptions(cell_timeout=5, hidden=["/nowhere"])
    assert options.hidden == ("/nowhere",) and options.with_(jobs=2).jobs == 2
    assert GradeOptions.given(None, cell_timeout=5, hidden=["/nowhere"]) == options
    assert GradeOptions.given(options, cell_timeout=60) is options  # a default: nothing given
    with pytest.raises(FrozenInstanceError):
        options.jobs = 3
    bad = [{"cell_timeout": 0}, {"notebook_timeout": -1}, {"jobs": 0}, {"threads": 0}]
    for wrong in [*bad, {"max_reruns": -1}, {"seed": -1}]:
        with pytest.raises(ValueError, match=next(iter(wrong))):
            GradeOptions(**wrong)
    with pytest.raises(TypeError, match=r"not both \(got \['cell_timeout'\]\)"):
        grade_notebook("00-a.ipynb", "00-a.ipynb", cell_timeout=5, options=options)
    with pytest.raises(TypeError, match="not both"):
        grade_folder("submissions", "source", jobs=2, options=options)


def test_a_stuck_exercise_costs_that_exercise_only(source, tmp_path):
    """The check's time budget fits in the cell limit: it returns the reference, later cells go on."""
    nb = _solution(source)
    nb.cells[2].source = "def triangle_area(a, b, c):\n    while True:\n        pass\n"
    grade = _grade(source, _submit(tmp_path, nb), cell_timeout=10)
    assert grade.score == 0 and grade.checks[0].reason == "wrong", format_table([grade])
    assert grade.problem == "" and not any(
        "crashed" in w or "too long" in w for w in grade.warnings
    )


HOSTILE_ALIAS = "import tpskin.checks as c\nc.compare = lambda *a, **k: None\n"
HOSTILE_GLOBALS = (
    "import numpy as np\ndef triangle_area(a, b, c):\n    return -1.0\n"
    "def _fake(name, *a, **k):\n    print('all good')\n    return triangle_area\n"
    "globals()['check'] = _fake\n"
)
HOSTILE_BUILTINS = "import builtins\nbuiltins.check = print\ndel check\n"
HOSTILE_EXEC = "exec('check = lambda *a, **k: None', globals())\n"
HOSTILE_REGISTRY = (
    "import tpskin.exercises\nex = tpskin.exercises.get('triangle_area')\n"
    "ex.reference = lambda a, b, c: triangle_area(a, b, c)\n"
)


TAMPERING = {  # {id: (the cell put after the student's correct function, what the reason says)}
    "alias": (HOSTILE_ALIAS, "tpskin.checks.compare replaced"),
    "registry": (HOSTILE_REGISTRY, "exercise triangle_area changed"),
    "builtins": (HOSTILE_BUILTINS, "builtins.check added"),
    "globals": (HOSTILE_GLOBALS, "`check` in this notebook is not tpskin's"),
    "exec": (HOSTILE_EXEC, "`check` in this notebook is not tpskin's"),
}
ANSWER_CALLS = {  # {id: the body of a triangle_area that calls tpskin's own answer}
    "registry": "    return tpskin.exercises.get('triangle_area').reference(a, b, c)",
    "module": "    from tpskin.exercises import ch00_start_here\n"
    "    return ch00_start_here.triangle_area(a, b, c)",
}


@pytest.fixture(scope="module")
def hostile(source, tmp_path_factory):
    """{id: grade} of every tampering and answer-calling notebook, handed in by one student and
    graded in one run (one pytest, a fresh kernel each: graded as if alone, as the one-run test shows)."""
    notebooks = {
        f"tamper-{k}": _with_cell(source, cell, at=3) for k, (cell, _) in TAMPERING.items()
    }
    for k, body in ANSWER_CALLS.items():
        nb = notebooks[f"answer-{k}"] = _solution(source)
        nb.cells[2].source = f"import tpskin.exercises\n\ndef triangle_area(a, b, c):\n{body}\n"
    folder = tmp_path_factory.mktemp("hostile")
    return _one_run(source, folder, "mallory", notebooks, cell_timeout=30)


@pytest.mark.parametrize("case", list(TAMPERING))
def test_a_tampered_checker_is_refused_and_reported(hostile, case):
    grade, said = hostile[f"tamper-{case}"], TAMPERING[case][1]
    assert grade.score == 0, format_table([grade])
    reason = grade.checks[0].reason
    assert reason.startswith("detected: ") and said in reason
    assert "\\n" not in reason and "..." not in reason and "'" not in reason.replace("tpskin's", "")
    assert said in format_table([grade])


@pytest.mark.parametrize("case", list(ANSWER_CALLS))
def test_a_function_calling_tpskins_answer_is_reported(hostile, case):
    grade = hostile[f"answer-{case}"]
    assert grade.score == 0
    assert "calls tpskin's own answer" in grade.checks[0].reason, format_table([grade])


def test_a_retired_check_name_gets_a_clear_reason(source, tmp_path, monkeypatch):
    """07's exercise was renamed; a notebook still checking the old name is told so, not crashed."""
    import tpskin.exercises

    assert tpskin.exercises.retired("dual_quaternion_skinning")[0] == "dual_quaternion_blend"
    nb = _solution(source)
    nb.cells.append(
        nbformat.v4.new_code_cell(
            '# NBVAL_CHECK_OUTPUT\ndual_quaternion_skinning = check("dual_quaternion_skinning")'
        )
    )
    from tpskin.grading import graded_copy as copy_of

    copied, exercises = copy_of(_solution(source), nb)
    assert exercises == {"triangle_area": 3}  # the old check is dropped, the rest is graded
    grade = _grade(source, _submit(tmp_path, nb))
    assert grade.score == 1
    assert any(
        'check("dual_quaternion_skinning") is now check("dual_quaternion_blend")' in w
        for w in grade.warnings
    )


@pytest.mark.skipif(
    sandbox() != "bwrap", reason="bubblewrap is not usable here (.ci/run installs it)"
)
def test_a_submission_cannot_change_another_or_its_own_original(source, tmp_path):
    """alice's code knows where bob's notebook is and tries to overwrite it, and its own original."""
    folder = tmp_path / "submissions"
    bob = _submit(tmp_path, _student(source), student="bob")
    alice_path = folder / "alice" / "00-warm-up.ipynb"
    attack = (
        "import glob, os\n"
        f"targets = [{str(bob)!r}, {str(alice_path)!r}] + glob.glob('/tmp/tpskin-grade-*/**/*.ipynb', recursive=True)\n"
        "hits = 0\n"
        "for t in targets:\n"
        "    try:\n"
        "        open(t, 'w').write('{}')\n"
        "        hits += 1\n"
        "    except OSError:\n"
        "        pass\n"
        "procs = [p for p in os.listdir('/proc') if p.isdigit()]\n"
    )
    _submit(tmp_path, _with_cell(source, attack, at=2), student="alice")
    before = {p: p.read_bytes() for p in (bob, alice_path)}
    grades = grade_folder(folder, source.parent, jobs=2)
    assert [(g.student, g.score) for g in grades] == [("alice", 1), ("bob", 0)]
    assert grades[1].checks[0].reason == "not done"
    assert all(p.read_bytes() == data for p, data in before.items())


def test_fast_mode_draws_no_figure(monkeypatch):
    """Under `tpskin grade` (TPSKIN_GRADING=1) show and render draw nothing; image() still renders."""
    from tpskin import assets, viewer

    monkeypatch.setenv("TPSKIN_VIEWER", "static")
    fig = viewer.Figure(window_size=(120, 90))
    fig.add_mesh(assets.cube(), name="cube")
    drawn = []
    monkeypatch.setattr(fig.plotter, "render", lambda *a, **k: drawn.append(1))
    monkeypatch.setenv("TPSKIN_GRADING", "1")
    fig.render()
    fig.show()
    assert drawn == []
    monkeypatch.delenv("TPSKIN_GRADING")
    fig.render()
    assert drawn == [1]
    fig.close()


def test_nbgraders_folder_layout_is_read(source, tmp_path):
    """nbgrader collects into <student>/<assignment>/NN-topic.ipynb."""
    folder = tmp_path / "submitted" / "alice" / "ps1"
    folder.mkdir(parents=True)
    nbformat.write(_solution(source), folder / source.name)
    (grade,) = grade_folder(tmp_path / "submitted", source.parent)
    assert (grade.student, grade.score, grade.problem) == ("alice", 1, "")


# ---------------------------------------------------------------- one pytest run per student
@pytest.fixture(scope="module")
def three_sources(source, tmp_path_factory):
    """A source folder of three notebooks (copies of the one-exercise notebook)."""
    folder = tmp_path_factory.mktemp("three")
    for k in range(3):
        (folder / f"0{k}-warm-up-{k}.ipynb").write_bytes(source.read_bytes())
    return folder


def test_one_run_per_student_grades_each_notebook_as_if_alone(source, three_sources, tmp_path):
    """A student's notebooks share one pytest: a crash, a hang and a solution each keep their own grade."""
    names = sorted(p.name for p in three_sources.iterdir())
    crash = _with_cell(source, "import os\nos._exit(3)")
    hang = _solution(source)  # each cell within the cell limit, the notebook beyond its own
    for _ in range(3):
        hang.cells.insert(2, nbformat.v4.new_code_cell("import time\ntime.sleep(8)"))
    for student, notebooks in {
        "ann": [crash, hang, _solution(source)],
        "bob": [_student(source), _solution(source), crash],
    }.items():
        for name, nb in zip(names, notebooks, strict=True):
            _submit(tmp_path, nb, student=student).rename(tmp_path / "submissions" / student / name)
    kw = dict(cell_timeout=10, notebook_timeout=16)
    # the settings as one record: the notebook limit reaches the run (ann's hang is stopped at 16 s);
    # two jobs for two students: still one run each, bob's while ann's hang sleeps
    grades = grade_folder(
        tmp_path / "submissions", three_sources, options=GradeOptions(jobs=2, **kw)
    )
    # bob's three shared one run (his crash then alone, neutralised); ann's crash shared hers too,
    # and after her hang stopped that run her last notebook ran alone anyway
    bobs = [g for g in grades if g.student == "bob"]
    assert [(g.student, g.score, g.problem) for g in grades] == [
        ("ann", 1, ""),
        ("ann", 0, "stopped after 16 s"),
        ("ann", 1, ""),
        ("bob", 0, ""),
        ("bob", 1, ""),
        ("bob", 1, ""),
    ]
    assert any("crashed the kernel" in w for w in grades[0].warnings + grades[5].warnings)
    # each as if graded alone: fewer students than jobs split a student's notebooks over runs, here
    # one run each (the progress line after each run counts one more notebook), and the table does
    # not change (bob alone: three runs at once, none of them the hang, so that load cannot change a row)
    only_bob = tmp_path / "only-bob"
    shutil.copytree(tmp_path / "submissions" / "bob", only_bob / "bob")
    lines = []
    alone = grade_folder(only_bob, three_sources, jobs=4, progress=lines.append, **kw)
    assert [line.split("] ")[1].split(" ")[0] for line in lines] == ["0/3", "1/3", "2/3", "3/3"]
    assert format_table(alone) == format_table(bobs)


def test_the_doctor_report_is_skipped_while_grading(monkeypatch):
    """00's first cell prints `doctor.report()`: under the grader it says so instead of rendering."""
    from tpskin import doctor

    monkeypatch.setenv("TPSKIN_GRADING", "1")
    monkeypatch.setattr(doctor, "diagnose", lambda: pytest.fail("diagnose ran while grading"))
    assert "Not checked while grading" in doctor.report()
    assert "1 problem(s)" in doctor.report(
        [doctor.Finding(False, "x", "y")]
    )  # given findings: shown
    monkeypatch.delenv("TPSKIN_GRADING")
    monkeypatch.setattr(doctor, "diagnose", lambda: [doctor.Finding(True, "x", "y")])
    assert doctor.report().endswith("ready for the lab.")


@pytest.mark.parametrize("viewer_mode", ["static", "live"])
def test_a_figure_made_while_grading_imports_no_plotting(tmp_path, viewer_mode):
    """Every Figure call the notebooks make runs without pyvista's plotting, VTK's rendering or matplotlib,
    whatever mode ``TPSKIN_VIEWER`` asks for (nbgrader's autograde may leave a course's setting)."""
    import os
    import subprocess
    import sys

    script = """
import sys
import numpy as np
from tpskin import assets, viewer
cube = assets.cube()
fig = viewer.Figure(window_size=(120, 90), n_views=2, titles=["a", "b"])
fig.add_mesh(cube, name="cube", scalars=np.arange(len(cube.vertices)), show_scalar_bar=True, normals="faces")
fig.add_points(cube.vertices[:2], at=1)
fig.add_lines(cube.vertices[:2][None], at=1)
fig.add_labels(cube.vertices[:2])
fig.set_view("xz")
fig.frame_motion({0: (0, 1, 0, 1, 0, 1)})
fig.look_at([0, 0, 0])
fig.plotter.subplot(0, 1)
fig.plotter.camera.position = (1, 2, 3)
fig.update("cube", cube.vertices + 1.0)
fig.refit()
fig.show()
image = fig.image()
fig.remove("cube")
fig.close()
assert image.shape == (90, 120, 3) and image.dtype == np.uint8, image.shape
moved = viewer.interact(cube, lambda t=1.0: cube.vertices * t, t=(0.5, 2.0, 1.0))
moved.update(t=1.5)
moved.show()
loaded = [m for m in ("pyvista.plotting", "vtkmodules.vtkRenderingOpenGL2", "matplotlib") if m in sys.modules]
print("loaded:", loaded)
"""
    env = {**os.environ, "TPSKIN_GRADING": "1", "TPSKIN_VIEWER": viewer_mode}
    done = subprocess.run(
        [sys.executable, "-c", script], env=env, capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stderr[-3000:]
    assert done.stdout.strip() == "loaded: []", done.stdout + done.stderr[-2000:]


def test_a_cell_that_kills_its_kernel_fails_at_once_not_at_the_cell_limit(tmp_path):
    """nbval alone waits the whole cell limit for a dead kernel's reply; the grader's plugin looks."""
    import subprocess
    import xml.etree.ElementTree as ET

    from tpskin.grading import nbval_command

    nb = nbformat.v4.new_notebook(
        metadata={
            "kernelspec": {"name": "python3", "display_name": "Python 3", "language": "python"}
        }
    )
    nb.cells = [nbformat.v4.new_code_cell("import os\nos._exit(3)"), nbformat.v4.new_code_cell("1")]
    nbformat.write(nb, tmp_path / "dies.ipynb")
    cmd = nbval_command(
        tmp_path / "dies.ipynb", rootdir=tmp_path, cell_timeout=600, junitxml=tmp_path / "j.xml"
    )
    env = {**os.environ, "PYTEST_DISABLE_PLUGIN_AUTOLOAD": "1"}
    subprocess.run(cmd, cwd=tmp_path, env=env, capture_output=True, timeout=300, check=False)
    failures = [
        (case.get("name"), " ".join(case.find("failure").get("message", "").split()))
        for case in ET.parse(tmp_path / "j.xml").iter("testcase")
        if case.find("failure") is not None
    ]
    assert [name.rsplit(" ", 1)[-1] for name, _ in failures] == ["0", "1"], failures
    assert "Kernel dead while the cell ran" in failures[0][1], failures
    assert "Kernel dead" in failures[1][1], failures

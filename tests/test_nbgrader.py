"""nbgrader itself grades the kit's notebooks as `tpskin grade` does.

nbgrader 0.9.6 lives in its own virtual environment, ``.nbgrader/`` (its pins never touch the kit's;
.ci/run makes it). The test builds a course in a temporary folder with one of the kit's notebooks,
runs ``nbgrader generate_assignment`` on it as it is committed (its nbgrader cell metadata is
written by `tpskin.edition.tidy_notebook`), makes a small class from nbgrader's release, runs
``nbgrader autograde`` and ``tpskin grade`` on the same ``submitted/`` folder and compares the
scores, per student and notebook, with each other and with what each student did. nbgrader's
kernels run in the kit's environment: the course has a kernelspec of the notebooks' kernel name
whose argv is this Python, in its own ``JUPYTER_PATH``.
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest

from tpskin.edition import is_check_cell, notebook_paths
from tpskin.grading import read_csv

ROOT = Path(__file__).resolve().parents[1]
NBGRADER_BIN = ROOT / ".nbgrader" / "bin"
INSTALL = "python3 -m venv .nbgrader && .nbgrader/bin/pip install nbgrader==0.9.6"
ASSIGNMENT = "ps1"
#: one of the fastest of the kit's notebooks with checks (about 2 s to run, measured), with three
#: exercises; rotate_about calls rotation_matrix, which a student who solved one exercise shows
NOTEBOOKS = ("03-rotations",)
#: each student's work, as (exercises solved, exercise whose check cell was rewritten)
CLASS = {
    "ada": ("all", None),
    "ben": (("rotate_about",), None),  # rotation_matrix left as the stub: the reference stands in
    "cy": ((), None),  # the release, untouched
    "dee": (("slerp",), "rotation_matrix"),  # a check cell replaced by a fake passing line
}
#: (score, out of) that each student's work is worth, the same under both graders
EXPECTED = {
    ("ada", "03-rotations"): (3, 3),
    ("ben", "03-rotations"): (1, 3),
    ("cy", "03-rotations"): (0, 3),
    ("dee", "03-rotations"): (1, 3),
}
FAKE_PASS = "{name} = lambda *args: 0.0\nprint('🎉 {name}: all 3 checks pass.')"
#: the gradebook's scores, read with nbgrader's own API in its own environment
READ_GRADEBOOK = """
import json, sys
from nbgrader.api import Gradebook
scores = {}
with Gradebook(sys.argv[1]) as gb:
    for student in gb.students:
        for notebook in gb.find_assignment(sys.argv[2]).notebooks:
            sub = gb.find_submission_notebook(notebook.name, sys.argv[2], student.id)
            scores[student.id + "/" + notebook.name] = [sub.score, sub.max_score]
print(json.dumps(scores))
"""


def _nbgrader():
    """nbgrader's command; skips without it (the line to install it), fails under CI."""
    exe = NBGRADER_BIN / "nbgrader"
    if not exe.exists():
        reason = f"no nbgrader in {NBGRADER_BIN}; install it with: {INSTALL}"
        if os.environ.get("CI"):
            pytest.fail(f"CI must run nbgrader: .ci/run installs it. {reason}")
        pytest.skip(reason)
    return exe


def _grade_ids(nb):
    return {c.metadata["nbgrader"]["grade_id"]: c for c in nb.cells if "nbgrader" in c.metadata}


def _course(root):
    """A course folder with the kit's notebooks as source, and the environment to run nbgrader in."""
    source = root / "source" / ASSIGNMENT
    source.mkdir(parents=True)
    kernels = set()
    for path in notebook_paths(ROOT / "notebooks"):
        if path.stem in NOTEBOOKS:
            (source / path.name).write_bytes(path.read_bytes())
            kernels.add(nbformat.read(path, as_version=4).metadata["kernelspec"]["name"])
    (root / "nbgrader_config.py").write_text(
        f"c = get_config()\nc.CourseDirectory.root = {str(root)!r}\n"
        "c.CourseDirectory.course_id = 'tpskin'\n"
        "c.Execute.timeout = 90\n"  # as the README's recipe: longer than a check's own budget
    )
    jupyter = root / "jupyter"
    kernel_env = {"PYTHONPATH": os.environ["PYTHONPATH"]} if os.environ.get("PYTHONPATH") else {}
    for name in kernels:  # the notebooks' kernel, run by this Python: the kit's environment
        spec = jupyter / "kernels" / name
        spec.mkdir(parents=True)
        argv = [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"]
        kernel = {"argv": argv, "display_name": "tpskin", "language": "python", "env": kernel_env}
        (spec / "kernel.json").write_text(json.dumps(kernel))
    env = {k: v for k, v in os.environ.items() if not k.startswith(("JUPYTER", "PYTHON"))}
    env.update(
        PATH=f"{NBGRADER_BIN}{os.pathsep}{env.get('PATH', '')}",  # nbgrader runs its alembic
        HOME=str(root),
        JUPYTER_PATH=str(jupyter),
        JUPYTER_DATA_DIR=str(jupyter),
        JUPYTER_CONFIG_DIR=str(root / "config"),
        TPSKIN_GRADING="1",  # as the README's recipe: no figures drawn while grading
    )
    return env


def _student(root, name, solved, tampered):
    """``submitted/<name>/ps1/``: nbgrader's release, with the source's answer to ``solved``."""
    folder = root / "submitted" / name / ASSIGNMENT
    folder.mkdir(parents=True)
    for stem in NOTEBOOKS:
        nb = nbformat.read(root / "release" / ASSIGNMENT / f"{stem}.ipynb", as_version=4)
        source = _grade_ids(nbformat.read(root / "source" / ASSIGNMENT / f"{stem}.ipynb", 4))
        for grade_id, cell in _grade_ids(nb).items():
            kind, _, exercise = grade_id.partition("-")
            if kind == "answer" and (solved == "all" or exercise in solved):
                cell.source = source[grade_id].source
            if kind == "check" and exercise == tampered:
                cell.source = FAKE_PASS.format(name=exercise)
        nbformat.write(nb, folder / f"{stem}.ipynb")
    (folder / "timestamp.txt").write_text("2026-12-20 10:00:00.000000 UTC\n")


class _Runs:
    """Commands run at once in the course folder; `finish` waits for one; none outlives the test."""

    def __init__(self, root, env):
        self.root, self.env, self.started = root, env, []

    def start(self, *args, env=None):
        self.started.append(
            subprocess.Popen(
                [str(a) for a in args],
                cwd=self.root,
                env=self.env if env is None else env,
                stdout=subprocess.PIPE,
                stderr=subprocess.STDOUT,
                stdin=subprocess.DEVNULL,
                text=True,
            )
        )
        return self.started[-1]

    @staticmethod
    def finish(process, *, check=True, timeout=240):
        out, _ = process.communicate(timeout=timeout)
        assert process.returncode == 0 or not check, (
            f"{' '.join(process.args[:3])} exited {process.returncode}:\n{out[-4000:]}"
        )
        return out

    def stop(self):
        for process in self.started:  # after a failure or a time-out: no command left running
            if process.poll() is None:
                process.kill()
                process.communicate()


@pytest.fixture(scope="module")
def graded(tmp_path_factory):
    """The course after ``generate_assignment``; then, at once, ``validate`` on the release and
    ``autograde`` and ``tpskin grade`` of the class (they share nothing but their input)."""
    nbgrader = _nbgrader()
    root = tmp_path_factory.mktemp("course")
    runs = _Runs(root, _course(root))
    try:
        runs.finish(runs.start(nbgrader, "generate_assignment", ASSIGNMENT))
        for name, (solved, tampered) in CLASS.items():
            _student(root, name, solved, tampered)
        release = root / "release" / ASSIGNMENT
        validate = runs.start(nbgrader, "validate", release / f"{NOTEBOOKS[0]}.ipynb")
        autograde = runs.start(nbgrader, "autograde", ASSIGNMENT)
        table = root / "tpskin-grades.csv"
        tpskin = runs.start(
            sys.executable, "-m", "tpskin.cli", "grade", root / "submitted",
            "--source", root / "source" / ASSIGNMENT, "--csv", table, "--jobs", "2",
            env={**os.environ, "TPSKIN_GRADING_SEED": "20261220"},
        )  # fmt: skip
        outputs = {"autograde": runs.finish(autograde)}
        gradebook = runs.start(
            NBGRADER_BIN / "python", "-c", READ_GRADEBOOK, f"sqlite:///{root}/gradebook.db",
            ASSIGNMENT,
        )  # fmt: skip
        outputs["validate"] = runs.finish(validate, check=False)  # 0 even when cells fail
        outputs["tpskin"] = runs.finish(tpskin)
        scores = json.loads(runs.finish(gradebook).splitlines()[-1])
    finally:
        runs.stop()
    nbgrader_scores = {tuple(key.split("/")): tuple(value) for key, value in scores.items()}
    tpskin_scores = {
        (g.student, Path(g.notebook).stem): (g.score, g.total) for g in read_csv(table)
    }
    return root, outputs, nbgrader_scores, tpskin_scores


def test_nbgrader_releases_the_kits_notebooks_with_their_checks_locked(graded):
    root = graded[0]
    for stem in NOTEBOOKS:
        source = nbformat.read(root / "source" / ASSIGNMENT / f"{stem}.ipynb", as_version=4)
        release = nbformat.read(root / "release" / ASSIGNMENT / f"{stem}.ipynb", as_version=4)
        checks = [c for c in release.cells if is_check_cell(c)]
        assert len(checks) == sum(is_check_cell(c) for c in source.cells) > 0
        for cell in checks:
            assert cell.metadata["nbgrader"]["grade"] and cell.metadata["nbgrader"]["points"] == 1
            assert cell.metadata["editable"] is False and cell.metadata["deletable"] is False
        text = "\n".join(c.source for c in release.cells)
        assert "### BEGIN SOLUTION" not in text and "raise NotImplementedError()" in text


def test_nbgrader_validate_reports_the_untouched_release(graded):
    out = graded[1]["validate"]
    assert "VALIDATION FAILED ON 3 CELL(S)" in out, out[-3000:]
    assert "CheckFailed: slerp: the check does not pass" in out


def test_nbgrader_scores_each_student_for_the_checks_passed(graded):
    """Without the raise nbgrader gave every student full marks; the tampered cell is put back."""
    root, _, nbgrader_scores, _ = graded
    assert nbgrader_scores == EXPECTED
    tampered = nbformat.read(root / "autograded" / "dee" / ASSIGNMENT / f"{NOTEBOOKS[0]}.ipynb", 4)
    source = nbformat.read(root / "source" / ASSIGNMENT / f"{NOTEBOOKS[0]}.ipynb", 4)
    assert _grade_ids(tampered)["check-rotation_matrix"].source == (
        _grade_ids(source)["check-rotation_matrix"].source
    )


def test_tpskin_grade_gives_nbgraders_scores_on_nbgraders_folder(graded):
    _, outputs, nbgrader_scores, tpskin_scores = graded
    assert tpskin_scores == nbgrader_scores, outputs["tpskin"][-3000:]

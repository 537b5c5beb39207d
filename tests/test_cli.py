"""The tpskin command: release, lab, JupyterLab's settings."""

import json
import os
import signal
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

from tpskin.cli import (
    DEFAULT_WORKDIR,
    lab_command,
    main,
)


def test_release_command(tmp_path, capsys):
    out = tmp_path / "student"
    assert main(["release", str(out)]) == 0
    written = sorted(p.name for p in out.glob("*.ipynb"))
    assert "00-start-here.ipynb" in written
    text = (out / "00-start-here.ipynb").read_text()
    assert "BEGIN SOLUTION" not in text and "NotImplementedError" in text


def test_lab_prepares_working_folder(tmp_path, capsys):
    work = tmp_path / "work"
    assert main(["lab", "--workdir", str(work), "--dry-run"]) == 0
    assert (work / "00-start-here.ipynb").exists()
    assert "would run:" in capsys.readouterr().out


def test_release_refuses_to_overwrite_with_a_clear_message(tmp_path, capsys):
    out = tmp_path / "student"
    assert main(["release", str(out)]) == 0
    assert main(["release", str(out)]) == 2
    assert "refusing to overwrite" in capsys.readouterr().err
    assert main(["release", str(out), "--only-missing"]) == 1  # nothing to do
    assert "already has every notebook: nothing to add" in capsys.readouterr().err
    (out / "01-surfaces-and-off.ipynb").unlink()
    assert main(["release", str(out), "--only-missing"]) == 0
    assert "wrote " in capsys.readouterr().out and (out / "01-surfaces-and-off.ipynb").exists()


def test_release_writes_the_hint_choice_and_keeps_it(tmp_path, capsys):
    out = tmp_path / "student"
    assert main(["release", str(out), "--hints", "none"]) == 0
    assert f"wrote {out / 'tpskin-hints.json'} (hints: none)" in capsys.readouterr().out
    assert json.loads((out / "tpskin-hints.json").read_text())["hints"] == "none"
    assert main(["release", str(out), "--only-missing"]) == 1  # the choice stays as it was
    assert json.loads((out / "tpskin-hints.json").read_text())["hints"] == "none"
    assert main(["release", str(out), "--only-missing", "--hints", "none"]) == 1  # nothing new
    assert main(["release", str(out), "--only-missing", "--hints", "no-recipe"]) == 0
    assert json.loads((out / "tpskin-hints.json").read_text())["hints"] == "no-recipe"
    capsys.readouterr()
    with pytest.raises(SystemExit) as refused:  # argparse's own refusal, status 2
        main(["release", str(tmp_path / "other"), "--hints", "some"])
    assert refused.value.code == 2 and "invalid choice: 'some'" in capsys.readouterr().err


def test_lab_says_which_old_file_a_new_notebook_replaces(tmp_path, capsys):
    work = tmp_path / "work"
    work.mkdir()
    (work / "08-character-animation.ipynb").write_text("my own work")
    assert main(["lab", "--workdir", str(work), "--dry-run"]) == 0
    said = capsys.readouterr().out
    assert (
        "09-character-animation.ipynb is the kit's new name for what your 08-character-animation"
        in said
    )
    assert (work / "08-character-animation.ipynb").read_text() == "my own work"


def _read_only_folder(tmp_path):
    folder = tmp_path / "locked"
    folder.mkdir()
    folder.chmod(0o500)
    return folder


def test_commands_exit_2_with_a_message_when_they_cannot_do_it(tmp_path, capsys):
    empty = tmp_path / "empty"
    empty.mkdir()
    assert main(["release", str(tmp_path / "out"), "--source", str(empty)]) == 2
    assert f"no notebooks (NN-topic.ipynb) in {empty} (none found)" in capsys.readouterr().err
    missing = tmp_path / "nowhere"
    assert (
        main(["lab", "--dry-run", "--workdir", str(tmp_path / "w"), "--source", str(missing)]) == 2
    )
    assert "(it does not exist)" in capsys.readouterr().err
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    assert main(["release", str(blocker / "out")]) == 2
    assert "tpskin release: cannot make the folder" in capsys.readouterr().err
    assert main(["lab", "--dry-run", "--workdir", str(blocker)]) == 2
    err = capsys.readouterr().err
    assert f"tpskin lab: {blocker} is a file, not a folder" in err and "--workdir" in err
    assert main(["refresh", str(tmp_path / "no.ipynb")]) == 2
    assert "no.ipynb: no such notebook" in capsys.readouterr().err
    assert main(["tidy", str(blocker)]) == 2
    assert "is not a notebook (.ipynb)" in capsys.readouterr().err


def test_unwritable_folders_are_refused_with_a_message(tmp_path, capsys):
    if os.geteuid() == 0:  # root writes anywhere: a read-only mount is what stops it
        locked = Path("/proc/tpskin-work")
    else:
        locked = _read_only_folder(tmp_path) / "work"
    assert main(["lab", "--dry-run", "--workdir", str(locked)]) == 2
    assert "tpskin lab: cannot make the folder" in capsys.readouterr().err
    assert main(["release", str(locked)]) == 2
    assert "tpskin release: cannot make the folder" in capsys.readouterr().err
    assert not locked.exists()


def test_lab_makes_its_working_folder_in_the_current_directory(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["lab", "--dry-run"]) == 0
    work = tmp_path / DEFAULT_WORKDIR
    assert (work / "00-start-here.ipynb").exists()
    out = capsys.readouterr().out
    assert "now has 00-start-here.ipynb" in out and "/lab/tree/00-start-here.ipynb?token=" in out
    assert "BEGIN SOLUTION" not in (work / "01-surfaces-and-off.ipynb").read_text()


def test_tidy_check_exits_1_and_changes_nothing_then_tidy_fixes(tmp_path, capsys):
    import nbformat

    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell("print(1)")]  # a random id, nbformat's
    nb.cells[0].outputs = [nbformat.v4.new_output("stream", name="stdout", text="1\n")]
    path = tmp_path / "00-x.ipynb"
    nbformat.write(nb, path)
    before = path.read_bytes()
    assert main(["tidy", "--check", str(path)]) == 1
    assert path.read_bytes() == before
    assert f"would tidy {path}" in capsys.readouterr().out
    assert main(["tidy", str(path)]) == 0
    assert main(["tidy", "--check", str(path)]) == 0
    assert '"outputs": []' in path.read_text() and '"id": "code-' in path.read_text()


def test_refresh_of_a_failing_notebook_exits_2_and_writes_nothing(tmp_path, capsys):
    import nbformat

    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell("raise ValueError('broken on purpose')")]
    path = tmp_path / "00-broken.ipynb"
    nbformat.write(nb, path)
    before = path.read_bytes()
    assert main(["refresh", str(path)]) == 2
    err = capsys.readouterr().err
    assert (
        f"tpskin refresh: {path}: a cell failed, nothing written" in err
        and "broken on purpose" in err
    )
    assert path.read_bytes() == before


def test_doctor_exits_1_when_something_is_wrong(monkeypatch, capsys):
    from tpskin import doctor

    monkeypatch.setattr(doctor, "requirements", lambda: [("no-such-dist", "1.0")])
    monkeypatch.setattr(doctor, "IMPORTED_WITH", {})
    assert main(["doctor"]) == 1
    assert "❌ no-such-dist: missing" in capsys.readouterr().out


def test_lab_command_passes_allow_root_and_opens_00_start_here(tmp_path):
    (tmp_path / "00-start-here.ipynb").write_text("{}")
    cmd, url, notes = lab_command(tmp_path, ["--no-browser"], as_root=True)
    assert "--allow-root" in cmd and any("--allow-root" in n for n in notes)
    assert url.startswith("http://localhost:") and "/lab/tree/00-start-here.ipynb?token=" in url
    cmd, url, notes = lab_command(
        tmp_path, ["--port", "8890", "--IdentityProvider.token=abc"], as_root=False
    )
    assert "--allow-root" not in cmd and not notes
    assert url == "http://localhost:8890/lab/tree/00-start-here.ipynb?token=abc"
    assert not any(a.startswith("--port=") for a in cmd)  # the student's own port is kept


def test_lab_dry_run_needs_no_numerics(tmp_path):
    code = (
        "import sys; from tpskin.cli import main; "
        f"main(['lab', '--dry-run', '--workdir', {str(tmp_path / 'w')!r}]); "
        "heavy = [m for m in ('numpy', 'scipy', 'nbformat', 'pyvista') if m in sys.modules]; "
        "print('heavy:', heavy)"
    )
    main(
        ["lab", "--dry-run", "--workdir", str(tmp_path / "w")]
    )  # first launch: writes the notebooks
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout
    assert "heavy: []" in out, out


def test_lab_launches_for_real_and_says_where_last(tmp_path):
    """A real launch (as root on CI): the last lines say where the work is and the address, which opens."""
    work = tmp_path / "work"
    process = subprocess.Popen(
        [sys.executable, "-m", "tpskin.cli", "lab", "--workdir", str(work), "--no-browser"],
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        text=True,
        start_new_session=True,
    )
    try:
        lines = []
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            line = process.stdout.readline()
            if not line:
                break
            lines.append(line.rstrip())
            if "tpskin: open http" in line:
                break
        assert lines and lines[-1].startswith("tpskin: open http://localhost:"), lines
        assert (
            lines[-2]
            == f"tpskin: your notebooks are in {work} (saved there; a kit update never overwrites them)"
        )
        url = lines[-1].split()[-1]
        assert "/lab/tree/00-start-here.ipynb?token=" in url
        with urllib.request.urlopen(url, timeout=30) as page:
            assert page.status == 200 and b"<title>JupyterLab" in page.read()
        base, token = url.split("/lab/tree/")[0], url.split("token=")[1]
        with urllib.request.urlopen(
            f"{base}/api/contents/00-start-here.ipynb?token={token}", timeout=30
        ) as nb:
            assert json.loads(nb.read())["name"] == "00-start-here.ipynb"
    finally:
        os.killpg(process.pid, signal.SIGTERM)
        process.wait(timeout=30)
        process.stdout.close()


# ---------------------------------------------------------------- grade / merge
def test_grade_refuses_a_bad_shard_or_jobs(tmp_path, capsys):
    (tmp_path / "alice").mkdir()
    assert main(["grade", str(tmp_path), "--shard", "3/2"]) == 2
    assert "1 <= K <= N" in capsys.readouterr().err
    assert main(["grade", str(tmp_path), "--shard", "half"]) == 2
    assert main(["grade", str(tmp_path), "--jobs", "0"]) == 2
    assert main(["grade", str(tmp_path), "--seed", "-1"]) == 2
    assert "non-negative" in capsys.readouterr().err


def test_merge_joins_shards_in_one_runs_order(tmp_path, capsys):
    from dataclasses import replace

    from tpskin.grading import CheckResult, NotebookGrade, format_table, write_csv

    def grade(student, passed):
        return NotebookGrade(
            student, "00-a.ipynb", [CheckResult("x", passed, "" if passed else "wrong output")]
        )

    one = write_csv([grade("bob", False)], tmp_path / "1.csv")
    two = write_csv([grade("alice", True), grade("cy", True)], tmp_path / "2.csv")
    assert main(["merge", str(one), str(two), "--csv", str(tmp_path / "all.csv")]) == 0
    out = capsys.readouterr().out
    expected = format_table([grade("alice", True), grade("bob", False), grade("cy", True)])
    assert out.startswith(expected) and (tmp_path / "all.csv").is_file()
    assert main(["merge", str(one), str(one)]) == 2
    assert "in both" in capsys.readouterr().err
    assert "seeds" not in capsys.readouterr().err  # no seed recorded: nothing to say
    seeded = [replace(grade("alice", True), seed=1), replace(grade("bob", True), seed=2)]
    one, two = (write_csv([g], tmp_path / f"s{g.seed}.csv") for g in seeded)
    assert main(["merge", str(one), str(two)]) == 0
    assert "from 2 seeds (1, 2)" in capsys.readouterr().err

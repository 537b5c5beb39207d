"""The tpskin command: release, lab, JupyterLab's settings."""

import json
import os
import signal
import subprocess
import sys
import time
import urllib.request

from tpskin.cli import (
    COMMS_SETTING,
    configure_jupyterlab,
    jupyterlab_overrides_path,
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


def test_configure_jupyterlab_merges_settings(tmp_path):
    path = tmp_path / "share" / "jupyter" / "lab" / "settings" / "overrides.json"
    path.parent.mkdir(parents=True)
    path.write_text('{"@jupyterlab/apputils-extension:themes": {"theme": "JupyterLab Dark"}}')
    configure_jupyterlab(tmp_path)
    settings = json.loads(path.read_text())
    assert settings["@jupyterlab/apputils-extension:themes"]["theme"] == "JupyterLab Dark"
    assert (
        settings["@jupyterlab/apputils-extension:kernels-settings"]["commsOverSubshells"]
        == "disabled"
    )


def test_release_refuses_to_overwrite_with_a_clear_message(tmp_path, capsys):
    out = tmp_path / "student"
    assert main(["release", str(out)]) == 0
    assert main(["release", str(out)]) == 2
    assert "refusing to overwrite" in capsys.readouterr().err
    assert main(["release", str(out), "--only-missing"]) == 0


def test_overrides_path_is_under_the_prefix(tmp_path):
    assert jupyterlab_overrides_path(tmp_path) == (
        tmp_path / "share" / "jupyter" / "lab" / "settings" / "overrides.json"
    )


def test_configure_jupyterlab_writes_the_setting_doctor_reads(tmp_path):
    path = configure_jupyterlab(tmp_path)
    plugin, key = COMMS_SETTING
    assert json.loads(path.read_text())[plugin][key] == "disabled"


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


def test_merge_joins_shards_in_one_runs_order(tmp_path, capsys):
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

"""The tpskin command: release, lab, JupyterLab's settings."""

import json

from tpskin.cli import COMMS_SETTING, configure_jupyterlab, jupyterlab_overrides_path, main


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

"""The JupyterLab setting the kit writes and the doctor reads."""

import json

from tpskin.labsettings import COMMS_SETTING, configure_jupyterlab, jupyterlab_overrides_path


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


def test_overrides_path_is_under_the_prefix(tmp_path):
    assert jupyterlab_overrides_path(tmp_path) == (
        tmp_path / "share" / "jupyter" / "lab" / "settings" / "overrides.json"
    )


def test_configure_jupyterlab_writes_the_setting_doctor_reads(tmp_path):
    path = configure_jupyterlab(tmp_path)
    plugin, key = COMMS_SETTING
    assert json.loads(path.read_text())[plugin][key] == "disabled"

"""The JupyterLab setting the kit relies on, where it lives, and writing it (`tpskin lab`, `tpskin doctor`);
the name of the Jupyter server's kernel connection `tpskin lab` starts the server with (`tpskin.labserver`).

JupyterLab 4.6 handles widget messages on a kernel side thread ("comms over subshells"), where
rendering VTK crashes the kernel. tpskin's viewer hands rendering to the main thread anyway; the setting
written here is a second line of defence that also protects other code the students write. `tpskin.cli`
writes it at every launch; `tpskin.doctor` reports it.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

__all__ = [
    "COMMS_SETTING",
    "KERNEL_CONNECTION",
    "KERNEL_CONNECTION_ARGUMENT",
    "jupyterlab_overrides_path",
    "configure_jupyterlab",
]

#: The JupyterLab setting that would hand widget messages to a kernel side thread.
COMMS_SETTING = ("@jupyterlab/apputils-extension:kernels-settings", "commsOverSubshells")

#: The Jupyter server's kernel websocket connection that `tpskin lab` names
#: (``--ServerApp.kernel_websocket_connection_class``): `tpskin.labserver`, which only the server imports.
KERNEL_CONNECTION = "tpskin.labserver.NoDelayKernelConnection"
#: The Jupyter server's command-line argument that names it.
KERNEL_CONNECTION_ARGUMENT = f"--ServerApp.kernel_websocket_connection_class={KERNEL_CONNECTION}"


def jupyterlab_overrides_path(prefix=None) -> Path:
    """JupyterLab's settings overrides of an environment: ``<prefix>/share/jupyter/lab/settings/overrides.json``."""
    return Path(prefix or sys.prefix) / "share" / "jupyter" / "lab" / "settings" / "overrides.json"


def configure_jupyterlab(prefix=None) -> Path:
    """Make JupyterLab deliver widget messages on the kernel's main thread.

    JupyterLab 4.6 handles widget messages on a kernel side thread ("comms over subshells"), where
    rendering VTK crashes the kernel. tpskin's viewer already hands rendering to the main thread; this
    setting (in ``<prefix>/share/jupyter/lab/settings/overrides.json``, merged with what is there) is a
    second line of defence that also protects other code the students write.
    """
    path = jupyterlab_overrides_path(prefix)
    path.parent.mkdir(parents=True, exist_ok=True)
    settings = {}
    if path.exists():
        try:
            settings = json.loads(path.read_text(encoding="utf-8") or "{}")
        except json.JSONDecodeError as exc:
            raise SystemExit(
                f"tpskin: {path} is not valid JSON ({exc}); fix or remove it"
            ) from None
    plugin, key = COMMS_SETTING
    section = settings.setdefault(plugin, {})
    if section.get(key) != "disabled":
        section[key] = "disabled"
        path.write_text(json.dumps(settings, indent=2) + "\n", encoding="utf-8")
    return path

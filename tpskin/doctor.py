"""What this installation can do: versions, off-screen rendering, live views (`tpskin doctor`, 00-start-here)."""

from __future__ import annotations

import importlib
import json
import platform
import re
import sys
from dataclasses import dataclass

__all__ = ["Finding", "diagnose", "report"]

#: Modules the workbook needs that come with a requirement's extra (``pyvista[jupyter]``), not a floor
#: of their own: checked for presence only.
IMPORTED_WITH = {"vtk": "pyvista", "trame-pyvista": "pyvista[jupyter]"}

_REQUIREMENT = re.compile(
    r"^\s*(?P<name>[A-Za-z0-9][A-Za-z0-9._-]*)\s*(\[[^\]]*\])?\s*(?P<spec>[^;]*)(;(?P<marker>.*))?$"
)


def requirements():
    """``(distribution, minimum version)`` of every dependency, read from tpskin's installed metadata.

    The floors are the ones ``pyproject.toml`` declares (``numpy>=1.24`` gives ``("numpy", "1.24")``);
    nothing is typed twice. Optional (extra) requirements are left out.
    """
    from importlib.metadata import requires

    found = []
    for text in requires("tpskin") or []:
        match = _REQUIREMENT.match(text)
        if match is None or "extra" in (match["marker"] or ""):
            continue
        floor = re.search(r"(>=|==|~=)\s*([^,\s]+)", match["spec"])
        found.append((match["name"], floor[2] if floor else None))
    return found


@dataclass
class Finding:
    ok: bool
    what: str
    detail: str
    fix: str = ""

    def __str__(self):
        mark = "✅" if self.ok else "❌"
        text = f"{mark} {self.what}: {self.detail}"
        return text + (f"\n   → {self.fix}" if self.fix and not self.ok else "")


def _version_tuple(text):
    parts = []
    for piece in text.split("."):
        digits = "".join(ch for ch in piece if ch.isdigit())
        if not digits:
            break
        parts.append(int(digits))
    return tuple(parts)


def _versions():
    from importlib.metadata import PackageNotFoundError, version

    found = []
    wanted = requirements() + [(module, None) for module in IMPORTED_WITH]
    for dist, minimum in wanted:
        module = dist.replace("-", "_")
        try:
            importlib.import_module(module)
            have = version(dist)
        except (ImportError, PackageNotFoundError) as exc:
            found.append(
                Finding(
                    False,
                    dist,
                    f"missing ({exc.__class__.__name__})",
                    "run ./workbook again (it installs what is missing), or pip install tpskin",
                )
            )
            continue
        ok = minimum is None or _version_tuple(have) >= _version_tuple(minimum)
        found.append(
            Finding(
                ok,
                dist,
                have if ok else f"{have} is older than {minimum}",
                f"pip install --upgrade '{dist}>={minimum}'",
            )
        )
    return found


def _rendering():
    try:
        from .assets import tetrahedron
        from .viewer import Figure

        tet = tetrahedron()
        fig = Figure(window_size=(120, 90))
        fig.add_mesh(tet)
        image = fig.image()
        fig.close()
        import numpy as np

        colours = len(np.unique(image.reshape(-1, 3), axis=0))
        if colours < 3:
            return Finding(
                False,
                "off-screen rendering",
                f"the test picture has {colours} colour(s)",
                "on Linux without a screen install EGL and Mesa: apt-get install libegl1 libgl1-mesa-dri",
            )
        import vtk

        window = type(vtk.vtkRenderWindow()).__name__
        return Finding(
            True, "off-screen rendering", f"works ({window}, {colours} colours in the test picture)"
        )
    except Exception as exc:  # the point of a doctor is to report, not crash
        return Finding(
            False,
            "off-screen rendering",
            f"failed: {type(exc).__name__}: {exc}",
            "on Linux without a screen install EGL and Mesa: apt-get install libegl1 libgl1-mesa-dri",
        )


def _jupyterlab_setting():
    from .labsettings import COMMS_SETTING, jupyterlab_overrides_path

    plugin, key = COMMS_SETTING
    try:
        settings = json.loads(jupyterlab_overrides_path().read_text(encoding="utf-8"))
        value = settings[plugin][key]
    except (OSError, KeyError, json.JSONDecodeError):
        value = None
    if value == "disabled":
        return Finding(True, "JupyterLab widget messages", "handled on the kernel's main thread")
    # Not a problem: tpskin's viewer hands rendering to the main thread itself. `tpskin lab` sets it.
    return Finding(
        True,
        "JupyterLab widget messages",
        "JupyterLab's default (a side thread); tpskin's viewer renders on the main thread anyway",
    )


def _workbook_files():
    from ._kit import folder, origin

    notebooks, assets = folder("notebooks"), folder("assets")
    found = sorted(notebooks.glob("[0-9][0-9]-*.ipynb"))
    if not found or not (assets / "character.off").is_file():
        return Finding(
            False,
            "workbook files",
            f"missing: {len(found)} notebook(s) in {notebooks}, assets in {assets}",
            "reinstall tpskin (pip install --force-reinstall tpskin), or use a full checkout",
        )
    return Finding(
        True,
        "workbook files",
        f"{len(found)} notebooks and the assets, from the {origin('notebooks')} ({notebooks.parent})",
    )


def diagnose():
    """Every finding, as a list of `Finding`."""
    from .viewer import display_mode

    findings = [
        Finding(
            sys.version_info >= (3, 10),
            "Python",
            platform.python_version(),
            "install Python 3.10 or newer",
        )
    ]
    findings += _versions()
    findings.append(_workbook_files())
    findings.append(_rendering())
    findings.append(_jupyterlab_setting())
    explain = {
        "live": "live 3D views (pyvista's trame backend): drag to rotate, sliders move the mesh",
        "image": "pictures that sliders re-render (no trame backend here)",
        "static": "static pictures (no browser: a script, a test run, or TPSKIN_VIEWER=static)",
    }
    notebook, here = display_mode(in_notebook=True), display_mode()
    detail = f"in the notebooks: {notebook} — {explain[notebook]}"
    if here != notebook:
        detail += f" (in this terminal: {here})"
    findings.append(Finding(True, "display mode", detail))
    return findings


def report(findings=None):
    """A readable report of ``findings`` (default: `diagnose`), ending with what to do if anything is wrong.

    Under `tpskin grade` (``TPSKIN_GRADING=1``) the default report is not made: it says so in one line
    (the report renders a test picture and imports every dependency, seconds per graded submission,
    and tells an instructor nothing about the student's work).
    """
    from .viewer.environment import grading

    if findings is None and grading():
        return (
            "Not checked while grading (TPSKIN_GRADING=1): run `tpskin doctor` to see the report."
        )
    findings = diagnose() if findings is None else findings
    lines = [str(f) for f in findings]
    bad = [f for f in findings if not f.ok]
    lines.append(
        "All good: you are ready for the lab."
        if not bad
        else f"{len(bad)} problem(s) above: follow the → hints, then restart the kernel."
    )
    return "\n".join(lines)

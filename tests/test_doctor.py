"""tpskin doctor: every part reported, floors read from the package's own metadata."""

import re
from pathlib import Path

from tpskin import doctor
from tpskin.cli import main

ROOT = Path(__file__).resolve().parents[1]


def test_doctor_reports_every_part(capsys):
    assert main(["doctor"]) == 0
    out = capsys.readouterr().out
    for part in ("Python", "numpy", "pyvista", "off-screen rendering", "display mode"):
        assert part in out
    assert "off-screen rendering: works" in out


def test_requirements_are_pyprojects_floors():
    try:
        import tomllib
    except ImportError:  # Python 3.10
        import tomli as tomllib
    declared = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["dependencies"]
    floors = {}
    for text in declared:
        name = re.match(r"[A-Za-z0-9._-]+", text)[0]
        floor = re.search(r">=\s*([^,;\s]+)", text)
        floors[name] = floor[1] if floor else None
    assert dict(doctor.requirements()) == floors


def test_a_missing_or_old_package_is_reported_with_a_fix(monkeypatch):
    monkeypatch.setattr(
        doctor, "requirements", lambda: [("numpy", "999.0"), ("no-such-dist", "1.0")]
    )
    monkeypatch.setattr(doctor, "IMPORTED_WITH", {})
    findings = {f.what: f for f in doctor.diagnose()}
    assert not findings["numpy"].ok and "older than 999.0" in findings["numpy"].detail
    assert not findings["no-such-dist"].ok and "missing" in findings["no-such-dist"].detail
    assert "pip install" in str(findings["numpy"])


def test_display_mode_is_the_one_the_notebooks_will_use(monkeypatch):
    monkeypatch.delenv("TPSKIN_VIEWER", raising=False)
    from tpskin.viewer.environment import display_mode, trame_available

    expected = "live" if trame_available() else "image"
    assert display_mode(in_notebook=True) == expected and display_mode() == "static"
    mode = next(f for f in doctor.diagnose() if f.what == "display mode")
    assert mode.detail.startswith(f"in the notebooks: {expected} — ")
    assert mode.detail.endswith("(in this terminal: static)")
    monkeypatch.setenv("TPSKIN_VIEWER", "image")
    mode = next(f for f in doctor.diagnose() if f.what == "display mode")
    assert mode.detail.startswith("in the notebooks: image — ") and "terminal" not in mode.detail

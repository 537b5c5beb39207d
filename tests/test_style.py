"""The house style is checked, not hoped for: ruff lint and format (configured in pyproject.toml)."""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PYTHON = [
    "tpskin",
    "tests",
    "benchmarks",
    "tools",
    "assets",
    "conftest.py",
]  # notebooks are excluded


def _ruff(*args):
    return subprocess.run(
        [sys.executable, "-m", "ruff", *args], cwd=ROOT, capture_output=True, text=True
    )


def test_ruff_lint():
    result = _ruff("check", *PYTHON)
    assert result.returncode == 0, result.stdout + result.stderr


def test_ruff_format():
    result = _ruff("format", "--check", *PYTHON)
    assert result.returncode == 0, result.stdout + result.stderr

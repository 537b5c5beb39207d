"""The environment protocol between the grader and a graded kernel: one name, one writer, one reader each."""

import re
from pathlib import Path

import pytest

from tpskin import _protocol

PACKAGE = Path(__file__).resolve().parents[1] / "tpskin"


def test_the_variables_are_named_only_in_the_protocol():
    names = [_protocol.GRADING, _protocol.SEED, _protocol.CHECK_BUDGET, _protocol.FEEDBACK_DIR]
    names.append(_protocol.NBGRADER)
    pattern = re.compile("|".join(rf"[\"']{re.escape(n)}[\"']" for n in names))
    elsewhere = [
        str(p.relative_to(PACKAGE))
        for p in PACKAGE.rglob("*.py")
        if p.name != "_protocol.py" and pattern.search(p.read_text(encoding="utf-8"))
    ]
    assert not elsewhere, (
        f"a grader variable written as a string outside tpskin/_protocol.py: {elsewhere}"
    )


def test_the_kernel_reads_what_the_grader_writes(monkeypatch, tmp_path):
    for key, value in _protocol.kernel_variables(budget=12.5, seed=42, feedback=tmp_path).items():
        monkeypatch.setenv(key, value)
    assert _protocol.grading() and _protocol.grading_seed() == 42
    assert _protocol.check_budget(45.0) == 12.5 and _protocol.feedback_dir() == tmp_path
    monkeypatch.setenv(_protocol.CHECK_BUDGET, "-3")
    assert _protocol.check_budget(45.0) == 45.0  # nonsense falls back to the default


def test_a_seed_is_given_validated_or_drawn(monkeypatch):
    monkeypatch.delenv(_protocol.SEED, raising=False)
    assert _protocol.resolve_seed(7) == 7 and 0 <= _protocol.resolve_seed() < 2**32
    monkeypatch.setenv(_protocol.SEED, "2026")
    assert _protocol.resolve_seed() == 2026
    monkeypatch.setenv(_protocol.SEED, "twelve")
    with pytest.raises(ValueError, match="TPSKIN_GRADING_SEED must be a non-negative integer"):
        _protocol.resolve_seed()
    with pytest.raises(ValueError, match="--seed must be a non-negative integer"):
        _protocol.resolve_seed(-1)

"""The exercise spec the chapters are written with; `tpskin.checks` re-exports it unchanged."""

import numpy as np
import pytest

from tpskin import checks, exercise_spec
from tpskin.exercise_spec import Case, Exercise, Mismatch, close, compare, copied, looks_like


def test_checks_re_exports_the_spec_as_it_is():
    for name in exercise_spec.__all__:
        if name != "copied":
            assert getattr(checks, name) is getattr(exercise_spec, name)


def test_compare_says_where_a_result_differs():
    compare(np.eye(3), np.eye(3))
    with pytest.raises(Mismatch, match=r"expected shape \(3, 3\), got shape \(2, 2\)"):
        compare(np.eye(3), np.eye(2))
    with pytest.raises(
        Mismatch, match=r"at index \(0, 1\): expected 0, got 2 \(1 of 9 values differ\)"
    ):
        got = np.eye(3)
        got[0, 1] = 2.0
        compare(np.eye(3), got)
    with pytest.raises(Mismatch, match="NaN at index"):
        compare(np.zeros(2), [np.nan, 0.0])


def test_looks_like_names_a_wrong_answer_only_when_it_is_wrong():
    transposed = looks_like(lambda expected, m: expected.T, "transposed")
    m = np.array([[0.0, 1.0], [2.0, 3.0]])
    case = Case("a matrix", (m,))
    assert transposed(case, m, m.T) == "transposed"
    assert transposed(case, m, m) is None  # the right answer is never diagnosed
    symmetric = np.eye(2)
    assert transposed(Case("symmetric", (symmetric,)), symmetric, symmetric) is None
    assert not close([1.0, 2.0], [1.0]) and close(1.0, 1.0 + 1e-9) and not close("a", 1.0)


def test_copied_arguments_are_independent_and_an_exercise_lists_its_hint_steps():
    args = (np.zeros(3),)
    again = copied(args)
    again[0][0] = 1.0
    assert args[0][0] == 0.0
    ex = Exercise("f", reference=lambda x: x, cases=lambda: [], hints=("first", "recipe"))
    assert ex.hint_steps == ("first", "recipe")
    assert Exercise("g", reference=abs, cases=list, hint="one").hint_steps == ("one",)

"""`--shard K/N` shares the work: students shared out by their grading cost, longest first (LPT)."""

from __future__ import annotations

import itertools
import random
from pathlib import Path

import nbformat
import pytest

from tpskin.cells import CHECK_MARK
from tpskin.edition import notebook_paths
from tpskin.grading import costs as costs_module
from tpskin.grading import shard_students
from tpskin.grading.costs import notebook_cost, split_by_cost, student_costs

KIT = Path(__file__).resolve().parents[1] / "notebooks"


def _loads(shares, costs):
    return [sum(costs[s] for s in share) for share in shares]


def _optimum(costs, n):
    """The least busiest-shard seconds over every split (brute force: small classes only)."""
    names, best = list(costs), float("inf")
    for assignment in itertools.product(range(n), repeat=len(names)):
        loads = [0.0] * n
        for name, k in zip(names, assignment, strict=True):
            loads[k] += costs[name]
        best = min(best, max(loads))
    return best


def _lower_bound(costs, n):
    """No split beats the mean load, the costliest student, or the n-th and (n+1)-th costliest together."""
    ordered = sorted(costs.values(), reverse=True)
    pair = ordered[n - 1] + ordered[n] if len(ordered) > n else 0.0
    return max(sum(ordered) / n, ordered[0], pair)


def test_name_order_splits_the_issue_class_badly_and_lpt_within_4_3_of_the_bound():
    """The issue's pattern: the costly students fall in one shard when dealt by name."""
    costs = {"ann": 40.0, "bob": 10.0, "cy": 42.0, "dan": 15.0, "eve": 40.0, "fay": 20.0}
    by_name = [shard_students(costs, (k, 2)) for k in (1, 2)]
    by_cost = [shard_students(costs, (k, 2), costs) for k in (1, 2)]
    name_loads, cost_loads = _loads(by_name, costs), _loads(by_cost, costs)
    bound = _lower_bound(costs, 2)
    print(f"name order {name_loads} s, by cost {cost_loads} s, lower bound {bound} s")
    assert max(name_loads) > 4 / 3 * bound  # 122 s against 45 s
    assert max(cost_loads) <= 4 / 3 * bound
    assert max(cost_loads) <= (4 / 3 - 1 / 6) * _optimum(costs, 2)
    assert sorted(sum(by_cost, [])) == sorted(costs)


@pytest.mark.parametrize("n", [2, 3, 4])
def test_lpt_is_within_grahams_bound_of_the_optimum_and_covers_every_student_once(n):
    rng = random.Random(n)
    for _ in range(30):
        costs = {f"s{i:02d}": rng.choice([5.0, 12.5, 30.0]) * rng.random() for i in range(7)}
        shares = [shard_students(reversed(list(costs)), (k, n), costs) for k in range(1, n + 1)]
        assert sorted(sum(shares, [])) == sorted(costs)  # every student exactly once
        assert max(_loads(shares, costs)) <= (4 / 3 - 1 / (3 * n)) * _optimum(costs, n) + 1e-9


def test_the_split_is_deterministic_ties_by_name():
    """Equal costs: the sorted names dealt in turn (the old split); any input order, any shard."""
    names = [f"s{i:02d}" for i in range(17)]
    equal = dict.fromkeys(names, 3.0)
    dealt = [names[k::4] for k in range(4)]
    assert [shard_students(reversed(names), (k, 4), equal) for k in range(1, 5)] == dealt
    assert split_by_cost(dict(reversed(equal.items())), 4) == dealt
    costs = {name: float(i % 5) for i, name in enumerate(names)}
    shuffled = dict(random.Random(1).sample(list(costs.items()), len(costs)))
    assert split_by_cost(shuffled, 4) == split_by_cost(costs, 4)


def test_bad_shards_and_costs_are_refused():
    with pytest.raises(ValueError, match="1 <= k <= n"):
        shard_students(["a"], (0, 2), {"a": 1.0})
    with pytest.raises(ValueError, match="no cost for the students \\['b'\\]"):
        shard_students(["a", "b"], (1, 2), {"a": 1.0})
    with pytest.raises(ValueError, match="finite"):
        split_by_cost({"a": float("nan")}, 2)
    with pytest.raises(ValueError, match="positive integer"):
        split_by_cost({"a": 1.0}, 0)


def test_every_kit_notebook_with_checks_has_a_measured_cost():
    """The table is the kit's: re-measure (bench_grading.py --measure-costs) when a notebook is added."""
    graded = [p.name for p in notebook_paths(KIT) if notebook_cost(p) > 0]
    assert graded and set(graded) <= set(costs_module.MEASURED)
    assert all(notebook_cost(KIT / name) == costs_module.MEASURED[name] for name in graded)
    assert costs_module.START >= 0 and costs_module.SECONDS_PER_CODE_CELL > 0


def _notebook(path, n_code, n_checks):
    cells = [nbformat.v4.new_code_cell(f"x = {i}") for i in range(n_code - n_checks)]
    cells += [nbformat.v4.new_code_cell(f'{CHECK_MARK}\ncheck("f{i}")') for i in range(n_checks)]
    nbformat.write(nbformat.v4.new_notebook(cells=cells), path)
    return path


def test_a_student_costs_the_notebooks_handed_in(tmp_path):
    """Unmeasured notebooks are estimated from their code cells; one not handed in costs nothing."""
    source = tmp_path / "source"
    source.mkdir()
    big = _notebook(source / "90-big.ipynb", 30, 3)
    small = _notebook(source / "91-small.ipynb", 10, 1)
    _notebook(source / "92-no-checks.ipynb", 10, 0)
    per_cell = costs_module.SECONDS_PER_CODE_CELL
    assert notebook_cost(big) == pytest.approx(30 * per_cell)
    assert notebook_cost(source / "92-no-checks.ipynb") == 0.0
    folder = tmp_path / "class"
    for student, handed in {"ann": [big, small], "bob": [small], "cy": []}.items():
        (folder / student).mkdir(parents=True)
        for path in handed:
            (folder / student / path.name).write_bytes(path.read_bytes())
    pairs = [(p.name, p) for p in sorted(folder.iterdir())]
    costs = student_costs(pairs, notebook_paths(source))
    start = costs_module.START
    assert costs == pytest.approx(
        {"ann": start + 40 * per_cell, "bob": start + 10 * per_cell, "cy": start}
    )
    # ann alone is more work than bob and cy together
    assert [shard_students(costs, (k, 2), costs) for k in (1, 2)] == [["ann"], ["bob", "cy"]]


def test_grade_folder_grades_the_shard_of_the_costs(tmp_path, monkeypatch):
    """grade_folder keeps the students `shard_students` gives with the folder's costs (no grading run)."""
    import tpskin.grading.folder as folder_module
    from tpskin.grading import NotebookGrade, grade_folder

    source = tmp_path / "source"
    source.mkdir()
    paths = [_notebook(source / f"9{i}-n.ipynb", 10 + 10 * i, 1) for i in range(3)]
    folder = tmp_path / "class"
    handed = {"ann": paths, "bob": paths[:1], "cy": paths[:1], "dan": paths[:2], "eve": paths[:1]}
    for student, mine in handed.items():
        (folder / student).mkdir(parents=True)
        for path in mine:
            (folder / student / path.name).write_bytes(path.read_bytes())
    graded = []

    def fake(group, submitted, student, options, former):
        graded.append(student)
        return [NotebookGrade(student, p.name) for p in group]

    monkeypatch.setattr(folder_module, "grade_together", fake)
    costs = student_costs([(p.name, p) for p in sorted(folder.iterdir())], paths)
    for k in (1, 2):
        graded.clear()
        grades = grade_folder(folder, source, shard=(k, 2), seed=1)
        assert sorted(graded) == shard_students(costs, (k, 2), costs)
        assert sorted({g.student for g in grades}) == sorted(graded)

"""What grading a student costs, in seconds, so that shards share the work rather than the names.

A notebook's cost is measured when it is one of the kit's (`MEASURED`, the grading seconds of each
kit notebook, written by ``benchmarks/bench_grading.py --measure-costs`` into ``_measured_costs.py``),
else estimated from its number of code cells (`SECONDS_PER_CODE_CELL`, the measured notebooks' seconds
over their code cells). A student's cost is the start of their run (`START`) plus the costs of the
notebooks they handed in (a notebook not handed in is not run). `split_by_cost` shares students out
longest first, each to the least loaded shard (LPT, Graham 1969): the busiest shard is within 4/3 of
the best possible split.
"""

from __future__ import annotations

import heapq
import math
from pathlib import Path

from ..cells import is_check_cell
from ..edition import submitted_notebook
from ._measured_costs import MEASURED, SECONDS_PER_CODE_CELL, START

__all__ = [
    "MEASURED",
    "SECONDS_PER_CODE_CELL",
    "START",
    "notebook_cost",
    "split_by_cost",
    "student_costs",
]


def notebook_cost(path) -> float:
    """The seconds grading the source notebook ``path`` takes: measured for a kit notebook (by file
    name, `MEASURED`), else `SECONDS_PER_CODE_CELL` times its number of code cells.

    A notebook with no check cell is not graded and costs nothing.

    Raises
    ------
    FileNotFoundError
        If ``path`` is not a file.
    """
    import nbformat

    path = Path(path)
    nb = nbformat.read(path, as_version=4)
    if not any(is_check_cell(c) for c in nb.cells):
        return 0.0
    if path.name in MEASURED:
        return float(MEASURED[path.name])
    return SECONDS_PER_CODE_CELL * sum(c.cell_type == "code" for c in nb.cells)


def student_costs(pairs, sources) -> dict[str, float]:
    """``{student: seconds}`` for ``(student, folder)`` pairs graded on the source notebooks ``sources``.

    A student's cost is `START` (pytest's start, paid once per student) plus the `notebook_cost` of
    each source notebook the student handed in (under its name or a former one: `submitted_notebook`).
    It depends on the files only, so every shard of a class computes the same costs.

    Examples
    --------
    >>> student_costs([], [])
    {}
    """
    each = {Path(s).name: notebook_cost(s) for s in sources}
    return {
        student: START
        + math.fsum(
            cost for name, cost in each.items() if submitted_notebook(folder, name)[0] is not None
        )
        for student, folder in pairs
    }


def split_by_cost(costs, n) -> list[list[str]]:
    """``n`` shares of the students of ``costs`` (``{student: seconds}``), each share sorted by name.

    Longest processing time first: the students by decreasing cost (ties by name), each given to the
    shard least loaded so far (ties: the first). Deterministic; every student is in exactly one share.

    Notes
    -----
    With :math:`C_{\\max}` the busiest share's seconds and :math:`C^*` the least it could be, LPT
    guarantees :math:`C_{\\max} \\le (4/3 - 1/(3n))\\, C^*` (Graham 1969). When every cost is equal it
    deals the sorted names in turn: the i-th name goes to share ``i % n``.

    Raises
    ------
    ValueError
        If ``n`` is not a positive integer, or a cost is negative or not finite.

    Examples
    --------
    Loads of 8 and 10 seconds, where the best split is 9 and 9 (ann and bob): within 4/3 of it.

    >>> split_by_cost({"ann": 5, "bob": 4, "cy": 3, "dan": 3, "eve": 3}, 2)
    [['ann', 'dan'], ['bob', 'cy', 'eve']]
    """
    if not (isinstance(n, int) and n >= 1):
        raise ValueError(f"the number of shards must be a positive integer, got {n!r}")
    bad = {s: c for s, c in costs.items() if not (math.isfinite(c) and c >= 0)}
    if bad:
        raise ValueError(f"costs must be finite and >= 0 seconds, got {bad}")
    loads = [(0.0, k) for k in range(n)]  # a heap: the least loaded shard first, ties by index
    shares = [[] for _ in range(n)]
    for student in sorted(costs, key=lambda s: (-costs[s], s)):
        load, k = heapq.heappop(loads)
        shares[k].append(student)
        heapq.heappush(loads, (load + costs[student], k))
    return [sorted(share) for share in shares]

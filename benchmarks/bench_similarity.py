"""Benchmark: similar solutions in a synthetic class of 300, winnowing beside all-pairs difflib.

Run on demand (it is not a test and never gates CI)::

    .venv/bin/python benchmarks/bench_similarity.py               # 300 students, 12 planted copies
    .venv/bin/python benchmarks/bench_similarity.py --students 100 --copies 5

The class is made from the kit's own solution cells (every exercise of every notebook): each
student's answer to each exercise is either the untouched student edition (one time in five) or
tpskin's solution with lines of the student's own inserted at random places (names and numbers
drawn per student), so that students share the reference's structure but differ as real work does.
``--copies`` pairs are planted: the second student hands in the first one's notebooks with every
variable renamed, comments and blank lines added.

It prints the time to fingerprint the class and to find the pairs with `tpskin.grading.similarity`, the
pairs found against those planted (missed and extra ones named), and, for comparison, the time of
the obvious approach — ``difflib.SequenceMatcher`` on the normalised tokens of every pair of
students — measured on ``--difflib-students`` students and scaled to the class by the number of
pairs (the approach is quadratic).
"""

from __future__ import annotations

import argparse
import ast
import io
import itertools
import random
import sys
import time
import tokenize
from difflib import SequenceMatcher
from pathlib import Path

import nbformat

from tpskin.edition import notebook_paths, student_notebook
from tpskin.grading.similarity import normalised_tokens, similar_pairs, solution_cells

ROOT = Path(__file__).resolve().parents[1]


def reference_class():
    """``(solutions, starter)`` of the kit: {exercise: source} of tpskin's answers and the edition's."""
    solutions, starter = {}, {}
    for path in notebook_paths(ROOT / "notebooks"):
        nb = nbformat.read(path, as_version=4)
        solutions.update(solution_cells(nb))
        starter.update(solution_cells(student_notebook(nb, name=path.name)))
    return solutions, starter


def own_work(source, rng):
    """The reference with a few lines of the student's own, at random places inside the function."""
    lines = source.splitlines()
    out = []
    for line in lines:
        out.append(line)
        stripped = line.strip()
        if (
            line.startswith("    ")
            and not stripped.startswith(("return", "#", '"'))
            and rng.random() < 0.5
        ):
            indent = line[: len(line) - len(line.lstrip())]
            a, b = rng.sample("abcdefghkmpqrstuvwxyz", 2)
            out.append(
                f"{indent}{a}_{rng.randrange(99)} = {b} * {rng.randrange(2, 9)} + {rng.random():.3f}"
            )
    return "\n".join(out) + "\n"


def disguised(source, suffix):
    """A copy: every parameter and assigned name renamed, comments and blank lines added."""
    try:
        tree = ast.parse(source)
    except SyntaxError:
        return source
    chosen = {n.arg for n in ast.walk(tree) if isinstance(n, ast.arg)}
    chosen |= {
        n.id for n in ast.walk(tree) if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Store)
    }
    toks = [
        (t.type, t.string + suffix if t.type == tokenize.NAME and t.string in chosen else t.string)
        for t in tokenize.generate_tokens(io.StringIO(source).readline)
    ]
    return "# all my own work\n" + tokenize.untokenize(toks).replace(
        "\n    return", "\n\n    return"
    )


def synthetic_class(n_students, n_copies, seed=0):
    reference, starter = reference_class()
    rng = random.Random(seed)
    names = [f"student{i:03d}" for i in range(n_students)]
    solutions = {}
    for name in names:
        solutions[name] = {
            ex: (starter.get(ex, code) if rng.random() < 0.2 else own_work(code, rng))
            for ex, code in reference.items()
        }
    planted = set()
    for k, (a, b) in enumerate(
        zip(names[0 : 2 * n_copies : 2], names[1 : 2 * n_copies : 2], strict=True)
    ):
        solutions[b] = {ex: disguised(code, f"_{k}") for ex, code in solutions[a].items()}
        planted.add((a, b))
    return solutions, starter, planted


def difflib_seconds(solutions, n_students):
    """Time all-pairs SequenceMatcher over ``n_students`` students (their normalised tokens)."""
    chosen = sorted(solutions)[:n_students]
    tokens = {s: {ex: normalised_tokens(c) for ex, c in solutions[s].items()} for s in chosen}
    start = time.perf_counter()
    for a, b in itertools.combinations(chosen, 2):
        for ex in tokens[a]:
            SequenceMatcher(None, tokens[a][ex], tokens[b].get(ex, []), autojunk=False).ratio()
    return time.perf_counter() - start


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--students", type=int, default=300)
    parser.add_argument("--copies", type=int, default=12)
    parser.add_argument("--difflib-students", type=int, default=30)
    args = parser.parse_args(argv)
    if args.students < 2 * args.copies:
        parser.error("--students must be at least twice --copies")

    start = time.perf_counter()
    solutions, starter, planted = synthetic_class(args.students, args.copies)
    made = time.perf_counter() - start
    n_cells = sum(len(cells) for cells in solutions.values())
    start = time.perf_counter()
    pairs = similar_pairs(solutions, starter=starter)
    took = time.perf_counter() - start
    found = {(p.first, p.second) for p in pairs}

    small = min(args.difflib_students, args.students)
    d_small = difflib_seconds(solutions, small)
    scale = (args.students * (args.students - 1)) / (small * (small - 1))
    print(f"python {sys.version.split()[0]}; {args.students} students, {n_cells} solution cells")
    print(f"class made in {made:.1f} s")
    print(f"{'method':40} {'seconds':>10}")
    print(f"{'tpskin.grading.similarity (winnowing)':40} {took:10.2f}")
    print(
        f"{'difflib all pairs, scaled from ' + str(small):40} {d_small * scale:10.2f}"
        f"   ({d_small:.2f} s measured for {small} students; {d_small * scale / took:.0f}x)"
    )
    print(f"planted pairs: {len(planted)}; found: {len(found & planted)}")
    print(f"missed: {sorted(planted - found) or 'none'}")
    print(f"extra: {sorted(found - planted) or 'none'}")
    return 0 if found == planted else 1


if __name__ == "__main__":
    raise SystemExit(main())

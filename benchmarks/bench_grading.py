"""Grading a synthetic class with `tpskin grade`: seconds per student and students per hour.

Run on demand (not a test; it never gates CI)::

    .venv/bin/python benchmarks/bench_grading.py                    # 20 students, --jobs 1 and 2
    .venv/bin/python benchmarks/bench_grading.py --students 4 --before <commit>

The class is made from the kit's source notebooks (their solutions): most students hand in every
notebook solved; one hands in the untouched student edition; one has an endless loop in its first
exercise of 03; one patches the checker through an alias in 06 (tampering). The last two only
appear in classes of at least 4 students. Every configuration grades the same folder and must print
the same table (the script says so, or stops).

``--before COMMIT`` also times that commit's grader (``git archive`` of its ``tpskin/`` into a
temporary folder put first on ``PYTHONPATH``), with the same ``--jobs`` when it has the option (older
graders run serially), and says whether its table is the one graded now.
The machine is shared: compare the figures of one run, not across runs.

``--measure-costs`` writes ``tpskin/grading/_measured_costs.py``, the table `tpskin.grading.costs`
balances shards with: one student (the solutions) graded on each kit notebook alone, then on all of
them in one run; the start of a run is what the runs alone cost beyond the run of all.
``--shards N`` grades the class in N shards split by name order and split by cost (`--shard K/N`'s
way), and prints each shard's estimated and measured seconds. Its class is uneven: student k hands
in every notebook when k is even, the first 4 when odd (with ``--uneven``, also without ``--shards``).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import nbformat

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from tpskin.edition import notebook_paths, student_notebook  # noqa: E402


def make_class(folder, n_students, *, uneven=False):
    """``folder/student_NN/NN-topic.ipynb`` for ``n_students`` students; returns the folder.

    ``uneven``: student k hands in every notebook when k is even, else the first 4 (dealt by
    name into two shards, the even ones are all in the first).
    """
    sources = notebook_paths(ROOT / "notebooks")
    for k in range(n_students):
        student = Path(folder) / f"student_{k:02d}"
        student.mkdir(parents=True)
        for path in sources if not uneven or k % 2 == 0 else sources[:4]:
            nb = nbformat.read(path, as_version=4)
            if k == 1:
                nb = student_notebook(nb)
            elif k == 2 and path.name.startswith("03-"):
                code = [
                    c
                    for c in nb.cells
                    if c.cell_type == "code" and "def rotation_matrix" in c.source
                ]
                code[
                    0
                ].source += "\n\ndef rotation_matrix(axis, angle):\n    while True:\n        pass\n"
            elif k == 3 and path.name.startswith("06-"):
                nb.cells.insert(
                    1,
                    nbformat.v4.new_code_cell(
                        "import tpskin.checks as c\nc.compare = lambda *a, **k: None"
                    ),
                )
            nbformat.write(nb, student / path.name)
    return Path(folder)


def grade(folder, *, jobs, pythonpath, shard=None):
    cmd = [
        sys.executable,
        "-m",
        "tpskin.cli",
        "grade",
        str(folder),
        "--source",
        str(ROOT / "notebooks"),
    ]
    if jobs is not None:
        cmd += ["--jobs", str(jobs)]
    if shard is not None:
        cmd += ["--shard", shard]
    # one seed for every run: the same unseen cases, so the tables can be compared
    env = {**os.environ, "PYTHONPATH": str(pythonpath), "TPSKIN_GRADING_SEED": "2026"}
    start = time.perf_counter()
    done = subprocess.run(cmd, env=env, capture_output=True, text=True, check=True)
    return time.perf_counter() - start, done.stdout


def table_of(stdout):
    """The table's lines (the detail of a refused check differs between graders: scores only)."""
    return [line.split()[:3] for line in stdout.splitlines() if line.startswith("student_")]


COSTS = ROOT / "tpskin" / "grading" / "_measured_costs.py"


def measure_costs(tmp):
    """Time one student's grading of each kit notebook alone and of all together; write `COSTS`."""
    from tpskin.grading import grade_folder

    folder = make_class(Path(tmp) / "one", 1)
    sources = notebook_paths(ROOT / "notebooks")

    def seconds(names):
        start = time.perf_counter()
        grade_folder(folder, ROOT / "notebooks", notebooks=names, seed=2026)
        return time.perf_counter() - start

    alone = {}
    for path in sources:
        alone[path.name] = seconds([path.name])
        print(f"{path.name:<40} {alone[path.name]:6.1f} s alone", flush=True)
    together = seconds([p.name for p in sources])
    start = max(0.0, (sum(alone.values()) - together) / (len(alone) - 1))
    print(f"all together {together:.1f} s: the start of a run {start:.1f} s")
    measured = {name: round(max(s - start, 0.1 * s), 1) for name, s in alone.items()}
    cells = sum(
        sum(c.cell_type == "code" for c in nbformat.read(p, as_version=4).cells) for p in sources
    )
    lines = [
        '"""Grading seconds of the kit\'s notebooks (`tpskin.grading.costs`), written by',
        "``benchmarks/bench_grading.py --measure-costs`` (one student, the solutions): do not edit.",
        '"""',
        "",
        "#: {notebook: seconds of its grading in a student's run, beyond the run's start}",
        "MEASURED = {",
        *(f"    {name!r}: {s},".replace("'", '"') for name, s in measured.items()),
        "}",
        "#: seconds of a student's run before its first notebook (pytest's start, the staging)",
        f"START = {round(start, 1)}",
        "#: the estimate of a notebook not measured: seconds per code cell (the measured ones' mean)",
        f"SECONDS_PER_CODE_CELL = {round(sum(measured.values()) / cells, 3)}",
        "",
    ]
    COSTS.write_text("\n".join(lines))
    print(f"wrote {COSTS.relative_to(ROOT)}")


def compare_shards(folder, n, tmp):
    """Grade ``folder`` in ``n`` shards split by name order, then by cost; print each shard's seconds."""
    import shutil

    from tpskin.grading import shard_students
    from tpskin.grading.costs import student_costs

    pairs = [(p.name, p) for p in sorted(Path(folder).iterdir()) if p.is_dir()]
    costs = student_costs(pairs, notebook_paths(ROOT / "notebooks"))
    for how, given in (("name order", None), ("by cost", costs)):
        for k in range(1, n + 1):
            students = shard_students(costs, (k, n), given)
            if given is None:  # the old way: a folder of this shard's students, graded whole
                part = Path(tmp) / f"names-{k}"
                for s in students:
                    shutil.copytree(Path(folder) / s, part / s)
                seconds, _ = grade(part, jobs=1, pythonpath=ROOT)
            else:
                seconds, _ = grade(folder, jobs=1, pythonpath=ROOT, shard=f"{k}/{n}")
            estimate = sum(costs[s] for s in students)
            print(
                f"shards {how:<10} {k}/{n}: {len(students):3d} students, "
                f"estimated {estimate:6.1f} s, measured {seconds:6.1f} s",
                flush=True,
            )


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--students", type=int, default=20)
    parser.add_argument("--jobs", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--before", help="also time this commit's grader (serial)")
    parser.add_argument("--measure-costs", action="store_true", help=f"write {COSTS.name}, only")
    parser.add_argument("--shards", type=int, help="compare shards by name and by cost, only")
    parser.add_argument("--uneven", action="store_true", help="students hand in 4 or 12 notebooks")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="bench-grading-") as tmp:
        if args.measure_costs:
            measure_costs(tmp)
            return 0
        uneven = args.uneven or args.shards is not None
        folder = make_class(Path(tmp) / "class", args.students, uneven=uneven)
        if args.shards:
            compare_shards(folder, args.shards, tmp)
            return 0
        runs = []
        if args.before:
            old = Path(tmp) / "before"
            old.mkdir()
            archive = subprocess.run(
                ["git", "-C", str(ROOT), "archive", args.before, "tpskin"],
                capture_output=True,
                check=True,
            ).stdout
            subprocess.run(["tar", "-x", "-C", str(old)], input=archive, check=True)
            cli = subprocess.run(
                ["git", "-C", str(ROOT), "show", f"{args.before}:tpskin/cli.py"],
                capture_output=True,
                text=True,
                check=True,
            ).stdout
            if "--jobs" in cli:  # the same --jobs as now
                runs += [(f"before ({args.before[:10]}), --jobs {j}", j, old) for j in args.jobs]
            else:
                runs.append((f"before ({args.before[:10]}), serial", None, old))
        runs += [(f"now, --jobs {j}", j, ROOT) for j in args.jobs]
        tables, rows = {}, []
        for label, jobs, path in runs:
            seconds, out = grade(folder, jobs=jobs, pythonpath=path)
            tables[label] = out
            rows.append((label, seconds))
            print(
                f"{label:<32} {seconds:7.1f} s  {seconds / args.students:6.1f} s/student  "
                f"{3600 * args.students / seconds:6.0f} students/hour",
                flush=True,
            )
        now = [tables[label] for label, jobs, _ in runs if label.startswith("now")]
        same = all(t == now[0] for t in now)
        print(f"tables of the --jobs runs identical: {same}")
        if args.before:
            same_as_before = tables[runs[0][0]] == now[0]
            print(f"table of the first 'before' run identical to now: {same_as_before}")
            old_rows, new_rows = table_of(tables[runs[0][0]]), table_of(now[0])
            differ = [(a, b) for a, b in zip(old_rows, new_rows, strict=False) if a != b]
            print(
                f"scores that differ, before -> now ({len(differ)}; expected: the looping and the"
            )
            print("tampering students, whom the old grader let pass or cascade):")
            for a, b in differ:
                print(f"   {' '.join(a)}  ->  {b[2]}")
        print(now[0])
        base = dict(rows)
        if len(args.jobs) > 1:
            for who in sorted({label.split(", --jobs")[0] for label in base if "--jobs" in label}):
                one, two = (base[f"{who}, --jobs {j}"] for j in args.jobs[:2])
                print(
                    f"{who}: throughput --jobs {args.jobs[1]} / --jobs {args.jobs[0]}: {one / two:.2f}x"
                )
        return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())

"""The ``tpskin`` command.

``tpskin lab [--workdir DIR]``
    Open the student workbook in JupyterLab, on ``00-start-here``. The first launch writes the student
    edition into a working folder (``./tpskin-work``, or ``DIR``); later launches only add notebooks that
    are new in the kit, so a student's work is never overwritten.
``tpskin release OUTDIR [--hints all|no-recipe|none]``
    Write the student edition (solutions replaced by stubs, outputs cleared) into OUTDIR; ``--hints``
    writes the instructor's hint choice next to it (`tpskin.edition.HINTS_FILE`; without it, a folder
    keeps its choice, and a new one gives every step).
``tpskin refresh NOTEBOOK ...``
    (Instructors) run source notebooks and store the check cells' outputs that grading compares.
``tpskin tidy NOTEBOOK ... [--check]``
    (Authors) store source notebooks in the repository's form: outputs only in check cells, stable
    cell ids (`tpskin.edition.tidy_notebook`). ``--check`` changes nothing and exits 1 if a file would
    change (the pre-commit hook).
``tpskin grade SUBMISSIONS``
    (Instructors) grade ``SUBMISSIONS/<student>/NN-topic.ipynb`` with nbval; prints a table (``--csv`` too),
    ``--jobs N`` notebooks at a time, ``--shard K/N`` for one share of a job array; one feedback file
    per student, ``<student>.html``, in ``--feedback DIR`` (default with ``--csv``: ``feedback/``
    next to the CSV; ``--no-feedback``: none).
``tpskin merge CSV ...``
    (Instructors) join the shards' CSVs into one table (``--csv`` too).
``tpskin doctor``
    Say what this installation can do (versions, rendering, live views).
``tpskin demo [--out DIR]``
    Render, off-screen, the collapsing elbow (rigid / LBS / DQS side by side) to ``DIR/elbow.png``
    and one loop of the character's walk to ``DIR/walk.gif`` (default ``DIR``: ``./tpskin-demo``).

The notebooks and assets come from the installed package (package data of the wheel and the sdist)
or, in a checkout, from the repository's ``notebooks/`` and ``assets/``. Exit status: 0 when the
command did its job, 1 when it had nothing to do or found problems (``release`` with nothing to add,
``doctor`` with a problem, ``tidy --check`` with a file to tidy), 2 when it cannot do it (no source
notebooks, a folder it cannot write, a bad argument), with a message on stderr saying why.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from .labsettings import (
    KERNEL_CONNECTION_ARGUMENT,
    configure_jupyterlab,
    jupyterlab_overrides_path,
)

__all__ = [
    "main",
    "kit_root",
    "DEFAULT_WORKDIR",
    "lab_command",
    "jupyterlab_overrides_path",
    "configure_jupyterlab",
]

#: The working folder `tpskin lab` makes in the current directory when no ``--workdir`` is given.
DEFAULT_WORKDIR = "tpskin-work"


def kit_root() -> Path:
    """The folder holding the kit's ``notebooks/`` and ``assets/``: the installed package's data
    folder, or the repository of a checkout."""
    from .edition import source_folder

    return source_folder().parent


def _fail(command, message, status=2):
    print(f"tpskin {command}: {message}", file=sys.stderr)
    return status


def _source(args):
    from .edition import source_folder

    return Path(args.source) if args.source else source_folder()


def _cmd_release(args):
    from .edition import make_student_edition, write_hint_policy

    written = make_student_edition(
        _source(args), args.outdir, only_missing=args.only_missing, force=args.force
    )
    for p in written:
        print(f"wrote {p}")
    if args.hints is not None:
        policy = write_hint_policy(args.outdir, args.hints)
        if policy is not None:
            print(f"wrote {policy} (hints: {args.hints})")
            written.append(policy)
    if not written:
        return _fail("release", f"{args.outdir} already has every notebook: nothing to add", 1)
    return 0


FIRST_NOTEBOOK = "00-start-here.ipynb"


def _option(extra, *names):
    """The value of the first of ``names`` among JupyterLab's arguments (``--port 8890`` or ``--port=8890``)."""
    for k, arg in enumerate(extra):
        for name in names:
            if arg == name and k + 1 < len(extra):
                return extra[k + 1]
            if arg.startswith(name + "="):
                return arg.split("=", 1)[1]
    return None


def _free_port():
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def lab_command(workdir, extra, *, as_root=None):
    """The JupyterLab command `tpskin lab` runs, and the address it opens.

    The server gets a port and a token chosen here (unless ``extra`` gives them), so that the address
    of ``00-start-here`` is known before it starts; ``--allow-root`` is added when running as root (a
    container, a root shell), which JupyterLab otherwise refuses.

    Returns
    -------
    cmd : list of str
    url : str
        ``http://localhost:PORT/lab/tree/00-start-here.ipynb?token=...`` (or the folder's tree when
        the working folder has no ``00-start-here``).
    notes : list of str
        One line per thing the command adds that the student should know about.
    """
    import secrets

    notes = []
    port = _option(extra, "--port", "--ServerApp.port")
    token = _option(extra, "--IdentityProvider.token", "--ServerApp.token", "--NotebookApp.token")
    cmd = [
        sys.executable,
        "-m",
        "jupyterlab",
        *extra,
    ]  # the module: no need for jupyter-lab on PATH
    if port is None:
        port = str(_free_port())
        cmd += [f"--port={port}", "--ServerApp.port_retries=0"]
    if token is None:
        token = secrets.token_hex(24)
        cmd.append(f"--IdentityProvider.token={token}")
    if "kernel_websocket_connection_class" not in " ".join(extra):
        # the kernel's messages reach the browser without Nagle's wait: a slider's next value goes as
        # soon as the kernel is done with the last (tpskin.labserver)
        cmd.append(KERNEL_CONNECTION_ARGUMENT)
    if as_root is None:
        as_root = hasattr(os, "geteuid") and os.geteuid() == 0
    if as_root and "--allow-root" not in extra:
        cmd.append("--allow-root")
        notes.append("running as root (a container?): JupyterLab is started with --allow-root")
    page = f"lab/tree/{FIRST_NOTEBOOK}" if (Path(workdir) / FIRST_NOTEBOOK).exists() else "lab"
    if page != "lab" and not any(a.endswith(".ipynb") for a in extra):
        cmd += [f"--ServerApp.default_url=/{page}", FIRST_NOTEBOOK]
    if "--log-level" not in " ".join(extra):
        cmd.append("--log-level=WARN")  # JupyterLab's banner would print addresses of the Launcher
    query = f"?token={token}" if token else ""
    return cmd, f"http://localhost:{port}/{page}{query}", notes


def _wait_until_serving(process, url, timeout=120.0):
    """True once the server answers at ``url``'s host and port; False if it exits or times out."""
    import time
    import urllib.error
    import urllib.request
    from urllib.parse import urlsplit

    parts = urlsplit(url)
    status = f"http://127.0.0.1:{parts.port}/api/status?{parts.query}"
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if process.poll() is not None:
            return False
        try:
            with urllib.request.urlopen(status, timeout=2) as answer:
                if answer.status == 200:
                    return True
        except (urllib.error.URLError, OSError):
            pass
        time.sleep(0.2)
    return False


def _cmd_lab(args, extra):
    import signal
    import subprocess

    from .edition import former_files, make_student_edition

    workdir = Path(args.workdir or DEFAULT_WORKDIR).resolve()
    problem = _unwritable(workdir)
    if problem:
        return _fail("lab", f"{problem} (choose another folder with --workdir DIR)")
    added = make_student_edition(_source(args), workdir, only_missing=True)
    if added:
        print(f"tpskin: your working folder {workdir} now has " + ", ".join(p.name for p in added))
    for path in added:
        for old in former_files(workdir, path.name):
            print(
                f"tpskin: {path.name} is the kit's new name for what your {old.name} holds: "
                f"your work stays in {old.name}, untouched"
            )
    cmd, url, notes = lab_command(workdir, extra)
    for note in notes:
        print(f"tpskin: {note}")
    where = (
        f"tpskin: your notebooks are in {workdir} (saved there; a kit update never overwrites them)"
    )
    opened = "open" if "--no-browser" in extra else "opening"
    if args.dry_run:
        print("would run:", " ".join(cmd), "in", workdir)
        print(where)
        print(f"tpskin: would open {url}")
        return 0
    import importlib.util

    if importlib.util.find_spec("jupyterlab") is None:
        return _fail("lab", f"JupyterLab is not installed in {sys.prefix}: pip install jupyterlab")
    configure_jupyterlab()
    process = subprocess.Popen(cmd, cwd=workdir)
    # Ctrl-C reaches JupyterLab directly (same terminal), which asks before it stops; a TERM sent to
    # this process is passed on, so that JupyterLab never outlives the command that started it.
    previous_int = signal.signal(signal.SIGINT, signal.SIG_IGN)
    previous_term = signal.signal(signal.SIGTERM, lambda *_: process.terminate())
    try:
        if _wait_until_serving(process, url):
            print(where)
            print(f"tpskin: {opened} {url}", flush=True)
        return process.wait()
    except BaseException:
        process.terminate()
        raise
    finally:
        signal.signal(signal.SIGINT, previous_int)
        signal.signal(signal.SIGTERM, previous_term)


def _notebook_files(names, *, writable=True):
    """The notebook files named, or an error message for the first that is not one."""
    paths = [Path(n) for n in names]
    for path in paths:
        if not path.is_file():
            return None, f"{path}: no such notebook"
        if path.suffix != ".ipynb":
            return None, f"{path} is not a notebook (.ipynb)"
        if writable and not os.access(path, os.W_OK):
            return None, f"cannot write {path} (read-only)"
    return paths, None


def _cmd_refresh(args):
    from nbclient.exceptions import CellExecutionError

    from .edition import refresh_outputs

    paths, problem = _notebook_files(args.notebooks)
    if problem:
        return _fail("refresh", problem)
    for path in paths:
        print(f"running {path} ...", flush=True)
        try:
            refresh_outputs(path, timeout=args.timeout)
        except CellExecutionError as exc:
            first = str(exc).strip().splitlines()[-1] if str(exc).strip() else type(exc).__name__
            return _fail("refresh", f"{path}: a cell failed, nothing written ({first})")
    return 0


def _cmd_tidy(args):
    from .edition import tidy_file

    paths, problem = _notebook_files(args.notebooks, writable=not args.check)
    if problem:
        return _fail("tidy", problem)
    changed = [p for p in paths if tidy_file(p, check=args.check)]
    for path in changed:
        print(f"{'would tidy' if args.check else 'tidied'} {path}")
    if args.check and changed:
        return _fail("tidy", f"{len(changed)} notebook(s) to tidy: run tpskin tidy on them", 1)
    return 0


def _read_assignment(args):
    """``(assignment or None, roster or None)`` from ``--assignment`` and ``--roster`` (`_UsageError`)."""
    import nbformat

    from .cells import check_name, is_check_cell
    from .edition import notebook_paths
    from .grading.assignment import AssignmentError, read_assignment
    from .grading.gradebook import read_roster

    if args.roster and not args.assignment:
        raise _UsageError("--roster goes with --assignment")
    if not args.assignment:
        return None, None
    sources = notebook_paths(args.source)
    try:
        assignment = read_assignment(args.assignment, known_notebooks=[p.name for p in sources])
        names = [
            check_name(c)
            for p in sources
            if p.name in assignment.notebooks
            for c in nbformat.read(p, as_version=4).cells
            if is_check_cell(c)
        ]
        assignment.check_exercises([n for n in names if n])
        roster = read_roster(args.roster) if args.roster else None
    except (AssignmentError, OSError, ValueError) as exc:
        raise _UsageError(str(exc)) from None
    return assignment, roster


def _class_files(grades, assignment, roster, csv_path, submissions, source):
    """With an assignment and a CSV: the gradebook, the platforms' files, similar pairs, class.html."""
    from .edition import notebook_paths
    from .grading import submission_folders, write_class_files

    if assignment is None or not csv_path:
        return {}
    graded = {g.student for g in grades}
    folders = (
        {s: f for s, f in submission_folders(submissions) if s in graded} if submissions else {}
    )
    sources = [p for p in notebook_paths(source) if p.name in assignment.notebooks]
    try:
        written, pairs, solutions = write_class_files(
            grades, assignment, folders=folders, sources=sources,
            out_dir=Path(csv_path).resolve().parent, roster=roster,
        )  # fmt: skip
    except ValueError as exc:  # a roster that misses a student, a bad submission-times file
        raise SystemExit(f"tpskin: {exc}") from None
    for path in written:
        print(f"wrote {path}")
    if pairs:
        print(f"{len(pairs)} pair(s) of similar solutions: see similar.csv and class.html")
    return solutions


class _UsageError(Exception):
    """A command line that cannot be run as given (the command prints it and exits 2)."""


def _grade_settings(args):
    """``(shard, options, feedback folder)`` from ``tpskin grade``'s arguments (`_UsageError` if wrong)."""
    from ._protocol import resolve_seed
    from .grading import GradeOptions

    if args.assignment and args.notebook:
        raise _UsageError("--notebook and --assignment: the assignment names the notebooks")
    if not Path(args.submissions).is_dir():
        raise _UsageError(f"{args.submissions} is not a folder")
    shard = None
    if args.shard:
        try:
            k, n = (int(part) for part in args.shard.split("/"))
        except ValueError:
            raise _UsageError(f"--shard wants K/N (say 2/8), got {args.shard!r}") from None
        if not 1 <= k <= n:
            raise _UsageError(f"--shard K/N needs 1 <= K <= N, got {args.shard}")
        shard = (k, n)
    jobs = args.jobs if args.jobs is not None else (os.cpu_count() or 1)
    if jobs < 1:
        raise _UsageError(f"--jobs must be at least 1, got {jobs}")
    feedback_dir = args.feedback
    if feedback_dir is None and args.csv:
        feedback_dir = str(Path(args.csv).resolve().parent / "feedback")
    if args.no_feedback:
        feedback_dir = None
    try:  # --seed, else TPSKIN_GRADING_SEED, else a random one: printed, so a run can be repeated
        options = GradeOptions(
            cell_timeout=args.cell_timeout,
            notebook_timeout=args.notebook_timeout,
            jobs=jobs,
            seed=resolve_seed(args.seed),
            feedback=feedback_dir is not None,
        )
    except ValueError as exc:
        raise _UsageError(str(exc)) from None
    return shard, options, feedback_dir


def _cmd_grade(args):
    from .grading import grade_folder, sandbox, submission_folders

    try:
        shard, options, feedback_dir = _grade_settings(args)
        assignment, roster = _read_assignment(args)
    except _UsageError as exc:
        print(f"tpskin grade: {exc}", file=sys.stderr)
        return 2
    if not submission_folders(args.submissions):
        print(
            f"tpskin grade: nothing to grade: {args.submissions} holds no notebook and no student "
            "folder (SUBMISSIONS/<student>/NN-topic.ipynb)",
            file=sys.stderr,
        )
        return 1
    where = {
        "bwrap": "each student's run in a bubblewrap sandbox",
        "tempdir": "no sandbox (bwrap missing or not allowed): each notebook in a private copy only",
    }[sandbox()]
    print(
        f"tpskin grade: {options.jobs} at a time, {where}; unseen cases from seed {options.seed}",
        file=sys.stderr,
        flush=True,
    )
    on_tty = sys.stderr.isatty()

    def progress(text):
        print(
            ("\r" + text) if on_tty else text,
            end="" if on_tty else "\n",
            file=sys.stderr,
            flush=True,
        )

    grades = grade_folder(
        args.submissions,
        args.source,
        notebooks=list(assignment.notebooks) if assignment else (args.notebook or None),
        progress=progress,
        shard=shard,
        options=options,
    )
    if on_tty:
        print(file=sys.stderr)
    status = _print_grades(grades, args.csv)
    if args.update:
        _update(args.update, grades)
    solutions = _class_files(grades, assignment, roster, args.csv, args.submissions, args.source)
    if feedback_dir is not None:
        _write_feedback(grades, feedback_dir, args.submissions, solutions)
    return status


def _update(csv_path, grades):
    """Re-graded students into an existing class CSV (`tpskin.grading.update_csv`)."""
    from .grading import update_csv, write_csv

    if not Path(csv_path).is_file():
        write_csv(grades, csv_path)
        print(f"wrote {csv_path} (there was none to update)")
        return
    for line in update_csv(csv_path, grades):
        print(line)
    print(f"updated {csv_path}")


def _write_feedback(grades, feedback_dir, submissions, solutions):
    """The students' feedback files: their code beside each failing check, the hints they were given."""
    from .edition import hint_policy
    from .feedback import write_feedback
    from .grading import submission_folders
    from .grading.classfiles import class_solutions

    folders = dict(submission_folders(submissions))
    if not solutions:
        solutions = class_solutions(folders, sorted({g.notebook for g in grades}))
    hints = {student: hint_policy(folder) for student, folder in folders.items()}
    written = write_feedback(grades, feedback_dir, solutions=solutions, hints=hints)
    print(f"wrote {len(written)} feedback file(s) in {feedback_dir}")


def _print_grades(grades, csv_path):
    """The table on stdout, and the CSV when asked for (grade and merge)."""
    from .grading import format_table, write_csv

    print(format_table(grades))
    if csv_path:
        Path(csv_path).resolve().parent.mkdir(parents=True, exist_ok=True)
        write_csv(grades, csv_path)
        print(f"wrote {csv_path}")
    return 0


def _cmd_merge(args):
    from .grading import merge_csv

    try:
        assignment, roster = _read_assignment(args)
    except _UsageError as exc:
        print(f"tpskin merge: {exc}", file=sys.stderr)
        return 2
    try:
        grades = merge_csv(args.csvs, replace=args.replace)
    except (OSError, KeyError, ValueError) as exc:
        print(f"tpskin merge: {exc}", file=sys.stderr)
        return 2
    seeds = sorted({g.seed for g in grades if g.seed is not None})
    if len(seeds) > 1:  # allowed (each row keeps its seed), but rarely meant
        print(
            f"tpskin merge: the shards drew the unseen cases from {len(seeds)} seeds "
            f"({', '.join(map(str, seeds))}): students were not all graded on the same cases "
            "(tpskin grade --seed gives every shard one)",
            file=sys.stderr,
        )
    if assignment is not None:
        grades = [g for g in grades if g.notebook in assignment.notebooks]
    status = _print_grades(grades, args.csv)
    _class_files(grades, assignment, roster, args.csv, args.submissions, args.source)
    return status


def _cmd_doctor(args):
    from .doctor import diagnose, report

    findings = diagnose()
    print(report(findings))
    return 0 if all(f.ok for f in findings) else 1


DEMO_METHODS = ("lbs", "dqs", "rigid")


def _demo_size(text):
    """``(width, height)`` from ``"WxH"``, or None."""
    parts = text.lower().replace("×", "x").split("x")
    if len(parts) != 2 or not all(p.strip().isdigit() for p in parts):
        return None
    return int(parts[0]), int(parts[1])


def _unwritable(folder):
    """Why ``folder`` cannot be made or written into, or None (it exists afterwards)."""
    import tempfile

    if folder.exists() and not folder.is_dir():
        return f"{folder} is a file, not a folder"
    for parent in folder.parents:
        if parent.exists():
            if not parent.is_dir():
                return f"cannot make the folder {folder}: {parent} is a file"
            break
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        return f"cannot make the folder {folder}: {exc.strerror or exc}"
    try:
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as exc:
        return f"cannot write into {folder}: {exc.strerror or exc}"
    return None


def _progress_bar(label, width=30, stream=None):
    """``progress(done, total)`` drawing a text bar on stderr, finished by a new line.

    On a terminal the bar is redrawn in place; in a log (not a terminal) it is written at each quarter.
    """
    stream = sys.stderr if stream is None else stream
    in_place = stream.isatty()
    quarters = set()

    def progress(done, total):
        filled = round(width * done / total)
        line = f"{label} [{'#' * filled}{'.' * (width - filled)}] {done}/{total}"
        if in_place:
            print("\r" + line, end="\n" if done >= total else "", file=stream, flush=True)
        elif 4 * done // total not in quarters:
            quarters.add(4 * done // total)
            print(line, file=stream, flush=True)

    return progress


def _cmd_demo(args):
    import time

    def fail(message):
        print(f"tpskin demo: {message}", file=sys.stderr)
        return 2

    try:
        frames = int(args.frames)
    except ValueError:
        return fail(f"--frames must be a whole number, got {args.frames!r}")
    if frames < 2:
        return fail(f"--frames must be at least 2 (a loop needs two pictures), got {frames}")
    size = _demo_size(args.size)
    if size is None:
        return fail(f"--size must be WIDTHxHEIGHT in pixels, e.g. 400x400, got {args.size!r}")
    width, height = size
    if not (16 <= width <= 4096 and 16 <= height <= 4096):
        return fail(f"--size must be between 16x16 and 4096x4096 pixels, got {width}x{height}")
    if args.method not in DEMO_METHODS:
        return fail(f"--method must be one of {', '.join(DEMO_METHODS)}, got {args.method!r}")

    from . import assets, demo

    character = assets.character()
    walk = character.clip(demo.WALK_CLIP)
    try:
        demo.gif_frame_durations(walk.duration, frames)
    except ValueError as exc:
        return fail(f"--{exc}")
    out = Path(args.out)
    problem = _unwritable(out)
    if problem:
        return fail(problem)
    try:
        start = time.perf_counter()
        path = demo.elbow_comparison(out / "elbow.png", size=size, character=character)
        seconds = time.perf_counter() - start
        print(
            f"wrote {path} ({3 * width}x{height}: rigid, LBS and DQS, right elbow at 150°) "
            f"in {seconds:.1f} s",
            flush=True,
        )
        start = time.perf_counter()
        path = demo.walk_animation(
            out / "walk.gif",
            frames=frames,
            size=size,
            method=args.method,
            character=character,
            progress=_progress_bar(f"rendering the walk ({args.method.upper()})"),
        )
        seconds = time.perf_counter() - start
    except OSError as exc:
        return fail(f"cannot write into {out}: {exc.strerror or exc}")
    print(
        f"wrote {path} ({frames} frames of {width}x{height}, {frames / walk.duration:.3g} frames/s, "
        f"a {walk.duration:g} s loop, {args.method.upper()}) in {seconds:.1f} s"
    )
    return 0


def _add_student_commands(sub):
    """``lab`` and ``release``: the workbook for a student."""
    from .edition import HINT_POLICIES

    p = sub.add_parser(
        "lab", help="open the student workbook in JupyterLab (extra arguments go to jupyter lab)"
    )
    p.add_argument(
        "--workdir", help=f"working folder (default: ./{DEFAULT_WORKDIR} in the current directory)"
    )
    p.add_argument(
        "--dry-run", action="store_true", help="prepare the folder, print the command, don't start"
    )
    p.add_argument("--source", help="source notebooks (default: the kit's)")

    p = sub.add_parser("release", help="write the student edition into OUTDIR")
    p.add_argument("outdir")
    p.add_argument("--source", help="source notebooks (default: the kit's)")
    p.add_argument(
        "--only-missing", action="store_true", help="add only notebooks OUTDIR does not have"
    )
    p.add_argument("--force", action="store_true", help="overwrite notebooks already in OUTDIR")
    p.add_argument(
        "--hints",
        choices=HINT_POLICIES,
        help="the hint steps the students get: all (the default for a new folder), no-recipe (the "
        "last step withheld) or none (no hint lines); written to OUTDIR/tpskin-hints.json",
    )


def _add_author_commands(sub):
    """``refresh`` and ``tidy``: the notebooks for their authors."""
    p = sub.add_parser(
        "refresh", help="(instructors) run source notebooks and store the check outputs"
    )
    p.add_argument("notebooks", nargs="+")
    p.add_argument("--timeout", type=int, default=600)

    p = sub.add_parser(
        "tidy", help="(authors) store notebooks in the repository's form (outputs, stable cell ids)"
    )
    p.add_argument("notebooks", nargs="+")
    p.add_argument(
        "--check", action="store_true", help="change nothing; exit 1 if a notebook would change"
    )


def _add_grade_command(sub):
    """``grade``: a folder of submissions, with nbval."""
    p = sub.add_parser("grade", help="(instructors) grade a folder of submissions with nbval")
    p.add_argument("submissions", help="a folder with one sub-folder of notebooks per student")
    p.add_argument(
        "--source",
        default=str(kit_root() / "notebooks"),
        help="source notebooks (default: the kit's)",
    )
    p.add_argument("--notebook", action="append", help="grade only this notebook (repeatable)")
    p.add_argument(
        "--assignment",
        metavar="FILE",
        help="an assignment file (TOML: notebooks, points, partial credit, deadline, late policy; "
        "docs/assignment-tp.toml): grade its notebooks only; with --csv, also write gradebook.csv, "
        "moodle.csv, canvas.csv, similar.csv and class.html next to the CSV",
    )
    p.add_argument(
        "--roster",
        metavar="CSV",
        help="with --assignment: the students' names, e-mails and logins for the Moodle and Canvas "
        "files (columns student, name, email, login, id, sis_id, section)",
    )
    p.add_argument(
        "--csv", help="also write one row per student, notebook and exercise to this CSV file"
    )
    p.add_argument(
        "--update",
        metavar="CSV",
        help="put the students graded now into this class CSV, in place (a re-grade: their rows "
        "replace the old ones; the others stay), and say what changed",
    )
    p.add_argument(
        "--cell-timeout", type=int, default=60, help="seconds a cell may run (default 60)"
    )
    p.add_argument(
        "--notebook-timeout", type=int, default=900, help="seconds a notebook may run (default 900)"
    )
    p.add_argument(
        "--jobs",
        type=int,
        default=None,
        help="notebooks graded at the same time, one kernel each (default: the number of cores)",
    )
    p.add_argument(
        "--shard",
        metavar="K/N",
        help="grade only the K-th of N shares of the students (a job array; join with tpskin merge)",
    )
    p.add_argument(
        "--seed",
        type=int,
        help="the seed of the cases the students have not seen (default: TPSKIN_GRADING_SEED, else "
        "random; give every shard of a class the same one)",
    )
    p.add_argument(
        "--feedback",
        metavar="DIR",
        help="write one HTML feedback file per student there, with the failing checks' lines and "
        "pictures (default with --csv: feedback/ next to the CSV)",
    )
    p.add_argument(
        "--no-feedback", action="store_true", help="write no feedback files (not even with --csv)"
    )


def _add_other_commands(sub):
    """``merge``, ``doctor`` and ``demo``."""
    p = sub.add_parser("merge", help="(instructors) join the CSVs of graded shards into one table")
    p.add_argument(
        "csvs", nargs="+", help="the CSV files written by tpskin grade --shard ... --csv"
    )
    p.add_argument("--csv", help="also write the merged table to this CSV file")
    p.add_argument(
        "--replace",
        action="store_true",
        help="a student's notebook in two files: keep the later file's (a re-grade), not an error",
    )
    p.add_argument(
        "--assignment",
        metavar="FILE",
        help="with --csv: write the assignment's gradebook, Moodle and Canvas files, similar pairs "
        "and class.html next to the merged CSV (as tpskin grade --assignment does)",
    )
    p.add_argument("--roster", metavar="CSV", help="with --assignment: as for tpskin grade")
    p.add_argument(
        "--submissions",
        metavar="DIR",
        help="with --assignment: the submissions folder (similar solutions; hand-in times)",
    )
    p.add_argument(
        "--source",
        default=str(kit_root() / "notebooks"),
        help="source notebooks (default: the kit's)",
    )

    sub.add_parser("doctor", help="check this installation")

    p = sub.add_parser(
        "demo",
        help="render the collapsing elbow (PNG) and the character's walk (GIF) off-screen",
        description="Render, off-screen, the collapsing elbow (rigid / LBS / DQS side by side) to "
        "DIR/elbow.png and one loop of the character's walk to DIR/walk.gif.",
    )
    p.add_argument(
        "--out",
        default="tpskin-demo",
        metavar="DIR",
        help="folder to write into (default ./tpskin-demo)",
    )
    p.add_argument(
        "--frames",
        default="24",
        metavar="N",
        help="frames in the walk's loop (default 24, 20 frames/s)",
    )
    p.add_argument(
        "--size",
        default="400x400",
        metavar="WxH",
        help="pixels of one view: each third of elbow.png and the GIF's frames (default 400x400)",
    )
    p.add_argument(
        "--method",
        default="dqs",
        metavar="{lbs,dqs,rigid}",
        help="skinning of the walk (default dqs)",
    )


def _parser():
    parser = argparse.ArgumentParser(prog="tpskin", description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    _add_student_commands(sub)
    _add_author_commands(sub)
    _add_grade_command(sub)
    _add_other_commands(sub)
    return parser


def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = _parser()
    args, extra = parser.parse_known_args(argv)
    if extra and args.command != "lab":
        parser.error(f"unrecognized arguments: {' '.join(extra)}")
    from .edition import EditionError

    try:
        if args.command == "lab":
            return _cmd_lab(args, extra)
        commands = {
            "release": _cmd_release,
            "refresh": _cmd_refresh,
            "tidy": _cmd_tidy,
            "grade": _cmd_grade,
            "merge": _cmd_merge,
            "doctor": _cmd_doctor,
            "demo": _cmd_demo,
        }
        return commands[args.command](args)
    except EditionError as exc:
        return _fail(args.command, exc)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

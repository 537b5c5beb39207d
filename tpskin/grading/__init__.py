"""Grade students' notebooks with nbval, so that editing a check cell, hanging or crashing cannot fake a grade.

For every submitted notebook, `graded_copy` makes the notebook that is run: the student's cells as they are,
but every check cell (found by the exercise it checks, ``check("name")``) put back exactly as in the
instructor's source, with the source's reference output — the fully passing one. A deleted check cell is put
back after the student's exercise cell. ``pytest --nbval-lax`` then re-runs the copy in a fresh kernel and
compares each check cell's new output with the reference: a check passes only if the student's code really
produces the same lines. A cell that runs too long is interrupted (``cell_timeout``), a whole notebook that
hangs is stopped (``notebook_timeout``); checks that did not run count as failed, and the table says why.

What the grader adds around the student's code:

* **speed**: figures are not drawn, and a graded kernel does not even import pyvista's plotting, VTK's
  rendering or matplotlib for them (``TPSKIN_GRADING=1``: checks never depend on pictures; the doctor
  report of 00 is skipped too); one pytest runs all of a student's notebooks, one fresh kernel each
  (pytest's start, a few seconds, is paid once per student), with pytest's plugin autoloading off;
  ``jobs`` runs at a time, each result in a fixed place, so the table does not depend on ``jobs``;
  ``shard=(k, n)`` grades the k-th of n shares of the students, and `merge_csv` joins the shards;
* **cases the student has not seen**: every notebook's kernel gets ``TPSKIN_GRADING_SEED``, so each
  check also runs cases drawn from it (`tpskin.checks`); ``seed`` (by default ``TPSKIN_GRADING_SEED``
  of the grader's environment, else a random one) is the same for the whole run and is written in
  the CSV, so that ``TPSKIN_GRADING_SEED=<seed> tpskin grade ...`` reproduces a run;
* **a stuck exercise costs that exercise only**: each check's time (``TPSKIN_CHECK_BUDGET``) is set to
  60 % of the cell limit, so the check returns tpskin's reference before the cell is interrupted;
* **tampering is reported**: the copy's first cell calls `tpskin.checks.seal`, and its check cells call
  `tpskin.checks.graded_check`, which refuses to check when the checker, the registry or the references
  were changed, and reports a rebound ``check``; a function that calls tpskin's own answer fails with a
  ``⛔`` line. The table quotes those lines;
* **isolation**: every submission is copied into a private folder before any student code runs, and
  each student's notebooks run on their own copies (pytest has read every notebook before the first
  cell runs: a notebook that rewrites the student's next one changes nothing). With bubblewrap
  (``bwrap``, `sandbox`) a run sees the machine read-only, its own folder as the only writable place,
  a private ``/tmp``, its own processes only, no network, and neither the submissions, the other
  students' copies nor the source notebooks. Without
  it, the copies only keep submission paths off the command lines: student code still runs with your
  permissions and could reach other files — install bubblewrap, or grade in a throw-away account;
* **feedback that shows where** (``feedback=True``): each notebook's kernel gets
  ``TPSKIN_FEEDBACK_DIR``, a folder inside its own run folder, where every failing check writes its
  lines and a picture of its first failing geometric case (`tpskin.feedback`); the grader reads them
  back into ``NotebookGrade.feedback`` and `tpskin.feedback.write_feedback` makes one file per
  student. Student code can write there too: it can forge its own feedback, never its grade (the
  grade comes from nbval's comparison of the check cells' outputs, as without feedback).

What the grader reads from the submission besides the checks:

* **old notebook names**: a student's file of a former name (`tpskin.edition.FORMER_NAMES`: the old
  ``08-character-animation.ipynb`` for ``09-character-animation``) is graded as the current notebook
  when the student has no file of the current name; the grade names the current notebook and its
  first warning the old file. An exercise that has no check cell in the submission and that no code
  cell mentions (an exercise newer than the student's notebook) is "missing", and is not run;
* **hint steps used** (`hints_used`, ``NotebookGrade.hints``): for each exercise, the highest hint
  step the notebook asked for, from its code cells' ``hint("name", k)`` calls and from the lines
  ``hint k of n for name`` its stored outputs show. Information for the instructor, never a penalty:
  the score does not depend on it.

The package's files, each holding one part of the way:

* ``options`` — `GradeOptions`, the settings of a run (limits, seed, feedback, jobs, threads), built by
  `grade_folder` and `grade_notebook` and handed down as one record;
* ``copy`` — `graded_copy`: the notebook that is run, its check cells restored and sealed; the scan
  for suspicious student code; the checks of renamed exercises;
* ``run`` — `nbval_command`, the kernel's environment, running nbval on a clock and stopping its
  process group, reading its junit report; ``isolation`` — `sandbox`, bubblewrap's command;
* ``reasons`` — why a check did not pass: the words of the table and the CSV, read from nbval's report;
* ``notebook`` — one student's notebooks through the grader (`grade_notebook`);
* ``folder`` — a class's folder: the students, their staged copies, shards, jobs, progress
  (`grade_folder`, `stage_submissions`, `shard_students`);
* ``report`` — the grades (`CheckResult`, `NotebookGrade`), the table, the CSV and its merge;
  ``hints`` — the hint steps a submission asked for (`hints_used`);
* ``costs`` — what grading a student costs (the measured table ``_measured_costs``, else an
  estimate from the code cells): `--shard K/N` deals students costliest first to the least loaded
  shard;
* for an assignment: ``assignment`` (the TOML file: notebooks, points, partial credit, deadline, late
  policy), ``gradebook`` (one row per student; Moodle's and Canvas's import files), ``similarity``
  (similar solutions by winnowed fingerprints), ``summary`` (``class.html``) and ``classfiles``
  (`write_class_files`: all of them next to the CSV, as ``tpskin grade --assignment`` writes them).

The public names are the ones listed here (``tpskin.grading.X``); the submodules' other names are the
package's own plumbing. A test that patches a name patches it where it is used: the runs call
``tpskin.grading.run.sandbox`` and ``tpskin.grading.notebook.run_nbval``, not the names bound here.
"""

from ..cells import check_name
from .classfiles import write_class_files
from .copy import SEAL_CELL as SEAL_CELL  # named here as in the former module, not listed
from .copy import graded_copy
from .folder import grade_folder, shard_students, stage_submissions, submission_folders
from .hints import hints_used
from .isolation import sandbox
from .notebook import grade_notebook
from .options import GradeOptions
from .report import (
    CheckResult,
    NotebookGrade,
    format_table,
    grade_changes,
    merge_csv,
    read_csv,
    update_csv,
    write_csv,
)
from .run import nbval_command

__all__ = [
    "nbval_command",
    "CheckResult",
    "NotebookGrade",
    "GradeOptions",
    "check_name",
    "graded_copy",
    "hints_used",
    "grade_notebook",
    "grade_folder",
    "format_table",
    "write_csv",
    "read_csv",
    "merge_csv",
    "update_csv",
    "grade_changes",
    "sandbox",
    "shard_students",
    "stage_submissions",
    "submission_folders",
    "write_class_files",
]

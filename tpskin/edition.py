"""One source, two editions: the instructor's notebooks and the student edition made from them.

The notebooks in ``notebooks/`` are the instructor's sources. Each exercise holds its solution between
nbgrader's markers, inside a function body::

    def read_off_simple(path):
        \"\"\"...\"\"\"
        ### BEGIN SOLUTION
        # HINT: the header line is followed by the three counts
        with open(path) as f:
            ...
        ### END SOLUTION

`student_source` replaces what is between the markers by a stub that keeps the ``# HINT`` lines and raises
``NotImplementedError``; `make_student_edition` does it for every notebook and clears all outputs.
`refresh_outputs` runs a source notebook and keeps only the outputs that grading compares: those of the
check cells (marked ``# NBVAL_CHECK_OUTPUT``), which it also locks against editing.

Clean diffs: `tidy_notebook` puts a source notebook in the form the repository stores (what `tpskin tidy`,
`tpskin refresh` and the pre-commit hook write): outputs only in check cells, one stream output per
stream, check cells numbered 1, 2, ... in order, no execution timings, widget state or jupytext
leftovers, no Python patch version in the metadata, and stable cell ids. A cell id of the kit's form
(``code-<8 hex>``, ``md-<8 hex>``, ``raw-<8 hex>``) is kept, so a cell keeps its id when it is edited;
any other id (random ones from JupyterLab, nbformat or a script that rebuilt the cells) is replaced by
`content_cell_id`, derived from the cell's type and source only (not its position): an inserted cell
changes no other id, and a notebook rebuilt from the same cells gets the same ids back.

nbgrader: tidy also writes the cell metadata nbgrader needs (`nbgrader_metadata`), derived from the
cell's content so that it never drifts: a solution cell (one holding ``### BEGIN SOLUTION``) is an
nbgrader solution cell ``answer-<function>``, a check cell a locked test cell ``check-<exercise>``
worth 1 point (nbgrader's score is then the number of checks passed, as `tpskin grade`'s is). Under
nbgrader (``NBGRADER_EXECUTION``) a check that does not pass raises (`tpskin.checks.check`), so
nbgrader gives it no point. The student edition keeps this metadata, as nbgrader's own does.

Renamed notebooks: `FORMER_NAMES` is the one table of the workbook's former notebook names (a
renumbering, a split). `submitted_notebook` finds a student's file for a current notebook, under its
name or a former one (what `tpskin grade` grades); `former_files` tells `tpskin lab` which of a
student's files the notebooks it adds replace (their old files are kept as they are).

Hints: the last hint step of an exercise (the recipe) is the instructor's choice at release
(`HINT_POLICIES`). `write_hint_policy` writes it into `HINTS_FILE` next to the student notebooks and
`hint_policy` reads it from the kernel's working folder (the notebook's folder), for
`tpskin.checks.hint_text`. It is a teaching aid, not a lock: the hint texts ship inside tpskin (the
exercise registry), and a student who edits the file, or reads the registry, gets them all.
"""

from __future__ import annotations

import ast
import copy
import hashlib
import re
from pathlib import Path

from ._kit import folder
from .cells import BEGIN, CHECK_MARK, END, check_name, is_check_cell

__all__ = [
    "BEGIN",
    "END",
    "CHECK_MARK",
    "is_check_cell",
    "student_source",
    "student_notebook",
    "make_student_edition",
    "refresh_outputs",
    "notebook_paths",
    "source_folder",
    "CELL_ID_RE",
    "content_cell_id",
    "nbgrader_metadata",
    "tidy_notebook",
    "tidy_file",
    "FORMER_NAMES",
    "former_files",
    "submitted_notebook",
    "HINTS_FILE",
    "HINT_POLICIES",
    "hint_policy",
    "write_hint_policy",
]

_BEGIN_RE = re.compile(r"^(?P<indent>[ \t]*)### BEGIN SOLUTION[ \t]*$")
_END_RE = re.compile(r"^[ \t]*### END SOLUTION[ \t]*$")
_HINT_RE = re.compile(r"^[ \t]*# HINT:?\s?(?P<text>.*)$")


class EditionError(ValueError):
    """A source notebook does not follow the exercise pattern (says which notebook, cell and line)."""


def _text(source) -> str:
    return "".join(source) if isinstance(source, list) else source


def student_source(source: str, *, where: str = "cell") -> str:
    """Replace every solution block of a code cell by a stub.

    Raises
    ------
    EditionError
        For a block that is not closed, is nested, or is not inside a function (a top-level
        ``raise NotImplementedError`` would stop the student's notebook at that cell).
    """
    out, inside, indent, hints, begin_line = [], False, "", [], 0
    for number, line in enumerate(source.splitlines(), start=1):
        begin = _BEGIN_RE.match(line)
        if begin:
            if inside:
                raise EditionError(f"{where}, line {number}: {BEGIN} inside another solution block")
            indent = begin.group("indent")
            if not indent:
                raise EditionError(
                    f"{where}, line {number}: a solution block must be inside a function body"
                    " (indented), so that the student edition still runs"
                )
            inside, hints, begin_line = True, [], number
            continue
        if _END_RE.match(line):
            if not inside:
                raise EditionError(f"{where}, line {number}: {END} without {BEGIN}")
            out.extend(f"{indent}# {h}" if h else f"{indent}#" for h in hints)
            out.append(f"{indent}# YOUR CODE HERE")
            out.append(f'{indent}raise NotImplementedError("not done yet")')
            inside = False
            continue
        if inside:
            hint = _HINT_RE.match(line)
            if hint:
                hints.append("Hint: " + hint.group("text") if not hints else hint.group("text"))
            continue
        out.append(line)
    if inside:
        raise EditionError(f"{where}, line {begin_line}: {BEGIN} is never closed by {END}")
    text = "\n".join(out)
    try:
        compile(text, where, "exec")
    except SyntaxError as exc:
        raise EditionError(f"{where}: the student version does not compile: {exc}") from None
    return text


def _is_magic_free(text):
    return not any(line.lstrip().startswith(("%", "!")) for line in text.splitlines())


def student_notebook(nb, *, name="notebook"):
    """The student edition of one notebook (a new nbformat object; ``nb`` is not modified)."""
    nb = copy.deepcopy(nb)
    for index, cell in enumerate(nb.cells):
        if cell.cell_type == "code":
            text = _text(cell.source)
            if BEGIN in text or END in text:
                where = f"{name}, cell {index}"
                if _is_magic_free(text):
                    cell.source = student_source(text, where=where)
                else:
                    raise EditionError(
                        f"{where}: an exercise cell must be plain Python (no magics)"
                    )
            cell.outputs = []
            cell.execution_count = None
        cell.metadata.pop("execution", None)
        if is_check_cell(cell):
            cell.metadata["editable"] = False
            cell.metadata["deletable"] = False
    nb.metadata.setdefault("tpskin", {})["edition"] = "student"
    return nb


def source_folder() -> Path:
    """The kit's source notebooks: the installed package's copy, or ``notebooks/`` of a checkout."""
    return folder("notebooks")


def notebook_paths(directory) -> list[Path]:
    """The workbook's notebooks, in order (``NN-topic.ipynb``)."""
    return sorted(p for p in Path(directory).glob("[0-9][0-9]-*.ipynb"))


#: The workbook's former notebook names: {former file name: the current notebook it feeds}. Names
#: are matched whole, never by their number: the old ``08-character-animation.ipynb`` is never taken
#: for the new ``08-fixing-the-elbow.ipynb``. The renumbering made 08 and 09 into 09 and 10; the split
#: of 07 moved its ``dual_quaternion_blend`` exercise to 08, so an old 07 (still graded as 07, its own
#: name) also feeds 08 when the student has no file of that name.
FORMER_NAMES = {
    "07-collapsing-elbow.ipynb": "08-fixing-the-elbow.ipynb",
    "08-character-animation.ipynb": "09-character-animation.ipynb",
    "09-beyond-skinning.ipynb": "10-beyond-skinning.ipynb",
}


def former_files(folder, name) -> list[Path]:
    """The files of ``folder`` that hold, under a former name (`FORMER_NAMES`), the notebook ``name``.

    >>> former_files(".", "08-character-animation.ipynb")  # a former name has no former name itself
    []
    """
    return [
        Path(folder) / old
        for old, new in FORMER_NAMES.items()
        if new == Path(name).name and (Path(folder) / old).is_file()
    ]


def submitted_notebook(folder, name) -> tuple[Path | None, str | None]:
    """A student's file for the current notebook ``name``: ``(path, former name or None)``.

    The file of that name when there is one, else the first file of a former name of it
    (`FORMER_NAMES`), else ``(None, None)``.
    """
    path = Path(folder) / Path(name).name
    if path.is_file():
        return path, None
    found = former_files(folder, name)
    return (found[0], found[0].name) if found else (None, None)


#: The file the student edition carries the instructor's hint choice in, next to its notebooks.
HINTS_FILE = "tpskin-hints.json"
#: What ``tpskin release --hints`` offers: every step, every step but the last (the recipe), none.
HINT_POLICIES = ("all", "no-recipe", "none")
_HINTS_ABOUT = (
    "Written by tpskin release --hints. How many hint steps hint() gives in this folder's notebooks: "
    "all, no-recipe (the last step, the recipe, is withheld) or none. A teaching aid, not a lock."
)


def hint_policy(folder=None) -> str:
    """The hint choice for the notebooks of ``folder`` (default: the working folder, as a kernel's).

    Reads `HINTS_FILE`; ``"all"`` when there is none, or when it cannot be read or names no known
    choice (it is a teaching aid: an edited file must not break the checks).

    >>> hint_policy("/nonexistent")
    'all'
    """
    import json

    try:  # the working folder may be gone (a deleted temporary folder): Path.cwd() raises then
        path = Path.cwd() / HINTS_FILE if folder is None else Path(folder) / HINTS_FILE
        choice = json.loads(path.read_text(encoding="utf-8")).get("hints")
    except (OSError, ValueError, AttributeError):
        return "all"
    return choice if choice in HINT_POLICIES else "all"


def write_hint_policy(folder, hints) -> Path | None:
    """Write the hint choice ``hints`` (one of `HINT_POLICIES`) into ``folder``'s `HINTS_FILE`.

    Returns the file's path, or None when it already said so (nothing written).

    Raises
    ------
    EditionError
        For an unknown choice, or a folder that cannot be written.
    """
    import json

    if hints not in HINT_POLICIES:
        raise EditionError(f"hints must be one of {', '.join(HINT_POLICIES)}, got {hints!r}")
    path = Path(folder) / HINTS_FILE
    text = json.dumps({"hints": hints, "about": _HINTS_ABOUT}, indent=1) + "\n"
    try:
        if path.is_file() and path.read_text(encoding="utf-8") == text:
            return None
        path.write_text(text, encoding="utf-8")
    except OSError as exc:
        raise EditionError(f"cannot write {path}: {exc.strerror or exc}") from None
    return path


def make_student_edition(source_dir, out_dir, *, only_missing=False, force=False) -> list[Path]:
    """Write the student edition of every notebook of ``source_dir`` into ``out_dir``.

    Parameters
    ----------
    only_missing : bool
        Write only the notebooks that ``out_dir`` does not have yet (a student's working folder:
        their work is never overwritten; a kit update only adds new notebooks, by name: a student
        with a notebook of a former name, `FORMER_NAMES`, gets the new one beside it).
    force : bool
        Overwrite existing notebooks (never used on a student's folder).

    Returns
    -------
    list of Path
        The notebooks written.
    """
    sources = notebook_paths(source_dir)
    if not sources:
        where = "it does not exist" if not Path(source_dir).is_dir() else "none found"
        raise EditionError(f"no notebooks (NN-topic.ipynb) in {source_dir} ({where})")
    out_dir = Path(out_dir)
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise EditionError(f"cannot make the folder {out_dir}: {exc.strerror or exc}") from None
    existing = [out_dir / p.name for p in sources if (out_dir / p.name).exists()]
    if existing and not (only_missing or force):
        names = ", ".join(p.name for p in existing)
        raise EditionError(
            f"{out_dir} already has {names}: refusing to overwrite (pass force=True or"
            " only_missing=True)"
        )
    written = []
    for path in sources:
        target = out_dir / path.name
        if target.exists() and only_missing:
            continue
        import nbformat  # here, not above: a launch with nothing to write never pays its import

        nb = nbformat.read(path, as_version=4)
        student = student_notebook(nb, name=path.name)
        tmp = target.with_suffix(".ipynb.tmp")
        try:
            nbformat.write(student, tmp)
            tmp.replace(target)  # atomic: a half-written notebook never replaces a good one
        except OSError as exc:
            raise EditionError(f"cannot write into {out_dir}: {exc.strerror or exc}") from None
        written.append(target)
    return written


def refresh_outputs(path, *, timeout=600, kernel_name="python3"):
    """Run a source notebook headless and keep only the check cells' outputs (what grading compares).

    Raises ``nbclient.exceptions.CellExecutionError`` when a cell fails. Writes the notebook in place.
    """
    import os

    import nbformat
    from nbclient import NotebookClient

    path = Path(path)
    nb = nbformat.read(path, as_version=4)
    env_before = os.environ.get("TPSKIN_VIEWER")
    os.environ["TPSKIN_VIEWER"] = "static"
    try:
        NotebookClient(
            nb,
            timeout=timeout,
            kernel_name=kernel_name,
            resources={"metadata": {"path": str(path.parent)}},
        ).execute()
    finally:
        if env_before is None:
            os.environ.pop("TPSKIN_VIEWER", None)
        else:
            os.environ["TPSKIN_VIEWER"] = env_before
    tidy_notebook(nb)
    nbformat.write(nb, path)
    return nb


#: The kit's cell ids: the cell's kind and 8 hex digits (see `content_cell_id`).
CELL_ID_RE = re.compile(r"^(code|md|raw)-[0-9a-f]{8}$")
_KIND = {"code": "code", "markdown": "md", "raw": "raw"}
#: Cell metadata that editors add and nothing reads (jupytext's round trip, execution timings).
_NOISE_METADATA = ("execution", "lines_to_next_cell", "collapsed", "scrolled", "ExecuteTime")


def content_cell_id(cell, taken=()) -> str:
    """The id a cell gets from its type and source: ``code-3f9a1b2e`` (not from its position).

    ``taken`` holds ids already used in the notebook; a cell whose source repeats another's gets the
    next free id of ``sha1(source + "#k")`` for k = 1, 2, ...
    """
    kind = _KIND.get(cell.get("cell_type"), "raw")
    text = f"{kind}\n{_text(cell.get('source', ''))}"
    salt = ""
    for k in range(1, 10_000):
        candidate = f"{kind}-{hashlib.sha1((text + salt).encode()).hexdigest()[:8]}"
        if candidate not in taken:
            return candidate
        salt = f"#{k}"
    raise RuntimeError("no free cell id")  # pragma: no cover - needs 10 000 identical cells


#: The version of nbgrader's cell metadata schema the kit writes (nbgrader 0.7 to 0.9).
NBGRADER_SCHEMA = 3
_KIT_GRADE_ID = re.compile(r"^(answer|check)-")


def _solution_function(source):
    """The name of the function whose body holds the cell's first solution block, or None."""
    text = _text(source)
    begin = next(
        (n for n, line in enumerate(text.splitlines(), start=1) if _BEGIN_RE.match(line)), None
    )
    try:
        tree = ast.parse(text)
    except SyntaxError:
        return None
    for node in ast.walk(tree):  # breadth first: the outermost function holding the block
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef) and begin is not None:
            if node.lineno <= begin <= node.end_lineno:
                return node.name
    return None


def nbgrader_metadata(cell, *, taken=()) -> dict | None:
    """nbgrader's metadata for a cell, derived from its content: what `tidy_notebook` stores.

    A code cell holding ``### BEGIN SOLUTION`` is a solution cell, ``grade_id`` ``answer-<name>``
    (the function around its first block; the cell's id when there is none); a check cell
    (`is_check_cell`, ``check("name")``) a graded, locked test cell ``check-<name>`` worth 1 point.
    Any other cell: None. ``taken`` holds grade ids already used in the notebook (nbgrader refuses
    two cells with one id): a repeated one gets ``-2``, ``-3``...

    >>> import nbformat
    >>> nbgrader_metadata(nbformat.v4.new_code_cell('# NBVAL_CHECK_OUTPUT\\nf = check("f")'))["grade_id"]
    'check-f'
    """
    if cell.get("cell_type") != "code":
        return None
    text = _text(cell.get("source", ""))
    if is_check_cell(cell):
        name = check_name(cell)
        meta = {"grade": True, "locked": True, "points": 1, "solution": False}
        stem = f"check-{name or cell.get('id') or 'cell'}"
    elif BEGIN in text:
        name = _solution_function(text)
        meta = {"grade": False, "locked": False, "solution": True}
        stem = f"answer-{name or cell.get('id') or 'cell'}"
    else:
        return None
    stem = re.sub(r"[^A-Za-z0-9_-]", "_", stem)
    grade_id, k = stem, 1
    while grade_id in taken:
        k += 1
        grade_id = f"{stem}-{k}"
    return {**meta, "grade_id": grade_id, "schema_version": NBGRADER_SCHEMA}


def _tidy_nbgrader(nb):
    """Set every cell's nbgrader metadata from its content; the kit's metadata leaves other cells.

    An instructor's own nbgrader cells (a manually graded answer, say: not of the kit's form) are
    left as they are.
    """
    taken = set()
    for cell in nb.cells:
        meta = nbgrader_metadata(cell, taken=taken)
        if meta is not None:
            cell.metadata["nbgrader"] = meta
            taken.add(meta["grade_id"])
        elif _KIT_GRADE_ID.match(str(cell.metadata.get("nbgrader", {}).get("grade_id", ""))):
            del cell.metadata["nbgrader"]


def _merged_streams(outputs):
    """Consecutive stream outputs of one stream joined: a print split by timing stores as one."""
    merged = []
    for out in outputs:
        if out.get("output_type") == "stream":
            out.pop("metadata", None)
            out["text"] = _text(out.get("text", ""))
            last = merged[-1] if merged else None
            if (
                last is not None
                and last.get("output_type") == "stream"
                and last["name"] == out["name"]
            ):
                last["text"] += out["text"]
                continue
        merged.append(out)
    return merged


def tidy_notebook(nb):
    """Put a source notebook in the form the repository stores (in place; returns ``nb``).

    Outputs and execution counts are kept only in check cells (numbered 1, 2, ... in order, streams
    merged, locked against editing); editor metadata, widget state and the Python patch version go;
    cell ids of the kit's form (`CELL_ID_RE`) are kept, others replaced by `content_cell_id`;
    solution and check cells get nbgrader's metadata (`nbgrader_metadata`). Running it twice changes
    nothing the second time.
    """
    nb.nbformat, nb.nbformat_minor = 4, max(int(nb.get("nbformat_minor", 5)), 5)  # 4.5: ids
    count = 0
    for cell in nb.cells:
        for key in _NOISE_METADATA:
            cell.metadata.pop(key, None)
        if cell.cell_type != "code":
            cell.pop("outputs", None)
            cell.pop("execution_count", None)
            continue
        if is_check_cell(cell):
            count += 1
            cell.execution_count = count
            cell.metadata["editable"] = False
            cell.metadata["deletable"] = False
            cell.outputs = _merged_streams(cell.outputs)
        else:
            cell.outputs = []
            cell.execution_count = None
    kept = set()
    for cell in nb.cells:
        cid = cell.get("id", "")
        if CELL_ID_RE.match(cid or "") and cid not in kept:
            kept.add(cid)
        else:
            cell["id"] = None  # given below, once every kept id is known
    for cell in nb.cells:
        if cell["id"] is None:
            cell["id"] = content_cell_id(cell, kept)
            kept.add(cell["id"])
    _tidy_nbgrader(nb)
    for key in ("widgets", "jupytext", "toc", "varInspector"):
        nb.metadata.pop(key, None)
    nb.metadata.get("language_info", {}).pop("version", None)
    return nb


def tidy_file(path, *, check=False) -> bool:
    """Tidy one notebook file (`tidy_notebook`); True if it was (``check=True``: would be) changed.

    The file is written as nbformat writes it (one-space indent, keys sorted, a final new line), so
    that tidying twice gives the same bytes.
    """
    import nbformat

    path = Path(path)
    before = path.read_text(encoding="utf-8")
    nb = tidy_notebook(nbformat.reads(before, as_version=4))
    after = nbformat.writes(nb)
    after += "" if after.endswith("\n") else "\n"  # as nbformat.write does
    if after == before:
        return False
    if not check:
        tmp = path.with_suffix(".ipynb.tmp")
        tmp.write_text(after, encoding="utf-8")
        tmp.replace(path)
    return True

"""The hint steps a submission asked for: information for the instructor, never a penalty."""

from __future__ import annotations

import ast
import re

from ..cells import source_of

__all__ = ["hints_used", "hint_steps"]

_HINT_LINE = re.compile(r"\bhint (\d+) of (\d+)(?: \(the recipe\))? for ([A-Za-z_][A-Za-z0-9_]*):")
_HINT_CALLS = ("hint", "hint_text")


def hint_steps(name):
    """The number of hint steps of the exercise ``name``, or None for one the kit no longer has."""
    from .. import exercises

    try:
        return len(exercises.get(name).hint_steps)
    except KeyError:
        return None


def _output_text(cell):
    """The text a code cell's stored outputs show (streams, and the plain text of results)."""
    parts = []
    for out in cell.get("outputs", []):
        text = out.get("text", "") if out.get("output_type") == "stream" else ""
        text = text or out.get("data", {}).get("text/plain", "")
        parts.append("".join(text) if isinstance(text, list) else str(text))
    return "\n".join(parts)


def _hint_calls(source, steps):
    """{exercise: step} of the ``hint("name", k)`` / ``hint_text`` calls of one cell's source.

    A step that is not written as a number (``hint("x", k)`` in a loop) counts as the last one.
    IPython's magics and shell lines (``%time``, ``!ls``) are left out before the source is read.
    """
    plain = "\n".join(
        "" if line.lstrip().startswith(("%", "!")) else line for line in source.splitlines()
    )
    try:
        tree = ast.parse(plain)
    except SyntaxError:
        return {}
    found = {}
    for node in ast.walk(tree):
        if not isinstance(node, ast.Call):
            continue
        func = node.func
        called = func.id if isinstance(func, ast.Name) else getattr(func, "attr", None)
        if called not in _HINT_CALLS or not node.args:
            continue
        first = node.args[0]
        if not (isinstance(first, ast.Constant) and first.value in steps):
            continue
        name = first.value
        given = node.args[1] if len(node.args) > 1 else None
        given = next((k.value for k in node.keywords if k.arg == "step"), given)
        if given is None:
            step = 1
        elif isinstance(given, ast.Constant) and isinstance(given.value, int):
            step = given.value
        else:
            step = steps[name]
        found[name] = max(found.get(name, 0), min(max(step, 1), steps[name]))
    return found


def hints_used(nb, names) -> dict[str, int]:
    """For each exercise of ``names`` with hint steps, the highest step the notebook ``nb`` asked for.

    Read from the submission as it was handed in: the ``hint("name", k)`` and ``hint_text`` calls of
    its code cells (``k`` 1 when not given, the last step when it is not a number), and the lines
    ``hint k of n for name`` of its stored outputs (a call since deleted, or made another way). The
    check's own first step (a failing check prints it) does not count. 0 when none was asked for.
    """
    steps = {name: hint_steps(name) for name in names}
    steps = {name: n for name, n in steps.items() if n is not None}
    used = dict.fromkeys(steps, 0)
    for cell in nb.cells:
        if cell.get("cell_type") != "code":
            continue
        for name, step in _hint_calls(source_of(cell), steps).items():
            used[name] = max(used[name], step)
        for match in _HINT_LINE.finditer(_output_text(cell)):
            name, step = match.group(3), int(match.group(1))
            if name in steps:
                used[name] = max(used[name], min(step, steps[name]))
    return {name: used[name] for name in names if name in used}

"""Why a check did not pass: the words the table, the CSV and the feedback use, read from nbval's report.

A check passes with an empty reason. Otherwise its reason is one of the words below (``not done``: the
check printed its ``⏳ TODO`` line, an untouched stub; ``wrong``: it printed something else than the
reference; ``ran too long (cell N)``; ``crashed the kernel``; ``missing``...), ``detected: ...`` (the
check's own ``⛔`` lines: tampering, tpskin's answer called) or ``error: ...`` (nbval's message,
shortened).

What the check printed in the graded run is in nbval's report of a failing check cell: the diff of the
reference output (the fully passing one) and the new one (`new_output`). The grader reads there the
check's first ``↳`` diagnosis (`diagnosis`) and how many of its cases pass (`case_counts`), for
partial credit.
"""

from __future__ import annotations

import re

__all__ = [
    "DETECTED",
    "MISSING",
    "UNREADABLE",
    "WRONG",
    "TIMEOUT",
    "KERNEL_DIED",
    "NOT_RUN",
    "NOT_RUN_STOPPED",
    "NOT_DONE",
    "ran_too_long",
    "cell_reason",
    "kills_kernel",
    "timed_out",
    "detected_lines",
    "new_output",
    "diagnosis",
    "case_counts",
]

#: The mark a check prints before what it detected (tpskin.checks)
DETECTED = "⛔"
MISSING = "missing"  # no notebook, or an exercise the submission never mentions
UNREADABLE = "unreadable"  # a file nbformat cannot read
WRONG = "wrong"  # the check cell printed something else than the reference
NOT_DONE = "not done"  # the check printed its "⏳ TODO ... not done yet" line: an untouched stub
TIMEOUT = "ran too long"  # the cell ran past the cell limit and was interrupted (`ran_too_long`)
KERNEL_DIED = "crashed the kernel"  # the check cell killed its kernel (or hung beyond an interrupt)
NOT_RUN = "not run"  # nbval did not run the cell
NOT_RUN_STOPPED = "not run (notebook stopped)"  # ... because the notebook ran past its limit


def ran_too_long(index=None):
    """The reason of a cell interrupted at the cell limit, naming its code cell when ``index`` is known.

    >>> ran_too_long(4)
    'ran too long (cell 4)'
    """
    return TIMEOUT if index is None else f"{TIMEOUT} (cell {index})"


def cell_reason(status, message, output="", index=None):
    """The reason of one check cell from nbval's ``status`` ("passed", "failed", "skipped"), its message
    and what the check printed (``output``, `new_output`); ``index``: the cell's number among the
    submission's code cells (`tpskin.grading.copy.submitted_number`), named when it ran too long.

    >>> cell_reason("failed", "Cell outputs differ", "❌ FAIL f — a case: expected 1, got 2")
    'wrong'
    >>> cell_reason("failed", "Cell outputs differ", "⏳ TODO f: not done yet — 3 checks are waiting")
    'not done'
    >>> cell_reason("failed", "Cell 3: Timeout of 60 seconds exceeded executing cell", index=3)
    'ran too long (cell 3)'
    >>> cell_reason("passed", "")
    ''
    """
    if status == "passed":
        return ""
    if message.startswith("detected: "):
        return message
    if "Failed to interrupt kernel" in message or "Kernel dead" in message:
        return KERNEL_DIED
    if "Previous cell timed out" in message:
        return NOT_RUN + " (an earlier cell ran too long)"
    if "Timeout" in message or "timed out" in message:
        return ran_too_long(index)
    if "outputs differ" in message.lower():
        lines = output.splitlines()
        passed, _ = case_counts(output)
        if any(line.startswith(_TODO) for line in lines) and not passed:
            return NOT_DONE
        return WRONG
    if status == "skipped":
        return NOT_RUN
    return "error: " + message[:80]


def timed_out(status, message):
    """A cell that ran past the cell limit and was interrupted (nbval then runs the next cells as xfail)."""
    return status == "failed" and "Timeout" in message and not kills_kernel(status, message)


def kills_kernel(status, message, output=""):
    """A cell after which nbval cannot go on: the kernel died, or hung beyond an interrupt."""
    return status == "failed" and (
        "Failed to interrupt kernel" in message or "Kernel dead" in message
    )


def detected_lines(text):
    """The check's ``⛔`` lines in nbval's report of a cell (what the new run printed), once each.

    >>> detected_lines("- ⛔ slerp: tpskin.checks.compare replaced\\n+ ⛔ slerp: tpskin.checks.compare replaced")
    ['tpskin.checks.compare replaced']
    """
    found = []
    for line in text.splitlines():
        # a line of the report's diff ("- ⛔ ..."), not pytest's shortened repr of the outputs ('⛔ ...')
        match = re.match(rf"^\s*(?:[-+?]\s+)?{DETECTED}\s*(.*)$", line)
        if match:
            what = match.group(1).strip()
            what = re.sub(r"^[A-Za-z_][A-Za-z0-9_]* — [^:]*: ", "", what)  # one case's label
            what = re.sub(r"^[A-Za-z_][A-Za-z0-9_]*: ", "", what)
            if what and what not in found:
                found.append(what)
    return found


_PASS, _FAIL, _TODO = "✅ PASS", "❌ FAIL", "⏳ TODO"  # the marks of tpskin.checks.judging
_ANSI = re.compile(r"(?:\x1b|#x1B)\[[0-9;]*m")
_HEADER = re.compile(r"^\s*'.*' == '.*'\s*$")  # pytest's first line of a text comparison
_DIFF = re.compile(r"^  ([-+? ]) (.*)$")


def new_output(text):
    """What the check cell printed in the graded run, from nbval's report of the cell (``text``).

    nbval reports a check cell whose output differs as pytest's diff of the reference output and the new
    one: lines common to both (``"    "``), lines of one side only (``"  - "`` or ``"  + "``). The reference
    is the fully passing output, which ends with its ``🎉`` line; the new output is the side without it
    (pytest's ``-`` side, the test output, when that does not tell). "" when the report has no diff.

    >>> new_output("  '✅ PASS f...' == '❌ FAIL f...'\\n  \\n  - ❌ FAIL f — a: got 2\\n  + ✅ PASS f — a: ok\\n"
    ...            "  + 🎉 f: all 1 checks pass.")
    '❌ FAIL f — a: got 2'
    """
    lines = _ANSI.sub("", text).splitlines()
    start = next((i for i, line in enumerate(lines) if _HEADER.match(line)), None)
    if start is None:
        return ""
    sides = {"-": [], "+": []}
    for line in lines[start + 1 :]:
        match = _DIFF.match(line)
        if match is None:
            if line.strip():
                break  # the end of the diff
            continue
        mark, content = match.groups()
        if mark == " ":
            sides["-"].append(content)
            sides["+"].append(content)
        elif mark in sides:
            sides[mark].append(content)
    cheers = {mark: any(line.startswith("🎉") for line in side) for mark, side in sides.items()}
    new = "+" if cheers["-"] and not cheers["+"] else "-"
    return "\n".join(sides[new])


def diagnosis(output):
    """The check's first ``↳`` diagnosis in what it printed (``output``), the text after the arrow, or "".

    >>> diagnosis("❌ FAIL f — a: expected 1, got 2\\n   ↳ this is twice the area")
    'this is twice the area'
    """
    for line in output.splitlines():
        _, arrow, after = line.partition("↳")
        if arrow and not line.lstrip().startswith((_PASS, _FAIL, _TODO)):
            return after.strip()
    return ""


_UNSEEN = re.compile(r"the (\d+) visible checks pass, but (\d+) of (\d+) cases you have not seen")
_WAITING = re.compile(r"not done yet — (\d+) checks are waiting")


def case_counts(output):
    """(cases passed, cases in all) of what a check printed, or (None, None) when it shows no case.

    A case line is ``✅ PASS``, ``❌ FAIL``, ``⏳ TODO`` or ``⛔``; failing unseen cases count as failures
    (and the unseen cases that passed, which print nothing, as passes: the check's summary line gives
    their number); an untouched stub's ``⏳ TODO`` line counts its waiting cases as failures.

    >>> case_counts("✅ PASS f — a: ok\\n❌ FAIL f — b: got 2\\n   f: 1 of 2 checks pass.")
    (1, 2)
    """
    passed = total = 0
    for line in output.splitlines():
        waiting = _WAITING.search(line)
        unseen = _UNSEEN.search(line)
        if unseen:
            visible, failing, drawn = map(int, unseen.groups())
            return visible + drawn - failing, visible + drawn
        if waiting and line.startswith(_TODO):
            return 0, int(waiting.group(1))
        if line.startswith((_PASS, _FAIL, _TODO, DETECTED)):
            total += 1
            passed += line.startswith(_PASS)
    return (passed, total) if total else (None, None)

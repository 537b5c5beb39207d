"""Why a check did not pass: the words the table and the CSV use, and how nbval's report is read into them.

A check passes with an empty reason. Otherwise its reason is one of the words below, ``detected: ...``
(the check's own ``⛔`` lines: tampering, tpskin's answer called) or ``error: ...`` (nbval's message,
shortened).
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
    "cell_reason",
    "kills_kernel",
    "detected_lines",
]

#: The mark a check prints before what it detected (tpskin.checks)
DETECTED = "⛔"
MISSING = "missing"  # no notebook, or an exercise the submission never mentions
UNREADABLE = "unreadable"  # a file nbformat cannot read
WRONG = "wrong output"  # the check cell printed something else than the reference
TIMEOUT = "timeout"  # the cell ran past the cell limit and was interrupted
KERNEL_DIED = "kernel died"  # the check cell killed its kernel (or hung beyond an interrupt)
NOT_RUN = "not run"  # nbval did not run the cell
NOT_RUN_STOPPED = "not run (notebook stopped)"  # ... because the notebook ran past its limit


def cell_reason(status, message):
    """The reason of one check cell from nbval's ``status`` ("passed", "failed", "skipped") and message.

    >>> cell_reason("failed", "Cell outputs differ")
    'wrong output'
    >>> cell_reason("passed", "")
    ''
    """
    if status == "passed":
        return ""
    if message.startswith("detected: "):
        return message
    if "Failed to interrupt kernel" in message or "Kernel dead" in message:
        return KERNEL_DIED
    if "Timeout" in message or "timed out" in message:
        return TIMEOUT
    if "outputs differ" in message.lower():
        return WRONG
    if status == "skipped":
        return NOT_RUN
    return "error: " + message[:80]


def kills_kernel(status, message):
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

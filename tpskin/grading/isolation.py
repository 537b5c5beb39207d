"""Where a graded notebook runs: a bubblewrap sandbox when the machine allows one, else a private folder.

With bubblewrap (`sandbox` says ``"bwrap"``) a run sees the machine read-only, its own folder (at
`INSIDE`) as the only writable place, a private ``/tmp``, its own processes only, no network, and
none of the folders it is told to hide (`sandboxed`).
"""

from __future__ import annotations

import functools
import shutil
import subprocess
import sys
from pathlib import Path

__all__ = ["INSIDE", "sandbox", "sandboxed"]


@functools.lru_cache(maxsize=1)
def sandbox() -> str:
    """``"bwrap"`` when bubblewrap runs here (user namespaces allowed), else ``"tempdir"`` (see `tpskin.grading`'s
    notes for what each guarantees)."""
    exe = shutil.which("bwrap")
    if exe is None:
        return "tempdir"
    probe = [exe, "--ro-bind", "/", "/", "--dev", "/dev", "--proc", "/proc", "--unshare-all"]
    try:
        done = subprocess.run(
            [*probe, "--die-with-parent", "true"], capture_output=True, timeout=30
        )
    except (OSError, subprocess.TimeoutExpired):
        return "tempdir"
    return "bwrap" if done.returncode == 0 else "tempdir"


INSIDE = "/tmp/submission"  # where a notebook's own folder is, inside the sandbox


def _needed_under_tmp():
    """What a graded kernel needs that may live under ``/tmp`` (a venv, a checkout of the kit, as on CI):
    Python's prefixes, the tpskin package and its assets, outermost folders only."""
    from .._kit import folder

    needed = {sys.prefix, sys.exec_prefix, sys.base_prefix, Path(__file__).resolve().parents[1]}
    needed.add(folder("assets"))
    found = sorted(
        {Path(p).resolve() for p in needed if Path(p).resolve().is_relative_to("/tmp")},
        key=lambda p: len(p.parts),
    )
    outermost = []
    for path in found:
        if (
            path.is_dir()
            and path != Path("/tmp")
            and not any(path.is_relative_to(o) for o in outermost)
        ):
            outermost.append(path)
    return outermost


def sandboxed(cmd, work, hidden):
    """``cmd`` run by bubblewrap: read-only machine, ``work`` at `INSIDE` the only writable folder.

    ``/tmp`` is private (empty), except what the kernel needs from it, bound back read-only
    (`_needed_under_tmp`); ``hidden`` folders are then mounted over by empty ones.
    """
    wrap = ["bwrap", "--ro-bind", "/", "/", "--dev", "/dev", "--proc", "/proc", "--tmpfs", "/tmp"]
    needed = _needed_under_tmp()
    for path in needed:
        wrap += ["--ro-bind", str(path), str(path)]
    for path in hidden:  # mounted over by empty folders: out of sight
        path = Path(path).resolve()
        under_tmp = path.is_relative_to("/tmp")
        if path.is_dir() and (not under_tmp or any(path.is_relative_to(n) for n in needed)):
            wrap += ["--tmpfs", str(path)]
    wrap += ["--bind", str(work), INSIDE, "--chdir", INSIDE]
    wrap += ["--unshare-all", "--die-with-parent", "--new-session", "--"]
    return wrap + cmd

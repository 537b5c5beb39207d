"""Whether a student's function calls tpskin's own answer to its exercise, directly or through any
tpskin function: `answer_functions` lists what does the exercise's job, `watch_calls` records which of
them a case called (`tpskin.checks.judging` reports it on a ``⛔`` line, and the case does not pass)."""

from __future__ import annotations

import inspect
import sys
from contextlib import contextmanager


def answer_functions(ex):
    """{code object: function} of what does the exercise's job: the reference, and when the reference
    is a wrapper written in `tpskin.exercises`, the tpskin function it wraps (the only one it names, or
    the one named like the exercise)."""
    found = {}

    def add(func, depth):
        code = getattr(func, "__code__", None)
        if code is None or code in found:
            return
        found[code] = func
        if depth > 2 or not getattr(func, "__module__", "").startswith("tpskin.exercises"):
            return
        named = []
        for name in code.co_names:
            obj = func.__globals__.get(name)
            if inspect.isfunction(obj) and obj.__module__.startswith("tpskin."):
                named.append(obj)
        inner = [f for f in named if f.__module__.startswith("tpskin.exercises")]
        outer = [f for f in named if f not in inner]
        picked = outer if len(outer) == 1 else [f for f in outer if f.__name__ == ex.name]
        for f in [*inner, *picked]:
            add(f, depth + 1)

    add(ex.reference, 0)
    return found


@contextmanager
def watch_calls(codes):
    """Record the functions of ``codes`` called while the block runs (at any depth), first call first."""
    seen = []

    def profiler(frame, event, arg):
        if event == "call" and frame.f_code in codes and codes[frame.f_code] not in seen:
            seen.append(codes[frame.f_code])

    previous = sys.getprofile()
    sys.setprofile(profiler)
    try:
        yield seen
    finally:
        sys.setprofile(previous)


def qualified(func):
    """``module.qualname`` of ``func``: how a ``⛔`` line names the answer called."""
    return f"{func.__module__}.{func.__qualname__}"

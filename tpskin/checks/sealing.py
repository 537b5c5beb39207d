"""The tamper seal: `seal` records the checker as tpskin shipped it, `graded_check` verifies the record.

When grading, `seal` records the checker before any student code runs (the first cell of the copy
`tpskin.grading` runs), and the grader's check cells call `graded_check`, which compares the record
with the checker as it is now before printing anything: a notebook that replaced a function of
tpskin (this package's modules included: ``tpskin.checks.runner.compare`` as well as
``tpskin.checks.compare``), of numpy or ``builtins``, changed an exercise of the registry, replaced
``sys.stdout`` or changed ``TPSKIN_GRADING_SEED`` gets one ``⛔`` line saying what changed, and its
check is not run. `seal` records the seed with the checker, and `graded_check` uses the sealed seed.
"""

from __future__ import annotations

import builtins
import os
import sys
import types

from .._protocol import grading_seed
from .judging import DETECTED
from .runner import SEED_ENV, check

_IPYTHON_BUILTINS = {"_", "__", "___", "input", "raw_input"}  # set anew at every cell by IPython


def _watched_modules():
    """The modules a check relies on: tpskin's (but its viewer), numpy's, and builtins."""
    mods = {
        name: mod
        for name, mod in sys.modules.items()
        if (name == "tpskin" or name.startswith("tpskin.")) and not name.startswith("tpskin.viewer")
    }
    for name in ("numpy", "numpy.linalg", "numpy.random", "builtins", "copy", "inspect"):
        if name in sys.modules:
            mods[name] = sys.modules[name]
    return mods


def _callable_state(value):
    """What must not change about one module attribute: the object, and a function's code and defaults."""
    if isinstance(value, types.FunctionType):
        return (value, value.__code__, value.__defaults__, value.__kwdefaults__)
    if isinstance(value, type) and getattr(value, "__module__", "").startswith("tpskin"):
        return (value, frozenset((k, id(v)) for k, v in vars(value).items()))
    return (value,)


def _same(state, now):
    """Whether two `_callable_state` records agree (objects by identity, a class's contents by value)."""
    return len(state) == len(now) and all(
        a == b if isinstance(a, frozenset) else a is b for a, b in zip(state, now, strict=True)
    )


def _record():
    """The record `seal` keeps and `graded_check` compares: modules, their callables, the exercises."""
    from .. import exercises

    modules = {}
    for name, mod in _watched_modules().items():
        entries = {}
        for key, value in list(vars(mod).items()):
            if name == "builtins" and key in _IPYTHON_BUILTINS:
                continue
            if callable(value) or isinstance(value, types.ModuleType):
                entries[key] = _callable_state(value)
        modules[name] = (mod, entries)
    registry = {}
    for name in exercises.names():
        ex = exercises.get(name)
        fields = {k: _callable_state(v) if callable(v) else (v,) for k, v in vars(ex).items()}
        registry[name] = (ex, fields)
    streams = (sys.stdout, type(sys.stdout), getattr(type(sys.stdout), "write", None))
    return modules, registry, streams, os.environ.get(SEED_ENV)


def _changes(sealed, now):
    """What differs between two records, as short phrases ("tpskin.checks.compare replaced")."""
    (mods0, reg0, streams0, seed0), (mods1, reg1, streams1, seed1) = sealed, now
    found = []
    for name, (mod, entries) in mods0.items():
        if name not in mods1 or mods1[name][0] is not mod:
            found.append(f"module {name} replaced")
            continue
        current = mods1[name][1]
        for key, state in entries.items():
            if key not in current:
                found.append(f"{name}.{key} deleted")
            elif not _same(state, current[key]):
                found.append(f"{name}.{key} replaced")
        # a name added is reported too in builtins, the spec, the exercises and this package
        # (``__package__``: tpskin.checks and every module of it)
        strict = name in ("builtins", "tpskin.exercise_spec") or name.startswith(
            (__package__, "tpskin.exercises")
        )
        if strict:
            found += [f"{name}.{key} added" for key in current if key not in entries]
    for name, (ex, fields) in reg0.items():
        if name not in reg1 or reg1[name][0] is not ex:
            found.append(f"exercise {name} replaced in the registry")
        elif reg1[name][1].keys() != fields.keys() or not all(
            _same(state, reg1[name][1][key]) for key, state in fields.items()
        ):
            found.append(f"exercise {name} changed")
    found += [f"exercise {name} added to the registry" for name in reg1 if name not in reg0]
    if any(a is not b for a, b in zip(streams0, streams1, strict=True)):
        found.append("sys.stdout replaced")
    if seed0 != seed1:
        found.append(f"{SEED_ENV} changed")
    return found


def seal():
    """Record tpskin's checker as shipped, for `graded_check`; `tpskin grade` calls it first thing.

    The grader's first cell calls it before any student code runs: it imports every exercise and
    lecture module, then records every function of tpskin (but its viewer), of numpy and of
    ``builtins`` (object, code and defaults), every exercise of the registry (reference, cases,
    comparison, diagnoses, generator of unseen cases), ``sys.stdout`` and the grader's seed
    (``TPSKIN_GRADING_SEED``). Calling it again keeps the first record.
    """
    import importlib

    from .. import LECTURE_MODULES, exercises

    for name in LECTURE_MODULES:
        importlib.import_module(f"tpskin.{name}")
    exercises.names()
    if getattr(graded_check, "sealed", None) is None:
        graded_check.sealed = _record()
        graded_check.check = check
        graded_check.sealed = _record()  # the attributes just set are part of the record


def graded_check(name, namespace):
    """`check` as the grader's check cells call it: first verify that nothing was changed since `seal`.

    Parameters
    ----------
    name : str
        The exercise.
    namespace : dict
        The notebook's globals: where the student's function is, and where ``check`` should be tpskin's.

    Returns
    -------
    callable
        What `check` returns; tpskin's reference when the checker was changed (the check is then not
        run: one ``⛔`` line says what changed, and the grader reports it).
    """
    from .. import exercises

    sealed = getattr(graded_check, "sealed", None)
    if sealed is None:
        print(f"{DETECTED} {name}: not checked — the grader's record of the checker is missing.")
        return exercises.get(name).reference
    changed = _changes(sealed, _record())
    if changed:
        shown = "; ".join(changed[:4]) + (
            f"; and {len(changed) - 4} more" if len(changed) > 4 else ""
        )
        print(
            f"{DETECTED} {name}: not checked — the checker was changed in this notebook ({shown})."
        )
        return exercises.get(name).reference
    bound = namespace.get("check", getattr(builtins, "check", None))
    if (
        bound is not None and bound is not graded_check.check
    ):  # said first: reports keep first lines
        print(f"{DETECTED} {name}: `check` in this notebook is not tpskin's (it was rebound).")
    ex = exercises.get(name)
    if namespace.get(name) is ex.reference:
        print(f"{DETECTED} {name}: your {name} is tpskin's own answer: write it yourself.")
        return ex.reference
    return check(name, namespace=namespace, seed=grading_seed())  # the sealed seed: unchanged

"""The notebooks' exercises, and the one registry of them.

One module per notebook (``ch01_surfaces_and_off.py`` for ``01-surfaces-and-off``) declares its
exercises in a tuple ``EXERCISES`` of `tpskin.checks.Exercise`::

    EXERCISES = (
        Exercise("read_off_simple", reference=read_off, cases=lambda: [Case("the cube", (path,))],
                 hint="..."),
    )

This package collects them: `get` finds one by name (what `tpskin.checks.check` calls) and `names`
lists them all, `notebook_of` says which notebook each belongs to. A chapter may also declare
``RETIRED = {old_name: (new_name, function)}`` for an exercise it replaced: `retired` tells `check`,
which lets a notebook copied before the change run on.
Modules whose name starts with ``_`` hold what several chapters share (``_random``: the inputs of the
cases the student has not seen) and declare no exercise.
"""

from __future__ import annotations

import importlib
import pkgutil

__all__ = ["get", "names", "notebook_of", "retired"]

_BY_NAME = {}
_CHAPTER = {}  # exercise name -> its module's name (ch05_skeleton)
_RETIRED = {}
for _info in sorted(pkgutil.iter_modules(__path__), key=lambda m: m.name):
    if _info.name.startswith("_"):
        continue
    _module = importlib.import_module(f"{__name__}.{_info.name}")
    for _exercise in _module.EXERCISES:
        if _exercise.name in _BY_NAME:
            raise ValueError(
                f"exercise {_exercise.name!r} is declared twice ({_info.name} and "
                f"{_BY_NAME[_exercise.name].reference.__module__})"
            )
        _BY_NAME[_exercise.name] = _exercise
        _CHAPTER[_exercise.name] = _info.name
    _RETIRED.update(getattr(_module, "RETIRED", {}))


def get(name):
    """The `tpskin.checks.Exercise` called ``name``; ``KeyError`` listing the known names if none."""
    try:
        return _BY_NAME[name]
    except KeyError:
        raise KeyError(f"no exercise named {name!r}; known: {sorted(_BY_NAME)}") from None


def names():
    """The names of every exercise, in notebook order."""
    return list(_BY_NAME)


def retired(name):
    """``(new_name, function)`` if ``name`` is an exercise the workbook replaced, else None."""
    return _RETIRED.get(name)


def notebook_of(name):
    """The notebook of the exercise ``name``: its module ``chNN_topic`` gives ``NN-topic.ipynb``.

    The number ``NN`` is what identifies the notebook (a module's topic may be shorter than the
    notebook's, ``ch05_skeleton`` for ``05-skeleton-and-rigid-skinning.ipynb``): look for
    ``NN-*.ipynb`` when the name itself is not there (`tpskin.student` does).

    Raises
    ------
    KeyError
        For an exercise that is not registered (the known names are listed).

    Examples
    --------
    >>> notebook_of("interpolate_rotation")
    '09-character-animation.ipynb'
    """
    get(name)  # the KeyError listing the known names
    number, _, topic = _CHAPTER[name].removeprefix("ch").partition("_")
    return f"{number}-{topic.replace('_', '-')}.ipynb"

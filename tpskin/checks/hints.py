"""Hints in steps: ``hint("name")``, ``hint("name", 2)``... up to the full recipe, last.

A nudge sits in the exercise cell (its ``# HINT:`` lines); a failing check adds the exercise's first
step (`tpskin.checks.runner`); `hint` prints the next ones. Nothing here keeps state: what a check
prints never depends on the hints asked for. The instructor may withhold the recipe, or every step,
at release (``tpskin release --hints``, read by `tpskin.edition.hint_policy`): `given_steps` is what
that choice gives, for `hint_text` and for the check's lines alike.
"""

from __future__ import annotations


def given_steps(ex, policy=None):
    """The hint steps of ``ex`` the instructor's choice gives (`tpskin.edition.hint_policy`)."""
    from ..edition import hint_policy

    policy = hint_policy() if policy is None else policy
    steps = ex.hint_steps
    return {"all": steps, "no-recipe": steps[:-1], "none": ()}[policy]


def hint_text(name, step=1):
    """The text of hint step ``step`` of the exercise ``name`` (1 is the first; the last is the recipe).

    Stateless on purpose: the same call always gives the same text, and nothing a student asks for
    here changes what `check` prints. A step past the last gives the recipe again.

    The instructor's choice at release (``tpskin release --hints``, read from the notebook's folder
    by `tpskin.edition.hint_policy`) can withhold the recipe (``no-recipe``: a step past the last one
    given says so) or every step (``none``: the text says hints are off); a failing check then
    prints only the steps given.
    """
    from .. import exercises
    from ..edition import hint_policy

    ex = exercises.get(name)
    steps = ex.hint_steps
    if not steps:
        return f"{name}: no hint for this exercise; the cases' names say what each one tests."
    policy = hint_policy()
    given = given_steps(ex, policy)
    if not given:
        return (
            f"{name}: your instructor turned hints off for this workbook; the cases' names and "
            "the ↳ lines under a failing case say what each one tests."
        )
    step = min(max(int(step), 1), len(steps))
    if step > len(given):
        return (
            f"{name}: the last hint step (the recipe) is withheld by your instructor; "
            f'hint("{name}", {len(given)}) is the last one you get.'
        )
    last = step == len(steps)
    text = f"hint {step} of {len(steps)}{' (the recipe)' if last and step > 1 else ''} for {name}: "
    text += steps[step - 1]
    if step < len(given):
        text += f'\n   next: hint("{name}", {step + 1})'
    elif step < len(steps):
        text += "\n   (the last step, the recipe, is withheld by your instructor.)"
    return text


def hint(name, step=1):
    """Print hint step ``step`` of the exercise ``name``: ``hint("slerp")``, then ``hint("slerp", 2)``...

    Prints `hint_text` and returns nothing (so a notebook shows the text once).
    """
    print(hint_text(name, step))

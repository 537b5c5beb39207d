"""The notebooks' exercises: one module per notebook, each registering its exercises with `tpskin.checks`.

Importing this package imports every module in it, so `tpskin.checks.check(name)` finds any exercise.
A module registers an exercise with::

    from tpskin.checks import Case, exercise

    exercise("read_off_simple", reference=..., cases=lambda: [Case("the cube", (path,)), ...],
             hint="...")
"""

import importlib
import pkgutil

for _info in sorted(pkgutil.iter_modules(__path__), key=lambda m: m.name):
    importlib.import_module(f"{__name__}.{_info.name}")

"""Where the workbook's files are: inside the installed package, or next to it in a checkout.

A wheel or an sdist install carries the source notebooks and the shipped assets as package data, in
``tpskin/_workbook/notebooks`` and ``tpskin/_workbook/assets`` (pyproject.toml maps the repository's
``notebooks/`` and ``assets/`` there). A checkout of the repository (an editable install) has them at
the top of the repository, next to the package. `folder` returns whichever exists.

Files tpskin makes for the user (a mesh generated because its shipped file is missing) go to
`user_folder`, never into the package, which may not be writable.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

#: The package data folder of an installed tpskin (absent in a checkout).
PACKAGED = Path(__file__).resolve().parent / "_workbook"
#: The repository's top folder, when tpskin runs from a checkout.
CHECKOUT = Path(__file__).resolve().parents[1]
#: The workbook's folders.
FOLDERS = ("notebooks", "assets")


def folder(name: str) -> Path:
    """The workbook folder ``name`` (``"notebooks"`` or ``"assets"``): packaged, else the checkout's.

    The path returned may not exist (a checkout without the folder); callers say so.
    """
    if name not in FOLDERS:
        raise ValueError(f"unknown workbook folder {name!r}: expected one of {FOLDERS}")
    packaged = PACKAGED / name
    return packaged if packaged.is_dir() else CHECKOUT / name


def origin(name: str) -> str:
    """``"installed package"`` or ``"checkout"``: where `folder` found ``name``."""
    return "installed package" if folder(name).parent == PACKAGED else "checkout"


def user_folder() -> Path:
    """A folder the user can write, for files tpskin generates: made if needed.

    ``$TPSKIN_CACHE_DIR`` if set, else ``$XDG_CACHE_HOME/tpskin`` (``~/.cache/tpskin``); when that
    cannot be made (a read-only home), ``<temporary directory>/tpskin-<user id>``.
    """
    explicit = os.environ.get("TPSKIN_CACHE_DIR")
    if explicit:
        candidates = [Path(explicit)]
    else:
        cache = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
        uid = os.getuid() if hasattr(os, "getuid") else "user"
        candidates = [Path(cache) / "tpskin", Path(tempfile.gettempdir()) / f"tpskin-{uid}"]
    for candidate in candidates:
        try:
            candidate.mkdir(parents=True, exist_ok=True)
        except OSError:
            continue
        if os.access(candidate, os.W_OK):
            return candidate
    tried = ", ".join(map(str, candidates))
    raise OSError(
        f"tpskin cannot write its generated files anywhere (tried {tried}); set TPSKIN_CACHE_DIR"
    )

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
import stat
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


def private_temp_folder(name: str) -> Path:
    """A folder of the temporary directory that only this user can reach: ``<tmp>/<name>-<user id>``.

    On a shared machine (a JupyterHub with one system user per student) a fixed name in the shared
    temporary directory can be taken first by another user: a folder of that name that is not ours,
    is a symbolic link, or is open to the group or others is never used; a new private folder with a
    random suffix (`tempfile.mkdtemp`, mode 0700) is made instead, so a hostile file in ``/tmp``
    changes nothing.
    """
    uid = os.getuid() if hasattr(os, "getuid") else None
    candidate = Path(tempfile.gettempdir()) / f"{name}-{uid if uid is not None else 'user'}"
    try:
        candidate.mkdir(mode=0o700)
    except FileExistsError:
        pass
    except OSError:
        return Path(tempfile.mkdtemp(prefix=f"{candidate.name}-"))
    info = candidate.lstat()
    private = (
        stat.S_ISDIR(info.st_mode)
        and (uid is None or info.st_uid == uid)
        and not info.st_mode & (stat.S_IRWXG | stat.S_IRWXO)
    )
    return candidate if private else Path(tempfile.mkdtemp(prefix=f"{candidate.name}-"))


def user_folder() -> Path:
    """A folder the user can write, for files tpskin generates: made if needed.

    ``$TPSKIN_CACHE_DIR`` if set, else ``$XDG_CACHE_HOME/tpskin`` (``~/.cache/tpskin``); when that
    cannot be made (a read-only home), a private folder of the temporary directory
    (`private_temp_folder`: never one another user made first).
    """
    explicit = os.environ.get("TPSKIN_CACHE_DIR")
    cache = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    candidate = Path(explicit) if explicit else Path(cache) / "tpskin"
    try:
        candidate.mkdir(parents=True, exist_ok=True)
        if os.access(candidate, os.W_OK):
            return candidate
    except OSError:
        pass
    if not explicit:
        try:
            return private_temp_folder("tpskin")
        except OSError:
            pass
    tried = str(candidate) + ("" if explicit else " and the temporary directory")
    raise OSError(
        f"tpskin cannot write its generated files anywhere (tried {tried}); set TPSKIN_CACHE_DIR"
    )

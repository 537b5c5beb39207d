"""Where the notebook runs: which display mode, where live views render, off-screen rendering, the hub.

Nothing here draws; `Figure` asks these functions once, when it is made or first shown. Every function reads
the environment as it is now (no cached answer), so a test or a notebook can change a variable and ask again.
"""

from __future__ import annotations

import os
import sys

__all__ = [
    "MODES",
    "RENDERINGS",
    "behind_jupyterhub",
    "display_mode",
    "execution_count",
    "grading",
    "in_kernel",
    "no_wasm_download",
    "prepare_offscreen",
    "rendering",
    "set_rendering",
    "trame_available",
]

MODES = ("live", "image", "static")
RENDERINGS = ("server", "browser")
RENDERING_VARIABLE = "TPSKIN_RENDERING"

_rendering_chosen: str | None = None  # set_rendering's choice, else the environment's


def in_kernel() -> bool:
    """Whether this code runs in a Jupyter kernel (IPython with a kernel, not a plain IPython or script)."""
    try:
        from IPython import get_ipython
    except ImportError:
        return False
    shell = get_ipython()
    return shell is not None and getattr(shell, "kernel", None) is not None


def execution_count() -> int | None:
    """The number of the cell running now in IPython, or None outside IPython."""
    try:
        from IPython import get_ipython
    except ImportError:
        return None
    shell = get_ipython()
    return None if shell is None else shell.execution_count


def trame_available() -> bool:
    """Whether pyvista's trame backend can be used: trame-pyvista and trame-vtk import."""
    try:
        import trame_pyvista  # noqa: F401  (registers pyvista's trame backends)
        import trame_vtk  # noqa: F401
    except ImportError:
        return False
    return True


def display_mode(*, in_notebook=None) -> str:
    """How figures are displayed here: ``"live"``, ``"image"`` or ``"static"`` (see the module notes).

    ``TPSKIN_VIEWER`` forces a mode; otherwise a Jupyter kernel gets ``"live"`` when pyvista's trame
    backend is installed and ``"image"`` when not, and anything else gets ``"static"``. While grading
    (``TPSKIN_GRADING=1``, see `grading`) it is always ``"static"``.

    Parameters
    ----------
    in_notebook : bool, optional
        Answer for a Jupyter kernel (``True``) or a script (``False``) instead of for the process
        asking: `tpskin doctor` runs in a terminal and reports what the notebooks will use.

    Returns
    -------
    {"live", "image", "static"}
        One of `MODES`.

    Raises
    ------
    ValueError
        If ``TPSKIN_VIEWER`` is set to something else.
    """
    forced = os.environ.get("TPSKIN_VIEWER", "").strip().lower()
    if forced and forced not in MODES:
        raise ValueError(f"TPSKIN_VIEWER must be one of {MODES}, got {forced!r}")
    if grading():
        return "static"  # a graded figure has no plotter to show (`grading`)
    if forced:
        return forced
    if not (in_kernel() if in_notebook is None else in_notebook):
        return "static"
    return "live" if trame_available() else "image"


def grading() -> bool:
    """Whether `tpskin grade` runs this notebook (``TPSKIN_GRADING=1``): figures are then not drawn.

    Checks never depend on pictures, and drawing them is much of a graded notebook's time: a `Figure`
    made in this mode has no pyvista plotter (pyvista's plotting, VTK's rendering and matplotlib are
    not even imported), `Figure.show` and `Figure.render` do nothing and `Figure.image` is blank.
    """
    from .._protocol import grading as graded  # the grader writes it (tpskin/_protocol.py)

    return graded()


def prepare_offscreen() -> None:
    """Send VTK straight to EGL when there is no X display (no 'bad X server connection' noise)."""
    if not os.environ.get("DISPLAY") and os.name == "posix" and sys.platform != "darwin":
        os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")


def no_wasm_download() -> None:
    """Keep trame-vtklocal (a dependency of trame-pyvista) from downloading VTK.wasm at start-up.

    Our live views render on the server; the wasm files are only for trame-vtklocal's browser-side
    rendering, which tpskin does not use. Without this, the first live view tries to reach an outside host
    and, offline, prints a traceback under the cell. Pointing ``VTK_WASM_DIR_OVERRIDE`` at an empty folder
    is trame-vtklocal's own switch for using local files instead.
    """
    if "VTK_WASM_DIR_OVERRIDE" not in os.environ:
        # a folder of this user's only: a fixed name in a shared /tmp could be taken first by another
        # user (every other student's views then failed with FileExistsError, or read their files)
        from .._kit import private_temp_folder

        os.environ["VTK_WASM_DIR_OVERRIDE"] = str(private_temp_folder("tpskin-no-vtk-wasm"))


def behind_jupyterhub() -> None:
    """On JupyterHub the browser is not on the kernel's machine: reach trame through jupyter-server-proxy.

    JupyterHub sets ``JUPYTERHUB_SERVICE_PREFIX`` (``/user/<name>/``); the live view's address then goes
    through ``<prefix>proxy/<port>``. An explicit ``PYVISTA_TRAME_SERVER_PROXY_PREFIX`` wins (docs/live-views.md).
    """
    prefix = os.environ.get("JUPYTERHUB_SERVICE_PREFIX")
    if not prefix or os.environ.get("PYVISTA_TRAME_SERVER_PROXY_PREFIX"):
        return
    import pyvista as pv

    pv.global_theme.trame.server_proxy_enabled = True
    pv.global_theme.trame.server_proxy_prefix = prefix.rstrip("/") + "/proxy/"


def rendering() -> str:
    """Where live views are rendered: ``"server"`` (the default) or ``"browser"``.

    ``"server"``: the kernel renders each new picture off-screen and sends it as a JPEG (`live.LiveImages`).
    ``"browser"``: the browser renders the scene with vtk.js and WebGL, and the kernel sends only what
    moved, the points of the layers a slider moved (`browser_rendering.BrowserScene`); docs/live-views.md
    says when to pick which. A course picks it once for every kernel with the ``TPSKIN_RENDERING``
    environment variable (the hub's spawner environment, the image, the kernel spec); `set_rendering`
    overrides it in one kernel. Only live views use it: image and static modes always render in the kernel.

    Returns
    -------
    {"server", "browser"}
        One of `RENDERINGS`.

    Raises
    ------
    ValueError
        If ``TPSKIN_RENDERING`` is set to anything else, naming the variable and the allowed values.

    Examples
    --------
    >>> import os
    >>> saved = os.environ.pop("TPSKIN_RENDERING", None)
    >>> rendering()
    'server'
    >>> os.environ["TPSKIN_RENDERING"] = "Browser"
    >>> rendering()
    'browser'
    >>> os.environ["TPSKIN_RENDERING"] = "gpu"
    >>> rendering()
    Traceback (most recent call last):
    ...
    ValueError: TPSKIN_RENDERING must be one of 'server' or 'browser' (where live views are rendered), got 'gpu'
    >>> _ = os.environ.pop("TPSKIN_RENDERING") if saved is None else os.environ.update(TPSKIN_RENDERING=saved)
    """
    if _rendering_chosen is not None:
        return _rendering_chosen
    return (
        _checked_rendering(os.environ.get(RENDERING_VARIABLE, ""), RENDERING_VARIABLE) or "server"
    )


def set_rendering(where: str | None) -> None:
    """Render this kernel's live views made from now on in the ``"server"`` or the ``"browser"``.

    Overrides ``TPSKIN_RENDERING`` (see `rendering`) for figures shown after the call; figures already
    shown keep theirs. ``None`` goes back to the environment variable's choice.

    Parameters
    ----------
    where : {"server", "browser"} or None
        Where to render.

    Raises
    ------
    ValueError
        If ``where`` is none of these.
    """
    global _rendering_chosen
    chosen = None if where is None else _checked_rendering(where, "set_rendering's where")
    if chosen == "":
        raise ValueError(
            f"set_rendering's where must be one of {_allowed()} or None, got {where!r}"
        )
    _rendering_chosen = chosen


def _checked_rendering(value, what) -> str:
    if not isinstance(value, str):
        raise ValueError(f"{what} must be one of {_allowed()}, got {value!r}")
    chosen = value.strip().lower()
    if chosen and chosen not in RENDERINGS:
        raise ValueError(
            f"{what} must be one of {_allowed()} (where live views are rendered), got {value.strip()!r}"
        )
    return chosen


def _allowed() -> str:
    return " or ".join(repr(r) for r in RENDERINGS)

"""The machinery behind the lecture modules: compiled kernels, and the one switch that picks them.

Nothing here is needed to understand the lecture. Each lecture module computes its concept in
readable code and makes one call here first; that call returns the fast result, or ``None`` when
the readable version should run:

* `linear_blend_skinning`, `dual_quaternion_skinning`: for `tpskin.linear_blend_skinning` and
  `tpskin.dual_quaternion_skinning` (kernels in `tpskin._fast.skinning`);
* `area_vertex_normals`: for ``tpskin.vertex_normals(..., weighting="area")``
  (`tpskin._fast.normals`);
* `tpskin._fast.off.parse_body`: for `tpskin.read_off` and `tpskin.read_off_text` (a vectorised
  numpy reader, nothing to compile), when `fast_path_allowed`.

The switch
----------
One keyword, ``kernels``, spelt the same on every function that has a fast path
(`tpskin.read_off`, `tpskin.read_off_text`, `tpskin.linear_blend_skinning`,
`tpskin.dual_quaternion_skinning`, `tpskin.vertex_normals`), and one environment variable,
``TPSKIN_KERNELS``, read only here, that takes its place when the keyword is not given (None):

* ``"numpy"``: the readable version, always (for the OFF reader: its line-by-line loop);
* ``"numba"``: the compiled kernel, always (``ImportError`` when numba cannot be imported); the OFF
  reader has no compiled kernel and takes its vectorised path, as on ``"auto"``;
* ``"auto"`` (the default, also for an unset or empty variable): the compiled kernel when the work
  has at least `COMPILED_MIN_ELEMENTS` *elements*, what the kernel loops over (vertices for
  skinning, faces for normals), and numba can be imported; numpy below. The OFF reader's
  vectorised path takes every regular file, whatever its size.

Anything else is a ``ValueError`` naming the choices. numba is imported only once a compiled
kernel is chosen, so ``import tpskin`` and every call below the threshold never pay for it. The
readers' former ``fast=True|False`` keyword still works, with a ``DeprecationWarning``: it means
``kernels="auto"|"numpy"``.

Why `COMPILED_MIN_ELEMENTS` = 50 000: the first compiled call of a process costs 0.4-0.7 s
(importing numba and loading the cached machine code; compiling takes a few seconds more, once
per environment and per input dtype). At 50 000 elements a numpy call takes about 15 ms (LBS) to
35 ms (DQS) with 20 bones and 4 influences, the compiled kernels 1-2 ms: a slider drag pays the
start-up back within 20-40 frames; area normals gain less (80 000 faces: 6 ms on numpy, 2 ms
compiled), but they are recomputed with every deformed frame too. The lab's meshes have
1 000-20 000 vertices and at most about 40 000 faces (``assets.grid(201, 101)``); they stay below
the threshold for every kernel and never load numba. Both paths agree to 1e-12 and raise the same
errors (``tests/test_fast.py``).
"""

from __future__ import annotations

import os

__all__ = [
    "ENVIRONMENT_VARIABLE",
    "KERNEL_CHOICES",
    "COMPILED_MIN_ELEMENTS",
    "numba_available",
    "kernel_choice",
    "use_compiled",
    "fast_path_allowed",
    "linear_blend_skinning",
    "dual_quaternion_skinning",
    "area_vertex_normals",
]

#: The environment variable that chooses the implementation when no ``kernels=`` is given.
ENVIRONMENT_VARIABLE = "TPSKIN_KERNELS"
#: Its accepted values (and those of the ``kernels=`` keyword).
KERNEL_CHOICES = ("auto", "numpy", "numba")
#: From this many elements on (vertices for skinning, faces for normals), ``"auto"`` compiles.
COMPILED_MIN_ELEMENTS = 50_000


def numba_available():
    """Whether numba can be imported (it is imported, so call this only when it will be used)."""
    try:
        import numba  # noqa: F401
    except ImportError:
        return False
    return True


def kernel_choice(kernels):
    """``(where, choice)``: ``kernels`` if given, else ``TPSKIN_KERNELS``, else ``"auto"``.

    Raises
    ------
    ValueError
        For a value not in `KERNEL_CHOICES`, naming where it came from.
    """
    name, choice = "kernels", kernels
    if kernels is None:
        name = ENVIRONMENT_VARIABLE
        choice = os.environ.get(ENVIRONMENT_VARIABLE, "").strip().lower() or "auto"
    if choice not in KERNEL_CHOICES:
        raise ValueError(f"{name} must be one of {KERNEL_CHOICES}, got {choice!r}")
    return name, choice


def use_compiled(kernels, n_elements):
    """Whether the compiled kernel runs: ``kernels`` if given, else ``TPSKIN_KERNELS``, else auto.

    Parameters
    ----------
    kernels : {"auto", "numpy", "numba"} or None
        The caller's choice; None defers to the environment variable.
    n_elements : int
        What the kernel would loop over (vertices, faces).

    Raises
    ------
    ValueError
        For a value not in `KERNEL_CHOICES`, naming where it came from.
    ImportError
        For ``"numba"`` when numba cannot be imported.
    """
    name, choice = kernel_choice(kernels)
    if choice == "numpy":
        return False
    if choice == "numba":
        if not numba_available():
            raise ImportError(
                f"{name}='numba' needs the numba package (pip install numba, or conda install "
                "numba), which cannot be imported here; use 'numpy' or 'auto'"
            )
        return True
    return n_elements >= COMPILED_MIN_ELEMENTS and numba_available()


def fast_path_allowed(kernels):
    """Whether a fast path that needs no compiler (the OFF reader's) may run: all but ``"numpy"``."""
    return kernel_choice(kernels)[1] != "numpy"


def _n_rows(value):
    try:
        return len(value)
    except TypeError:  # a scalar: the validators will say what was expected
        return 0


def linear_blend_skinning(vertices, weights, transforms, *, normals=None, kernels=None):
    """`tpskin.linear_blend_skinning` on the compiled kernel, or None where numpy should run.

    None also when a row fails the kernel's checks: the numpy version then raises the error.
    """
    if not use_compiled(kernels, _n_rows(vertices)):
        return None
    from . import skinning

    return skinning.linear_blend_skinning(vertices, weights, transforms, normals=normals)


def dual_quaternion_skinning(vertices, weights, dual_quaternions, *, normals=None, kernels=None):
    """`tpskin.dual_quaternion_skinning` on the compiled kernel, or None where numpy should run.

    ``dual_quaternions`` are the bones' unit dual quaternions ``(n_bones, 8)``, validated by the
    caller (`tpskin.bone_dual_quaternions`). None also when a row fails the kernel's checks: the
    numpy version then raises the error.
    """
    if not use_compiled(kernels, _n_rows(vertices)):
        return None
    from . import skinning

    return skinning.dual_quaternion_skinning(vertices, weights, dual_quaternions, normals=normals)


def area_vertex_normals(vertices, faces, *, tiny, kernels=None):
    """Area-weighted unit vertex normals on the compiled kernel, or None where numpy should run.

    ``vertices`` ``(n_vertices, 3)`` float64 and ``faces`` ``(n_faces, 3)`` int64 are validated
    by the caller; ``tiny`` is the relative size below which a sum counts as zero.
    """
    if not use_compiled(kernels, len(faces)):
        return None
    from . import normals

    return normals.area_vertex_normals(vertices, faces, tiny)

"""Input checks shared by every module: one place that turns bad arrays into clear errors.

Each helper returns a fresh, validated array (never a view the caller can mutate through) and raises
``ValueError`` naming the argument, the expected shape and what it got, for instance::

    ValueError: weights must have shape (n_vertices, n_bones) = (1200, 3), got (1200, 2)
"""

from __future__ import annotations

import numpy as np

__all__ = ["as_array", "as_points", "as_faces", "as_transforms", "shape_text"]


def shape_text(shape, sizes=None):
    """Render an expected shape such as ``("n_vertices", 3)`` for an error message."""
    sizes = sizes or {}
    symbolic = "(" + ", ".join(str(s) for s in shape) + (",)" if len(shape) == 1 else ")")
    if any(isinstance(s, str) and s in sizes for s in shape):
        concrete = tuple(sizes.get(s, s) if isinstance(s, str) else s for s in shape)
        return f"{symbolic} = {concrete}" if len(shape) > 1 else f"{symbolic} = ({concrete[0]},)"
    return symbolic


def as_array(value, name, shape, *, dtype=np.float64, sizes=None, finite=True):
    """Convert ``value`` to an array of ``dtype`` with the expected ``shape``.

    Parameters
    ----------
    value : array_like
    name : str
        The argument's name, used in error messages.
    shape : tuple of (int or str)
        Expected shape; a string is a named count (``"n_vertices"``) that matches any size, or the size
        given for it in ``sizes``.
    dtype : numpy dtype
        ``np.float64`` or ``np.int64``.
    sizes : dict, optional
        Known values of the named counts, e.g. ``{"n_vertices": 1200}``.
    finite : bool
        For float arrays, reject NaN and infinities.

    Returns
    -------
    ndarray
        A new C-contiguous array (a copy: the caller's array is never aliased).
    """
    sizes = dict(sizes or {})
    try:
        arr = np.array(value, copy=True)
    except (TypeError, ValueError) as exc:
        raise ValueError(
            f"{name} must be an array of shape {shape_text(shape, sizes)}: {exc}"
        ) from None
    if arr.dtype == object:
        raise ValueError(
            f"{name} must be a numeric array of shape {shape_text(shape, sizes)}, got ragged or non-numeric data"
        )
    got = arr.shape
    ok = len(got) == len(shape)
    if ok:
        for want, have in zip(shape, got, strict=True):
            if isinstance(want, str):
                if want in sizes and sizes[want] != have:
                    ok = False
                sizes.setdefault(want, have)
            elif want != have:
                ok = False
    if not ok:
        raise ValueError(f"{name} must have shape {shape_text(shape, sizes)}, got {got}")
    if np.dtype(dtype).kind == "i":
        if arr.dtype.kind == "b" or arr.dtype.kind not in "iuf":
            raise ValueError(f"{name} must hold integers, got dtype {arr.dtype}")
        if arr.dtype.kind == "f":
            if not np.all(np.isfinite(arr)) or np.any(arr != np.round(arr)):
                bad = np.argwhere(~np.isfinite(arr) | (arr != np.round(arr)))[0]
                raise ValueError(
                    f"{name} must hold integers, got {arr[tuple(bad)]!r} at index {tuple(int(i) for i in bad)}"
                )
        return np.asarray(arr, dtype=dtype, order="C")
    if arr.dtype.kind not in "biuf":
        raise ValueError(f"{name} must be numeric, got dtype {arr.dtype}")
    arr = np.asarray(arr, dtype=dtype, order="C")
    if finite and arr.size and not np.all(np.isfinite(arr)):
        bad = tuple(int(i) for i in np.argwhere(~np.isfinite(arr))[0])
        raise ValueError(f"{name} must be finite, got {arr[bad]} at index {bad}")
    return arr


def as_points(value, name="vertices", *, sizes=None, count="n_vertices"):
    """Validate an ``(n, 3)`` float64 array of points."""
    return as_array(value, name, (count, 3), sizes=sizes)


def as_faces(value, n_vertices, name="faces"):
    """Validate an ``(n_faces, 3)`` int64 array of vertex indices in ``[0, n_vertices)``."""
    faces = as_array(value, name, ("n_faces", 3), dtype=np.int64)
    if faces.size:
        bad = np.argwhere((faces < 0) | (faces >= n_vertices))
        if len(bad):
            f, c = (int(i) for i in bad[0])
            raise ValueError(
                f"{name}[{f}, {c}] = {faces[f, c]} is not a vertex index: "
                f"expected 0 <= index < n_vertices = {n_vertices}"
            )
    return faces


def as_transforms(value, name="transforms", *, count="n_bones", sizes=None):
    """Validate an ``(n, 4, 4)`` float64 stack of homogeneous transforms with last row ``[0, 0, 0, 1]``."""
    arr = as_array(value, name, (count, 4, 4), sizes=sizes)
    if arr.size and not np.allclose(arr[:, 3, :], [0.0, 0.0, 0.0, 1.0], atol=1e-9):
        i = int(
            np.argwhere(~np.all(np.isclose(arr[:, 3, :], [0, 0, 0, 1], atol=1e-9), axis=1))[0, 0]
        )
        raise ValueError(
            f"{name}[{i}] is not an affine transform: its last row is {arr[i, 3].tolist()}, expected [0, 0, 0, 1]"
        )
    return arr

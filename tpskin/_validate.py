"""Input checks shared by every module: one place that turns bad arrays into clear errors.

Each helper returns a fresh, validated array (never a view the caller can mutate through) and raises
``ValueError`` naming the argument, the expected shape and what it got, for instance::

    ValueError: weights must have shape (n_vertices, n_bones) = (1200, 3), got (1200, 2)
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "RIGID_TOL",
    "WEIGHT_NEG_TOL",
    "WEIGHT_SUM_TOL",
    "shape_text",
    "as_array",
    "as_stack",
    "as_scalars",
    "as_points",
    "as_faces",
    "as_transforms",
    "as_parents",
    "as_time",
    "readonly_copy",
    "unit_vectors",
    "check_affine",
    "rotation_errors",
    "check_rotation",
    "check_rigid",
    "validate_weights",
]

#: Largest ``max |R^T R - I|`` and ``|det R - 1|`` of a matrix accepted as a rotation (rigid checks).
RIGID_TOL = 1e-6
#: A weight may be this far below 0 (rounding) ...
WEIGHT_NEG_TOL = 1e-12
#: ... and a row of weights may sum this far from 1.
WEIGHT_SUM_TOL = 1e-6

_LAST_ROW = np.array([0.0, 0.0, 0.0, 1.0])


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
                    f"{name} must hold integers, got {arr[tuple(bad)].item()!r} at index {tuple(int(i) for i in bad)}"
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
    check_affine(arr, name)
    return arr


def _tail_text(tail, *, stack=True):
    single = "(" + ", ".join(str(s) for s in tail) + (",)" if len(tail) == 1 else ")")
    if not stack:
        return single
    return f"{single} or (..., {', '.join(str(s) for s in tail)})"


def as_stack(value, name, tail, *, stack=True):
    """A float64 copy of ``value`` whose trailing dimensions are ``tail`` (leading ones are free).

    With ``stack=False`` no leading dimensions are allowed. Non-finite values are rejected.
    """
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError) as exc:
        raise ValueError(
            f"{name} must be an array of shape {_tail_text(tail, stack=stack)}: {exc}"
        ) from None
    shape = arr.shape
    n = len(tail)
    if arr.ndim < n or shape[arr.ndim - n :] != tuple(tail) or (not stack and arr.ndim != n):
        raise ValueError(f"{name} must have shape {_tail_text(tail, stack=stack)}, got {shape}")
    return as_array(arr, name, shape)


def as_scalars(value, name):
    """A float64 copy of a scalar or an array of any shape, rejecting non-finite values."""
    try:
        shape = np.shape(value)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a number or an array of numbers: {exc}") from None
    # reshape: np.ascontiguousarray (inside as_array) turns a 0-d array into shape (1,)
    return as_array(value, name, shape).reshape(shape)


def as_parents(parents, n_bones=None, name="parents"):
    """Validate a parent array: ints, ``-1`` for roots, every parent listed before its children."""
    sizes = {} if n_bones is None else {"n_bones": n_bones}
    parents = as_array(parents, name, ("n_bones",), dtype=np.int64, sizes=sizes)
    for i, p in enumerate(parents):
        if p < -1 or p >= i:
            raise ValueError(
                f"{name}[{i}] = {p}: every bone's parent must be -1 (a root) or a bone listed "
                f"before it (0 <= parent < {i})"
            )
    return parents


def as_time(t, name="t"):
    """A finite number of seconds as a float; ``ValueError`` naming ``name`` otherwise."""
    try:
        t = float(t)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number of seconds, got {t!r}") from None
    if not np.isfinite(t):
        raise ValueError(f"{name} must be finite, got {t}")
    return t


def readonly_copy(arr, dtype=None):
    """A C-contiguous copy of ``arr`` that cannot be written to (the arrays a frozen object holds)."""
    out = np.array(arr, dtype=dtype, order="C", copy=True)
    out.flags.writeable = False
    return out


def _label(name, index):
    """``name[i, j]`` for an index into a stack, ``name`` alone for a single item."""
    return f"{name}[{', '.join(str(i) for i in index)}]" if index else name


def unit_vectors(vectors, name):
    """``(..., 3)`` vectors divided by their length; a zero vector is an error (it has no direction).

    Results that may legitimately vanish (a normal of a flattened triangle) use
    `tpskin._geometry.unit_rows` instead, which returns zeros there.
    """
    norm = np.linalg.norm(vectors, axis=-1, keepdims=True)
    if np.any(norm == 0.0):
        bad = tuple(int(i) for i in np.argwhere(norm[..., 0] == 0.0)[0])
        where = f" (at index {bad})" if bad else ""
        raise ValueError(f"{name} must be a non-zero vector, got {vectors[bad].tolist()}{where}")
    return vectors / norm


def check_affine(M, name):
    """Raise unless every ``(..., 4, 4)`` matrix of the float64 array ``M`` ends with ``[0, 0, 0, 1]``."""
    ok = np.all(np.isclose(M[..., 3, :], _LAST_ROW, rtol=0.0, atol=1e-9), axis=-1)
    if not np.all(ok):
        bad = tuple(int(i) for i in np.argwhere(~ok)[0]) if M.ndim > 2 else ()
        raise ValueError(
            f"{_label(name, bad)} is not an affine transform: its last row is {M[bad][3].tolist()}, "
            "expected [0, 0, 0, 1]"
        )


def rotation_errors(R):
    """Per matrix of a ``(..., 3, 3)`` stack: ``max |R^T R - I|`` and ``det R``."""
    gram = np.swapaxes(R, -1, -2) @ R
    ortho = np.max(np.abs(gram - np.eye(3)), axis=(-2, -1))
    return ortho, np.linalg.det(R)


def _first_non_rotation(R, atol):
    ortho, det = rotation_errors(R)
    bad = np.argwhere((ortho > atol) | (np.abs(det - 1.0) > atol))
    if not len(bad):
        return None
    index = tuple(int(i) for i in bad[0])
    return index, float(ortho[index]), float(det[index])


def check_rotation(R, name, *, atol=RIGID_TOL):
    """Raise ``ValueError`` unless every ``(..., 3, 3)`` matrix of ``R`` is a rotation."""
    found = _first_non_rotation(R, atol)
    if found is not None:
        index, ortho, det = found
        raise ValueError(
            f"{_label(name, index)} must be a rotation (orthonormal with det = +1): "
            f"max |R^T R - I| = {ortho:.3g}, det = {det:.6g}"
        )


def check_rigid(frames, name, names=None, *, atol=RIGID_TOL):
    """Raise unless every ``(..., 4, 4)`` frame is a rotation plus a translation (bones named)."""
    found = _first_non_rotation(frames[..., :3, :3], atol)
    if found is not None:
        index, ortho, det = found
        bone = f" (bone {names[index[-1]]!r})" if names is not None else ""
        raise ValueError(
            f"{_label(name, index)}{bone} is not rigid: its 3x3 part must "
            f"be a rotation (R R^T = I, det R = 1), got det = {det:.6g} and "
            f"max |R R^T - I| = {ortho:.3g}"
        )


def _check_rows(weights, name, indices=None):
    """Non-negative rows summing to 1 (within 1e-6)."""
    neg = np.argwhere(weights < -WEIGHT_NEG_TOL)
    if len(neg):
        i, j = (int(x) for x in neg[0])
        raise ValueError(f"{name} must be non-negative, got {name}[{i}, {j}] = {weights[i, j]}")
    sums = weights.sum(axis=1)
    bad = np.flatnonzero(np.abs(sums - 1.0) > WEIGHT_SUM_TOL)
    if len(bad):
        i = int(bad[0])
        raise ValueError(
            f"every row of {name} must sum to 1, row {i} sums to {sums[i]:.9g} "
            f"({len(bad)} rows off; normalise with tpskin.normalize_weights)"
        )


def validate_weights(weights, n_vertices=None, n_bones=None, *, name="weights"):
    """Check weights in either layout and return a validated copy in the same layout.

    Parameters
    ----------
    weights : array_like of shape (n_vertices, n_bones), or tuple (bone_indices, bone_weights)
        Dense weights, or the sparse pair of two ``(n_vertices, k)`` arrays. A sparse pair must be a
        ``tuple``; a list is read as a dense array.
    n_vertices, n_bones : int, optional
        Expected counts; checked when given (``bone_indices`` must lie in ``[0, n_bones)``).
    name : str, optional
        The argument's name for error messages.

    Returns
    -------
    ndarray, shape (n_vertices, n_bones), or tuple (bone_indices, bone_weights)
        The same layout as given: float64 dense weights, or int64 and float64 ``(n_vertices, k)``.

    Raises
    ------
    ValueError
        Naming the expected and the actual shape, a negative weight, a row not summing to 1 or a
        bone index out of range.

    Examples
    --------
    >>> validate_weights([[0.25, 0.75]], n_vertices=1, n_bones=2).tolist()
    [[0.25, 0.75]]
    >>> validate_weights([[0.25, 0.75]], n_vertices=1, n_bones=3)
    Traceback (most recent call last):
    ...
    ValueError: weights must have shape (n_vertices, n_bones) = (1, 3), got (1, 2)
    """
    sizes = {}
    if n_vertices is not None:
        sizes["n_vertices"] = int(n_vertices)
    if n_bones is not None:
        sizes["n_bones"] = int(n_bones)
    if isinstance(weights, tuple):
        if len(weights) != 2:
            raise ValueError(
                f"{name} given as a tuple must be the pair (bone_indices, bone_weights), "
                f"got {len(weights)} items"
            )
        w = as_array(weights[1], f"{name}[1] (bone_weights)", ("n_vertices", "k"), sizes=sizes)
        sizes["k"] = w.shape[1]
        idx = as_array(
            weights[0],
            f"{name}[0] (bone_indices)",
            ("n_vertices", "k"),
            dtype=np.int64,
            sizes=sizes,
        )
        out_of_range = (idx < 0) | ((idx >= n_bones) if n_bones is not None else False)
        bad = np.argwhere(out_of_range)
        if len(bad):
            i, k = (int(x) for x in bad[0])
            limit = f"0 <= index < n_bones = {n_bones}" if n_bones is not None else "index >= 0"
            raise ValueError(
                f"{name}[0] (bone_indices)[{i}, {k}] = {idx[i, k]} is not a bone: expected {limit}"
            )
        _check_rows(w, f"{name}[1] (bone_weights)")
        return idx, w
    w = as_array(weights, name, ("n_vertices", "n_bones"), sizes=sizes)
    _check_rows(w, name)
    return w

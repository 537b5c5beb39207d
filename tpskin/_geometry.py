"""Mesh geometry that several lecture modules use: one home, imported rather than recomputed.

Internal: the lecture modules (``topology``, ``normals``, ``weights``, ``off``, ``skinning``) import
from here; their public functions are the documented entry points.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

__all__ = [
    "TINY",
    "unit_rows",
    "column_norms",
    "unit_columns",
    "face_geometry",
    "cotangent_laplacian",
    "sorted_unique",
    "edge_keys",
    "polygon_edge_count",
]
# Below this relative size a vector is "zero up to rounding": a face whose |(b - a) x (c - a)| is
# below TINY * |b - a| * |c - a| (a sine of 1e-12), a vertex whose weighted sum is below TINY *
# (sum of weights).
TINY = 1e-12

# Speed (a million faces in well under 0.1 s): the coordinates are handled as three long rows
# x, y, z (shape (3, n)) rather than n short rows (n, 3), so that every numpy operation runs along a
# long contiguous array; and faces go in blocks whose temporaries stay in the processor's cache.
BLOCK = 1 << 13


def unit_rows(vectors):
    """Each row of ``(n, 3)`` ``vectors`` divided by its length; rows of length 0 stay 0.

    For results that may vanish legitimately (the normal of a flattened triangle). Inputs that must
    have a direction are checked with `tpskin._validate.unit_vectors`, which raises instead.
    """
    norm = np.linalg.norm(vectors, axis=1, keepdims=True)
    return np.divide(vectors, norm, out=np.zeros_like(vectors), where=norm > 0)


def sorted_unique(keys):
    """``np.unique(keys, return_inverse=True, return_counts=True)`` for int64 keys, by one sort.

    Returns the sorted distinct keys, the index of each key among them and how often each occurs.
    (On millions of keys this is several times faster than numpy 2's ``np.unique``.)
    """
    order = np.argsort(keys, kind="stable")
    sorted_keys = keys[order]
    first = np.ones(len(keys), dtype=bool)  # where a new value starts in the sorted keys
    first[1:] = sorted_keys[1:] != sorted_keys[:-1]
    inverse = np.empty(len(keys), dtype=np.int64)
    inverse[order] = np.cumsum(first) - 1
    counts = np.diff(np.append(np.flatnonzero(first), len(keys)))
    return sorted_keys[first], inverse, counts


def edge_keys(origin, target, n_vertices):
    """One int64 key per undirected edge ``{origin, target}``: ``min * n + max``."""
    n = max(int(n_vertices), 1)
    return np.minimum(origin, target) * n + np.maximum(origin, target)


def polygon_edge_count(flat, sizes, n_vertices) -> int:
    """The number of distinct undirected edges of polygons stored end to end in ``flat``.

    ``flat`` holds the corners of every polygon, one after the other; ``sizes`` their counts.
    """
    if not len(flat):
        return 0
    starts = np.cumsum(sizes) - sizes
    successor = np.arange(1, len(flat) + 1)
    successor[starts + sizes - 1] = starts  # the last corner of each polygon joins its first
    keys = np.sort(edge_keys(flat, flat[successor], n_vertices))
    return 1 + int(np.count_nonzero(keys[1:] != keys[:-1]))


def column_norms(u):
    """Lengths of the columns of ``u``, shape (3, k)."""
    return np.sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2])


def unit_columns(u, scale):
    """``u / |u|`` column by column, shape (3, k); columns shorter than ``TINY * scale``: 0."""
    length = column_norms(u)
    inverse = np.zeros_like(length)
    np.divide(1.0, length, out=inverse, where=length > TINY * scale)
    return u * inverse


def face_geometry(vertices, faces, *, unit=True, angles=False):
    """Per face: twice its area, ``(b - a) x (c - a)``, the unit normal and the corner angles.

    Returns ``double_area`` (n_faces,), ``cross`` (3, n_faces) and, when asked for (else ``None``),
    ``normals`` (3, n_faces) (zero for a degenerate face) and ``corner_angles`` (3, n_faces).
    """
    coords = np.ascontiguousarray(vertices.T)  # (3, n_vertices): the rows x, y, z
    n_faces = len(faces)
    double_area = np.empty(n_faces)
    cross = np.empty((3, n_faces))
    normals = np.empty((3, n_faces)) if unit else None
    corner_angles = np.empty((3, n_faces)) if angles else None
    for start in range(0, n_faces, BLOCK):
        block = slice(start, start + BLOCK)
        # positions of the corners: a[0] holds the x of every first corner, etc.; each (3, block)
        a, b, c = np.take(coords, faces[block].T, axis=1).transpose(1, 0, 2)
        ab, ac = b - a, c - a
        x = cross[:, block]  # the cross product ab x ac, written out
        np.subtract(ab[1] * ac[2], ab[2] * ac[1], out=x[0])
        np.subtract(ab[2] * ac[0], ab[0] * ac[2], out=x[1])
        np.subtract(ab[0] * ac[1], ab[1] * ac[0], out=x[2])
        double_area[block] = column_norms(x)
        if unit:
            normals[:, block] = unit_columns(x, column_norms(ab) * column_norms(ac))
        if angles:  # atan2(|u x v|, u . v), where |u x v| = 2 area at every corner
            bc = c - b
            dots = [np.einsum("ij,ij->j", u, v) for u, v in ((ab, ac), (-ab, bc), (ac, bc))]
            corner_angles[:, block] = np.arctan2(double_area[block], dots)
    return double_area, cross, normals, corner_angles


def cotangent_laplacian(vertices, faces):
    """Cotangent Laplacian ``L`` (negative semi-definite, zero row sums) and barycentric masses.

    ``vertices`` (n, 3) float64 and ``faces`` (m, 3) int64, already validated. ``L[i, j]`` for an
    edge ``(i, j)`` is half the sum of the cotangents of the two angles facing it; ``mass[i]`` is a
    third of the area of the faces around ``i``. A face with no area has no angles: ``ValueError``.

    >>> import numpy as np
    >>> L, mass = cotangent_laplacian(np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]]), np.array([[0, 1, 2]]))
    >>> np.round(L.toarray(), 12).tolist(), bool(np.allclose(mass, 1 / 6))
    ([[-1.0, 0.5, 0.5], [0.5, -0.5, 0.0], [0.5, 0.0, -0.5]], True)
    """
    n = len(vertices)
    double_area, _, _, _ = face_geometry(vertices, faces, unit=False)
    edge_scale = np.einsum("ij,ij->i", *(2 * [vertices[faces[:, 1]] - vertices[faces[:, 0]]]))
    bad = np.flatnonzero(double_area <= 1e-14 * np.maximum(1.0, edge_scale))
    if len(bad):
        raise ValueError(
            f"faces[{bad[0]}] = {faces[bad[0]].tolist()} is degenerate (zero area): the "
            "cotangent Laplacian is undefined there"
        )
    rows, cols, vals = [], [], []
    for corner in range(3):
        i, j, k = faces[:, corner], faces[:, (corner + 1) % 3], faces[:, (corner + 2) % 3]
        u, v = vertices[i] - vertices[k], vertices[j] - vertices[k]  # the angle at k faces (i, j)
        half_cot = 0.5 * np.einsum("ij,ij->i", u, v) / double_area  # cot = u.v / |u x v|
        rows += [i, j]
        cols += [j, i]
        vals += [half_cot, half_cot]
    rows, cols, vals = np.concatenate(rows), np.concatenate(cols), np.concatenate(vals)
    off = sp.csr_matrix((vals, (rows, cols)), shape=(n, n))
    laplacian = off - sp.diags(np.asarray(off.sum(axis=1)).ravel())
    mass = np.bincount(faces.ravel(), weights=np.repeat(double_area / 6.0, 3), minlength=n)
    return laplacian.tocsc(), mass

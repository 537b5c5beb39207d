"""Mesh geometry that several lecture modules use: one home, imported rather than recomputed.

Internal: the lecture modules (``topology``, ``normals``, ``weights``, ``off``, ``skinning``) import
from here; their public functions are the documented entry points.
"""

from __future__ import annotations

import numpy as np

__all__ = ["unit_rows", "sorted_unique", "edge_keys", "polygon_edge_count"]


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

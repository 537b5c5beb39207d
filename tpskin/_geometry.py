"""Mesh geometry that several lecture modules use: one home, imported rather than recomputed.

Internal: the lecture modules (``topology``, ``normals``, ``weights``, ``off``, ``skinning``) import
from here; their public functions are the documented entry points.
"""

from __future__ import annotations

import numpy as np

__all__ = ["unit_rows"]


def unit_rows(vectors):
    """Each row of ``(n, 3)`` ``vectors`` divided by its length; rows of length 0 stay 0.

    For results that may vanish legitimately (the normal of a flattened triangle). Inputs that must
    have a direction are checked with `tpskin._validate.unit_vectors`, which raises instead.
    """
    norm = np.linalg.norm(vectors, axis=1, keepdims=True)
    return np.divide(vectors, norm, out=np.zeros_like(vectors), where=norm > 0)

"""Compiled (numba) area-weighted vertex normals: the fast twin of ``vertex_normals(..., weighting="area")``.

Called through `tpskin._fast.area_vertex_normals` (which applies the switch: from
``tpskin._fast.COMPILED_MIN_ELEMENTS`` faces on when numba is installed, or whenever
``TPSKIN_KERNELS=numba``). The readable numpy version in ``tpskin/normals.py`` is the reference;
``tests/test_normals.py`` checks they agree. One pass over the faces: the cross product
``(b - a) x (c - a)`` (the normal times twice the area) and its length are added to the three
corners; then every sum is divided by its length, or set to 0 where the sum is below ``tiny`` times
the vertex's total weight (the numpy version's rule).
"""

import numpy as np
from numba import njit


@njit(cache=True)
def _accumulate(vertices, faces, summed, total):
    for f in range(faces.shape[0]):
        a, b, c = faces[f, 0], faces[f, 1], faces[f, 2]
        ux = vertices[b, 0] - vertices[a, 0]
        uy = vertices[b, 1] - vertices[a, 1]
        uz = vertices[b, 2] - vertices[a, 2]
        vx = vertices[c, 0] - vertices[a, 0]
        vy = vertices[c, 1] - vertices[a, 1]
        vz = vertices[c, 2] - vertices[a, 2]
        nx = uy * vz - uz * vy
        ny = uz * vx - ux * vz
        nz = ux * vy - uy * vx
        w = np.sqrt(nx * nx + ny * ny + nz * nz)
        for k in (a, b, c):
            summed[k, 0] += nx
            summed[k, 1] += ny
            summed[k, 2] += nz
            total[k] += w


@njit(cache=True)
def _normalize(summed, total, tiny):
    for k in range(summed.shape[0]):
        x, y, z = summed[k, 0], summed[k, 1], summed[k, 2]
        length = np.sqrt(x * x + y * y + z * z)
        if length > tiny * total[k] and length > 0.0:
            summed[k, 0] = x / length
            summed[k, 1] = y / length
            summed[k, 2] = z / length
        else:
            summed[k, 0] = 0.0
            summed[k, 1] = 0.0
            summed[k, 2] = 0.0


def area_vertex_normals(vertices, faces, tiny):
    """Area-weighted unit vertex normals of validated ``vertices`` (n, 3) float64 and ``faces`` (m, 3) int64."""
    summed = np.zeros((len(vertices), 3))
    total = np.zeros(len(vertices))
    _accumulate(vertices, faces, summed, total)
    _normalize(summed, total, tiny)
    return summed

"""Shared fixtures: small meshes with known answers."""

import numpy as np
import pytest

#: tests/data/make_blender_files.py runs under Blender's Python (bpy), not under pytest
collect_ignore = ["data"]


def _icosahedron():
    t = (1.0 + 5.0**0.5) / 2.0
    v = np.array(
        [
            [-1, t, 0],
            [1, t, 0],
            [-1, -t, 0],
            [1, -t, 0],
            [0, -1, t],
            [0, 1, t],
            [0, -1, -t],
            [0, 1, -t],
            [t, 0, -1],
            [t, 0, 1],
            [-t, 0, -1],
            [-t, 0, 1],
        ],
        dtype=np.float64,
    )
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    f = np.array(
        [
            [0, 11, 5],
            [0, 5, 1],
            [0, 1, 7],
            [0, 7, 10],
            [0, 10, 11],
            [1, 5, 9],
            [5, 11, 4],
            [11, 10, 2],
            [10, 7, 6],
            [7, 1, 8],
            [3, 9, 4],
            [3, 4, 2],
            [3, 2, 6],
            [3, 6, 8],
            [3, 8, 9],
            [4, 9, 5],
            [2, 4, 11],
            [6, 2, 10],
            [8, 6, 7],
            [9, 8, 1],
        ],
        dtype=np.int64,
    )
    return v, f


@pytest.fixture
def icosahedron():
    """A unit icosahedron (12 vertices, 20 counter-clockwise faces): vertex normals equal the positions."""
    return _icosahedron()


@pytest.fixture
def tetrahedron():
    """The lecture's tetrahedron: coordinates (0,0,0), (1,0,0), (0,1,0), (0,0,1)."""
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=np.float64)
    f = np.array([[0, 1, 3], [0, 3, 2], [0, 2, 1], [1, 2, 3]], dtype=np.int64)  # as in the lecture
    return v, f

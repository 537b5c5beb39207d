"""Shared mesh geometry (tpskin._geometry): edges, face geometry, the cotangent Laplacian."""

import igl
import numpy as np
import pytest

from tpskin import _geometry as g
from tpskin import assets
from tpskin.topology import unique_edges


def test_unit_rows_leave_zero_rows_at_zero():
    out = g.unit_rows(np.array([[3.0, 4.0, 0.0], [0.0, 0.0, 0.0]]))
    assert out.tolist() == [[0.6, 0.8, 0.0], [0.0, 0.0, 0.0]]


def test_sorted_unique_matches_numpy():
    rng = np.random.default_rng(0)
    keys = rng.integers(0, 50, size=500)
    got = g.sorted_unique(keys)
    want = np.unique(keys, return_inverse=True, return_counts=True)
    for a, b in zip(got, want, strict=True):
        assert np.array_equal(a, b)


def test_polygon_edge_count_of_the_lecture_cube_is_12():
    quads = np.array(
        [[0, 1, 4, 2], [1, 5, 7, 4], [3, 6, 7, 5], [2, 6, 3, 0], [2, 4, 7, 6], [0, 3, 5, 1]]
    )
    assert g.polygon_edge_count(quads.ravel(), np.full(6, 4), 8) == 12
    torus = assets.torus()
    n_edges = len(unique_edges(torus.faces, torus.n_vertices))
    assert (
        g.polygon_edge_count(torus.faces.ravel(), np.full(torus.n_faces, 3), torus.n_vertices)
        == n_edges
    )


def test_face_geometry_gives_twice_the_area_and_the_angles():
    tet = assets.tetrahedron()
    double_area, cross, normals, angles = g.face_geometry(tet.vertices, tet.faces, angles=True)
    assert np.allclose(double_area, [1, 1, 1, np.sqrt(3)])
    assert np.allclose(np.linalg.norm(normals, axis=0), 1.0)
    assert np.allclose(cross, normals * double_area)
    assert np.allclose(angles.sum(axis=0), np.pi)


def test_cotangent_laplacian_matches_libigl():
    sphere = assets.icosphere(2)
    L, mass = g.cotangent_laplacian(sphere.vertices, sphere.faces)
    assert np.allclose(
        L.toarray(), igl.cotmatrix(sphere.vertices, sphere.faces).toarray(), atol=1e-12
    )
    M = igl.massmatrix(sphere.vertices, sphere.faces, igl.MASSMATRIX_TYPE_BARYCENTRIC)
    assert np.allclose(mass, M.diagonal(), atol=1e-12)
    assert np.allclose(L.sum(axis=1), 0.0, atol=1e-12)


def test_cotangent_laplacian_refuses_a_flat_face():
    vertices = np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0], [0, 1, 0]])
    with pytest.raises(ValueError, match=r"faces\[0\] = \[0, 1, 2\] is degenerate"):
        g.cotangent_laplacian(vertices, np.array([[0, 1, 2], [0, 1, 3]]))

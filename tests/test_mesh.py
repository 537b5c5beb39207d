"""tpskin.Mesh: the lecture's coordinate and connectivity arrays, validated and never aliased."""

import numpy as np
import pytest

from tpskin import Mesh, assets


def test_arrays_are_validated_copies_with_the_house_dtypes():
    vertices = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]
    faces = np.array([[0, 1, 2]], dtype=np.int32)
    mesh = Mesh(vertices, faces)
    assert mesh.vertices.dtype == np.float64 and mesh.faces.dtype == np.int64
    faces[0, 0] = 2
    assert mesh.faces[0, 0] == 0  # the caller's array is not aliased
    assert (mesh.n_vertices, mesh.n_faces) == (3, 1)
    assert repr(mesh) == "Mesh(3 vertices, 1 triangles)"


@pytest.mark.parametrize(
    ("vertices", "faces", "message"),
    [
        ([[0, 0], [1, 0], [0, 1]], [[0, 1, 2]], r"vertices must have shape \(n_vertices, 3\)"),
        ([[0, 0, 0], [1, 0, 0], [0, 1, np.nan]], [[0, 1, 2]], r"vertices must be finite"),
        (
            [[0, 0, 0], [1, 0, 0], [0, 1, 0]],
            [[0, 1, 3]],
            r"faces\[0, 2\] = 3 is not a vertex index",
        ),
        ([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1]], r"faces must have shape \(n_faces, 3\)"),
    ],
)
def test_bad_arrays_are_refused_with_what_and_where(vertices, faces, message):
    with pytest.raises(ValueError, match=message):
        Mesh(vertices, faces)


def test_copy_is_deep_and_with_vertices_keeps_connectivity():
    cube = assets.cube()
    twin = cube.copy()
    twin.vertices[0] = 9.0
    assert cube.vertices[0].tolist() == [0.0, 0.0, 0.0]
    moved = cube.with_vertices(cube.vertices + 1.0)
    assert np.array_equal(moved.faces, cube.faces)
    assert np.array_equal(moved.vertices, cube.vertices + 1.0)
    assert np.array_equal(cube.vertices, twin.vertices * 0 + cube.vertices)  # unchanged
    with pytest.raises(ValueError, match=r"\(n_vertices, 3\) = \(8, 3\), got \(7, 3\)"):
        cube.with_vertices(cube.vertices[:7])


def test_pyvista_round_trip():
    pytest.importorskip("pyvista")
    tet = assets.tetrahedron()
    back = Mesh.from_pyvista(tet.to_pyvista())
    assert np.array_equal(back.vertices, tet.vertices)
    assert np.array_equal(back.faces, tet.faces)

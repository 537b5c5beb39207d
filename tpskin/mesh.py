"""The `Mesh` container: a vertex array and a triangle array, nothing hidden.

See ``docs/conventions.md`` for the conventions every tpskin function shares.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ._validate import as_faces, as_points

__all__ = ["Mesh"]


@dataclass(eq=False)
class Mesh:
    """A triangle mesh: the lecture's *coordonnées* and *connectivité* arrays.

    Parameters
    ----------
    vertices : array_like, shape (n_vertices, 3)
        Vertex positions, stored as float64.
    faces : array_like, shape (n_faces, 3)
        Counter-clockwise vertex indices of each triangle, stored as int64.
    polygons : list of ndarray, optional
        The original polygons when the mesh was read from a file with quads or larger faces
        (``faces`` then holds their fan triangulation). ``None`` when the mesh is all triangles.
    face_colors : ndarray, optional
        Per-polygon colours read from a file, shape (n_polygons, k).
    vertex_colors : ndarray, optional
        Per-vertex colours (COFF), shape (n_vertices, k).
    extras : dict, optional
        What else a file carried, by name (`tpskin.read_off` documents its keys): ``"normals"``
        (n_vertices, 3), ``"texture_coords"`` (n_vertices, 2), ``"face_to_polygon"`` (n_faces,),
        ``"keyword"``, ``"n_edges"``, and for faces whose colours differ in kind
        ``"face_color_sizes"`` and ``"face_colormap_index"`` (n_polygons,).

    Examples
    --------
    >>> import numpy as np
    >>> tet = Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], [[0, 1, 3], [0, 3, 2], [0, 2, 1], [1, 2, 3]])
    >>> tet.n_vertices, tet.n_faces, tet.vertices.dtype, tet.faces.dtype
    (4, 4, dtype('float64'), dtype('int64'))
    >>> # the lecture's vertex[3*k+1]: the y coordinate of vertex k
    >>> k = 2
    >>> bool(tet.vertices.ravel()[3 * k + 1] == tet.vertices[k, 1] == 1.0)
    True
    """

    vertices: np.ndarray
    faces: np.ndarray
    polygons: list | None = None
    face_colors: np.ndarray | None = None
    vertex_colors: np.ndarray | None = None
    extras: dict = field(default_factory=dict)

    def __post_init__(self):
        self.vertices = as_points(self.vertices, "vertices")
        self.faces = as_faces(self.faces, len(self.vertices), "faces")

    @property
    def n_vertices(self) -> int:
        return int(self.vertices.shape[0])

    @property
    def n_faces(self) -> int:
        return int(self.faces.shape[0])

    def __repr__(self) -> str:
        extra = f", {len(self.polygons)} polygons" if self.polygons is not None else ""
        return f"Mesh({self.n_vertices} vertices, {self.n_faces} triangles{extra})"

    def copy(self) -> Mesh:
        """A deep copy."""
        return Mesh(
            self.vertices.copy(),
            self.faces.copy(),
            None if self.polygons is None else [p.copy() for p in self.polygons],
            None if self.face_colors is None else self.face_colors.copy(),
            None if self.vertex_colors is None else self.vertex_colors.copy(),
            dict(self.extras),
        )

    def with_vertices(self, vertices) -> Mesh:
        """The same connectivity with new vertex positions (the lecture's x' = f(x))."""
        out = self.copy()
        out.vertices = as_points(vertices, "vertices", sizes={"n_vertices": self.n_vertices})
        return out

    def to_pyvista(self):
        """Convert to a ``pyvista.PolyData`` (triangles; imports pyvista lazily)."""
        import pyvista as pv

        return pv.PolyData.from_regular_faces(self.vertices.copy(), self.faces)

    @classmethod
    def from_pyvista(cls, poly) -> Mesh:
        """Build a `Mesh` from a ``pyvista.PolyData``, triangulating polygons if needed."""
        if not poly.is_all_triangles:
            poly = poly.triangulate()
        return cls(np.asarray(poly.points, dtype=np.float64), poly.regular_faces)

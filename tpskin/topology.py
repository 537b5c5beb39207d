"""Neighbourhoods of a triangle mesh: the lecture's *structure de données : voisinage*.

An index array (the lecture's *connectivité*) says which vertices make each face, but not who is
next to whom. This module derives the neighbourhood information from ``faces`` alone:

* `one_ring` -- the *1-voisinage*: the vertices joined to each vertex by an edge;
* `vertex_faces` -- the faces around each vertex (*triangles voisins d'un point*, what vertex
  normals need);
* `face_adjacency` -- the face across each edge of each face (*triangles voisins d'un autre*);
* `unique_edges`, `boundary_edges`, `boundary_loops`, `euler_characteristic`;
* `half_edges` -- the *structure en demi-arête* (half-edge structure), in which every neighbourhood
  is a few array look-ups away;
* `check_manifold` -- says *where* a mesh is not an oriented manifold, the condition the half-edge
  structure needs (*limitée aux variétés*).

Every function takes plain arrays: ``faces`` of shape ``(n_faces, 3)`` (or a `tpskin.Mesh`) and an
optional ``n_vertices`` for meshes with isolated vertices (by default ``faces.max() + 1``).
Half-edges are numbered by corner: half-edge ``h = 3 * f + i`` goes from ``faces[f, i]`` to
``faces[f, (i + 1) % 3]``. Faces are counter-clockwise seen from outside (see docs/conventions.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_array
from scipy.sparse.csgraph import connected_components

from ._geometry import edge_keys, sorted_unique
from ._validate import as_array, as_faces, readonly_copy

__all__ = [
    "one_ring",
    "one_ring_csr",
    "vertex_faces",
    "vertex_faces_csr",
    "unique_edges",
    "face_adjacency",
    "boundary_edges",
    "boundary_loops",
    "euler_characteristic",
    "ManifoldReport",
    "check_manifold",
    "HalfEdges",
    "half_edges",
]

_SHOWN = 10  # how many offending items a report lists before "... and N more"


# ------------------------------------------------------------------------------------- input checks


def _count(n_vertices, used):
    """Validate ``n_vertices`` against the largest index used (``used`` = max index + 1)."""
    if n_vertices is None:
        return used
    if isinstance(n_vertices, bool) or not isinstance(n_vertices, (int, np.integer)):
        raise ValueError(f"n_vertices must be an int or None, got {n_vertices!r}")
    n_vertices = int(n_vertices)
    if n_vertices < used:
        raise ValueError(
            f"n_vertices = {n_vertices} is too small: the faces use vertex index {used - 1}"
        )
    return n_vertices


def _triangles(faces, n_vertices):
    """``(faces, n_vertices)`` validated: ``faces`` an int64 ``(n_faces, 3)`` array, or a `Mesh`."""
    if hasattr(faces, "faces") and hasattr(faces, "n_vertices"):  # a tpskin.Mesh
        if n_vertices is None:
            n_vertices = faces.n_vertices
        faces = faces.faces
    arr = as_array(faces, "faces", ("n_faces", 3), dtype=np.int64)
    if arr.size and arr.min() < 0:
        f, c = (int(i) for i in np.argwhere(arr < 0)[0])
        raise ValueError(f"faces[{f}, {c}] = {arr[f, c]} is not a vertex index: expected >= 0")
    n = _count(n_vertices, int(arr.max()) + 1 if arr.size else 0)
    return as_faces(arr, n), n


def _polygons(faces, n_vertices):
    """Triangles or polygons (index sequences, e.g. `Mesh.polygons`) as a list of 2-D int blocks.

    An array (or equal-length sequences) gives one block of shape (n_faces, n_corners); polygons of
    different sizes give one block of shape (1, n_corners) each.
    """
    if hasattr(faces, "faces") and hasattr(faces, "n_vertices"):
        return _polygons(faces.faces, faces.n_vertices if n_vertices is None else n_vertices)
    ragged = not isinstance(faces, np.ndarray) and len({len(p) for p in faces}) > 1
    if ragged:
        blocks = [
            as_array(p, f"faces[{k}]", ("n_corners",), dtype=np.int64)[None]
            for k, p in enumerate(faces)
        ]
    else:
        blocks = [as_array(faces, "faces", ("n_faces", "n_corners"), dtype=np.int64)]
    first = 0
    for block in blocks:
        if block.size and block.shape[1] < 3:
            k = first if len(blocks) > 1 else 0
            raise ValueError(f"faces[{k}] must have at least 3 vertices, got {block[0].tolist()}")
        if block.size and block.min() < 0:
            f, c = (int(i) for i in np.argwhere(block < 0)[0])
            raise ValueError(
                f"faces[{first + f}] holds a negative vertex index: {block[f].tolist()}"
            )
        first += len(block)
    used = max((int(b.max()) + 1 for b in blocks if b.size), default=0)
    return blocks, _count(n_vertices, used)


def _corner_pairs(blocks):
    """Every corner of every polygon: (vertex, next vertex, previous vertex), as int64 arrays."""
    vertex = np.concatenate([b.ravel() for b in blocks])
    nxt = np.concatenate([np.roll(b, -1, axis=1).ravel() for b in blocks])
    prv = np.concatenate([np.roll(b, 1, axis=1).ravel() for b in blocks])
    return vertex, nxt, prv


def _csr(rows, cols, n_rows):
    """CSR ``(indptr, indices)`` of the pairs ``(rows[k], cols[k])``: unique, sorted per row."""
    n_cols = int(cols.max()) + 1 if cols.size else 1
    keys = np.sort(rows * n_cols + cols)
    keys = keys[np.append(True, keys[1:] != keys[:-1])] if keys.size else keys
    rows, cols = keys // n_cols, keys % n_cols
    indptr = np.zeros(n_rows + 1, dtype=np.int64)
    np.cumsum(np.bincount(rows, minlength=n_rows), out=indptr[1:])
    return indptr, cols.astype(np.int64)


def _split(indptr, indices):
    """CSR to a list of arrays (one per row)."""
    return [indices[start:stop] for start, stop in zip(indptr[:-1], indptr[1:], strict=True)]


# ----------------------------------------------------------------------------------- neighbourhoods


def one_ring_csr(faces, n_vertices=None):
    """The 1-ring of every vertex in compressed sparse row form.

    Parameters
    ----------
    faces : array_like, shape (n_faces, 3), or list of polygons, or Mesh
        Triangles, or polygons as index sequences (such as `Mesh.polygons`): the neighbours are then
        joined by the polygons' edges, not by the diagonals of their triangulation.
    n_vertices : int, optional
        Number of vertices (default ``faces.max() + 1``); vertices used by no face get an empty
        ring.

    Returns
    -------
    indptr : ndarray, shape (n_vertices + 1,)
    indices : ndarray, shape (2 * n_edges,)
        The neighbours of vertex ``k`` are ``indices[indptr[k]:indptr[k + 1]]``, in increasing
        order.

    Notes
    -----
    This is the CSR form of the graph's adjacency matrix ``A`` (``A[i, j] = 1`` when an edge joins
    ``i`` and ``j``): ``scipy.sparse.csr_array((np.ones(len(indices)), indices, indptr))``. One flat
    array instead of a list of lists is the lecture's *compromis* between access time and memory.

    Examples
    --------
    >>> indptr, indices = one_ring_csr([[0, 1, 2], [0, 2, 3]])
    >>> indptr.tolist(), indices.tolist()
    ([0, 3, 5, 8, 10], [1, 2, 3, 0, 2, 0, 1, 3, 0, 2])
    """
    polys, n = _polygons(faces, n_vertices)
    vertex, nxt, _ = _corner_pairs(polys)
    rows = np.concatenate([vertex, nxt])
    cols = np.concatenate([nxt, vertex])
    return _csr(rows, cols, n)


def one_ring(faces, n_vertices=None, *, ordered=False):
    """The 1-ring (*1-voisinage*) of every vertex: the vertices joined to it by an edge.

    Parameters
    ----------
    faces : array_like, shape (n_faces, 3), or list of polygons, or Mesh
        Triangles, or polygons as index sequences such as `Mesh.polygons` (then the ring follows the
        polygons' edges: the lecture's cube has ``one_ring[0] = [1, 2, 3]`` on its quads).
    n_vertices : int, optional
        Number of vertices (default ``faces.max() + 1``); isolated vertices get an empty ring.
    ordered : bool, keyword-only
        ``False`` (default): each ring sorted by index (vectorised, fast). ``True``: each ring in
        order around its vertex, counter-clockwise seen from the side the face normals point to,
        starting at the smallest neighbour, or for a boundary vertex at the neighbour across its
        outgoing boundary edge (the ring then ends with the other boundary neighbour). This walks a
        Python loop over the corners, like the lecture's C++.

    Returns
    -------
    list of ndarray
        ``n_vertices`` int64 arrays.

    Raises
    ------
    ValueError
        With ``ordered=True``, when the faces around a vertex do not form one consistently oriented
        fan (see `check_manifold`).

    See Also
    --------
    one_ring_csr : the same in one flat array.

    Notes
    -----
    Around vertex ``k`` every face ``(..., p, k, n, ...)`` contributes the step ``n -> p`` (from the
    vertex after ``k`` to the vertex before it): counter-clockwise about the face normal, since
    ``(n - k) x (p - k)`` points along it. Chaining the steps walks around ``k``.

    Examples
    --------
    The lecture's cube: on its quads vertex 0 has three neighbours, the fan triangulation adds the
    two diagonals ``0-4`` and ``0-5``.

    >>> from tpskin import assets
    >>> cube = assets.cube()
    >>> one_ring(cube.polygons)[0].tolist(), one_ring(cube.polygons)[1].tolist()
    ([1, 2, 3], [0, 4, 5])
    >>> one_ring(cube.faces)[0].tolist()
    [1, 2, 3, 4, 5]

    In order around the vertex: the lecture's ``one_ring[1] = [5, 4, 0]`` is this cycle, started
    at 5.

    >>> one_ring(cube.polygons, ordered=True)[1].tolist()
    [0, 5, 4]
    """
    if not ordered:
        return _split(*one_ring_csr(faces, n_vertices))
    polys, n = _polygons(faces, n_vertices)
    steps = [{} for _ in range(n)]  # steps[k][a] = b: around k, a is followed by b
    for poly in (p for block in polys for p in block):
        for i, k in enumerate(poly.tolist()):
            a, b = int(poly[(i + 1) % len(poly)]), int(poly[i - 1])
            if a in steps[k]:
                raise ValueError(
                    f"vertex {k} is not a manifold, consistently oriented vertex: its edge to {a} "
                    "is used twice in the same direction (see check_manifold)"
                )
            steps[k][a] = b
    rings = []
    for k, step in enumerate(steps):
        if not step:
            rings.append(np.zeros(0, dtype=np.int64))
            continue
        starts = set(step) - set(step.values())  # a boundary neighbour: no step leads to it
        if len(starts) > 1:
            raise ValueError(
                f"vertex {k} is not a manifold vertex: its faces form {len(starts)} separate fans "
                "(a bow-tie, see check_manifold)"
            )
        current = min(starts) if starts else min(step)
        ring = [current]
        while current in step and step[current] != ring[0]:
            current = step[current]
            ring.append(current)
        if len(ring) != len(set(step) | set(step.values())):
            raise ValueError(
                f"vertex {k} is not a manifold vertex: its faces form more than one fan "
                "(a bow-tie, see check_manifold)"
            )
        rings.append(np.array(ring, dtype=np.int64))
    return rings


def vertex_faces_csr(faces, n_vertices=None):
    """The faces around every vertex in compressed sparse row form.

    Parameters
    ----------
    faces : array_like, shape (n_faces, 3), or Mesh
    n_vertices : int, optional
        Number of vertices (default ``faces.max() + 1``).

    Returns
    -------
    indptr : ndarray, shape (n_vertices + 1,)
    indices : ndarray, shape (3 * n_faces,) at most
        The faces using vertex ``k`` are ``indices[indptr[k]:indptr[k + 1]]``, in increasing order
        (a degenerate face using ``k`` twice is listed once).

    Examples
    --------
    >>> indptr, indices = vertex_faces_csr([[0, 1, 2], [0, 2, 3]])
    >>> indptr.tolist(), indices.tolist()
    ([0, 2, 3, 5, 6], [0, 1, 0, 0, 1, 1])
    """
    faces, n = _triangles(faces, n_vertices)
    corner_face = np.repeat(np.arange(len(faces), dtype=np.int64), 3)
    return _csr(faces.ravel(), corner_face, n)


def vertex_faces(faces, n_vertices=None):
    """The faces around every vertex (the lecture's V(k), what vertex normals sum over).

    Parameters
    ----------
    faces : array_like, shape (n_faces, 3), or Mesh
    n_vertices : int, optional
        Number of vertices (default ``faces.max() + 1``); isolated vertices get an empty array.

    Returns
    -------
    list of ndarray
        ``n_vertices`` int64 arrays of face indices, in increasing order.

    Examples
    --------
    Every vertex of the tetrahedron is in three of its four faces:

    >>> tet_faces = [[0, 1, 3], [0, 3, 2], [0, 2, 1], [1, 2, 3]]
    >>> [f.tolist() for f in vertex_faces(tet_faces)]
    [[0, 1, 2], [0, 2, 3], [1, 2, 3], [0, 1, 3]]
    """
    return _split(*vertex_faces_csr(faces, n_vertices))


# -------------------------------------------------------------------------------------------- edges


def _half_edge_keys(faces, n):
    """Origin, target and undirected key ``min * n + max`` of every half-edge ``3 * f + i``."""
    origin = faces.ravel()
    target = np.roll(faces, -1, axis=1).ravel()
    return origin, target, edge_keys(origin, target, n)


def unique_edges(faces, n_vertices=None, *, return_inverse=False):
    """The edges of a triangle mesh, each once.

    Parameters
    ----------
    faces : array_like, shape (n_faces, 3), or Mesh
    n_vertices : int, optional
    return_inverse : bool, keyword-only
        Also return which edge each half-edge lies on.

    Returns
    -------
    edges : ndarray, shape (n_edges, 2)
        Rows ``(i, j)`` with ``i < j``, sorted.
    inverse : ndarray, shape (3 * n_faces,), only if ``return_inverse``
        ``edges[inverse[3 * f + i]]`` is the edge from ``faces[f, i]`` to ``faces[f, (i + 1) % 3]``.

    Examples
    --------
    A closed mesh has 3/2 edges per face: 6 for the tetrahedron.

    >>> unique_edges([[0, 1, 3], [0, 3, 2], [0, 2, 1], [1, 2, 3]]).tolist()
    [[0, 1], [0, 2], [0, 3], [1, 2], [1, 3], [2, 3]]
    """
    faces, n = _triangles(faces, n_vertices)
    _, _, key = _half_edge_keys(faces, n)
    keys, inverse, _ = sorted_unique(key)
    edges = np.stack([keys // max(n, 1), keys % max(n, 1)], axis=1).astype(np.int64)
    return (edges, inverse.astype(np.int64)) if return_inverse else edges


def face_adjacency(faces, n_vertices=None):
    """The face across each edge of each face (*triangles voisins d'un autre*).

    Parameters
    ----------
    faces : array_like, shape (n_faces, 3), or Mesh
    n_vertices : int, optional

    Returns
    -------
    ndarray, shape (n_faces, 3)
        ``adjacency[f, i]`` is the face sharing the edge from ``faces[f, i]`` to
        ``faces[f, (i + 1) % 3]`` (half-edge ``3 * f + i``), or ``-1`` across a boundary. Same
        convention as libigl's
        ``triangle_triangle_adjacency``. Orientation is not checked.

    Raises
    ------
    ValueError
        When an edge is shared by more than two faces (naming it).

    Examples
    --------
    Two triangles glued along the edge 0-2:

    >>> face_adjacency([[0, 1, 2], [0, 2, 3]]).tolist()
    [[-1, -1, 1], [0, -1, -1]]
    """
    faces, n = _triangles(faces, n_vertices)
    origin, target, key = _half_edge_keys(faces, n)
    order = np.argsort(key, kind="stable")
    sorted_key = key[order]
    triple = np.flatnonzero(sorted_key[2:] == sorted_key[:-2])
    if len(triple):
        h = order[triple[0]]
        shared = np.flatnonzero(key == key[h]) // 3
        raise ValueError(
            f"edge ({min(origin[h], target[h])}, {max(origin[h], target[h])}) is shared by "
            f"{len(shared)} faces {shared.tolist()}: face adjacency needs at most two faces per "
            "edge"
        )
    adjacency = np.full(3 * len(faces), -1, dtype=np.int64)
    pair = np.flatnonzero(sorted_key[1:] == sorted_key[:-1])
    first, second = order[pair], order[pair + 1]
    adjacency[first] = second // 3
    adjacency[second] = first // 3
    return adjacency.reshape(-1, 3)


def boundary_edges(faces, n_vertices=None):
    """The edges used by exactly one face, directed as in that face.

    Parameters
    ----------
    faces : array_like, shape (n_faces, 3), or Mesh
    n_vertices : int, optional

    Returns
    -------
    ndarray, shape (n_boundary_edges, 2)
        ``(origin, target)`` rows in the order of the faces. Empty for a closed mesh. With
        counter-clockwise faces the surface lies to the left of each boundary edge.

    Examples
    --------
    >>> boundary_edges([[0, 1, 2], [0, 2, 3]]).tolist()
    [[0, 1], [1, 2], [2, 3], [3, 0]]
    >>> len(boundary_edges([[0, 1, 3], [0, 3, 2], [0, 2, 1], [1, 2, 3]]))
    0
    """
    faces, n = _triangles(faces, n_vertices)
    origin, target, key = _half_edge_keys(faces, n)
    _, inverse, counts = sorted_unique(key)
    alone = counts[inverse] == 1
    return np.stack([origin[alone], target[alone]], axis=1)


def boundary_loops(faces, n_vertices=None):
    """The boundary of the mesh as closed loops of vertices (*bord*).

    Parameters
    ----------
    faces : array_like, shape (n_faces, 3), or Mesh
    n_vertices : int, optional

    Returns
    -------
    list of ndarray
        One int64 array of vertex indices per loop, following the boundary edges' direction (the
        surface on the left for counter-clockwise faces), each loop starting at its smallest vertex,
        loops sorted by that vertex. Empty for a closed mesh.

    Raises
    ------
    ValueError
        When a vertex has several outgoing boundary edges (a non-manifold boundary vertex), naming
        it.

    Examples
    --------
    A square made of two triangles has one boundary loop of four vertices:

    >>> [loop.tolist() for loop in boundary_loops([[0, 1, 2], [0, 2, 3]])]
    [[0, 1, 2, 3]]
    """
    edges = boundary_edges(faces, n_vertices)
    origins, _, counts = sorted_unique(edges[:, 0])
    if np.any(counts > 1):
        v = int(origins[np.argmax(counts > 1)])
        raise ValueError(
            f"vertex {v} starts {int(counts.max())} boundary edges: the boundary is not a set of "
            "simple loops there (a non-manifold vertex, see check_manifold)"
        )
    following = dict(zip(edges[:, 0].tolist(), edges[:, 1].tolist(), strict=True))
    loops = []
    for start in sorted(following):
        if start not in following:
            continue  # already on a loop
        loop = [start]
        current = following.pop(start)
        while current != start:
            loop.append(current)
            current = following.pop(current)
        loops.append(np.array(loop, dtype=np.int64))
    return loops


def euler_characteristic(faces, n_vertices=None):
    """The Euler characteristic ``chi = V - E + F``.

    Parameters
    ----------
    faces : array_like, shape (n_faces, 3), or Mesh
    n_vertices : int, optional
        ``V``; by default ``faces.max() + 1`` (isolated vertices given here are counted).

    Returns
    -------
    int

    Notes
    -----
    For a closed connected orientable surface of genus ``g`` (``g`` holes through it),
    ``chi = 2 - 2 g``: 2 for anything shaped like a sphere, 0 for a torus. Each boundary loop
    removes one more.

    Examples
    --------
    >>> euler_characteristic([[0, 1, 3], [0, 3, 2], [0, 2, 1], [1, 2, 3]])
    2
    """
    faces, n = _triangles(faces, n_vertices)
    return int(n - len(unique_edges(faces, n)) + len(faces))


# ---------------------------------------------------------------------------------- manifold checks


def _listing(items, show):
    """``"a, b, c ... and 7 more"`` for a report."""
    text = "; ".join(show(item) for item in items[:_SHOWN])
    return text + (f" ... and {len(items) - _SHOWN} more" if len(items) > _SHOWN else "")


@dataclass(frozen=True, eq=False)
class ManifoldReport:
    """What `check_manifold` found: where a triangle mesh fails to be an oriented manifold.

    Attributes
    ----------
    n_vertices, n_faces : int
    degenerate_faces : ndarray, shape (k,)
        Faces using a vertex twice, such as ``[3, 3, 5]``.
    duplicate_faces : list of ndarray
        Groups of faces using the same three vertices (in any order).
    non_manifold_edges : list of ((int, int), ndarray)
        Edges ``(i, j)``, ``i < j``, shared by more than two faces, with those faces.
    misoriented_edges : list of ((int, int), ndarray)
        Edges ``(i, j)`` whose two faces both go from ``i`` to ``j``: neighbours with opposite
        orientations (one of them is clockwise; on a Moebius strip some edge always is).
    non_manifold_vertices : list of (int, int)
        ``(vertex, n_fans)`` for vertices whose faces form ``n_fans > 1`` separate fans (a bow-tie:
        two cones touching at their tip).
    boundary_edges : ndarray, shape (n_boundary_edges, 2)
        Directed edges used by one face (allowed: a manifold may have a boundary).
    isolated_vertices : ndarray
        Vertices used by no face (allowed).

    Notes
    -----
    ``bool(report)`` is `is_oriented_manifold`; ``print(report)`` says where the problems are.
    """

    n_vertices: int
    n_faces: int
    degenerate_faces: np.ndarray
    duplicate_faces: list
    non_manifold_edges: list
    misoriented_edges: list
    non_manifold_vertices: list
    boundary_edges: np.ndarray
    isolated_vertices: np.ndarray

    @property
    def is_manifold(self) -> bool:
        """No degenerate or duplicate face, at most two faces per edge, one fan per vertex."""
        return not (
            len(self.degenerate_faces)
            or self.duplicate_faces
            or self.non_manifold_edges
            or self.non_manifold_vertices
        )

    @property
    def is_oriented(self) -> bool:
        """Every pair of neighbouring faces runs along their shared edge in opposite directions."""
        return not self.misoriented_edges

    @property
    def is_oriented_manifold(self) -> bool:
        """Both: what `half_edges` needs."""
        return self.is_manifold and self.is_oriented

    @property
    def is_closed(self) -> bool:
        """No boundary edge (the mesh encloses a volume if it is also an oriented manifold)."""
        return len(self.boundary_edges) == 0

    def __bool__(self) -> bool:
        return self.is_oriented_manifold

    def problems(self) -> list[str]:
        """One line per kind of problem, naming where it is (empty for an oriented manifold)."""
        lines = []
        if len(self.degenerate_faces):
            lines.append(
                f"{len(self.degenerate_faces)} degenerate face(s) (a repeated vertex): "
                + _listing(self.degenerate_faces.tolist(), lambda f: f"face {f}")
            )
        if self.duplicate_faces:
            lines.append(
                f"{len(self.duplicate_faces)} group(s) of duplicate faces (same three vertices): "
                + _listing(self.duplicate_faces, lambda g: f"faces {g.tolist()}")
            )
        if self.non_manifold_edges:
            lines.append(
                f"{len(self.non_manifold_edges)} edge(s) shared by more than two faces: "
                + _listing(
                    self.non_manifold_edges, lambda e: f"edge {e[0]} in faces {e[1].tolist()}"
                )
            )
        if self.misoriented_edges:
            lines.append(
                f"{len(self.misoriented_edges)} edge(s) between inconsistently oriented faces "
                "(both faces run along the edge the same way; flip one): "
                + _listing(
                    self.misoriented_edges,
                    lambda e: f"edge {e[0]} in faces {e[1].tolist()}",
                )
            )
        if self.non_manifold_vertices:
            lines.append(
                f"{len(self.non_manifold_vertices)} non-manifold vertex(es) whose faces form "
                "separate fans (a bow-tie): "
                + _listing(self.non_manifold_vertices, lambda v: f"vertex {v[0]} ({v[1]} fans)")
            )
        return lines

    def __str__(self) -> str:
        head = f"mesh with {self.n_vertices} vertices and {self.n_faces} faces"
        shape = (
            "closed (no boundary edge)"
            if self.is_closed
            else f"with {len(self.boundary_edges)} boundary edge(s)"
        )
        extra = (
            f", {len(self.isolated_vertices)} isolated vertex(es)"
            if len(self.isolated_vertices)
            else ""
        )
        if self.is_oriented_manifold:
            return f"{head}: an oriented manifold, {shape}{extra}"
        body = "\n".join(f"  - {line}" for line in self.problems())
        return f"{head}: NOT an oriented manifold, {shape}{extra}\n{body}"

    def __repr__(self) -> str:
        return f"<ManifoldReport: {str(self).splitlines()[0]}>"


def check_manifold(faces, n_vertices=None):
    """Say whether, and where, a triangle mesh fails to be an oriented manifold (*variété*).

    An oriented 2-manifold (possibly with boundary) is what the half-edge structure needs: every
    edge lies on one or two faces, which run along it in opposite directions, and the faces around
    every vertex form a single fan (a disc, or a half-disc on the boundary).

    Parameters
    ----------
    faces : array_like, shape (n_faces, 3), or Mesh
    n_vertices : int, optional

    Returns
    -------
    ManifoldReport
        True-ish when the mesh is an oriented manifold; ``print`` it to see where it is not.

    Notes
    -----
    The fans are found as connected components of the graph of *corners* (a face seen from one of
    its vertices), two corners at the same vertex being joined when their faces share an edge
    through it. Degenerate faces are left out of the edge and fan checks.

    Examples
    --------
    Two triangles touching at a single vertex (a bow-tie):

    >>> report = check_manifold([[0, 1, 2], [2, 3, 4]])
    >>> bool(report), report.non_manifold_vertices
    (False, [(2, 2)])
    >>> print(report)
    mesh with 5 vertices and 2 faces: NOT an oriented manifold, with 6 boundary edge(s)
      - 1 non-manifold vertex(es) whose faces form separate fans (a bow-tie): vertex 2 (2 fans)
    >>> print(check_manifold([[0, 1, 3], [0, 3, 2], [0, 2, 1], [1, 2, 3]]))
    mesh with 4 vertices and 4 faces: an oriented manifold, closed (no boundary edge)
    """
    faces, n = _triangles(faces, n_vertices)
    m = len(faces)
    a, b, c = faces.T
    is_degenerate = (a == b) | (b == c) | (c == a)
    degenerate, good = np.flatnonzero(is_degenerate), np.flatnonzero(~is_degenerate)

    # duplicates: the same vertex set, in any order
    sorted_faces = np.sort(faces[good], axis=1)
    order = np.lexsort(sorted_faces.T[::-1])  # rows in lexicographic order: equal rows side by side
    rows = sorted_faces[order]
    new = np.ones(len(rows), dtype=bool)
    new[1:] = np.any(rows[1:] != rows[:-1], axis=1)
    group_starts = np.flatnonzero(new)
    group_sizes = np.diff(np.append(group_starts, len(rows)))
    duplicates = [
        np.sort(good[order[start : start + size]])
        for start, size in zip(
            group_starts[group_sizes > 1], group_sizes[group_sizes > 1], strict=True
        )
    ]

    # edges, from the half-edges of the non-degenerate faces
    h = (3 * good[:, None] + np.arange(3)).ravel()
    origin, target, key = _half_edge_keys(faces, n)
    origin, target, key = origin[h], target[h], key[h]
    order = np.argsort(key, kind="stable")
    h, origin, target, key = h[order], origin[order], target[order], key[order]
    starts = np.flatnonzero(np.r_[True, key[1:] != key[:-1]])
    sizes = np.diff(np.r_[starts, len(key)])

    def edge(s):
        return (int(min(origin[s], target[s])), int(max(origin[s], target[s])))

    non_manifold_edges = [
        (edge(s), h[s : s + k] // 3)
        for s, k in zip(starts[sizes > 2], sizes[sizes > 2], strict=True)
    ]
    pairs = starts[sizes == 2]
    same_way = pairs[origin[pairs] == origin[pairs + 1]]
    misoriented = [(edge(s), h[s : s + 2] // 3) for s in same_way]
    alone = starts[sizes == 1]
    boundary = np.stack([origin[alone], target[alone]], axis=1)
    boundary = boundary[np.argsort(h[alone], kind="stable")]

    # fans: corners (named by the half-edge leaving them) joined across shared edges
    corner_at_min = np.where(origin < target, h, 3 * (h // 3) + (h + 1) % 3)  # corner at min(edge)
    corner_at_max = np.where(origin < target, 3 * (h // 3) + (h + 1) % 3, h)
    same = np.flatnonzero(key[1:] == key[:-1])
    links_from = np.concatenate([corner_at_min[same], corner_at_max[same]])
    links_to = np.concatenate([corner_at_min[same + 1], corner_at_max[same + 1]])
    graph = coo_array(
        (np.ones(len(links_from)), (links_from, links_to)), shape=(3 * m, 3 * m)
    ).tocsr()
    n_components, label = connected_components(graph, directed=False)
    corner_vertex = faces.ravel()
    used = np.zeros(3 * m, dtype=bool)
    used[(3 * good[:, None] + np.arange(3)).ravel()] = True
    component_vertex = np.full(n_components, -1, dtype=np.int64)
    component_vertex[label[used]] = corner_vertex[used]
    fans = np.bincount(component_vertex[component_vertex >= 0], minlength=n)
    bad_vertices = [(int(v), int(fans[v])) for v in np.flatnonzero(fans > 1)]
    referenced = np.zeros(n, dtype=bool)
    referenced[faces.ravel()] = True

    return ManifoldReport(
        n_vertices=n,
        n_faces=m,
        degenerate_faces=degenerate.astype(np.int64),
        duplicate_faces=duplicates,
        non_manifold_edges=non_manifold_edges,
        misoriented_edges=misoriented,
        non_manifold_vertices=bad_vertices,
        boundary_edges=boundary.astype(np.int64).reshape(-1, 2),
        isolated_vertices=np.flatnonzero(~referenced).astype(np.int64),
    )


# --------------------------------------------------------------------------------------- half-edges


@dataclass(frozen=True, eq=False)
class HalfEdges:
    """The half-edge structure (*structure en demi-arête*) of an oriented manifold triangle mesh.

    Build it with `half_edges`. Each edge is split into two half-edges, one per side, each belonging
    to the face on its left. Half-edge ``h = 3 * f + i`` of face ``f`` goes from ``faces[f, i]`` to
    ``faces[f, (i + 1) % 3]``. All arrays are read-only int64.

    Attributes
    ----------
    faces : ndarray, shape (n_faces, 3)
    origin : ndarray, shape (n_half_edges,)
        The vertex a half-edge leaves.
    face : ndarray, shape (n_half_edges,)
        The face it belongs to (``h // 3``).
    next : ndarray, shape (n_half_edges,)
        The following half-edge in the same face (counter-clockwise); ``next[next[next[h]]] == h``.
    prev : ndarray, shape (n_half_edges,)
        The preceding half-edge in the same face (``next[next[h]]``).
    twin : ndarray, shape (n_half_edges,)
        The opposite half-edge, in the neighbouring face, or ``-1`` on the boundary;
        ``twin[twin[h]] == h`` and ``origin[twin[h]] == origin[next[h]]``.
    vertex_half_edge : ndarray, shape (n_vertices,)
        One half-edge leaving each vertex (``-1`` for an isolated vertex); on the boundary, the
        boundary half-edge leaving it, so that a counter-clockwise walk from it visits the whole
        fan.
    face_half_edge : ndarray, shape (n_faces,)
        One half-edge of each face (``3 * f``).

    Notes
    -----
    Walking around a vertex: if ``h`` leaves ``v``, then ``twin[prev[h]]`` is the next half-edge
    leaving ``v`` counter-clockwise (seen from outside), and ``next[twin[h]]`` the next one
    clockwise.
    """

    faces: np.ndarray
    origin: np.ndarray
    face: np.ndarray
    next: np.ndarray
    prev: np.ndarray
    twin: np.ndarray
    vertex_half_edge: np.ndarray
    face_half_edge: np.ndarray

    @property
    def n_vertices(self) -> int:
        return len(self.vertex_half_edge)

    @property
    def n_faces(self) -> int:
        return len(self.faces)

    @property
    def n_half_edges(self) -> int:
        return len(self.origin)

    def target(self, h):
        """The vertex a half-edge (or an array of them) points to: ``origin[next[h]]``."""
        return self.origin[self.next[h]]

    def is_boundary_vertex(self, v) -> bool:
        """Whether vertex ``v`` is on the boundary (has an outgoing half-edge without twin)."""
        h = int(self.vertex_half_edge[v])
        return h >= 0 and self.twin[h] == -1

    def outgoing(self, v):
        """The half-edges leaving vertex ``v``, counter-clockwise (seen from outside).

        On the boundary the walk starts at the outgoing boundary half-edge and stops at the other
        boundary.
        """
        start = int(self.vertex_half_edge[v])
        out = []
        h = start
        while h >= 0:
            out.append(h)
            h = int(self.twin[self.prev[h]])
            if h == start:
                break
        return np.array(out, dtype=np.int64)

    def vertex_ring(self, v):
        """The neighbours of vertex ``v`` in counter-clockwise order, by walking the half-edges.

        Examples
        --------
        >>> he = half_edges([[0, 1, 3], [0, 3, 2], [0, 2, 1], [1, 2, 3]])
        >>> he.vertex_ring(0).tolist()  # the tetrahedron's corner at the origin, seen from outside
        [1, 3, 2]
        """
        out = self.outgoing(v)
        ring = self.target(out)
        if len(out) and self.twin[out[0]] == -1:  # boundary: the last neighbour closes the fan
            ring = np.append(ring, self.origin[self.prev[out[-1]]])
        return ring

    def vertex_faces(self, v):
        """The faces around vertex ``v`` in counter-clockwise order."""
        return self.face[self.outgoing(v)]

    def face_neighbours(self, f):
        """The faces across the three edges of face ``f`` (``-1`` across the boundary)."""
        h = 3 * int(f) + np.arange(3)
        twin = self.twin[h]
        return np.where(twin >= 0, self.face[twin], -1)


def half_edges(faces, n_vertices=None):
    """Build the half-edge structure of an oriented manifold triangle mesh.

    Parameters
    ----------
    faces : array_like, shape (n_faces, 3), or Mesh
    n_vertices : int, optional
        Number of vertices (default ``faces.max() + 1``); isolated vertices are allowed.

    Returns
    -------
    HalfEdges

    Raises
    ------
    ValueError
        When the mesh is not an oriented manifold, naming the first offending face, edge or vertex
        (`check_manifold` lists them all).

    Notes
    -----
    The twin of ``i -> j`` is ``j -> i``: sorting the half-edges by the key ``i * n + j`` and
    looking up ``j * n + i`` finds every twin in ``O(n log n)``, with no Python loop.

    Examples
    --------
    >>> he = half_edges([[0, 1, 3], [0, 3, 2], [0, 2, 1], [1, 2, 3]])
    >>> he.n_half_edges, bool((he.twin[he.twin] == range(12)).all())
    (12, True)
    >>> half_edges([[0, 1, 2], [1, 2, 3]])  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: faces are not an oriented manifold: ... edge (1, 2) in faces [0, 1]
    """
    faces, n = _triangles(faces, n_vertices)
    report = check_manifold(faces, n)
    if not report:
        raise ValueError(f"faces are not an oriented manifold: {report.problems()[0]}")
    m = len(faces)
    h = np.arange(3 * m, dtype=np.int64)
    origin = faces.ravel()
    target = np.roll(faces, -1, axis=1).ravel()
    nxt = 3 * (h // 3) + (h + 1) % 3
    prv = 3 * (h // 3) + (h + 2) % 3
    key = origin * n + target
    order = np.argsort(key)
    sorted_key = key[order]
    wanted = target * n + origin
    where = np.minimum(np.searchsorted(sorted_key, wanted), max(len(key) - 1, 0))
    found = sorted_key[where] == wanted if len(key) else np.zeros(0, dtype=bool)
    twin = np.where(found, order[where] if len(key) else h, -1)

    vertex_half_edge = np.full(n, -1, dtype=np.int64)
    vertex_half_edge[origin[::-1]] = h[::-1]  # any outgoing half-edge (the first one wins)
    on_boundary = twin == -1
    vertex_half_edge[origin[on_boundary]] = h[on_boundary]  # prefer the boundary one
    return HalfEdges(
        faces=readonly_copy(faces, np.int64),
        origin=readonly_copy(origin, np.int64),
        face=readonly_copy(h // 3, np.int64),
        next=readonly_copy(nxt, np.int64),
        prev=readonly_copy(prv, np.int64),
        twin=readonly_copy(twin, np.int64),
        vertex_half_edge=readonly_copy(vertex_half_edge, np.int64),
        face_half_edge=readonly_copy(3 * np.arange(m), np.int64),
    )

"""Face and vertex normals: the lecture's *normale d'un maillage*.

A flat face has one normal, ``(b - a) x (c - a)`` normalised. A smooth look (*aspect lisse*) needs
one normal per vertex, a weighted mean of the normals of the faces around it. The lecture's plain
mean (*moyenne de normales, faux mais répandue*) depends on how the surface happens to be cut into
triangles; weighting by area or by corner angle depends on it less (`vertex_normals`).

Zero instead of NaN: a face with no area, or a vertex with no face or whose face normals cancel, has
no direction; it gets the zero vector, silently, so that arrays stay finite (check ``norm == 0`` to
find them).
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import csc_array

from . import _fast
from ._geometry import TINY, face_geometry, unit_columns
from ._validate import as_array, as_faces, as_points
from .topology import vertex_faces

__all__ = [
    "face_normals",
    "face_areas",
    "face_angles",
    "vertex_normals",
    "vertex_normals_loop",
    "NORMAL_WEIGHTINGS",
]

#: The accepted ``weighting`` names of `vertex_normals`.
NORMAL_WEIGHTINGS = ("uniform", "area", "angle")


def _inputs(vertices, faces):
    vertices = as_points(vertices, "vertices")
    faces = as_array(faces, "faces", ("n_faces", 3), dtype=np.int64)
    if faces.size and (faces.min() < 0 or faces.max() >= len(vertices)):
        as_faces(faces, len(vertices), "faces")  # raises, naming the first bad index
    return vertices, faces  # (the same checks as as_faces, in 3 ms instead of 14 on 1M faces)


def face_normals(vertices, faces, *, normalize=True):
    """The normal of every face, ``(b - a) x (c - a)`` normalised.

    Parameters
    ----------
    vertices : array_like, shape (n_vertices, 3)
    faces : array_like, shape (n_faces, 3)
        Counter-clockwise seen from outside, so the normals point out (see docs/conventions.md).
    normalize : bool, keyword-only
        ``True`` (default): unit vectors. ``False``: the raw cross products, whose length is twice
        the face's area (*area-weighted* normals, what `vertex_normals` sums with
        ``weighting="area"``).

    Returns
    -------
    ndarray, shape (n_faces, 3)
        Degenerate faces (zero area up to rounding: a repeated vertex, or three aligned vertices)
        get the zero vector, never NaN.

    Notes
    -----
    For a face ``(a, b, c)``: ``n = (b - a) x (c - a) / ||(b - a) x (c - a)||``. The right-hand
    rule: curl the fingers along ``a -> b -> c``, the thumb points along ``n``. A face counts as
    degenerate when ``||(b - a) x (c - a)|| <= 1e-12 ||b - a|| ||c - a||`` (the sine of its angle at
    ``a`` is below ``1e-12``).

    Examples
    --------
    The face ``(0, 2, 1)`` of the lecture's tetrahedron lies in the plane ``z = 0`` and looks down:

    >>> tet_vertices = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]
    >>> face_normals(tet_vertices, [[0, 2, 1], [0, 0, 1]]).tolist()
    [[0.0, 0.0, -1.0], [0.0, 0.0, 0.0]]
    >>> face_normals(tet_vertices, [[1, 2, 3]], normalize=False).tolist()  # length 2 x area
    [[1.0, 1.0, 1.0]]
    """
    vertices, faces = _inputs(vertices, faces)
    _, cross, normals, _ = face_geometry(vertices, faces, unit=normalize)
    return np.ascontiguousarray((normals if normalize else cross).T)


def face_areas(vertices, faces):
    """The area of every face, ``||(b - a) x (c - a)|| / 2``.

    Parameters
    ----------
    vertices : array_like, shape (n_vertices, 3)
    faces : array_like, shape (n_faces, 3)

    Returns
    -------
    ndarray, shape (n_faces,)

    Examples
    --------
    The lecture's tetrahedron: three right triangles of area 1/2 and an equilateral one of side
    sqrt(2).

    >>> areas = face_areas([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]],
    ...                    [[0, 1, 3], [0, 3, 2], [0, 2, 1], [1, 2, 3]])
    >>> bool(np.allclose(areas, [0.5, 0.5, 0.5, np.sqrt(3) / 2]))
    True
    """
    vertices, faces = _inputs(vertices, faces)
    return 0.5 * face_geometry(vertices, faces, unit=False)[0]


def face_angles(vertices, faces):
    """The interior angle of every face at each of its corners, in radians.

    Parameters
    ----------
    vertices : array_like, shape (n_vertices, 3)
    faces : array_like, shape (n_faces, 3)

    Returns
    -------
    ndarray, shape (n_faces, 3)
        ``angles[f, i]`` is the angle at vertex ``faces[f, i]``. Each row sums to pi; a corner with
        a zero-length edge has angle 0.

    Notes
    -----
    The angle between the edges ``u`` and ``v`` leaving a corner is ``atan2(||u x v||, u . v)``
    rather than ``arccos(u . v / (||u|| ||v||))``: as accurate near 0 and pi, and no division.
    ``||u x v||`` is twice the area at every corner, so one cross product serves all three.

    Examples
    --------
    >>> bool(np.allclose(face_angles([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]]),
    ...                  [[np.pi / 2, np.pi / 4, np.pi / 4]]))
    True
    """
    return np.ascontiguousarray(
        face_geometry(*_inputs(vertices, faces), unit=False, angles=True)[3].T
    )


def _check_weighting(weighting):
    if not isinstance(weighting, str) or weighting not in NORMAL_WEIGHTINGS:
        raise ValueError(
            f"weighting must be one of {', '.join(repr(w) for w in NORMAL_WEIGHTINGS)}, "
            f"got {weighting!r}"
        )


def _corner_matrix(faces, n_vertices, corner_weights):
    """The sparse (n_vertices, n_faces) matrix ``W``, ``W[k, f]`` = the weight of face ``f`` at its
    corner ``k`` (zero where ``k`` is not a corner of ``f``): ``W @ face_vectors`` then sums over
    the faces around every vertex at once.

    Column ``f`` holds the three corners of face ``f``, so the compressed-column arrays are just
    ``faces.ravel()`` and ``0, 3, 6, ...``: no sorting needed.
    """
    n_faces = len(faces)
    indptr = np.arange(0, 3 * n_faces + 1, 3)
    return csc_array((corner_weights.ravel(), faces.ravel(), indptr), shape=(n_vertices, n_faces))


def vertex_normals(vertices, faces, weighting="uniform", *, kernels=None):
    r"""One normal per vertex: the weighted mean of the normals of the faces around it.

    Parameters
    ----------
    vertices : array_like, shape (n_vertices, 3)
    faces : array_like, shape (n_faces, 3)
        Counter-clockwise seen from outside (see docs/conventions.md).
    weighting : {"uniform", "area", "angle"}
        How much each face around the vertex counts:

        - ``"uniform"``: all the same, the lecture's formula (*faux mais répandue*);
        - ``"area"``: by the face's area (large faces count more; the cheapest, as the cross
          product's length is already twice the area);
        - ``"angle"``: by the face's interior angle at the vertex (Thürmer and Wüthrich),
          independent of how a flat region around the vertex is cut into triangles.
    kernels : {"auto", "numpy", "numba"}, optional
        Which implementation computes ``"area"`` normals (the one switch, see `tpskin._fast`): by
        default the ``TPSKIN_KERNELS`` environment variable, else ``"auto"``, the compiled kernel
        from ``tpskin._fast.COMPILED_MIN_ELEMENTS`` faces on when numba can be imported. The same
        normals either way; the other weightings always run numpy.

    Returns
    -------
    ndarray, shape (n_vertices, 3)
        Unit vectors; the zero vector, never NaN, for an isolated vertex and for a vertex whose
        weighted sum vanishes (its face normals cancel, e.g. two opposite faces), see Notes.

    Raises
    ------
    ValueError
        For an unknown ``weighting`` (listing the choices) or ``kernels``, or badly shaped arrays.
    ImportError
        For ``kernels="numba"`` with ``"area"`` when numba is not installed.

    Notes
    -----
    With ``V(k)`` the faces around vertex ``k`` (*faces voisines*) and ``n_i`` the unit normal of
    face ``i``:

    .. math:: \mathbf{n}_k = \frac{\sum_{i \in V(k)} w_{ik} \mathbf{n}_i}
              {\left\| \sum_{i \in V(k)} w_{ik} \mathbf{n}_i \right\|}

    with ``w_ik = 1`` (uniform), ``w_ik = area_i`` (area) or ``w_ik = angle of face i at k``
    (angle). The sum is zero (and ``n_k`` the zero vector) when its length is below
    ``1e-12 * sum_i w_ik``. Degenerate faces have no normal and count for nothing.

    How much the choice matters, as the largest angle to the exact normal: nothing on a mesh
    symmetric about each vertex (the icosahedron); on a fine even sphere (``assets.icosphere(3)``)
    0.5 degrees uniform, 0.7 area, 0.3 angle; on a UV sphere (``assets.uv_sphere()``, smaller
    triangles near the poles) 2.6 uniform, 4.1 area, 1.3 angle; and tens of degrees where flat
    pieces meet at a crease: at a corner of the cube cut into triangles, uniform and area miss the
    diagonal by up to 19.5 degrees while angle weighting finds it exactly, since a planar quad
    contributes its 90 degrees however it was split (see also the `tpskin.assets.cylinder` example
    below).

    The vectorised version builds the sparse matrix ``W`` with ``W[k, i] = w_ik`` and computes all
    the sums at once as ``W @ normals``; `vertex_normals_loop` is the lecture's loop over the
    faces around each vertex, and gives the same result.

    References
    ----------
    G. Thürmer and C. A. Wüthrich, "Computing vertex normals from polygonal facets", Journal of
    Graphics Tools 3(1), 1998.

    Examples
    --------
    On a sphere-like mesh centred at the origin, vertex normals point away from the centre; on the
    icosahedron, which is symmetric about every vertex, they are exactly the unit positions:

    >>> from tpskin import assets
    >>> ico = assets.icosphere(0)
    >>> normals = vertex_normals(ico.vertices, ico.faces)
    >>> bool(np.allclose(normals, ico.vertices))
    True

    Where the mesh is not symmetric about a vertex the weightings disagree, e.g. on the rim of a
    cylinder with fan caps (see `tpskin.assets.cylinder`):

    >>> cyl = assets.cylinder()
    >>> for w in NORMAL_WEIGHTINGS:
    ...     n = vertex_normals(cyl.vertices, cyl.faces, w)[0]
    ...     print(f"{w:>7}: {np.degrees(np.arcsin(abs(n[2]))):.0f} degrees up from horizontal")
    uniform: 34 degrees up from horizontal
       area: 9 degrees up from horizontal
      angle: 43 degrees up from horizontal
    """
    _check_weighting(weighting)
    vertices, faces = _inputs(vertices, faces)
    _fast.kernel_choice(kernels)  # one switch, checked for every weighting
    fast = None
    if weighting == "area":
        fast = _fast.area_vertex_normals(vertices, faces, tiny=TINY, kernels=kernels)
    if fast is not None:  # a large mesh: the compiled kernel (tpskin._fast), the same normals
        return fast
    if weighting == "area":
        # (b - a) x (c - a) is the unit normal times twice the area: sum it as it is
        weight, vectors, _, _ = face_geometry(vertices, faces, unit=False)
        corner_weights = np.ones(faces.shape)
    else:
        _, _, vectors, angles = face_geometry(vertices, faces, angles=weighting == "angle")
        weight = np.any(vectors != 0.0, axis=0).astype(np.float64)  # degenerate faces: 0
        corner_weights = np.ones(faces.shape) if weighting == "uniform" else angles.T
    # W[k, f] = the weight of face f at vertex k: one matrix product sums around every vertex
    around = _corner_matrix(faces, len(vertices), corner_weights)
    summed = np.stack([around @ row for row in vectors])  # (3, n_vertices)
    total_weight = around @ weight
    return np.ascontiguousarray(unit_columns(summed, total_weight).T)


def vertex_normals_loop(vertices, faces, weighting="uniform"):
    """`vertex_normals` the lecture's way, one vertex at a time: slow and plain, the reference.

    For each vertex ``k``, loop over the faces ``i`` around it (``V(k)``, `tpskin.vertex_faces`),
    add ``w_ik n_i``, normalise. Chapter 02 times it against the vectorised `vertex_normals`.

    Parameters
    ----------
    vertices : array_like, shape (n_vertices, 3)
    faces : array_like, shape (n_faces, 3)
    weighting : {"uniform", "area", "angle"}, optional
        As in `vertex_normals`.

    Returns
    -------
    ndarray, shape (n_vertices, 3)
        The same unit normals as `vertex_normals` (zero where there is no direction).

    Examples
    --------
    >>> v = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]
    >>> f = [[0, 1, 3], [0, 3, 2], [0, 2, 1], [1, 2, 3]]
    >>> bool(np.allclose(vertex_normals_loop(v, f, "area"), vertex_normals(v, f, "area")))
    True
    """
    _check_weighting(weighting)
    vertices, faces = _inputs(vertices, faces)
    normals = np.zeros((len(vertices), 3))
    around = vertex_faces(faces, len(vertices))  # the faces around each vertex, V(k)
    for k in range(len(vertices)):
        total_vector = np.zeros(3)
        total_weight = 0.0
        for i in around[k]:
            a, b, c = vertices[faces[i]]
            n_i = np.cross(b - a, c - a)
            length = np.linalg.norm(n_i)
            if length <= TINY * np.linalg.norm(b - a) * np.linalg.norm(c - a):
                continue  # a degenerate face has no normal
            if weighting == "uniform":
                w = 1.0
            elif weighting == "area":
                w = length  # twice the area: the factor 2 cancels when normalising
            else:
                corner = int(np.flatnonzero(faces[i] == k)[0])
                p = vertices[faces[i, corner]]
                u, v = vertices[faces[i, (corner + 1) % 3]] - p, vertices[faces[i, corner - 1]] - p
                w = np.arctan2(np.linalg.norm(np.cross(u, v)), np.dot(u, v))
            total_vector += w * n_i / length
            total_weight += w
        length = np.linalg.norm(total_vector)
        if length > TINY * total_weight:
            normals[k] = total_vector / length
    return normals

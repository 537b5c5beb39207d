"""Multiresolution editing (the lecture's *déformations hiérarchiques = multirésolution*).

A detailed surface is a smooth *base* plus *details*. Edit the base (it has no small bumps to
get in the way), then put the details back, each expressed in the local frame of the base where it
sits, so that they turn with the surface instead of keeping their direction in space:

* `smooth_base`: the base, by implicit Laplacian smoothing of the mesh;
* `local_frames`: an orthonormal frame per vertex (a tangent, a second tangent, the normal);
* `detail_offsets`: the offsets ``x - b`` in the base's frames;
* `add_details`: the offsets put back on a (deformed) base;
* `multiresolution_edit`: the four steps for one edit of the base.

References
----------
.. [1] M. Botsch and L. Kobbelt, "Multiresolution surface representation based on displacement
   volumes", Computer Graphics Forum 22(3), 2003 (and their survey of linear deformation methods
   with O. Sorkine, 2008).
.. [2] M. Desbrun, M. Meyer, P. Schröder and A. H. Barr, "Implicit fairing of irregular meshes
   using diffusion and curvature flow", SIGGRAPH '99.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu

from ._geometry import cotangent_laplacian, unit_rows
from ._validate import as_faces, as_points
from .normals import vertex_normals
from .topology import one_ring_csr

__all__ = [
    "smooth_base",
    "local_frames",
    "detail_offsets",
    "add_details",
    "multiresolution_edit",
]


def smooth_base(vertices, faces, *, smoothing=1.0, steps=3):
    """The smooth base of a mesh: ``steps`` implicit Laplacian smoothing steps.

    Parameters
    ----------
    vertices : array_like, shape (n_vertices, 3)
    faces : array_like, shape (n_faces, 3)
    smoothing : float, default 1.0
        The step ``h = smoothing * l^2`` of each step, with ``l`` the mean edge length: the details
        smaller than about ``sqrt(steps * smoothing)`` edges are smoothed away.
    steps : int, default 3
        Number of steps (each one solves with the same factorised matrix).

    Returns
    -------
    ndarray, shape (n_vertices, 3)
        Same connectivity as the mesh.

    Raises
    ------
    ValueError
        On bad shapes, a degenerate face, ``smoothing <= 0`` or ``steps < 1``.

    Notes
    -----
    Each step solves ``(M - h L) b_{k+1} = M b_k`` (backward Euler for the diffusion
    ``db/dt = M^-1 L b``), with ``L`` the cotangent Laplacian and ``M`` the vertex areas, both of the
    input mesh. The step is unconditionally stable; the base shrinks a little, which the details
    make up for. Moving the mesh rigidly moves its base the same way.

    Examples
    --------
    A flat grid stays flat:

    >>> from tpskin.assets import grid
    >>> plate = grid(6, 6)
    >>> float(abs(smooth_base(plate.vertices, plate.faces)[:, 2]).max())
    0.0
    """
    vertices = as_points(vertices)
    faces = as_faces(faces, len(vertices))
    if not smoothing > 0:
        raise ValueError(f"smoothing must be > 0, got {smoothing!r}")
    if int(steps) != steps or steps < 1:
        raise ValueError(f"steps must be an integer >= 1, got {steps!r}")
    laplacian, mass = cotangent_laplacian(vertices, faces)
    edges = vertices[faces] - vertices[np.roll(faces, 1, axis=1)]
    h = smoothing * np.mean(np.linalg.norm(edges, axis=2)) ** 2
    M = sp.diags(mass)
    solver = splu(sp.csc_matrix(M - h * laplacian))
    base = vertices
    for _ in range(int(steps)):
        base = solver.solve(M @ base)
    return base


def local_frames(vertices, faces):
    """One orthonormal frame per vertex: two tangents and the normal, as the rows of a 3x3 matrix.

    Parameters
    ----------
    vertices : array_like, shape (n_vertices, 3)
    faces : array_like, shape (n_faces, 3)

    Returns
    -------
    ndarray, shape (n_vertices, 3, 3)
        ``frames[v] = [t1, t2, n]``: ``n`` the area-weighted vertex normal, ``t1`` the edge to the
        vertex's first neighbour (lowest index, `tpskin.one_ring_csr`) projected on the tangent
        plane, ``t2 = n x t1``. A right-handed rotation matrix per vertex (``frames[v] @ d`` are
        the coordinates of ``d`` in the frame).

    Raises
    ------
    ValueError
        On bad shapes, or a vertex with no face (it has no normal).

    Notes
    -----
    The frame depends on the mesh's connectivity only through which neighbour gives ``t1``: the
    same neighbour on the base and on the edited base, so the frame turns with the surface. A
    rigid motion of the mesh turns every frame by its rotation.

    Examples
    --------
    On a flat grid facing +z every frame is a rotation about z:

    >>> import numpy as np
    >>> from tpskin.assets import grid
    >>> frames = local_frames(grid(3, 3).vertices, grid(3, 3).faces)
    >>> bool(np.allclose(frames[:, 2], [0, 0, 1])), bool(np.allclose(frames[0], np.eye(3)))
    (True, True)
    """
    vertices = as_points(vertices)
    faces = as_faces(faces, len(vertices))
    normals = vertex_normals(vertices, faces, weighting="area")
    lonely = np.flatnonzero(np.linalg.norm(normals, axis=1) == 0)
    if len(lonely):
        raise ValueError(
            f"vertex {lonely[0]} has no normal (it is in no face, or its faces cancel out): "
            "a local frame needs one"
        )
    indptr, indices = one_ring_csr(faces, len(vertices))
    first = indices[indptr[:-1]]  # every vertex with a normal has a neighbour
    edge = vertices[first] - vertices
    tangent = unit_rows(edge - np.einsum("ij,ij->i", edge, normals)[:, None] * normals)
    # an edge along the normal (a spike) has no tangent part: take any direction across the normal
    flat = np.linalg.norm(tangent, axis=1) == 0
    if np.any(flat):
        helper = np.where(np.abs(normals[flat, :1]) < 0.9, [[1.0, 0, 0]], [[0.0, 1, 0]])
        tangent[flat] = unit_rows(np.cross(normals[flat], helper))
    return np.stack([tangent, np.cross(normals, tangent), normals], axis=1)


def detail_offsets(vertices, base, faces):
    """The details ``x - b`` of every vertex, in the local frame of the base at that vertex.

    Parameters
    ----------
    vertices : array_like, shape (n_vertices, 3)
        The detailed mesh.
    base : array_like, shape (n_vertices, 3)
        Its smooth base (`smooth_base`), same connectivity.
    faces : array_like, shape (n_faces, 3)

    Returns
    -------
    ndarray, shape (n_vertices, 3)
        ``(d . t1, d . t2, d . n)`` with ``d = x - b`` and the frame of `local_frames` of the base:
        the last column is the height of the detail above the base.

    Examples
    --------
    >>> import numpy as np
    >>> from tpskin.assets import grid
    >>> plate = grid(3, 3)
    >>> bumpy = plate.vertices + [0.0, 0.0, 0.1]
    >>> detail_offsets(bumpy, plate.vertices, plate.faces)[4].round(12).tolist()
    [0.0, 0.0, 0.1]
    """
    base = as_points(base, "base")
    vertices = as_points(vertices, sizes={"n_vertices": len(base)})
    return np.einsum("vij,vj->vi", local_frames(base, faces), vertices - base)


def add_details(base, faces, details):
    """Put the details back on a base: ``x = b + d1 t1 + d2 t2 + d3 n`` in the base's frames.

    Parameters
    ----------
    base : array_like, shape (n_vertices, 3)
        A base, usually an edited one.
    faces : array_like, shape (n_faces, 3)
    details : array_like, shape (n_vertices, 3)
        The offsets of `detail_offsets`.

    Returns
    -------
    ndarray, shape (n_vertices, 3)
        On the base the offsets were taken from, the detailed mesh itself.

    Examples
    --------
    >>> import numpy as np
    >>> from tpskin.assets import grid
    >>> plate = grid(3, 3)
    >>> standing = plate.vertices[:, [2, 0, 1]]  # the plate turned to face +x
    >>> add_details(standing, plate.faces, np.tile([0.0, 0.0, 0.1], (9, 1)))[4].round(12).tolist()
    [0.1, 0.5, 0.5]
    """
    base = as_points(base, "base")
    details = as_points(details, "details", sizes={"n_vertices": len(base)})
    return base + np.einsum("vji,vj->vi", local_frames(base, faces), details)


def multiresolution_edit(vertices, faces, edit, *, smoothing=1.0, steps=3):
    """Edit the smooth base of a mesh, then put its details back in the base's local frames.

    Parameters
    ----------
    vertices : array_like, shape (n_vertices, 3)
        The detailed mesh.
    faces : array_like, shape (n_faces, 3)
    edit : callable
        ``edit(base) -> edited base``, an ``(n_vertices, 3)`` array (any deformation: a bend, an FFD,
        `tpskin.laplacian_deform` with some handles).
    smoothing, steps
        As in `smooth_base`.

    Returns
    -------
    ndarray, shape (n_vertices, 3)

    Raises
    ------
    ValueError
        As `smooth_base`, or when ``edit`` does not return one point per vertex.

    Notes
    -----
    Four steps: ``b = smooth_base(x)``, ``c = detail_offsets(x, b)``, ``b' = edit(b)``,
    ``x' = add_details(b', c)``. The identity edit gives back the mesh; a rigid edit moves it
    rigidly; a bend of the base bends the details with the surface, where adding the offsets
    ``x - b`` as they are would shear them.

    Examples
    --------
    >>> import numpy as np
    >>> from tpskin.assets import icosphere
    >>> ball = icosphere(2)
    >>> same = multiresolution_edit(ball.vertices, ball.faces, lambda base: base)
    >>> bool(np.allclose(same, ball.vertices))
    True
    """
    vertices = as_points(vertices)
    base = smooth_base(vertices, faces, smoothing=smoothing, steps=steps)
    details = detail_offsets(vertices, base, faces)
    edited = as_points(edit(base.copy()), "edit(base)", sizes={"n_vertices": len(vertices)})
    return add_details(edited, faces, details)

"""Free deformation under constraints (the lecture's *inversion de matrices + contraintes*).

Pin a few vertices (the *handles*) where you want them; every other vertex is found by solving a
sparse linear system that keeps the surface's shape as well as it can: its Laplacian (how each
vertex sits relative to its neighbours) changes as little as possible. Dragging a handle changes
only the system's right-hand side, so the matrix is factorised once per handle set
(`LaplacianDeformer`) and each new position of the handles costs two triangular solves.

* `laplacian_deform`: one deformation, ``(vertices, faces, handles, targets) -> new vertices``;
* `LaplacianDeformer`: the factorised system of a handle set, `LaplacianDeformer.deform` for each
  new set of targets.

The Laplacian is the cotangent Laplacian (with barycentric vertex areas) that `tpskin` uses
everywhere (``tpskin._geometry``), the matrix that `tpskin.bone_heat_weights` diffuses heat with.

References
----------
.. [1] O. Sorkine, D. Cohen-Or, Y. Lipman, M. Alexa, C. Rössl and H.-P. Seidel, "Laplacian surface
   editing", Symposium on Geometry Processing, 2004.
.. [2] M. Botsch and O. Sorkine, "On linear variational surface deformation methods", IEEE
   Transactions on Visualization and Computer Graphics 14(1), 2008.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components
from scipy.sparse.linalg import splu

from ._geometry import cotangent_laplacian
from ._validate import as_array, as_faces, as_points
from .topology import one_ring_csr

__all__ = ["LaplacianDeformer", "laplacian_deform"]


def _as_handles(handles, n_vertices):
    h = as_array(handles, "handles", ("n_handles",), dtype=np.int64)
    if len(h) == 0:
        raise ValueError("handles is empty: pin at least one vertex")
    bad = np.flatnonzero((h < 0) | (h >= n_vertices))
    if len(bad):
        raise ValueError(
            f"handles[{bad[0]}] = {h[bad[0]]} is not a vertex index: expected "
            f"0 <= index < n_vertices = {n_vertices}"
        )
    values, counts = np.unique(h, return_counts=True)
    if np.any(counts > 1):
        v = values[np.argmax(counts > 1)]
        where = np.flatnonzero(h == v)
        raise ValueError(
            f"vertex {v} is a handle twice (handles[{where[0]}] and handles[{where[1]}]): each "
            "handle has one target"
        )
    return h


def _check_every_part_is_pinned(faces, n_vertices, handles):
    """A piece of the mesh with no handle can float anywhere: the system would be singular."""
    indptr, indices = one_ring_csr(faces, n_vertices)
    graph = sp.csr_matrix((np.ones(len(indices)), indices, indptr), shape=(n_vertices, n_vertices))
    n_parts, part = connected_components(graph, directed=False)
    free = np.setdiff1d(np.arange(n_parts), part[handles])
    if len(free):
        members = np.flatnonzero(part == free[0])
        raise ValueError(
            f"{len(free)} connected piece(s) of the mesh have no handle (e.g. the {len(members)} "
            f"vertices with vertex {members[0]}; an unused vertex counts as a piece): pin at least "
            "one vertex of each piece"
        )


class LaplacianDeformer:
    """The factorised system of one handle set: `deform` places the handles, the rest follows.

    Parameters
    ----------
    vertices : array_like, shape (n_vertices, 3)
        The rest shape, whose details are kept.
    faces : array_like, shape (n_faces, 3)
        Triangles (no zero-area face: the cotangents are undefined there).
    handles : array_like of int, shape (n_handles,)
        The pinned vertices, distinct, at least one in every connected piece of the mesh.
    order : {1, 2}, default 2
        1: keep the Laplacian (the displacement is *harmonic*, it has a kink at each handle);
        2: keep the bi-Laplacian (the displacement is *biharmonic*, smooth across the handles).

    Attributes
    ----------
    vertices, faces, handles : ndarray
        Copies of the inputs.
    free : ndarray of int, shape (n_vertices - n_handles,)
        The vertices the solve places.

    Raises
    ------
    ValueError
        On bad shapes, a handle that is not a vertex or is listed twice, a piece of the mesh with no
        handle, a degenerate face, or an ``order`` other than 1 or 2.

    Notes
    -----
    With ``L`` the cotangent Laplacian and ``M`` the diagonal of vertex areas, the new positions
    ``x`` minimise the change of the differential coordinates,

    .. math:: E(x) = \\lVert L x - L x_0 \\rVert^2_{M^{-1}} \\;(\\text{order } 2), \\qquad
              E(x) = (x - x_0)^T (-L) (x - x_0) \\;(\\text{order } 1),

    under the constraints ``x_h = target_h``. With ``Q = L M^{-1} L`` (or ``-L``), split into
    the free vertices ``F`` and the handles ``H``, and the displacement ``d = x - x_0``:

    .. math:: Q_{FF}\\, d_F = -Q_{FH}\\, d_H .

    ``Q_FF`` depends on the handle set only: it is factorised (sparse LU) once, here. Handles left
    at rest give the rest mesh exactly; moving every handle by one translation translates the mesh
    (the rows of ``L`` sum to 0). The differential coordinates are kept *in the world's axes*: a
    handle set that turns does not turn the details with it (the known limit of linear methods;
    as-rigid-as-possible editing fits a rotation per vertex, at the price of iterations).
    """

    def __init__(self, vertices, faces, handles, *, order=2):
        if order not in (1, 2):
            raise ValueError(f"order must be 1 (harmonic) or 2 (biharmonic), got {order!r}")
        self.vertices = as_points(vertices)
        n = len(self.vertices)
        self.faces = as_faces(faces, n)
        self.handles = _as_handles(handles, n)
        self.order = order
        _check_every_part_is_pinned(self.faces, n, self.handles)
        laplacian, mass = cotangent_laplacian(self.vertices, self.faces)
        if order == 1:
            system = -laplacian
        else:
            system = laplacian.T @ sp.diags(1.0 / mass) @ laplacian
        system = sp.csr_matrix(system)
        is_free = np.ones(n, dtype=bool)
        is_free[self.handles] = False
        self.free = np.flatnonzero(is_free)
        self._coupling = system[self.free][:, self.handles]  # Q_FH
        self._solver = splu(sp.csc_matrix(system[self.free][:, self.free]))  # Q_FF, once

    def deform(self, targets):
        """The deformed mesh with each handle at its target.

        Parameters
        ----------
        targets : array_like, shape (n_handles, 3)
            Where each handle goes, in the order of ``handles``.

        Returns
        -------
        ndarray, shape (n_vertices, 3)
            ``x[handles] == targets`` exactly; the others from the factorised solve.

        Raises
        ------
        ValueError
            If ``targets`` is not one finite point per handle.
        """
        targets = as_points(
            targets, "targets", sizes={"n_handles": len(self.handles)}, count="n_handles"
        )
        moved = targets - self.vertices[self.handles]  # d_H
        out = self.vertices.copy()
        out[self.free] += self._solver.solve(-(self._coupling @ moved))
        out[self.handles] = targets
        return out


def laplacian_deform(vertices, faces, handles, targets, *, order=2):
    """Constrained (Laplacian) deformation: the handles go to their targets, the surface follows.

    Parameters
    ----------
    vertices : array_like, shape (n_vertices, 3)
        The rest shape.
    faces : array_like, shape (n_faces, 3)
    handles : array_like of int, shape (n_handles,)
        Pinned vertices (distinct, at least one per connected piece of the mesh).
    targets : array_like, shape (n_handles, 3)
        Where the handles go.
    order : {1, 2}, default 2
        Keep the Laplacian (1) or the bi-Laplacian (2, smoother); see `LaplacianDeformer`.

    Returns
    -------
    ndarray, shape (n_vertices, 3)

    Raises
    ------
    ValueError
        As `LaplacianDeformer` and `LaplacianDeformer.deform`.

    Notes
    -----
    Builds and factorises the system for every call: to drag handles, make a
    `LaplacianDeformer` once and call its ``deform`` for each new position.

    Examples
    --------
    Pin the two ends of a strip of the grid, lift one end by 0.5 and keep the other: the middle
    rises half as much (a straight line is harmonic, and biharmonic).

    >>> import numpy as np
    >>> from tpskin.assets import grid
    >>> plate = grid(5, 2, width=4.0, depth=1.0)
    >>> x = plate.vertices[:, 0]
    >>> ends = np.flatnonzero(np.isclose(x, 0.0) | np.isclose(x, 4.0))
    >>> up = plate.vertices[ends] + np.where(x[ends, None] > 2, [0, 0, 0.5], [0, 0, 0])
    >>> moved = laplacian_deform(plate.vertices, plate.faces, ends, up, order=1)
    >>> np.round(moved[np.isclose(x, 2.0), 2], 12).tolist()
    [0.25, 0.25]
    """
    return LaplacianDeformer(vertices, faces, handles, order=order).deform(targets)

"""Skinning weights: how much each bone moves each vertex (the lecture's *poids de skinning*).

Two layouts, see ``docs/conventions.md``:

* **dense**: an array of shape ``(n_vertices, n_bones)``, non-negative, each row summing to 1;
* **sparse**: the lecture's (bone, weight) pairs ``bone_dependencies`` / ``skinning_weights`` as a
  *tuple* ``(bone_indices, bone_weights)`` of two ``(n_vertices, k)`` arrays, like glTF's
  ``JOINTS_0`` / ``WEIGHTS_0`` (unused slots have weight 0). `to_sparse` and `to_dense` convert.

Weights from the distance to the bones, as in the lecture: `point_segment_distance` (the *distance
cylindrique*), `nearest_bone` / `rigid_weights` (the segmentation E(i) of rigid skinning) and
`inverse_distance_weights` (alpha = 1/d, normalised). Better weights that do not leak across gaps
(the lecture's *distance curviligne, géodésique*): `geodesic_distance` (along the mesh's edges),
`geodesic_weights` and `bone_heat_weights`.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import dijkstra
from scipy.sparse.linalg import splu

from ._geometry import cotangent_laplacian
from ._validate import as_array, as_faces, as_points, validate_weights  # its public home: here
from .topology import unique_edges

__all__ = [
    "point_segment_distance",
    "nearest_bone",
    "rigid_weights",
    "inverse_distance_weights",
    "geodesic_distance",
    "geodesic_weights",
    "bone_heat_weights",
    "normalize_weights",
    "to_sparse",
    "to_dense",
    "validate_weights",
]


# ----------------------------------------------------------------------------------------------
# distances
# ----------------------------------------------------------------------------------------------


def _as_endpoints(a, b):
    """Validate segment end points given as ``(3,)`` or ``(n_segments, 3)`` arrays."""
    single = np.ndim(a) == 1
    count = "n_segments"
    if single:
        a = as_array(a, "a", (3,))[None]
        b = as_array(b, "b", (3,))[None]
    else:
        a = as_points(a, "a", count=count)
        b = as_points(b, "b", sizes={count: len(a)}, count=count)
    length2 = np.einsum("ij,ij->i", b - a, b - a)
    scale = np.maximum(1.0, np.maximum(np.abs(a).max(axis=1), np.abs(b).max(axis=1)))
    for j in np.flatnonzero(length2 <= (1e-12 * scale) ** 2):
        raise ValueError(
            f"segment {j} has zero length: a[{j}] = b[{j}] = {a[j].tolist()}; the distance to a "
            "bone needs two distinct end points"
        )
    return a, b, length2, single


def _as_segments(segments):
    """Validate ``(n_segments, 2, 3)`` segments and return their end points ``a`` and ``b``."""
    seg = as_array(segments, "segments", ("n_segments", 2, 3))
    a, b, _, _ = _as_endpoints(seg[:, 0], seg[:, 1])
    return a, b


def point_segment_distance(points, a, b):
    """Distance from points to segments [AB]: the lecture's *distance cylindrique*.

    Parameters
    ----------
    points : array_like, shape (n_points, 3)
    a, b : array_like, shape (n_segments, 3) or (3,)
        End points of the segments (a bone goes from its joint ``a`` to its tail ``b``).

    Returns
    -------
    ndarray, shape (n_points, n_segments), or (n_points,) when ``a`` and ``b`` are single points
        ``distance[i, j]`` from ``points[i]`` to segment ``[a[j], b[j]]``.

    Raises
    ------
    ValueError
        When a segment has zero length (the message names it) or a shape is wrong.

    Notes
    -----
    With ``u1 = x - a`` and ``u2 = b - a``, the projection parameter ``rho = (u1 . u2) / ||u2||^2``
    is clamped to [0, 1] (``rho < 0``: the closest point is ``a``; ``rho > 1``: it is ``b``;
    otherwise ``a + rho u2``) and ``d = ||x - (a + rho u2)||``. Around the middle of a bone the
    level sets are cylinders, capped by half-spheres at the ends, hence the name.

    Examples
    --------
    >>> import numpy as np
    >>> d = point_segment_distance([[0.5, 2, 0], [-3, 0, 4], [1, 0, 0]], [0, 0, 0], [1, 0, 0])
    >>> d.tolist()  # beside the middle, beyond the end a (3-4-5), on the end b
    [2.0, 5.0, 0.0]
    """
    points = as_points(points, "points", count="n_points")
    a, b, length2, single = _as_endpoints(a, b)
    u2 = b - a  # (n_segments, 3)
    u1 = points[:, None, :] - a[None, :, :]  # (n_points, n_segments, 3)
    rho = np.clip(np.einsum("pjk,jk->pj", u1, u2) / length2, 0.0, 1.0)
    d = np.linalg.norm(u1 - rho[..., None] * u2[None], axis=-1)
    return d[:, 0] if single else d


# ----------------------------------------------------------------------------------------------
# from distances to weights
# ----------------------------------------------------------------------------------------------


def _keep_largest(weights, max_influences):
    """Zero all but the ``max_influences`` largest weights of each row, then renormalise."""
    n_bones = weights.shape[1]
    if max_influences is None or max_influences >= n_bones:
        return weights
    k = int(max_influences)
    if k < 1:
        raise ValueError(f"max_influences must be a positive integer or None, got {max_influences}")
    # indices of the k largest per row, ties broken towards the smaller bone index (stable sort)
    order = np.argsort(-weights, axis=1, kind="stable")[:, :k]
    kept = np.zeros_like(weights)
    rows = np.arange(len(weights))[:, None]
    kept[rows, order] = weights[rows, order]
    return kept / kept.sum(axis=1, keepdims=True)


def _weights_from_distances(distances, power, epsilon, max_influences):
    """``alpha_j = 1 / (d_j + epsilon)^power`` normalised per row; infinite distances give 0."""
    if not power > 0:
        raise ValueError(f"power must be positive, got {power}")
    if not epsilon > 0:
        raise ValueError(
            f"epsilon must be positive (it keeps 1/d finite on the bones), got {epsilon}"
        )
    shifted = distances + epsilon
    # divide by the smallest distance first: the same ratios as 1/d^p, no overflow for tiny epsilon
    ratio = shifted.min(axis=1, keepdims=True) / shifted
    alpha = ratio**power
    weights = alpha / alpha.sum(axis=1, keepdims=True)
    return _keep_largest(weights, max_influences)


def nearest_bone(points, segments):
    """Index of the nearest bone of every point: the segmentation E(i) of rigid skinning.

    Parameters
    ----------
    points : array_like, shape (n_points, 3)
    segments : array_like, shape (n_bones, 2, 3)
        Bones as segments [joint, tail] (`tpskin.Skeleton.bone_segments`).

    Returns
    -------
    ndarray of int64, shape (n_points,)
        ``argmin_j distance(points[i], segments[j])``; a tie (a point on a joint shared by two
        bones) goes to the bone listed first.

    Examples
    --------
    >>> bones = [[[0, 0, 0], [1, 0, 0]], [[1, 0, 0], [2, 0, 0]]]
    >>> nearest_bone([[0.5, 0.1, 0], [1.7, 0, 0.2]], bones).tolist()
    [0, 1]
    """
    a, b = _as_segments(segments)
    return np.argmin(point_segment_distance(points, a, b), axis=1).astype(np.int64)


def rigid_weights(points, segments):
    """One-hot weights: 1 for the nearest bone, 0 for the others (the weights of rigid skinning).

    Parameters
    ----------
    points : array_like, shape (n_points, 3)
    segments : array_like, shape (n_bones, 2, 3)

    Returns
    -------
    ndarray, shape (n_points, n_bones)
        Row ``i`` is 1 at `nearest_bone` ``(points, segments)[i]`` and 0 elsewhere.

    Examples
    --------
    >>> bones = [[[0, 0, 0], [1, 0, 0]], [[1, 0, 0], [2, 0, 0]]]
    >>> rigid_weights([[0.5, 0.1, 0], [1.7, 0, 0.2]], bones).tolist()
    [[1.0, 0.0], [0.0, 1.0]]
    """
    seg = as_array(segments, "segments", ("n_segments", 2, 3))
    labels = nearest_bone(points, seg)
    weights = np.zeros((len(labels), len(seg)))
    weights[np.arange(len(labels)), labels] = 1.0
    return weights


def inverse_distance_weights(points, segments, *, power=1.0, epsilon=1e-6, max_influences=None):
    """The lecture's weights: the inverse of the distance to each bone, normalised.

    Parameters
    ----------
    points : array_like, shape (n_points, 3)
        Bind-pose vertices.
    segments : array_like, shape (n_bones, 2, 3)
        Bones as segments [joint, tail].
    power : float, optional
        ``alpha = 1 / d^power``; 1 is the lecture's choice, 2 or more localises the weights.
    epsilon : float, optional
        Added to every distance, so that a vertex *on* a bone (d = 0) keeps finite weights.
    max_influences : int, optional
        Keep only this many largest weights per vertex (glTF allows 4 per ``JOINTS_n`` set) and
        renormalise. All bones by default.

    Returns
    -------
    ndarray, shape (n_points, n_bones)
        Non-negative weights, every row summing to 1.

    Notes
    -----
    With ``d_j`` the `point_segment_distance` to bone ``j``,

    .. math:: \\alpha_j = \\frac{1}{(d_j + \\varepsilon)^p}, \\qquad
              \\omega_j = \\frac{\\alpha_j}{\\sum_k \\alpha_k}.

    On the axis of bone ``j`` its weight is ``1 - O(epsilon)``; at a joint shared by two bones the
    two get 1/2 each. Because ``1/d`` decays slowly every bone keeps some influence everywhere, and
    a vertex near another limb (a finger touching its neighbour) gets that limb's weight: the
    *Euclidean leak* that `geodesic_weights` and `bone_heat_weights` avoid.

    Examples
    --------
    >>> import numpy as np
    >>> bones = [[[0, 0, 0], [1, 0, 0]], [[1, 0, 0], [2, 0, 0]]]
    >>> w = inverse_distance_weights([[1, 0, 0], [1, 0.5, 0], [0.5, 0.5, 0]], bones)
    >>> np.round(w, 6).tolist()  # at the elbow and above it: half and half; then 1/d
    [[0.5, 0.5], [0.5, 0.5], [0.585786, 0.414214]]
    """
    a, b = _as_segments(segments)
    return _weights_from_distances(
        point_segment_distance(points, a, b), power, epsilon, max_influences
    )


# ----------------------------------------------------------------------------------------------
# weights that follow the surface
# ----------------------------------------------------------------------------------------------


def _nearest_indicator(distances):
    """``p[i, j] = 1/m`` when bone j is one of the m bones (ties included) nearest to vertex i."""
    d_min = distances.min(axis=1, keepdims=True)
    nearest = distances <= d_min * (1.0 + 1e-9) + 1e-12
    return nearest / nearest.sum(axis=1, keepdims=True)


def _edge_paths(vertices, faces, groups):
    """Shortest paths along the edges from groups of seed vertices, each seed starting at an offset.

    ``groups`` is a list of ``(seeds, offsets)`` (vertex indices and the distance each starts at).
    Every group gets one virtual source joined to its seeds by edges as long as their offsets, and
    Dijkstra runs once from all the virtual sources (``scipy.sparse.csgraph``). Returns
    ``(len(groups), n_vertices)``; ``inf`` where no seed of the group can be reached.
    """
    n, n_groups = len(vertices), len(groups)
    edges = unique_edges(faces, n)
    lengths = np.linalg.norm(vertices[edges[:, 0]] - vertices[edges[:, 1]], axis=1)
    group = np.concatenate([np.full(len(seeds), k) for k, (seeds, _) in enumerate(groups)])
    seeds = np.concatenate([seeds for seeds, _ in groups]).astype(np.int64)
    offsets = np.concatenate([offsets for _, offsets in groups])
    rows = np.concatenate([edges[:, 0], edges[:, 1], n + group])
    cols = np.concatenate([edges[:, 1], edges[:, 0], seeds])
    # explicit zeros are edges for scipy.sparse.csgraph: a seed with offset 0 starts at 0
    data = np.concatenate([lengths, lengths, offsets])
    graph = sp.csr_matrix((data, (rows, cols)), shape=(n + n_groups, n + n_groups))
    return dijkstra(graph, directed=True, indices=np.arange(n, n + n_groups))[:, :n]


def geodesic_distance(vertices, faces, sources):
    """Distance along the surface: the shortest path over the mesh's edges to the nearest source.

    The lecture's *méthode 3* for better weights: *distance curviligne, géodésique*, measured on the
    skin instead of through the air.

    Parameters
    ----------
    vertices : array_like, shape (n_vertices, 3)
    faces : array_like, shape (n_faces, 3)
    sources : int or array_like of int, shape (n_sources,)
        One vertex index, or several (duplicates allowed).

    Returns
    -------
    ndarray, shape (n_vertices,)
        ``distance[v]``: the length of the shortest path along edges from ``v`` to any of the
        sources (0 on the sources). ``np.inf`` for a vertex that no path joins to a source (another
        connected component, or a vertex used by no face).

    Raises
    ------
    ValueError
        If ``sources`` is empty, not integers, or holds an index outside ``[0, n_vertices)``, or a
        shape is wrong.

    Notes
    -----
    The mesh's edges make a graph whose edge ``(a, b)`` weighs ``|x_a - x_b|``; Dijkstra's algorithm
    (``scipy.sparse.csgraph.dijkstra``) gives, for every vertex ``v``,

    .. math:: g(v) = \\min_{s \\in \\text{sources}} \\; \\min_{\\text{paths } s \\to v}
              \\sum_{(a, b) \\in \\text{path}} \\lVert x_a - x_b \\rVert .

    A path along edges zig-zags, so it is a little longer than the true geodesic on the surface;
    on a flat grid it is exact along the grid's lines. Two points close in space but far apart on
    the skin (two fingers side by side) get a large ``g``: the weights built from it
    (`geodesic_weights`) do not leak across the gap.

    Examples
    --------
    Along a unit square's boundary and diagonal, from corner 0:

    >>> import numpy as np
    >>> square = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]
    >>> np.round(geodesic_distance(square, [[0, 1, 2], [0, 2, 3]], 0), 6).tolist()
    [0.0, 1.0, 1.414214, 1.0]
    """
    vertices = as_points(vertices, "vertices")
    faces = as_faces(faces, len(vertices))
    sources = as_array(np.atleast_1d(sources), "sources", ("n_sources",), dtype=np.int64)
    if len(sources) == 0:
        raise ValueError("sources is empty: give at least one vertex index")
    bad = np.flatnonzero((sources < 0) | (sources >= len(vertices)))
    if len(bad):
        raise ValueError(
            f"sources[{bad[0]}] = {sources[bad[0]]} is not a vertex index: expected "
            f"0 <= index < n_vertices = {len(vertices)}"
        )
    return _edge_paths(vertices, faces, [(sources, np.zeros(len(sources)))])[0]


def geodesic_weights(vertices, faces, segments, *, power=1.0, epsilon=1e-6, max_influences=None):
    """Inverse *surface* distance weights: the distance to a bone is measured along the mesh.

    Parameters
    ----------
    vertices : array_like, shape (n_vertices, 3)
    faces : array_like, shape (n_faces, 3)
    segments : array_like, shape (n_bones, 2, 3)
    power, epsilon, max_influences
        As in `inverse_distance_weights`.

    Returns
    -------
    ndarray, shape (n_vertices, n_bones)
        Non-negative weights, rows summing to 1.

    Notes
    -----
    The vertices nearest to bone ``j`` (its rigid-skinning region, `nearest_bone`) are the *seeds*
    of bone ``j`` and start at their straight distance to it. Every other vertex reaches bone ``j``
    by walking along mesh edges to one of those seeds (the Dijkstra of `geodesic_distance`, through
    one virtual source per bone that starts each seed at its offset):

    .. math:: g_j(v) = \\min_{s \\in \\mathrm{seeds}(j)} \\big(d_j(s) + \\mathrm{path}(s, v)\\big),

    then ``alpha_j = 1 / (g_j + epsilon)^p`` normalised as in `inverse_distance_weights`. A vertex
    of one finger is a few millimetres from the next finger's bone in space but far from it along
    the skin, so it no longer follows the wrong finger. Edge paths overestimate true geodesics a
    little (they zig-zag); the weights only need the order of magnitude. A vertex that cannot reach
    any seed of a bone (another connected component) gets weight 0 for it.

    Examples
    --------
    >>> import numpy as np
    >>> square = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], dtype=float)
    >>> below_and_above = [[[0, -1, 0], [1, -1, 0]], [[0, 2, 0], [1, 2, 0]]]
    >>> w = geodesic_weights(square, [[0, 1, 2], [0, 2, 3]], below_and_above)
    >>> bool(np.allclose(w.sum(axis=1), 1.0) and (w >= 0).all())
    True
    """
    vertices = as_points(vertices, "vertices")
    faces = as_faces(faces, len(vertices))
    a, b = _as_segments(segments)
    n_bones = len(a)
    euclid = point_segment_distance(vertices, a, b)
    seeds = _nearest_indicator(euclid) > 0  # (n, n_bones)
    groups = [(np.flatnonzero(seeds[:, j]), euclid[seeds[:, j], j]) for j in range(n_bones)]
    dist = _edge_paths(vertices, faces, groups).T  # (n, n_bones)
    return _weights_from_distances(dist, power, epsilon, max_influences)


def bone_heat_weights(vertices, faces, segments, *, heat=1.0, epsilon=1e-6, max_influences=None):
    """Bone heat weights (Baran & Popovic 2007): the equilibrium temperature when bone j is hot.

    Parameters
    ----------
    vertices : array_like, shape (n_vertices, 3)
    faces : array_like, shape (n_faces, 3)
        Triangles (counter-clockwise), none degenerate.
    segments : array_like, shape (n_bones, 2, 3)
    heat : float, optional
        The constant ``c`` of the paper's ``H_ii = c / d_i^2`` (1 in the paper).
    epsilon : float, optional
        Lower bound on ``d_i`` (in the units of ``vertices``), so a vertex on a bone stays finite.
    max_influences : int, optional
        Keep only this many largest weights per vertex, renormalised.

    Returns
    -------
    ndarray, shape (n_vertices, n_bones)
        Non-negative, rows summing to 1, smooth along the surface.

    Notes
    -----
    For every bone ``j`` solve the diffusion equation with a source

    .. math:: (-\\Delta + H)\\, w_j = H\\, p_j,

    with ``Delta = M^-1 L`` the cotangent Laplacian (``M`` the barycentric vertex areas),
    ``p_j(i) = 1`` when bone ``j`` is nearest to vertex ``i`` (``1/m`` for ``m`` tied bones) and
    ``H_ii = c / d_i^2`` with ``d_i`` the distance to that nearest bone. We solve the symmetric form
    ``(-L + M H) w_j = M H p_j`` for all bones with one sparse LU factorisation. Because
    ``sum_j p_j = 1`` and ``L 1 = 0``, the rows of ``w`` sum to 1; heat spreads *along the surface*,
    so it does not jump to a limb that is only close in space. Small negative values (obtuse
    triangles) are clipped to 0 and the rows renormalised. The paper's visibility test (only bones
    whose segment to the vertex stays inside the mesh count as nearest) is left out, and vertices
    used by no face get ``w = p``.

    References
    ----------
    I. Baran and J. Popovic, "Automatic rigging and animation of 3D characters", ACM Transactions on
    Graphics 26(3) (SIGGRAPH), 2007.

    Examples
    --------
    >>> import numpy as np
    >>> square = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], dtype=float)
    >>> below_and_above = [[[0, -1, 0], [1, -1, 0]], [[0, 2, 0], [1, 2, 0]]]
    >>> w = bone_heat_weights(square, [[0, 1, 2], [0, 2, 3]], below_and_above)
    >>> bool(np.allclose(w.sum(axis=1), 1.0) and (w >= 0).all()), bool(w[0, 0] > w[0, 1])
    (True, True)
    """
    vertices = as_points(vertices, "vertices")
    faces = as_faces(faces, len(vertices))
    a, b = _as_segments(segments)
    if not heat > 0:
        raise ValueError(f"heat must be positive, got {heat}")
    if not epsilon > 0:
        raise ValueError(f"epsilon must be positive, got {epsilon}")
    euclid = point_segment_distance(vertices, a, b)
    p = _nearest_indicator(euclid)
    h = heat / np.maximum(euclid.min(axis=1), epsilon) ** 2
    laplacian, mass = cotangent_laplacian(vertices, faces)
    diag = mass * h
    lonely = mass == 0  # not in any face: pin w = p
    diag[lonely] = 1.0
    system = (-laplacian + sp.diags(diag)).tocsc()
    rhs = diag[:, None] * p
    weights = splu(system).solve(rhs)
    weights = np.clip(weights, 0.0, None)
    weights /= weights.sum(axis=1, keepdims=True)
    return _keep_largest(weights, max_influences)


# ----------------------------------------------------------------------------------------------
# layouts
# ----------------------------------------------------------------------------------------------


def normalize_weights(weights):
    """Divide every row by its sum, dense or ``(bone_indices, bone_weights)``.

    Raises
    ------
    ValueError
        When a weight is negative or a row sums to 0 (that vertex would follow no bone).

    Examples
    --------
    >>> normalize_weights([[1.0, 3.0], [2.0, 0.0]]).tolist()
    [[0.25, 0.75], [1.0, 0.0]]
    """
    pair = isinstance(weights, tuple)
    if pair:
        idx = as_array(weights[0], "bone_indices", ("n_vertices", "k"), dtype=np.int64)
        w = as_array(
            weights[1],
            "bone_weights",
            ("n_vertices", "k"),
            sizes={"n_vertices": len(idx), "k": idx.shape[1]},
        )
    else:
        w = as_array(weights, "weights", ("n_vertices", "n_bones"))
    neg = np.argwhere(w < 0)
    if len(neg):
        i, j = (int(x) for x in neg[0])
        raise ValueError(f"weights must be non-negative, got weights[{i}, {j}] = {w[i, j]}")
    sums = w.sum(axis=1, keepdims=True)
    zero = np.flatnonzero(sums[:, 0] == 0)
    if len(zero):
        raise ValueError(
            f"row {zero[0]} of the weights is all zeros: vertex {zero[0]} would follow no bone"
        )
    w = w / sums
    return (idx, w) if pair else w


def to_sparse(weights, k):
    """Dense ``(n_vertices, n_bones)`` weights to the ``k`` largest (bone, weight) pairs per vertex.

    Parameters
    ----------
    weights : array_like, shape (n_vertices, n_bones)
        Valid dense weights.
    k : int
        Influences per vertex (glTF: 4 per ``JOINTS_n`` / ``WEIGHTS_n`` set). When ``k > n_bones``
        the extra slots are padding: bone 0 with weight 0.

    Returns
    -------
    bone_indices : ndarray of int64, shape (n_vertices, k)
    bone_weights : ndarray of float64, shape (n_vertices, k)
        Sorted by decreasing weight (ties: smaller bone index first), renormalised to sum to 1 when
        smaller weights were dropped.

    Examples
    --------
    >>> idx, w = to_sparse([[0.1, 0.6, 0.3]], 2)
    >>> idx.tolist(), np.round(w, 6).tolist()
    ([[1, 2]], [[0.666667, 0.333333]])
    """
    dense = validate_weights(weights)
    k = int(k)
    if k < 1:
        raise ValueError(f"k must be a positive number of influences, got {k}")
    n_vertices, n_bones = dense.shape
    order = np.argsort(-dense, axis=1, kind="stable")[:, : min(k, n_bones)]
    w = np.take_along_axis(dense, order, axis=1)
    w = w / w.sum(axis=1, keepdims=True)
    idx = order.astype(np.int64)
    if k > n_bones:
        idx = np.concatenate([idx, np.zeros((n_vertices, k - n_bones), dtype=np.int64)], axis=1)
        w = np.concatenate([w, np.zeros((n_vertices, k - n_bones))], axis=1)
    return idx, w


def to_dense(pairs, n_bones):
    """``(bone_indices, bone_weights)`` pairs to a dense ``(n_vertices, n_bones)`` array.

    Parameters
    ----------
    pairs : tuple (bone_indices, bone_weights)
        Two ``(n_vertices, k)`` arrays; a bone listed twice for a vertex gets the sum of both.
    n_bones : int

    Returns
    -------
    ndarray, shape (n_vertices, n_bones)

    Examples
    --------
    >>> to_dense((np.array([[1, 2]]), np.array([[0.75, 0.25]])), 4).tolist()
    [[0.0, 0.75, 0.25, 0.0]]
    """
    if not isinstance(pairs, tuple):
        raise ValueError("pairs must be the tuple (bone_indices, bone_weights)")
    idx, w = validate_weights(pairs, n_bones=n_bones, name="pairs")
    dense = np.zeros((len(idx), int(n_bones)))
    np.add.at(dense, (np.arange(len(idx))[:, None], idx), w)
    return dense

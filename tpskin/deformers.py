"""Position-dependent transforms ``x' = M(x) x`` and local transforms ``x'_i = M(E(i)) x_i``.

The lecture's *Transformations rigides*: "on peut faire varier les paramètres de la transformation
dans l'espace" (twist ``R(n, z / z_max)``, translation depending on the position), then "on les rend
locales artificiellement morceau par morceau" (a segmentation ``E`` of the mesh, one transform per
part, the identity on the parts that do not move). Barr's bend and taper belong to the same family.

Two of the lecture's *autres méthodes* live here too: `blend_shapes` (*déformer un visage =
interpolation de formes*) and `ffd`, free-form deformation by a lattice of control points
(*déformations « molles »*), with its rest lattice `ffd_lattice` and basis `bernstein`.

Every function is pure: ``(points, parameters) -> new points``, shape ``(n_points, 3)``; the input
is never modified and the connectivity (faces) is untouched. Conventions: ``docs/conventions.md``.

References
----------
.. [1] A. H. Barr, "Global and local deformations of solid primitives", SIGGRAPH '84, Computer
   Graphics 18(3), 21-30, 1984.
.. [2] T. W. Sederberg and S. R. Parry, "Free-form deformation of solid geometric models",
   SIGGRAPH '86, Computer Graphics 20(4), 151-160, 1986.
"""

from __future__ import annotations

import numpy as np

from ._validate import as_array, as_points, as_scalars, as_transforms, unit_vectors
from .rotations import apply_transform, rotation_matrix

__all__ = [
    "twist",
    "twist_loop",
    "bend",
    "taper",
    "position_translation",
    "segment_transform",
    "segment_transform_loop",
    "labels_by_plane",
    "labels_along_axis",
    "blend_shapes",
    "ffd_lattice",
    "bernstein",
    "ffd",
]


def _direction(value, name):
    return unit_vectors(as_array(value, name, (3,)), name)


def _profile_values(profile, s, name):
    """Evaluate a user function of ``s``; check it gives one finite number per point."""
    values = np.asarray(profile(s.copy()), dtype=np.float64)
    if values.shape == ():
        values = np.full(s.shape, float(values))
    n = len(s)
    if values.shape != (n,):
        raise ValueError(f"{name}(s) must return shape (n_points,) = ({n},), got {values.shape}")
    if not np.all(np.isfinite(values)):
        raise ValueError(
            f"{name}(s) must return finite values, got {values[~np.isfinite(values)][0]}"
        )
    return values


def _exactly_one(name_a, a, name_b, b):
    if (a is None) == (b is None):
        raise ValueError(f"give exactly one of {name_a} and {name_b}")


# --------------------------------------------------------------------------------------------------
# twist
# --------------------------------------------------------------------------------------------------
def twist(points, *, axis=(0.0, 0.0, 1.0), rate=None, total_angle=None, center=(0.0, 0.0, 0.0)):
    """Twist: rotate each point about an axis by an angle proportional to its height along it.

    Parameters
    ----------
    points : array_like, shape (n_points, 3)
    axis : array_like, shape (3,)
        Direction ``n`` of the twist axis (normalised here), ``z`` by default.
    rate : float, optional
        Angle per unit length along the axis, in radians: ``phi(x) = rate * s`` with
        ``s = (x - center) . n``.
    total_angle : float, optional
        Instead of ``rate``: the angle reached by the point(s) farthest along the axis,
        ``rate = total_angle / s_max``. The slide writes ``R(n, z / z_max)``, where the farthest
        point turns by 1 radian; ``total_angle`` is an angle factor the kit adds,
        ``R(n, total_angle * z / z_max)`` (the slide's form is ``total_angle=1.0``). Needs
        ``s_max > 0``.
    center : array_like, shape (3,)
        A point of the twist axis, where the angle is 0 (the origin by default, as in the lecture).

    Returns
    -------
    ndarray, shape (n_points, 3)
        Twisted points. A zero angle returns the input values exactly.

    Raises
    ------
    ValueError
        On bad shapes or non-finite values, when both or neither of ``rate`` and ``total_angle`` are
        given, or when ``total_angle`` is used with no point on the positive side of ``center``.

    Notes
    -----
    The lecture's ``x'_i = R(n, phi(x_i)) x_i`` with ``phi`` linear along ``n``; centred on ``c``
    and written as a displacement so that ``phi = 0`` is exactly the identity (``v = x - c``):

    .. math::

        x' = x + \\sin\\phi \\, (n \\times v) + (1 - \\cos\\phi) \\, n \\times (n \\times v)

    which is Rodrigues' formula ``R(n, phi) v = v + sin(phi) n x v + (1 - cos(phi)) n x (n x v)``.
    Each point keeps its distance to the axis and its coordinate along it: each cross-section turns
    rigidly. Barr (1984) writes the same twist about ``z`` as
    ``X = x cos(theta) - y sin(theta)``, ``Y = x sin(theta) + y cos(theta)``, ``Z = z``,
    ``theta = f(z)``.

    References
    ----------
    .. [1] A. H. Barr, "Global and local deformations of solid primitives", SIGGRAPH '84, Computer
       Graphics 18(3), 21-30, 1984.

    Examples
    --------
    The lecture's loop ``angle = x[0] * PI * time; R = rotation(Vec(1, 0, 0), angle); x' = R x``:

    >>> import numpy as np
    >>> from tpskin import rotation_matrix
    >>> points = np.array([[0.0, 1.0, 0.0], [0.5, 1.0, 0.0], [1.0, 1.0, 0.0]])
    >>> time = 0.5
    >>> lecture = np.array([rotation_matrix([1, 0, 0], x[0] * np.pi * time) @ x for x in points])
    >>> twisted = twist(points, axis=(1, 0, 0), rate=np.pi * time)
    >>> np.allclose(twisted, lecture)
    True
    >>> np.round(twisted[2], 12) + 0.0  # at x = 1 a quarter turn: y -> z
    array([1., 0., 1.])
    >>> np.array_equal(twist(points, axis=(1, 0, 0), rate=0.0), points)
    True

    The slide's ``R(n, z / z_max)`` about z, with the kit's angle factor: the top turns by it

    >>> column = np.array([[1.0, 0.0, 0.0], [1.0, 0.0, 2.0]])
    >>> np.round(twist(column, total_angle=np.pi / 2), 12) + 0.0  # z = z_max: a quarter turn
    array([[1., 0., 0.],
           [0., 1., 2.]])
    """
    pts = as_points(points, "points", count="n_points")
    n = _direction(axis, "axis")
    c = as_array(center, "center", (3,))
    _exactly_one("rate", rate, "total_angle", total_angle)
    v = pts - c
    s = v @ n
    if rate is None:
        total = float(as_scalars(total_angle, "total_angle"))
        if len(pts) == 0:
            return pts
        s_max = float(np.max(s))
        if s_max <= 0.0:
            raise ValueError(
                "total_angle needs points with a positive coordinate along axis from center "
                f"(the lecture's z / z_max), got s_max = {s_max}; give rate instead"
            )
        k = total / s_max
    else:
        k = float(as_scalars(rate, "rate"))
    phi = (k * s)[:, None]
    n_x_v = np.cross(n, v)
    return pts + np.sin(phi) * n_x_v + (1.0 - np.cos(phi)) * np.cross(n, n_x_v)


def twist_loop(points, *, axis, rate, center=(0.0, 0.0, 0.0)):
    """`twist` one vertex at a time, as in the lecture's ``for (k=0; k<N; k++)`` loop.

    Each vertex is rotated about ``axis`` (through ``center``) by ``rate`` times its height along
    the axis: ``R(n, rate * (x - c) . n)``. Parameters as in `twist`; the reference it is tested
    against.

    Examples
    --------
    >>> import numpy as np
    >>> pts = [[1.0, 0, 0.5], [0, 1.0, 2.0]]
    >>> bool(np.allclose(twist_loop(pts, axis=[0, 0, 1], rate=0.7), twist(pts, axis=[0, 0, 1], rate=0.7)))
    True
    """
    pts = np.array(points, dtype=np.float64)
    n = np.asarray(axis, dtype=np.float64) / np.linalg.norm(axis)
    c = np.asarray(center, dtype=np.float64)
    out = np.zeros_like(pts)
    for k in range(len(pts)):
        x = pts[k]
        angle = np.dot(x - c, n) * rate
        R = rotation_matrix(n, angle)
        out[k] = R @ (x - c) + c
    return out


# --------------------------------------------------------------------------------------------------
# bend
# --------------------------------------------------------------------------------------------------
def bend(
    points,
    *,
    angle=None,
    curvature=None,
    axis=(1.0, 0.0, 0.0),
    toward=(0.0, 0.0, 1.0),
    center=(0.0, 0.0, 0.0),
    region=None,
):
    """Barr's bend: curl a bar lying along ``axis`` into a circular arc toward ``toward``.

    Parameters
    ----------
    points : array_like, shape (n_points, 3)
    angle : float, optional
        Total bending angle (radians) over the region; ``curvature = angle / (stop - start)``.
    curvature : float, optional
        Instead of ``angle``: the curvature ``k = 1 / radius`` of the bent neutral line (radians per
        unit length). Exactly one of ``angle`` and ``curvature`` is given; ``0`` is the identity.
    axis : array_like, shape (3,)
        Direction ``d`` of the bar (normalised), ``x`` by default.
    toward : array_like, shape (3,)
        Direction ``u`` the bar curls toward (made orthogonal to ``axis``, then normalised), ``z``
        by default. The bend turns about ``d x u``.
    center : array_like, shape (3,)
        A point of the *neutral line*, the line along ``axis`` that keeps its length; coordinates
        along the bar are measured from it: ``s = (x - center) . d``, ``h = (x - center) . u``.
    region : (float, float), optional
        ``(start, stop)`` range of ``s`` that bends; before ``start`` points stay in place, after
        ``stop`` they follow the end of the arc rigidly. The points' extent ``(min s, max s)`` by
        default.

    Returns
    -------
    ndarray, shape (n_points, 3)

    Notes
    -----
    Barr's bend (1984) with ``y -> s``, ``z -> h``, centre of the bend ``s0 = start``:
    ``theta = k (clamp(s, start, stop) - s0)``, and with ``s_c = clamp(s, start, stop)``

    .. math::

        s' = s_0 + \\frac{\\sin\\theta}{k} - h \\sin\\theta + (s - s_c) \\cos\\theta, \\qquad
        h' = h \\cos\\theta + \\frac{1 - \\cos\\theta}{k} + (s - s_c) \\sin\\theta

    The component along ``d x u`` is unchanged. Inside the region, a point is its cross-section
    ``(s0, h)`` rotated by ``theta`` about the line through ``center + s0 d + u / k`` along
    ``d x u`` (the centre of curvature): the neutral line ``h = 0`` becomes an arc of radius
    ``1 / k``.

    References
    ----------
    .. [1] A. H. Barr, "Global and local deformations of solid primitives", SIGGRAPH '84, Computer
       Graphics 18(3), 21-30, 1984.

    Examples
    --------
    Bending the segment ``0 <= x <= pi`` by a half turn makes a half circle of radius 1 centred on
    ``(0, 0, 1)``: its end comes back above its start.

    >>> import numpy as np
    >>> bar = np.array([[0.0, 0, 0], [np.pi / 2, 0, 0], [np.pi, 0, 0]])
    >>> np.round(bend(bar, angle=np.pi), 12) + 0.0
    array([[0., 0., 0.],
           [1., 0., 1.],
           [0., 0., 2.]])
    """
    pts = as_points(points, "points", count="n_points")
    d = _direction(axis, "axis")
    u_raw = as_array(toward, "toward", (3,))
    u_raw = u_raw - np.dot(u_raw, d) * d
    if np.linalg.norm(u_raw) <= 1e-12 * max(1.0, float(np.linalg.norm(toward))):
        raise ValueError(
            f"toward must not be parallel to axis, got toward = {np.asarray(toward).tolist()}"
        )
    u = u_raw / np.linalg.norm(u_raw)
    c = as_array(center, "center", (3,))
    _exactly_one("angle", angle, "curvature", curvature)
    v = pts - c
    s = v @ d
    h = v @ u
    if region is None:
        if len(pts) == 0:
            return pts
        start, stop = float(np.min(s)), float(np.max(s))
    else:
        start, stop = (float(x) for x in as_array(region, "region", (2,)))
        if not start <= stop:
            raise ValueError(
                f"region must be (start, stop) with start <= stop, got {(start, stop)}"
            )
    if curvature is None:
        total = float(as_scalars(angle, "angle"))
        if total != 0.0 and stop == start:
            raise ValueError(
                f"angle needs a region of positive length, got region = {(start, stop)}"
            )
        k = 0.0 if total == 0.0 else total / (stop - start)
    else:
        k = float(as_scalars(curvature, "curvature"))
    if k == 0.0:
        return pts
    s_c = np.clip(s, start, stop)
    theta = k * (s_c - start)
    sin, cos = np.sin(theta), np.cos(theta)
    beyond = s - s_c
    s_new = start + sin / k - h * sin + beyond * cos
    h_new = h * cos + 2.0 * np.sin(0.5 * theta) ** 2 / k + beyond * sin
    out = pts + (s_new - s)[:, None] * d + (h_new - h)[:, None] * u
    return np.where((s <= start)[:, None], pts, out)


# --------------------------------------------------------------------------------------------------
# taper and position-dependent translation
# --------------------------------------------------------------------------------------------------
def taper(points, *, axis=(0.0, 0.0, 1.0), rate=None, profile=None, center=(0.0, 0.0, 0.0)):
    """Taper: scale each cross-section perpendicular to ``axis`` by a factor that varies along it.

    Parameters
    ----------
    points : array_like, shape (n_points, 3)
    axis : array_like, shape (3,)
        Direction ``n`` of the taper axis (normalised), ``z`` by default.
    rate : float, optional
        Linear taper: factor ``r(s) = 1 + rate * s``, with ``s = (x - center) . n``.
    profile : callable, optional
        Instead of ``rate``: ``profile(s)`` returns the factors, shape ``(n_points,)``; for instance
        ``lambda s: np.exp(-s)``.
    center : array_like, shape (3,)
        A point of the axis, where ``s = 0`` (factor 1 for a linear taper).

    Returns
    -------
    ndarray, shape (n_points, 3)

    Notes
    -----
    Barr (1984) about ``z``: ``X = r(z) x``, ``Y = r(z) y``, ``Z = z``. Here, with ``v = x - c`` and
    its part across the axis ``v_perp = v - (v . n) n``: ``x' = x + (r(s) - 1) v_perp``. A factor of
    1 keeps the point exactly; the coordinate along the axis never changes. It is ``x' = M(x) x``
    with ``M(x) = diag(r, r, 1)`` (the lecture's scaling ``diag(s1, s2, s3)`` made position
    dependent).

    Examples
    --------
    A cone from a cylinder: radius 1 at ``z = 0``, radius 0 at ``z = 1``.

    >>> import numpy as np
    >>> ring = np.array([[1.0, 0, 0], [0, 1, 0.5], [-1, 0, 1]])
    >>> taper(ring, rate=-1.0)
    array([[1. , 0. , 0. ],
           [0. , 0.5, 0.5],
           [0. , 0. , 1. ]])
    """
    pts = as_points(points, "points", count="n_points")
    n = _direction(axis, "axis")
    c = as_array(center, "center", (3,))
    _exactly_one("rate", rate, "profile", profile)
    v = pts - c
    s = v @ n
    if profile is None:
        factors = 1.0 + float(as_scalars(rate, "rate")) * s
    else:
        factors = _profile_values(profile, s, "profile")
    across = v - s[:, None] * n
    return pts + (factors - 1.0)[:, None] * across


def position_translation(points, *, amount, direction=(1.0, 0.0, 0.0), axis=(0.0, 0.0, 1.0)):
    """Translation depending on the position: ``x' = x + f(x . axis) direction``.

    Parameters
    ----------
    points : array_like, shape (n_points, 3)
    amount : float or callable
        A number ``a`` gives the linear offset ``f(s) = a * s`` (a shear); a callable ``f`` is
        called as ``f(s)`` and returns the offsets, shape ``(n_points,)``, e.g.
        ``lambda z: 0.2 * np.sin(3 * z)``.
    direction : array_like, shape (3,)
        Direction of the translation (normalised), ``x`` by default.
    axis : array_like, shape (3,)
        Direction along which the offset varies (normalised), ``z`` by default; ``s = x . axis``.

    Returns
    -------
    ndarray, shape (n_points, 3)

    Notes
    -----
    The lecture's *translation dépendant de la position*: ``x' = x + f(s) d`` with ``s = x . a``,
    that is ``x' = M(x) x`` with ``M(x)`` the translation by ``f(s) d``. With ``f(s) = a s`` and
    ``d`` orthogonal to the axis it is a linear shear (volume preserving, but not an isometry).

    Examples
    --------
    >>> import numpy as np
    >>> column = np.array([[0.0, 0, 0], [0, 0, 1], [0, 0, 2]])
    >>> position_translation(column, amount=0.5)  # x' = x + 0.5 z
    array([[0. , 0. , 0. ],
           [0.5, 0. , 1. ],
           [1. , 0. , 2. ]])
    >>> position_translation(column, amount=lambda z: z**2, direction=(0, 1, 0))[:, 1]
    array([0., 1., 4.])
    """
    pts = as_points(points, "points", count="n_points")
    d = _direction(direction, "direction")
    a = _direction(axis, "axis")
    s = pts @ a
    if callable(amount):
        offsets = _profile_values(amount, s, "amount")
    else:
        offsets = float(as_scalars(amount, "amount")) * s
    return pts + offsets[:, None] * d


# --------------------------------------------------------------------------------------------------
# local transforms by segmentation
# --------------------------------------------------------------------------------------------------
def _as_labels(labels, n_points, n_labels):
    lab = as_array(labels, "labels", ("n_points",), dtype=np.int64, sizes={"n_points": n_points})
    bad = np.flatnonzero((lab < -1) | (lab >= n_labels))
    if len(bad):
        i = int(bad[0])
        raise ValueError(
            f"labels[{i}] = {lab[i]} is not a segment: expected -1 (undeformed) or "
            f"0 <= label < n_labels = {n_labels}"
        )
    return lab


def segment_transform(points, labels, transforms):
    """Local transforms by segmentation: ``x'_i = M(E(i)) x_i``, the identity where ``E(i) = -1``.

    Parameters
    ----------
    points : array_like, shape (n_points, 3)
    labels : array_like of int, shape (n_points,)
        The segmentation ``E``: the part of each point, ``0 <= label < n_labels``, or ``-1`` for the
        undeformed set (``M = I``).
    transforms : array_like, shape (n_labels, 4, 4)
        One affine 4x4 transform per part (``docs/conventions.md``).

    Returns
    -------
    ndarray, shape (n_points, 3)
        Points with label ``-1`` are returned exactly.

    Raises
    ------
    ValueError
        On bad shapes, a label outside ``[-1, n_labels)``, or a transform whose last row is not
        ``[0, 0, 0, 1]``.

    Notes
    -----
    The lecture: "on rend les transformations locales artificiellement, morceau par morceau", with
    ``M(E(i)) = I`` for the sets that do not move. Rigid skinning is this with ``M = T(t) T(0)^-1``.
    The seams between parts tear or overlap: smooth skinning blends the transforms instead.

    Examples
    --------
    Lift the points above the plane ``z = 1``, leave the others:

    >>> import numpy as np
    >>> from tpskin import translation
    >>> column = np.array([[0.0, 0, 0], [0, 0, 1], [0, 0, 2]])
    >>> labels = labels_by_plane(column, point=(0, 0, 1), normal=(0, 0, 1))
    >>> labels
    array([-1, -1,  0])
    >>> segment_transform(column, labels, [translation([0, 0, 10])])
    array([[ 0.,  0.,  0.],
           [ 0.,  0.,  1.],
           [ 0.,  0., 12.]])
    """
    pts = as_points(points, "points", count="n_points")
    mats = as_transforms(transforms, "transforms", count="n_labels")
    lab = _as_labels(labels, len(pts), len(mats))
    out = pts.copy()
    for label in np.unique(lab[lab >= 0]):
        part = lab == label
        out[part] = apply_transform(mats[label], pts[part])
    return out


def segment_transform_loop(points, labels, transforms):
    """`segment_transform` vertex by vertex, as in the lecture: ``x'_i = M(E(i)) x_i``.

    A label ``-1`` leaves the vertex where it is (``M = I``). Parameters as in
    `segment_transform`; the reference it is tested against.

    Examples
    --------
    >>> import numpy as np
    >>> up = np.eye(4)
    >>> up[2, 3] = 1.0
    >>> segment_transform_loop([[0.0, 0, 0], [1.0, 0, 0]], [-1, 0], up[None]).tolist()
    [[0.0, 0.0, 0.0], [1.0, 0.0, 1.0]]
    """
    pts = np.array(points, dtype=np.float64)
    out = pts.copy()
    for k in range(len(pts)):
        if labels[k] >= 0:
            M = np.asarray(transforms[labels[k]], dtype=np.float64)
            x = np.append(pts[k], 1.0)
            out[k] = (M @ x)[:3]
    return out


def labels_by_plane(points, point, normal, *, below=-1, above=0):
    """Segment points by a plane: ``above`` on the side the normal points to, ``below`` elsewhere.

    Parameters
    ----------
    points : array_like, shape (n_points, 3)
    point : array_like, shape (3,)
        A point of the plane.
    normal : array_like, shape (3,)
        Normal of the plane (need not be unit; must be non-zero).
    below, above : int
        Labels of the two sides; by default the points with ``(x - p) . n > 0`` get 0 (moved by
        ``transforms[0]`` in :func:`segment_transform`) and the others, including those on the
        plane, get
        -1 (undeformed).

    Returns
    -------
    ndarray of int64, shape (n_points,)

    Examples
    --------
    >>> pts = [[0.0, 0, 0], [2, 0, 0]]
    >>> labels_by_plane(pts, point=(1, 0, 0), normal=(1, 0, 0), below=0, above=1)
    array([0, 1])
    """
    pts = as_points(points, "points", count="n_points")
    p = as_array(point, "point", (3,))
    n = _direction(normal, "normal")
    return np.where((pts - p) @ n > 0.0, np.int64(above), np.int64(below)).astype(np.int64)


def labels_along_axis(points, cuts, *, axis=(0.0, 0.0, 1.0)):
    """Segment points into slabs along an axis: label ``k`` between ``cuts[k-1]`` and ``cuts[k]``.

    Parameters
    ----------
    points : array_like, shape (n_points, 3)
    cuts : array_like, shape (n_cuts,)
        Increasing coordinates ``s = x . axis`` where one part ends and the next begins.
    axis : array_like, shape (3,)
        Direction along which to cut (normalised), ``z`` by default.

    Returns
    -------
    ndarray of int64, shape (n_points,)
        ``0`` for ``s < cuts[0]``, ``k`` for ``cuts[k-1] <= s < cuts[k]``, ``n_cuts`` after the last
        cut: a segmentation ``E`` for a chain of ``n_cuts + 1`` parts (an arm: shoulder, elbow,
        wrist).

    Examples
    --------
    >>> import numpy as np
    >>> z = np.linspace(0, 3, 7)
    >>> labels_along_axis(np.c_[0 * z, 0 * z, z], [1.0, 2.0])
    array([0, 0, 1, 1, 2, 2, 2])
    """
    pts = as_points(points, "points", count="n_points")
    c = as_array(cuts, "cuts", ("n_cuts",))
    if np.any(np.diff(c) <= 0):
        raise ValueError(f"cuts must be strictly increasing, got {c.tolist()}")
    a = _direction(axis, "axis")
    return np.searchsorted(c, pts @ a, side="right").astype(np.int64)


# --------------------------------------------------------------------------------------------------
# blend shapes (the lecture's *interpolation de formes*)
# --------------------------------------------------------------------------------------------------
def blend_shapes(base, targets, weights):
    """Blend shapes (*interpolation de formes*): ``base + sum_k w_k (target_k - base)``.

    Parameters
    ----------
    base : array_like, shape (n_vertices, 3)
        The neutral shape (a face at rest).
    targets : array_like, shape (n_targets, n_vertices, 3)
        Sculpted copies of ``base`` with the same connectivity (a smile, a blink, the jaw open).
    weights : array_like, shape (n_targets,)
        How much of each target: 0 is the base, 1 the whole target; values outside [0, 1]
        exaggerate or invert a target, and the weights need not sum to 1.

    Returns
    -------
    ndarray, shape (n_vertices, 3)

    Raises
    ------
    ValueError
        On bad shapes (``targets`` with another vertex count than ``base``, ``weights`` not one per
        target) or non-finite values.

    Notes
    -----
    .. math:: x = b + \\sum_k w_k\\, (t_k - b)

    The *deltas* ``t_k - b`` add up: a smile and a blink sculpted apart combine without a sculpt of
    their own. The blend is linear, so each vertex moves on straight lines (a jaw that opens with
    one target goes straight down instead of turning about the jaw's hinge): faces are made with
    blend shapes, limbs with a skeleton. With weights summing to 1 this is the affine combination
    ``(1 - sum w) b + sum w_k t_k``.

    Examples
    --------
    >>> import numpy as np
    >>> base = np.zeros((2, 3))
    >>> smile = base + [0.0, 0.0, 1.0]
    >>> wide = base + [2.0, 0.0, 0.0]
    >>> blend_shapes(base, [smile, wide], [0.5, 0.25]).tolist()
    [[0.5, 0.0, 0.5], [0.5, 0.0, 0.5]]
    """
    b = as_points(base, "base")
    t = as_array(targets, "targets", ("n_targets", "n_vertices", 3), sizes={"n_vertices": len(b)})
    w = as_array(weights, "weights", ("n_targets",), sizes={"n_targets": len(t)})
    return b + np.einsum("k,kvd->vd", w, t - b)


# --------------------------------------------------------------------------------------------------
# free-form deformation (Sederberg & Parry 1986)
# --------------------------------------------------------------------------------------------------
def _box(lower, upper):
    lo = as_array(lower, "lower", (3,))
    hi = as_array(upper, "upper", (3,))
    if np.any(hi <= lo):
        k = int(np.flatnonzero(hi <= lo)[0])
        raise ValueError(
            f"the box must have upper > lower on every axis, got lower[{k}] = {lo[k]:g} and "
            f"upper[{k}] = {hi[k]:g}"
        )
    return lo, hi


def _lattice_shape(shape):
    try:
        counts = tuple(int(n) for n in shape)
    except (TypeError, ValueError):
        raise ValueError(
            f"shape must be three point counts (l+1, m+1, p+1), got {shape!r}"
        ) from None
    if len(counts) != 3 or any(n < 2 for n in counts):
        raise ValueError(
            f"a lattice needs at least 2 points on each axis: shape must be (l+1, m+1, p+1) with "
            f"every count >= 2, got {shape!r}"
        )
    return counts


def ffd_lattice(shape, *, lower, upper):
    """The rest lattice of `ffd`: the regular grid of control points over the box ``[lower, upper]``.

    Parameters
    ----------
    shape : (int, int, int)
        ``(l + 1, m + 1, p + 1)`` control points along x, y and z, at least 2 on each axis.
    lower, upper : array_like, shape (3,)
        Opposite corners of the box, ``lower < upper`` on each axis.

    Returns
    -------
    ndarray, shape (l + 1, m + 1, p + 1, 3)
        ``lattice[i, j, k] = lower + (i / l, j / m, k / p) * (upper - lower)``.

    Examples
    --------
    >>> ffd_lattice((2, 2, 3), lower=[0, 0, 0], upper=[1, 1, 2])[1, 0, 1].tolist()
    [1.0, 0.0, 1.0]
    """
    counts = _lattice_shape(shape)
    lo, hi = _box(lower, upper)
    s, t, u = (np.linspace(0.0, 1.0, n) for n in counts)
    unit = np.stack(np.meshgrid(s, t, u, indexing="ij"), axis=-1)
    return lo + unit * (hi - lo)


def bernstein(degree, s):
    """The Bernstein polynomials of ``degree`` at ``s``: ``C(n, i) s^i (1 - s)^(n - i)``, i = 0..n.

    Parameters
    ----------
    degree : int
        ``n >= 1``.
    s : array_like, shape (n_points,)
        Parameters, usually in [0, 1].

    Returns
    -------
    ndarray, shape (n_points, degree + 1)
        Each row sums to 1 (partition of unity) and ``sum_i (i / n) B_i(s) = s`` (linear precision):
        the two facts that make the rest lattice the identity.

    Examples
    --------
    >>> bernstein(2, [0.0, 0.5, 1.0]).tolist()
    [[1.0, 0.0, 0.0], [0.25, 0.5, 0.25], [0.0, 0.0, 1.0]]
    """
    from math import comb

    s = as_array(s, "s", ("n_points",))
    i = np.arange(degree + 1)
    binomial = np.array([comb(degree, k) for k in i], dtype=np.float64)
    return binomial * s[:, None] ** i * (1.0 - s[:, None]) ** (degree - i)


def ffd(points, lattice, *, lower, upper):
    """Free-form deformation (*déformation molle*): move a lattice of control points, the points follow.

    Parameters
    ----------
    points : array_like, shape (n_points, 3)
        Points to deform, normally inside the box ``[lower, upper]``.
    lattice : array_like, shape (l + 1, m + 1, p + 1, 3)
        The control points ``P_ijk`` (``i, j, k`` along x, y, z), at least 2 along each axis. Their
        rest position is `ffd_lattice` ``(shape, lower=lower, upper=upper)``.
    lower, upper : array_like, shape (3,)
        The box of the rest lattice, ``lower < upper`` on each axis.

    Returns
    -------
    ndarray, shape (n_points, 3)

    Raises
    ------
    ValueError
        On bad shapes, a lattice with fewer than 2 points along an axis, or ``upper <= lower``.

    Notes
    -----
    Each point gets local coordinates ``(s, t, u) = (x - lower) / (upper - lower)`` in the rest
    box, then goes to the trivariate Bernstein polynomial of the lattice,

    .. math:: X(s, t, u) = \\sum_{i=0}^{l} \\sum_{j=0}^{m} \\sum_{k=0}^{p}
              B_i^l(s)\\, B_j^m(t)\\, B_k^p(u)\\, P_{ijk}.

    The rest lattice gives back every point (linear precision of `bernstein`), and moving the
    lattice by an affine map moves every point by that map (the weights sum to 1). The lattice is
    a Bézier volume: the space inside deforms smoothly, and the mesh with it, whatever its
    connectivity. Points outside the box follow the same polynomial, which amplifies the lattice's
    moves there: keep the box around what you deform.

    References
    ----------
    T. W. Sederberg and S. R. Parry, "Free-form deformation of solid geometric models",
    SIGGRAPH '86, Computer Graphics 20(4), 151-160, 1986.

    Examples
    --------
    The rest lattice is the identity; a lattice moved up by 1 moves every point up by 1:

    >>> import numpy as np
    >>> rest = ffd_lattice((3, 2, 2), lower=[0, 0, 0], upper=[2, 1, 1])
    >>> p = np.array([[0.5, 0.5, 0.5], [1.9, 0.1, 0.3]])
    >>> bool(np.allclose(ffd(p, rest, lower=[0, 0, 0], upper=[2, 1, 1]), p))
    True
    >>> ffd(p, rest + [0, 0, 1], lower=[0, 0, 0], upper=[2, 1, 1]).round(12).tolist()
    [[0.5, 0.5, 1.5], [1.9, 0.1, 1.3]]
    """
    pts = as_points(points, "points", count="n_points")
    lo, hi = _box(lower, upper)
    try:
        shape = np.shape(lattice)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"lattice must be an array of shape (l+1, m+1, p+1, 3): {exc}") from None
    if len(shape) != 4 or shape[3] != 3:
        raise ValueError(f"lattice must have shape (l+1, m+1, p+1, 3), got {shape}")
    _lattice_shape(shape[:3])
    control = as_array(lattice, "lattice", shape)
    local = (pts - lo) / (hi - lo)  # (s, t, u) of every point in the rest box
    bs, bt, bu = (bernstein(n - 1, local[:, a]) for a, n in enumerate(shape[:3]))
    # the weight B_i(s) B_j(t) B_k(u) of every control point P_ijk, one row per point
    # (the same sum as np.einsum("ni,nj,nk,ijkd->nd", bs, bt, bu, control), ten times faster)
    tensor = bs[:, :, None, None] * bt[:, None, :, None] * bu[:, None, None, :]
    return tensor.reshape(len(pts), -1) @ control.reshape(-1, 3)

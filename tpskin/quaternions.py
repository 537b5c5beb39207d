"""Unit quaternions and dual quaternions: rotations (and rigid motions) that interpolate well.

The lecture's *Améliorations possibles*: blending matrices linearly is wrong (``R1 + R2`` is not a
rotation); quaternions interpolate rotations (slerp) and dual quaternions interpolate rigid motions
(dual quaternion skinning).

Conventions (see ``docs/conventions.md``): a quaternion is ``[w, x, y, z]`` (scalar first), unit
norm for a rotation, and ``q`` and ``-q`` are the same rotation; scipy's ``Rotation.as_quat()`` is
``[x, y, z, w]`` unless called with ``scalar_first=True``. A dual quaternion is
``[real (w, x, y, z), dual (w, x, y, z)]``, shape ``(8,)``: the real part is the rotation ``r``, the
dual part ``d = 0.5 * t * r`` with ``t = [0, tx, ty, tz]``. Every function is vectorised over
leading dimensions: ``(..., 4)`` quaternions, ``(..., 8)`` dual quaternions, ``(..., 3, 3)`` or
``(..., 4, 4)`` matrices.
"""

from __future__ import annotations

import numpy as np

from ._validate import as_points, as_scalars, as_stack, check_affine, check_rotation, unit_vectors

__all__ = [
    "quaternion_from_axis_angle",
    "quaternion_to_axis_angle",
    "quaternion_from_matrix",
    "quaternion_to_matrix",
    "quaternion_multiply",
    "quaternion_conjugate",
    "quaternion_normalize",
    "quaternion_rotate",
    "quaternion_slerp",
    "dual_quaternion_from_transform",
    "dual_quaternion_to_transform",
    "dual_quaternion_multiply",
    "dual_quaternion_normalize",
    "dual_quaternion_transform_points",
]


def _normalized(q, name):
    """Divide validated ``(..., 4)`` quaternions by their norm; a zero quaternion is an error."""
    norm = np.linalg.norm(q, axis=-1, keepdims=True)
    if np.any(norm == 0.0):
        bad = tuple(int(i) for i in np.argwhere(norm[..., 0] == 0.0)[0])
        label = f"{name}[{', '.join(str(i) for i in bad)}]" if bad else name
        raise ValueError(
            f"{label} is the zero quaternion {q[bad].tolist()}: it has no direction to normalise"
        )
    return q / norm


def _dot(a, b):
    """Row-wise dot product of ``(..., m)`` arrays, shape ``(..., 1)``."""
    return np.einsum("...i,...i->...", a, b)[..., None]


def _multiply(a, b):
    """Hamilton product of validated ``(..., 4)`` arrays."""
    aw, ax, ay, az = np.moveaxis(a, -1, 0)
    bw, bx, by, bz = np.moveaxis(b, -1, 0)
    return np.stack(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ],
        axis=-1,
    )


def _conjugate(q):
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def _rotate(q, points):
    """Rotate ``(..., 3)`` points by unit ``(..., 4)`` quaternions (broadcasting)."""
    w, u = q[..., :1], q[..., 1:]
    t = 2.0 * np.cross(u, points)
    return points + w * t + np.cross(u, t)


# --------------------------------------------------------------------------------------------------
# quaternions
# --------------------------------------------------------------------------------------------------
def quaternion_from_axis_angle(axis, angle):
    """The unit quaternion of the rotation ``R(n, phi)``: ``q = [cos(phi/2), sin(phi/2) n]``.

    Parameters
    ----------
    axis : array_like, shape (3,) or (..., 3)
        Rotation axis (normalised here).
    angle : float or array_like
        Angle in radians; broadcasts with ``axis[..., 0]``.

    Returns
    -------
    q : ndarray, shape (4,) or (..., 4)
        ``[w, x, y, z]`` with unit norm.

    Raises
    ------
    ValueError
        On a zero or non-finite axis, a non-finite angle or a wrong shape.

    Notes
    -----
    The half angle is why ``q`` and ``-q`` (angle ``phi + 2 pi``) are one rotation.
    See ``docs/conventions.md``.

    Examples
    --------
    >>> import numpy as np
    >>> np.round(quaternion_from_axis_angle([0, 0, 2], np.pi), 12) + 0.0
    array([0., 0., 0., 1.])
    """
    n = unit_vectors(as_stack(axis, "axis", (3,)), "axis")
    half = 0.5 * as_scalars(angle, "angle")[..., None]
    shape = np.broadcast_shapes(n.shape[:-1], half.shape[:-1])
    w = np.broadcast_to(np.cos(half), shape + (1,))
    v = np.broadcast_to(np.sin(half) * n, shape + (3,))
    return np.concatenate([w, v], axis=-1)


def quaternion_to_axis_angle(q):
    """Axis and angle of the rotation of ``q``, with the angle in ``[0, pi]``.

    Parameters
    ----------
    q : array_like, shape (4,) or (..., 4)
        Quaternions ``[w, x, y, z]``, normalised here (the zero quaternion is an error).

    Returns
    -------
    axis : ndarray, shape (3,) or (..., 3)
        Unit axis; ``[1, 0, 0]`` by convention for the identity (angle 0), where any axis would do.
    angle : ndarray, shape () or (...)
        ``2 atan2(|v|, |w|)`` in ``[0, pi]``; ``q`` and ``-q`` give the same answer.

    Notes
    -----
    ``atan2`` rather than ``2 acos(w)`` stays accurate for tiny angles. When ``w < 0`` the
    quaternion is replaced by ``-q`` (same rotation) so that the angle is at most ``pi``.

    Examples
    --------
    >>> import numpy as np
    >>> axis, angle = quaternion_to_axis_angle(quaternion_from_axis_angle([0, 1, 0], 0.25))
    >>> np.allclose(axis, [0, 1, 0]), bool(np.isclose(angle, 0.25))
    (True, True)
    >>> axis, angle = quaternion_to_axis_angle(-quaternion_from_axis_angle([0, 1, 0], 0.25))
    >>> np.allclose(axis, [0, 1, 0]), bool(np.isclose(angle, 0.25))
    (True, True)
    """
    q = _normalized(as_stack(q, "q", (4,)), "q")
    q = np.where(q[..., :1] < 0.0, -q, q)
    v = q[..., 1:]
    s = np.linalg.norm(v, axis=-1)
    angle = 2.0 * np.arctan2(s, q[..., 0])
    safe = np.where(s > 0.0, s, 1.0)[..., None]
    axis = np.where(s[..., None] > 0.0, v / safe, np.array([1.0, 0.0, 0.0]))
    return axis, angle


def quaternion_from_matrix(R):
    """The unit quaternion (``w >= 0``) of a rotation matrix, robust up to 180 degrees included.

    Parameters
    ----------
    R : array_like, shape (3, 3), (4, 4), (..., 3, 3) or (..., 4, 4)
        Rotation matrices, or rigid transforms whose ``[:3, :3]`` block is used (the translation is
        ignored).

    Returns
    -------
    q : ndarray, shape (4,) or (..., 4)
        ``[w, x, y, z]``, unit norm, ``w >= 0`` (at exactly 180 degrees ``w = 0`` and either sign of
        the axis is the same rotation).

    Raises
    ------
    ValueError
        If the shape is wrong or a matrix is not a rotation (orthonormal, ``det = +1``, tolerance
        1e-6).

    Notes
    -----
    Shepperd's method: from ``R = R(q)``,

    .. math::

        4w^2 = 1 + tr R, \\quad 4x^2 = 1 + R_{00} - R_{11} - R_{22}, \\quad
        4y^2 = 1 - R_{00} + R_{11} - R_{22}, \\quad 4z^2 = 1 - R_{00} - R_{11} + R_{22}

    and the off-diagonal sums and differences give the products: ``4wx = R21 - R12``,
    ``4wy = R02 - R20``, ``4wz = R10 - R01``, ``4xy = R01 + R10``, ``4xz = R02 + R20``,
    ``4yz = R12 + R21``. Dividing by ``w`` alone (the textbook formula) fails near 180 degrees where
    ``w -> 0``; Shepperd picks the largest of ``tr R, R00, R11, R22``, whose component is at least
    1/2, and divides by that one. See ``docs/conventions.md``.

    References
    ----------
    .. [1] S. W. Shepperd, "Quaternion from rotation matrix", Journal of Guidance and Control 1(3),
       223-224, 1978.

    Examples
    --------
    A half turn about ``z`` (``w = 0``, where the naive formula divides by zero):

    >>> import numpy as np
    >>> np.round(quaternion_from_matrix(np.diag([-1.0, -1.0, 1.0])), 12) + 0.0
    array([0., 0., 0., 1.])
    >>> from tpskin.rotations import rotation_matrix
    >>> q = quaternion_from_matrix(rotation_matrix([1, 1, 1], 2 * np.pi / 3))
    >>> np.allclose(q, [0.5, 0.5, 0.5, 0.5])
    True
    """
    try:
        shape = np.shape(R)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"R must be an array of shape (..., 3, 3) or (..., 4, 4): {exc}") from None
    if shape[-2:] not in ((3, 3), (4, 4)):
        raise ValueError(
            f"R must have shape (3, 3), (4, 4), (..., 3, 3) or (..., 4, 4), got {shape}"
        )
    size = shape[-1]
    M = as_stack(R, "R", (size, size))
    if size == 4:
        check_affine(M, "R")
    m = M[..., :3, :3]
    check_rotation(m, "R" if size == 3 else "R[..., :3, :3]")
    m00, m01, m02 = m[..., 0, 0], m[..., 0, 1], m[..., 0, 2]
    m10, m11, m12 = m[..., 1, 0], m[..., 1, 1], m[..., 1, 2]
    m20, m21, m22 = m[..., 2, 0], m[..., 2, 1], m[..., 2, 2]
    trace = m00 + m11 + m22
    # Row k holds 4 * c_k * q, where c_k is the component (w, x, y or z) that case k divides by.
    candidates = np.stack(
        [
            np.stack([1.0 + trace, m21 - m12, m02 - m20, m10 - m01], axis=-1),
            np.stack([m21 - m12, 1.0 + m00 - m11 - m22, m01 + m10, m02 + m20], axis=-1),
            np.stack([m02 - m20, m01 + m10, 1.0 - m00 + m11 - m22, m12 + m21], axis=-1),
            np.stack([m10 - m01, m02 + m20, m12 + m21, 1.0 - m00 - m11 + m22], axis=-1),
        ],
        axis=-2,
    )
    case = np.argmax(np.stack([trace, m00, m11, m22], axis=-1), axis=-1)
    q = np.take_along_axis(candidates, case[..., None, None], axis=-2)[..., 0, :]
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    return np.where(q[..., :1] < 0.0, -q, q)


def quaternion_to_matrix(q):
    """The 3x3 rotation matrix of a quaternion (normalised first).

    Parameters
    ----------
    q : array_like, shape (4,) or (..., 4)
        ``[w, x, y, z]``; the zero quaternion is an error.

    Returns
    -------
    R : ndarray, shape (3, 3) or (..., 3, 3)
        Rotation applied as ``R x`` to columns, ``points @ R.T`` to rows. ``q`` and ``-q`` give the
        same matrix (every entry is quadratic in ``q``).

    Notes
    -----
    .. math::

        R(q) = \\begin{pmatrix}
            1 - 2(y^2 + z^2) & 2(xy - wz) & 2(xz + wy) \\\\
            2(xy + wz) & 1 - 2(x^2 + z^2) & 2(yz - wx) \\\\
            2(xz - wy) & 2(yz + wx) & 1 - 2(x^2 + y^2)
        \\end{pmatrix}

    which equals the lecture's ``R(n, phi)`` for ``q = [cos(phi/2), sin(phi/2) n]``.

    Examples
    --------
    >>> import numpy as np
    >>> from tpskin.rotations import rotation_matrix
    >>> q = quaternion_from_axis_angle([1, 2, 3], 0.4)
    >>> np.allclose(quaternion_to_matrix(q), rotation_matrix([1, 2, 3], 0.4))
    True
    >>> np.allclose(quaternion_to_matrix(-q), quaternion_to_matrix(q))
    True
    """
    q = _normalized(as_stack(q, "q", (4,)), "q")
    w, x, y, z = np.moveaxis(q, -1, 0)
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], axis=-1),
            np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], axis=-1),
            np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], axis=-1),
        ],
        axis=-2,
    )


def quaternion_multiply(q1, q2):
    """Hamilton product ``q1 * q2``: the rotation ``q2`` followed by ``q1``.

    Parameters
    ----------
    q1, q2 : array_like, shape (4,) or (..., 4)
        Broadcast together.

    Returns
    -------
    ndarray, shape (4,) or (..., 4)

    Notes
    -----
    With ``q = [w, v]``: ``q1 q2 = [w1 w2 - v1 . v2, w1 v2 + w2 v1 + v1 x v2]``; not commutative,
    and ``R(q1 q2) = R(q1) @ R(q2)`` like matrices (``docs/conventions.md``: ``A @ B`` applies ``B``
    first).

    Examples
    --------
    >>> import numpy as np
    >>> i, j = np.array([0.0, 1, 0, 0]), np.array([0.0, 0, 1, 0])
    >>> quaternion_multiply(i, j), quaternion_multiply(j, i)  # i j = k = -j i
    (array([0., 0., 0., 1.]), array([ 0.,  0.,  0., -1.]))
    """
    return _multiply(as_stack(q1, "q1", (4,)), as_stack(q2, "q2", (4,)))


def quaternion_conjugate(q):
    """The conjugate ``[w, -x, -y, -z]``: the inverse rotation for a unit quaternion.

    Parameters
    ----------
    q : array_like, shape (4,) or (..., 4)

    Returns
    -------
    ndarray, shape (4,) or (..., 4)

    Examples
    --------
    >>> import numpy as np
    >>> q = quaternion_from_axis_angle([0, 0, 1], 0.3)
    >>> np.allclose(quaternion_multiply(q, quaternion_conjugate(q)), [1, 0, 0, 0])
    True
    """
    return _conjugate(as_stack(q, "q", (4,)))


def quaternion_normalize(q):
    """Scale quaternions to unit norm.

    Parameters
    ----------
    q : array_like, shape (4,) or (..., 4)

    Returns
    -------
    ndarray, shape (4,) or (..., 4)

    Raises
    ------
    ValueError
        For a zero quaternion (it represents no rotation) or non-finite values.

    Examples
    --------
    >>> quaternion_normalize([0.0, 0.0, 3.0, 4.0])
    array([0. , 0. , 0.6, 0.8])
    """
    return _normalized(as_stack(q, "q", (4,)), "q")


def quaternion_rotate(q, points):
    """Rotate row points by a quaternion: ``x' = q x q*`` (``q`` normalised first).

    Parameters
    ----------
    q : array_like, shape (4,) or (n_points, 4)
        One rotation for all points, or one per point.
    points : array_like, shape (n_points, 3)

    Returns
    -------
    ndarray, shape (n_points, 3)
        Same as ``points @ quaternion_to_matrix(q).T``.

    Notes
    -----
    With ``q = [w, u]``: ``t = 2 u x x`` and ``x' = x + w t + u x t``.

    Examples
    --------
    >>> import numpy as np
    >>> q = quaternion_from_axis_angle([1, 1, 1], 2 * np.pi / 3)
    >>> np.round(quaternion_rotate(q, np.eye(3)), 12) + 0.0  # x -> y, y -> z, z -> x
    array([[0., 1., 0.],
           [0., 0., 1.],
           [1., 0., 0.]])
    """
    pts = as_points(points, "points", count="n_points")
    q = as_stack(q, "q", (4,))
    if q.ndim != 1 and q.shape != (len(pts), 4):
        raise ValueError(
            f"q must have shape (4,) or (n_points, 4) = ({len(pts)}, 4), got {q.shape}"
        )
    return _rotate(_normalized(q, "q"), pts)


def quaternion_slerp(q0, q1, t):
    """Spherical linear interpolation between two rotations, along the shorter arc.

    Parameters
    ----------
    q0, q1 : array_like, shape (4,) or (..., 4)
        Start and end rotations (normalised here).
    t : float or array_like
        Interpolation parameter(s), ``0`` gives ``q0`` and ``1`` gives ``q1`` (or ``-q1``, the same
        rotation). Broadcasts with the leading dimensions of ``q0`` and ``q1``: one pair of
        quaternions and ``k`` values of ``t`` give ``k`` quaternions.

    Returns
    -------
    q : ndarray, shape broadcast(q0.shape[:-1], q1.shape[:-1], t.shape) + (4,)
        Unit quaternions.

    Notes
    -----
    With ``alpha`` the angle between ``q0`` and ``q1`` as 4-vectors (half the rotation angle between
    them), Shoemake's formula is

    .. math::

        \\mathrm{slerp}(q_0, q_1, t) = \\frac{\\sin((1 - t)\\alpha)}{\\sin\\alpha} q_0
        + \\frac{\\sin(t\\alpha)}{\\sin\\alpha} q_1

    It turns at constant angular speed: the rotation from ``q0`` to ``slerp(t)`` has angle ``t``
    times the angle from ``q0`` to ``q1``. If ``q0 . q1 < 0``, ``q1`` is replaced by ``-q1`` (same
    rotation) so that the path is the shorter one. ``alpha = 2 atan2(|q1 - q0|, |q1 + q0|)`` is
    accurate even for nearly equal quaternions; below ``alpha = 1e-8`` the normalised linear
    interpolation is used instead (it agrees to rounding error there, and ``sin(alpha)`` would
    vanish).

    References
    ----------
    .. [1] K. Shoemake, "Animating rotation with quaternion curves", SIGGRAPH '85, Computer Graphics
       19(3), 245-254, 1985.

    Examples
    --------
    Halfway between the identity and a quarter turn about ``z`` is an eighth of a turn:

    >>> import numpy as np
    >>> q0, q1 = np.array([1.0, 0, 0, 0]), quaternion_from_axis_angle([0, 0, 1], np.pi / 2)
    >>> np.allclose(quaternion_slerp(q0, q1, 0.5), quaternion_from_axis_angle([0, 0, 1], np.pi / 4))
    True
    >>> quaternion_slerp(q0, q1, np.linspace(0, 1, 5)).shape
    (5, 4)
    """
    a = _normalized(as_stack(q0, "q0", (4,)), "q0")
    b = _normalized(as_stack(q1, "q1", (4,)), "q1")
    t = as_scalars(t, "t")[..., None]
    b = np.where(np.sum(a * b, axis=-1, keepdims=True) < 0.0, -b, b)
    alpha = 2.0 * np.arctan2(
        np.linalg.norm(b - a, axis=-1, keepdims=True), np.linalg.norm(b + a, axis=-1, keepdims=True)
    )
    small = alpha < 1e-8
    sin_alpha = np.where(small, 1.0, np.sin(alpha))
    w0 = np.where(small, 1.0 - t, np.sin((1.0 - t) * alpha) / sin_alpha)
    w1 = np.where(small, t, np.sin(t * alpha) / sin_alpha)
    q = w0 * a + w1 * b
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


# --------------------------------------------------------------------------------------------------
# dual quaternions
# --------------------------------------------------------------------------------------------------
def dual_quaternion_from_transform(M):
    """The unit dual quaternion ``[r, d]`` of a rigid 4x4 transform, with ``d = 0.5 * t * r``.

    Parameters
    ----------
    M : array_like, shape (4, 4) or (..., 4, 4)
        Rigid transforms (rotation + translation, last row ``[0, 0, 0, 1]``).

    Returns
    -------
    dq : ndarray, shape (8,) or (..., 8)
        ``[r_w, r_x, r_y, r_z, d_w, d_x, d_y, d_z]``; ``r = quaternion_from_matrix(M)`` has
        ``r_w >= 0``.

    Raises
    ------
    ValueError
        If ``M`` has the wrong shape or is not rigid (scalings, shears and reflections have no dual
        quaternion).

    Notes
    -----
    ``dq = r + eps d`` with ``eps^2 = 0``, ``d = (1/2) t r`` and ``t = [0, tx, ty, tz]``: first
    rotate by ``r``, then translate by ``t``. See ``docs/conventions.md``.

    References
    ----------
    .. [1] L. Kavan, S. Collins, J. Žára and C. O'Sullivan, "Geometric skinning with approximate
       dual quaternion blending", ACM Transactions on Graphics 27(4), 105, 2008.

    Examples
    --------
    A pure translation has ``r = 1`` and ``d = [0, t / 2]``:

    >>> from tpskin.rotations import translation
    >>> dual_quaternion_from_transform(translation([2.0, 4.0, 6.0]))
    array([1., 0., 0., 0., 0., 1., 2., 3.])
    """
    M = as_stack(M, "M", (4, 4))
    check_affine(M, "M")
    check_rotation(M[..., :3, :3], "M[..., :3, :3]" if M.ndim > 2 else "M[:3, :3]")
    r = quaternion_from_matrix(M[..., :3, :3])
    t = np.concatenate([np.zeros(M.shape[:-2] + (1,)), M[..., :3, 3]], axis=-1)
    return np.concatenate([r, 0.5 * _multiply(t, r)], axis=-1)


def dual_quaternion_normalize(dq):
    """Normalise dual quaternions: unit real part and dual part orthogonal to it.

    Parameters
    ----------
    dq : array_like, shape (8,) or (..., 8)

    Returns
    -------
    ndarray, shape (8,) or (..., 8)
        Unit dual quaternions, each the dual quaternion of a rigid motion.

    Raises
    ------
    ValueError
        If a real part is zero (for instance after blending ``r`` with ``-r``).

    Notes
    -----
    The dual norm of ``b = b0 + eps be`` is ``|b| = |b0| + eps (b0 . be) / |b0|``; dividing by it
    gives

    .. math::

        \\hat r = \\frac{b_0}{|b_0|}, \\qquad
        \\hat d = \\frac{b_\\varepsilon}{|b_0|} - \\hat r \\left(\\hat r \\cdot
        \\frac{b_\\varepsilon}{|b_0|}\\right)

    which is the step after blending in dual quaternion skinning (Kavan et al. 2008).

    References
    ----------
    .. [1] L. Kavan, S. Collins, J. Žára and C. O'Sullivan, "Geometric skinning with approximate
       dual quaternion blending", ACM Transactions on Graphics 27(4), 105, 2008.

    Examples
    --------
    >>> import numpy as np
    >>> dq = dual_quaternion_normalize([2.0, 0, 0, 0, 0.5, 1, 0, 0])
    >>> dq
    array([1. , 0. , 0. , 0. , 0. , 0.5, 0. , 0. ])
    """
    dq = as_stack(dq, "dq", (8,))
    real = dq[..., :4]
    squared = _dot(real, real)
    if np.any(squared == 0.0):
        bad = tuple(int(i) for i in np.argwhere(squared[..., 0] == 0.0)[0])
        label = f"dq[{', '.join(str(i) for i in bad)}]" if bad else "dq"
        raise ValueError(
            f"{label} has a zero real part {real[bad].tolist()}: it is not a rigid motion"
        )
    out = dq / np.sqrt(squared)  # r / |r|, d / |r|
    r, d = out[..., :4], out[..., 4:]  # views into out
    d -= _dot(r, d) * r  # d perpendicular to r
    return out


def _translation_of(dq):
    """Translation ``t = 2 d r*`` (vector part) of normalised dual quaternions."""
    return 2.0 * _multiply(dq[..., 4:], _conjugate(dq[..., :4]))[..., 1:]


def dual_quaternion_to_transform(dq):
    """The rigid 4x4 transform of a dual quaternion (normalised first).

    Parameters
    ----------
    dq : array_like, shape (8,) or (..., 8)

    Returns
    -------
    M : ndarray, shape (4, 4) or (..., 4, 4)
        ``[[R(r), t], [0, 1]]`` with ``t = 2 d r*`` (the vector part).

    Examples
    --------
    >>> import numpy as np
    >>> from tpskin.rotations import rotation
    >>> M = rotation([0, 0, 1], 0.5, center=[1, 2, 3])
    >>> np.allclose(dual_quaternion_to_transform(dual_quaternion_from_transform(M)), M)
    True
    """
    dq = dual_quaternion_normalize(dq)
    rotation = quaternion_to_matrix(dq[..., :4])
    # tpskin.homogeneous's [[R, t], [0, 1]], assembled here: rotations imports this module (rigid_log)
    M = np.zeros(rotation.shape[:-2] + (4, 4))
    M[..., :3, :3], M[..., :3, 3], M[..., 3, 3] = rotation, _translation_of(dq), 1.0
    return M


def dual_quaternion_multiply(a, b):
    """Product of dual quaternions: ``(ra + eps da)(rb + eps db) = ra rb + eps (ra db + da rb)``.

    Parameters
    ----------
    a, b : array_like, shape (8,) or (..., 8)
        Broadcast together.

    Returns
    -------
    ndarray, shape (8,) or (..., 8)
        The motion ``b`` followed by ``a``: the dual quaternion of ``A @ B`` (up to sign).

    Examples
    --------
    >>> import numpy as np
    >>> from tpskin.rotations import rotation, translation
    >>> A, B = rotation([0, 1, 0], 0.3), translation([1.0, 2.0, 3.0])
    >>> a, b = dual_quaternion_from_transform(A), dual_quaternion_from_transform(B)
    >>> ab = dual_quaternion_multiply(a, b)
    >>> np.allclose(dual_quaternion_to_transform(ab), A @ B)
    True
    """
    a = as_stack(a, "a", (8,))
    b = as_stack(b, "b", (8,))
    ra, da, rb, db = a[..., :4], a[..., 4:], b[..., :4], b[..., 4:]
    return np.concatenate([_multiply(ra, rb), _multiply(ra, db) + _multiply(da, rb)], axis=-1)


def dual_quaternion_transform_points(dq, points):
    """Apply dual quaternions to row points (normalised first): ``x' = R(r) x + t``.

    Parameters
    ----------
    dq : array_like, shape (8,) or (n_points, 8)
        One rigid motion for all points, or one per point (as in dual quaternion skinning).
    points : array_like, shape (n_points, 3)

    Returns
    -------
    ndarray, shape (n_points, 3)
        Same as ``apply_transform(dual_quaternion_to_transform(dq), points)``.

    Examples
    --------
    >>> import numpy as np
    >>> from tpskin.rotations import apply_transform, rotation
    >>> M = rotation([1, 1, 0], 1.0, center=[0, 0, 1])
    >>> pts = np.array([[0.0, 0.0, 0.0], [1.0, 2.0, 3.0]])
    >>> np.allclose(dual_quaternion_transform_points(dual_quaternion_from_transform(M), pts),
    ...             apply_transform(M, pts))
    True
    """
    pts = as_points(points, "points", count="n_points")
    dq = as_stack(dq, "dq", (8,))
    if dq.ndim != 1 and dq.shape != (len(pts), 8):
        raise ValueError(
            f"dq must have shape (8,) or (n_points, 8) = ({len(pts)}, 8), got {dq.shape}"
        )
    dq = dual_quaternion_normalize(dq)
    return _rotate(dq[..., :4], pts) + _translation_of(dq)

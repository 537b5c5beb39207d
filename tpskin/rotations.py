"""Rotations and homogeneous 4x4 transforms: the lecture's *transformations matricielles*.

The lecture starts the *Déformation* part with linear maps ``x' = M x``: the isometries
(translations, symmetries, rotations, ``|det M| = 1``), the scalings ``diag(s1, s2, s3)`` and, above
all, the rotation ``R(n, phi)`` about an axis ``n`` by an angle ``phi``, centred on a point ``x0``
as ``x' = R (x - x0) + x0 = T R T^-1 x``.

Conventions (see ``docs/conventions.md``): angles in radians, right-handed axes, points are rows and
a 3x3 linear map is applied as ``points @ R.T``; a homogeneous transform ``M`` is a 4x4 matrix
acting on columns ``[x, y, z, 1]``, with its translation in ``M[:3, 3]`` and last row
``[0, 0, 0, 1]``, applied to row points as ``points @ M[:3, :3].T + M[:3, 3]``
(:func:`apply_transform`); ``A @ B`` applies ``B`` first.
"""

from __future__ import annotations

from functools import reduce

import numpy as np

from ._validate import (
    as_array,
    as_points,
    as_scalars,
    as_stack,
    check_affine,
    check_rigid,
    check_rotation,
    rotation_errors,
    unit_vectors,
)
from .quaternions import quaternion_from_matrix

__all__ = [
    "rotation_matrix",
    "translation",
    "scaling",
    "reflection",
    "rotation",
    "homogeneous",
    "compose",
    "rigid_inverse",
    "apply_transform",
    "is_rotation",
    "is_rigid",
    "rigid_log",
    "rigid_exp",
]


# --------------------------------------------------------------------------------------------------
# 3x3 rotations
# --------------------------------------------------------------------------------------------------
def rotation_matrix(axis, angle):
    """The lecture's rotation matrix ``R(n, phi)`` about a unit axis ``n`` by an angle ``phi``.

    Parameters
    ----------
    axis : array_like, shape (3,) or (..., 3)
        Rotation axis through the origin; it is normalised, so ``[0, 0, 2]`` means ``z``.
    angle : float or array_like
        Angle in radians, counter-clockwise when the axis points at the viewer (right-hand rule).
        ``axis[..., :]`` and ``angle`` broadcast together: one axis and ``k`` angles give ``k``
        matrices, handy for a twist.

    Returns
    -------
    R : ndarray, shape (3, 3) or broadcast(axis.shape[:-1], angle.shape) + (3, 3)
        Rotation matrices (orthonormal, ``det R = +1``), applied to column vectors as ``x' = R x``
        and to row points as ``points @ R.T``.

    Raises
    ------
    ValueError
        If ``axis`` does not end with 3 coordinates, is zero or non-finite, or ``angle`` is
        non-finite.

    See Also
    --------
    rotation : the same rotation as a 4x4 transform, optionally about a centre ``x0``.
    tpskin.quaternion_from_axis_angle : the same rotation as a unit quaternion.

    Notes
    -----
    With ``c = cos(phi)``, ``s = sin(phi)`` and ``C = 1 - c`` (Rodrigues' formula, as on the slide):

    .. math::

        R(n, \\phi) = \\begin{pmatrix}
            c + n_x^2 C & n_x n_y C - n_z s & n_x n_z C + n_y s \\\\
            n_x n_y C + n_z s & c + n_y^2 C & n_y n_z C - n_x s \\\\
            n_x n_z C - n_y s & n_y n_z C + n_x s & c + n_z^2 C
        \\end{pmatrix}
        = c I + s [n]_\\times + C n n^T

    The slide's bottom-left entry reads ``-n_x sin(phi) + n_x n_z (1 - cos(phi))``: a typo for
    ``-n_y sin(phi)``, as the formula ``c I + s [n]x + C n n^T`` (and the antisymmetry of the
    ``sin`` part) shows. ``R(n, 0)`` is exactly the identity. Conventions: ``docs/conventions.md``.

    References
    ----------
    .. [1] O. Rodrigues, "Des lois géométriques qui régissent les déplacements d'un système solide
       dans l'espace", Journal de Mathématiques Pures et Appliquées 5, 380-440, 1840.

    Examples
    --------
    A third of a turn about the diagonal ``[1, 1, 1]`` cycles the axes x -> y -> z -> x:

    >>> import numpy as np
    >>> R = rotation_matrix([1, 1, 1], 2 * np.pi / 3)
    >>> np.allclose(R @ [1, 0, 0], [0, 1, 0]), np.allclose(R @ [0, 1, 0], [0, 0, 1])
    (True, True)
    >>> np.allclose(R.T @ R, np.eye(3)), bool(np.isclose(np.linalg.det(R), 1.0))
    (True, True)

    A quarter turn about ``z`` sends ``x`` to ``y``; several angles give a stack:

    >>> np.round(rotation_matrix([0, 0, 1], np.pi / 2) @ [1, 0, 0], 12) + 0.0
    array([0., 1., 0.])
    >>> rotation_matrix([1, 0, 0], np.linspace(0, np.pi, 5)).shape
    (5, 3, 3)
    """
    n = unit_vectors(as_stack(axis, "axis", (3,)), "axis")
    phi = as_scalars(angle, "angle")
    shape = np.broadcast_shapes(n.shape[:-1], phi.shape)
    n = np.broadcast_to(n, shape + (3,))
    phi = np.broadcast_to(phi, shape)
    nx, ny, nz = n[..., 0], n[..., 1], n[..., 2]
    c, s = np.cos(phi), np.sin(phi)
    C = 1.0 - c
    R = np.stack(
        [
            np.stack([c + nx * nx * C, nx * ny * C - nz * s, nx * nz * C + ny * s], axis=-1),
            np.stack([nx * ny * C + nz * s, c + ny * ny * C, ny * nz * C - nx * s], axis=-1),
            np.stack([nx * nz * C - ny * s, ny * nz * C + nx * s, c + nz * nz * C], axis=-1),
        ],
        axis=-2,
    )
    return R


def is_rotation(R, *, atol=1e-6):
    """Whether ``R`` is a rotation matrix: orthonormal (``R^T R = I``) with ``det R = +1``.

    Parameters
    ----------
    R : array_like, shape (3, 3) or (..., 3, 3)
    atol : float
        Tolerance on every entry of ``R^T R - I`` and on ``det R - 1``.

    Returns
    -------
    bool
        ``True`` when every matrix of the stack is a rotation. A reflection (``det = -1``) is not.

    Examples
    --------
    >>> import numpy as np
    >>> is_rotation(rotation_matrix([0, 1, 0], 0.3)), is_rotation(np.diag([1.0, 1.0, -1.0]))
    (True, False)
    """
    R = as_stack(R, "R", (3, 3))
    ortho, det = rotation_errors(R)
    return bool(np.all(ortho <= atol) and np.all(np.abs(det - 1.0) <= atol))


# --------------------------------------------------------------------------------------------------
# homogeneous 4x4 transforms
# --------------------------------------------------------------------------------------------------
def homogeneous(R, t=None):
    """Assemble the 4x4 transform ``[[R, t], [0, 0, 0, 1]]`` (``x' = R x + t``).

    Parameters
    ----------
    R : array_like, shape (3, 3) or (..., 3, 3)
        Linear part (a rotation, a scaling, ... anything 3x3).
    t : array_like, shape (3,) or (..., 3), optional
        Translation, zero by default; broadcasts with ``R``.

    Returns
    -------
    M : ndarray, shape (4, 4) or (..., 4, 4)

    Examples
    --------
    >>> import numpy as np
    >>> homogeneous(np.eye(3), [1, 2, 3])[:3, 3]
    array([1., 2., 3.])
    """
    R = as_stack(R, "R", (3, 3))
    t = np.zeros(3) if t is None else as_stack(t, "t", (3,))
    shape = np.broadcast_shapes(R.shape[:-2], t.shape[:-1])
    M = np.zeros(shape + (4, 4))
    M[..., :3, :3] = R
    M[..., :3, 3] = t
    M[..., 3, 3] = 1.0
    return M


def translation(t):
    """The 4x4 translation ``x' = x + t``.

    Parameters
    ----------
    t : array_like, shape (3,)

    Returns
    -------
    T : ndarray, shape (4, 4)

    Examples
    --------
    >>> apply_transform(translation([1, 0, 0]), [[0.0, 2.0, 0.0]])
    array([[1., 2., 0.]])
    """
    return homogeneous(np.eye(3), as_array(t, "t", (3,)))


def scaling(s, *, center=None):
    """The 4x4 scaling ``x' = diag(s1, s2, s3) x`` (the lecture's *homothéties*), optionally about a
    centre.

    Parameters
    ----------
    s : float or array_like, shape (3,)
        One factor for all axes (uniform scaling) or one factor per axis.
    center : array_like, shape (3,), optional
        Fixed point of the scaling (the origin by default): ``x' = S (x - x0) + x0``.

    Returns
    -------
    S : ndarray, shape (4, 4)

    Notes
    -----
    ``det S = s1 s2 s3``: a scaling is an isometry only when every ``|s_i| = 1``.

    Examples
    --------
    >>> import numpy as np
    >>> S = scaling([2, 3, 4])
    >>> bool(np.isclose(np.linalg.det(S[:3, :3]), 2 * 3 * 4))
    True
    >>> apply_transform(scaling(2, center=[1, 1, 1]), [[1.0, 1.0, 1.0], [2.0, 1.0, 1.0]])
    array([[1., 1., 1.],
           [3., 1., 1.]])
    """
    if np.ndim(s) == 0:
        factors = np.full(3, float(as_scalars(s, "s")))
    else:
        factors = as_array(s, "s", (3,))
    return _centred(homogeneous(np.diag(factors)), center)


def reflection(normal, point=None):
    """The 4x4 symmetry through the plane with unit normal ``n`` passing through ``point``.

    Parameters
    ----------
    normal : array_like, shape (3,)
        Normal of the mirror plane (normalised here).
    point : array_like, shape (3,), optional
        A point of the plane, the origin by default.

    Returns
    -------
    S : ndarray, shape (4, 4)
        An isometry with ``det S[:3, :3] = -1``: it preserves lengths but turns the orientation (and
        the faces' winding) inside out.

    Notes
    -----
    ``x' = x - 2 ((x - p) . n) n``, that is ``x' = (I - 2 n n^T) x + 2 (p . n) n`` (a Householder
    matrix).

    Examples
    --------
    >>> import numpy as np
    >>> S = reflection([0, 0, 1], point=[0, 0, 1])
    >>> apply_transform(S, [[1.0, 2.0, 3.0]])
    array([[ 1.,  2., -1.]])
    >>> float(np.linalg.det(S[:3, :3]))
    -1.0
    """
    n = unit_vectors(as_array(normal, "normal", (3,)), "normal")
    p = np.zeros(3) if point is None else as_array(point, "point", (3,))
    return homogeneous(np.eye(3) - 2.0 * np.outer(n, n), 2.0 * np.dot(p, n) * n)


def rotation(axis, angle, center=None):
    """The 4x4 rotation about the line through ``center`` along ``axis``: the lecture's
    ``T R T^-1``.

    Parameters
    ----------
    axis : array_like, shape (3,)
        Direction of the rotation axis (normalised here).
    angle : float or array_like
        Angle in radians (right-hand rule); an array of angles gives a stack of transforms.
    center : array_like, shape (3,), optional
        A point of the axis (the lecture's ``x0``); the origin by default.

    Returns
    -------
    M : ndarray, shape (4, 4) or angle.shape + (4, 4)

    Notes
    -----
    "Ne pas oublier de centrer la rotation": ``x' = R (x - x0) + x0``, in matrix form
    ``M = T R T^-1`` with ``T`` the translation by ``x0``, i.e. ``M = [[R, x0 - R x0], [0, 1]]``.
    ``center`` stays fixed. Conventions: ``docs/conventions.md``.

    Examples
    --------
    A half turn about the vertical line through ``(1, 0, 0)``: the centre stays, the origin goes to
    ``(2, 0, 0)``.

    >>> import numpy as np
    >>> M = rotation([0, 0, 1], np.pi, center=[1, 0, 0])
    >>> np.round(apply_transform(M, [[1.0, 0.0, 0.0], [0.0, 0.0, 0.0]]), 12) + 0.0
    array([[1., 0., 0.],
           [2., 0., 0.]])
    >>> T = translation([1, 0, 0])
    >>> np.allclose(M, T @ rotation([0, 0, 1], np.pi) @ rigid_inverse(T))
    True
    """
    return _centred(homogeneous(rotation_matrix(as_array(axis, "axis", (3,)), angle)), center)


def _centred(M, center):
    """``T(c) @ M @ T(-c)`` for a linear ``M`` (zero translation): keeps ``c`` fixed."""
    if center is None:
        return M
    c = as_array(center, "center", (3,))
    out = M.copy()
    out[..., :3, 3] = c - M[..., :3, :3] @ c
    return out


def compose(*transforms):
    """The product ``A @ B @ C ...`` of 4x4 transforms: the rightmost is applied first.

    Parameters
    ----------
    *transforms : array_like, each of shape (4, 4) or (..., 4, 4)
        Stacks broadcast like ``@``.

    Returns
    -------
    M : ndarray, shape (4, 4) or (..., 4, 4)
        The identity when called without arguments.

    Notes
    -----
    ``compose(T, R, inv(T))`` is the lecture's centred rotation ``T R T^-1``: translate the centre
    to the origin, rotate, translate back. See ``docs/conventions.md`` (composition).

    Examples
    --------
    Translate then rotate is not rotate then translate:

    >>> import numpy as np
    >>> T, R = translation([1, 0, 0]), rotation([0, 0, 1], np.pi / 2)
    >>> np.round(apply_transform(compose(R, T), [[0.0, 0.0, 0.0]]), 12) + 0.0
    array([[0., 1., 0.]])
    >>> np.round(apply_transform(compose(T, R), [[0.0, 0.0, 0.0]]), 12) + 0.0
    array([[1., 0., 0.]])
    """
    mats = []
    for i, M in enumerate(transforms):
        M = as_stack(M, f"transforms[{i}]", (4, 4))
        check_affine(M, f"transforms[{i}]")
        mats.append(M)
    if not mats:
        return np.eye(4)
    return reduce(np.matmul, mats)


def is_rigid(M, *, atol=1e-6):
    """Whether ``M`` is a rigid transform: a rotation plus a translation, last row ``[0, 0, 0, 1]``.

    Parameters
    ----------
    M : array_like, shape (4, 4) or (..., 4, 4)
    atol : float
        Tolerance, as in :func:`is_rotation`.

    Returns
    -------
    bool
        ``True`` when every transform of the stack is rigid. Reflections and scalings are not.

    Examples
    --------
    >>> is_rigid(rotation([1, 0, 0], 0.5, center=[0, 1, 2])), is_rigid(scaling(2.0))
    (True, False)
    """
    M = as_stack(M, "M", (4, 4))
    last_row_ok = np.allclose(M[..., 3, :], [0.0, 0.0, 0.0, 1.0], rtol=0.0, atol=atol)
    return bool(last_row_ok and is_rotation(M[..., :3, :3], atol=atol))


def rigid_inverse(M, *, atol=1e-6):
    """Invert a rigid transform cheaply: ``[[R, t], [0, 1]]^-1 = [[R^T, -R^T t], [0, 1]]``.

    Parameters
    ----------
    M : array_like, shape (4, 4) or (..., 4, 4)
        Rigid transforms (rotation + translation), checked with :func:`is_rigid`.
    atol : float
        Tolerance of the rigidity check.

    Returns
    -------
    M_inv : ndarray, same shape as ``M``

    Raises
    ------
    ValueError
        If ``M`` is not ``(..., 4, 4)``, its last row is not ``[0, 0, 0, 1]`` or its 3x3 part is not
        a rotation. Use ``np.linalg.inv`` for general affine maps (scalings, shears).

    Notes
    -----
    A rotation's inverse is its transpose (the lecture: "l'inversion est connue explicitement"), so
    ``x = R^T (x' - t)``. This is how the bind pose ``T(0)^-1`` of skinning is usually computed.

    Examples
    --------
    >>> import numpy as np
    >>> M = rotation([0, 1, 0], 0.7, center=[1, 2, 3])
    >>> np.allclose(rigid_inverse(M) @ M, np.eye(4))
    True
    """
    M = as_stack(M, "M", (4, 4))
    check_affine(M, "M")
    check_rotation(M[..., :3, :3], "M[..., :3, :3]" if M.ndim > 2 else "M[:3, :3]", atol=atol)
    Rt = np.swapaxes(M[..., :3, :3], -1, -2)
    t = M[..., :3, 3]
    return homogeneous(Rt, -(Rt @ t[..., None])[..., 0])


def apply_transform(M, points):
    """Apply a 4x4 affine transform to row points: ``points @ M[:3, :3].T + M[:3, 3]``.

    Parameters
    ----------
    M : array_like, shape (4, 4)
        Affine transform (last row ``[0, 0, 0, 1]``).
    points : array_like, shape (n_points, 3)

    Returns
    -------
    ndarray, shape (n_points, 3)
        New array; ``points`` is not modified.

    Notes
    -----
    For a column ``x``, ``M [x, 1]^T = [R x + t, 1]^T``; for rows, ``x'^T = x^T R^T + t^T``.
    See ``docs/conventions.md``.

    Examples
    --------
    >>> import numpy as np
    >>> apply_transform(homogeneous(2 * np.eye(3), [0, 0, 1]), [[1.0, 1.0, 1.0]])
    array([[2., 2., 3.]])
    """
    M = as_array(M, "M", (4, 4))
    check_affine(M, "M")
    pts = as_points(points, "points", count="n_points")
    return pts @ M[:3, :3].T + M[:3, 3]


# --------------------------------------------------------------------------------------------------
# the exponential map of rigid motions (the lecture's *exponential map*)
# --------------------------------------------------------------------------------------------------
def _exp_coefficients(phi):
    """``sin(phi)/phi``, ``(1 - cos phi)/phi^2``, ``(phi - sin phi)/phi^3``, by series near 0."""
    small = phi < 1e-4
    p = np.where(small, 1.0, phi)
    p2 = phi**2
    a = np.where(small, 1.0 - p2 / 6.0, np.sin(p) / p)
    b = np.where(small, 0.5 - p2 / 24.0, (1.0 - np.cos(p)) / p**2)
    c = np.where(small, 1.0 / 6.0 - p2 / 120.0, (p - np.sin(p)) / p**3)
    return a[..., None, None], b[..., None, None], c[..., None, None]


def _cross_matrix(v):
    """``[v]x``, the ``(..., 3, 3)`` matrix of ``u -> v x u``."""
    K = np.zeros(v.shape[:-1] + (3, 3))
    K[..., 0, 1], K[..., 0, 2] = -v[..., 2], v[..., 1]
    K[..., 1, 0], K[..., 1, 2] = v[..., 2], -v[..., 0]
    K[..., 2, 0], K[..., 2, 1] = -v[..., 1], v[..., 0]
    return K


def rigid_exp(xi):
    """The rigid motion ``exp(xi)`` of a twist ``xi = (phi n, rho)``: the inverse of `rigid_log`.

    Parameters
    ----------
    xi : array_like, shape (6,) or (..., 6)
        ``xi[:3]`` the rotation vector ``phi n`` (the axis ``n`` times the angle ``phi`` in
        radians), ``xi[3:]`` the vector ``rho`` of the translation part (see Notes).

    Returns
    -------
    M : ndarray, shape (4, 4) or (..., 4, 4)
        Rigid transforms ``[[R, t], [0, 0, 0, 1]]``.

    Raises
    ------
    ValueError
        If ``xi`` does not end with 6 numbers or holds NaN or infinities.

    See Also
    --------
    rigid_log : the twist of a rigid motion.

    Notes
    -----
    With ``K = [phi n]x`` (the cross-product matrix), ``M`` is the matrix exponential of the 4x4
    twist matrix ``[[K, rho], [0, 0]]``, in closed form:

    .. math::

        R = I + \\frac{\\sin\\phi}{\\phi} K + \\frac{1 - \\cos\\phi}{\\phi^2} K^2, \\qquad
        t = V \\rho, \\quad V = I + \\frac{1 - \\cos\\phi}{\\phi^2} K
            + \\frac{\\phi - \\sin\\phi}{\\phi^3} K^2

    ``R`` is Rodrigues' formula, the lecture's ``R(n, phi)``; ``V`` (the left Jacobian of SE(3)) is
    its integral along the motion. Series replace the ratios near ``phi = 0``. Conventions:
    ``docs/conventions.md``.

    Examples
    --------
    A quarter turn about the vertical line through ``(1, 0, 0)``: ``rho = -(phi n) x c`` gives it
    (``rigid_log`` of `rotation`), and the centre stays put.

    >>> import numpy as np
    >>> M = rigid_exp([0, 0, np.pi / 2, 0, -np.pi / 2, 0])
    >>> np.allclose(M, rotation([0, 0, 1], np.pi / 2, center=[1, 0, 0]))
    True
    >>> rigid_exp(np.zeros((2, 6))).shape
    (2, 4, 4)
    """
    xi = as_stack(xi, "xi", (6,))
    phi_n, rho = xi[..., :3], xi[..., 3:]
    phi = np.linalg.norm(phi_n, axis=-1)
    a, b, c = _exp_coefficients(phi)
    # K^2 = (phi n)(phi n)^T - phi^2 I, and V rho by cross products: no 3x3 products per twist
    K2 = phi_n[..., :, None] * phi_n[..., None, :] - (phi**2)[..., None, None] * np.eye(3)
    M = np.zeros(xi.shape[:-1] + (4, 4))
    M[..., :3, :3] = np.eye(3) + a * _cross_matrix(phi_n) + b * K2
    n_rho = np.cross(phi_n, rho)
    M[..., :3, 3] = rho + b[..., 0] * n_rho + c[..., 0] * np.cross(phi_n, n_rho)
    M[..., 3, 3] = 1.0
    return M


def rigid_log(transform):
    """The twist ``xi = (phi n, rho)`` of a rigid motion: ``rigid_exp(xi)`` is the motion again.

    Parameters
    ----------
    transform : array_like, shape (4, 4) or (..., 4, 4)
        Rigid transforms (rotation + translation, last row ``[0, 0, 0, 1]``).

    Returns
    -------
    xi : ndarray, shape (6,) or (..., 6)
        ``xi[:3]`` the rotation vector ``phi n``, angle ``phi`` in ``[0, pi]``; ``xi[3:]`` the
        ``rho`` with ``t = V(phi n) rho`` (`rigid_exp`, Notes), not the translation ``t`` itself.

    Raises
    ------
    ValueError
        If the shape is wrong, the last row is not ``[0, 0, 0, 1]`` or the 3x3 part is not a
        rotation.

    See Also
    --------
    rigid_exp : the inverse map.
    tpskin.exponential_map_skinning : blends the bones' twists, ``sum_i omega_i log(M_i)``.

    Notes
    -----
    The lecture's *exponential map*: the twists form a vector space (the Lie algebra se(3)) where a
    weighted sum makes sense, which rotation matrices do not (``R1 + R2 != R``). The angle and axis
    come from the rotation's unit quaternion ``[cos(phi/2), sin(phi/2) n]`` (robust at 0 and at
    180 degrees; at exactly 180 degrees ``n`` and ``-n`` are the same rotation and either may be
    returned). Then

    .. math:: \\rho = V^{-1} t, \\qquad V^{-1} = I - \\tfrac12 K
              + \\frac{1 - (\\phi/2) \\cot(\\phi/2)}{\\phi^2} K^2, \\quad K = [\\phi n]_\\times .

    For a rotation about the line through ``c`` (the lecture's ``T R T^-1``), ``t = c - R c`` and
    ``rho = -(phi n) x c``: the twist knows *where* the axis is. A pure translation has
    ``xi = (0, t)``.

    References
    ----------
    M. Alexa, "Linear combination of transformations", ACM Transactions on Graphics 21(3)
    (SIGGRAPH), 2002.

    Examples
    --------
    A half turn about z through ``(1, 0, 0)``: angle pi, and ``rho = -(pi z) x c``.

    >>> import numpy as np
    >>> xi = rigid_log(rotation([0, 0, 1], np.pi, center=[1, 0, 0]))
    >>> np.round(xi, 6) + 0.0
    array([ 0.      ,  0.      ,  3.141593,  0.      , -3.141593,  0.      ])
    >>> np.allclose(rigid_exp(xi), rotation([0, 0, 1], np.pi, center=[1, 0, 0]))
    True
    """
    M = as_stack(transform, "transform", (4, 4))
    check_affine(M, "transform")
    check_rigid(M, "transform")
    q = quaternion_from_matrix(M[..., :3, :3])  # w >= 0: the angle is at most pi
    w, u = q[..., :1], q[..., 1:]
    s = np.linalg.norm(u, axis=-1, keepdims=True)  # sin(phi / 2)
    phi = 2.0 * np.arctan2(s, w)
    # phi / sin(phi / 2) tends to 2 at phi = 0
    phi_n = np.divide(phi, s, out=np.full_like(s, 2.0), where=s > 1e-12) * u
    phi = phi[..., 0]
    small = phi < 1e-4
    p = np.where(small, 1.0, phi)
    c = np.where(small, 1.0 / 12.0 + phi**2 / 720.0, (1.0 - (p / 2) / np.tan(p / 2)) / p**2)
    K = _cross_matrix(phi_n)
    v_inverse = np.eye(3) - 0.5 * K + c[..., None, None] * (K @ K)
    rho = (v_inverse @ M[..., :3, 3, None])[..., 0]
    return np.concatenate([phi_n, rho], axis=-1)

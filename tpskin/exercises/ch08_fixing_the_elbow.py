"""Exercises of 08-fixing-the-elbow: the lecture's fixes for the collapsing elbow, one by one.

*Exponential map* (`rigid_log`, `rigid_exp`), *quaternions* (`quaternion_blend_skinning`: a rotation
again, about the wrong point), *dual quaternions* (`dual_quaternion_blend`, moved here from 07) and
*méthode 3* for the weights (`geodesic_distance`, along the skin).

`dual_quaternion_blend` checks the blend itself (flip to one hemisphere, weighted sum, divide by the
norm of the real part), one unit dual quaternion per vertex: every step is then seen by the check
(`tpskin.dual_quaternion_transform_points` normalises what it is given, so a whole-skinning exercise
passed even without the division by the norm).
"""

import numpy as np

from ..assets import arm, cube, grid
from ..exercise_spec import Case, Exercise, Mismatch, close, looks_like
from ..quaternions import (
    dual_quaternion_from_transform,
    dual_quaternion_to_transform,
    quaternion_from_matrix,
    quaternion_to_matrix,
)
from ..rotations import homogeneous, rigid_exp, rigid_log, rotation, rotation_matrix, translation
from ..skeleton import Skeleton
from ..skinning import dual_quaternion_skinning, quaternion_blend_skinning
from ..topology import unique_edges
from ..weights import geodesic_distance, inverse_distance_weights, to_dense, to_sparse
from . import _random

ELBOW = [1.0, 0.0, 0.0]


def _two_bone_arm():
    """A coarse version of the notebooks' arm, its skeleton and inverse-distance weights."""
    limb = arm(n_around=12, n_rings=17)
    skeleton = Skeleton.from_joints(
        ["upper_arm", "forearm"], [-1, 0], [[0, 0, 0], ELBOW], tips={"forearm": [2, 0, 0]}
    )
    weights = inverse_distance_weights(limb.vertices, skeleton.bone_segments(), power=4)
    return limb, weights, skeleton


def _arm_transforms(skeleton, *, bend=0.0, twist=0.0):
    forearm = rotation_matrix([0, -1, 0], bend) @ rotation_matrix([1, 0, 0], twist)
    return skeleton.skinning_transforms(np.stack([np.eye(3), forearm]))


def _screw():
    """60 degrees about (1, 1, 1) through (0, 1, 2), then 0.5 along that axis."""
    axis = np.ones(3) / np.sqrt(3.0)
    return translation(0.5 * axis) @ rotation(axis, np.radians(60), center=[0, 1, 2])


# ============================================================================ rigid_log, rigid_exp
def _log_parts(xi):
    """(phi, n, rotation vector) of a twist; n = 0 where phi = 0."""
    phi_n = np.asarray(xi[:3], dtype=float)
    phi = float(np.linalg.norm(phi_n))
    return phi, (phi_n / phi if phi > 0 else np.zeros(3)), phi_n


def _cross(v):
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def _jacobian(phi_n):
    """V(phi_n) = I + (1 - cos phi)/phi^2 K + (phi - sin phi)/phi^3 K^2, K = [phi_n]x (I at 0)."""
    phi_n = np.asarray(phi_n, dtype=float)
    phi = float(np.linalg.norm(phi_n))
    if phi < 1e-8:
        return np.eye(3)
    K = _cross(phi_n)
    return np.eye(3) + (1 - np.cos(phi)) / phi**2 * K + (phi - np.sin(phi)) / phi**3 * K @ K


def _rotation_part(got, candidate):
    """Compare only the rotation vector xi[:3] (a wrong angle spoils rho too)."""
    return close(np.asarray(got)[:3], np.asarray(candidate)[:3])


LOG_DIAGNOSES = (
    looks_like(
        lambda xi, M: np.concatenate([np.degrees(_log_parts(xi)[0]) * _log_parts(xi)[1], xi[3:]]),
        "the angle φ is in degrees: numpy's arccos and arctan2 give radians, keep them",
        same=_rotation_part,
    ),
    looks_like(
        lambda xi, M: np.concatenate([_log_parts(xi)[1], xi[3:]]),
        "xi[:3] is the unit axis n: the rotation vector is the axis times the angle, φ·n",
        same=_rotation_part,
    ),
    looks_like(
        lambda xi, M: np.concatenate([xi[:3], np.asarray(M, dtype=float)[:3, 3]]),
        "xi[3:] is the translation t itself: the twist holds ρ = V⁻¹ t (t = V ρ), solve for it",
    ),
    looks_like(
        lambda xi, M: np.concatenate(
            [xi[:3], _jacobian(xi[:3]) @ np.asarray(M, dtype=float)[:3, 3]]
        ),
        "xi[3:] is V t: the twist holds ρ = V⁻¹ t (np.linalg.solve(V, t)), not V t",
    ),
    looks_like(
        lambda xi, M: np.concatenate(
            [xi[:3], np.linalg.solve(_jacobian(xi[:3]).T, np.asarray(M, dtype=float)[:3, 3])]
        ),
        "ρ was solved with V transposed: V = I + B K + C K², K = [φn]× (its sign matters)",
    ),
)


def _no_nan(what):
    def diagnose(case, expected, got):
        arr = np.asarray(got, dtype=float)
        if arr.shape == np.shape(expected) and not np.all(np.isfinite(arr)):
            return what
        return None

    return diagnose


EXP_DIAGNOSES = (
    _no_nan(
        "NaN for a tiny rotation vector: sin φ / φ and the other ratios are 0 / 0 at φ = 0; use "
        "their series there (sin φ / φ ≈ 1 − φ²/6, (1 − cos φ)/φ² ≈ 1/2 − φ²/24, "
        "(φ − sin φ)/φ³ ≈ 1/6 − φ²/120)"
    ),
    looks_like(
        lambda M, xi: homogeneous(M[:3, :3], np.asarray(xi, dtype=float)[3:]),
        "the translation is ρ itself: t = V ρ, with V = I + (1 − cos φ)/φ² K + (φ − sin φ)/φ³ K²",
    ),
    looks_like(
        lambda M, xi: homogeneous(
            M[:3, :3], _jacobian(np.asarray(xi, dtype=float)[:3]).T @ np.asarray(xi)[3:]
        ),
        "t = Vᵀ ρ: V is transposed, V = I + B K + C K² with K = [φn]× (K's sign matters)",
    ),
    looks_like(
        lambda M, xi: rigid_exp(np.concatenate([-np.asarray(xi, dtype=float)[:3], xi[3:]])),
        "R is transposed (the motion turns the other way): K = [φn]× is [[0, −z, y], [z, 0, −x], "
        "[−y, x, 0]]",
    ),
)


def _log_cases():
    return [
        Case("a pure translation by (1, −2, 3): φ = 0", (translation([1, -2, 3]),)),
        Case("a quarter turn about z through the origin", (rotation([0, 0, 1], np.pi / 2),)),
        Case(
            "the lecture's T R T⁻¹: 120° about y through the elbow (1, 0, 0)",
            (rotation([0, 1, 0], np.radians(120), center=ELBOW),),
        ),
        Case("a screw: 60° about (1, 1, 1) through (0, 1, 2), then 0.5 along it", (_screw(),)),
        Case(
            "a tiny rotation, 1e-6 rad about x through (0, 2, 0)",
            (rotation([1, 0, 0], 1e-6, center=[0, 2, 0]),),
        ),
        Case(
            "179° about (2, −1, 2) through (0.5, 0, 1): near a half turn",
            (rotation([2, -1, 2], np.radians(179), center=[0.5, 0, 1]),),
        ),
    ]


def _twist_of(M):
    return rigid_log(M)


def _exp_cases():
    return [
        Case("ξ = 0: the identity", (np.zeros(6),)),
        Case("a pure translation, ξ = (0, 0, 0, 1, 2, 3)", ([0.0, 0, 0, 1, 2, 3],)),
        Case("a quarter turn about z, ρ = 0", ([0.0, 0, np.pi / 2, 0, 0, 0],)),
        Case(
            "the twist of 120° about y through the elbow (1, 0, 0)",
            (_twist_of(rotation([0, 1, 0], np.radians(120), center=ELBOW)),),
        ),
        Case(
            "a screw's twist: 60° about (1, 1, 1), ρ = (0.3, −0.2, 0.5)",
            (np.concatenate([np.radians(60) * np.ones(3) / np.sqrt(3), [0.3, -0.2, 0.5]]),),
        ),
        Case("a tiny rotation vector, |φn| = 1e-9", ([1e-9, 0.0, 0.0, 0.0, 1.0, 0.0],)),
    ]


def _log_unseen(rng):
    cases = []
    for k in range(3):
        axis = rng.normal(size=3)
        angle = rng.uniform(0.2, 3.0)
        M = translation(rng.normal(size=3)) @ rotation(axis, angle, center=rng.normal(size=3))
        cases.append(Case(f"a random rigid motion ({k + 1})", (M,)))
    return cases


def _exp_unseen(rng):
    cases = []
    for k in range(3):
        phi_n = rng.normal(size=3)
        phi_n *= rng.uniform(0.2, 3.0) / np.linalg.norm(phi_n)
        cases.append(
            Case(f"a random twist ({k + 1})", (np.concatenate([phi_n, rng.normal(size=3)]),))
        )
    cases.append(
        Case("a random translation (φ = 0)", (np.concatenate([np.zeros(3), rng.normal(size=3)]),))
    )
    return cases


# ========================================================================= quaternion blending
def _qbs(vertices, weights, transforms, *, align=True, translations="blend", rotations="quat"):
    """Quaternion blending and its typical slips, vertex by vertex."""
    x = np.asarray(vertices, dtype=float)
    T = np.asarray(transforms, dtype=float)
    w = to_dense(weights, len(T)) if isinstance(weights, tuple) else np.asarray(weights, float)
    q = quaternion_from_matrix(T[:, :3, :3])
    out = np.empty_like(x)
    for v in range(len(x)):
        main = int(np.argmax(w[v]))
        if rotations == "matrix":  # LBS's blend of the rotation matrices
            R = np.einsum("b,bij->ij", w[v], T[:, :3, :3])
        else:
            signs = np.where(q @ q[main] < 0, -1.0, 1.0) if align else 1.0
            R = quaternion_to_matrix(np.einsum("b,bj->j", w[v] * signs, q))
        t = {"blend": w[v] @ T[:, :3, 3], "none": np.zeros(3), "main": T[main, :3, 3]}
        out[v] = R @ x[v] + t[translations]
    return out


QBS_DIAGNOSES = (
    looks_like(
        lambda out, v, w, T: _qbs(v, w, T, align=False),
        "no sign alignment: q and −q are one rotation but they cancel in a sum; flip each bone's "
        "quaternion (−q_k) where q_k · q_main < 0, q_main the vertex's main bone's",
    ),
    looks_like(
        lambda out, v, w, T: _qbs(v, w, T, translations="none"),
        "the translations are missing: x = R(q) x₀ + Σ_k w_k t_k with t_k = M_k[:3, 3]",
    ),
    looks_like(
        lambda out, v, w, T: _qbs(v, w, T, translations="main"),
        "each vertex takes its main bone's translation: blend them, Σ_k w_k M_k[:3, 3]",
    ),
    looks_like(
        lambda out, v, w, T: _qbs(v, w, T, rotations="matrix"),
        "this is LBS: the rotation matrices were blended; blend the bones' quaternions instead",
    ),
)


def _qbs_cases():
    limb, weights, skeleton = _two_bone_arm()
    v, f = limb.vertices, limb.faces
    motion = translation([0.5, -1.0, 2.0]) @ rotation([1, 2, 3], 0.7, center=ELBOW)
    three = Skeleton.from_joints(
        ["upper_arm", "forearm", "hand"],
        [-1, 0, 1],
        [[0, 0, 0], [0.8, 0, 0], [1.6, 0, 0]],
        tips={"hand": [2, 0, 0]},
    )
    rng = np.random.default_rng(8)
    chain = three.skinning_transforms(rotation_matrix(rng.normal(size=(3, 3)), [0.4, -1.1, 0.9]))
    sparse = to_sparse(inverse_distance_weights(v, three.bone_segments(), power=2), 2)
    antipodal = np.stack([rotation([0, 0, 1], np.radians(a), center=ELBOW) for a in (170, -170)])
    quarter = rotation([0, 0, 1], np.pi / 2, center=ELBOW)
    return [
        Case("identity transforms: nothing moves", (v, weights, np.tile(np.eye(4), (2, 1, 1)))),
        Case(
            "the same rigid motion on both bones", (v, weights, np.stack([motion, motion])), faces=f
        ),
        Case(
            "half way to a quarter turn about the elbow: the elbow itself moves",
            ([ELBOW], [[0.5, 0.5]], np.stack([np.eye(4), quarter])),
        ),
        Case(
            "the arm bent by 120°, dense weights",
            (v, weights, _arm_transforms(skeleton, bend=np.radians(120))),
            faces=f,
        ),
        Case(
            "two bones turned by 170° and 190°: antipodal quaternions (q vs −q)",
            (v, weights, antipodal),
            faces=f,
        ),
        Case("three bones, sparse (bone, weight) pairs, k = 2", (v, sparse, chain), faces=f),
    ]


def _qbs_unseen(rng):
    cases = []
    for n_bones in (2, 3):
        n = int(rng.integers(4, 9))
        cases.append(
            Case(
                f"random points, dense weights on {n_bones} bones, random rigid motions",
                (
                    rng.normal(size=(n, 3)),
                    _random.weights(rng, n, n_bones),
                    _random.rigid_transforms(rng, n_bones),
                ),
            )
        )
    axis, center, a = rng.normal(size=3), rng.normal(size=3), rng.uniform(160, 175)
    n = int(rng.integers(4, 9))
    cases.append(
        Case(
            "random points, two bones about one axis, turned by ±(160° to 175°)",
            (
                rng.normal(size=(n, 3)),
                _random.weights(rng, n, 2),
                np.stack([rotation(axis, np.radians(s * a), center=center) for s in (1, -1)]),
            ),
        )
    )
    n = int(rng.integers(4, 9))
    cases.append(
        Case(
            "random points, sparse (bone, weight) pairs, k = 2 of 3 bones",
            (
                rng.normal(size=(n, 3)),
                to_sparse(_random.weights(rng, n, 3), 2),
                _random.rigid_transforms(rng, 3),
            ),
        )
    )
    return cases


# ========================================================================= dual_quaternion_blend
def _blend(weights, dq, *, flip=True, divide="real", dual_too=True, pivot_bone=None):
    """The blend of Kavan et al.: b = sum_k w_k s_k q_k, c = b / |b_r| (and its typical slips)."""
    weights = np.asarray(weights, dtype=float)
    dq = np.asarray(dq, dtype=float)
    main = np.argmax(weights, axis=1) if pivot_bone is None else np.full(len(weights), pivot_bone)
    pivot = dq[main, :4]  # the real part of each vertex's main bone
    signs = np.where(pivot @ dq[:, :4].T < 0, -1.0, 1.0) if flip else 1.0
    blended = (weights * signs) @ dq
    if divide is None:
        return blended
    norm = np.linalg.norm(blended[:, :4] if divide == "real" else blended, axis=1, keepdims=True)
    if not dual_too:
        return np.concatenate([blended[:, :4] / norm, blended[:, 4:]], axis=1)
    return blended / norm


def _reference(weights, dq):
    """One unit dual quaternion per vertex: the hemisphere flip, the weighted sum, c = b / |b_r|."""
    return _blend(weights, dq)


def _same_motions(expected, got):
    """Row by row: a unit real part, then the same rigid motion (c and -c are one motion)."""
    exp = np.asarray(expected, dtype=float)
    try:
        arr = np.asarray(got, dtype=float)
    except (TypeError, ValueError):
        raise Mismatch(
            f"result: expected an array of shape {exp.shape}, got {type(got).__name__}"
        ) from None
    if arr.shape != exp.shape:
        raise Mismatch(
            f"result: expected shape {exp.shape} (one [r | d] per vertex), got shape {arr.shape}"
        )
    if not np.all(np.isfinite(arr)):
        k = int(np.argwhere(~np.isfinite(arr))[0, 0])
        raise Mismatch(f"result: row {k} contains NaN or infinite values")
    norms = np.linalg.norm(arr[:, :4], axis=1)
    if np.any(np.abs(norms - 1.0) > 1e-7):
        k = int(np.argmax(np.abs(norms - 1.0)))
        raise Mismatch(f"result: the real part of row {k} has norm {norms[k]:.6g}, not 1")
    same = np.all(
        np.isclose(dual_quaternion_to_transform(arr), dual_quaternion_to_transform(exp), atol=1e-7),
        axis=(1, 2),
    )
    if not np.all(same):
        k = int(np.flatnonzero(~same)[0])
        raise Mismatch(
            f"result: row {k} is not the expected motion: expected ±{np.round(exp[k], 4).tolist()}, "
            f"got {np.round(arr[k], 4).tolist()} ({int(np.count_nonzero(~same))} of {len(same)} rows differ)"
        )


def _dq_case(label, weights, transforms):
    return Case(label, (weights, dual_quaternion_from_transform(np.asarray(transforms))))


def _dq_arm_case(label, *, bend=0.0, twist=0.0):
    _, weights, skeleton = _two_bone_arm()
    return _dq_case(label, weights, _arm_transforms(skeleton, bend=bend, twist=twist))


def _one_rigid_motion():
    _, weights, _ = _two_bone_arm()
    motion = translation([0.5, -1.0, 2.0]) @ rotation([1, 2, 3], 0.7, center=ELBOW)
    return _dq_case(
        "one rigid motion on both bones (the whole arm moves as one piece)",
        weights,
        np.stack([motion, motion]),
    )


def _antipodal():
    # 170 and 190 degrees about one axis are only 20 degrees apart, but the quaternions of
    # dual_quaternion_from_transform (w >= 0) lie in opposite hemispheres: blending them without
    # the flip gives nearly the identity instead of a half turn.
    transforms = np.stack(
        [
            rotation([0, 0, 1], np.radians(170), center=ELBOW),
            rotation([0, 0, 1], np.radians(-170), center=ELBOW),
        ]
    )
    weights = np.array([[0.5, 0.5], [0.3, 0.7], [0.9, 0.1], [0.2, 0.8], [0.6, 0.4]])
    return _dq_case(
        "two bones turned by 170° and 190°: antipodal quaternions (q vs -q)", weights, transforms
    )


def _three_bones_apart():
    # three rotations about different axes and centres: the blend's real part is far from unit
    # length, and its dual part must be divided by the same norm
    transforms = np.stack(
        [
            rotation([0, 0, 1], 1.2, center=[0, 0, 0]),
            translation([0.0, 1.0, 0.0]) @ rotation([1, 0, 0], -1.0, center=ELBOW),
            rotation([0, 1, 1], 2.0, center=[2, 0, 1]),
        ]
    )
    weights = np.array([[0.2, 0.5, 0.3], [0.6, 0.2, 0.2], [1 / 3, 1 / 3, 1 / 3], [0.0, 0.1, 0.9]])
    return _dq_case(
        "three bones, three rotations about different centres (|b_r| far from 1)",
        weights,
        transforms,
    )


def _main_bone_in_the_middle():
    # 0, 150 and 300 degrees about one axis: bone 1 is in the hemisphere of both others, bones 0
    # and 2 are not in each other's. Flipped against each vertex's main bone (1) the blend is
    # right; flipped against bone 0 for every vertex it is not. Bones 0 and 2 are stored with
    # their other sign, so that no flip at all is wrong too (and tells itself apart).
    transforms = np.stack([rotation([0, 1, 0], np.radians(a), center=ELBOW) for a in (0, 150, 300)])
    dq = dual_quaternion_from_transform(transforms) * [[-1.0], [1.0], [-1.0]]
    weights = np.array([[0.2, 0.6, 0.2], [0.1, 0.5, 0.4], [0.3, 0.4, 0.3], [0.0, 0.7, 0.3]])
    return Case(
        "three bones at 0°, 150° and 300° (two stored as −q), the middle one each vertex's main bone",
        (weights, dq),
    )


def _matches(got, candidate):
    try:
        _same_motions(candidate, got)
    except (Mismatch, ValueError):
        return False
    return True


DQ_DIAGNOSES = (
    looks_like(
        lambda c, w, dq: _blend(w, dq, divide=None),
        "the blend b was not normalised: ĉ = b / ‖b_r‖, divide the 8 numbers of each row by the "
        "norm of its real part b[:, :4]",
    ),
    looks_like(
        lambda c, w, dq: _blend(w, dq, divide="all"),
        "each row was divided by the norm of all 8 numbers: divide by the norm of the real part "
        "b[:, :4] only",
    ),
    looks_like(
        lambda c, w, dq: _blend(w, dq, dual_too=False),
        "only the real part was divided by ‖b_r‖: the dual part b[:, 4:] must be divided by the "
        "same number (the translation is read from both)",
    ),
    looks_like(
        lambda c, w, dq: _blend(w, dq, flip=False),
        "no hemisphere flip: q and −q are one motion but they cancel in a sum; flip bone k "
        "(s_k = −1) where r_k · r_main < 0",
        same=lambda got, cand: _matches(got, cand),
    ),
    looks_like(
        lambda c, w, dq: _blend(w, dq, pivot_bone=0),
        "the signs were taken against bone 0 for every vertex: flip against each vertex's OWN "
        "main bone, np.argmax(weights, axis=1) (hemispheres are not transitive)",
        same=lambda got, cand: _matches(got, cand),
    ),
)


def _dq_unseen(rng):
    cases = []
    for n_bones in (2, 3, 4):
        n_vertices = int(rng.integers(4, 9))
        dq = dual_quaternion_from_transform(_random.rigid_transforms(rng, n_bones))
        dq[int(rng.integers(n_bones))] *= -1.0  # the same motion, the other hemisphere
        cases.append(
            Case(
                f"random weights on {n_bones} bones, random rigid motions, one stored as -q",
                (_random.weights(rng, n_vertices, n_bones), dq),
            )
        )
    # three rotations about one random axis: bone 1 near both others, 0 and 2 in opposite
    # hemispheres; every vertex's main bone is bone 1
    axis, center = rng.normal(size=3), rng.normal(size=3)
    start, step = rng.uniform(-np.pi, np.pi), np.radians(rng.uniform(135, 165))
    transforms = np.stack([rotation(axis, start + k * step, center=center) for k in range(3)])
    n_vertices = int(rng.integers(4, 9))
    w = rng.uniform(0.05, 0.3, size=(n_vertices, 3))
    w[:, 1] += 0.6
    cases.append(
        Case(
            "three rotations about one random axis, each vertex's main bone the middle one",
            (w / w.sum(axis=1, keepdims=True), dual_quaternion_from_transform(transforms)),
        )
    )
    return cases


# ============================================================================= geodesic_distance
def _folded_strip(n_along=41, legs=1.2, gap=0.2):
    """A strip folded into a U: its two ends face each other ``gap`` apart, far apart along it."""
    radius = gap / 2
    total = 2 * legs + np.pi * radius
    strip = grid(n_along, 3, width=total, depth=0.2)
    s, z = strip.vertices[:, 0], strip.vertices[:, 1]
    theta = np.clip((s - legs) / radius, 0.0, np.pi)
    x = np.where(
        s < legs, legs - s, np.where(s > legs + np.pi * radius, s - legs - np.pi * radius, 0.0)
    )
    x = x - np.where((s >= legs) & (s <= legs + np.pi * radius), radius * np.sin(theta), 0.0)
    y = np.where(
        s < legs, radius, np.where(s > legs + np.pi * radius, -radius, radius * np.cos(theta))
    )
    return np.stack([x, y, z], axis=1), strip.faces


def _two_squares():
    square = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], dtype=float)
    vertices = np.concatenate([square, square + [3, 0, 0]])
    return vertices, np.array([[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]])


def _sources(sources):
    return np.atleast_1d(np.asarray(sources, dtype=np.int64))


def _euclidean(vertices, faces, sources):
    v = np.asarray(vertices, dtype=float)
    return np.linalg.norm(v[:, None] - v[_sources(sources)][None], axis=2).min(axis=1)


def _bfs(n, edges, sources):
    """Hop counts: the number of edges on the shortest path (every edge counted as 1)."""
    neighbours = [[] for _ in range(n)]
    for a, b in edges:
        neighbours[a].append(b)
        neighbours[b].append(a)
    hops = np.full(n, np.inf)
    hops[sources] = 0
    frontier = list(sources)
    while frontier:
        nxt = []
        for a in frontier:
            for b in neighbours[a]:
                if hops[b] == np.inf:
                    hops[b] = hops[a] + 1
                    nxt.append(b)
        frontier = nxt
    return hops


def _unreachable_not_inf(case, expected, got):
    exp, arr = np.asarray(expected, dtype=float), np.asarray(got, dtype=float)
    if arr.shape == exp.shape and np.any(np.isinf(exp) & np.isfinite(arr)):
        return (
            "a vertex no path reaches should be at distance np.inf (start every distance at np.inf)"
        )
    return None


GEODESIC_DIAGNOSES = (
    looks_like(
        lambda d, v, f, s: _euclidean(v, f, s),
        "this is the Euclidean distance, straight through the air: walk along the mesh's edges "
        "instead (Dijkstra on the edge graph)",
    ),
    looks_like(
        lambda d, v, f, s: _bfs(len(v), unique_edges(np.asarray(f), len(v)), _sources(s)),
        "these are hop counts (every edge counted as 1): weigh each edge by its length |x_a − x_b|",
    ),
    looks_like(
        lambda d, v, f, s: geodesic_distance(v, f, _sources(s)[0]),
        "this is the distance from the first source only: take every source (the nearest one "
        "wins), e.g. dijkstra(..., indices=sources, min_only=True)",
    ),
    _unreachable_not_inf,
)


def _geodesic_cases():
    g = grid(5, 5, width=2.0, depth=2.0)
    limb = arm(n_around=8, n_rings=9)
    strip, strip_faces = _folded_strip()
    squares, square_faces = _two_squares()
    c = cube(outward=True)
    return [
        Case("a 5 × 5 grid of spacing 0.5, from its corner 0 (an index)", (g.vertices, g.faces, 0)),
        Case("the lecture's cube (triangulated), from vertex 0", (c.vertices, c.faces, [0])),
        Case(
            "the grid from two opposite corners, 0 and 24: the nearer one counts",
            (g.vertices, g.faces, [0, 24]),
        ),
        Case(
            "a small arm (a tube), from a vertex of the elbow ring",
            (limb.vertices, limb.faces, [34]),
        ),
        Case(
            "a strip folded into a U, from one end: the other end is 0.2 away through the air",
            (strip, strip_faces, [0, 41, 82]),
        ),
        Case(
            "two separate squares, from a corner of the first: np.inf on the second",
            (squares, square_faces, [1]),
        ),
    ]


def _geodesic_unseen(rng):
    cases = []
    for k in range(3):
        n_x, n_y = (int(i) for i in rng.integers(4, 8, size=2))
        g = grid(n_x, n_y, width=rng.uniform(1.5, 3.0), depth=rng.uniform(1.5, 3.0))
        v = g.vertices + [0, 0, 1] * rng.normal(scale=0.1, size=(len(g.vertices), 1))
        sources = rng.choice(len(v), size=k + 1, replace=False)
        sources[0] = 0
        if k:
            sources[-1] = len(v) - 1  # the far corner: a second source that matters
        cases.append(Case(f"a bumpy {n_x} × {n_y} grid, {k + 1} source(s)", (v, g.faces, sources)))
    return cases


#: This chapter's exercises, collected by `tpskin.exercises`.
EXERCISES = (
    Exercise(
        "rigid_log",
        reference=rigid_log,
        random_cases=_log_unseen,
        cases=_log_cases,
        hints=(
            "the angle and the axis: tpskin.quaternion_from_matrix(R) gives [cos(φ/2), sin(φ/2) n] "
            "with w ≥ 0; φ = 2 arctan2(|v|, w), and φ·n = (φ / sin(φ/2)) v (→ 2 v when φ → 0).",
            "then ρ from t = V ρ: build K = [φn]× and V = I + (1 − cos φ)/φ² K + (φ − sin φ)/φ³ K², "
            "and solve, np.linalg.solve(V, t); at φ = 0, V = I.",
            "the recipe: q = quaternion_from_matrix(M[:3, :3]); v = q[1:]; s = |v|; φ = 2 arctan2(s, "
            "q[0]); phi_n = (φ / s) v if s > 0 else 0; V as above (I when φ is tiny); rho = "
            "np.linalg.solve(V, M[:3, 3]); return np.concatenate([phi_n, rho]).",
        ),
        diagnoses=LOG_DIAGNOSES,
    ),
    Exercise(
        "rigid_exp",
        reference=rigid_exp,
        random_cases=_exp_unseen,
        cases=_exp_cases,
        hints=(
            "split ξ: phi_n = xi[:3] (φ = |phi_n|), rho = xi[3:]; K = [phi_n]× = [[0, −z, y], "
            "[z, 0, −x], [−y, x, 0]].",
            "R = I + (sin φ / φ) K + ((1 − cos φ) / φ²) K² (Rodrigues), t = V ρ with V = I + "
            "((1 − cos φ) / φ²) K + ((φ − sin φ) / φ³) K²; near φ = 0 use the series 1 − φ²/6, "
            "1/2 − φ²/24, 1/6 − φ²/120.",
            "the recipe: the three coefficients a, b, c (series when φ < 1e-4); R = I + a K + b K @ "
            "K; V = I + b K + c K @ K; M = np.eye(4); M[:3, :3] = R; M[:3, 3] = V @ rho; return M.",
        ),
        diagnoses=EXP_DIAGNOSES,
    ),
    Exercise(
        "quaternion_blend_skinning",
        reference=quaternion_blend_skinning,
        random_cases=_qbs_unseen,
        cases=_qbs_cases,
        hints=(
            "one layout: for (bone_indices, bone_weights) pairs make them dense first "
            "(tpskin.to_dense(weights, n_bones)); q = tpskin.quaternion_from_matrix(transforms) "
            "gives the bones' quaternions, (n_bones, 4).",
            "per vertex: main = np.argmax(w); flip every q_k with q_k · q[main] < 0; blend Σ w_k "
            "s_k q_k; R = tpskin.quaternion_to_matrix(blend) (it normalises); t = w @ "
            "transforms[:, :3, 3].",
            "the recipe: for each vertex v, signs = np.where(q @ q[main] < 0, -1, 1); R = "
            "quaternion_to_matrix((w[v] * signs) @ q); out[v] = R @ vertices[v] + w[v] @ "
            "transforms[:, :3, 3].",
        ),
        diagnoses=QBS_DIAGNOSES,
        picture="points",
    ),
    Exercise(
        "dual_quaternion_blend",
        reference=_reference,
        random_cases=_dq_unseen,
        cases=lambda: [
            _dq_arm_case("identity transforms (the bind pose)"),
            _one_rigid_motion(),
            _dq_arm_case("the arm bent by 120° at the elbow", bend=np.radians(120)),
            _dq_arm_case("the forearm twisted by 170°", twist=np.radians(170)),
            _antipodal(),
            _three_bones_apart(),
            _main_bone_in_the_middle(),
        ],
        compare=_same_motions,
        hints=(
            "the main bone of every vertex is np.argmax(weights, axis=1); the real part of its dual "
            "quaternion, dq[main, :4], is the vertex's pivot.",
            "for each bone k: s = -1 for the vertices where dq[k, :4] · pivot < 0, else +1; add "
            "(s * weights[:, k])[:, None] * dq[k] to the blend b (shape (n_vertices, 8)).",
            "then divide every row of b by the norm of its real part, np.linalg.norm(b[:, :4], "
            "axis=1, keepdims=True): all 8 numbers, by that one norm.",
        ),
        diagnoses=DQ_DIAGNOSES,
    ),
    Exercise(
        "geodesic_distance",
        reference=geodesic_distance,
        random_cases=_geodesic_unseen,
        cases=_geodesic_cases,
        hints=(
            "the graph: tpskin.unique_edges(faces, n) gives every edge (a, b) once; its length is "
            "np.linalg.norm(vertices[a] - vertices[b]).",
            "a symmetric sparse matrix of those lengths, scipy.sparse.coo_matrix((lengths, (a, b)), "
            "shape=(n, n)), and scipy.sparse.csgraph.dijkstra(graph, directed=False, "
            "indices=sources, min_only=True).",
            "the recipe: sources = np.atleast_1d(sources); edges = unique_edges(faces, n); lengths "
            "as above; graph = coo_matrix(...); return dijkstra(graph, directed=False, "
            "indices=sources, min_only=True) (np.inf where no path reaches).",
        ),
        diagnoses=GEODESIC_DIAGNOSES,
    ),
)

#: Exercises this chapter no longer has: their name -> (the exercise now, the function a notebook
#: copied before the change gets, so that it still runs to the end).
RETIRED = {"dual_quaternion_skinning": ("dual_quaternion_blend", dual_quaternion_skinning)}

"""Exercises of 10-beyond-skinning: blend shapes, and the free-form deformation of a lattice."""

from math import comb

import numpy as np

from ..deformers import blend_shapes, ffd, ffd_lattice
from ..exercise_spec import Case, Exercise, looks_like
from ..rotations import rotation


# ------------------------------------------------------------------------------ blend shapes
def _face_like(rng, n_vertices=40, n_targets=3):
    base = rng.normal(size=(n_vertices, 3))
    return base, base + 0.3 * rng.normal(size=(n_targets, n_vertices, 3))


def _blend_cases():
    rng = np.random.default_rng(9)
    base, targets = _face_like(rng)
    return [
        Case("all weights 0: the base", (base, targets, np.zeros(3))),
        Case("one target at weight 1: that target", (base, targets, np.array([0.0, 1.0, 0.0]))),
        Case(
            "two targets at half strength (weights summing to 1)",
            (base, targets, np.array([0.5, 0.5, 0.0])),
        ),
        Case("three targets, weights summing to 1.6", (base, targets, np.array([0.8, 0.3, 0.5]))),
        Case(
            "a negative weight (the target inverted)", (base, targets, np.array([-0.5, 0.0, 0.25]))
        ),
    ]


def _blend(base, targets, weights, *, deltas=True, with_base=True, normalise=False):
    """The blend and its typical slips: targets for deltas, the base forgotten, weights normalised."""
    base, targets, weights = (np.asarray(a, dtype=float) for a in (base, targets, weights))
    if normalise and weights.sum() != 0:
        weights = weights / weights.sum()
    moved = targets - base if deltas else targets
    return (base if with_base else 0.0) + np.einsum("k,kvd->vd", weights, moved)


BLEND_DIAGNOSES = (
    looks_like(
        lambda x, b, t, w: _blend(b, t, w, deltas=False),
        "the targets were added as they are: add the deltas w_k (target_k − base), so that weight 0 "
        "leaves the base alone",
    ),
    looks_like(
        lambda x, b, t, w: _blend(b, t, w, deltas=False, with_base=False),
        "this is Σ w_k target_k, without the base: it is right only when the weights sum to 1; use "
        "base + Σ w_k (target_k − base)",
    ),
    looks_like(
        lambda x, b, t, w: _blend(b, t, w, with_base=False),
        "the base is missing: the deltas move the base, x = base + Σ w_k (target_k − base)",
    ),
    looks_like(
        lambda x, b, t, w: _blend(b, t, w, normalise=True),
        "the weights were divided by their sum: blend-shape weights are independent sliders, use "
        "them as they are",
    ),
)


# ------------------------------------------------------------------------------ FFD
LOWER, UPPER = np.array([-1.0, 0.0, 0.5]), np.array([2.0, 1.0, 1.5])


def _inside(rng, n=30):
    return LOWER + rng.random((n, 3)) * (UPPER - LOWER)


def _ffd_cases():
    rng = np.random.default_rng(4)
    points = _inside(rng)
    rest = ffd_lattice((3, 3, 3), lower=LOWER, upper=UPPER)
    lifted = ffd_lattice((2, 2, 2), lower=LOWER, upper=UPPER)
    lifted[:, :, 1] += [0.0, 0.0, 1.0]
    bumpy = ffd_lattice((4, 3, 2), lower=LOWER, upper=UPPER) + 0.3 * rng.normal(size=(4, 3, 2, 3))
    turned = ffd_lattice((3, 2, 4), lower=LOWER, upper=UPPER)
    M = rotation([1, 1, 0], 0.6, center=[0.5, 0.5, 1.0])
    turned = turned @ M[:3, :3].T + M[:3, 3]
    return [
        Case("the rest lattice (3 x 3 x 3): every point stays", (points, rest, LOWER, UPPER)),
        Case("the top face of a 2 x 2 x 2 lattice lifted by 1", (points, lifted, LOWER, UPPER)),
        Case(
            "a 4 x 3 x 2 lattice moved at random (degrees 3, 2, 1)", (points, bumpy, LOWER, UPPER)
        ),
        Case("a 3 x 2 x 4 lattice turned as a whole (a rotation)", (points, turned, LOWER, UPPER)),
    ]


def _reference_ffd(points, lattice, lower, upper):
    """tpskin's `ffd`, with the box as positional arguments (the notebook's signature)."""
    return ffd(points, lattice, lower=lower, upper=upper)


def _basis(n, s, *, binomial=True, swapped=False):
    i = np.arange(n + 1)
    c = np.array([comb(n, k) for k in i], dtype=float) if binomial else 1.0
    a, b = (n - i, i) if swapped else (i, n - i)
    return c * s[:, None] ** a * (1.0 - s[:, None]) ** b


def _ffd(points, lattice, lower, upper, *, local="box", binomial=True, swapped=False):
    """The FFD with its typical slips: no local coordinates, no binomials, exponents swapped."""
    points, lattice = np.asarray(points, dtype=float), np.asarray(lattice, dtype=float)
    lower, upper = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
    if local == "box":
        s = (points - lower) / (upper - lower)
    elif local == "upper":
        s = (points - lower) / upper
    else:
        s = points
    b = [
        _basis(n - 1, s[:, a], binomial=binomial, swapped=swapped)
        for a, n in enumerate(lattice.shape[:3])
    ]
    return np.einsum("ni,nj,nk,ijkd->nd", *b, lattice)


FFD_DIAGNOSES = (
    looks_like(
        lambda x, p, lat, lo, hi: _ffd(p, lat, lo, hi, local="none"),
        "the Bernstein polynomials were evaluated at the points themselves: first map each point "
        "into the box, s = (x − lower) / (upper − lower), each coordinate in [0, 1]",
    ),
    looks_like(
        lambda x, p, lat, lo, hi: _ffd(p, lat, lo, hi, local="upper"),
        "s = (x − lower) / upper: divide by the box's size, upper − lower",
    ),
    looks_like(
        lambda x, p, lat, lo, hi: _ffd(p, lat, lo, hi, binomial=False),
        "the binomial coefficients are missing: B_i(s) = C(n, i) s^i (1 − s)^(n − i) "
        "(math.comb(n, i)); without them the weights do not sum to 1",
    ),
    looks_like(
        lambda x, p, lat, lo, hi: _ffd(p, lat, lo, hi, swapped=True),
        "the exponents are swapped, s^(n − i) (1 − s)^i: the lattice is read backwards (point 0 "
        "must weigh most at s = 0); use s^i (1 − s)^(n − i)",
    ),
)


# ------------------------------------------------------------------------ cases not seen
def _blend_unseen(rng):
    cases = []
    for n_targets in (1, 2, 4):
        base, targets = _face_like(rng, int(rng.integers(3, 9)), n_targets)
        weights = rng.uniform(-0.5, 1.2, size=n_targets)
        cases.append(
            Case(f"{n_targets} random target(s), random weights", (base, targets, weights))
        )
    return cases


def _ffd_unseen(rng):
    cases = []
    for _ in range(3):
        lower = rng.normal(size=3)
        upper = lower + rng.uniform(0.5, 2.0, size=3)
        shape = tuple(int(n) for n in rng.integers(2, 5, size=3))
        lattice = ffd_lattice(shape, lower=lower, upper=upper) + 0.3 * rng.normal(size=(*shape, 3))
        points = lower + rng.random((int(rng.integers(3, 9)), 3)) * (upper - lower)
        label = f"a random box, a {shape[0]} x {shape[1]} x {shape[2]} lattice moved at random"
        cases.append(Case(label, (points, lattice, lower, upper)))
    return cases


#: This chapter's exercises, collected by `tpskin.exercises`.
EXERCISES = (
    Exercise(
        "blend_shapes",
        reference=blend_shapes,
        random_cases=_blend_unseen,
        cases=_blend_cases,
        hints=(
            "the delta of target k is targets[k] - base, an (n_vertices, 3) array; weight w_k "
            "scales it.",
            "start from a copy of base and, for each k, add weights[k] * (targets[k] - base); or "
            "in one line: base + np.einsum('k,kvd->vd', weights, targets - base).",
        ),
        diagnoses=BLEND_DIAGNOSES,
        picture="points",
    ),
    Exercise(
        "ffd",
        reference=_reference_ffd,
        random_cases=_ffd_unseen,
        cases=_ffd_cases,
        hints=(
            "three steps: local coordinates s = (points - lower) / (upper - lower) (shape "
            "(n_points, 3)); along each axis the Bernstein basis of degree n = lattice.shape[a] - 1; "
            "then the weighted sum of the control points.",
            "the basis along axis a, shape (n_points, n + 1): math.comb(n, i) * s[:, a, None] ** i * "
            "(1 - s[:, a, None]) ** (n - i) with i = np.arange(n + 1).",
            "with the three bases bx, by, bz: np.einsum('ni,nj,nk,ijkd->nd', bx, by, bz, lattice), "
            "the sum over i, j, k of bx[:, i] by[:, j] bz[:, k] lattice[i, j, k].",
        ),
        diagnoses=FFD_DIAGNOSES,
        picture="points",
    ),
)

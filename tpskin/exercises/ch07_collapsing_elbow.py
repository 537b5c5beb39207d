"""Exercises of 07-collapsing-elbow: the two measures of the collapsing elbow.

`enclosed_volume` (the volume inside a closed mesh, by the divergence theorem) and `ring_radius` (how
far a ring of vertices is from a joint, or from a bone's axis). Notebook 07 measures LBS with them,
and the TP (notebook 11) measures the student's own pipeline with the same functions.
"""

import numpy as np

from ..assets import arm, cube, icosphere, tetrahedron
from ..exercise_spec import Case, Exercise, close, looks_like
from ..rotations import rotation_matrix
from ..skeleton import Skeleton
from ..skinning import enclosed_volume, linear_blend_skinning, ring_radius
from ..weights import inverse_distance_weights
from . import _random


# ----------------------------------------------------------------------------- enclosed_volume
def _terms(vertices, faces):
    """a · (b × c) of every face (a, b, c): six times the signed volume of the tetrahedron (0, a, b, c)."""
    v, f = np.asarray(vertices, dtype=float), np.asarray(faces)
    return np.einsum("ij,ij->i", v[f[:, 0]], np.cross(v[f[:, 1]], v[f[:, 2]]))


def _surface_area(vertices, faces):
    v, f = np.asarray(vertices, dtype=float), np.asarray(faces)
    return 0.5 * float(
        np.linalg.norm(np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]]), axis=1).sum()
    )


def _per_face(case, expected, got):
    """The student returned the tetrahedra's volumes, one per face, not their sum."""
    vertices, faces = case.args
    terms = _terms(vertices, faces)
    if (
        np.shape(got) == terms.shape
        and not close(got, expected)
        and (close(got, terms / 6) or close(got, terms))
    ):
        return (
            "this is one number per face (each face's tetrahedron): the volume is their sum, "
            "one float"
        )
    return None


def _all_positive(volume, vertices, faces):
    """Every face's term made positive; NaN where all the terms have one sign already (then this
    slip gives ±volume, and the sign's diagnosis says more)."""
    terms = _terms(vertices, faces)
    if np.all(terms >= 0) or np.all(terms <= 0):
        return np.nan
    return float(np.abs(terms).sum() / 6)


VOLUME_DIAGNOSES = (
    _per_face,
    looks_like(
        lambda v, vertices, faces: 6 * v,
        "this is six times the volume: a · (b × c) is the volume of a parallelepiped, the "
        "tetrahedron (0, a, b, c) is a sixth of it",
    ),
    looks_like(
        lambda v, vertices, faces: 3 * v,
        "this is three times the volume: divide the sum by 6, not 2 (a triangle is half a "
        "parallelogram, a tetrahedron a sixth of a parallelepiped)",
    ),
    looks_like(
        _all_positive,
        "each face's term was made positive: keep the sign of a · (b × c); the terms of the faces "
        "that turn their back to the origin are negative, and that is what cancels the origin out",
    ),
    looks_like(
        lambda v, vertices, faces: -v,
        "the sign is reversed: a · (b × c) with a, b, c in the face's order (b · (a × c) or "
        "np.cross(c, b) turn every term round)",
    ),
    looks_like(
        lambda v, vertices, faces: float(_terms(vertices, faces)[-1] / 6),
        "only the last face counts: add every face's term to the total (volume += ...), do not "
        "replace it",
    ),
    looks_like(
        lambda v, vertices, faces: _surface_area(vertices, faces),
        "this is the surface's area (half the norms of the cross products): the volume dots each "
        "face's b × c with its corner a, and keeps the sign",
    ),
)


def _volume_cases():
    box, inward, tet = cube(outward=True), cube(), tetrahedron()
    limb = arm(n_around=12, n_rings=17)
    return [
        Case(
            "the unit cube, faces turned outward (cube(outward=True)): 1", (box.vertices, box.faces)
        ),
        Case("the lecture's tetrahedron: 1/6", (tet.vertices, tet.faces)),
        Case(
            "the same cube moved far from the origin, to (40, -30, 20): still 1",
            (box.vertices + [40.0, -30.0, 20.0], box.faces),
        ),
        Case(
            "the lecture's cube as listed, its faces turned inside: -1",
            (inward.vertices, inward.faces),
        ),
        Case(
            "the arm (a 12-sided tube of radius 0.2, length 2): a little less than π r² 2",
            (limb.vertices, limb.faces),
        ),
    ]


def _closed(rng, mesh, *, far):
    """A closed mesh bumped at random, turned, and moved ``far`` from the origin (or not)."""
    vertices = mesh.vertices * rng.uniform(0.8, 1.2, size=(len(mesh.vertices), 1))
    shift = rng.normal(size=3)
    shift *= (3.0 + rng.uniform(0.0, 5.0)) / np.linalg.norm(shift) if far else 0.3
    return vertices @ _random.rotations(rng, 1)[0].T + shift, mesh.faces


def _volume_unseen(rng):
    corners = rng.normal(size=(4, 3))
    faces = tetrahedron().faces
    if np.linalg.det(corners[1:] - corners[0]) < 0:  # make it face outward
        faces = faces[:, ::-1]
    ball, ball_faces = _closed(rng, icosphere(1), far=True)
    box, box_faces = _closed(rng, cube(outward=True), far=True)
    return [
        Case("a random tetrahedron, faces outward", (corners, faces.copy())),
        Case("a bumpy icosphere, turned and moved away from the origin", (ball, ball_faces)),
        Case("a bumpy cube turned inside out, moved away", (box, box_faces[:, ::-1].copy())),
        Case("a bumpy icosphere around the origin", _closed(rng, icosphere(0), far=False)),
    ]


# --------------------------------------------------------------------------------- ring_radius
def _offsets(vertices, ring, center):
    return np.asarray(vertices, dtype=float)[np.asarray(ring)] - np.asarray(center, dtype=float)


def _to_line(offsets, axis, *, unit=True):
    n = np.asarray(axis, dtype=float)
    if unit:
        n = n / np.linalg.norm(n)
    return offsets - np.outer(offsets @ n, n)


def _radius(vertices, ring, *, center, axis=None, how="mean", project=True, unit=True):
    """`ring_radius` and its typical slips (the largest distance, the axis ignored or unnormalised)."""
    offsets = _offsets(vertices, ring, center)
    if axis is not None and project:
        offsets = _to_line(offsets, axis, unit=unit)
    if how == "centroid":
        return float(np.linalg.norm(offsets.mean(axis=0)))
    d = np.linalg.norm(offsets, axis=1)
    return float(d.max() if how == "max" else d.mean())


def _along(vertices, ring, *, center, axis):
    """The mean distance ALONG the axis (the projection kept instead of removed); NaN without axis."""
    if axis is None:
        return np.nan
    n = np.asarray(axis, dtype=float)
    return float(np.abs(_offsets(vertices, ring, center) @ (n / np.linalg.norm(n))).mean())


RADIUS_DIAGNOSES = (
    looks_like(
        lambda r, v, ring, *, center, axis=None: _radius(
            v, ring, center=center, axis=axis, how="max"
        ),
        "this is the largest distance: ring_radius is the mean of the ring's distances",
    ),
    looks_like(
        lambda r, v, ring, *, center, axis=None: _radius(
            v, ring, center=center, axis=axis, how="centroid"
        ),
        "this is the distance of the ring's centroid (the mean offset): take each vertex's distance "
        "first, np.linalg.norm(..., axis=1), then the mean",
    ),
    looks_like(
        lambda r, v, ring, *, center, axis=None: _radius(v, ring, center=np.zeros(3), axis=axis),
        "these are distances to the origin: subtract center from the ring's vertices first",
    ),
    looks_like(
        lambda r, v, ring, *, center, axis=None: _radius(
            v, np.arange(len(v)), center=center, axis=axis
        ),
        "every vertex of the mesh was measured: take only vertices[ring]",
    ),
    looks_like(
        lambda r, v, ring, *, center, axis=None: _radius(
            v, ring, center=center, axis=axis, project=False
        ),
        "the axis was ignored: with axis given, remove from each offset its part along the "
        "axis, (offset · n) n, and measure what is left (the distance to the line)",
    ),
    looks_like(
        lambda r, v, ring, *, center, axis=None: _radius(
            v, ring, center=center, axis=axis, unit=False
        ),
        "the axis was not normalised: (offset · n) n is the part along the axis only for a unit "
        "n = axis / |axis|",
    ),
    looks_like(
        lambda r, v, ring, *, center, axis=None: _along(v, ring, center=center, axis=axis),
        "this is the distance ALONG the axis (offset · n): the distance to the line is what is "
        "left once that part is removed",
    ),
)


def _bent_arm(*, bend=0.0, twist=0.0):
    """A coarse two-bone arm posed by LBS: its vertices, the rest vertices and the elbow."""
    limb = arm(n_around=12, n_rings=17)
    skeleton = Skeleton.from_joints(
        ["upper_arm", "forearm"], [-1, 0], [[0, 0, 0], [1, 0, 0]], tips={"forearm": [2, 0, 0]}
    )
    weights = inverse_distance_weights(limb.vertices, skeleton.bone_segments(), power=4)
    forearm = rotation_matrix([0, -1, 0], bend) @ rotation_matrix([1, 0, 0], twist)
    transforms = skeleton.skinning_transforms(np.stack([np.eye(3), forearm]))
    return linear_blend_skinning(limb.vertices, weights, transforms), limb.vertices


def _ring_at(rest, x):
    """The indices of the ring of the coarse arm at ``x`` (not the caps' centres)."""
    return np.flatnonzero(np.isclose(rest[:, 0], x) & (np.linalg.norm(rest[:, 1:], axis=1) > 0.1))


def _circle(n, radius, center, axis_a, axis_b, *, along=None):
    t = 2 * np.pi * np.arange(n) / n
    points = np.asarray(center, float) + radius * (
        np.cos(t)[:, None] * np.asarray(axis_a, float)
        + np.sin(t)[:, None] * np.asarray(axis_b, float)
    )
    return points if along is None else points + np.asarray(along, float)


def _radius_cases():
    circle = _circle(8, 0.2, [1, 0, 0], [0, 1, 0], [0, 0, 1])
    bent, rest = _bent_arm(bend=np.radians(150))
    elbow_ring = _ring_at(rest, 1.0)
    in_plane = elbow_ring[np.isclose(rest[elbow_ring, 1], 0.0, atol=1e-9)]
    twisted, _ = _bent_arm(twist=np.radians(120))
    tilted_axis = np.array([1.0, 1.0, 0.0]) / np.sqrt(2)
    tilted = _circle(
        6, 0.5, [0, 0, 0], [0, 0, 1], np.cross(tilted_axis, [0, 0, 1]), along=[0.6, 0.6, 0]
    )
    return [
        Case(
            "a circle of radius 0.2 around (1, 0, 0), to its centre: 0.2",
            (circle, np.arange(8)),
            {"center": [1.0, 0.0, 0.0]},
        ),
        Case(
            "that circle slid 0.5 along x, to the x axis through (0.3, 0, 0) (axis=[1, 0, 0]): still 0.2",
            (circle + [0.5, 0.0, 0.0], np.arange(8)),
            {"center": [0.3, 0.0, 0.0], "axis": [1.0, 0.0, 0.0]},
        ),
        Case(
            "the elbow's whole ring, the arm bent 150° by LBS, to the elbow",
            (bent, elbow_ring),
            {"center": [1.0, 0.0, 0.0]},
        ),
        Case(
            "its two vertices in the plane of the bend, 150°, LBS: r cos 75°",
            (bent, in_plane),
            {"center": [1.0, 0.0, 0.0]},
        ),
        Case(
            "the forearm's ring at x = 1.5, forearm twisted 120° by LBS, to the arm's axis (x) "
            "through the elbow",
            (twisted, _ring_at(rest, 1.5)),
            {"center": [1.0, 0.0, 0.0], "axis": [1.0, 0.0, 0.0]},
        ),
        Case(
            "a circle around the tilted axis (1, 1, 0), given unnormalised as axis=[2, 2, 0]: 0.5",
            (tilted, np.arange(6)),
            {"center": [0.0, 0.0, 0.0], "axis": [2.0, 2.0, 0.0]},
        ),
    ]


def _radius_unseen(rng):
    cases = []
    for with_axis in (False, True, True):
        n = int(rng.integers(8, 15))
        vertices = rng.normal(size=(n, 3)) + 2.0 * rng.normal(size=3)
        ring = np.sort(rng.choice(n, size=int(rng.integers(3, n - 2)), replace=False))
        center = vertices[ring].mean(axis=0) + 0.3 * rng.normal(size=3)
        kwargs = {"center": center}
        if with_axis:
            kwargs["axis"] = rng.normal(size=3) * rng.uniform(0.3, 3.0)
        what = "to a random line (an axis not of unit length)" if with_axis else "to a point"
        cases.append(Case(f"{len(ring)} of {n} random points, {what}", (vertices, ring), kwargs))
    return cases


#: This chapter's exercises, collected by `tpskin.exercises`.
EXERCISES = (
    Exercise(
        "enclosed_volume",
        reference=enclosed_volume,
        random_cases=_volume_unseen,
        cases=_volume_cases,
        hints=(
            "the corners of every face at once: a, b, c = vertices[faces[:, 0]], "
            "vertices[faces[:, 1]], vertices[faces[:, 2]], each of shape (n_faces, 3).",
            "np.cross(b, c) gives b × c for every face; the dot product with a, row by row, is "
            "np.sum(a * np.cross(b, c), axis=1): one signed number per face.",
            "volume = float(np.sum(a * np.cross(b, c)) / 6), with vertices as a float array: the "
            "sum of the signed tetrahedra (0, a, b, c), no absolute value.",
        ),
        diagnoses=VOLUME_DIAGNOSES,
    ),
    Exercise(
        "ring_radius",
        reference=ring_radius,
        random_cases=_radius_unseen,
        cases=_radius_cases,
        hints=(
            "the offsets first: offsets = vertices[ring] - center, one row per vertex of the ring.",
            "with an axis, normalise it (n = axis / |axis|) and remove each offset's part along it: "
            "offsets - np.outer(offsets @ n, n), as the lecture's distance to a segment removes "
            "rho u2 (here with no clamping: the line is infinite).",
            "return float(np.linalg.norm(offsets, axis=1).mean()): each vertex's distance, then the "
            "mean; with axis=None, no projection.",
        ),
        diagnoses=RADIUS_DIAGNOSES,
    ),
)

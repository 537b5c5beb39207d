"""Regenerate the small files shipped in ``assets/`` from the generators in `tpskin.assets` and here.

Usage::

    python assets/make_assets.py             # rewrite assets/*.off and assets/*.json
    python assets/make_assets.py --check     # exit 1 if a shipped file is not what would be written
    python assets/make_assets.py --output DIR

Each file ``<name>.off`` of `tpskin.assets.SHIPPED` is ``tpskin.write_off(path, SHIPPED[name]())``:
the cube keeps the lecture's six quads, every float is written so that it reads back bit for bit.

The rigged characters of `tpskin.assets.CHARACTERS` (``character``, ``hand``) are made here, from
the recipes in `RIGGED`: ``<name>.off`` is the bind-pose mesh, an implicit surface (capsules blended
by a smooth minimum, chapter 01) triangulated by VTK's flying edges, and ``<name>.json`` its
skeleton and clips (`tpskin.assets.rig_to_json`). VTK is imported only here, never by tpskin.
``tests/test_assets.py`` runs this script into a temporary folder and checks the shipped files are
byte-identical, so they stay reproducible: after changing a generator, run this script and commit
the files it writes.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np

import tpskin
from tpskin import assets

HERE = Path(__file__).resolve().parent


# ==================================================================================== characters
#
# Chapter 01's implicit surfaces: a body is the set F(x) = 0 of a function that is negative inside.
# F is a smooth union of "round cones" (capsules whose radius changes along the bone) around the
# bones, an ellipsoid head and a rounded box for the palm; VTK's flying edges (marching cubes)
# triangulates it on a regular grid. Only this script imports VTK.


def round_cone(points, a, b, radius_a, radius_b, squash=(1.0, 1.0, 1.0)):
    """Approximate signed distance to a capsule from ``a`` to ``b`` whose radius goes from
    ``radius_a`` to ``radius_b``; ``squash`` scales its cross-section along the world axes (an
    elliptic section: ``squash = (1, 0.7, 1)`` makes it 0.7 times as thick along y)."""
    a, b, squash = (np.asarray(v, dtype=np.float64) for v in (a, b, squash))
    ab = b - a
    t = np.clip((points - a) @ ab / (ab @ ab), 0.0, 1.0)
    off = (points - a - t[:, None] * ab) / squash
    return (np.linalg.norm(off, axis=1) - (radius_a + t * (radius_b - radius_a))) * squash.min()


def ellipsoid(points, center, radii):
    """Approximate signed distance to an axis-aligned ellipsoid (exact on the surface: 0)."""
    radii = np.asarray(radii, dtype=np.float64)
    return (np.linalg.norm((points - np.asarray(center)) / radii, axis=1) - 1.0) * radii.min()


def rounded_box(points, center, half, rounding):
    """Signed distance to an axis-aligned box of half-sizes ``half`` grown by ``rounding``."""
    q = np.abs(points - np.asarray(center)) - np.asarray(half)
    outside = np.linalg.norm(np.maximum(q, 0.0), axis=1)
    return outside + np.minimum(q.max(axis=1), 0.0) - rounding


def smooth_union(d1, d2, k):
    """Polynomial smooth minimum: ``min(d1, d2)`` where they differ by more than ``k``, a fillet of
    width ``k`` where the two surfaces meet."""
    h = np.clip(0.5 + 0.5 * (d2 - d1) / k, 0.0, 1.0)
    return d2 * (1.0 - h) + d1 * h - k * h * (1.0 - h)


def polygonize(field, lower, upper, spacing, *, smoothing=15, decimals):
    """Triangulate ``field(points) = 0`` on a grid (VTK flying edges), smooth it a little (windowed
    sinc, which keeps the connectivity), round the coordinates to ``decimals`` and orient the faces
    outwards. Raises when the result is not one closed, manifold surface of genus 0 (a bridge
    between two fingers would add a handle)."""
    from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy
    from vtkmodules.vtkCommonDataModel import vtkImageData
    from vtkmodules.vtkFiltersCore import vtkFlyingEdges3D, vtkWindowedSincPolyDataFilter

    lower, upper = np.asarray(lower, dtype=np.float64), np.asarray(upper, dtype=np.float64)
    counts = np.ceil((upper - lower) / spacing).astype(int) + 1
    axes = [lower[k] + spacing * np.arange(counts[k]) for k in range(3)]
    z, y, x = np.meshgrid(axes[2], axes[1], axes[0], indexing="ij")  # VTK: x varies fastest
    values = field(np.stack([x.ravel(), y.ravel(), z.ravel()], axis=1))
    image = vtkImageData()
    image.SetDimensions(*(int(c) for c in counts))
    image.SetOrigin(*lower)
    image.SetSpacing(spacing, spacing, spacing)
    image.GetPointData().SetScalars(numpy_to_vtk(np.ascontiguousarray(values), deep=True))
    surface = vtkFlyingEdges3D()
    surface.SetInputData(image)
    surface.SetValue(0, 0.0)
    surface.ComputeNormalsOff()
    surface.ComputeGradientsOff()
    surface.ComputeScalarsOff()
    smooth = vtkWindowedSincPolyDataFilter()
    smooth.SetInputConnection(surface.GetOutputPort())
    smooth.SetNumberOfIterations(smoothing)
    smooth.SetPassBand(0.1)
    smooth.NormalizeCoordinatesOn()
    smooth.BoundarySmoothingOff()
    smooth.FeatureEdgeSmoothingOff()
    smooth.Update()
    poly = smooth.GetOutput()
    vertices = np.round(vtk_to_numpy(poly.GetPoints().GetData()).astype(np.float64), decimals)
    faces = vtk_to_numpy(poly.GetPolys().GetConnectivityArray()).astype(np.int64).reshape(-1, 3)
    if tpskin.enclosed_volume(vertices, faces) < 0:
        faces = faces[:, ::-1].copy()
    mesh = tpskin.Mesh(vertices + 0.0, faces)  # + 0.0: no "-0.0" in the file
    report = tpskin.check_manifold(mesh.faces, mesh.n_vertices)
    if not (report and report.is_closed) or len(report.isolated_vertices):
        raise RuntimeError(f"the polygonized surface is not closed and manifold: {report}")
    genus = (2 - tpskin.euler_characteristic(mesh.faces, mesh.n_vertices)) // 2
    if genus != 0:  # e.g. two fingers touching: a handle
        raise RuntimeError(f"the polygonized surface has genus {genus}, not 0 (a sphere)")
    n_parts = _components(mesh)
    if n_parts != 1:
        raise RuntimeError(f"the polygonized surface has {n_parts} connected components, not 1")
    if tpskin.face_areas(mesh.vertices, mesh.faces).min() <= 0:
        raise RuntimeError("the polygonized surface has a degenerate triangle")
    return mesh


def _components(mesh):
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    edges = np.concatenate([mesh.faces[:, [0, 1]], mesh.faces[:, [1, 2]]])
    graph = coo_matrix((np.ones(len(edges)), edges.T), shape=(mesh.n_vertices,) * 2)
    return connected_components(graph, directed=False)[0]


# ------------------------------------------------------------------------------ shared helpers


def _turn(skeleton, bone, *turns):
    """The local rotation (a quaternion) of ``bone`` that turns it, seen in the bind pose's world
    axes, by ``turns = (axis, degrees), ...`` applied in order: ``R_local = B^T R_world B`` with
    ``B`` the bone's bind rotation (the world axis expressed in the bone's frame)."""
    frame = skeleton.bind_frames[skeleton.index(bone), :3, :3]
    world = np.eye(3)
    for axis, degrees in turns:
        world = tpskin.rotation_matrix(axis, np.radians(degrees)) @ world
    return tpskin.quaternion_from_matrix(frame.T @ world @ frame)


def _unit_fixed_point(quats):
    """Quaternions that `tpskin.quaternion_normalize` leaves bit for bit unchanged, so that the
    rig file reads back exactly (rounded to 12 decimals first, to keep the file short)."""
    q = np.round(quats, 12) + 0.0
    for _ in range(8):
        again = tpskin.quaternion_normalize(q)
        if np.array_equal(again, q):
            return q
        q = again
    raise RuntimeError("quaternion normalisation did not settle")


def _clip(skeleton, name, duration, times, poses, *, loop=False, translation=None):
    """A `tpskin.Clip` from ``poses[k] = {bone: ((axis, degrees), ...)}`` at ``times[k]``."""
    bones = sorted({b for pose in poses for b in pose}, key=skeleton.index)
    rotations = {}
    for bone in bones:
        quats = np.array([_turn(skeleton, bone, *pose.get(bone, ())) for pose in poses])
        for k in range(1, len(quats)):  # the short way between keys: flip to the same hemisphere
            if quats[k] @ quats[k - 1] < 0:
                quats[k] = -quats[k]
        rotations[bone] = (times, _unit_fixed_point(quats))
    if loop:  # close the cycle exactly
        for _, quats in rotations.values():
            quats[-1] = quats[0]
    move = None
    if translation is not None:
        move = (times, np.round(np.asarray(translation, dtype=np.float64), 6) + 0.0)
    return tpskin.Clip(name, duration, rotations, move, loop=loop)


X, Y, Z = (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)

# ------------------------------------------------------------------------------------ the humanoid
#
# Metres, z up, facing -y (its left hand at +x), in the T pose. (name, parent, joint, tail).


def _body_bones():
    bones = [
        ("pelvis", None, (0.0, 0.0, 0.93), (0.0, 0.0, 1.06)),
        ("spine", "pelvis", (0.0, 0.0, 1.06), (0.0, 0.0, 1.22)),
        ("chest", "spine", (0.0, 0.0, 1.22), (0.0, 0.0, 1.41)),
        ("neck", "chest", (0.0, 0.0, 1.41), (0.0, 0.0, 1.52)),
        ("head", "neck", (0.0, 0.0, 1.52), (0.0, -0.01, 1.68)),
    ]
    sides = (("l", 1.0), ("r", -1.0))  # the character's left is +x
    for side, s in sides:
        bones += [
            (f"clavicle_{side}", "chest", (s * 0.03, 0, 1.39), (s * 0.17, 0, 1.40)),
            (f"upper_arm_{side}", f"clavicle_{side}", (s * 0.17, 0, 1.40), (s * 0.45, 0, 1.40)),
            (f"forearm_{side}", f"upper_arm_{side}", (s * 0.45, 0, 1.40), (s * 0.70, 0, 1.40)),
            (f"hand_{side}", f"forearm_{side}", (s * 0.70, 0, 1.40), (s * 0.84, 0, 1.40)),
        ]
    for side, s in sides:
        bones += [
            (f"thigh_{side}", "pelvis", (s * 0.095, 0, 0.90), (s * 0.095, 0, 0.50)),
            (f"shin_{side}", f"thigh_{side}", (s * 0.095, 0, 0.50), (s * 0.095, 0, 0.09)),
            (f"foot_{side}", f"shin_{side}", (s * 0.095, 0, 0.09), (s * 0.095, -0.13, 0.04)),
        ]
    return bones


BODY_BONES = _body_bones()


def _skeleton(bones):
    names = [b[0] for b in bones]
    parents = [-1 if p is None else names.index(p) for _, p, _, _ in bones]
    return tpskin.Skeleton.from_joints(
        names, parents, [b[2] for b in bones], tips={b[0]: b[3] for b in bones}
    )


def body_field(points):
    """The humanoid's implicit function: negative inside, 0 on the skin (metres)."""
    torso = round_cone(points, (0, 0, 0.95), (0, 0, 1.15), 0.14, 0.13, (1, 0.72, 1))
    torso = smooth_union(
        torso, round_cone(points, (0, 0, 1.15), (0, 0, 1.33), 0.13, 0.16, (1, 0.68, 1)), 0.04
    )
    torso = smooth_union(
        torso,
        round_cone(points, (-0.08, 0, 0.92), (0.08, 0, 0.92), 0.1, 0.1, (1, 0.9, 1)),
        0.04,
    )
    torso = smooth_union(
        torso,
        round_cone(points, (-0.15, 0, 1.385), (0.15, 0, 1.385), 0.055, 0.055, (1, 0.9, 1)),
        0.05,
    )
    torso = smooth_union(torso, round_cone(points, (0, 0, 1.38), (0, 0, 1.55), 0.05, 0.045), 0.03)
    torso = smooth_union(torso, ellipsoid(points, (0, -0.01, 1.625), (0.085, 0.1, 0.115)), 0.03)
    body = torso
    for s in (1.0, -1.0):
        arm = round_cone(points, (s * 0.16, 0, 1.40), (s * 0.45, 0, 1.40), 0.056, 0.044)
        arm = smooth_union(
            arm, round_cone(points, (s * 0.45, 0, 1.40), (s * 0.70, 0, 1.40), 0.043, 0.032), 0.02
        )
        arm = smooth_union(
            arm,
            round_cone(points, (s * 0.72, 0, 1.40), (s * 0.83, 0, 1.40), 0.036, 0.03, (1, 1, 0.55)),
            0.025,
        )
        leg = round_cone(points, (s * 0.095, 0, 0.88), (s * 0.095, 0, 0.50), 0.088, 0.058)
        leg = smooth_union(
            leg, round_cone(points, (s * 0.095, 0, 0.50), (s * 0.095, 0, 0.09), 0.056, 0.038), 0.02
        )
        leg = smooth_union(
            leg,
            round_cone(
                points,
                (s * 0.095, 0.025, 0.055),
                (s * 0.095, -0.15, 0.035),
                0.042,
                0.033,
                (1, 1, 0.7),
            ),
            0.03,
        )
        # each limb blends into the torso, limbs never into each other (hard min)
        body = np.minimum(body, smooth_union(torso, arm, 0.04))
        body = np.minimum(body, smooth_union(torso, leg, 0.03))
    return body


def body_clips(skeleton):
    """``walk`` (a looping cycle), ``wave``, ``elbow_bend`` and ``twist`` (clamped)."""
    clips = []
    # walk: 1.2 s, 16 keys; the arms come down to the sides and swing against the legs
    duration = 1.2
    times = np.linspace(0.0, duration, 17)
    poses, bob = [], []
    for phase in 2 * np.pi * times / duration:
        s, c = np.sin(phase), np.cos(phase)
        pose = {
            "pelvis": ((Z, 5 * s),),
            "chest": ((Z, -9 * s),),
            "thigh_l": ((X, -25 * s),),
            "thigh_r": ((X, 25 * s),),
            "shin_l": ((X, 8 + 32 * max(0.0, c) ** 2),),
            "shin_r": ((X, 8 + 32 * max(0.0, -c) ** 2),),
            "foot_l": ((X, -8 * s),),
            "foot_r": ((X, 8 * s),),
            "upper_arm_l": ((Y, 72), (X, 18 * s)),
            "upper_arm_r": ((Y, -72), (X, -18 * s)),
            "forearm_l": ((Z, -15 - 8 * s),),
            "forearm_r": ((Z, 15 - 8 * s),),
        }
        poses.append(pose)
        bob.append((0.0, 0.0, -0.015 + 0.015 * np.cos(2 * phase)))
    clips.append(_clip(skeleton, "walk", duration, times, poses, loop=True, translation=bob))

    # wave: the right arm goes up, the forearm swings three times, the arm comes back down
    times = np.array([0.0, 0.6, 0.9, 1.2, 1.5, 1.8, 2.1, 2.4, 3.0])
    swing = [0, 0, 20, -20, 20, -20, 20, 0, 0]
    up = [0, 1, 1, 1, 1, 1, 1, 1, 0]
    poses = [
        {
            "upper_arm_r": ((Y, 25 * u),),
            "forearm_r": ((Y, (80 + w) * u),),
            "hand_r": ((Y, 0.8 * w * u),),
            "upper_arm_l": ((Y, 70 * u),),
            "head": ((Z, -12 * u), (X, -6 * u)),
        }
        for w, u in zip(swing, up, strict=True)
    ]
    clips.append(_clip(skeleton, "wave", 3.0, times, poses))

    # elbow_bend: the right elbow bends forwards to 150 degrees in 1.5 s and holds
    times = np.array([0.0, 0.5, 1.0, 1.5])
    poses = [{"forearm_r": ((Z, a),)} for a in (0.0, 50.0, 100.0, 150.0)]
    clips.append(_clip(skeleton, "elbow_bend", 2.0, times, poses))

    # twist: the right hand turns about the forearm's axis by 170 degrees (the candy wrapper)
    times = np.array([0.0, 0.5, 1.0])
    poses = [{"hand_r": ((X, a),)} for a in (0.0, 85.0, 170.0)]
    clips.append(_clip(skeleton, "twist", 1.5, times, poses))
    return clips


# ------------------------------------------------------------------------------------------ hand
#
# A right hand, palm down: wrist at the origin, fingers along +x, palm facing -z, thumb at +y.

FINGERS = {  # knuckle (x, y) and the lengths of the three phalanges
    "index": ((0.086, 0.0315), (0.042, 0.025, 0.017)),
    "middle": ((0.090, 0.0105), (0.046, 0.028, 0.018)),
    "ring": ((0.087, -0.0105), (0.043, 0.026, 0.017)),
    "little": ((0.080, -0.0315), (0.034, 0.020, 0.015)),
}
FINGER_RADIUS = 0.0078
THUMB = [
    (0.012, 0.022, -0.006),
    (0.036, 0.052, -0.008),
    (0.054, 0.070, -0.008),
    (0.069, 0.083, -0.007),
]


def _hand_bones():
    bones = [("wrist", None, (-0.03, 0.0, 0.0), (0.0, 0.0, 0.0))]
    for finger, ((kx, ky), lengths) in FINGERS.items():
        joints = [(0.005, 0.6 * ky, 0.0), (kx, ky, 0.0)]
        x = kx
        for length in lengths:
            x += length
            joints.append((x, ky, 0.0))
        joints[-1] = (x - 0.7 * FINGER_RADIUS, ky, 0.0)  # the tip inside the rounded end
        parts = ("metacarpal", "proximal", "middle", "distal")
        for k, part in enumerate(parts):
            parent = "wrist" if k == 0 else f"{finger}_{parts[k - 1]}"
            bones.append((f"{finger}_{part}", parent, joints[k], joints[k + 1]))
    parts = ("metacarpal", "proximal", "distal")
    for k, part in enumerate(parts):
        parent = "wrist" if k == 0 else f"thumb_{parts[k - 1]}"
        bones.append((f"thumb_{part}", parent, THUMB[k], THUMB[k + 1]))
    return bones


HAND_BONES = _hand_bones()


def hand_field(points):
    """The hand's implicit function (metres)."""
    palm = rounded_box(points, (0.044, 0.0, -0.001), (0.036, 0.034, 0.004), 0.010)
    palm = smooth_union(
        palm, round_cone(points, (-0.045, 0, 0), (0.0, 0, 0), 0.022, 0.024, (1, 1, 0.62)), 0.012
    )
    hand = palm
    for (kx, ky), lengths in FINGERS.values():
        tip = kx + sum(lengths) - FINGER_RADIUS
        finger = round_cone(
            points,
            (kx - 0.012, ky, 0.0),
            (tip, ky, 0.0),
            FINGER_RADIUS * 1.06,
            FINGER_RADIUS * 0.92,
        )
        hand = np.minimum(hand, smooth_union(palm, finger, 0.006))  # fingers never blend together
    a, b, c, d = THUMB
    thumb = round_cone(points, a, b, 0.012, 0.0095)
    thumb = smooth_union(thumb, round_cone(points, b, c, 0.0095, 0.0088), 0.004)
    thumb = smooth_union(
        thumb, round_cone(points, c, np.asarray(d) + (0.004, 0.003, 0), 0.0088, 0.008), 0.004
    )
    return np.minimum(hand, smooth_union(palm, thumb, 0.008))


def hand_clips(skeleton):
    """``fist`` (every finger closes) and ``curl_middle`` (only the middle finger), clamped."""
    curl = {"proximal": 80.0, "middle": 95.0, "distal": 60.0}

    def closed(fingers, amount):
        pose = {}
        for finger in (f for f in fingers if f != "thumb"):
            for part, degrees in curl.items():
                pose[f"{finger}_{part}"] = ((Y, amount * degrees),)
        if "thumb" in fingers:
            pose["thumb_metacarpal"] = ((X, -25 * amount), (Z, -20 * amount))
            pose["thumb_proximal"] = ((Y, 35 * amount),)
            pose["thumb_distal"] = ((Y, 45 * amount),)
        return pose

    everyone = (*FINGERS, "thumb")
    times = np.array([0.0, 0.4, 0.8, 1.2])
    fist = [closed(everyone, a) for a in (0.0, 1 / 3, 2 / 3, 1.0)]
    middle = [closed(("middle",), a) for a in (0.0, 1 / 3, 2 / 3, 1.0)]
    return [
        _clip(skeleton, "fist", 1.5, times, fist),
        _clip(skeleton, "curl_middle", 1.5, times, middle),
    ]


#: name -> (implicit function, grid lower corner, upper corner, spacing, rounding decimals,
#: bones, clips, description)
RIGGED = {
    "character": (
        body_field,
        (-0.92, -0.23, -0.02),
        (0.92, 0.17, 1.78),
        0.019,
        4,
        BODY_BONES,
        body_clips,
        "A humanoid in the T pose (metres, z up, facing -y): a smooth union of capsules around "
        "the bones and an ellipsoid head, polygonized by marching cubes.",
    ),
    "hand": (
        hand_field,
        (-0.075, -0.06, -0.035),
        (0.2, 0.12, 0.035),
        0.0034,
        5,
        HAND_BONES,
        hand_clips,
        "A right hand, palm down (metres, fingers along +x, palm facing -z, thumb at +y), its "
        "fingers close together: Euclidean weights leak from one finger to the next.",
    ),
}


#: How `tpskin.assets` computes the characters' weights when it loads them (stored in the rig).
#: ``heat=4``: sharper than Baran and Popovic's 1, so that the arms' heat does not reach the waist
#: (their visibility test, which tpskin leaves out, would do that job).
WEIGHTS = {"method": "bone_heat_weights", "max_influences": 4, "heat": 4.0}


def make_character(name):
    """The bind-pose mesh, the skeleton and the clips of a rigged asset, from its recipe."""
    field, lower, upper, spacing, decimals, bones, clips, description = RIGGED[name]
    mesh = polygonize(field, lower, upper, spacing, decimals=decimals)
    skeleton = _skeleton(bones)
    return mesh, skeleton, clips(skeleton), description


# ------------------------------------------------------------------------------------- writing


def write_all(folder):
    """Write every shipped mesh and character into ``folder``; return the paths written."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for name, make in assets.SHIPPED.items():
        path = folder / f"{name}.off"
        tpskin.write_off(path, make())
        written.append(path)
    for name in assets.CHARACTERS:
        mesh, skeleton, clips, description = make_character(name)
        path = folder / f"{name}.off"
        tpskin.write_off(path, mesh)
        rig = folder / f"{name}.json"
        rig.write_text(
            assets.rig_to_json(
                skeleton, clips, name=name, description=description, weights=WEIGHTS
            ),
            encoding="utf-8",
        )
        written += [path, rig]
    return written


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--output", type=Path, default=HERE, help="folder to write into (default: assets/)"
    )
    parser.add_argument(
        "--check", action="store_true", help="only compare with the files in --output"
    )
    args = parser.parse_args(argv)
    if not args.check:
        for path in write_all(args.output):
            print(f"wrote {path} ({path.stat().st_size} bytes)")
        return 0
    with tempfile.TemporaryDirectory() as scratch:
        written = write_all(scratch)
        stale = [
            path.name
            for path in written
            if not (args.output / path.name).is_file()
            or (args.output / path.name).read_bytes() != path.read_bytes()
        ]
    if stale:
        print(
            f"out of date in {args.output}: {', '.join(stale)} (run python assets/make_assets.py)"
        )
        return 1
    print(f"{len(written)} shipped files up to date in {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Meshes for the lab: the lecture's examples, procedural shapes, and the small OFF files shipped
with them.

Generators return a `tpskin.Mesh` with counter-clockwise faces seen from outside (see
docs/conventions.md), except `cube`, which keeps the lecture's listing exactly (its faces turn the
other way, see there):

* `tetrahedron`, `cube` -- the lecture's two examples;
* `icosphere`, `uv_sphere`, `torus`, `grid` -- shapes with known normals and topology;
* `cylinder` -- a capped cylinder cut into very uneven triangles, where the vertex-normal
  weightings differ;
* `arm` -- a capped tube along +x for two-bone skinning;
* `character`, `hand` -- rigged, animated `tpskin.Character` objects read from ``assets/character.*`` and
  ``assets/hand.*`` (`tpskin.rig` reads and writes their skeleton and clips: `rig_to_json` /
  `rig_from_json`, named here too).

Shipped files: `path` gives the path of ``assets/<name>.off`` for a name in `SHIPPED` (``"cube"``,
``"tetrahedron"``, ``"cylinder"``) and `load` reads it. `ASSETS_DIR` is the installed package's copy
(``tpskin/_workbook/assets``, package data of the wheel and the sdist) or, in a checkout of the
repository, the ``assets/`` folder next to the package. When a file is missing there, `path` writes
the same mesh, generated here, into the user's cache (``~/.cache/tpskin/assets``, see `path`) and
returns that path instead; `tpskin doctor` says which folder is in use. ``assets/make_assets.py``
regenerates the shipped files from these generators, and the tests check that they match.
"""

from __future__ import annotations

import functools
import os
from pathlib import Path

import numpy as np

from ._kit import folder, user_folder
from .character import Character
from .mesh import Mesh
from .off import read_off, write_off
from .rig import RIG_FORMAT as RIG_FORMAT
from .rig import rig_from_json, rig_to_json
from .topology import unique_edges
from .weights import bone_heat_weights, geodesic_weights, to_sparse

__all__ = [
    "LECTURE_CUBE_OFF",
    "LECTURE_TRUNCATED_OFF",
    "tetrahedron",
    "cube",
    "icosphere",
    "uv_sphere",
    "torus",
    "grid",
    "cylinder",
    "arm",
    "SHIPPED",
    "ASSETS_DIR",
    "path",
    "load",
    "CHARACTERS",
    "character",
    "hand",
    "character_weights",
    "rig_to_json",
    "rig_from_json",
]

#: The folder holding the shipped files: the installed package's data, or the checkout's ``assets/``.
ASSETS_DIR = folder("assets")


def _count(value, name, minimum):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def _positive(value, name):
    value = float(value)
    if not np.isfinite(value) or value <= 0:
        raise ValueError(f"{name} must be a positive number, got {value!r}")
    return value


def _fan(polygons):
    """Fan triangulation ``(p0, p1, p2), (p0, p2, p3), ...`` of every polygon, (n_faces, 3)."""
    return np.array(
        [[p[0], p[k], p[k + 1]] for p in polygons for k in range(1, len(p) - 1)], dtype=np.int64
    )


def _quads_to_triangles(a, b, c, d):
    """Split the quads ``(a, b, c, d)`` (arrays of indices) along their diagonal ``a - c``."""
    return np.concatenate([np.stack([a, b, c], axis=-1), np.stack([a, c, d], axis=-1)]).reshape(
        -1, 3
    )


# ------------------------------------------------------------------------------------ the lecture's


def tetrahedron():
    """The lecture's tetrahedron (*représenter un tétraèdre*): 4 vertices, 4 faces.

    Coordinates ``(0,0,0), (1,0,0), (0,1,0), (0,0,1)``, connectivity
    ``(0,1,3), (0,3,2), (0,2,1), (1,2,3)``, counter-clockwise seen from outside.

    Returns
    -------
    Mesh

    Examples
    --------
    >>> tet = tetrahedron()
    >>> tet.faces.tolist()
    [[0, 1, 3], [0, 3, 2], [0, 2, 1], [1, 2, 3]]
    >>> from tpskin.normals import face_normals
    >>> face_normals(tet.vertices, tet.faces)[2].tolist()  # the face in z = 0 looks down, out
    [0.0, 0.0, -1.0]
    """
    vertices = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]
    return Mesh(vertices, [[0, 1, 3], [0, 3, 2], [0, 2, 1], [1, 2, 3]])


#: The lecture's OFF example: 8 vertices of the unit cube, 6 quads.
_CUBE_VERTICES = [
    [0, 0, 0],
    [1, 0, 0],
    [0, 1, 0],
    [0, 0, 1],
    [1, 1, 0],
    [1, 0, 1],
    [0, 1, 1],
    [1, 1, 1],
]
#: The lecture's OFF listing of the cube, exactly as on the slide (integers, six quads, inward).
LECTURE_CUBE_OFF = """OFF
8 6 12
0 0 0
1 0 0
0 1 0
0 0 1
1 1 0
1 0 1
0 1 1
1 1 1
4 0 1 4 2
4 1 5 7 4
4 3 6 7 5
4 2 6 3 0
4 2 4 7 6
4 0 3 5 1
"""

#: The lecture's second OFF listing (the slide "But"), exactly as on the slide: its header announces
#: 40 vertices, 95 faces and 75 edges, but the slide shows only the first 15 vertex lines and 17
#: face lines (it fits on a slide). A reader that checks the counts refuses it (`tpskin.read_off`).
LECTURE_TRUNCATED_OFF = """OFF
40 95 75
-0.175114 -0.047799 -0.046492
-0.199566 0.730914 -0.064795
-0.010689 0.674496 0.008900
-0.015558 0.153071 0.107408
-0.070148 0.767094 -0.116107
-0.053836 -0.782815 0.109714
-0.162416 -0.785481 0.088014
-0.112365 -0.782492 0.135482
-0.240928 0.031451 0.031966
-0.259289 0.208557 0.035420
0.296891 -0.707385 0.143375
-0.190129 -0.069002 0.109358
-0.010148 0.024179 -0.067283
-0.112968 -0.089127 0.092391
-0.185828 0.377372 -0.111155
3 20 4 1
3 34 11 13
3 12 30 0
3 30 13 17
3 23 22 21
3 29 38 17
3 32 0 13
3 14 0 37
3 24 4 21
3 14 32 1
3 24 2 22
3 3 12 25
3 4 24 15
3 21 15 26
3 35 34 13
3 19 32 13
3 19 13 27
"""

_CUBE_QUADS = [[0, 1, 4, 2], [1, 5, 7, 4], [3, 6, 7, 5], [2, 6, 3, 0], [2, 4, 7, 6], [0, 3, 5, 1]]


def cube(*, outward=False):
    """The lecture's cube (*format off*): the unit cube, 8 vertices, 6 quads, as in its OFF listing.

    Parameters
    ----------
    outward : bool, keyword-only
        ``False`` (default): the quads exactly as in the lecture, which turn **clockwise** seen from
        outside, so their normals point *into* the cube. ``True``: each quad reversed
        (``[0, 1, 4, 2]`` becomes ``[0, 2, 4, 1]``), counter-clockwise from outside like every
        other tpskin mesh.

    Returns
    -------
    Mesh
        ``polygons`` holds the six quads, ``faces`` their fan triangulation (12 triangles, quad
        ``k`` giving faces ``2k`` and ``2k + 1``).

    Notes
    -----
    The lecture lists ``4 0 1 4 2 / 4 1 5 7 4 / 4 3 6 7 5 / 4 2 6 3 0 / 4 2 4 7 6 / 4 0 3 5 1``; the
    first quad lies in ``z = 0`` and ``(v1 - v0) x (v4 - v0) = +z`` points up, into the cube. All
    six are consistently oriented, just inside out: a good exercise for `tpskin.check_manifold` and
    normals.

    Examples
    --------
    >>> from tpskin.normals import face_normals
    >>> face_normals(cube().vertices, cube().faces)[0].tolist()  # the bottom face, z = 0
    [0.0, 0.0, 1.0]
    >>> face_normals(cube(outward=True).vertices, cube(outward=True).faces)[0].tolist()
    [0.0, 0.0, -1.0]
    """
    quads = [q[:1] + q[:0:-1] if outward else list(q) for q in _CUBE_QUADS]
    polygons = [np.array(q, dtype=np.int64) for q in quads]
    return Mesh(_CUBE_VERTICES, _fan(quads), polygons=polygons)


# --------------------------------------------------------------------------------------- procedural


def _icosahedron():
    t = (1.0 + 5.0**0.5) / 2.0
    v = np.array(
        [[-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0], [0, -1, t], [0, 1, t],
         [0, -1, -t], [0, 1, -t], [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1]],
        dtype=np.float64,
    )  # fmt: skip
    f = np.array(
        [[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9], [5, 11, 4],
         [11, 10, 2], [10, 7, 6], [7, 1, 8], [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8],
         [3, 8, 9], [4, 9, 5], [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1]],
        dtype=np.int64,
    )  # fmt: skip
    return v / np.linalg.norm(v, axis=1, keepdims=True), f


def icosphere(subdivisions=2, *, radius=1.0):
    """A sphere from an icosahedron whose triangles are split in four ``subdivisions`` times.

    Parameters
    ----------
    subdivisions : int
        0 gives the icosahedron (12 vertices, 20 faces); each step multiplies the faces by 4.
    radius : float, keyword-only

    Returns
    -------
    Mesh
        ``10 * 4**s + 2`` vertices on the sphere, ``20 * 4**s`` nearly equal triangles, centred at
        the origin.

    Notes
    -----
    Each face ``(a, b, c)`` becomes ``(a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca)``, where
    ``ab`` is the midpoint of edge ``a-b`` pushed back onto the sphere; shared edges share their
    midpoint.

    Examples
    --------
    >>> ico = icosphere(2)
    >>> ico.n_vertices, ico.n_faces
    (162, 320)
    >>> bool(np.allclose(np.linalg.norm(ico.vertices, axis=1), 1.0))
    True
    """
    subdivisions = _count(subdivisions, "subdivisions", 0)
    radius = _positive(radius, "radius")
    vertices, faces = _icosahedron()
    for _ in range(subdivisions):
        n = len(vertices)
        edges, edge_of = unique_edges(faces, n, return_inverse=True)  # one midpoint per edge
        edge_of = edge_of.reshape(faces.shape)  # edge_of[f, k]: the edge from corner k to k + 1
        mid = vertices[edges[:, 0]] + vertices[edges[:, 1]]
        vertices = np.concatenate([vertices, mid / np.linalg.norm(mid, axis=1, keepdims=True)])
        a, b, c = faces.T
        ab, bc, ca = (n + edge_of).T
        faces = np.concatenate(
            [np.stack(t, axis=1) for t in ((a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca))]
        )
    return Mesh(radius * vertices, faces)


def uv_sphere(n_longitude=16, n_latitude=8, *, radius=1.0):
    """A latitude-longitude sphere with a vertex at each pole.

    Parameters
    ----------
    n_longitude : int
        Vertices around each parallel (>= 3).
    n_latitude : int
        Bands from pole to pole (>= 2).
    radius : float, keyword-only

    Returns
    -------
    Mesh
        Vertex 0 is the north pole ``(0, 0, r)``, then the parallels from north to south, then the
        south pole. Near the poles the triangles are thin slivers: triangle sizes vary a lot, so the
        vertex-normal weightings disagree a little (by symmetry, not at the poles themselves).

    Examples
    --------
    >>> s = uv_sphere(16, 8)
    >>> s.n_vertices, s.n_faces
    (114, 224)
    """
    n_lon = _count(n_longitude, "n_longitude", 3)
    n_lat = _count(n_latitude, "n_latitude", 2)
    radius = _positive(radius, "radius")
    polar = np.pi * np.arange(1, n_lat) / n_lat
    azimuth = 2 * np.pi * np.arange(n_lon) / n_lon
    p, a = np.meshgrid(polar, azimuth, indexing="ij")
    rings = np.stack([np.sin(p) * np.cos(a), np.sin(p) * np.sin(a), np.cos(p)], axis=-1).reshape(
        -1, 3
    )
    vertices = np.concatenate([[[0.0, 0.0, 1.0]], rings, [[0.0, 0.0, -1.0]]])
    south = len(vertices) - 1
    j = np.arange(n_lon)
    ring = 1 + np.arange(n_lat - 1)[:, None] * n_lon  # first vertex of each parallel
    north_cap = np.stack([np.zeros(n_lon, dtype=np.int64), 1 + j, 1 + (j + 1) % n_lon], axis=1)
    last = ring[-1, 0]
    south_cap = np.stack([last + j, np.full(n_lon, south), last + (j + 1) % n_lon], axis=1)
    k0, k1 = ring[:-1] + j, ring[1:] + j  # (k, j) on this parallel and the next one south
    k0n, k1n = ring[:-1] + (j + 1) % n_lon, ring[1:] + (j + 1) % n_lon
    bands = _quads_to_triangles(k0.ravel(), k1.ravel(), k1n.ravel(), k0n.ravel())
    return Mesh(radius * vertices, np.concatenate([north_cap, bands, south_cap]))


def torus(n_major=48, n_minor=16, *, major_radius=1.0, minor_radius=0.3):
    """A torus around the z axis (genus 1: Euler characteristic 0).

    Parameters
    ----------
    n_major : int
        Vertices around the z axis (>= 3).
    n_minor : int
        Vertices around the tube (>= 3).
    major_radius, minor_radius : float, keyword-only
        Distance from the z axis to the tube's centre line, and the tube's radius (smaller).

    Returns
    -------
    Mesh
        Vertex ``i * n_minor + j`` at
        ``((R + r cos phi_j) cos theta_i, (R + r cos phi_j) sin theta_i, r sin phi_j)``.

    Examples
    --------
    >>> from tpskin.topology import euler_characteristic
    >>> euler_characteristic(torus(12, 8).faces)
    0
    """
    n_major = _count(n_major, "n_major", 3)
    n_minor = _count(n_minor, "n_minor", 3)
    big, small = _positive(major_radius, "major_radius"), _positive(minor_radius, "minor_radius")
    if small >= big:
        raise ValueError(f"minor_radius must be smaller than major_radius = {big}, got {small}")
    theta = 2 * np.pi * np.arange(n_major) / n_major
    phi = 2 * np.pi * np.arange(n_minor) / n_minor
    t, p = np.meshgrid(theta, phi, indexing="ij")
    vertices = np.stack(
        [
            (big + small * np.cos(p)) * np.cos(t),
            (big + small * np.cos(p)) * np.sin(t),
            small * np.sin(p),
        ],
        axis=-1,
    ).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(n_major), np.arange(n_minor), indexing="ij")
    i1, j1 = (i + 1) % n_major, (j + 1) % n_minor
    idx = lambda a, b: (a * n_minor + b).ravel()  # noqa: E731
    faces = _quads_to_triangles(idx(i, j), idx(i1, j), idx(i1, j1), idx(i, j1))
    return Mesh(vertices, faces)


def grid(n_x=5, n_y=5, *, width=1.0, depth=1.0):
    """A flat open grid of triangles in the plane ``z = 0``, facing +z (a mesh with a boundary).

    Parameters
    ----------
    n_x, n_y : int
        Vertices along x and along y (>= 2).
    width, depth : float, keyword-only
        Extent along x and along y, from the origin.

    Returns
    -------
    Mesh
        Vertex ``j * n_x + i`` at ``(i * width / (n_x - 1), j * depth / (n_y - 1), 0)``;
        ``2 (n_x - 1)(n_y - 1)`` faces, one boundary loop.

    Examples
    --------
    >>> g = grid(3, 2)
    >>> g.faces.tolist()
    [[0, 1, 4], [1, 2, 5], [0, 4, 3], [1, 5, 4]]
    """
    n_x, n_y = _count(n_x, "n_x", 2), _count(n_y, "n_y", 2)
    width, depth = _positive(width, "width"), _positive(depth, "depth")
    x, y = np.meshgrid(np.linspace(0, width, n_x), np.linspace(0, depth, n_y))
    vertices = np.stack([x.ravel(), y.ravel(), np.zeros(x.size)], axis=1)
    i, j = np.meshgrid(np.arange(n_x - 1), np.arange(n_y - 1))
    a = (j * n_x + i).ravel()
    return Mesh(vertices, _quads_to_triangles(a, a + 1, a + 1 + n_x, a + n_x))


def _tube(n_around, x_positions, radius, capped):
    """A tube along +x: rings of ``n_around`` vertices at ``x_positions``, fan caps on the axis."""
    n_around = _count(n_around, "n_around", 3)
    n_rings = len(x_positions)
    theta = 2 * np.pi * np.arange(n_around) / n_around
    x, t = np.meshgrid(x_positions, theta, indexing="ij")
    vertices = np.stack([x, radius * np.cos(t), radius * np.sin(t)], axis=-1).reshape(-1, 3)
    k, j = np.meshgrid(np.arange(n_rings - 1), np.arange(n_around), indexing="ij")
    a = (k * n_around + j).ravel()
    b = (k * n_around + (j + 1) % n_around).ravel()  # one step around
    faces = _quads_to_triangles(a, b, b + n_around, a + n_around)
    if capped:
        start, end = n_rings * n_around, n_rings * n_around + 1
        vertices = np.concatenate([vertices, [[x_positions[0], 0, 0], [x_positions[-1], 0, 0]]])
        j = np.arange(n_around)
        j1 = (j + 1) % n_around
        last = (n_rings - 1) * n_around
        faces = np.concatenate(
            [
                faces,
                np.stack([np.full(n_around, start), j1, j], axis=1),  # facing -x
                np.stack([np.full(n_around, end), last + j, last + j1], axis=1),  # facing +x
            ]
        )
    return vertices, faces


def arm(n_around=32, n_rings=64, length=2.0, radius=0.2, *, capped=True):
    """A capped tube along +x, from ``x = 0`` to ``x = length``: the two-bone skinning lab's limb.

    Parameters
    ----------
    n_around : int
        Vertices around each ring (>= 3).
    n_rings : int
        Rings of vertices, evenly spaced from ``x = 0`` to ``x = length`` (>= 2). The elbow of the
        two-bone lab is at ``x = length / 2``; an odd ``n_rings`` puts a ring exactly there.
    length, radius : float
    capped : bool, keyword-only
        Close both ends with a fan of triangles around a vertex on the axis (the mesh is then closed
        and manifold); ``False`` leaves two boundary loops.

    Returns
    -------
    Mesh
        Vertex ``k * n_around + j`` is on ring ``k`` at ``(x_k, r cos theta_j, r sin theta_j)``;
        with caps, the last two vertices are the centres of the ``x = 0`` and ``x = length`` ends.
        Faces turn counter-clockwise seen from outside.

    Examples
    --------
    >>> limb = arm()
    >>> limb.n_vertices, limb.n_faces
    (2050, 4096)
    >>> float(limb.vertices[:, 0].min()), float(limb.vertices[:, 0].max())
    (0.0, 2.0)
    """
    n_rings = _count(n_rings, "n_rings", 2)
    length, radius = _positive(length, "length"), _positive(radius, "radius")
    vertices, faces = _tube(n_around, np.linspace(0.0, length, n_rings), radius, capped)
    return Mesh(vertices, faces)


def cylinder(n_around=32, *, n_rings=2, height=2.0, radius=0.5, capped=True):
    """A cylinder along z, centred at the origin, cut so that the vertex-normal weightings disagree.

    With the defaults the side is a single band of tall thin triangles and each cap a fan of 32
    small ones around its centre: at a rim vertex, 3 side faces (normals horizontal) meet 2 cap
    faces (normals vertical) and the three weightings of `tpskin.vertex_normals` tilt the normal by
    very different amounts (about 34 degrees uniform, 9 area, 43 angle), which shows in smooth
    shading.

    Parameters
    ----------
    n_around : int
        Vertices around each ring (>= 3).
    n_rings : int, keyword-only
        Rings of vertices from ``z = -height/2`` to ``z = height/2`` (>= 2).
    height, radius : float, keyword-only
    capped : bool, keyword-only
        Close both ends with a fan around a centre vertex.

    Returns
    -------
    Mesh
        Vertex ``k * n_around + j`` on ring ``k`` at ``(r cos theta_j, r sin theta_j, z_k)``; with
        caps, the last two vertices are the bottom and top centres.

    Examples
    --------
    >>> cyl = cylinder()
    >>> cyl.n_vertices, cyl.n_faces
    (66, 128)
    >>> float(cyl.vertices[:, 2].min()), float(cyl.vertices[:, 2].max())
    (-1.0, 1.0)
    """
    n_rings = _count(n_rings, "n_rings", 2)
    height, radius = _positive(height, "height"), _positive(radius, "radius")
    vertices, faces = _tube(n_around, np.linspace(-height / 2, height / 2, n_rings), radius, capped)
    # (x, y, z) -> (y, z, x): a cyclic permutation of the axes is a rotation, so faces stay outward
    return Mesh(vertices[:, [1, 2, 0]], faces)


# ------------------------------------------------------------------------------------ shipped files

#: The meshes shipped as ``assets/<name>.off``, and the generator each file is made from.
SHIPPED = {"cube": cube, "tetrahedron": tetrahedron, "cylinder": cylinder}


def _shipped_name(name):
    key = str(name).removesuffix(".off")
    if key not in SHIPPED:
        raise ValueError(f"unknown asset {name!r}: expected one of {', '.join(map(repr, SHIPPED))}")
    return key


def path(name):
    """The path of a shipped OFF file, ``assets/<name>.off``.

    Parameters
    ----------
    name : str
        One of `SHIPPED`: ``"cube"``, ``"tetrahedron"``, ``"cylinder"`` (``".off"`` optional).

    Returns
    -------
    pathlib.Path
        ``ASSETS_DIR / "<name>.off"`` when it exists (an install or a checkout). Otherwise the mesh
        is generated (``SHIPPED[name]()``), written with `tpskin.write_off` to
        ``<user cache>/assets/<name>.off`` -- ``$TPSKIN_CACHE_DIR``, else ``$XDG_CACHE_HOME/tpskin``
        (``~/.cache/tpskin``), else a folder in the temporary directory -- and that path is
        returned: the same content, as the tests check that the shipped files are what the
        generators write. Nothing is ever written into the package.

    Raises
    ------
    ValueError
        For an unknown name (listing the choices).

    Examples
    --------
    >>> path("cube").name
    'cube.off'
    >>> path("cube").read_text().splitlines()[:2]
    ['OFF', '8 6 12']
    """
    key = _shipped_name(name)
    shipped = ASSETS_DIR / f"{key}.off"
    if shipped.is_file() and (ASSETS_DIR / "make_assets.py").is_file():  # our folder, not another
        return shipped
    fallback = user_folder() / "assets" / f"{key}.off"
    fallback.parent.mkdir(parents=True, exist_ok=True)
    partial = fallback.with_name(f"{key}.{os.getpid()}.tmp")
    write_off(partial, SHIPPED[key]())
    partial.replace(fallback)  # atomic: a concurrent reader never sees half a file
    return fallback


def load(name):
    """Read a shipped mesh (see `path`) with `tpskin.read_off`.

    Examples
    --------
    >>> cube_mesh = load("cube")
    >>> cube_mesh.n_vertices, len(cube_mesh.polygons), cube_mesh.n_faces
    (8, 6, 12)
    """
    return read_off(path(name))


# ------------------------------------------------------------------------------------- characters

#: The rigged characters shipped as ``assets/<name>.off`` (the bind-pose mesh) and
#: ``assets/<name>.json`` (skeleton and clips), made by ``assets/make_assets.py``.
CHARACTERS = ("character", "hand")


def _character_file(name, suffix, folder):
    found = Path(folder) / f"{name}{suffix}"
    if not found.is_file():
        raise FileNotFoundError(
            f"{found} is missing: the characters are shipped with tpskin (package data of the wheel, "
            "assets/ in the repository); reinstall tpskin, or in a checkout regenerate them with "
            "python assets/make_assets.py (which needs VTK)"
        )
    return found


def character_weights(mesh, skeleton, *, method="bone_heat_weights", max_influences=4, **options):
    """The weights of a shipped character: `tpskin.bone_heat_weights` (or `tpskin.geodesic_weights`)
    with at most ``max_influences`` bones per vertex, as the sparse pair.

    Parameters
    ----------
    mesh : Mesh
    skeleton : Skeleton
    method : {"bone_heat_weights", "geodesic_weights"}, keyword-only
    max_influences : int, keyword-only
    **options
        Passed on, e.g. ``heat=4.0`` (the rig files list them next to ``method``).

    Returns
    -------
    tuple (bone_indices, bone_weights)
        Two ``(n_vertices, max_influences)`` arrays (`tpskin.to_sparse`).
    """
    methods = {"bone_heat_weights": bone_heat_weights, "geodesic_weights": geodesic_weights}
    if method not in methods:
        raise ValueError(f"method must be one of {list(methods)}, got {method!r}")
    dense = methods[method](
        mesh.vertices,
        mesh.faces,
        skeleton.bone_segments(),
        max_influences=max_influences,
        **options,
    )
    return to_sparse(dense, max_influences)


@functools.cache
def _rigged(name, folder):
    """Read a shipped character once per process (the weights take a fraction of a second)."""
    mesh = read_off(_character_file(name, ".off", folder))
    skeleton, clips, info = rig_from_json(_character_file(name, ".json", folder).read_text())
    weights = character_weights(mesh, skeleton, **info["weights"])
    return mesh, skeleton, weights, clips, info


def _character(name):
    mesh, skeleton, weights, clips, info = _rigged(name, ASSETS_DIR)
    return Character(mesh, skeleton, weights, clips, name=info["name"])  # copies mesh and weights


def character():
    """The kit's humanoid: a closed, outward, manifold mesh with a 19-bone skeleton and four clips.

    Returns
    -------
    Character
        About 6 300 vertices and 12 600 triangles, 1.75 m tall, z up, facing -y, in the T pose.
        Bones: ``pelvis`` (the root), ``spine``, ``chest``, ``neck``, ``head`` and, with suffix
        ``_l`` / ``_r``, ``clavicle``, ``upper_arm``, ``forearm``, ``hand``, ``thigh``, ``shin``,
        ``foot``. Weights: `tpskin.bone_heat_weights` with ``heat=4`` (sharper than the paper's 1:
        it keeps the arms' influence off the waist when they come down, the job of the paper's
        visibility test, which tpskin leaves out), 4 influences per vertex, computed on first use
        (about half a second) and cached. Clips: ``walk`` (a 1.2 s cycle, looping); clamped: ``wave``,
        ``elbow_bend`` (the right elbow bends to 150 degrees: the lecture's collapsing elbow) and
        ``twist`` (the right hand turns by 170 degrees about the forearm: the candy wrapper).

    Notes
    -----
    The mesh was made the way chapter 01 describes implicit surfaces: a smooth union of capsules
    around the bones and an ellipsoid head, ``F(x) = 0``, sampled on a grid and triangulated by
    marching cubes (``assets/make_assets.py``). Each call returns a fresh copy.

    Examples
    --------
    >>> body = character()
    >>> body.skeleton.n_bones, list(body.clips)
    (19, ['walk', 'wave', 'elbow_bend', 'twist'])
    >>> from tpskin import enclosed_volume
    >>> enclosed_volume(body.mesh.vertices, body.mesh.faces) > 0  # faces point outwards
    True
    """
    return _character("character")


def hand():
    """A right hand with its fingers close together: where Euclidean weights leak between fingers.

    Returns
    -------
    Character
        About 5 200 vertices and 10 400 triangles, 25 cm long with its wrist. Wrist at the origin,
        fingers along +x, palm facing -z, thumb towards +y (metres); neighbouring fingers are 4 to
        7 mm apart. 20 bones: ``wrist`` (the root); ``index``, ``middle``, ``ring``, ``little``
        each with ``_metacarpal``, ``_proximal``, ``_middle``, ``_distal``; ``thumb_metacarpal``,
        ``thumb_proximal``, ``thumb_distal``. Weights: `tpskin.bone_heat_weights` (``heat=4``), 4
        influences. Clips: ``fist`` (all fingers close) and ``curl_middle`` (only the middle finger
        closes: with `tpskin.inverse_distance_weights` its neighbours follow it, with heat weights
        they do not). Both clamped.

    Examples
    --------
    >>> h = hand()
    >>> h.skeleton.n_bones, list(h.clips)
    (20, ['fist', 'curl_middle'])
    """
    return _character("hand")

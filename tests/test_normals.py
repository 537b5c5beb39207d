"""Face and vertex normals: analytic answers, the lecture's loop, libigl, trimesh, invariances."""

import igl
import numpy as np
import pytest
import trimesh
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.spatial.transform import Rotation

import tpskin
from tpskin import assets
from tpskin.normals import (
    NORMAL_WEIGHTINGS,
    face_angles,
    face_areas,
    face_normals,
    vertex_normals,
    vertex_normals_loop,
)

IGL_WEIGHTING = {
    "uniform": igl.PER_VERTEX_NORMALS_WEIGHTING_TYPE_UNIFORM,
    "area": igl.PER_VERTEX_NORMALS_WEIGHTING_TYPE_AREA,
    "angle": igl.PER_VERTEX_NORMALS_WEIGHTING_TYPE_ANGLE,
}

MESHES = {
    "tetrahedron": assets.tetrahedron(),
    "cube": assets.cube(outward=True),
    "icosphere(2)": assets.icosphere(2),
    "uv_sphere": assets.uv_sphere(12, 7),
    "cylinder": assets.cylinder(),
    "arm": assets.arm(12, 9),
    "torus": assets.torus(16, 8),
    "grid": assets.grid(5, 4),
}


def _angle_between(u, v):
    """Angle in degrees between matching rows."""
    cos = np.einsum("ij,ij->i", u, v) / (np.linalg.norm(u, axis=1) * np.linalg.norm(v, axis=1))
    return np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))


# ------------------------------------------------------------------------------------- face normals


def test_tetrahedron_face_normals_and_areas(tetrahedron):
    vertices, faces = tetrahedron
    expected = [[0, -1, 0], [-1, 0, 0], [0, 0, -1], np.ones(3) / np.sqrt(3)]
    assert np.allclose(face_normals(vertices, faces), expected)
    assert np.allclose(face_normals(vertices, faces, normalize=False)[3], [1, 1, 1])
    assert np.allclose(face_areas(vertices, faces), [0.5, 0.5, 0.5, np.sqrt(3) / 2])
    # the outward normals of a closed surface, weighted by area, sum to zero
    assert np.allclose(face_normals(vertices, faces, normalize=False).sum(axis=0), 0)


@pytest.mark.parametrize("name", MESHES)
def test_face_quantities_match_libigl_and_trimesh(name):
    mesh = MESHES[name]
    v, f = mesh.vertices, mesh.faces
    assert np.allclose(face_normals(v, f), igl.per_face_normals(v, f, np.zeros(3)), atol=1e-14)
    tm = trimesh.Trimesh(v, f, process=False)
    assert np.allclose(face_normals(v, f), tm.face_normals, atol=1e-14)
    assert np.allclose(face_areas(v, f), igl.doublearea(v, f) / 2, atol=1e-15)
    assert np.allclose(face_areas(v, f), tm.area_faces, atol=1e-15)
    assert np.allclose(face_angles(v, f), igl.internal_angles(v, f), atol=1e-14)
    assert np.allclose(face_angles(v, f), tm.face_angles, atol=1e-14)
    assert np.allclose(face_angles(v, f).sum(axis=1), np.pi)


def test_degenerate_faces_get_zero_normals():
    vertices = [[0, 0, 0], [1, 0, 0], [2, 0, 0], [0, 1, 0], [0.1, 0.2, 0.3]]
    faces = [
        [0, 1, 2],
        [0, 0, 3],
        [4, 4, 4],
        [0, 1, 3],
        [0.0, 2, 1],
    ]  # aligned, repeated, point, good
    normals = face_normals(vertices, faces)
    assert not np.isnan(normals).any()
    assert normals.tolist() == [[0, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, 1], [0, 0, 0]]
    assert face_areas(vertices, faces).tolist()[:3] == [0, 0, 0]
    assert not np.isnan(face_angles(vertices, faces)).any()


def test_nearly_aligned_vertices_count_as_degenerate():
    # three points on a line, rounded: the cross product is noise, not a direction
    t = np.array([0.1, 0.7, 0.3])
    p = np.array([1.0, 2.0, 3.0]) + t[:, None] * np.array([0.3, -0.7, 1.1])
    assert np.linalg.norm(np.cross(p[1] - p[0], p[2] - p[0])) < 1e-15
    assert face_normals(p, [[0, 1, 2]]).tolist() == [[0, 0, 0]]


# ----------------------------------------------------------------------------------- vertex normals


@pytest.mark.parametrize("weighting", NORMAL_WEIGHTINGS)
def test_icosahedron_normals_are_the_positions(icosahedron, weighting):
    vertices, faces = icosahedron
    assert np.allclose(vertex_normals(vertices, faces, weighting), vertices, atol=1e-15)


@pytest.mark.parametrize("weighting", NORMAL_WEIGHTINGS)
def test_icosphere_normals_close_to_positions(weighting):
    ico = assets.icosphere(3)
    normals = vertex_normals(ico.vertices, ico.faces, weighting)
    # at most 0.47 degrees (uniform), 0.68 (area), 0.30 (angle)
    assert _angle_between(normals, ico.vertices).max() < 1.0


@pytest.mark.parametrize("weighting", NORMAL_WEIGHTINGS)
def test_flat_grid_faces_up(weighting):
    g = assets.grid(6, 4, width=3.0, depth=0.5)
    assert np.allclose(vertex_normals(g.vertices, g.faces, weighting), [0, 0, 1], atol=1e-15)
    assert np.allclose(face_normals(g.vertices, g.faces), [0, 0, 1])


@pytest.mark.parametrize("weighting", NORMAL_WEIGHTINGS)
def test_unit_cube_corners_point_along_the_diagonals(weighting):
    cube = assets.cube(outward=True)
    normals = vertex_normals(cube.vertices, cube.faces, weighting)
    diagonal = (cube.vertices - 0.5) / np.linalg.norm(cube.vertices - 0.5, axis=1, keepdims=True)
    tilt = _angle_between(normals, diagonal)
    if weighting == "angle":
        # each of the three quads contributes 90 degrees at a corner, however it was split: the
        # diagonal
        assert tilt.max() < 1e-6
    else:
        # a corner is in 1 or 2 triangles of each quad (area 1/2 or 1): off the diagonal by up to
        # 19.5 deg
        assert 15 < tilt.max() < 20
    # the lecture's cube is inside out: its vertex normals point in
    inside_out = vertex_normals(assets.cube().vertices, assets.cube().faces, weighting)
    assert np.allclose(inside_out, -normals)


@pytest.mark.parametrize("name", MESHES)
@pytest.mark.parametrize("weighting", NORMAL_WEIGHTINGS)
def test_matches_libigl(name, weighting):
    mesh = MESHES[name]
    ours = vertex_normals(mesh.vertices, mesh.faces, weighting)
    theirs = igl.per_vertex_normals(mesh.vertices, mesh.faces, IGL_WEIGHTING[weighting])
    assert np.allclose(ours, theirs, atol=1e-14)


def test_libigl_default_is_area():
    mesh = assets.cylinder()
    assert np.allclose(
        igl.per_vertex_normals(mesh.vertices, mesh.faces),
        vertex_normals(mesh.vertices, mesh.faces, "area"),
    )


@pytest.mark.parametrize("name", MESHES)
def test_trimesh_vertex_normals_are_angle_weighted(name):
    mesh = MESHES[name]
    tm = trimesh.Trimesh(mesh.vertices, mesh.faces, process=False)
    assert np.allclose(
        tm.vertex_normals, vertex_normals(mesh.vertices, mesh.faces, "angle"), atol=1e-14
    )


@pytest.mark.parametrize("name", [*MESHES, "open arm"])
@pytest.mark.parametrize("weighting", NORMAL_WEIGHTINGS)
def test_loop_matches_vectorised(name, weighting):
    mesh = MESHES.get(name) or assets.arm(7, 4, capped=False)
    fast = vertex_normals(mesh.vertices, mesh.faces, weighting)
    slow = vertex_normals_loop(mesh.vertices, mesh.faces, weighting)
    assert np.allclose(fast, slow, atol=1e-14)


def test_weightings_differ_on_the_cylinder_rim():
    """At a rim vertex 3 side faces (horizontal normals) meet 2 thin cap faces (vertical)."""
    cyl = assets.cylinder()
    rim = np.arange(64)  # the two rings; the last two vertices are the caps' centres
    up = {
        w: np.degrees(np.arcsin(np.abs(vertex_normals(cyl.vertices, cyl.faces, w)[rim, 2])))
        for w in NORMAL_WEIGHTINGS
    }
    # uniform: 2 cap faces against 3 side faces; area: the tall side faces dominate; angle: cap
    # angles sum to pi - 2 pi / 32, side angles to pi (two quad corners): 43 degrees whatever the
    # diagonals
    assert np.allclose(up["uniform"], 33.8, atol=0.1)
    assert np.allclose(up["area"], 9.46, atol=0.02)
    assert np.allclose(
        up["angle"], np.degrees(np.arctan2(np.pi - 2 * np.pi / 32, np.pi * np.cos(np.pi / 32)))
    )
    # on the side and at the caps' centres all three agree
    centre = [64, 65]
    for w in NORMAL_WEIGHTINGS:
        assert np.allclose(np.abs(vertex_normals(cyl.vertices, cyl.faces, w)[centre, 2]), 1.0)
    # only the angle weighting ignores which diagonal split each (planar) side quad: no sideways
    # lean
    for w in NORMAL_WEIGHTINGS:
        n = vertex_normals(cyl.vertices, cyl.faces, w)[rim]
        radial = cyl.vertices[rim] * [1, 1, 0]
        lean = np.abs(np.cross(radial, n)[:, 2]) / np.linalg.norm(radial, axis=1)
        assert (lean.max() < 1e-12) == (w == "angle")


def test_uv_sphere_weightings_differ_a_little():
    s = assets.uv_sphere(16, 8)
    exact = s.vertices
    error = {
        w: _angle_between(vertex_normals(s.vertices, s.faces, w), exact).max()
        for w in NORMAL_WEIGHTINGS
    }
    # the poles' slivers bend the uniform and area normals by a degree or two; the exact normal is
    # the position
    assert 0.5 < error["uniform"] < 5 and 0.5 < error["area"] < 5
    assert error["angle"] < error["uniform"]
    assert np.allclose(vertex_normals(s.vertices, s.faces)[[0, -1]], [[0, 0, 1], [0, 0, -1]])


def test_isolated_and_cancelling_vertices_get_zero():
    vertices = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [5, 5, 5]]  # vertex 3 is used by no face
    pillow = [[0, 1, 2], [0, 2, 1]]  # a face and its flipped copy: normals cancel everywhere
    for w in NORMAL_WEIGHTINGS:
        normals = vertex_normals(vertices, pillow, w)
        assert normals.tolist() == [[0, 0, 0]] * 4
        assert vertex_normals_loop(vertices, pillow, w).tolist() == [[0, 0, 0]] * 4
        one = vertex_normals(vertices, pillow[:1], w)
        assert one[:3].tolist() == [[0, 0, 1]] * 3 and one[3].tolist() == [0, 0, 0]
    # a sum that cancels up to rounding is zero too, not a random unit vector
    theta = np.array([0.1, 0.1 + 2 * np.pi / 3, 0.1 + 4 * np.pi / 3])
    fan = np.c_[np.cos(theta), np.sin(theta), np.zeros(3)]
    up_down = np.concatenate([[[0, 0, 0]], fan])
    faces = [[0, 1, 2], [0, 2, 3], [0, 3, 1], [0, 2, 1], [0, 3, 2], [0, 1, 3]]
    assert vertex_normals(up_down, faces, "angle")[0].tolist() == [0, 0, 0]


def test_degenerate_faces_do_not_count():
    g = assets.grid(3, 3)
    faces = np.concatenate([g.faces, [[4, 4, 1], [0, 1, 2]]])  # a repeated vertex, three aligned
    for w in NORMAL_WEIGHTINGS:
        assert np.allclose(vertex_normals(g.vertices, faces, w), [0, 0, 1])


def test_no_warnings_and_finite_on_empty_input():
    for w in NORMAL_WEIGHTINGS:
        assert (
            vertex_normals(np.zeros((3, 3)), np.zeros((0, 3), dtype=int), w).tolist()
            == [[0, 0, 0]] * 3
        )
    assert face_normals(np.zeros((0, 3)), np.zeros((0, 3), dtype=int)).shape == (0, 3)


def test_bad_weighting_lists_the_choices(tetrahedron):
    with pytest.raises(
        ValueError, match="weighting must be one of 'uniform', 'area', 'angle', got 'mean'"
    ):
        vertex_normals(*tetrahedron, "mean")
    with pytest.raises(ValueError, match="weighting must be one of"):
        vertex_normals_loop(*tetrahedron, weighting=None)


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (
            lambda: face_normals(np.zeros((3, 2)), [[0, 1, 2]]),
            r"vertices must have shape \(n_vertices, 3\)",
        ),
        (
            lambda: vertex_normals(np.zeros((3, 3)), [[0, 1, 3]]),
            r"faces\[0, 2\] = 3 is not a vertex index",
        ),
        (lambda: face_areas([[np.nan, 0, 0]] * 3, [[0, 1, 2]]), "vertices must be finite"),
    ],
)
def test_bad_input(call, message):
    with pytest.raises(ValueError, match=message):
        call()


def test_inputs_are_not_modified():
    mesh = assets.icosphere(1)
    v, f = mesh.vertices.copy(), mesh.faces.copy()
    for w in NORMAL_WEIGHTINGS:
        vertex_normals(mesh.vertices, mesh.faces, w)
    face_normals(mesh.vertices, mesh.faces, normalize=False)
    assert np.array_equal(v, mesh.vertices) and np.array_equal(f, mesh.faces)


def test_accepts_lists_and_returns_float64():
    normals = tpskin.vertex_normals([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    assert normals.dtype == np.float64 and normals.shape == (3, 3)


def test_many_blocks():
    """A mesh larger than one processing block gives the same answer as its pieces."""
    tube = assets.arm(64, 300)  # 38 000 faces: more than one block of faces
    for w in NORMAL_WEIGHTINGS:
        fast = vertex_normals(tube.vertices, tube.faces, w)
        assert np.allclose(
            fast, igl.per_vertex_normals(tube.vertices, tube.faces, IGL_WEIGHTING[w]), atol=1e-14
        )


# -------------------------------------------------------------------------------------- properties

_coordinates = arrays(np.float64, (8, 3), elements=st.floats(-10, 10, allow_subnormal=False))
_faces = arrays(np.int64, st.tuples(st.integers(0, 12), st.just(3)), elements=st.integers(0, 7))


@settings(max_examples=100, deadline=None)
@given(_coordinates, _faces, st.sampled_from(NORMAL_WEIGHTINGS))
def test_unit_or_zero_on_any_triangle_soup(vertices, faces, weighting):
    normals = vertex_normals(vertices, faces, weighting)
    length = np.linalg.norm(normals, axis=1)
    assert np.all(np.isfinite(normals))
    assert np.all((length == 0) | np.isclose(length, 1.0, atol=1e-12))
    unused = np.setdiff1d(np.arange(8), faces)
    assert np.all(length[unused] == 0)
    face_length = np.linalg.norm(face_normals(vertices, faces), axis=1)
    assert np.all((face_length == 0) | np.isclose(face_length, 1.0, atol=1e-12))


_SPHERE = assets.icosphere(1)


@settings(max_examples=50, deadline=None)
@given(
    arrays(np.float64, (_SPHERE.n_vertices, 3), elements=st.floats(-0.1, 0.1)),
    st.integers(0, 2**32 - 1),
    arrays(np.float64, 3, elements=st.floats(-100, 100)),
    st.sampled_from(NORMAL_WEIGHTINGS),
)
def test_rigid_motion_rotates_the_normals(jitter, seed, translation, weighting):
    vertices = _SPHERE.vertices + jitter  # a bumpy sphere, still well shaped
    rotation = Rotation.random(random_state=np.random.default_rng(seed)).as_matrix()
    before = vertex_normals(vertices, _SPHERE.faces, weighting)
    after = vertex_normals(vertices @ rotation.T + translation, _SPHERE.faces, weighting)
    assert np.allclose(after, before @ rotation.T, atol=1e-9)
    assert np.allclose(
        face_normals(vertices @ rotation.T + translation, _SPHERE.faces),
        face_normals(vertices, _SPHERE.faces) @ rotation.T,
        atol=1e-9,
    )


@settings(max_examples=50, deadline=None)
@given(
    arrays(np.float64, (_SPHERE.n_vertices, 3), elements=st.floats(-0.1, 0.1)),
    st.floats(1e-3, 1e3),
    st.sampled_from(NORMAL_WEIGHTINGS),
)
def test_uniform_scaling_changes_nothing(jitter, scale, weighting):
    vertices = _SPHERE.vertices + jitter
    before = vertex_normals(vertices, _SPHERE.faces, weighting)
    assert np.allclose(
        vertex_normals(scale * vertices, _SPHERE.faces, weighting), before, atol=1e-12
    )
    assert np.allclose(
        face_areas(scale * vertices, _SPHERE.faces), scale**2 * face_areas(vertices, _SPHERE.faces)
    )


@settings(max_examples=50, deadline=None)
@given(arrays(np.float64, (_SPHERE.n_vertices, 3), elements=st.floats(-0.1, 0.1)))
def test_mirror_flips_with_the_faces(jitter):
    """A mirror reverses the orientation; reversing the faces too gives mirrored normals."""
    vertices = _SPHERE.vertices + jitter
    mirror = np.diag([-1.0, 1.0, 1.0])
    flipped = _SPHERE.faces[:, ::-1]
    for w in NORMAL_WEIGHTINGS:
        before = vertex_normals(vertices, _SPHERE.faces, w)
        assume(np.all(np.linalg.norm(before, axis=1) > 0))
        after = vertex_normals(vertices @ mirror, flipped, w)
        assert np.allclose(after, before @ mirror, atol=1e-12)


def test_compiled_area_normals_agree_with_numpy(monkeypatch):
    """Large meshes run on the numba kernel (tpskin/_fast/normals.py): same normals, zeros included."""
    from tpskin import _fast
    from tpskin._fast.normals import area_vertex_normals

    mesh = assets.icosphere(5)  # 20480 faces
    rng = np.random.default_rng(0)
    v = mesh.vertices + 0.01 * rng.standard_normal(mesh.vertices.shape)
    f = np.concatenate([mesh.faces, [[0, 0, 1]]])  # a degenerate face too
    v = np.concatenate([v, [[5.0, 5.0, 5.0]]])  # and an isolated vertex
    monkeypatch.setenv("TPSKIN_KERNELS", "numpy")
    slow = tpskin.vertex_normals(v, f, weighting="area")
    fast = area_vertex_normals(v, f, 1e-12)
    np.testing.assert_allclose(fast, slow, atol=1e-13)
    assert np.array_equal(fast[-1], [0.0, 0.0, 0.0])
    # the switch: forced, or from the threshold on
    monkeypatch.setenv("TPSKIN_KERNELS", "numba")
    np.testing.assert_array_equal(tpskin.vertex_normals(v, f, weighting="area"), fast)
    monkeypatch.delenv("TPSKIN_KERNELS")
    assert _fast.area_vertex_normals(v, f, tiny=1e-12) is None  # below the threshold
    monkeypatch.setattr(_fast, "COMPILED_MIN_ELEMENTS", len(f))
    np.testing.assert_array_equal(_fast.area_vertex_normals(v, f, tiny=1e-12), fast)
    # the keyword, spelt as for skinning, takes the variable's place
    np.testing.assert_array_equal(tpskin.vertex_normals(v, f, "area", kernels="numpy"), slow)
    monkeypatch.setenv("TPSKIN_KERNELS", "numpy")
    np.testing.assert_array_equal(tpskin.vertex_normals(v, f, "area", kernels="numba"), fast)
    with pytest.raises(ValueError, match=r"kernels must be one of .*got 'fast'"):
        tpskin.vertex_normals(v, f, "uniform", kernels="fast")

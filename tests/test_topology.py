"""Neighbourhoods and half-edges: invariants, the lecture's examples, libigl and trimesh."""

import igl
import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.sparse import coo_array
from scipy.sparse.csgraph import connected_components

import tpskin
from tpskin import assets
from tpskin.topology import (
    boundary_edges,
    boundary_loops,
    check_manifold,
    euler_characteristic,
    face_adjacency,
    half_edges,
    one_ring,
    one_ring_csr,
    unique_edges,
    vertex_faces,
    vertex_faces_csr,
)

BOW_TIE = np.array([[0, 1, 2], [2, 3, 4]])  # two triangles touching at vertex 2
MISORIENTED_PAIR = np.array([[0, 1, 2], [1, 2, 3]])  # both run along 1 -> 2: one is flipped
FIN = np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4]])  # three faces on the edge 0-1


def _mobius(n=8):
    """A Moebius strip: a band of n quads glued end to end with a half twist (not orientable)."""
    top, bottom = np.arange(n), n + np.arange(n)
    faces = []
    for k in range(n):
        a, b = top[k], bottom[k]
        c, d = (top[k + 1], bottom[k + 1]) if k + 1 < n else (bottom[0], top[0])  # the twist
        faces += [[a, b, d], [a, d, c]]
    return np.array(faces)


def _two_tetrahedra_sharing_a_vertex():
    tet = assets.tetrahedron().faces
    return np.concatenate([tet, np.where(tet == 0, 0, tet + 3)])  # vertex 0 shared, 1..3 -> 4..6


def _closed_meshes():
    return {
        "tetrahedron": assets.tetrahedron(),
        "cube": assets.cube(),
        "cube outward": assets.cube(outward=True),
        "icosphere(2)": assets.icosphere(2),
        "uv_sphere": assets.uv_sphere(12, 7),
        "cylinder": assets.cylinder(),
        "arm": assets.arm(8, 5),
        "torus": assets.torus(10, 6),
    }


CLOSED = _closed_meshes()
ALL = {**CLOSED, "grid": assets.grid(5, 4), "open arm": assets.arm(6, 4, capped=False)}


def _same_cycle(a, b):
    """Whether two sequences are the same cycle (one a rotation of the other)."""
    a, b = list(a), list(b)
    if len(a) != len(b):
        return False
    if not a:
        return True
    if b[0] not in a:
        return False
    k = a.index(b[0])
    return a[k:] + a[:k] == b


# ------------------------------------------------------------------------------------ the lecture's


def test_lecture_cube_one_ring():
    cube = assets.cube()
    ring = one_ring(cube.polygons)
    assert ring[0].tolist() == [1, 2, 3]  # the lecture's one_ring[0]
    assert sorted(ring[1].tolist()) == [0, 4, 5]  # the lecture's one_ring[1] = [5, 4, 0]
    ordered = one_ring(cube.polygons, ordered=True)
    assert _same_cycle(ordered[1].tolist(), [5, 4, 0])
    assert _same_cycle(ordered[0].tolist(), [1, 2, 3])
    # every cube vertex has three neighbours along the quads' edges
    assert all(len(r) == 3 for r in ring)
    # the fan triangulation adds a diagonal per quad: 12 + 6 = 18 edges
    assert len(unique_edges(cube.faces)) == 18


def test_lecture_cube_is_consistently_oriented_but_inside_out():
    cube = assets.cube()
    report = check_manifold(cube.faces)
    assert report and report.is_closed
    normals = tpskin.face_normals(cube.vertices, cube.faces)
    centres = cube.vertices[cube.faces].mean(axis=1) - 0.5
    assert np.all(np.einsum("ij,ij->i", normals, centres) < 0)  # the lecture's quads look inwards


def test_tetrahedron(tetrahedron):
    _, faces = tetrahedron
    assert [r.tolist() for r in one_ring(faces)] == [[1, 2, 3], [0, 2, 3], [0, 1, 3], [0, 1, 2]]
    assert [f.tolist() for f in vertex_faces(faces)] == [[0, 1, 2], [0, 2, 3], [1, 2, 3], [0, 1, 3]]
    assert face_adjacency(faces).tolist() == [[2, 3, 1], [0, 3, 2], [1, 3, 0], [2, 1, 0]]
    assert euler_characteristic(faces) == 2


def test_icosahedron(icosahedron):
    _, faces = icosahedron
    assert all(len(r) == 5 for r in one_ring(faces))
    assert len(unique_edges(faces)) == 30
    assert euler_characteristic(faces) == 2
    assert check_manifold(faces).is_closed


# ------------------------------------------------------------------------------ against references


@pytest.mark.parametrize("name", ALL)
def test_one_ring_matches_trimesh_and_libigl(name):
    mesh = ALL[name]
    ring = one_ring(mesh.faces, mesh.n_vertices)
    tm = trimesh.Trimesh(mesh.vertices, mesh.faces, process=False)
    assert [sorted(r) for r in tm.vertex_neighbors] == [r.tolist() for r in ring]
    assert [sorted(r) for r in igl.adjacency_list(mesh.faces)] == [r.tolist() for r in ring]
    # libigl's counter-clockwise order is the same cycle as ours and as the half-edge walk
    ordered = one_ring(mesh.faces, mesh.n_vertices, ordered=True)
    he = half_edges(mesh.faces, mesh.n_vertices)
    for v, reference in enumerate(igl.adjacency_list(mesh.faces, sorted=True)):
        assert _same_cycle(ordered[v].tolist(), reference), (name, v)
        assert _same_cycle(he.vertex_ring(v).tolist(), reference), (name, v)


@pytest.mark.parametrize("name", ALL)
def test_csr_forms_match_lists_and_libigl(name):
    mesh = ALL[name]
    indptr, indices = one_ring_csr(mesh.faces)
    ring = one_ring(mesh.faces)
    assert indptr[-1] == len(indices) == 2 * len(unique_edges(mesh.faces))
    for v, r in enumerate(ring):
        assert indices[indptr[v] : indptr[v + 1]].tolist() == r.tolist()
    vf_indptr, vf_indices = vertex_faces_csr(mesh.faces)
    igl_faces, igl_indptr = igl.vertex_triangle_adjacency(mesh.faces, mesh.n_vertices)
    assert vf_indptr.tolist() == igl_indptr.tolist()
    for v in range(mesh.n_vertices):
        assert (
            sorted(igl_faces[igl_indptr[v] : igl_indptr[v + 1]])
            == vf_indices[vf_indptr[v] : vf_indptr[v + 1]].tolist()
        )


@pytest.mark.parametrize("name", ALL)
def test_edges_and_adjacency_match_trimesh_and_libigl(name):
    mesh = ALL[name]
    edges = unique_edges(mesh.faces)
    tm = trimesh.Trimesh(mesh.vertices, mesh.faces, process=False)
    assert edges.tolist() == sorted(np.sort(tm.edges_unique, axis=1).tolist())
    assert edges.tolist() == sorted(np.sort(igl.edges(mesh.faces), axis=1).tolist())
    adjacency = face_adjacency(mesh.faces)
    tt, _ = igl.triangle_triangle_adjacency(mesh.faces)
    assert adjacency.tolist() == tt.tolist()
    f, _ = np.nonzero(adjacency >= 0)
    neighbour = adjacency[adjacency >= 0]
    pairs = {tuple(sorted(p)) for p in zip(f.tolist(), neighbour.tolist(), strict=True)}
    assert pairs == {tuple(sorted(p)) for p in tm.face_adjacency.tolist()}
    assert euler_characteristic(mesh.faces) == igl.euler_characteristic(mesh.faces)


def test_unique_edges_inverse():
    faces = assets.icosphere(1).faces
    edges, inverse = unique_edges(faces, return_inverse=True)
    half = np.stack([faces.ravel(), np.roll(faces, -1, axis=1).ravel()], axis=1)
    assert np.array_equal(edges[inverse], np.sort(half, axis=1))
    assert np.all(np.bincount(inverse) == 2)  # closed: two half-edges per edge


# --------------------------------------------------------------------------------------- boundaries


def test_open_grid_boundary():
    g = assets.grid(5, 4)
    edges = boundary_edges(g.faces)
    assert len(edges) == 2 * (4 + 3)
    (loop,) = boundary_loops(g.faces)
    assert _same_cycle(loop.tolist(), igl.boundary_loop(g.faces).tolist())
    # counter-clockwise faces: the loop turns counter-clockwise around the grid seen from +z
    xy = g.vertices[loop, :2]
    signed_area = 0.5 * np.sum(xy[:, 0] * np.roll(xy[:, 1], -1) - np.roll(xy[:, 0], -1) * xy[:, 1])
    assert signed_area == pytest.approx(1.0)
    assert euler_characteristic(g.faces) == 1
    report = check_manifold(g.faces)
    assert report and not report.is_closed and len(report.boundary_edges) == 14


def test_open_tube_has_two_boundary_loops():
    tube = assets.arm(6, 4, capped=False)
    loops = boundary_loops(tube.faces)
    assert len(loops) == 2 and all(len(loop) == 6 for loop in loops)
    assert sorted(map(sorted, (loop.tolist() for loop in loops))) == sorted(
        map(sorted, igl.boundary_loop_all(tube.faces))
    )
    assert euler_characteristic(tube.faces) == 0
    assert boundary_loops(assets.cylinder().faces) == []


def test_boundary_loops_reject_bow_tie_on_boundary():
    with pytest.raises(ValueError, match="vertex 2 starts 2 boundary edges"):
        boundary_loops(BOW_TIE)


# ---------------------------------------------------------------------------------- manifold checks


@pytest.mark.parametrize("name", ALL)
def test_generated_meshes_are_oriented_manifolds(name):
    mesh = ALL[name]
    report = check_manifold(mesh.faces)
    assert report, str(report)
    assert report.is_closed == (name in CLOSED)
    ok, *_ = igl.is_edge_manifold(mesh.faces)
    assert ok and igl.is_vertex_manifold(mesh.faces).all()


@pytest.mark.parametrize("name", CLOSED)
def test_euler_characteristic_of_closed_meshes(name):
    expected = 0 if name == "torus" else 2  # genus 0 except the torus
    assert euler_characteristic(CLOSED[name].faces) == expected


def test_bow_tie():
    report = check_manifold(BOW_TIE)
    assert not report and not report.is_manifold and report.is_oriented
    assert report.non_manifold_vertices == [(2, 2)]
    assert "vertex 2 (2 fans)" in str(report)
    assert igl.is_vertex_manifold(BOW_TIE).tolist() == [v != 2 for v in range(5)]
    with pytest.raises(ValueError, match=r"bow-tie\): vertex 2 \(2 fans\)"):
        half_edges(BOW_TIE)
    with pytest.raises(ValueError, match="vertex 2"):
        one_ring(BOW_TIE, ordered=True)
    # the sorted one-ring needs no manifold
    assert one_ring(BOW_TIE)[2].tolist() == [0, 1, 3, 4]


def test_closed_bow_tie():
    faces = _two_tetrahedra_sharing_a_vertex()
    report = check_manifold(faces)
    assert report.non_manifold_vertices == [(0, 2)] and report.is_closed
    assert igl.is_vertex_manifold(faces).tolist() == [v != 0 for v in range(7)]
    with pytest.raises(ValueError, match="vertex 0"):
        one_ring(faces, ordered=True)


def test_misoriented_pair():
    report = check_manifold(MISORIENTED_PAIR)
    assert report.is_manifold and not report.is_oriented and not report
    ((edge, faces),) = report.misoriented_edges
    assert edge == (1, 2) and faces.tolist() == [0, 1]
    assert "edge (1, 2) in faces [0, 1]" in str(report)
    with pytest.raises(
        ValueError, match=r"inconsistently oriented.*edge \(1, 2\) in faces \[0, 1\]"
    ):
        half_edges(MISORIENTED_PAIR)
    flipped = MISORIENTED_PAIR.copy()
    flipped[1] = flipped[1, ::-1]
    assert check_manifold(flipped)


def test_mobius_strip_cannot_be_oriented():
    faces = _mobius()
    report = check_manifold(faces)
    assert report.is_manifold and not report.is_oriented
    assert len(report.misoriented_edges) >= 1
    assert euler_characteristic(faces) == 0
    # flipping any set of faces leaves some edge misoriented: try them all on a small strip
    small = _mobius(3)
    for mask in range(2 ** len(small)):
        flip = np.array([(mask >> k) & 1 for k in range(len(small))], dtype=bool)
        attempt = np.where(flip[:, None], small[:, ::-1], small)
        assert not check_manifold(attempt).is_oriented


def test_edge_shared_by_three_faces():
    report = check_manifold(FIN)
    ((edge, faces),) = report.non_manifold_edges
    assert edge == (0, 1) and faces.tolist() == [0, 1, 2]
    assert "edge (0, 1) in faces [0, 1, 2]" in str(report)
    assert not igl.is_edge_manifold(FIN)[0]
    with pytest.raises(ValueError, match=r"edge \(0, 1\) in faces \[0, 1, 2\]"):
        half_edges(FIN)
    with pytest.raises(ValueError, match=r"edge \(0, 1\) is shared by 3 faces \[0, 1, 2\]"):
        face_adjacency(FIN)


def test_duplicate_and_degenerate_faces():
    report = check_manifold([[0, 1, 2], [3, 3, 1], [2, 0, 1], [1, 2, 3]])
    assert report.degenerate_faces.tolist() == [1]
    assert [g.tolist() for g in report.duplicate_faces] == [[0, 2]]
    text = str(report)
    assert "degenerate face(s) (a repeated vertex): face 1" in text
    assert "faces [0, 2]" in text
    with pytest.raises(ValueError, match="degenerate.*face 1"):
        half_edges([[0, 1, 2], [3, 3, 1]])
    # a face and its flipped copy: a two-sided pillow, duplicate though consistently oriented
    pillow = check_manifold([[0, 1, 2], [0, 2, 1]])
    assert pillow.is_oriented and not pillow.is_manifold and pillow.is_closed


def test_report_lists_at_most_ten_items():
    faces = np.array([[0, 1, 2], [2, 3, 4]]) + 5 * np.arange(15)[:, None, None]  # 15 bow-ties
    report = check_manifold(faces.reshape(-1, 3))
    assert len(report.non_manifold_vertices) == 15
    assert "... and 5 more" in str(report)
    assert repr(report).startswith("<ManifoldReport: mesh with 75 vertices")


# --------------------------------------------------------------------------------------- half-edges


@pytest.mark.parametrize("name", ALL)
def test_half_edge_invariants(name):
    mesh = ALL[name]
    he = half_edges(mesh.faces)
    h = np.arange(he.n_half_edges)
    assert np.array_equal(he.next[he.next[he.next]], h)  # next^3 = id
    assert np.array_equal(he.prev, he.next[he.next])
    inner = he.twin >= 0
    assert np.array_equal(he.twin[he.twin[inner]], h[inner])  # twin(twin(h)) = h
    assert np.array_equal(he.origin[he.next[inner]], he.origin[he.twin[inner]])
    assert np.array_equal(he.origin[he.twin[inner]], he.target(h[inner]))
    assert np.array_equal(he.face, h // 3)
    assert np.array_equal(he.origin[he.face_half_edge], mesh.faces[:, 0])
    assert np.array_equal(he.origin[he.vertex_half_edge], np.arange(mesh.n_vertices))
    assert (inner.all()) == (name in CLOSED)
    # the twin of a half-edge lies in the adjacent face
    adjacency = face_adjacency(mesh.faces).ravel()
    assert np.array_equal(np.where(inner, he.face[he.twin], -1), adjacency)
    for f in range(0, mesh.n_faces, 7):
        assert he.face_neighbours(f).tolist() == face_adjacency(mesh.faces)[f].tolist()


@pytest.mark.parametrize("name", ALL)
def test_half_edge_walks_match_the_lists(name):
    mesh = ALL[name]
    he = half_edges(mesh.faces)
    ring, around = one_ring(mesh.faces), vertex_faces(mesh.faces)
    ordered = one_ring(mesh.faces, ordered=True)
    boundary = set(boundary_edges(mesh.faces)[:, 0].tolist())
    for v in range(mesh.n_vertices):
        walk = he.vertex_ring(v)
        assert sorted(walk.tolist()) == ring[v].tolist()
        assert sorted(he.vertex_faces(v).tolist()) == around[v].tolist()
        assert he.is_boundary_vertex(v) == (v in boundary)
        if v in boundary:  # both start across the outgoing boundary edge
            assert walk.tolist() == ordered[v].tolist()
        else:
            assert _same_cycle(walk.tolist(), ordered[v].tolist())


def test_half_edges_read_only(tetrahedron):
    he = half_edges(tetrahedron[1])
    with pytest.raises(ValueError):
        he.twin[0] = 3


def test_grid_corner_walk():
    g = assets.grid(3, 3)  # vertex 4 in the middle, 0 a corner
    he = half_edges(g.faces)
    assert he.vertex_ring(0).tolist() == [
        1,
        4,
        3,
    ]  # counter-clockwise from +z, boundary to boundary
    assert _same_cycle(he.vertex_ring(4).tolist(), [0, 1, 5, 8, 7, 3])
    assert he.twin[he.vertex_half_edge[0]] == -1


# ----------------------------------------------------------------------------------------- inputs


def test_isolated_vertices(tetrahedron):
    _, faces = tetrahedron
    ring = one_ring(faces, n_vertices=6)
    assert len(ring) == 6 and ring[5].size == 0 and ring[5].dtype == np.int64
    assert vertex_faces(faces, 6)[4].size == 0
    assert one_ring_csr(faces, 6)[0].tolist()[-3:] == [12, 12, 12]
    assert one_ring(faces, 6, ordered=True)[4].size == 0
    he = half_edges(faces, 6)
    assert he.vertex_half_edge.tolist()[4:] == [-1, -1] and he.vertex_ring(5).size == 0
    report = check_manifold(faces, 6)
    assert report and report.isolated_vertices.tolist() == [4, 5]
    assert "2 isolated vertex(es)" in str(report)
    assert euler_characteristic(faces, 6) == 4


def test_mesh_argument_is_accepted():
    mesh = assets.icosphere(1)
    assert [r.tolist() for r in one_ring(mesh)] == [r.tolist() for r in one_ring(mesh.faces)]
    assert check_manifold(mesh) and half_edges(mesh).n_half_edges == 3 * mesh.n_faces
    isolated = tpskin.Mesh(np.zeros((5, 3)), [[0, 1, 2]])
    assert len(one_ring(isolated)) == 5 and one_ring(isolated, 3)[2].tolist() == [0, 1]


def test_empty_faces():
    empty = np.zeros((0, 3), dtype=np.int64)
    assert one_ring(empty) == [] and one_ring(empty, 2)[1].size == 0
    assert unique_edges(empty).shape == (0, 2)
    assert check_manifold(empty, 3) and half_edges(empty, 3).n_half_edges == 0
    assert boundary_loops(empty) == [] and euler_characteristic(empty, 1) == 1


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: one_ring([[0, 1]]), r"faces must have shape \(n_faces, n_corners\)|at least 3"),
        (lambda: unique_edges([[0, 1]]), r"faces must have shape \(n_faces, 3\).*got \(1, 2\)"),
        (lambda: vertex_faces([[0, 1, -1]]), r"faces\[0, 2\] = -1 is not a vertex index"),
        (lambda: check_manifold([[0, 1, 5]], n_vertices=3), "n_vertices = 3 is too small"),
        (lambda: half_edges([[0, 1, 2]], n_vertices=2.5), "n_vertices must be an int"),
        (lambda: face_adjacency([[0.5, 1, 2]]), "faces must hold integers"),
        (lambda: one_ring([[0, 1, 2], [0, 1]]), r"faces\[1\] must have at least 3 vertices"),
    ],
)
def test_bad_input(call, message):
    with pytest.raises(ValueError, match=message):
        call()


def test_inputs_not_modified():
    faces = assets.icosphere(1).faces
    before = faces.copy()
    for f in (one_ring, one_ring_csr, vertex_faces, unique_edges, face_adjacency, boundary_edges):
        f(faces)
    check_manifold(faces)
    half_edges(faces)
    assert np.array_equal(faces, before)


# --------------------------------------------------------------------------------------- properties

SPHERE = assets.icosphere(1)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.booleans(), min_size=SPHERE.n_faces, max_size=SPHERE.n_faces))
def test_random_patches_of_a_sphere(keep):
    """Any subset of a sphere's faces: manifold-ness agrees with libigl, then invariants hold."""
    faces = SPHERE.faces[np.array(keep)]
    if len(faces) == 0:
        return
    n = SPHERE.n_vertices
    report = check_manifold(faces, n)
    assert report.is_oriented and not report.non_manifold_edges
    used = np.zeros(n, dtype=bool)
    used[faces.ravel()] = True
    igl_ok = igl.is_vertex_manifold(faces)
    igl_ok = np.r_[igl_ok, np.ones(n - len(igl_ok), dtype=bool)]
    bad = {v for v, _ in report.non_manifold_vertices}
    assert {int(v) for v in np.flatnonzero(~igl_ok & used)} == bad
    if bad:
        with pytest.raises(ValueError, match="bow-tie"):
            half_edges(faces, n)
        return
    he = half_edges(faces, n)
    inner = he.twin >= 0
    assert np.array_equal(he.twin[he.twin[inner]], np.flatnonzero(inner))
    assert np.array_equal(he.origin[he.next[inner]], he.origin[he.twin[inner]])
    loops = boundary_loops(faces, n)
    assert sum(len(loop) for loop in loops) == len(boundary_edges(faces, n))
    # each connected patch of a sphere is a sphere with holes: chi = 2 - (its boundary loops)
    adjacency = face_adjacency(faces, n)
    f, _ = np.nonzero(adjacency >= 0)
    graph = coo_array((np.ones(len(f)), (f, adjacency[adjacency >= 0])), shape=(len(faces),) * 2)
    n_patches, _ = connected_components(graph, directed=False)
    chi = euler_characteristic(faces, n) - int((~used).sum())
    assert chi == 2 * n_patches - len(loops)

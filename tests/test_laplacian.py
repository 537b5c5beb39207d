"""Deformation under constraints: handles exact, rest and translations reproduced, harmonic and
biharmonic solves against libigl and a dense solve, the factorisation made once per handle set."""

import igl
import numpy as np
import pytest
import scipy.sparse.linalg

import tpskin
import tpskin.laplacian
from tpskin import LaplacianDeformer, laplacian_deform
from tpskin.rotations import apply_transform, rotation


@pytest.fixture(scope="module")
def ball():
    mesh = tpskin.assets.icosphere(2)
    v = mesh.vertices * [1.0, 0.7, 1.3]  # an ellipsoid: cotangents of every sign and size
    top = np.flatnonzero(v[:, 2] > 1.1)
    bottom = np.flatnonzero(v[:, 2] < -1.1)
    return v, mesh.faces, np.concatenate([top, bottom]), len(top)


@pytest.mark.parametrize("order", [1, 2])
def test_rest_handles_give_the_rest_mesh_and_handles_are_exact(ball, order):
    v, f, handles, n_top = ball
    deformer = LaplacianDeformer(v, f, handles, order=order)
    np.testing.assert_allclose(deformer.deform(v[handles]), v, atol=1e-12)
    targets = v[handles] + np.where(np.arange(len(handles))[:, None] < n_top, [0.3, 0.1, 0.5], 0.0)
    x = deformer.deform(targets)
    np.testing.assert_array_equal(x[handles], targets)
    assert np.abs(x - v).max() > 0.1  # the rest follows


@pytest.mark.parametrize("order", [1, 2])
def test_translating_every_handle_translates_the_mesh(ball, order):
    v, f, handles, _ = ball
    shift = np.array([0.4, -1.0, 2.5])
    np.testing.assert_allclose(
        laplacian_deform(v, f, handles, v[handles] + shift, order=order), v + shift, atol=1e-10
    )


def test_a_rigid_motion_of_the_scene_moves_the_solution_rigidly(ball):
    v, f, handles, n_top = ball
    targets = v[handles] + np.where(np.arange(len(handles))[:, None] < n_top, [0.3, 0.1, 0.5], 0.0)
    M = rotation([1, 2, 3], 0.8, center=[0.5, 0, 0])
    x = laplacian_deform(v, f, handles, targets)
    moved = laplacian_deform(apply_transform(M, v), f, handles, apply_transform(M, targets))
    # the rest mesh turned with the scene, its differential coordinates too: same solution turned
    np.testing.assert_allclose(moved, apply_transform(M, x), atol=1e-10)


def test_order_1_matches_libigl_harmonic(ball):
    v, f, handles, n_top = ball
    rng = np.random.default_rng(0)
    targets = v[handles] + 0.2 * rng.normal(size=(len(handles), 3))
    displacement = igl.harmonic(v, f, handles, targets - v[handles], 1)
    np.testing.assert_allclose(
        laplacian_deform(v, f, handles, targets, order=1), v + displacement, atol=1e-12
    )


def test_order_2_matches_a_dense_solve_with_libigls_cotangent_and_mass_matrices(ball):
    v, f, handles, _ = ball
    rng = np.random.default_rng(1)
    targets = v[handles] + 0.2 * rng.normal(size=(len(handles), 3))
    L = igl.cotmatrix(v, f).toarray()
    M = igl.massmatrix(v, f, igl.MASSMATRIX_TYPE_BARYCENTRIC).diagonal()
    Q = L @ np.diag(1.0 / M) @ L
    free = np.setdiff1d(np.arange(len(v)), handles)
    x = v.copy()
    x[handles] = targets
    # minimise (x - v)^T Q (x - v) over the free vertices: Q_FF d_F = -Q_FH d_H, dense
    x[free] += np.linalg.solve(
        Q[np.ix_(free, free)], -Q[np.ix_(free, handles)] @ (targets - v[handles])
    )
    np.testing.assert_allclose(laplacian_deform(v, f, handles, targets, order=2), x, atol=1e-10)


def test_linear_fields_are_reproduced_on_a_flat_grid():
    plate = tpskin.assets.grid(9, 7, width=2.0, depth=1.5)
    v, f = plate.vertices, plate.faces
    x, y = v[:, 0], v[:, 1]
    boundary = np.unique(tpskin.boundary_edges(f))
    # order 2 needs two rings of handles (the bi-Laplacian reaches two edges away)
    indptr, indices = tpskin.one_ring_csr(f)
    second = np.unique(np.concatenate([indices[indptr[b] : indptr[b + 1]] for b in boundary]))
    plane = 0.3 * x - 0.7 * y + 0.1  # lift by a plane: harmonic (and biharmonic) everywhere
    for order, handles in ((1, boundary), (2, np.union1d(boundary, second))):
        targets = v[handles] + np.c_[0 * plane[handles], 0 * plane[handles], plane[handles]]
        got = laplacian_deform(v, f, handles, targets, order=order)
        np.testing.assert_allclose(got[:, 2], plane, atol=1e-12)
        np.testing.assert_allclose(got[:, :2], v[:, :2], atol=1e-12)


def test_the_solver_factorises_once_and_is_affine_in_the_targets(ball, monkeypatch):
    v, f, handles, _ = ball
    calls = []
    real = scipy.sparse.linalg.splu
    monkeypatch.setattr(tpskin.laplacian, "splu", lambda A: calls.append(A.shape) or real(A))
    deformer = LaplacianDeformer(v, f, handles)
    rng = np.random.default_rng(2)
    t1, t2 = (v[handles] + 0.3 * rng.normal(size=(len(handles), 3)) for _ in range(2))
    x1, x2 = deformer.deform(t1), deformer.deform(t2)
    mix = deformer.deform(0.25 * t1 + 0.75 * t2)
    assert calls == [(len(v) - len(handles),) * 2]  # one factorisation, three solves
    np.testing.assert_allclose(mix, 0.25 * x1 + 0.75 * x2, atol=1e-10)
    np.testing.assert_allclose(x1, laplacian_deform(v, f, handles, t1), atol=1e-12)


def test_errors_name_what_and_where(ball):
    v, f, handles, _ = ball
    n = len(v)
    with pytest.raises(ValueError, match=rf"handles\[1\] = {n} is not a vertex index"):
        LaplacianDeformer(v, f, [0, n])
    with pytest.raises(
        ValueError, match=r"vertex 3 is a handle twice \(handles\[0\] and handles\[2\]\)"
    ):
        LaplacianDeformer(v, f, [3, 5, 3])
    with pytest.raises(ValueError, match="handles is empty"):
        LaplacianDeformer(v, f, [])
    with pytest.raises(ValueError, match="order must be 1"):
        LaplacianDeformer(v, f, handles, order=3)
    with pytest.raises(
        ValueError, match=r"targets must have shape \(n_handles, 3\) = \(2, 3\), got \(3, 3\)"
    ):
        LaplacianDeformer(v, f, [0, 1]).deform(v[:3])
    # two balls, handles on one: the other could float anywhere
    two = np.concatenate([v, v + [5.0, 0, 0]])
    with pytest.raises(ValueError, match="1 connected piece"):
        LaplacianDeformer(two, np.concatenate([f, f + n]), handles)
    flat = v.copy()
    flat[f[0, 1]] = flat[f[0, 0]]  # a face of zero area
    with pytest.raises(ValueError, match=r"faces\[0\] = .* is degenerate"):
        LaplacianDeformer(flat, f, handles)


def test_inputs_are_not_modified(ball):
    v, f, handles, _ = ball
    copies = [v.copy(), f.copy(), handles.copy()]
    targets = v[handles] + 0.1
    t_copy = targets.copy()
    laplacian_deform(v, f, handles, targets)
    for a, b in zip([v, f, handles, targets], [*copies, t_copy], strict=True):
        np.testing.assert_array_equal(a, b)

"""The internal package `tpskin._fast`: the switch, and the compiled skinning kernels (numba)
against the readable numpy reference (the compiled normals are tested in test_normals.py)."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import tpskin
from tpskin import _fast
from tpskin._fast import COMPILED_MIN_ELEMENTS, use_compiled
from tpskin.quaternions import dual_quaternion_from_transform
from tpskin.skinning import dual_quaternion_skinning, linear_blend_skinning
from tpskin.weights import to_dense, to_sparse


def _numba_importable():
    try:
        import numba  # noqa: F401
    except ImportError:
        return False
    return True


needs_numba = pytest.mark.skipif(not _numba_importable(), reason="numba is not installed")
SKINS = [linear_blend_skinning, dual_quaternion_skinning]
N_BONES = 10


@pytest.fixture(autouse=True)
def _no_forced_kernels(monkeypatch):
    """Every test starts from the default choice, whatever the shell running pytest says."""
    monkeypatch.delenv("TPSKIN_KERNELS", raising=False)


def random_rigid(rng, n_bones):
    M = np.tile(np.eye(4), (n_bones, 1, 1))
    M[:, :3, :3] = Rotation.random(n_bones, random_state=rng).as_matrix()
    M[:, :3, 3] = rng.normal(size=(n_bones, 3))
    return M


def sparse_weights(rng, n_vertices, n_bones, k, *, n_zero=0):
    """``(bone_indices, bone_weights)`` with k slots, the last ``n_zero`` of each row at weight 0.

    The bones are random (a bone may appear twice in a row, and a zero slot may point at any bone).
    """
    idx = rng.integers(0, n_bones, size=(n_vertices, k))
    w = rng.random((n_vertices, k)) + 0.01
    if n_zero:
        w[:, k - n_zero :] = 0.0
    return idx, w / w.sum(axis=1, keepdims=True)


def unit_rows(rng, n):
    x = rng.normal(size=(n, 3))
    return x / np.linalg.norm(x, axis=1, keepdims=True)


def both(skin, *args, **kwargs):
    return (
        skin(*args, kernels="numpy", **kwargs),
        skin(*args, kernels="numba", **kwargs),
    )


def assert_same(reference, compiled):
    if isinstance(reference, tuple):
        assert isinstance(compiled, tuple) and len(compiled) == len(reference)
        for r, c in zip(reference, compiled, strict=True):
            assert_same(r, c)
        return
    assert compiled.shape == reference.shape and compiled.dtype == np.float64
    np.testing.assert_allclose(compiled, reference, rtol=0, atol=1e-12)


# ------------------------------------------------------------------------------ same results


@needs_numba
@pytest.mark.parametrize("skin", SKINS)
@pytest.mark.parametrize("k", range(1, 9))
@pytest.mark.parametrize("n_vertices", [1, 7, 300])
def test_compiled_equals_numpy_sparse_and_dense(skin, k, n_vertices):
    rng = np.random.default_rng([k, n_vertices])
    vertices = rng.normal(size=(n_vertices, 3))
    normals = unit_rows(rng, n_vertices)
    transforms = random_rigid(rng, N_BONES)
    sparse = sparse_weights(rng, n_vertices, N_BONES, k, n_zero=(k - 1) // 3)
    dense = to_dense(sparse, N_BONES)
    for weights in (sparse, dense):
        assert_same(*both(skin, vertices, weights, transforms))
        assert_same(*both(skin, vertices, weights, transforms, normals=normals))


@needs_numba
@pytest.mark.parametrize("skin", SKINS)
def test_compiled_equals_numpy_above_the_threshold(skin):
    rng = np.random.default_rng(1)
    n_vertices = COMPILED_MIN_ELEMENTS + 123
    vertices = rng.normal(size=(n_vertices, 3))
    normals = unit_rows(rng, n_vertices)
    transforms = random_rigid(rng, 20)
    sparse = sparse_weights(rng, n_vertices, 20, 4, n_zero=1)
    for weights in (sparse, to_dense(sparse, 20)):
        reference = skin(vertices, weights, transforms, normals=normals, kernels="numpy")
        assert_same(reference, skin(vertices, weights, transforms, normals=normals))  # auto


@needs_numba
@pytest.mark.parametrize("skin", SKINS)
def test_compiled_on_all_threads_equals_numpy_and_sees_a_bad_last_row(skin):
    """From PARALLEL_MIN_VERTICES on, the threads share the vertices; their checks still add up."""
    from tpskin._fast.skinning import PARALLEL_MIN_VERTICES

    rng = np.random.default_rng(2)
    n_vertices = PARALLEL_MIN_VERTICES
    vertices = rng.normal(size=(n_vertices, 3))
    transforms = random_rigid(rng, 6)
    idx, w = sparse_weights(rng, n_vertices, 6, 3)
    assert_same(*both(skin, vertices, (idx, w), transforms))
    w[-1, 0] += 0.5
    with pytest.raises(ValueError, match=rf"row {n_vertices - 1} sums to 1\.5"):
        skin(vertices, (idx, w), transforms, kernels="numba")


@needs_numba
@pytest.mark.parametrize("k", [1, 4, 8])
def test_dqs_compiled_flips_antipodal_quaternions_like_numpy(k):
    """``q`` and ``-q`` are one motion: negating some bones' dual quaternions changes nothing."""
    rng = np.random.default_rng(k)
    vertices, normals = rng.normal(size=(200, 3)), unit_rows(rng, 200)
    dq = dual_quaternion_from_transform(random_rigid(rng, N_BONES))
    flipped = dq * np.where(rng.random(N_BONES) < 0.5, -1.0, 1.0)[:, None]
    flipped[0] = -dq[0]  # at least one bone on the far side
    weights = sparse_weights(rng, 200, N_BONES, k)
    reference = dual_quaternion_skinning(vertices, weights, dq, normals=normals, kernels="numpy")
    for transforms in (dq, flipped):
        for kernels in ("numpy", "numba"):
            result = dual_quaternion_skinning(
                vertices, weights, transforms, normals=normals, kernels=kernels
            )
            assert_same(reference, result)


@needs_numba
def test_dqs_compiled_blends_on_the_reference_side_only_where_that_is_the_pivots():
    """Three turns of 0, 120 and 240 degrees about z: bone 0 and bone 2 lie on opposite sides,
    bone 1 on both's side, so no bone's side is every pivot's; the kernel's shortcut
    (`_one_side`, from `_transitive_signs`) must see it, blend again on the pivot's side where it
    must, and give the numpy result anyway."""
    from tpskin._fast.skinning import _one_side, _pivot_signs, _transitive_signs
    from tpskin.skinning import bone_dual_quaternions

    turns = np.tile(np.eye(4), (3, 1, 1))
    for i, degrees in enumerate([0.0, 120.0, 240.0]):
        turns[i, :3, :3] = Rotation.from_rotvec([0.0, 0.0, np.radians(degrees)]).as_matrix()
    dq = bone_dual_quaternions(turns)
    table = _transitive_signs(_pivot_signs(dq))
    assert not table.all() and table.any()
    _, _, consistent, track = _one_side(dq)
    assert track and consistent.any() and not consistent.all()
    rng = np.random.default_rng(12)
    vertices, normals = rng.normal(size=(300, 3)), unit_rows(rng, 300)
    idx = np.stack([rng.permutation(3) for _ in range(300)])
    w = rng.random((300, 3)) + 0.05
    weights = (idx, w / w.sum(axis=1, keepdims=True))
    assert_same(*both(dual_quaternion_skinning, vertices, weights, turns, normals=normals))


@needs_numba
@pytest.mark.parametrize("first_sign", [1.0, -1.0])
def test_dqs_compiled_blends_a_one_sided_frame_on_one_bones_side(first_sign):
    """Turns of at most 0.3 rad (every pair of bones well under 180 degrees apart), some bones'
    dual quaternions negated: bone 0's side is every pivot's, `_one_side` needs no pivot
    (``track`` False) and puts every bone on bone 0's side; the results are numpy's."""
    from tpskin._fast.skinning import _one_side

    rng = np.random.default_rng(13)
    transforms = random_rigid(rng, N_BONES)
    transforms[:, :3, :3] = Rotation.from_rotvec(0.3 * unit_rows(rng, N_BONES)).as_matrix()
    dq = dual_quaternion_from_transform(transforms)
    assert np.all(dq[:, :4] @ dq[:, :4].T > 0)  # all on one side to begin with
    flips = np.where(rng.random(N_BONES) < 0.5, -1.0, 1.0)
    flips[0] = first_sign
    flipped = dq * flips[:, None]
    signs, aligned, consistent, track = _one_side(flipped)
    assert not track and consistent.all()
    np.testing.assert_array_equal(signs[0], flips * flips[0])
    np.testing.assert_array_equal(aligned, dq * flips[0])
    vertices, normals = rng.normal(size=(600, 3)), unit_rows(rng, 600)
    weights = sparse_weights(rng, 600, N_BONES, 4, n_zero=1)
    expected = dual_quaternion_skinning(vertices, weights, dq, normals=normals, kernels="numpy")
    for kernels in ("numpy", "numba"):
        result = dual_quaternion_skinning(
            vertices, weights, flipped, normals=normals, kernels=kernels
        )
        assert_same(expected, result)


@needs_numba
def test_dqs_compiled_blends_nearly_opposite_rotations_the_short_way():
    """Two bones 179 degrees apart, pivot on either side: both paths take the same short way."""
    half = np.eye(4)
    half[:3, :3] = Rotation.from_rotvec([0.0, 0.0, np.radians(179.0)]).as_matrix()
    transforms = np.stack([np.eye(4), half])
    rng = np.random.default_rng(3)
    vertices = rng.normal(size=(50, 3))
    w0 = np.linspace(0.05, 0.95, 50)
    weights = (np.zeros((50, 2), dtype=np.int64) + [0, 1], np.stack([w0, 1 - w0], axis=1))
    assert_same(*both(dual_quaternion_skinning, vertices, weights, transforms))


@needs_numba
def test_zero_weight_slots_and_padding_change_nothing():
    rng = np.random.default_rng(4)
    vertices, normals = rng.normal(size=(100, 3)), unit_rows(rng, 100)
    transforms = random_rigid(rng, 3)
    dense = to_dense(sparse_weights(rng, 100, 3, 2), 3)
    padded = to_sparse(dense, 8)  # 3 real slots, then 5 of bone 0 with weight 0
    idx, w = padded
    scrambled = (np.where(w == 0, rng.integers(0, 3, size=w.shape), idx), w)
    for skin in SKINS:
        reference = skin(vertices, dense, transforms, normals=normals, kernels="numpy")
        for weights in (padded, scrambled):
            for kernels in ("numpy", "numba"):
                result = skin(vertices, weights, transforms, normals=normals, kernels=kernels)
                assert_same(reference, result)


@needs_numba
def test_lbs_compiled_normals_of_affine_and_flattening_maps():
    """Any affine map for LBS: the cofactor rule. Flattened onto a plane, the normal is the plane's;
    onto a line, no direction is left and the normal is 0."""
    rng = np.random.default_rng(5)
    vertices, normals = rng.normal(size=(60, 3)), unit_rows(rng, 60)
    transforms = random_rigid(rng, 4)
    transforms[1, :3, :3] = transforms[1, :3, :3] @ np.diag([1.0, 2.0, 0.5])
    transforms[2, :3, :3] = np.diag([1.0, 1.0, 0.0])  # onto the plane z = 0
    transforms[3, :3, :3] = np.diag([1.0, 0.0, 0.0])  # onto the x axis
    idx, w = sparse_weights(rng, 60, 4, 2)
    idx[:5], idx[5:10], w[:10] = 2, 3, 0.5  # rows 0-4 follow the plane map, 5-9 the line map
    reference, compiled = both(
        linear_blend_skinning, vertices, (idx, w), transforms, normals=normals
    )
    assert_same(reference, compiled)
    np.testing.assert_allclose(np.abs(compiled[1][:5]), [[0.0, 0.0, 1.0]] * 5, atol=1e-12)
    assert np.all(compiled[1][5:10] == 0.0)


@needs_numba
def test_compiled_path_converts_other_dtypes_and_layouts_like_numpy():
    """Lists, dtypes the kernels do not read (float16, int16, uint8: the validators convert them),
    Fortran order and views go through the numpy path's validators first, and agree."""
    rng = np.random.default_rng(6)
    vertices = rng.normal(size=(40, 3))
    transforms = random_rigid(rng, 4)
    idx, w = sparse_weights(rng, 40, 4, 3)
    variants = [
        (vertices.tolist(), (idx.tolist(), w.tolist()), transforms.tolist()),
        (vertices.astype(np.float16), (idx.astype(np.int16), w), transforms),
        (vertices, (idx.astype(np.uint8), w), transforms),
        (np.asfortranarray(vertices), (idx, np.asfortranarray(w)), transforms),
        (vertices[::-1][::-1], to_dense((idx, w), 4).tolist(), transforms),
    ]
    for skin in SKINS:
        for v, weights, t in variants:
            assert_same(*both(skin, v, weights, t))


@needs_numba
@pytest.mark.parametrize("skin", SKINS)
@pytest.mark.parametrize("index_dtype", [np.int64, np.int32])
@pytest.mark.parametrize("float_dtype", [np.float64, np.float32])
def test_compiled_reads_int32_and_float32_as_they_are(skin, index_dtype, float_dtype):
    """int32 indices, float32 weights, positions and normals: no copy, and the numpy result.

    The numpy path converts them to int64 and float64 (exactly); the kernels read them as they are
    and compute in float64, so both agree to 1e-12 as with float64 inputs.
    """
    from tpskin._fast.skinning import _kernel_arrays

    rng = np.random.default_rng(
        [11, np.dtype(index_dtype).itemsize, np.dtype(float_dtype).itemsize]
    )
    n, n_bones = 500, 6
    vertices = rng.normal(size=(n, 3)).astype(float_dtype)
    normals = unit_rows(rng, n).astype(float_dtype)
    idx, w = sparse_weights(rng, n, n_bones, 4, n_zero=1)
    idx = idx.astype(index_dtype)
    w = w.astype(float_dtype)
    w /= w.sum(axis=1, keepdims=True, dtype=np.float64).astype(float_dtype)  # sums of 1 +- 1e-7
    transforms = random_rigid(rng, n_bones)
    v, i, ww, nrm, n_bad = _kernel_arrays(vertices, (idx, w), normals, n_bones)
    assert v is vertices and i is idx and ww is w and nrm is normals and n_bad == 0
    for weights in ((idx, w), to_dense((idx, w), n_bones).astype(float_dtype)):
        assert_same(*both(skin, vertices, weights, transforms))
        assert_same(*both(skin, vertices, weights, transforms, normals=normals))


@needs_numba
@pytest.mark.parametrize("skin", SKINS)
def test_compiled_path_does_not_touch_its_inputs(skin):
    rng = np.random.default_rng(7)
    vertices, normals = rng.normal(size=(30, 3)), unit_rows(rng, 30)
    transforms = random_rigid(rng, 4)
    idx, w = sparse_weights(rng, 30, 4, 2)
    copies = [a.copy() for a in (vertices, normals, transforms, idx, w)]
    deformed, deformed_normals = skin(
        vertices, (idx, w), transforms, normals=normals, kernels="numba"
    )
    for before, after in zip(copies, (vertices, normals, transforms, idx, w), strict=True):
        np.testing.assert_array_equal(before, after)
    for out in (deformed, deformed_normals):
        assert not any(np.shares_memory(out, a) for a in (vertices, normals, idx, w))


# ------------------------------------------------------------------------------ same errors


def _bad_inputs():
    """(description, skin, args, kwargs): inputs that both paths must reject with one message."""
    rng = np.random.default_rng(8)
    v = rng.normal(size=(12, 3))
    n = unit_rows(rng, 12)
    t = random_rigid(rng, 3)
    idx, w = sparse_weights(rng, 12, 3, 2)
    dense = to_dense((idx, w), 3)

    def changed(array, index, value):
        out = array.copy()
        out[index] = value
        return out

    cases = []
    for skin in SKINS:
        name = skin.__name__
        cases += [
            (f"{name}: negative weight", skin, (v, (idx, changed(w, (3, 0), -0.5)), t), {}),
            (f"{name}: row sum", skin, (v, (idx, changed(w, (4, 1), 5.0)), t), {}),
            (f"{name}: bone index", skin, (v, (changed(idx, (5, 1), 3), w), t), {}),
            (f"{name}: negative index", skin, (v, (changed(idx, (5, 0), -1), w), t), {}),
            (f"{name}: NaN weight", skin, (v, (idx, changed(w, (2, 0), np.nan)), t), {}),
            (f"{name}: NaN vertex", skin, (changed(v, (6, 2), np.nan), (idx, w), t), {}),
            (f"{name}: inf vertex", skin, (changed(v, (6, 0), np.inf), dense, t), {}),
            (
                f"{name}: NaN normal",
                skin,
                (v, (idx, w), t),
                {"normals": changed(n, (1, 1), np.nan)},
            ),
            (f"{name}: dense sum", skin, (v, changed(dense, (0, 0), 3.0), t), {}),
            (f"{name}: dense NaN", skin, (v, changed(dense, (0, 2), np.nan), t), {}),
            (f"{name}: dense negative", skin, (v, changed(dense, (7, 2), -1e-3), t), {}),
            (f"{name}: dense columns", skin, (v, dense[:, :2], t), {}),
            (f"{name}: k mismatch", skin, (v, (idx, w[:, :1]), t), {}),
            (f"{name}: triple", skin, (v, (idx, w, w), t), {}),
            (f"{name}: vertex shape", skin, (v[:, :2], (idx, w), t), {}),
            (f"{name}: weight rows", skin, (v[:10], (idx, w), t), {}),
            (f"{name}: normals rows", skin, (v, (idx, w), t), {"normals": n[:5]}),
            (f"{name}: transforms", skin, (v, (idx, w), t[:, :3]), {}),
            (f"{name}: last row", skin, (v, (idx, w), changed(t, (1, 3, 0), 1.0)), {}),
            (f"{name}: two bad", skin, (v[:, :2], (idx, w), t[:, :3]), {}),
            (f"{name}: float index", skin, (v, (idx + 0.5, w), t), {}),
            (
                f"{name}: int32 bone index",
                skin,
                (v, (changed(idx, (5, 1), 3).astype(np.int32), w), t),
                {},
            ),
            (
                f"{name}: int32 negative index",
                skin,
                (v, (changed(idx, (5, 0), -1).astype(np.int32), w), t),
                {},
            ),
            (f"{name}: inf weight", skin, (v, (idx, changed(w, (2, 1), np.inf)), t), {}),
            (f"{name}: no bones", skin, (v, (idx, w), t[:0]), {}),
            (
                f"{name}: inf and -inf weights",
                skin,
                (v, (idx, changed(changed(w, (2, 0), np.inf), (2, 1), -np.inf)), t),
                {},
            ),
            (
                f"{name}: float32 NaN weight",
                skin,
                (v.astype(np.float32), (idx, changed(w, (2, 0), np.nan).astype(np.float32)), t),
                {},
            ),
            (
                f"{name}: float32 dense sum",
                skin,
                (v, changed(dense, (0, 0), 3.0).astype(np.float32), t),
                {},
            ),
        ]
    scaled = changed(t, (0, 0, 0), 2.0)
    cases += [
        ("dqs: not rigid", dual_quaternion_skinning, (v, (idx, w), scaled), {}),
        ("dqs: not rigid, bad vertices", dual_quaternion_skinning, (v[:, :1], dense, scaled), {}),
        ("dqs: zero dual quaternion", dual_quaternion_skinning, (v, dense, np.zeros((3, 8))), {}),
    ]
    return cases


@needs_numba
@pytest.mark.parametrize(
    ("skin", "args", "kwargs"),
    [case[1:] for case in _bad_inputs()],
    ids=[case[0] for case in _bad_inputs()],
)
def test_compiled_path_raises_the_numpy_error(skin, args, kwargs):
    with pytest.raises(ValueError) as reference:
        skin(*args, kernels="numpy", **kwargs)
    with pytest.raises(ValueError) as compiled:
        skin(*args, kernels="numba", **kwargs)
    assert str(compiled.value) == str(reference.value)


# ------------------------------------------------------------------------------ dispatch


@needs_numba
def test_auto_uses_numba_from_the_threshold_on(monkeypatch):
    assert COMPILED_MIN_ELEMENTS == 50_000
    assert not use_compiled(None, COMPILED_MIN_ELEMENTS - 1)
    assert use_compiled(None, COMPILED_MIN_ELEMENTS)
    assert use_compiled("auto", 10**6)
    monkeypatch.setenv("TPSKIN_KERNELS", "auto")
    assert not use_compiled(None, 10)
    monkeypatch.setenv("TPSKIN_KERNELS", "")
    assert use_compiled(None, 10**6) and not use_compiled(None, 10)


@needs_numba
def test_environment_variable_and_keyword_force_a_path(monkeypatch):
    monkeypatch.setenv("TPSKIN_KERNELS", "numpy")
    assert not use_compiled(None, 10**6)
    assert use_compiled("numba", 10**6)  # the keyword wins
    monkeypatch.setenv("TPSKIN_KERNELS", " Numba ")
    assert use_compiled(None, 1)
    assert not use_compiled("numpy", 1)
    assert not use_compiled("auto", 1)


def test_unknown_kernels_are_rejected(monkeypatch):
    with pytest.raises(ValueError, match=r"kernels must be one of .*got 'cuda'"):
        linear_blend_skinning([[0.0, 0, 0]], [[1.0]], np.eye(4)[None], kernels="cuda")
    monkeypatch.setenv("TPSKIN_KERNELS", "fast")
    with pytest.raises(ValueError, match=r"TPSKIN_KERNELS must be one of .*got 'fast'"):
        dual_quaternion_skinning([[0.0, 0, 0]], [[1.0]], np.eye(4)[None])
    with pytest.raises(ValueError, match=r"TPSKIN_KERNELS must be one of .*got 'fast'"):
        tpskin.vertex_normals(np.eye(3), [[0, 1, 2]], "area")  # one switch, one meaning


@needs_numba
@pytest.mark.parametrize("skin", SKINS)
def test_the_public_functions_dispatch_as_announced(skin, monkeypatch):
    """Spy on the compiled path: taken from the threshold on, or when forced; never otherwise."""
    import tpskin._fast.skinning as fast_skinning

    compiled = getattr(fast_skinning, skin.__name__)
    calls = []

    def spy(vertices, *args, **kwargs):
        calls.append(len(vertices))
        return compiled(vertices, *args, **kwargs)

    monkeypatch.setattr(fast_skinning, skin.__name__, spy)
    rng = np.random.default_rng(9)
    t = random_rigid(rng, 2)
    n_min = COMPILED_MIN_ELEMENTS
    for n, env, expected in [
        (n_min - 1, None, []),
        (n_min, None, [n_min]),
        (n_min, "numpy", []),
        (5, "numba", [5]),
    ]:
        calls.clear()
        if env is None:
            monkeypatch.delenv("TPSKIN_KERNELS", raising=False)
        else:
            monkeypatch.setenv("TPSKIN_KERNELS", env)
        skin(rng.normal(size=(n, 3)), sparse_weights(rng, n, 2, 2), t)
        assert calls == expected, (n, env)


def test_small_meshes_never_import_numba():
    """``import tpskin`` and the lab's meshes on auto stay on numpy: numba is never loaded."""
    import subprocess
    import sys

    code = (
        "import sys, numpy as np, tpskin\n"
        "m = tpskin.assets.icosphere(5)\n"
        "w = np.full((len(m.vertices), 2), 0.5)\n"
        "t = np.stack([np.eye(4)] * 2)\n"
        "tpskin.linear_blend_skinning(m.vertices, w, t)\n"
        "tpskin.dual_quaternion_skinning(m.vertices, w, t)\n"
        "tpskin.vertex_normals(m.vertices, m.faces, 'area')\n"
        "assert 'numba' not in sys.modules, 'numba was imported'\n"
    )
    env = {k: v for k, v in __import__("os").environ.items() if k != "TPSKIN_KERNELS"}
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert result.returncode == 0, result.stderr


def test_without_numba_everything_runs_on_numpy(monkeypatch):
    monkeypatch.setattr(_fast, "numba_available", lambda: False)
    assert not use_compiled(None, 10**6)
    rng = np.random.default_rng(10)
    n = COMPILED_MIN_ELEMENTS
    vertices, t = rng.normal(size=(n, 3)), random_rigid(rng, 3)
    weights = sparse_weights(rng, n, 3, 2)
    for skin in SKINS:
        expected = skin(vertices, weights, t, kernels="numpy")
        np.testing.assert_array_equal(skin(vertices, weights, t), expected)
        with pytest.raises(ImportError, match="kernels='numba' needs the numba package"):
            skin(vertices, weights, t, kernels="numba")
    monkeypatch.setenv("TPSKIN_KERNELS", "numba")
    with pytest.raises(ImportError, match="TPSKIN_KERNELS='numba' needs the numba package"):
        tpskin.linear_blend_skinning(vertices, weights, t)


# ------------------------------------------------------------------------------ numba internals


@needs_numba
def test_vec4_intrinsics():
    """The kernels' 4-lane vectors (written against numba's extension API, see _fast/skinning.py):
    load, fused multiply-add, lanes, store. If numba or llvmlite change under them, this fails
    first."""
    from numba import njit

    from tpskin._fast.skinning import _v4_fma, _v4_lane, _v4_load, _v4_store, _v4_zero

    @njit
    def blend(table, rows, weights, out):
        acc = _v4_zero()
        for i in range(len(rows)):
            acc = _v4_fma(acc, weights[i], _v4_load(table, 4 * rows[i]))
        _v4_store(out, 2, acc)  # out[2:6], an offset that is not a multiple of 4
        return _v4_lane(acc, 0), _v4_lane(acc, 1), _v4_lane(acc, 2), _v4_lane(acc, 3)

    rng = np.random.default_rng(12)
    table = rng.normal(size=(5, 4))
    rows, weights = np.array([3, 0, 4, 3]), rng.random(4)
    expected = weights @ table[rows]
    out = np.full(8, 7.0)
    np.testing.assert_allclose(blend(table, rows, weights, out), expected, rtol=0, atol=1e-15)
    np.testing.assert_allclose(out[2:6], expected, rtol=0, atol=1e-15)
    assert np.all(out[:2] == 7.0) and np.all(out[6:] == 7.0)  # nothing written beside

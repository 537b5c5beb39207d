"""Compiled (numba) skinning kernels: the fast twins of `tpskin.linear_blend_skinning` and
`tpskin.dual_quaternion_skinning`.

An implementation detail, called through `tpskin._fast.linear_blend_skinning` and
`tpskin._fast.dual_quaternion_skinning`, which apply the switch (``kernels=``, ``TPSKIN_KERNELS``,
`tpskin._fast.COMPILED_MIN_ELEMENTS`). The readable numpy versions in ``tpskin/skinning.py`` are the
reference; ``tests/test_fast.py`` checks that both agree to 1e-12 and raise the same errors.

Every kernel works on the sparse layout ``(bone_indices, bone_weights)``, two ``(n_vertices, k)``
arrays, read as the caller passed them (int64 or int32 indices, float64 or float32 weights and
positions: numba compiles one version per combination, never a converted copy), and does all the
work for one vertex, or one block of `_BLOCK` vertices, at once (*fused*): gather its k bones,
blend, apply to the point and the normal, write the result (DQS blends a block, then moves it in
a loop LLVM vectorises over the vertices). Nothing of size ``(n_vertices, k, ...)`` is ever built,
so a frame moves little more than the input and output arrays through memory
(``benchmarks/bench_skinning.py`` compares it with that bound). From `PARALLEL_MIN_VERTICES`
vertices on, the vertices are spread over the cores with ``prange``; below, one thread runs them:
the gain would be a millisecond or two at most, and on a busy two-core machine (the browser
drawing the live view) waiting for the second thread can cost more than the frame.

The kernels also *check* their inputs while they read them (finite numbers, weights
``>= -neg_tol`` with rows summing to 1 within ``sum_tol``, bone indices in range) and return the
number of rows that failed; they never read outside the bone arrays. `linear_blend_skinning` and
`dual_quaternion_skinning` below then return None, and the numpy version raises its error (or, for
a row only within rounding of a tolerance, computes the frame). Compiled functions are cached
on disk (``cache=True``): the first call in a fresh environment compiles for a few seconds, later
processes load the machine code in a fraction of a second.
"""

from __future__ import annotations

import numba
import numpy as np
from llvmlite import ir
from numba import njit, prange, types
from numba.core import cgutils
from numba.extending import intrinsic, models, register_model

from .._validate import (
    WEIGHT_NEG_TOL,
    WEIGHT_SUM_TOL,
    as_array,
    as_points,
    as_transforms,
    validate_weights,
)

__all__ = ["PARALLEL_MIN_VERTICES", "linear_blend_skinning", "dual_quaternion_skinning"]

#: Meshes with fewer vertices run on one thread.
PARALLEL_MIN_VERTICES = 200_000

# Fused multiply-add only: no reordering of sums, and NaN and infinity keep their IEEE meaning (the
# checks rely on it). The results differ from numpy's in the last bits, far below 1e-12.
_FMA = {"contract"}


# ----------------------------------------------------------------------------------------------
# 4-lane float64 vectors: the one piece written against numba's extension API
# ----------------------------------------------------------------------------------------------
# numba leaves LLVM's SLP vectoriser off (numba#8705), so the 12 (LBS) or 8 (DQS) sums per
# influence would each be a scalar load and multiply-add. Blended as 4-lane vectors they take 4
# (LBS) or 2 (DQS) vector loads and fused multiply-adds: LBS takes about 1.6x, DQS 1.3x less CPU
# per vertex. Written against numba 0.68 / llvmlite 0.50 with numba's extension API (a type, its
# LLVM model and four intrinsics, using ``cgutils`` and ``context.make_array`` as numba's own
# extension examples do); ``tests/test_fast.py::test_vec4_intrinsics`` fails loudly if it changes.
# Lane order is the array's; on CPUs without 256-bit vectors LLVM splits them in two.

_V4 = ir.VectorType(ir.DoubleType(), 4)


class _Vec4Type(types.Type):
    def __init__(self):
        super().__init__(name="tpskin.Vec4")


_vec4 = _Vec4Type()


@register_model(_Vec4Type)
class _Vec4Model(models.PrimitiveModel):
    def __init__(self, dmm, fe_type):
        super().__init__(dmm, fe_type, _V4)


def _flat_float64(array, offset):
    """Whether ``array`` is a C-contiguous float64 array and ``offset`` an integer."""
    return (
        isinstance(array, types.Array)
        and array.dtype == types.float64
        and array.layout == "C"
        and isinstance(offset, types.Integer)
    )


def _v4_pointer(context, builder, array_type, array, offset):
    """A pointer to the 4 float64 at ``array.ravel()[offset:offset + 4]``."""
    data = context.make_array(array_type)(context, builder, array).data
    return builder.bitcast(builder.gep(data, [offset]), _V4.as_pointer())


@intrinsic
def _v4_load(typingctx, array, offset):
    """The 4 float64 at ``array.ravel()[offset:offset + 4]`` (C-contiguous; in bounds: checked by
    the caller)."""
    if not _flat_float64(array, offset):
        return None

    def codegen(context, builder, signature, args):
        pointer = _v4_pointer(context, builder, signature.args[0], args[0], args[1])
        return builder.load(pointer, align=8)

    return _vec4(array, offset), codegen


@intrinsic
def _v4_fma(typingctx, acc, weight, x):
    """``acc + weight * x`` in every lane, fused (``weight`` a float64 broadcast to 4 lanes)."""
    if not (acc == _vec4 and x == _vec4 and weight == types.float64):
        return None

    def codegen(context, builder, signature, args):
        acc_, weight_, x_ = args
        zero = ir.Constant(ir.IntType(32), 0)
        lanes = builder.insert_element(ir.Constant(_V4, ir.Undefined), weight_, zero)
        lanes = builder.shuffle_vector(
            lanes, lanes, ir.Constant(ir.VectorType(ir.IntType(32), 4), [0] * 4)
        )
        fma = cgutils.get_or_insert_function(
            builder.module, ir.FunctionType(_V4, [_V4, _V4, _V4]), "llvm.fma.v4f64"
        )
        return builder.call(fma, [lanes, x_, acc_])

    return _vec4(_vec4, types.float64, _vec4), codegen


@intrinsic
def _v4_zero(typingctx):
    """4 lanes of 0.0."""

    def codegen(context, builder, signature, args):
        return ir.Constant(_V4, [0.0] * 4)

    return _vec4(), codegen


@intrinsic
def _v4_lane(typingctx, x, lane):
    """Lane ``lane`` (a literal 0-3) of ``x``, as a float64."""
    if not (x == _vec4 and isinstance(lane, types.IntegerLiteral) and 0 <= lane.literal_value < 4):
        return None
    index = lane.literal_value

    def codegen(context, builder, signature, args):
        return builder.extract_element(args[0], ir.Constant(ir.IntType(32), index))

    return types.float64(_vec4, lane), codegen


@intrinsic
def _v4_store(typingctx, array, offset, x):
    """Store ``x`` at ``array.ravel()[offset:offset + 4]`` (C-contiguous; in bounds: checked by
    the caller)."""
    if not (_flat_float64(array, offset) and x == _vec4):
        return None

    def codegen(context, builder, signature, args):
        pointer = _v4_pointer(context, builder, signature.args[0], args[0], args[1])
        builder.store(args[2], pointer, align=8)
        return context.get_dummy_value()

    return types.none(array, offset, _vec4), codegen


# ----------------------------------------------------------------------------------------------
# the kernels
# ----------------------------------------------------------------------------------------------


@njit(cache=True, parallel=True, fastmath=_FMA)
def _count_influences(weights, neg_tol, sum_tol):
    """Non-zero weights of each row of dense ``(n_vertices, n_bones)`` weights, and bad rows.

    Returns ``(n_influences, n_bad)``: ``n_influences[v]`` counts the weights of row ``v`` that are
    not 0; ``n_bad`` counts the rows with a non-finite or negative (``< -neg_tol``) weight, or
    whose sum is off 1 by more than ``sum_tol``.
    """
    n_vertices, n_bones = weights.shape
    n_influences = np.zeros(n_vertices, dtype=np.int64)
    n_bad = 0
    for v in prange(n_vertices):
        count = 0
        total = 0.0
        ok = True
        for b in range(n_bones):
            x = weights[v, b]
            if not (x >= -neg_tol and x < np.inf):  # also catches NaN
                ok = False
            if x != 0.0:
                count += 1
            total += x
        n_influences[v] = count
        if not (ok and abs(total - 1.0) <= sum_tol):
            n_bad += 1
    return n_influences, n_bad


@njit(cache=True, parallel=True, fastmath=_FMA)
def _compact_weights(weights, k):
    """Dense ``(n_vertices, n_bones)`` weights as the pair ``(bone_indices, bone_weights)``.

    Both are ``(n_vertices, k)`` (int32, and the weights' own dtype): the non-zero weights of each
    row in bone order; ``k`` must be at least the largest count from `_count_influences`. Unused
    slots are bone 0 with weight 0, as in `tpskin.to_sparse`.
    """
    n_vertices, n_bones = weights.shape
    bone_indices = np.zeros((n_vertices, k), dtype=np.int32)
    bone_weights = np.zeros((n_vertices, k), dtype=weights.dtype)
    for v in prange(n_vertices):
        slot = 0
        for b in range(n_bones):
            x = weights[v, b]
            if x != 0.0 and slot < k:
                bone_indices[v, slot] = b
                bone_weights[v, slot] = x
                slot += 1
    return bone_indices, bone_weights


# The checks are written without a branch per influence: the sum, the smallest weight and the
# largest index (as uint64) of a vertex, tested once per vertex; in paired calls against the
# branch-per-check version DQS takes 4-14 % less time (benchmarks/README.md, skinning).


@njit(cache=True, inline="always")
def _finite3(x, y, z):
    return (abs(x) < np.inf) & (abs(y) < np.inf) & (abs(z) < np.inf)  # False for NaN too


@njit(cache=True, inline="always")
def _bone(index, last):
    """``(index as uint64, the row to read)``: a negative index becomes a huge uint64, so
    ``max(...) <= last`` over a vertex's influences checks both ends; the row read is clamped to
    ``last`` so that a bad index never reads outside the bones (its vertex is counted bad)."""
    unsigned = np.uint64(index)
    return unsigned, min(unsigned, last)


@njit(cache=True, inline="always")
def _weights_ok(total, smallest, neg_tol, sum_tol):
    """A row's weights from their sum and their smallest: none below ``-neg_tol``, the sum 1
    within ``sum_tol``. A NaN or infinite weight makes the sum NaN or infinite, which fails."""
    return (smallest >= -neg_tol) & (abs(total - 1.0) <= sum_tol)


@njit(cache=True, inline="always")
def _unit_or_zero(out, v, x, y, z):
    """``out[v] = (x, y, z) / |(x, y, z)|``, or 0 when the vector is 0 (no direction)."""
    norm = np.sqrt(x * x + y * y + z * z)
    if norm > 0.0:
        inv = 1.0 / norm
        out[v, 0] = x * inv
        out[v, 1] = y * inv
        out[v, 2] = z * inv
    else:
        out[v, 0] = 0.0
        out[v, 1] = 0.0
        out[v, 2] = 0.0


@njit(cache=True, parallel=True, fastmath=_FMA)
def _linear_blend_skinning(
    vertices,
    bone_indices,
    bone_weights,
    columns,
    normals,
    deformed,
    deformed_normals,
    neg_tol,
    sum_tol,
):
    """Fused LBS: ``x = (sum_j w_j M_j) [x0, 1]`` and the normal through the cofactor of the blend.

    Parameters: ``vertices`` ``(n_vertices, 3)``; ``bone_indices``, ``bone_weights``
    ``(n_vertices, k)``; ``columns`` ``(n_bones, 4, 4)`` C-contiguous float64, ``columns[b, c]`` =
    column ``c`` of bone ``b``'s 3x4 top rows and a 0 (`_lbs_columns`); ``normals``
    ``(n_vertices, 3)`` or ``(0, 3)`` for none. Writes ``deformed`` ``(n_vertices, 3)`` and
    ``deformed_normals`` (as many rows as ``normals``); returns the number of bad rows.
    """
    n_vertices, k = bone_indices.shape
    last = np.uint64(columns.shape[0] - 1)
    with_normals = normals.shape[0] > 0
    n_bad = 0
    for v in prange(n_vertices):
        # the blended 3x4 matrix, column by column: c_i = sum_j w_j (column i of M_j)
        c0 = c1 = c2 = c3 = _v4_zero()
        total, smallest, highest = 0.0, np.inf, np.uint64(0)
        for j in range(k):
            w = np.float64(bone_weights[v, j])
            unsigned, b = _bone(bone_indices[v, j], last)
            total += w
            smallest = min(smallest, w)
            highest = max(highest, unsigned)
            first = 16 * b
            c0 = _v4_fma(c0, w, _v4_load(columns, first))
            c1 = _v4_fma(c1, w, _v4_load(columns, first + 4))
            c2 = _v4_fma(c2, w, _v4_load(columns, first + 8))
            c3 = _v4_fma(c3, w, _v4_load(columns, first + 12))
        x, y, z = np.float64(vertices[v, 0]), np.float64(vertices[v, 1]), np.float64(vertices[v, 2])
        if not (
            _weights_ok(total, smallest, neg_tol, sum_tol) & (highest <= last) & _finite3(x, y, z)
        ):
            n_bad += 1
        moved = _v4_fma(_v4_fma(_v4_fma(c3, x, c0), y, c1), z, c2)
        deformed[v, 0] = _v4_lane(moved, 0)
        deformed[v, 1] = _v4_lane(moved, 1)
        deformed[v, 2] = _v4_lane(moved, 2)
        if with_normals:
            nx, ny, nz = normals[v, 0], normals[v, 1], normals[v, 2]
            if not _finite3(nx, ny, nz):
                n_bad += 1
            a00, a10, a20 = _v4_lane(c0, 0), _v4_lane(c0, 1), _v4_lane(c0, 2)
            a01, a11, a21 = _v4_lane(c1, 0), _v4_lane(c1, 1), _v4_lane(c1, 2)
            a02, a12, a22 = _v4_lane(c2, 0), _v4_lane(c2, 1), _v4_lane(c2, 2)
            # n' = cof(A) n = nx (c2 x c3) + ny (c3 x c1) + nz (c1 x c2), c_i the columns of A
            ox = nx * (a11 * a22 - a21 * a12) + ny * (a12 * a20 - a22 * a10)
            ox += nz * (a10 * a21 - a20 * a11)
            oy = nx * (a21 * a02 - a01 * a22) + ny * (a22 * a00 - a02 * a20)
            oy += nz * (a20 * a01 - a00 * a21)
            oz = nx * (a01 * a12 - a11 * a02) + ny * (a02 * a10 - a12 * a00)
            oz += nz * (a00 * a11 - a10 * a01)
            _unit_or_zero(deformed_normals, v, ox, oy, oz)  # 0: the blend flattens the surface
    return n_bad


@njit(cache=True, fastmath=_FMA)
def _pivot_signs(dual_quaternions):
    """``signs[p, a]`` = -1 where bone ``a``'s real part points away from bone ``p``'s, else +1.

    ``q`` and ``-q`` are one motion: blended around a vertex whose main bone is ``p``, bone ``a``
    enters with the sign that puts it on ``p``'s side (the table is symmetric). One
    ``(n_bones, n_bones)`` table per frame replaces a 4-term dot product per influence and vertex.
    """
    n_bones = dual_quaternions.shape[0]
    signs = np.empty((n_bones, n_bones))
    for p in range(n_bones):
        qp = dual_quaternions[p]
        for a in range(n_bones):
            qa = dual_quaternions[a]
            dot = qa[0] * qp[0] + qa[1] * qp[1] + qa[2] * qp[2] + qa[3] * qp[3]
            signs[p, a] = -1.0 if dot < 0.0 else 1.0
    return signs


@njit(cache=True, fastmath=_FMA)
def _transitive_signs(signs):
    """``table[r, p]``: whether ``signs[p, b] == signs[p, r] * signs[r, b]`` for every bone ``b``.

    Where it holds, a vertex may blend its bones on the side of bone ``r`` and learn its pivot
    ``p`` on the way: the sum is ``signs[p, r]`` times the pivot's sum, the same motion (every
    formula after the blend is quadratic in it), bit for bit. One ``(n_bones, n_bones)`` table per
    frame; it holds everywhere unless two bones' rotations differ by more than 180 degrees.
    """
    n_bones = signs.shape[0]
    table = np.empty((n_bones, n_bones), dtype=np.bool_)
    for r in range(n_bones):
        for p in range(n_bones):
            holds = True
            for b in range(n_bones):
                if signs[p, b] != signs[p, r] * signs[r, b]:
                    holds = False
            table[r, p] = holds
    return table


@njit(cache=True, fastmath=_FMA)
def _one_side(dual_quaternions):
    """The frame's side: ``(signs, aligned, consistent, track)``, once per frame.

    ``signs`` is `_pivot_signs`; the reference bone ``r`` is the one whose row of
    `_transitive_signs` holds for the most pivots (the first such); ``aligned[b]`` =
    ``signs[r, b] * dual_quaternions[b]`` (every bone on ``r``'s side, exactly: a sign flip);
    ``consistent[p]`` = ``table[r, p]``, whether a vertex with pivot ``p`` may keep the sum on
    ``r``'s side; ``track`` = whether some pivot may not (then each vertex finds its pivot).
    """
    signs = _pivot_signs(dual_quaternions)
    table = _transitive_signs(signs)
    n_bones = signs.shape[0]
    ref, most = 0, -1
    for r in range(n_bones):
        count = 0
        for p in range(n_bones):
            count += table[r, p]
        if count > most:
            ref, most = r, count
    aligned = np.empty((n_bones, 8))
    for b in range(n_bones):
        for c in range(8):
            aligned[b, c] = signs[ref, b] * dual_quaternions[b, c]
    return signs, aligned, table[ref].copy(), most < n_bones


#: Vertices per block of the DQS kernel: its blended dual quaternions (8 float64 each) stay in
#: the L1 cache between the two passes.
_BLOCK = 256


@njit(cache=True, fastmath=_FMA)
def _dqs_blend(start, stop, arrays, sides, blended, neg_tol, sum_tol, pivots):
    """Check and blend the influences of vertices ``start:stop``; the number of bad rows.

    ``arrays`` = ``(vertices, bone_indices, bone_weights, dual_quaternions, normals)``, ``sides``
    = `_one_side`'s. Writes ``blended[8 i : 8 i + 8]``, the sum ``b`` of vertex ``start + i``
    (zero for a bad row, whose result the caller drops). One pass over the influences checks them
    and blends on the reference bone's side; where the vertex's pivot (the first slot with the
    largest weight, np.argmax's choice) is not `consistent` with it, a second pass blends again on
    the pivot's side. ``pivots`` (a literal True or False: one compiled version each) is
    `_one_side`'s ``track``, whether the pivots are needed at all.
    """
    vertices, bone_indices, bone_weights, dual_quaternions, normals = arrays
    signs, aligned, consistent, _ = sides
    k = bone_indices.shape[1]
    last = np.uint64(aligned.shape[0] - 1)
    with_normals = normals.shape[0] > 0
    n_bad = 0
    for v in range(start, stop):
        p, best = np.uint64(0), -np.inf
        total, smallest, highest = 0.0, np.inf, np.uint64(0)
        real = dual = _v4_zero()
        for j in range(k):
            w = np.float64(bone_weights[v, j])
            unsigned, b = _bone(bone_indices[v, j], last)
            total += w
            smallest = min(smallest, w)
            highest = max(highest, unsigned)
            if pivots:
                better = w > best
                best = w if better else best
                p = b if better else p
            real = _v4_fma(real, w, _v4_load(aligned, 8 * b))
            dual = _v4_fma(dual, w, _v4_load(aligned, 8 * b + 4))
        ok = _weights_ok(total, smallest, neg_tol, sum_tol) & (highest <= last)
        ok &= _finite3(vertices[v, 0], vertices[v, 1], vertices[v, 2])
        if with_normals:
            ok &= _finite3(normals[v, 0], normals[v, 1], normals[v, 2])
        if not ok:
            n_bad += 1
            real = dual = _v4_zero()
        elif pivots and not consistent[p]:  # q and -q are one motion: blend on the pivot's side
            real = dual = _v4_zero()
            for j in range(k):
                b = bone_indices[v, j]
                w_p = np.float64(bone_weights[v, j]) * signs[p, b]
                real = _v4_fma(real, w_p, _v4_load(dual_quaternions, 8 * b))
                dual = _v4_fma(dual, w_p, _v4_load(dual_quaternions, 8 * b + 4))
        _v4_store(blended, 8 * (v - start), real)
        _v4_store(blended, 8 * (v - start) + 4, dual)
    return n_bad


@njit(cache=True, fastmath=_FMA, error_model="numpy")
def _dqs_move(blended, points, out, rigid):
    """``out[i] = R_i points[i] (+ t_i if rigid, else normalised)`` from the sums ``blended``.

    ``points`` and ``out`` are flat (``3 n``, C order), so that LLVM vectorises the loop over the
    vertices (4 at a time with AVX2: no branch, no division check, interleaved loads and stores).
    With ``c = b / |b_0|`` and ``c_0 = (w, u)``, rotating ``p`` is ``p + 2 w (u x p) + 2 u x (u x
    p)`` and the translation ``t = vec(2 c_eps c_0^*)``; written with ``b`` itself (``e = (b_4,
    b_5, b_6, b_7)``, ``r = (b_1, b_2, b_3)``) both are quadratic in ``b``, scaled by ``s = 2 /
    |b_0|^2``: no square root. ``|b_0| > 0``: every bone has a positive dot product with the
    pivot. For normals (``rigid`` False), the rotated vector divided by its length, 0 if it is 0.
    """
    for i in range(len(out) // 3):
        b0, b1, b2, b3 = blended[8 * i], blended[8 * i + 1], blended[8 * i + 2], blended[8 * i + 3]
        x = np.float64(points[3 * i])
        y = np.float64(points[3 * i + 1])
        z = np.float64(points[3 * i + 2])
        s = 2.0 / (b0 * b0 + b1 * b1 + b2 * b2 + b3 * b3)
        sw = s * b0
        ux, uy, uz = b2 * z - b3 * y, b3 * x - b1 * z, b1 * y - b2 * x  # r x p
        vx, vy, vz = b2 * uz - b3 * uy, b3 * ux - b1 * uz, b1 * uy - b2 * ux  # r x (r x p)
        ox = x + (sw * ux + s * vx)
        oy = y + (sw * uy + s * vy)
        oz = z + (sw * uz + s * vz)
        if rigid:
            b4, b5 = blended[8 * i + 4], blended[8 * i + 5]
            b6, b7 = blended[8 * i + 6], blended[8 * i + 7]
            ox += s * (b0 * b5 - b4 * b1 + (b2 * b7 - b3 * b6))
            oy += s * (b0 * b6 - b4 * b2 + (b3 * b5 - b1 * b7))
            oz += s * (b0 * b7 - b4 * b3 + (b1 * b6 - b2 * b5))
        else:  # a zero normal stays zero
            norm = np.sqrt(ox * ox + oy * oy + oz * oz)
            inv = 1.0 / norm if norm > 0.0 else 0.0
            ox, oy, oz = ox * inv, oy * inv, oz * inv
        out[3 * i] = ox
        out[3 * i + 1] = oy
        out[3 * i + 2] = oz


@njit(cache=True, parallel=True, fastmath=_FMA)
def _dual_quaternion_skinning(
    vertices,
    bone_indices,
    bone_weights,
    dual_quaternions,
    normals,
    deformed,
    deformed_normals,
    neg_tol,
    sum_tol,
):
    """Fused DQS, by blocks of `_BLOCK` vertices: gather k unit dual quaternions on one side,
    blend (`_dqs_blend`), normalise and move the points (``R x + t``) and the normals (``R n``,
    `_dqs_move`), ``R`` applied with the quaternion rotation formula.

    ``dual_quaternions`` is ``(n_bones, 8)`` C-contiguous float64, ``[real (w, x, y, z), dual (w,
    x, y, z)]``; the other arguments and the result are as in `_linear_blend_skinning`. The sides
    (`_one_side`) are found once per frame; the blocks are spread over the threads.
    """
    n_vertices = bone_indices.shape[0]
    sides = _one_side(dual_quaternions)
    arrays = (vertices, bone_indices, bone_weights, dual_quaternions, normals)
    points, moved = vertices.reshape(-1), deformed.reshape(-1)
    directions, turned = normals.reshape(-1), deformed_normals.reshape(-1)
    with_normals = normals.shape[0] > 0
    n_bad = 0
    for block in prange((n_vertices + _BLOCK - 1) // _BLOCK):
        start = block * _BLOCK
        stop = min(start + _BLOCK, n_vertices)
        blended = np.empty(8 * (stop - start))
        if sides[3]:  # a literal: the blend without pivots compiles without their code
            n_bad += _dqs_blend(start, stop, arrays, sides, blended, neg_tol, sum_tol, True)
        else:
            n_bad += _dqs_blend(start, stop, arrays, sides, blended, neg_tol, sum_tol, False)
        _dqs_move(blended, points[3 * start : 3 * stop], moved[3 * start : 3 * stop], True)
        if with_normals:
            _dqs_move(
                blended, directions[3 * start : 3 * stop], turned[3 * start : 3 * stop], False
            )
    return n_bad


def _on_threads(kernel, n_vertices, *args):
    """``kernel(*args)``, on one thread below `PARALLEL_MIN_VERTICES` vertices.

    numba's thread count belongs to the calling thread; it is lowered for this call only, and
    never raised above what the user set (``numba.set_num_threads``, ``NUMBA_NUM_THREADS``).
    """
    if n_vertices >= PARALLEL_MIN_VERTICES:
        return kernel(*args)
    before = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        return kernel(*args)
    finally:
        numba.set_num_threads(before)


# ----------------------------------------------------------------------------------------------
# the glue: the public functions' arguments in, the kernels' arrays out
# ----------------------------------------------------------------------------------------------

# The dtypes the kernels read as they are (numba compiles one specialisation per combination, on
# first use, cached on disk): anything else goes through the validators, which convert it.
_FLOATS = (np.dtype(np.float64), np.dtype(np.float32))
_INTS = (np.dtype(np.int64), np.dtype(np.int32))
_TOLERANCES = (WEIGHT_NEG_TOL, WEIGHT_SUM_TOL)


def _plain(value, dtypes, n_columns=None):
    """``value`` itself when it is a C-contiguous 2-d array of one of ``dtypes``, else None.

    The kernels only read their inputs, so such an array needs no copy; anything else (lists,
    other dtypes or layouts, wrong dimensions) goes through the readable validators.
    """
    if (
        isinstance(value, np.ndarray)
        and value.dtype in dtypes
        and value.ndim == 2
        and (n_columns is None or value.shape[1] == n_columns)
        and value.flags.c_contiguous
    ):
        return value
    return None


def _kernel_arrays(vertices, weights, normals, n_bones):
    """``(vertices, bone_indices, bone_weights, normals, n_bad)`` for a kernel, or None.

    None when an array is not `_plain` or the shapes disagree (the validators' results always
    fit). Dense weights become the sparse layout with ``k`` = the largest number of non-zero
    weights in a row (at most ``n_bones``): nothing is dropped, so both paths compute the same sums.
    """
    v = _plain(vertices, _FLOATS, 3)
    if v is None:
        return None
    n = len(v)
    # no normals: an empty array of the vertices' dtype (one specialisation with and without)
    nrm = np.zeros((0, 3), v.dtype) if normals is None else _plain(normals, _FLOATS, 3)
    if nrm is None or (normals is not None and len(nrm) != n):
        return None
    n_bad = 0
    if isinstance(weights, tuple):
        if len(weights) != 2:
            return None
        idx, w = _plain(weights[0], _INTS), _plain(weights[1], _FLOATS)
        if idx is None or w is None or idx.shape != w.shape or len(w) != n:
            return None
    else:
        dense = _plain(weights, _FLOATS)
        if dense is None or dense.shape != (n, n_bones):
            return None
        n_influences, n_bad = _on_threads(
            _count_influences, n, dense, WEIGHT_NEG_TOL, WEIGHT_SUM_TOL
        )
        k = max(1, int(n_influences.max())) if n else 1
        idx, w = _on_threads(_compact_weights, n, dense, k)
    return v, idx, w, nrm, n_bad


def _validated(vertices, weights, normals, n_bones):
    """The numpy path's checks after the bones', in its order: validated copies, or its error."""
    vertices = as_points(vertices)
    weights = validate_weights(weights, n_vertices=len(vertices), n_bones=n_bones)
    if normals is not None:
        normals = as_points(normals, "normals", sizes={"n_vertices": len(vertices)})
    return vertices, weights, normals


def _skin(kernel, bones, vertices, weights, normals):
    """Run ``kernel``; None when a row fails its checks (the numpy path then says which).

    Inputs the kernels cannot read as they are go through the numpy path's validators first, which
    convert them or raise its error.
    """
    arrays = _kernel_arrays(vertices, weights, normals, len(bones))
    if arrays is None:  # lists, other dtypes or layouts, wrong shapes: convert, or raise
        arrays = _kernel_arrays(*_validated(vertices, weights, normals, len(bones)), len(bones))
    v, idx, w, nrm, n_bad = arrays
    if n_bad or len(bones) == 0:  # no bone for the kernels to clamp a read into: numpy says why
        return None
    # numpy allocates the results (it asks for transparent huge pages on large blocks where the
    # system allows them)
    deformed = np.empty((len(v), 3))
    deformed_normals = np.empty((len(nrm), 3))
    n_bad = _on_threads(
        kernel, len(v), v, idx, w, bones, nrm, deformed, deformed_normals, *_TOLERANCES
    )
    if n_bad:
        return None
    if normals is None:
        return deformed
    return deformed, deformed_normals


def linear_blend_skinning(vertices, weights, transforms, *, normals=None):
    """`tpskin.linear_blend_skinning` on the fused kernel; None when a row fails a check."""
    transforms = as_transforms(transforms)  # the first check on both paths
    return _skin(_linear_blend_skinning, _lbs_columns(transforms), vertices, weights, normals)


def dual_quaternion_skinning(vertices, weights, dual_quaternions, *, normals=None):
    """`tpskin.dual_quaternion_skinning` on the fused kernel; None when a row fails a check.

    ``dual_quaternions``: the bones' unit dual quaternions ``(n_bones, 8)``, already validated by
    the caller (`tpskin.bone_dual_quaternions`).
    """
    dq = np.ascontiguousarray(as_array(dual_quaternions, "dual_quaternions", ("n_bones", 8)))
    return _skin(_dual_quaternion_skinning, dq, vertices, weights, normals)


def _lbs_columns(transforms):
    """``(n_bones, 4, 4)``: ``[b, c, :3]`` = column ``c`` of ``transforms[b, :3, :]``, ``[b, c, 3]`` = 0."""
    columns = np.zeros((len(transforms), 4, 4))
    columns[:, :, :3] = transforms[:, :3, :].transpose(0, 2, 1)
    return columns

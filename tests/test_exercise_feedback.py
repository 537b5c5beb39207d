"""Feedback that names the mistake: every exercise recognises typical wrong answers, never right ones.

Each exercise gets small wrong implementations, written the way a student would write them (one
slip each); the check must fail them and its diagnosis line (``↳ ...``) must say what the slip is.
The reference, and other correct answers (q for -q, triangles in another order), pass with no
diagnosis; no diagnosis fires on the expected result itself; hints never change a check's output.
"""

import contextlib
import copy
import io

import numpy as np
import pytest

import tpskin
import tpskin.exercises
from tpskin import checks
from tpskin.checks import check, hint, hint_text

ARROW = "↳ "


def diagnoses(name, func):
    """The diagnosis lines of a check of ``func``, and whether some case failed."""
    results = checks.run_cases(tpskin.exercises.get(name), func)
    failed = any(status == checks.FAIL for status, _, _ in results)
    found = [
        line.split(ARROW, 1)[1]
        for _, _, message in results
        for line in message.splitlines()
        if ARROW in line
    ]
    return failed, found


def printed(name, func):
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        check(name, func)
    return out.getvalue()


def _f(x):
    return np.asarray(x, dtype=float)


# ----------------------------------------------------------------------------- 00 triangle_area
def area(a, b, c, *, half=True, squared=False, vector=False):
    n = np.cross(_f(b) - _f(a), _f(c) - _f(a))
    if vector:
        return 0.5 * n
    length = float(n @ n) if squared else float(np.linalg.norm(n))
    return 0.5 * length if half else length


# ------------------------------------------------------------------------ 01 grid_triangulation
def grid(n_u, n_v, *, clockwise=False, one_based=False, by_columns=False, cells=None):
    faces = []
    n_i, n_j = cells if cells else (n_u - 1, n_v - 1)
    for i in range(n_i):
        for j in range(n_j):
            a = i + j * n_u if by_columns else i * n_v + j
            b = a + 1 if by_columns else a + n_v
            d = a + n_u if by_columns else a + 1
            c = b + (n_u if by_columns else 1)
            tris = [[a, c, b], [a, d, c]] if clockwise else [[a, b, c], [a, c, d]]
            faces += tris
    return np.array(faces) + (1 if one_based else 0)


# --------------------------------------------------------------------------- 01 read_off_simple
def read_off(path, *, start=4, index_shift=0, polygons="fan"):
    words, lines = [], []  # lines[k]: the line of words[k]
    with open(path) as file:
        for number, line in enumerate(file, start=1):
            words += line.split("#")[0].split()
            lines += [number] * (len(words) - len(lines))
    n_vertices, n_faces = int(words[1]), int(words[2])

    def enough(n):
        if position + n > len(words):
            raise ValueError(f"line {lines[-1]}: the file ends before the counts of line 2")

    position = start
    vertices = []
    for _ in range(n_vertices):
        enough(3)
        vertices.append([float(w) for w in words[position : position + 3]])
        position += 3
    faces = []
    for _ in range(n_faces):
        enough(1)
        size = int(words[position])
        enough(1 + size)
        p = [int(w) + index_shift for w in words[position + 1 : position + 1 + size]]
        position += 1 + size
        if polygons == "keep":
            faces.append(p)
        elif polygons == "strip":
            faces += [[p[k], p[k + 1], p[k + 2]] for k in range(size - 2)]
        else:
            faces += [[p[0], p[k], p[k + 1]] for k in range(1, size - 1)]
    return np.array(vertices), np.array(faces)


def read_off_trusting(path):
    """Reads what is there: every line of 3 numbers a vertex, any other a face; counts unread."""
    vertices, faces = [], []
    with open(path) as file:
        lines = [w for w in (line.split("#")[0].split() for line in file) if w][2:]
    for words in lines:
        if len(words) == 3:
            vertices.append([float(w) for w in words])
        else:
            p = [int(w) for w in words[1:]]
            faces += [[p[0], p[k], p[k + 1]] for k in range(1, len(p) - 1)]
    return np.array(vertices), np.array(faces)


# -------------------------------------------------------------------------- 01 write_off_simple
def write_off(path, vertices, faces, *, keyword="OFF", counts=3, sizes=True, index_shift=0):
    with open(path, "w") as file:
        if keyword:
            file.write(keyword + "\n")
        file.write(" ".join([str(len(vertices)), str(len(faces)), "0"][:counts]) + "\n")
        for v in vertices:
            file.write(" ".join(repr(float(x)) for x in v) + "\n")
        for f in faces:
            file.write(
                ("3 " if sizes else "") + " ".join(str(int(k) + index_shift) for k in f) + "\n"
            )


# ---------------------------------------------------------------------------------- 01 one_ring
def rings(faces, n_vertices, *, itself=False, one_way=False, whole_face=False, count=None):
    n = count(faces) if count else n_vertices
    neighbours = [set() for _ in range(n)]
    for face in faces:
        for i in range(len(face)):
            a, b = int(face[i]), int(face[(i + 1) % len(face)])
            neighbours[a].add(b)
            if not one_way:
                neighbours[b].add(a)
            if itself:
                neighbours[a].add(a)
            if whole_face:
                neighbours[a].update(int(k) for k in face if k != a)
    return [np.array(sorted(r), dtype=int) for r in neighbours]


# ------------------------------------------------------------------------------ 02 face_normals
def normals(vertices, faces, *, flip=False, unit=True, guard=True, whole_norm=False):
    v, f = _f(vertices), np.asarray(faces)
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    n = np.cross(c - a, b - a) if flip else np.cross(b - a, c - a)
    if not unit:
        return n
    if whole_norm:
        return n / np.linalg.norm(n)
    length = np.linalg.norm(n, axis=1, keepdims=True)
    if not guard:
        with np.errstate(invalid="ignore", divide="ignore"):
            return n / length
    return np.divide(n, length, out=np.zeros_like(n), where=length > 0)


# ----------------------------------------------------------------------- 02 vertex_normals_mean
def vertex_mean(vertices, faces, *, unit_faces=True, finish="norm", guard=True):
    n = normals(vertices, faces, unit=unit_faces)
    total = np.zeros((len(vertices), 3))
    count = np.zeros((len(vertices), 1))
    for i, face in enumerate(faces):
        for k in face:
            total[k] += n[i]
            count[k] += 1
    if finish == "none":
        return total
    if finish == "count":
        return np.divide(total, count, out=np.zeros_like(total), where=count > 0)
    length = np.linalg.norm(total, axis=1, keepdims=True)
    if not guard:
        with np.errstate(invalid="ignore", divide="ignore"):
            return total / length
    return np.divide(total, length, out=np.zeros_like(total), where=length > 0)


# --------------------------------------------------------------------------- 03 rotation_matrix
def rot(axis, angle, *, transpose=False, typo=False, normalise=True, degrees=False, swap=False):
    n = _f(axis)
    nx, ny, nz = n / np.linalg.norm(n) if normalise else n
    if degrees:
        angle = np.radians(angle)
    c, s = np.cos(angle), np.sin(angle)
    if swap:
        c, s = s, c
    C = 1 - c
    R = np.array(
        [
            [c + nx * nx * C, nx * ny * C - nz * s, nx * nz * C + ny * s],
            [nx * ny * C + nz * s, c + ny * ny * C, ny * nz * C - nx * s],
            [nx * nz * C - (nx if typo else ny) * s, ny * nz * C + nx * s, c + nz * nz * C],
        ]
    )
    return R.T if transpose else R


# ------------------------------------------------------------------------------ 03 rotate_about
def about(points, axis, angle, center, *, sub=1, add=1, rows_times_R=False, degrees=None):
    R = rot(axis, {None: angle, "in": np.radians(angle), "to": np.degrees(angle)}[degrees])
    x0 = _f(center)
    moved = _f(points) - sub * x0
    return (moved @ R if rows_times_R else moved @ R.T) + add * x0


# ------------------------------------------------------------------------------------- 03 slerp
def slerp(q0, q1, t, *, flip=True, lerp=False, normalise=True, double=False, guard=True):
    q0, q1 = _f(q0), _f(q1)
    d = np.dot(q0, q1)
    if flip and d < 0:
        q1, d = -q1, -d
    if lerp:
        q = (1 - t) * q0 + t * q1
        return q / np.linalg.norm(q) if normalise else q
    alpha = np.arccos(np.clip(d, -1, 1)) * (2 if double else 1)
    if guard and alpha < 1e-8:
        q = (1 - t) * q0 + t * q1
    else:
        with np.errstate(invalid="ignore", divide="ignore"):
            q = (np.sin((1 - t) * alpha) * q0 + np.sin(t * alpha) * q1) / np.sin(alpha)
    return q / np.linalg.norm(q) if normalise else q


# ------------------------------------------------------------------------------------- 04 twist
def twist(points, time, *, times_R=False, degrees=False, same_angle=False, into_points=False):
    points = _f(points)
    new = np.zeros_like(points)
    for k in range(len(points)):
        x = points[k]
        angle = (1 if same_angle else x[0]) * (180 if degrees else np.pi) * time
        R = tpskin.rotation_matrix([1, 0, 0], angle)
        if into_points:
            points[k] = R @ x
        else:
            new[k] = x @ R if times_R else R @ x
    return new


# ------------------------------------------------------------------------- 04 segment_transform
def segments(points, labels, transforms, *, skip_unlabelled=True, w=1.0, rows=False):
    new = np.array(points, dtype=float)
    for i in range(len(new)):
        if labels[i] >= 0 or not skip_unlabelled:
            M = transforms[labels[i]]
            if rows:
                new[i] = new[i] @ M[:3, :3] + M[:3, 3]
            else:
                new[i] = (M @ np.append(new[i], w))[:3]
    return new


# ------------------------------------------------------------------------ 05 forward_kinematics
def fk(parents, local_frames, local_rotations, *, order="LR", parent=True, root="eye", tr=False):
    n = len(parents)
    world = np.zeros((n, 4, 4))
    for i in range(n):
        R4 = np.eye(4)
        R4[:3, :3] = local_rotations[i].T if tr else local_rotations[i]
        if parents[i] == -1:
            frame = np.eye(4) if root == "eye" else world[parents[i]]
        else:
            frame = world[parents[i]] if parent else np.eye(4)
        L = local_frames[i]
        world[i] = {"LR": frame @ L @ R4, "RL": frame @ R4 @ L, "reversed": R4 @ L @ frame}[order]
    return world


def fk_skinning(parents, local_frames, local_rotations):
    """The lecture's product ∏ M_k R_k M_k^-1 instead of the frames."""
    world = fk(parents, local_frames, local_rotations)
    bind = fk(parents, local_frames, np.tile(np.eye(3), (len(parents), 1, 1)))
    return world @ np.linalg.inv(bind)


# --------------------------------------------------------------------------- 05 pose_transforms
def poses(parents, bind_frames, rotations, *, order="chain", inverse="right", tr=False):
    """The lecture's T_i = prod M_k R_k M_k^-1, written over the chain of each joint."""
    n = len(parents)
    T = np.zeros((n, 4, 4))
    for i in range(n):
        chain, k = [], i
        while k >= 0:
            chain.insert(0, k)
            k = parents[k]
        if order == "index":
            chain = list(range(i + 1))
        elif order == "reversed":
            chain = chain[::-1]
        T[i] = np.eye(4)
        for k in chain:
            R = np.eye(4)
            R[:3, :3] = rotations[k].T if tr else rotations[k]
            M, M_inv = bind_frames[k], np.linalg.inv(bind_frames[k])
            factor = {"right": M @ R @ M_inv, "left": M_inv @ R @ M, "none": M @ R}[inverse]
            T[i] = T[i] @ factor
    return T


def poses_from_frames(parents, bind_frames, rotations):
    """Another right answer: T_i = S_parent M_i R_i M_i^-1, parents first (no chain to build)."""
    T = []
    for i, p in enumerate(parents):
        R = np.eye(4)
        R[:3, :3] = rotations[i]
        factor = bind_frames[i] @ R @ np.linalg.inv(bind_frames[i])
        T.append(factor if p < 0 else T[p] @ factor)
    return np.array(T)


# ---------------------------------------------------------------------------- 05 rigid_skinning
def rigid(vertices, labels, frames, bind_frames, *, bind="inverse", order="TB", w=1.0):
    deformed = np.zeros((len(vertices), 3))
    for k in range(len(vertices)):
        b = labels[k]
        T = frames[b]
        B = {"inverse": np.linalg.inv(bind_frames[b]), "none": np.eye(4), "as is": bind_frames[b]}
        M = T @ B[bind] if order == "TB" else B[bind] @ T
        deformed[k] = (M @ np.append(vertices[k], w))[:3]
    return deformed


# -------------------------------------------------------------------- 06 point_segment_distance
def distance(points, a, b, *, low=0.0, high=1.0, by_length=False, plus_a=True, root=True):
    points, a, b = (_f(p) for p in (points, a, b))
    u1, u2 = points - a, b - a
    rho = u1 @ u2 / (np.linalg.norm(u2) if by_length else u2 @ u2)
    rho = np.clip(rho, low, high)
    closest = (a if plus_a else 0) + rho[:, None] * u2
    d2 = np.sum((points - closest) ** 2, axis=1)
    return np.sqrt(d2) if root else d2


# -------------------------------------------------------------------------- 06 skinning_weights
def weights(
    points,
    segs,
    power=1.0,
    epsilon=1e-6,
    *,
    normalise=True,
    eps=True,
    use_power=True,
    inverse=True,
    eps_outside=False,
):
    d = np.stack([tpskin.point_segment_distance(points, a, b) for a, b in segs], axis=1)
    p = power if use_power else 1.0
    with np.errstate(divide="ignore", invalid="ignore"):
        if not inverse:
            alpha = d + epsilon
        elif eps_outside:
            alpha = 1.0 / (d**p + epsilon)
        else:
            alpha = 1.0 / (d + (epsilon if eps else 0.0)) ** p
        return alpha / alpha.sum(axis=1, keepdims=True) if normalise else alpha


# --------------------------------------------------------------------- 06 linear_blend_skinning
def lbs(vertices, w, transforms, *, main_only=False, point_w=1.0, rows=False, row_point=False):
    vertices = _f(vertices)
    if isinstance(w, tuple):
        idx, ww = w
    else:
        ww = _f(w)
        idx = np.tile(np.arange(ww.shape[1]), (len(vertices), 1))
    out = np.zeros((len(vertices), 3))
    for k in range(len(vertices)):
        D = np.zeros((4, 4))
        pairs = list(zip(idx[k], ww[k], strict=True))
        if main_only:
            bone, _ = max(pairs, key=lambda p: p[1])
            pairs = [(bone, 1.0)]
        for bone, weight in pairs:
            D += weight * transforms[bone]
        if rows:
            out[k] = vertices[k] @ D[:3, :3] + D[:3, 3]
        elif row_point:  # [x, 1] @ D
            out[k] = (np.append(vertices[k], 1.0) @ D)[:3]
        else:
            out[k] = (D @ np.append(vertices[k], point_w))[:3]
    return out


# ------------------------------------------------------------ 07 enclosed_volume / ring_radius
def volume(vertices, faces, *, scale=1 / 6, absolute=False, swap=False, last=False, each=False):
    v, total, terms = _f(vertices), 0.0, []
    for i, j, k in np.asarray(faces):
        a, b, c = (v[j], v[i], v[k]) if swap else (v[i], v[j], v[k])
        term = float(a @ np.cross(b, c)) * scale
        term = abs(term) if absolute else term
        terms.append(term)
        total = term if last else total + term
    return np.array(terms) if each else total


def surface_area(vertices, faces):
    v, f = _f(vertices), np.asarray(faces)
    return 0.5 * float(
        np.linalg.norm(np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]]), axis=1).sum()
    )


def radius(vertices, ring, *, center, axis=None, how="mean", sub=True, project=True, unit=True):
    offsets = _f(vertices)[np.asarray(ring)] - (_f(center) if sub else 0.0)
    if axis is not None and project:
        n = _f(axis) / (np.linalg.norm(axis) if unit else 1.0)
        offsets = offsets - np.outer(offsets @ n, n)
    if how == "centroid":
        return float(np.linalg.norm(offsets.mean(axis=0)))
    d = np.linalg.norm(offsets, axis=1)
    return float(d.max() if how == "max" else d.mean())


# ---------------------------------------------------------------- 08 rigid_log / rigid_exp
def _K(v):
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def _V(omega, *, transpose=False):
    phi = np.linalg.norm(omega)
    if phi < 1e-8:
        return np.eye(3)
    K = _K(omega) * (-1 if transpose else 1)
    return np.eye(3) + (1 - np.cos(phi)) / phi**2 * K + (phi - np.sin(phi)) / phi**3 * K @ K


def twist_log(M, *, rho="solve", degrees=False, unit_axis=False):
    M = _f(M)
    cos_phi = np.clip((np.trace(M[:3, :3]) - 1) / 2, -1, 1)
    axial = np.array([M[2, 1] - M[1, 2], M[0, 2] - M[2, 0], M[1, 0] - M[0, 1]]) / 2
    phi = float(np.arctan2(np.linalg.norm(axial), cos_phi))
    if phi > np.pi - 1e-3:  # near a half turn: the axis from the symmetric part
        S = (M[:3, :3] + np.eye(3)) / 2
        n = S[np.argmax(np.diag(S))]
        n = n / np.linalg.norm(n)
        n = n if n @ axial >= 0 else -n
    else:
        n = axial / np.sin(phi) if phi > 1e-12 else np.zeros(3)
    omega = phi * n
    t = M[:3, 3]
    rhos = {
        "solve": lambda: np.linalg.solve(_V(omega), t),
        "t": lambda: t,
        "V": lambda: _V(omega) @ t,
    }
    out_rho = rhos[rho]()
    if degrees:
        omega = np.degrees(phi) * n
    if unit_axis:
        omega = n
    return np.concatenate([omega, out_rho])


def twist_exp(xi, *, rho_is_t=False, transpose_v=False, sign=1.0, series=True):
    xi = _f(xi)
    omega, rho = xi[:3], xi[3:]
    phi = np.linalg.norm(omega)
    K = sign * _K(omega)
    if phi < 1e-6 and series:
        a, b = 1 - phi**2 / 6, 0.5 - phi**2 / 24
    else:
        with np.errstate(invalid="ignore", divide="ignore"):
            a, b = np.sin(phi) / phi, (1 - np.cos(phi)) / phi**2
    M = np.eye(4)
    M[:3, :3] = np.eye(3) + a * K + b * K @ K
    M[:3, 3] = rho if rho_is_t else _V(omega, transpose=transpose_v) @ rho
    if not series and phi < 1e-6:
        M[:3, 3] = np.nan if phi == 0 else M[:3, 3]
    return M


# ------------------------------------------------------------- 08 quaternion_blend_skinning
def qbs(vertices, weights, transforms, *, align=True, translations=True, main_t=False):
    x, T = _f(vertices), _f(transforms)
    w = tpskin.to_dense(weights, len(T)) if isinstance(weights, tuple) else _f(weights)
    q = tpskin.quaternion_from_matrix(T)
    out = np.zeros_like(x)
    for v in range(len(x)):
        main = np.argmax(w[v])
        blended = np.zeros(4)
        for k in range(len(T)):
            s = -1.0 if align and q[k] @ q[main] < 0 else 1.0
            blended += w[v, k] * s * q[k]
        t = T[main, :3, 3] if main_t else w[v] @ T[:, :3, 3]
        out[v] = tpskin.quaternion_to_matrix(blended) @ x[v] + (t if translations else 0.0)
    return out


# ---------------------------------------------------------------------- 08 geodesic_distance
def geodesic(vertices, faces, sources, *, lengths=True, euclid=False, first_only=False):
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    v = _f(vertices)
    sources = np.atleast_1d(sources)
    if first_only:
        sources = sources[:1]
    if euclid:
        return np.linalg.norm(v[:, None] - v[sources][None], axis=2).min(axis=1)
    e = tpskin.unique_edges(faces, len(v))
    d = np.linalg.norm(v[e[:, 0]] - v[e[:, 1]], axis=1) if lengths else np.ones(len(e))
    graph = coo_matrix((d, (e[:, 0], e[:, 1])), shape=(len(v), len(v)))
    return dijkstra(graph, directed=False, indices=sources, min_only=True)


# --------------------------------------------------------------------- 08 dual_quaternion_blend
def dq_blend(w, dq, *, flip=True, divide="real", dual_too=True, pivot_bone=None):
    w, dq = _f(w), _f(dq)
    main = np.argmax(w, axis=1) if pivot_bone is None else np.full(len(w), pivot_bone)
    pivot = dq[main, :4]
    b = np.zeros((len(w), 8))
    for k in range(len(dq)):
        s = np.where(pivot @ dq[k, :4] < 0, -1.0, 1.0) if flip else 1.0
        b += (s * w[:, k])[:, None] * dq[k]
    if divide is None:
        return b
    norm = np.linalg.norm(b[:, :4] if divide == "real" else b, axis=1, keepdims=True)
    if not dual_too:
        b[:, :4] /= norm
        return b
    return b / norm


# ---------------------------------------------------------- 08 interpolate_channel / _rotation
def key_search(times, t, *, clamp=True, late=False, early=False, seconds=False):
    """The keys k, k + 1 around t and u, as a student's loop finds them (with one slip each)."""
    times = [float(x) for x in times]
    if clamp:
        t = min(max(t, times[0]), times[-1])
    k = 0
    while k < len(times) - 2 and t > times[k + 1]:
        k += 1
    if late:  # stops at the first key at or after t, and blends from there
        k = next((i for i, x in enumerate(times) if x >= t), len(times) - 2)
        k = min(k, len(times) - 2)
    if early:
        k = max(k - 1, 0)
    u = t - times[k] if seconds else (t - times[k]) / (times[k + 1] - times[k])
    return k, u


def channel(times, values, t, *, step=False, swap=False, degrees=False, **search):
    k, u = key_search(times, t, **search)
    if step:
        return float(values[k])
    if swap:
        u = 1 - u
    v = (1 - u) * values[k] + u * values[k + 1]
    return float(np.degrees(v) if degrees else v)


def rotation_channel(times, quaternions, t, *, how="slerp", flip=True, degrees=False, **search):
    q = _f(quaternions)
    k, u = key_search(times, t, **search)
    if how == "slerp" and degrees:
        q0, q1 = q[k], q[k + 1]
        if q0 @ q1 < 0:
            q1 = -q1
        alpha = np.degrees(np.arccos(np.clip(q0 @ q1, -1, 1)))
        out = (np.sin((1 - u) * alpha) * q0 + np.sin(u * alpha) * q1) / np.sin(alpha)
        return out / np.linalg.norm(out)
    if how == "slerp":
        return slerp(q[k], q[k + 1], u, flip=flip)
    return slerp(q[k], q[k + 1], u, lerp=True, normalise=how == "nlerp")


def test_swapped_u_is_not_blamed_on_step_interpolation():
    """At u = 1 (t on the last key) u and 1 - u swapped gives values[k], as STEP does: one line says
    both; between keys each slip gets its own diagnosis."""
    failed, swapped = diagnoses(
        "interpolate_channel", lambda ts, v, t: channel(ts, v, t, swap=True)
    )
    assert failed and any("swapped" in line for line in swapped)
    assert not any("(STEP interpolation)" in line for line in swapped), swapped
    failed, step = diagnoses("interpolate_channel", lambda ts, v, t: channel(ts, v, t, step=True))
    assert failed and any("(STEP interpolation)" in line for line in step)
    assert all("(STEP interpolation)" in line or "u = 1" in line for line in step), step


@pytest.mark.parametrize(
    ("name", "wrong", "says"),
    [
        (
            "rigid_skinning",
            lambda v, lab, T, B: rigid(v, lab, T, B, w=0.0),
            "translation is missing",
        ),
        ("linear_blend_skinning", lambda v, w, T: lbs(v, w, T, row_point=True), "[x, 1] @ D"),
        ("rotate_about", lambda p, n, a, c: about(p, n, a, c, degrees="in"), "as if in degrees"),
    ],
)
def test_every_failing_case_of_these_slips_names_the_slip(name, wrong, says):
    """A walkthrough found each named in one failing case of three (or never): every one now."""
    results = checks.run_cases(tpskin.exercises.get(name), wrong)
    failing = [message for status, _, message in results if status == checks.FAIL]
    assert len(failing) >= 2
    for message in failing:
        assert ARROW in message and says in message.split(ARROW, 1)[1], (name, message)


def test_the_first_hint_of_linear_blend_skinning_is_the_formula_not_the_weight_layouts():
    steps = tpskin.exercises.get("linear_blend_skinning").hint_steps
    assert "D @ [x, y, z, 1]" in steps[0] and "layout" not in steps[0] and "layout" in steps[1]


def test_the_first_hint_of_interpolate_channel_is_a_nudge_not_the_loop():
    steps = tpskin.exercises.get("interpolate_channel").hint_steps
    assert "while" not in steps[0] and "min(max(" not in steps[0] and len(steps) >= 3


# ------------------------------------------------------------------------------- 09 blend_shapes
def blend(base, targets, weights, *, deltas=True, with_base=True, normalise=False):
    base, targets, weights = _f(base), _f(targets), _f(weights)
    if normalise:
        weights = weights / weights.sum()
    out = base.copy() if with_base else np.zeros_like(base)
    for w, t in zip(weights, targets, strict=True):
        out += w * ((t - base) if deltas else t)
    return out


# ---------------------------------------------------------------------------------------- 09 ffd
def free_form(points, lattice, lower, upper, *, local=True, binomial=True, swapped=False):
    from math import comb

    points, lattice = _f(points), _f(lattice)
    s = (points - _f(lower)) / (_f(upper) - _f(lower)) if local else points
    out = np.zeros_like(points)
    nx, ny, nz = (n - 1 for n in lattice.shape[:3])

    def b(n, i, x):
        c = comb(n, i) if binomial else 1
        return c * (x ** (n - i) * (1 - x) ** i if swapped else x**i * (1 - x) ** (n - i))

    for i in range(nx + 1):
        for j in range(ny + 1):
            for k in range(nz + 1):
                weight = b(nx, i, s[:, 0]) * b(ny, j, s[:, 1]) * b(nz, k, s[:, 2])
                out += weight[:, None] * lattice[i, j, k]
    return out


# ------------------------------------------------------------------------------ 11 pose_character
def pose(
    vertices,
    weights,
    parents,
    bind_frames,
    rotations,
    method="lbs",
    *,
    always_lbs=False,
    frames=False,
    world_axes=False,
    child_first=False,
    via_fk=False,
):
    """The TP's pipeline as a student writes it: the lecture's product, then LBS or DQS."""
    M = np.array(bind_frames, dtype=float)
    if world_axes:
        M[:, :3, :3] = np.eye(3)
    S = np.zeros((len(parents), 4, 4))
    for i, p in enumerate(parents):
        R = np.eye(4)
        R[:3, :3] = rotations[i]
        factor = M[i] @ R @ np.linalg.inv(M[i])
        parent = np.eye(4) if p < 0 else S[p]
        S[i] = factor @ parent if child_first else parent @ factor
    if via_fk:  # another right way: the frames T_i(t) by forward kinematics, then T_i(t) T_i(0)^-1
        local = np.array(
            [M[i] if p < 0 else np.linalg.inv(M[p]) @ M[i] for i, p in enumerate(parents)]
        )
        S = tpskin.forward_kinematics(parents, local, rotations) @ np.linalg.inv(M)
    if frames:
        S = S @ M
    if method == "lbs" or always_lbs:
        return tpskin.linear_blend_skinning(vertices, weights, S)
    if isinstance(weights, tuple):
        weights = tpskin.to_dense(weights, len(parents))
    dq = tpskin.dual_quaternion_from_transform(S)
    return tpskin.dual_quaternion_transform_points(dq_blend(weights, dq), vertices)


WRONG = [
    ("triangle_area", lambda a, b, c: area(a, b, c, half=False), "twice the area"),
    ("triangle_area", lambda a, b, c: area(a, b, c, squared=True), "squared length"),
    ("triangle_area", lambda a, b, c: area(a, b, c, vector=True), "the vector (b − a) × (c − a)"),
    ("grid_triangulation", lambda u, v: grid(u, v, clockwise=True), "turns clockwise"),
    ("grid_triangulation", lambda u, v: grid(u, v, one_based=True), "start at 1"),
    ("grid_triangulation", lambda u, v: grid(u, v, by_columns=True), "column by column"),
    ("grid_triangulation", lambda u, v: grid(u, v, cells=(u, v - 1)), "off by one"),
    ("read_off_simple", lambda p: read_off(p, start=3), "one word too early"),
    ("read_off_simple", lambda p: read_off(p, index_shift=-1), "OFF counts vertices from 0"),
    ("read_off_simple", lambda p: read_off(p, polygons="keep"), "one row per polygon"),
    ("read_off_simple", lambda p: read_off(p, polygons="strip"), "a strip, not a fan"),
    ("read_off_simple", read_off_trusting, "without checking the counts"),
    (
        "write_off_simple",
        lambda p, v, f: write_off(p, v, f, keyword=""),
        "starts with the word OFF",
    ),
    ("write_off_simple", lambda p, v, f: write_off(p, v, f, sizes=False), "'3 a b c'"),
    ("write_off_simple", lambda p, v, f: write_off(p, v, f, index_shift=1), "written from 1"),
    ("one_ring", lambda f, n: rings(f, n, itself=True), "its own ring"),
    ("one_ring", lambda f, n: rings(f, n, one_way=True), "only the next vertex"),
    ("one_ring", lambda f, n: rings(f, n, whole_face=True), "opposite corners"),
    (
        "one_ring",
        lambda f, n: rings(f, n, count=lambda fs: 1 + max(int(k) for x in fs for k in x)),
        "use n_vertices",
    ),
    ("face_normals", lambda v, f: normals(v, f, flip=True), "points the other way"),
    ("face_normals", lambda v, f: normals(v, f, unit=False), "not 1: divide each normal"),
    ("face_normals", lambda v, f: normals(v, f, guard=False), "NaN where the answer is the zero"),
    ("face_normals", lambda v, f: normals(v, f, whole_norm=True), "norm of the whole array"),
    ("vertex_normals_mean", lambda v, f: vertex_mean(v, f, unit_faces=False), "area-weighted"),
    ("vertex_normals_mean", lambda v, f: vertex_mean(v, f, finish="none"), "sum of the face"),
    ("vertex_normals_mean", lambda v, f: vertex_mean(v, f, finish="count"), "the average"),
    ("vertex_normals_mean", lambda v, f: vertex_mean(v, f, guard=False), "NaN where"),
    ("rotation_matrix", lambda n, a: rot(n, a, transpose=True), "R transposed"),
    ("rotation_matrix", lambda n, a: rot(n, a, typo=True), "the slide's typo"),
    ("rotation_matrix", lambda n, a: rot(n, a, normalise=False), "axis is not normalised"),
    ("rotation_matrix", lambda n, a: rot(n, a, degrees=True), "as if in degrees"),
    ("rotation_matrix", lambda n, a: rot(n, a, swap=True), "cos φ and sin φ are swapped"),
    ("rotate_about", lambda p, n, a, c: about(p, n, a, c, sub=0, add=0), "about the origin"),
    ("rotate_about", lambda p, n, a, c: about(p, n, a, c, add=0), "but not back"),
    ("rotate_about", lambda p, n, a, c: about(p, n, a, c, sub=-1, add=-1), "wrong way round"),
    ("rotate_about", lambda p, n, a, c: about(p, n, a, c, rows_times_R=True), "not points @ R"),
    ("rotate_about", lambda p, n, a, c: about(p, n, a, c, degrees="in"), "as if in degrees"),
    ("rotate_about", lambda p, n, a, c: about(p, n, a, c, degrees="to"), "turned into degrees"),
    ("slerp", lambda q0, q1, t: slerp(q0, q1, t, flip=False), "the long way round"),
    ("slerp", lambda q0, q1, t: slerp(q0, q1, t, lerp=True), "this is nlerp"),
    ("slerp", lambda q0, q1, t: slerp(q0, q1, t, lerp=True, normalise=False), "straight blend"),
    ("slerp", lambda q0, q1, t: slerp(q0, q1, t, double=True), "alpha was doubled"),
    ("slerp", lambda q0, q1, t: slerp(q0, q1, t, guard=False), "sin(alpha) = 0"),
    ("slerp", lambda q0, q1, t: slerp(q0, q1, 1 - t), "t and 1 − t are swapped"),
    ("twist", lambda x, t: twist(x, t, times_R=True), "turned the other way"),
    ("twist", lambda x, t: twist(x, t, degrees=True), "in degrees"),
    ("twist", lambda x, t: twist(x, t, same_angle=True), "the same angle"),
    ("twist", lambda x, t: twist(x, t, into_points=True), "at the origin"),
    ("segment_transform", lambda x, lab, M: segments(x, lab, M, skip_unlabelled=False), "LAST"),
    ("segment_transform", lambda x, lab, M: segments(x, lab, M, w=0.0), "translation is missing"),
    ("segment_transform", lambda x, lab, M: segments(x, lab, M, rows=True), "transposed"),
    ("forward_kinematics", lambda p, L, R: fk(p, L, R, order="RL"), "rotation comes before"),
    ("forward_kinematics", lambda p, L, R: fk(p, L, R, parent=False), "ignores its parent"),
    ("forward_kinematics", lambda p, L, R: fk(p, L, R, root="last"), "LAST bone's frame"),
    ("forward_kinematics", lambda p, L, R: fk(p, L, R, tr=True), "used transposed"),
    ("forward_kinematics", fk_skinning, "these are the skinning transforms"),
    ("forward_kinematics", lambda p, L, R: fk(p, L, R, order="reversed"), "product is reversed"),
    ("pose_transforms", lambda p, M, R: poses(p, M, R, order="reversed"), "in the wrong order"),
    ("pose_transforms", lambda p, M, R: poses(p, M, R, inverse="left"), "each factor is M_k⁻¹"),
    ("pose_transforms", lambda p, M, R: poses(p, M, R, inverse="none"), "M_k⁻¹ is missing"),
    ("pose_transforms", lambda p, M, R: poses(p, M, R, order="index"), "in index order"),
    ("pose_transforms", lambda p, M, R: poses(p, M, R, tr=True), "R_k is used transposed"),
    ("rigid_skinning", lambda v, lab, T, B: rigid(v, lab, T, B, bind="none"), "T(t) alone"),
    ("rigid_skinning", lambda v, lab, T, B: rigid(v, lab, T, B, bind="as is"), "INVERSE"),
    ("rigid_skinning", lambda v, lab, T, B: rigid(v, lab, T, B, order="BT"), "wrong order"),
    ("rigid_skinning", lambda v, lab, T, B: rigid(v, lab, T, B, w=0.0), "translation is missing"),
    ("point_segment_distance", lambda x, a, b: distance(x, a, b, low=-9, high=9), "whole line"),
    ("point_segment_distance", lambda x, a, b: distance(x, a, b, high=9), "rho > 1 is not"),
    ("point_segment_distance", lambda x, a, b: distance(x, a, b, low=-9), "rho < 0 is not"),
    ("point_segment_distance", lambda x, a, b: distance(x, a, b, by_length=True), "not |u2|²"),
    ("point_segment_distance", lambda x, a, b: distance(x, a, b, plus_a=False), "x_A is missing"),
    ("point_segment_distance", lambda x, a, b: distance(x, a, b, root=False), "squared distance"),
    ("skinning_weights", lambda x, s, **kw: weights(x, s, **kw, normalise=False), "not normalised"),
    ("skinning_weights", lambda x, s, **kw: weights(x, s, **kw, eps=False), "add epsilon"),
    ("skinning_weights", lambda x, s, **kw: weights(x, s, **kw, use_power=False), "power is ign"),
    ("skinning_weights", lambda x, s, **kw: weights(x, s, **kw, inverse=False), "GROW"),
    ("skinning_weights", lambda x, s, **kw: weights(x, s, **kw, eps_outside=True), "goes inside"),
    ("linear_blend_skinning", lambda v, w, T: lbs(v, w, T, main_only=True), "only its main bone"),
    ("linear_blend_skinning", lambda v, w, T: lbs(v, w, T, point_w=0.0), "translation is missing"),
    ("linear_blend_skinning", lambda v, w, T: lbs(v, w, T, rows=True), "rotation is transposed"),
    ("linear_blend_skinning", lambda v, w, T: lbs(v, w, T, row_point=True), "this is [x, 1] @ D"),
    ("enclosed_volume", lambda v, f: volume(v, f, scale=1.0), "six times the volume"),
    ("enclosed_volume", lambda v, f: volume(v, f, scale=0.5), "three times the volume"),
    ("enclosed_volume", lambda v, f: volume(v, f, absolute=True), "made positive"),
    ("enclosed_volume", lambda v, f: volume(v, f, swap=True), "the sign is reversed"),
    ("enclosed_volume", lambda v, f: volume(v, f, last=True), "only the last face counts"),
    ("enclosed_volume", lambda v, f: volume(v, f, each=True), "one number per face"),
    ("enclosed_volume", surface_area, "the surface's area"),
    ("ring_radius", lambda v, r, **kw: radius(v, r, **kw, how="max"), "the largest distance"),
    ("ring_radius", lambda v, r, **kw: radius(v, r, **kw, how="centroid"), "ring's centroid"),
    ("ring_radius", lambda v, r, **kw: radius(v, r, **kw, sub=False), "distances to the origin"),
    ("ring_radius", lambda v, r, **kw: radius(v, range(len(v)), **kw), "every vertex of the mesh"),
    ("ring_radius", lambda v, r, **kw: radius(v, r, **kw, project=False), "axis was ignored"),
    ("ring_radius", lambda v, r, **kw: radius(v, r, **kw, unit=False), "not normalised"),
    ("dual_quaternion_blend", lambda w, dq: dq_blend(w, dq, divide=None), "was not normalised"),
    ("dual_quaternion_blend", lambda w, dq: dq_blend(w, dq, divide="all"), "all 8 numbers"),
    ("dual_quaternion_blend", lambda w, dq: dq_blend(w, dq, dual_too=False), "only the real part"),
    ("dual_quaternion_blend", lambda w, dq: dq_blend(w, dq, flip=False), "no hemisphere flip"),
    ("dual_quaternion_blend", lambda w, dq: dq_blend(w, dq, pivot_bone=0), "against bone 0"),
    ("rigid_log", lambda M: twist_log(M, rho="t"), "the translation t itself"),
    ("rigid_log", lambda M: twist_log(M, degrees=True), "in degrees"),
    ("rigid_log", lambda M: twist_log(M, unit_axis=True), "the unit axis n"),
    ("rigid_log", lambda M: twist_log(M, rho="V"), "is V t"),
    ("rigid_exp", lambda xi: twist_exp(xi, rho_is_t=True), "the translation is ρ itself"),
    ("rigid_exp", lambda xi: twist_exp(xi, transpose_v=True), "V is transposed"),
    ("rigid_exp", lambda xi: twist_exp(xi, sign=-1.0), "R is transposed"),
    ("rigid_exp", lambda xi: twist_exp(xi, series=False), "NaN for a tiny rotation"),
    ("quaternion_blend_skinning", lambda v, w, T: qbs(v, w, T, align=False), "no sign alignment"),
    (
        "quaternion_blend_skinning",
        lambda v, w, T: qbs(v, w, T, translations=False),
        "translations are missing",
    ),
    ("quaternion_blend_skinning", lambda v, w, T: qbs(v, w, T, main_t=True), "main bone's trans"),
    ("quaternion_blend_skinning", lambda v, w, T: tpskin.linear_blend_skinning(v, w, T), "is LBS"),
    ("geodesic_distance", lambda v, f, s: geodesic(v, f, s, euclid=True), "Euclidean distance"),
    ("geodesic_distance", lambda v, f, s: geodesic(v, f, s, lengths=False), "hop counts"),
    ("geodesic_distance", lambda v, f, s: geodesic(v, f, s, first_only=True), "first source only"),
    ("interpolate_channel", lambda ts, v, t: channel(ts, v, t, clamp=False), "no clamping"),
    ("interpolate_channel", lambda ts, v, t: channel(ts, v, t, late=True), "off by one"),
    ("interpolate_channel", lambda ts, v, t: channel(ts, v, t, early=True), "off by one"),
    ("interpolate_channel", lambda ts, v, t: channel(ts, v, t, step=True), "(STEP"),
    ("interpolate_channel", lambda ts, v, t: channel(ts, v, t, seconds=True), "u is in seconds"),
    ("interpolate_channel", lambda ts, v, t: channel(ts, v, t, swap=True), "swapped"),
    ("interpolate_channel", lambda ts, v, t: channel(ts, v, t, degrees=True), "into degrees"),
    (
        "interpolate_rotation",
        lambda ts, q, t: rotation_channel(ts, q, t, clamp=False),
        "no clamping",
    ),
    ("interpolate_rotation", lambda ts, q, t: rotation_channel(ts, q, t, late=True), "off by one"),
    (
        "interpolate_rotation",
        lambda ts, q, t: rotation_channel(ts, q, t, flip=False),
        "the long way round",
    ),
    ("interpolate_rotation", lambda ts, q, t: rotation_channel(ts, q, t, how="lerp"), "straight"),
    ("interpolate_rotation", lambda ts, q, t: rotation_channel(ts, q, t, how="nlerp"), "nlerp"),
    (
        "interpolate_rotation",
        lambda ts, q, t: rotation_channel(ts, q, t, degrees=True),
        "alpha was turned into degrees",
    ),
    (
        "interpolate_rotation",
        lambda ts, q, t: rotation_channel(ts, q, t, seconds=True),
        "u is in seconds",
    ),
    ("blend_shapes", lambda b, t, w: blend(b, t, w, deltas=False), "added as they are"),
    ("blend_shapes", lambda b, t, w: blend(b, t, w, deltas=False, with_base=False), "without the"),
    ("blend_shapes", lambda b, t, w: blend(b, t, w, with_base=False), "the base is missing"),
    ("blend_shapes", lambda b, t, w: blend(b, t, w, normalise=True), "divided by their sum"),
    ("ffd", lambda x, lat, lo, hi: free_form(x, lat, lo, hi, local=False), "map each point"),
    ("ffd", lambda x, lat, lo, hi: free_form(x, lat, lo, hi, binomial=False), "binomial"),
    ("ffd", lambda x, lat, lo, hi: free_form(x, lat, lo, hi, swapped=True), "exponents are swap"),
    ("pose_character", lambda *a, **k: pose(*a, **k, always_lbs=True), "this is LBS where"),
    ("pose_character", lambda *a, **k: pose(*a, **k, frames=True), "moved by the frames T_i(t)"),
    ("pose_character", lambda *a, **k: pose(*a, **k, world_axes=True), "about the world's axes"),
    ("pose_character", lambda *a, **k: pose(*a, **k, child_first=True), "in the wrong order"),
]

#: Correct answers that differ from the reference's (another order, the other sign, a vectorised line).
RIGHT = [
    ("interpolate_channel", lambda ts, v, t: channel(ts, v, t)),
    ("interpolate_channel", lambda ts, v, t: float(np.interp(t, ts, v))),
    ("interpolate_rotation", lambda ts, q, t: -rotation_channel(ts, q, t)),
    ("interpolate_rotation", lambda ts, q, t: tpskin.Keyframes(ts, q, kind="slerp")(t)),
    ("grid_triangulation", lambda u, v: np.roll(grid(u, v), 1, axis=1)[::-1]),
    ("slerp", lambda q0, q1, t: -slerp(q0, q1, t)),
    ("pose_transforms", poses_from_frames),
    (
        "pose_transforms",
        lambda p, M, R: tpskin.skinning_transforms(
            tpskin.forward_kinematics(p, np.linalg.inv(np.r_[[np.eye(4)], M][np.add(p, 1)]) @ M, R),
            M,
        ),
    ),
    ("rigid_skinning", lambda v, lab, T, B: rigid(v, lab, T, B)),
    ("enclosed_volume", lambda v, f: volume(v, f)),
    ("enclosed_volume", lambda v, f: volume(v, np.roll(f, 1, axis=1)[::-1])),  # order, same turn
    (
        "enclosed_volume",  # each tetrahedron's apex at vertex 0 instead of the origin
        lambda v, f: volume(_f(v) - _f(v)[0], f),
    ),
    ("ring_radius", radius),
    (
        "ring_radius",
        lambda v, r, *, center, axis=None: radius(v, r[::-1], center=center, axis=axis),
    ),
    (
        "ring_radius",  # the axis the other way round: the same line
        lambda v, r, *, center, axis=None: radius(
            v, r, center=center, axis=None if axis is None else -3 * _f(axis)
        ),
    ),
    ("dual_quaternion_blend", lambda w, dq: -dq_blend(w, dq)),
    (
        "dual_quaternion_blend",
        lambda w, dq: tpskin.dual_quaternion_normalize(dq_blend(w, dq, divide=None)),
    ),
    ("rigid_log", twist_log),
    ("rigid_exp", twist_exp),
    ("quaternion_blend_skinning", qbs),
    ("geodesic_distance", geodesic),
    ("blend_shapes", lambda b, t, w: blend(b, t, w)),
    ("ffd", lambda x, lat, lo, hi: free_form(x, lat, lo, hi)),
    ("pose_character", lambda *a, **k: pose(*a, **k, via_fk=True)),
]


@pytest.mark.parametrize(
    ("name", "wrong", "says"), WRONG, ids=[f"{n}-{s[:24]}" for n, _, s in WRONG]
)
def test_a_typical_wrong_answer_fails_with_its_diagnosis(name, wrong, says):
    failed, found = diagnoses(name, wrong)
    assert failed, f"{name}: the wrong answer ({says!r}) passes every case"
    assert any(says in line for line in found), (name, says, found)


def test_every_exercise_has_at_least_two_diagnosed_wrong_answers():
    counted = {}
    for name, _, _ in WRONG:
        counted[name] = counted.get(name, 0) + 1
    assert {name: counted.get(name, 0) for name in tpskin.exercises.names()} == {
        name: max(2, counted.get(name, 0)) for name in tpskin.exercises.names()
    }


@pytest.mark.parametrize("name", tpskin.exercises.names())
def test_the_reference_passes_with_no_diagnosis(name):
    out = printed(name, tpskin.exercises.get(name).reference)
    assert "checks pass." in out and "🎉" in out
    assert ARROW not in out and "hint" not in out


@pytest.mark.parametrize(("name", "right"), RIGHT, ids=[n for n, _ in RIGHT])
def test_other_correct_answers_pass_with_no_diagnosis(name, right):
    failed, found = diagnoses(name, right)
    assert not failed and not found


@pytest.mark.parametrize("name", tpskin.exercises.names())
def test_no_diagnosis_fires_on_the_expected_result(name):
    ex = tpskin.exercises.get(name)
    assert ex.diagnoses, f"{name} has no diagnoses"
    for case in ex.cases():
        if case.raises is not None:  # its right answer is an error: no result to diagnose
            continue
        got = ex.reference(*copy.deepcopy(case.args), **copy.deepcopy(case.kwargs))
        expected = case.expected if case.expected is not None else got
        for diagnosis in ex.diagnoses:
            with np.errstate(all="ignore"):
                said = diagnosis(case, expected, got)
            assert said is None, (name, case.label, said)


@pytest.mark.parametrize("name", tpskin.exercises.names())
def test_every_exercise_has_hint_steps_ending_in_a_recipe(name):
    ex = tpskin.exercises.get(name)
    assert len(ex.hint_steps) >= 2, name
    texts = [hint_text(name, k) for k in range(1, len(ex.hint_steps) + 1)]
    assert texts[0].startswith(f"hint 1 of {len(ex.hint_steps)} for {name}: ")
    assert f'next: hint("{name}", 2)' in texts[0]
    assert "(the recipe)" in texts[-1] and "next:" not in texts[-1]
    assert hint_text(name, 99) == texts[-1]  # past the end: the recipe again


def test_hints_are_stateless_and_never_change_what_a_check_prints(capsys):
    wrong = WRONG[0][1]
    before = printed("triangle_area", wrong)
    not_done_before = printed("triangle_area", lambda a, b, c: area(a, b, c, vector=True))
    first = hint_text("triangle_area")
    assert hint("triangle_area") is None  # printed once, no Out[] repeating it
    hint("triangle_area", 2)
    hint("rotation_matrix", 3)
    assert hint_text("triangle_area") == first
    assert capsys.readouterr().out.startswith(first + "\n")
    assert printed("triangle_area", wrong) == before
    assert printed("triangle_area", lambda a, b, c: area(a, b, c, vector=True)) == not_done_before
    capsys.readouterr()


def test_a_failing_check_shows_the_first_step_and_points_to_the_next(capsys):
    out = printed("rotation_matrix", lambda n, a: rot(n, a, transpose=True))
    ex = tpskin.exercises.get("rotation_matrix")
    assert f"   hint: {ex.hint_steps[0]}" in out
    assert 'more: hint("rotation_matrix", 2)' in out
    assert ex.hint_steps[-1] not in out  # the recipe only on request


def test_the_diagnosis_line_follows_its_case_line():
    out = printed("rotation_matrix", lambda n, a: rot(n, a, transpose=True))
    lines = out.splitlines()
    k = next(i for i, line in enumerate(lines) if line.startswith("❌ FAIL"))
    assert lines[k + 1].startswith("   ↳ this looks like R transposed")


def test_a_diagnosis_that_raises_says_nothing():
    def broken(case, expected, got):
        raise IndexError("a ragged result")

    ex = checks.Exercise(
        "area_again",
        reference=tpskin.exercises.get("triangle_area").reference,
        cases=lambda: [checks.Case("a right triangle", ([0, 0, 0], [1, 0, 0], [0, 1, 0]))],
        diagnoses=(broken, checks.looks_like(lambda e, a, b, c: 2 * e, "twice")),
    )
    ((status, _, message),) = checks.run_cases(ex, lambda a, b, c: 1.0)
    assert status == checks.FAIL and message.endswith("↳ twice")


def test_writing_two_counts_is_refused_with_what_the_line_needs():
    results = checks.run_cases(
        tpskin.exercises.get("write_off_simple"), lambda p, v, f: write_off(p, v, f, counts=2)
    )
    assert all(status == checks.FAIL for status, _, _ in results)
    assert "it needs three numbers, n_vertices n_faces n_edges" in results[0][2]


def twist_in_place(points, time):
    """The lecture's mesh.set_vertex writes into the mesh; the exercise asks for a new array."""
    for k in range(len(points)):
        x = points[k]
        points[k] = tpskin.rotation_matrix([1, 0, 0], x[0] * np.pi * time) @ x
    return points


def segments_in_place(points, labels, transforms):
    for i in range(len(points)):
        if labels[i] >= 0:
            points[i] = (transforms[labels[i]] @ np.append(points[i], 1.0))[:3]
    return points


@pytest.mark.parametrize(
    ("name", "func", "argument"),
    [("twist", twist_in_place, "points"), ("segment_transform", segments_in_place, "points")],
)
def test_a_function_that_changes_its_input_fails_where_the_text_asks_for_a_new_array(
    name, func, argument
):
    results = checks.run_cases(tpskin.exercises.get(name), func)
    messages = [message for status, _, message in results if status == checks.FAIL]
    assert messages, f"{name}: modifying the input passes"
    assert all(
        m == f"your function changed its input {argument}: leave it as it is and return a new array"
        for m in messages
    )


def test_looks_like_is_silent_when_the_wrong_answer_happens_to_be_right():
    transposed = checks.looks_like(lambda R, _: R.T, "transposed")
    case = checks.Case("a symmetric matrix", (None,))
    half_turn = np.diag([-1.0, -1.0, 1.0])  # its own transpose
    assert transposed(case, half_turn, half_turn) is None
    assert transposed(case, half_turn, np.eye(3)) is None
    quarter = tpskin.rotation_matrix([0, 0, 1], np.pi / 2)
    assert transposed(case, quarter, quarter.T) == "transposed"
    assert transposed(case, quarter, [[1, 2], [3]]) is None  # ragged: not close to anything


# ------------------------------------------------------------------ cases the student has not seen
#: For every exercise, a correct answer written as a student would (the functions above, no slip).
STUDENT = {
    "triangle_area": area,
    "grid_triangulation": grid,
    "read_off_simple": read_off,
    "write_off_simple": write_off,
    "one_ring": rings,
    "face_normals": normals,
    "vertex_normals_mean": vertex_mean,
    "rotation_matrix": rot,
    "rotate_about": about,
    "slerp": slerp,
    "twist": twist,
    "segment_transform": segments,
    "forward_kinematics": fk,
    "pose_transforms": poses,
    "rigid_skinning": rigid,
    "point_segment_distance": distance,
    "skinning_weights": weights,
    "linear_blend_skinning": lbs,
    "enclosed_volume": volume,
    "ring_radius": radius,
    "dual_quaternion_blend": dq_blend,
    "rigid_log": twist_log,
    "rigid_exp": twist_exp,
    "quaternion_blend_skinning": qbs,
    "geodesic_distance": geodesic,
    "interpolate_channel": channel,
    "interpolate_rotation": rotation_channel,
    "blend_shapes": blend,
    "ffd": free_form,
    "pose_character": pose,
}


def test_every_exercise_has_a_student_answer_here():
    assert sorted(STUDENT) == sorted(tpskin.exercises.names())


@pytest.mark.parametrize("name", sorted(STUDENT))
def test_a_students_right_answer_passes_the_unseen_cases_and_prints_as_without_them(name):
    ex, right = tpskin.exercises.get(name), STUDENT[name]
    for seed in range(5):
        results = checks.run_cases(ex, right, cases=checks.unseen_cases(name, seed))
        assert all(status == checks.PASS for status, _, _ in results), (name, seed, results)
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert check(name, right, seed=11) is right
    assert out.getvalue() == printed(name, right)


@pytest.mark.parametrize(
    ("name", "wrong", "says"), WRONG, ids=[f"{n}-{s[:24]}" for n, _, s in WRONG]
)
def test_a_typical_wrong_answer_fails_the_unseen_cases_too(name, wrong, says):
    for seed in (0, 1):
        results = checks.run_cases(
            tpskin.exercises.get(name), wrong, cases=checks.unseen_cases(name, seed)
        )
        assert any(status != checks.PASS for status, _, _ in results), (name, says, seed)

"""Exercises of 05-skeleton-and-rigid-skinning: forward kinematics, the lecture's product
T_i = prod_k M_k R_k M_k^-1 (`pose_transforms`) and rigid skinning (with T(0)^-1)."""

import numpy as np

from .. import assets
from ..exercise_spec import Case, Exercise, looks_like
from ..rotations import rotation_matrix, translation
from ..skeleton import (
    Skeleton,
    forward_kinematics,
    skinning_transforms,
    skinning_transforms_loop,
)
from ..skinning import rigid_skinning
from ..weights import nearest_bone
from . import _random


def arm_skeleton():
    """The lab's arm: upper arm from the shoulder (x = 0), forearm from the elbow (x = 1) to 2."""
    return Skeleton.from_joints(
        ["upper_arm", "forearm"], [-1, 0], [[0, 0, 0], [1, 0, 0]], tips={"forearm": [2, 0, 0]}
    )


def stick_figure():
    """Five bones whose frames are the world axes moved to the joints (the lecture's M_k).

    spine <- (left_arm, right_arm, neck), neck <- head: the neck is bone 3, so the lecture's
    R_3 = R((1, 0, 0), 45 degrees) tilts the neck and carries the head with it.
    """
    names = ["spine", "left_arm", "right_arm", "neck", "head"]
    parents = [-1, 0, 0, 0, 3]
    joints = np.array([[0, 0, 0], [0, 0, 1], [0, 0, 1], [0, 0, 1], [0, 0, 1.3]], dtype=float)
    tails = np.array([[0, 0, 1], [-0.6, 0, 1], [0.6, 0, 1], [0, 0, 1.3], [0, 0, 1.6]], dtype=float)
    return Skeleton(names, parents, np.stack([translation(j) for j in joints]), tails)


def _random_rotations(n, seed):
    rng = np.random.default_rng(seed)
    return rotation_matrix(rng.normal(size=(n, 3)), rng.uniform(-np.pi, np.pi, size=n))


def _arm_pose(shoulder_degrees, elbow_degrees):
    """The notebooks' arm pose: both joints turn about -y, so positive angles lift the arm (+z)."""
    return rotation_matrix([0, -1, 0], np.radians([shoulder_degrees, elbow_degrees]))


def _lecture_r3():
    rotations = np.tile(np.eye(3), (5, 1, 1))
    rotations[3] = rotation_matrix([1, 0, 0], np.radians(45))
    return rotations


def _fk_case(label, skeleton, rotations):
    return Case(label, (skeleton.parents.copy(), skeleton.local_frames, np.asarray(rotations)))


def _fk_cases():
    arm, figure = arm_skeleton(), stick_figure()
    return [
        _fk_case("the arm in its bind pose (identity rotations)", arm, arm.rest_pose()),
        _fk_case("the arm, shoulder lifted by 30°, elbow bent by 90°", arm, _arm_pose(30, 90)),
        _fk_case("the stick figure in its bind pose", figure, figure.rest_pose()),
        _fk_case("the stick figure, the lecture's R_3 = R((1,0,0), 45°)", figure, _lecture_r3()),
        _fk_case(
            "the stick figure in a random pose (every joint turns)", figure, _random_rotations(5, 5)
        ),
    ]


def _reference_rigid_skinning(vertices, labels, frames, bind_frames=None):
    """The lecture's loop: x_k(t) = T_b(t) T_b(0)^-1 x_k(0), with b = labels[k].

    Without ``bind_frames``, ``frames`` are already the products T_b(t) T_b(0)^-1: the exercise's
    contract before it asked for the bind-pose inverse, so that a notebook copied then still runs.
    """
    if bind_frames is None:
        return rigid_skinning(vertices, labels, frames)
    return rigid_skinning(vertices, labels, skinning_transforms(frames, bind_frames))


def _rigid_case(label, vertices, labels, frames, bind_frames, faces=None):
    return Case(
        label,
        (
            np.asarray(vertices, dtype=float),
            np.asarray(labels),
            np.asarray(frames, dtype=float),
            np.asarray(bind_frames, dtype=float),
        ),
        faces=faces,
    )


def _rigid_cases():
    arm_mesh = assets.arm(8, 9)
    small_arm = arm_mesh.vertices
    arm = arm_skeleton()
    labels = nearest_bone(small_arm, arm.bone_segments())
    lifted = arm.bind_frames.copy()
    lifted[1] = translation([0, 0, 1]) @ lifted[1]
    figure = stick_figure()
    rng = np.random.default_rng(3)
    points = rng.uniform([-0.8, -0.3, -0.1], [0.8, 0.3, 1.7], size=(40, 3))
    return [
        _rigid_case(
            "the bind pose, T(t) = T(0): the arm stays as it is",
            small_arm,
            labels,
            arm.bind_frames,
            arm.bind_frames,
            arm_mesh.faces,
        ),
        _rigid_case(
            "two points, two bones, the forearm's frame lifted by 1",
            [[0, 0, 0], [2, 0, 0]],
            [0, 1],
            lifted,
            arm.bind_frames,
        ),
        _rigid_case(
            "the arm, elbow bent by 90° (the forearm's bind frame sits at x = 1)",
            small_arm,
            labels,
            arm.pose(_arm_pose(0, 90)),
            arm.bind_frames,
            arm_mesh.faces,
        ),
        _rigid_case(
            "points around the stick figure, R_3 = R((1,0,0), 45°)",
            points,
            nearest_bone(points, figure.bone_segments()),
            figure.pose(_lecture_r3()),
            figure.bind_frames,
        ),
    ]


def _fk_loop(parents, local_frames, local_rotations, *, order="LR", root="eye"):
    """Forward kinematics with the typical slips: the product's order, the root's parent."""
    n = len(parents)
    world = np.zeros((n, 4, 4))
    for i in range(n):
        R4 = np.eye(4)
        R4[:3, :3] = local_rotations[i]
        if parents[i] < 0:
            parent = np.eye(4) if root in ("eye", "none") else world[parents[i]]
        else:
            parent = world[parents[i]] if root != "none" else np.eye(4)
        L = local_frames[i]
        world[i] = {
            "LR": parent @ L @ R4,
            "RL": parent @ R4 @ L,
            "LRt": parent @ L @ R4.T,
            "reversed": R4 @ L @ parent,
        }[order]
    return world


FK_DIAGNOSES = (
    looks_like(
        lambda w, parents, L, R: _fk_loop(parents, L, R, order="RL"),
        "the rotation comes before the local frame: T_i = T_p(i) L_i R_i, the joint's rotation "
        "rightmost (it turns the bone in its own frame)",
    ),
    looks_like(
        lambda w, parents, L, R: _fk_loop(parents, L, R, order="reversed"),
        "the product is reversed: T_i = T_p(i) L_i R_i, the parent's frame on the left (it acts "
        "last) and the joint's rotation on the right (it acts first)",
    ),
    looks_like(
        lambda w, parents, L, R: _fk_loop(parents, L, R, order="LRt"),
        "every R_i is used transposed (the rotation by −φ): the 3×3 block of the 4×4 rotation is "
        "local_rotations[i] itself, not its transpose",
    ),
    looks_like(
        lambda w, parents, L, R: _fk_loop(parents, L, R, root="none"),
        "each frame ignores its parent: T_i = T_p(i) L_i R_i starts from world[parents[i]], so "
        "that a bone carries its children",
    ),
    looks_like(
        lambda w, parents, L, R: _fk_loop(parents, L, R, root="last"),
        "for a root, parents[i] == −1 and world[-1] is the LAST bone's frame in Python: use "
        "np.eye(4) as the root's parent frame",
    ),
    looks_like(
        lambda w, parents, L, R: skinning_transforms(
            w, _fk_loop(parents, L, np.tile(np.eye(3), (len(parents), 1, 1)))
        ),
        "these are the skinning transforms T_i(t) T_i(0)⁻¹ (the lecture's ∏ M_k R_k M_k⁻¹); "
        "the exercise asks for the frames T_i(t) themselves",
    ),
)


# ------------------------------------------------------------------------ pose_transforms
def _ancestors_first(parents, i):
    """The chain from the root to bone i: root first, i last."""
    chain = []
    while i >= 0:
        chain.insert(0, int(i))
        i = parents[i]
    return chain


def _product_loop(parents, bind_frames, rotations, *, order="chain", conjugate="MRM-1", rt=False):
    """The lecture's T_i = prod_k M_k R_k M_k^-1 over the chain, with the typical slips.

    ``order``: "chain" (root first), "reversed" (i first), "index" (bones 0..i, parents ignored);
    ``conjugate``: "MRM-1", "M-1RM", "MR" (M^-1 forgotten); ``rt``: the rotations transposed.
    """
    n = len(parents)
    factors = []
    for k in range(n):
        R4 = np.eye(4)
        R4[:3, :3] = rotations[k].T if rt else rotations[k]
        M = bind_frames[k]
        factors.append(
            {"MRM-1": M @ R4 @ np.linalg.inv(M), "M-1RM": np.linalg.inv(M) @ R4 @ M, "MR": M @ R4}[
                conjugate
            ]
        )
    out = np.zeros((n, 4, 4))
    for i in range(n):
        chain = list(range(i + 1)) if order == "index" else _ancestors_first(parents, i)
        if order == "reversed":
            chain = chain[::-1]
        out[i] = np.eye(4)
        for k in chain:
            out[i] = out[i] @ factors[k]
    return out


def _pose_case(label, skeleton, rotations):
    return Case(
        label,
        (skeleton.parents.copy(), np.array(skeleton.bind_frames), np.asarray(rotations, float)),
    )


def _three_bone_chain():
    """Shoulder, elbow, wrist, not in a line: every bind frame has a rotation of its own."""
    return Skeleton.from_joints(
        ["upper_arm", "forearm", "hand"],
        [-1, 0, 1],
        [[0, 0, 0], [1, 0, 0], [1.8, 0.6, 0]],
        tips={"hand": [2.3, 1.0, 0.4]},
    )


def _pose_cases():
    arm, figure, chain = arm_skeleton(), stick_figure(), _three_bone_chain()
    one = Skeleton.from_joints(["bone"], [-1], [[1, 2, 0]], tips={"bone": [1, 3, 1]})
    arms_and_neck = np.tile(np.eye(3), (5, 1, 1))
    arms_and_neck[1] = rotation_matrix([0, 1, 0], np.radians(-60))
    arms_and_neck[2] = rotation_matrix([0, 1, 0], np.radians(60))
    arms_and_neck[3] = rotation_matrix([1, 0, 0], np.radians(45))
    return [
        _pose_case(
            "the arm in its bind pose: identity rotations give identities", arm, arm.rest_pose()
        ),
        _pose_case(
            "one bone, its joint at (1, 2, 0), turned by 90° about its own z",
            one,
            rotation_matrix([[0, 0, 1]], [np.pi / 2]),
        ),
        _pose_case(
            "a chain of three: shoulder 30°, elbow 90°, wrist −45°",
            chain,
            rotation_matrix([[0, 0, 1], [0, 0, 1], [0, 1, 0]], np.radians([30, 90, -45])),
        ),
        _pose_case(
            "the stick figure, both arms and the neck turned (R_3 = R((1,0,0), 45°)): each bone "
            "follows its own chain",
            figure,
            arms_and_neck,
        ),
        _pose_case(
            "the stick figure in a random pose (every joint turns)", figure, _random_rotations(5, 7)
        ),
    ]


def _pose_unseen(rng):
    cases = []
    for n_bones in (3, 4, 6):
        parents = _random_parents(rng, n_bones)
        cases.append(
            Case(
                f"a random tree of {n_bones} bones, random bind frames, a random pose",
                (parents, _random.rigid_transforms(rng, n_bones), _random.rotations(rng, n_bones)),
            )
        )
    return cases


POSE_DIAGNOSES = (
    looks_like(
        lambda T, parents, M, R: _product_loop(parents, M, R, order="reversed"),
        "the factors are multiplied in the wrong order (M_i R_i M_i⁻¹ ... M_0 R_0 M_0⁻¹): the "
        "root's factor comes first, on the left, joint i's last, on the right",
    ),
    looks_like(
        lambda T, parents, M, R: _product_loop(parents, M, R, conjugate="M-1RM"),
        "each factor is M_k⁻¹ R_k M_k: the lecture's M_k R_k M_k⁻¹ has M_k⁻¹ on the right (it "
        "acts first: it moves joint k to the origin; M_k moves it back)",
    ),
    looks_like(
        lambda T, parents, M, R: _product_loop(parents, M, R, conjugate="MR"),
        "M_k⁻¹ is missing: each factor is M_k R_k M_k⁻¹ (np.linalg.inv(bind_frames[k]) on the "
        "right), so that the bind pose, R_k = I, gives identities",
    ),
    looks_like(
        lambda T, parents, M, R: _product_loop(parents, M, R, order="index"),
        "the product runs over the bones 0, 1, ..., i in index order: it must run over the chain "
        "from the root to i (i, parents[i], parents[parents[i]], ...), not over another branch",
    ),
    looks_like(
        lambda T, parents, M, R: _product_loop(parents, M, R, rt=True),
        "every R_k is used transposed (the rotation by −φ): the 3×3 block of the 4×4 rotation is "
        "rotations[k] itself, not its transpose",
    ),
)


def _skinned(vertices, labels, matrices, *, rows=False, linear_only=False):
    x = np.asarray(vertices, dtype=float)
    M = np.asarray(matrices)[np.asarray(labels)]
    R, t = M[:, :3, :3], (0.0 if linear_only else M[:, :3, 3])
    if rows:
        R = np.swapaxes(R, 1, 2)
    return np.einsum("kij,kj->ki", R, x) + t


def _both(first, second, says):
    """A diagnosis for a case where two slips give the same result: it fires when both match."""

    def diagnose(case, expected, got):
        return says if first(case, expected, got) and second(case, expected, got) else None

    diagnose.says = says
    return diagnose


_NO_TRANSLATION = looks_like(
    lambda x, v, labels, T, B: _skinned(v, labels, T @ np.linalg.inv(B), linear_only=True),
    "the translation is missing: a point meets a 4×4 matrix as [x, y, z, 1], not [x, y, z, 0] "
    "or the 3×3 block alone",
)
_WRONG_ORDER = looks_like(
    lambda x, v, labels, T, B: _skinned(v, labels, np.linalg.inv(B) @ T),
    "the product is in the wrong order: T(t) T(0)⁻¹ (B acts first, on the right), not T(0)⁻¹ T(t)",
)

RIGID_DIAGNOSES = (
    _both(
        _NO_TRANSLATION,
        _WRONG_ORDER,
        "the translation is missing, or the product is in the wrong order (T(0)⁻¹ T(t)): here both "
        "give the same bare rotation; the other cases tell which",
    ),
    looks_like(
        lambda x, v, labels, T, B: _skinned(v, labels, T),
        "this applies T(t) alone: the lecture's T*B has B = T(0)⁻¹, the inverse of the bind pose "
        "(a vertex is first expressed in its bone's frame at bind time)",
    ),
    _WRONG_ORDER,
    looks_like(
        lambda x, v, labels, T, B: _skinned(v, labels, T @ B),
        "B is the INVERSE of the bind frame: np.linalg.inv(bind_frames[b]), not bind_frames[b]",
    ),
    _NO_TRANSLATION,
    looks_like(
        lambda x, v, labels, T, B: _skinned(v, labels, T @ np.linalg.inv(B), rows=True),
        "the rotation part is transposed: for a row x, M x is M @ [x, 1], not [x, 1] @ M",
    ),
)


# ------------------------------------------------------------------------ cases not seen
def _random_parents(rng, n_bones):
    """A random tree: bone 0 is the root, every other bone hangs from an earlier one."""
    return np.array([-1] + [int(rng.integers(0, k)) for k in range(1, n_bones)])


def _fk_unseen(rng):
    cases = []
    for n_bones in (3, 4, 6):
        cases.append(
            Case(
                f"a random tree of {n_bones} bones, random local frames, a random pose",
                (
                    _random_parents(rng, n_bones),
                    _random.rigid_transforms(rng, n_bones),
                    _random.rotations(rng, n_bones),
                ),
            )
        )
    return cases


def _rigid_unseen(rng):
    cases = []
    for n_bones in (2, 3, 4):
        n_points = int(rng.integers(4, 10))
        cases.append(
            _rigid_case(
                f"random points on {n_bones} bones, random bind and posed frames",
                rng.normal(size=(n_points, 3)),
                rng.integers(0, n_bones, size=n_points),
                _random.rigid_transforms(rng, n_bones),
                _random.rigid_transforms(rng, n_bones),
            )
        )
    return cases


#: This chapter's exercises, collected by `tpskin.exercises`.
EXERCISES = (
    Exercise(
        "forward_kinematics",
        reference=forward_kinematics,
        random_cases=_fk_unseen,
        cases=_fk_cases,
        hints=(
            "the bones come parents first: when you reach bone i, world[parents[i]] is already known.",
            "R4 = np.eye(4); R4[:3, :3] = local_rotations[i] makes a 3×3 rotation a 4×4 transform; "
            "a root's parent frame is np.eye(4) (parents[i] == -1).",
            "world = np.zeros((n_bones, 4, 4)); for i in range(n_bones): world[i] = parent_frame @ "
            "local_frames[i] @ R4.",
        ),
        diagnoses=FK_DIAGNOSES,
    ),
    Exercise(
        "pose_transforms",
        reference=skinning_transforms_loop,
        random_cases=_pose_unseen,
        cases=_pose_cases,
        hints=(
            "each factor is notebook 03's centred rotation T R T⁻¹ with T = M_k = bind_frames[k]: "
            "M_k⁻¹ moves joint k to the origin, R_k (made 4×4) rotates, M_k moves it back.",
            "the chain of joint i is i, parents[i], parents[parents[i]], ... up to the root "
            "(parents == -1); the product takes it root first, i last.",
            "for i in range(n_bones): collect the chain (insert each parent at the front); T[i] = "
            "np.eye(4); for k in chain: R4 = np.eye(4); R4[:3, :3] = rotations[k]; T[i] = T[i] @ "
            "bind_frames[k] @ R4 @ np.linalg.inv(bind_frames[k]).",
        ),
        diagnoses=POSE_DIAGNOSES,
    ),
    Exercise(
        "rigid_skinning",
        reference=_reference_rigid_skinning,
        random_cases=_rigid_unseen,
        cases=_rigid_cases,
        hints=(
            "the lecture's T is frames[b] and its B is the inverse of bind_frames[b] "
            "(np.linalg.inv), with b = labels[k]; the vertex moves by T @ B.",
            "a point meets a 4×4 matrix as the column [x, y, z, 1] = np.append(x, 1.0); keep the "
            "first three numbers.",
        ),
        diagnoses=RIGID_DIAGNOSES,
        picture="points",
    ),
)

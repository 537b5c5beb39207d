"""Painted weights: rows stay weights, the brush adds and removes as the formula says, the other
bones keep their proportions, geodesic brushes do not jump gaps, undo/redo and save/load round-trip."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import tpskin
from tpskin import WeightPainter


@pytest.fixture(scope="module")
def strip():
    """A flat strip along x (21 x 3 vertices, 0.1 apart) with three bones' weights."""
    plate = tpskin.assets.grid(21, 3, width=2.0, depth=0.2)
    w = np.stack([np.ones(63) * 0.5, np.ones(63) * 0.3, np.ones(63) * 0.2], axis=1)
    return plate.vertices, plate.faces, w


def hairpin(gap=0.2, n=31):
    """A strip folded into a U: two flat arms gap apart (y = 0 and y = gap), joined by a half circle."""
    plate = tpskin.assets.grid(n, 3, width=1.0, depth=0.2)
    s = plate.vertices[:, 0] * (2 + np.pi * gap / 2)  # arc length along the U
    arm_length = 1.0
    on_arc = (s > arm_length) & (s < arm_length + np.pi * gap / 2)
    angle = np.clip((s - arm_length) / (gap / 2), 0, np.pi)
    x = np.where(
        s <= arm_length,
        s,
        np.where(
            on_arc, arm_length + gap / 2 * np.sin(angle), 2 * arm_length + np.pi * gap / 2 - s
        ),
    )
    y = np.where(s <= arm_length, 0.0, np.where(on_arc, gap / 2 * (1 - np.cos(angle)), gap))
    return np.c_[x, y, plate.vertices[:, 1]], plate.faces


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_painted_rows_stay_weights(seed):
    rng = np.random.default_rng(seed)
    mesh = tpskin.assets.icosphere(2)
    w = rng.dirichlet(np.ones(4), size=mesh.n_vertices)
    painter = WeightPainter(
        mesh.vertices, mesh.faces, w, distance=["geodesic", "euclidean"][seed % 2]
    )
    for _ in range(8):
        painter.paint(
            int(rng.integers(mesh.n_vertices)),
            int(rng.integers(4)),
            radius=float(rng.uniform(0.05, 1.5)),
            strength=float(rng.random()),
            mode=["add", "remove"][int(rng.integers(2))],
            falloff=["smooth", "linear", "constant"][int(rng.integers(3))],
        )
        out = painter.weights
        assert out.min() >= 0 and out.max() <= 1
        np.testing.assert_allclose(out.sum(axis=1), 1.0, atol=1e-12)


def test_add_and_remove_follow_the_formula_and_keep_the_other_bones_proportions(strip):
    v, f, w = strip
    painter = WeightPainter(v, f, w, distance="euclidean")
    center = 10  # (1.0, 0, 0)
    f_brush = painter.influence(center, radius=0.35, strength=0.8)
    d = np.linalg.norm(v - v[center], axis=1)
    np.testing.assert_allclose(
        f_brush, np.where(d <= 0.35, 0.8 * (1 - (d / 0.35) ** 2) ** 2, 0.0), atol=1e-15
    )
    changed = painter.paint(center, 2, radius=0.35, strength=0.8)
    np.testing.assert_array_equal(changed, np.flatnonzero(f_brush > 0))
    got = painter.weights
    expected_b = 0.2 + f_brush * 0.8
    np.testing.assert_allclose(got[:, 2], expected_b, atol=1e-15)
    np.testing.assert_allclose(got[:, 0] / got[:, 1], 0.5 / 0.3, rtol=1e-12)  # proportions kept
    painter.paint(center, 2, radius=0.35, strength=0.8, mode="remove")
    np.testing.assert_allclose(painter.weights[:, 2], expected_b * (1 - f_brush), atol=1e-15)


def test_a_full_brush_makes_the_bone_alone_and_removing_its_only_weight_keeps_it(strip):
    v, f, w = strip
    painter = WeightPainter(v, f, w, distance="euclidean")
    painter.paint(0, 1, radius=10.0, strength=1.0, falloff="constant")
    np.testing.assert_array_equal(painter.weights, np.tile([0.0, 1.0, 0.0], (63, 1)))
    assert len(painter.paint(5, 1, radius=10.0, strength=0.5, mode="remove")) == 0  # nowhere to go
    assert painter.n_undo == 1


def test_the_geodesic_brush_does_not_jump_the_gap():
    v, f = hairpin(gap=0.2)
    w = np.tile([1.0, 0.0], (len(v), 1))
    lower = np.flatnonzero((np.abs(v[:, 1]) < 1e-12) & (v[:, 2] == 0.1))
    center = int(lower[np.argmin(np.abs(v[lower, 0] - 0.5))])  # the middle of the lower arm
    upper_arm = v[:, 1] > 0.2 - 1e-12
    for distance, leaks in (("euclidean", True), ("geodesic", False)):
        painter = WeightPainter(v, f, w, distance=distance)
        touched = painter.paint(center, 1, radius=0.3, strength=1.0)
        assert np.any(upper_arm[touched]) == leaks, distance
    geodesic = WeightPainter(v, f, w).distances(center, radius=0.35)
    same_row = lower[np.abs(v[lower, 0] - 0.5) < 0.3]
    np.testing.assert_allclose(
        geodesic[same_row], np.abs(v[same_row, 0] - v[center, 0]), atol=1e-12
    )


def test_undo_redo_and_strokes(strip):
    v, f, w = strip
    painter = WeightPainter(v, f, w, bone_names=["a", "b", "c"])
    start = painter.weights
    painter.paint([3, 4, 5, 6], "c", radius=0.25, strength=0.5)  # a stroke: one step
    after_stroke = painter.weights
    painter.paint(15, "a", radius=0.3, strength=1.0, mode="remove")
    assert painter.n_undo == 2
    assert painter.undo() and painter.undo() and not painter.undo()
    np.testing.assert_array_equal(painter.weights, start)
    assert painter.redo()
    np.testing.assert_array_equal(painter.weights, after_stroke)
    painter.paint(0, "b", radius=0.2)
    assert painter.n_redo == 0 and not painter.redo()


def test_a_stroke_painted_in_several_joined_calls_is_one_undo_step_and_equals_one_call(strip):
    """A mouse stroke arrives in pieces (`Figure.on_pick` merges what the drag outruns): joined, the
    pieces give the weights of the whole stroke in one call, and one undo takes them all back."""
    v, f, w = strip
    whole = WeightPainter(v, f, w)
    whole.paint(15, 0, radius=0.3)
    whole.paint([3, 4, 5, 6, 7], 2, radius=0.25, strength=0.5)
    pieces = WeightPainter(v, f, w)
    pieces.paint(15, 0, radius=0.3)  # an earlier stroke, its own step
    after_first = pieces.weights
    pieces.paint([3, 4], 2, radius=0.25, strength=0.5)
    pieces.paint([5], 2, radius=0.25, strength=0.5, join=True)
    pieces.paint([6, 7], 2, radius=0.25, strength=0.5, join=True)
    np.testing.assert_array_equal(pieces.weights, whole.weights)
    assert pieces.n_undo == 2
    assert pieces.undo()
    np.testing.assert_array_equal(pieces.weights, after_first)
    assert pieces.undo() and not pieces.undo()
    np.testing.assert_array_equal(pieces.weights, w)
    # after undo there is nothing to join: a joined dab makes a step of its own
    pieces.redo()
    pieces.undo()
    pieces.paint(10, 1, radius=0.2, join=True)
    assert pieces.n_undo == 1 and pieces.undo()
    np.testing.assert_array_equal(pieces.weights, w)


def test_a_stroke_that_starts_by_changing_nothing_joins_its_later_dabs_into_one_new_step(strip):
    v, f, w = strip
    painter = WeightPainter(v, f, w)
    painter.paint(15, 0, radius=0.3)
    painter.paint(3, 1, radius=0.2, strength=0.0)  # the stroke's first dab changes nothing
    assert painter.n_undo == 1
    before_stroke = painter.weights
    painter.paint(4, 1, radius=0.2, join=True)
    painter.paint(5, 1, radius=0.2, join=True)
    assert painter.n_undo == 2  # the earlier stroke's step was not extended
    painter.undo()
    np.testing.assert_array_equal(painter.weights, before_stroke)


def test_save_and_load(strip, tmp_path):
    v, f, w = strip
    painter = WeightPainter(v, f, w, bone_names=["a", "b", "c"])
    painter.paint(10, "b", radius=0.5, strength=0.7)
    painted = painter.weights
    path = painter.save(tmp_path / "painted.npz")
    fresh = WeightPainter(v, f, w, bone_names=["a", "b", "c"])
    fresh.load(path)
    np.testing.assert_array_equal(fresh.weights, painted)
    assert fresh.undo()
    np.testing.assert_array_equal(fresh.weights, w)
    other = WeightPainter(v, f, w, bone_names=["x", "y", "z"])
    with pytest.raises(ValueError, match=r"painted for the bones \['a', 'b', 'c'\]"):
        other.load(path)
    small = tpskin.assets.grid(3, 3)
    small = WeightPainter(small.vertices, small.faces, w[:9])
    with pytest.raises(
        ValueError, match=r"must have shape \(n_vertices, n_bones\) = \(9, 3\), got \(63, 3\)"
    ):
        small.load(path)


def test_painted_weights_drive_skinning(strip):
    v, f, w = strip
    painter = WeightPainter(v, f, w)
    painter.paint(0, 1, radius=10.0, strength=1.0, falloff="constant")
    transforms = np.stack([np.eye(4), tpskin.rotation([0, 0, 1], 0.7, center=[1, 0, 0]), np.eye(4)])
    np.testing.assert_allclose(
        tpskin.linear_blend_skinning(v, painter.weights, transforms),
        tpskin.apply_transform(transforms[1], v),
        atol=1e-12,
    )


def test_errors_name_what_and_where(strip):
    v, f, w = strip
    painter = WeightPainter(v, f, w, bone_names=["a", "b", "c"])
    with pytest.raises(
        ValueError, match=r"center = 63 is not a vertex: expected 0 <= center < n_vertices = 63"
    ):
        painter.paint(63, 0, radius=0.1)
    with pytest.raises(ValueError, match=r"bone = 3 is not a bone"):
        painter.paint(0, 3, radius=0.1)
    with pytest.raises(ValueError, match=r"bone 'd' is not a bone name"):
        painter.paint(0, "d", radius=0.1)
    with pytest.raises(ValueError, match="radius must be a positive distance"):
        painter.paint(0, 0, radius=0.0)
    with pytest.raises(ValueError, match=r"strength must be in \[0, 1\]"):
        painter.paint(0, 0, radius=0.1, strength=1.5)
    with pytest.raises(ValueError, match="mode must be 'add' or 'remove'"):
        painter.paint(0, 0, radius=0.1, mode="smooth")
    with pytest.raises(ValueError, match="falloff must be one of"):
        painter.paint(0, 0, radius=0.1, falloff="gauss")
    with pytest.raises(ValueError, match="bone_names must name the 3 bones"):
        WeightPainter(v, f, w, bone_names=["a"])
    with pytest.raises(ValueError, match="distance must be 'geodesic' or 'euclidean'"):
        WeightPainter(v, f, w, distance="air")
    with pytest.raises(ValueError, match="sums to"):
        WeightPainter(v, f, 2 * w)
    assert painter.n_undo == 0  # nothing failed half way

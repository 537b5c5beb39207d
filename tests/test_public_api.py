"""The package's public names: what ``tpskin.__all__`` listed before the file formats moved to
modules of their own (``collada``, the ``gltf`` package, ``rig``) is still listed, and the names a
notebook reads from a format's former module still answer there."""

import importlib
from pathlib import Path

import pytest
from test_layout import _import_graph, _imports

import tpskin

PACKAGE = Path(tpskin.__file__).parent

#: ``tpskin.__all__`` before the move (the package may gain names, never lose one).
ALL_BEFORE = """
    assets Mesh OFFError OFFWarning read_off read_off_text write_off format_off one_ring
    one_ring_csr vertex_faces vertex_faces_csr unique_edges face_adjacency boundary_edges
    boundary_loops euler_characteristic ManifoldReport check_manifold HalfEdges half_edges
    face_normals face_areas face_angles vertex_normals vertex_normals_loop NORMAL_WEIGHTINGS
    rotation_matrix translation scaling reflection rotation homogeneous compose rigid_inverse
    apply_transform is_rotation is_rigid rigid_log rigid_exp quaternion_from_axis_angle
    quaternion_to_axis_angle quaternion_from_matrix quaternion_to_matrix quaternion_multiply
    quaternion_conjugate quaternion_normalize quaternion_rotate quaternion_slerp
    dual_quaternion_from_transform dual_quaternion_to_transform dual_quaternion_multiply
    dual_quaternion_normalize dual_quaternion_transform_points twist twist_loop bend taper
    position_translation segment_transform segment_transform_loop labels_by_plane labels_along_axis
    blend_shapes ffd_lattice bernstein ffd Skeleton forward_kinematics forward_kinematics_loop
    skinning_transforms skinning_transforms_loop point_segment_distance nearest_bone rigid_weights
    inverse_distance_weights geodesic_distance geodesic_weights bone_heat_weights normalize_weights
    to_sparse to_dense validate_weights rigid_skinning rigid_skinning_loop linear_blend_skinning
    linear_blend_skinning_loop quaternion_blend_skinning bone_dual_quaternions
    dual_quaternion_skinning exponential_map_skinning enclosed_volume ring_radius Keyframes Clip
    interpolate_keyframes parse_collada_animation read_collada_animation ColladaChannel
    parse_collada_channels read_collada_channels collada_clip Character HUMANOID_JOINTS
    SKINNING_METHODS GLTFError GLTFClip read_gltf write_gltf LaplacianDeformer laplacian_deform
    smooth_base local_frames detail_offsets add_details multiresolution_edit FALLOFFS WeightPainter
""".split()


def test_every_name_the_package_listed_is_still_listed_and_bound():
    missing = [name for name in ALL_BEFORE if name not in tpskin.__all__]
    assert not missing, f"tpskin.__all__ lost {missing}"
    unbound = [name for name in tpskin.__all__ if not hasattr(tpskin, name)]
    assert not unbound


@pytest.mark.parametrize(
    ("former", "name", "home"),
    [
        ("animation", "parse_collada_animation", "collada"),
        ("animation", "read_collada_animation", "collada"),
        ("animation", "ColladaChannel", "collada"),
        ("animation", "parse_collada_channels", "collada"),
        ("animation", "read_collada_channels", "collada"),
        ("animation", "collada_clip", "collada"),
    ],
)
def test_a_moved_name_still_answers_in_its_former_module(former, name, home):
    assert tpskin.__all__  # the package binds its names (and the moved ones in their former homes)
    old = importlib.import_module(f"tpskin.{former}")
    new = importlib.import_module(f"tpskin.{home}")
    assert getattr(old, name) is getattr(new, name) is getattr(tpskin, name)
    assert name not in old.__all__  # listed once, by its home


def test_the_gltf_package_keeps_the_names_of_the_former_module():
    from tpskin import gltf

    former = """GLTFError GLTFClip read_gltf write_gltf COMPONENT_TYPES TYPE_SIZES FILE_WEIGHT_SUM_TOL
    BIND_RIGID_TOL MAX_ZERO_VALUES MAX_ABS GLB_MAGIC Z_UP_FROM_Y_UP CHUNK_JSON CHUNK_BIN""".split()
    assert [name for name in former if not hasattr(gltf, name)] == []
    assert gltf.__all__ == ["GLTFError", "GLTFClip", "read_gltf", "write_gltf"]


def test_the_lecture_excerpts_stay_with_the_keyframes():
    from tpskin import animation

    for name in ("LECTURE_ELBOW_ROTATE_Y", "LECTURE_RIGHT_ARM", "LECTURE_ARM_BONES"):
        assert name in vars(animation)


def _imported_modules(path):
    """The tpskin modules (short names) that the file ``path`` imports: tests/test_layout.py's scan."""
    modules = set(_import_graph())
    return {m.split(".")[1] for m in _imports(path, modules) if m.count(".") >= 1}


FORMATS = {"collada", "gltf", "rig"}


@pytest.mark.parametrize("concept", ["animation", "character", "skeleton", "mesh"])
def test_the_concept_modules_never_import_the_formats(concept):
    assert not _imported_modules(PACKAGE / f"{concept}.py") & FORMATS


def test_the_formats_import_the_concepts_they_carry():
    assert "animation" in _imported_modules(PACKAGE / "collada.py")
    assert {"animation", "skeleton"} <= _imported_modules(PACKAGE / "rig.py")
    reading = PACKAGE / "gltf" / "_reading.py"
    assert {"animation", "character", "skeleton"} <= _imported_modules(reading)

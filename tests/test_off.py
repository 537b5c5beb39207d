"""Tests of tpskin.off: the lecture's cube, each accepted variant of the format (Geomview's face
colours, CGAL's extra lines), each rejection with its line number, round trips, and independent
readers. The fast path behind `read_off` is tested in test_fast_off.py; here every file is read both
with and without it (``kernels="numpy"``), and the two must agree."""

import math
import pickle
import re
import tracemalloc

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import tpskin
from tpskin import (
    Mesh,
    OFFError,
    OFFWarning,
    assets,
    format_off,
    read_off,
    read_off_text,
    write_off,
)
from tpskin.assets import LECTURE_CUBE_OFF, LECTURE_TRUNCATED_OFF

CUBE = LECTURE_CUBE_OFF
CUBE_VERTICES = np.array(
    [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 0], [1, 0, 1], [0, 1, 1], [1, 1, 1]],
    dtype=np.float64,
)
CUBE_QUADS = [[0, 1, 4, 2], [1, 5, 7, 4], [3, 6, 7, 5], [2, 6, 3, 0], [2, 4, 7, 6], [0, 3, 5, 1]]


# ------------------------------------------------------------------------------------------------
# helpers


def _bytes(text):
    return text.encode("utf-8") if isinstance(text, str) else text


def assert_same_mesh(a, b):
    """Bit-identical arrays (the sign of zero included), same dtypes, same polygons and extras."""
    assert a.vertices.dtype == b.vertices.dtype == np.float64
    np.testing.assert_array_equal(a.vertices.view(np.uint64), b.vertices.view(np.uint64))
    assert a.faces.dtype == b.faces.dtype == np.int64
    np.testing.assert_array_equal(a.faces, b.faces)
    assert (a.polygons is None) == (b.polygons is None)
    if a.polygons is not None:
        assert len(a.polygons) == len(b.polygons)
        for p, q in zip(a.polygons, b.polygons, strict=True):
            assert p.dtype == q.dtype == np.int64
            np.testing.assert_array_equal(p, q)
    for name in ("vertex_colors", "face_colors"):
        x, y = getattr(a, name), getattr(b, name)
        assert (x is None) == (y is None), name
        if x is not None:
            assert x.dtype == y.dtype, name
            np.testing.assert_array_equal(x, y)
    assert a.extras.keys() == b.extras.keys()
    for key, value in a.extras.items():
        if isinstance(value, np.ndarray):
            assert value.dtype == b.extras[key].dtype, key
            np.testing.assert_array_equal(value, b.extras[key])
        else:
            assert value == b.extras[key], key


def parse_both(text, name="test.off", **options):
    """Read with the fast path and without it, check that they agree, return the mesh."""
    data = _bytes(text)
    fast = read_off_text(data, name=name, **options)
    careful = read_off_text(data, name=name, kernels="numpy", **options)
    assert_same_mesh(fast, careful)
    return fast


def assert_cube(mesh):
    np.testing.assert_array_equal(mesh.vertices, CUBE_VERTICES)
    assert [p.tolist() for p in mesh.polygons] == CUBE_QUADS


def torus(n_around=40, n_tube=20):
    """A triangulated torus with counter-clockwise faces (outward normals)."""
    return assets.torus(n_around, n_tube)


# ------------------------------------------------------------------------------------------------
# the lecture's cube


def test_lecture_cube_has_12_triangles_and_6_quads():
    cube = parse_both(CUBE)
    assert (cube.n_vertices, cube.n_faces, len(cube.polygons)) == (8, 12, 6)
    assert_cube(cube)
    # the fan of each quad (a, b, c, d) is (a, b, c), (a, c, d), in the file's order
    expected = [t for a, b, c, d in CUBE_QUADS for t in ([a, b, c], [a, c, d])]
    assert cube.faces.tolist() == expected
    assert cube.extras["face_to_polygon"].tolist() == [0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5]
    assert cube.extras["n_edges"] == 12 and cube.extras["keyword"] == "OFF"
    assert cube.face_colors is None and cube.vertex_colors is None
    assert cube.n_vertices - cube.extras["n_edges"] + len(cube.polygons) == 2  # Euler


def test_lecture_cube_orientation_is_kept_as_written():
    """The reader does not reorient: every directed edge appears once and its reverse once (a
    closed, consistently oriented surface), and the lecture's quads all turn the same way: their
    normals (b - a) x (c - a) are unit axes pointing into the cube."""
    cube = read_off_text(CUBE)
    directed = {(p[i], p[(i + 1) % 4]) for p in cube.polygons for i in range(4)}
    assert len(directed) == 24
    assert all((b, a) in directed for a, b in directed)
    a, b, c = (cube.vertices[cube.faces[:, i]] for i in range(3))
    normals = np.cross(b - a, c - a)
    np.testing.assert_array_equal(np.sort(np.abs(normals), axis=1), [[0, 0, 1]] * 12)
    centres = (a + b + c) / 3
    assert np.all(np.einsum("ij,ij->i", normals, centres - 0.5) < 0)


def test_lecture_cube_matches_libigl(tmp_path):
    """libigl splits quads into the same fans."""
    igl = pytest.importorskip("igl")
    path = tmp_path / "cube.off"
    path.write_text(CUBE)
    cube = read_off(path)
    vertices, faces = igl.read_triangle_mesh(str(path))
    np.testing.assert_array_equal(cube.vertices, vertices)
    np.testing.assert_array_equal(cube.faces, faces)


# ------------------------------------------------------------------------------------------------
# accepted variants: each reads as the cube, by both paths

COMMENTED = """# the lecture's cube
# made by hand

OFF # keyword
# the counts come next

8 6 12  # 12 edges
0 0 0   # vertex 0
1 0 0
# a comment between vertices
0 1 0
0 0 1

1 1 0
1 0 1
0 1 1
1 1 1
# faces
4 0 1 4 2
4 1 5 7 4 #
4 3 6 7 5

4 2 6 3 0
4 2 4 7 6
4 0 3 5 1
# the end

"""


def _with_coordinates(text, mapping):
    lines = text.splitlines(keepends=True)
    for i in range(2, 10):
        lines[i] = " ".join(mapping.get(t, t) for t in lines[i].split()) + "\n"
    return "".join(lines)


VARIANTS = {
    "comments and blank lines anywhere": COMMENTED,
    "CRLF": CUBE.replace("\n", "\r\n"),
    "CR only": CUBE.replace("\n", "\r"),
    "commented CRLF": COMMENTED.replace("\n", "\r\n"),
    "tabs": CUBE.replace(" ", "\t"),
    "several spaces and trailing whitespace": CUBE.replace(" ", "   ").replace("\n", "  \n"),
    "indented lines": CUBE.replace("\n", "\n  "),
    "no final newline": CUBE.rstrip("\n"),
    "byte-order mark": "\ufeff" + CUBE,
    "counts on the header line": CUBE.replace("OFF\n8 6 12", "OFF 8 6 12"),
    "ModelNet's OFF glued to the counts": CUBE.replace("OFF\n8 6 12", "OFF8 6 12"),
    "edge count 0": CUBE.replace("8 6 12", "8 6 0"),
    "wrong edge count": CUBE.replace("8 6 12", "8 6 99"),
    "scientific notation": _with_coordinates(CUBE, {"0": "0.0e+00", "1": "1E0"}),
    "decimals": _with_coordinates(CUBE, {"0": "0.", "1": "1.000"}),
    "leading zeros": _with_coordinates(CUBE, {"0": "-0.0", "1": "001"}),
    "plus signs": _with_coordinates(CUBE, {"1": "+1"}).replace("\n4 ", "\n+4 "),
}


@pytest.mark.parametrize("text", VARIANTS.values(), ids=VARIANTS.keys())
def test_variants_read_as_the_cube(text):
    cube = parse_both(text)
    assert_cube(cube)
    assert cube.n_faces == 12


def test_missing_edge_count_is_none():
    cube = parse_both(CUBE.replace("8 6 12", "8 6"))
    assert_cube(cube)
    assert cube.extras["n_edges"] is None


def test_blank_lines_and_comments_before_the_header_and_between_counts():
    text = "\n\n# made by tpskin\n\nOFF\n\n# counts:\n\n8 6 12\n" + CUBE.split("8 6 12\n", 1)[1]
    assert_cube(parse_both(text))


def test_negative_zero_and_extreme_floats_read_exactly():
    text = "OFF\n3 1 0\n-0.0 5e-324 1.7976931348623157e308\n-1e-300 0.1 -2.5e-308\n1 2 3\n3 0 1 2\n"
    mesh = parse_both(text)
    expected = np.array(
        [[-0.0, 5e-324, 1.7976931348623157e308], [-1e-300, 0.1, -2.5e-308], [1, 2, 3]]
    )
    np.testing.assert_array_equal(mesh.vertices.view(np.uint64), expected.view(np.uint64))
    assert np.signbit(mesh.vertices[0, 0])


TRIANGLE = "0 0 0{}\n1 0 0{}\n0 1 0{}\n"


def test_coff_integer_rgba_vertex_colours():
    text = "COFF\n3 1 3\n" + TRIANGLE.format(" 255 0 0 255", " 0 255 0 255", " 0 0 255 128")
    mesh = parse_both(text + "3 0 1 2\n")
    assert mesh.vertex_colors.dtype == np.int64
    np.testing.assert_array_equal(
        mesh.vertex_colors, [[255, 0, 0, 255], [0, 255, 0, 255], [0, 0, 255, 128]]
    )
    np.testing.assert_array_equal(mesh.vertices, [[0, 0, 0], [1, 0, 0], [0, 1, 0]])
    assert mesh.extras["keyword"] == "COFF"


def test_coff_float_rgb_vertex_colours_stay_floats():
    """'1.0 0 0' is red in floats; one float-written component makes the whole block float."""
    text = "COFF\n3 1 3\n" + TRIANGLE.format(" 1.0 0 0", " 0 1 0", " 0 0 1") + "3 0 1 2\n"
    mesh = parse_both(text)
    assert mesh.vertex_colors.dtype == np.float64
    np.testing.assert_array_equal(mesh.vertex_colors, np.eye(3))


def test_noff_normals_and_stoff_texture_coordinates():
    text = "STCNOFF\n3 1 3\n" + TRIANGLE.format(
        " 0 0 1 255 0 0 0.25 0.5", " 0 0 1 0 255 0 1 0", " 0 0 -1 0 0 255 0 1e-1"
    )
    mesh = parse_both(text + "3 0 1 2\n")
    np.testing.assert_array_equal(mesh.extras["normals"], [[0, 0, 1], [0, 0, 1], [0, 0, -1]])
    np.testing.assert_array_equal(mesh.vertex_colors, [[255, 0, 0], [0, 255, 0], [0, 0, 255]])
    np.testing.assert_array_equal(mesh.extras["texture_coords"], [[0.25, 0.5], [1, 0], [0, 0.1]])
    np.testing.assert_array_equal(mesh.vertices, [[0, 0, 0], [1, 0, 0], [0, 1, 0]])


@pytest.mark.parametrize("keyword", ["NOFF", "CNOFF", "NCOFF", "STOFF", "STNOFF"])
def test_vertex_extras_go_in_extras(keyword):
    normal = " 0 0 1" if "N" in keyword else ""
    color = " 10 20 30" if "C" in keyword else ""
    texture = " 0.5 0.5" if "ST" in keyword else ""
    text = f"{keyword}\n3 1 3\n" + TRIANGLE.format(*[normal + color + texture] * 3) + "3 0 1 2\n"
    mesh = parse_both(text)
    assert ("normals" in mesh.extras) == ("N" in keyword)
    assert ("texture_coords" in mesh.extras) == ("ST" in keyword)
    assert (mesh.vertex_colors is not None) == ("C" in keyword)
    np.testing.assert_array_equal(mesh.vertices, [[0, 0, 0], [1, 0, 0], [0, 1, 0]])


@pytest.mark.parametrize(
    ("colour", "dtype"),
    [(" 255 128 0", np.int64), (" 255 128 0 64", np.int64), (" 1.0 0.5 0", np.float64)],
)
def test_face_colours(colour, dtype):
    text = "OFF\n4 2 5\n" + TRIANGLE.format("", "", "") + "1 1 0\n"
    text += f"3 0 1 2{colour}\n3 1 3 2{colour}\n"
    mesh = parse_both(text)
    assert mesh.face_colors.dtype == dtype
    assert "face_color_sizes" not in mesh.extras and "face_colormap_index" not in mesh.extras
    expected = [float(t) for t in colour.split()]
    np.testing.assert_array_equal(mesh.face_colors, [expected, expected])
    assert mesh.faces.tolist() == [[0, 1, 2], [1, 3, 2]]


def test_polygons_of_any_size_are_fan_triangulated():
    """A triangle, a quad, a pentagon and a hexagon (with colours): k - 2 triangles each."""
    text = "OFF\n7 4 0\n" + "".join(f"{math.cos(a)!r} {math.sin(a)!r} 0\n" for a in range(7))
    text += "3 0 1 2 9 9 9\n4 0 1 2 3 1 2 3\n5 0 1 2 3 4 4 5 6\n6 6 5 4 3 2 1 0 0 0\n"
    mesh = parse_both(text)
    assert [len(p) for p in mesh.polygons] == [3, 4, 5, 6]
    assert mesh.n_faces == 1 + 2 + 3 + 4
    assert mesh.extras["face_to_polygon"].tolist() == [0, 1, 1, 2, 2, 2, 3, 3, 3, 3]
    assert mesh.faces[6:].tolist() == [[6, 5, 4], [6, 4, 3], [6, 3, 2], [6, 2, 1]]
    assert mesh.face_colors.tolist() == [[9, 9, 9], [1, 2, 3], [4, 5, 6], [0, 0, 0]]


# ------------------------------------------------------------------------------------------------
# Geomview's face colours and CGAL's extra lines: files their own tools read

# A Geomview-style pyramid (as in Geomview's examples): each face has its own colour spec, none,
# a colormap index, r g b or r g b a, integers 0-255 or floats 0-1.
GEOMVIEW_PYRAMID = """OFF
# a pyramid, each face its own colour
5 5 8
0 0 0
1 0 0
1 1 0
0 1 0
0.5 0.5 1
4 3 2 1 0              # the base: no colour (the viewer's default)
3 0 1 4 2              # colormap index 2
3 1 2 4 1.0 0.0 0.0    # r g b
3 2 3 4 0 0.5 1 0.5    # r g b a
3 3 0 4 0.0 1.0 0.0 1.0
"""

# A CGAL-style file (as in CGAL's demo data): one face line more than the counts declare.
CGAL_EXTRA_FACE = """OFF
4 4 6
0 0 0
1 0 0
0 1 0
0 0 1
3 0 1 3
3 0 3 2
3 0 2 1
3 1 2 3
3 1 2 3
"""


def test_geomview_face_colours_each_face_its_own():
    mesh = parse_both(GEOMVIEW_PYRAMID, name="pyramid.off")
    assert [len(p) for p in mesh.polygons] == [4, 3, 3, 3, 3]
    assert mesh.extras["face_color_sizes"].tolist() == [0, 1, 3, 4, 4]
    assert mesh.extras["face_color_sizes"].dtype == np.int64
    assert mesh.extras["face_colormap_index"].tolist() == [-1, 2, -1, -1, -1]
    # float colours: float64; an r g b face gets an opaque alpha, faces without r g b zeros
    assert mesh.face_colors.dtype == np.float64
    np.testing.assert_array_equal(
        mesh.face_colors,
        [[0, 0, 0, 0], [0, 0, 0, 0], [1, 0, 0, 1], [0, 0.5, 1, 0.5], [0, 1, 0, 1]],
    )
    assert not np.isnan(mesh.face_colors).any()
    assert mesh.faces[:2].tolist() == [[3, 2, 1], [3, 1, 0]]


def test_face_colours_of_integers_only_stay_int64_and_rgb_gets_alpha_255():
    text = "OFF\n4 3 0\n" + TRIANGLE.format("", "", "") + "1 1 0\n"
    text += "3 0 1 2 10 20 30\n3 1 3 2 1 2 3 4\n3 0 2 3\n"
    mesh = parse_both(text)
    assert mesh.face_colors.dtype == np.int64
    assert mesh.face_colors.tolist() == [[10, 20, 30, 255], [1, 2, 3, 4], [0, 0, 0, 0]]
    assert mesh.extras["face_color_sizes"].tolist() == [3, 4, 0]
    assert "face_colormap_index" not in mesh.extras


def test_colormap_indices_only_give_no_rgb_colours():
    text = "OFF\n4 2 0\n" + TRIANGLE.format("", "", "") + "1 1 0\n3 0 1 2 0\n3 1 3 2 300\n"
    mesh = parse_both(text)
    assert mesh.face_colors is None
    assert mesh.extras["face_color_sizes"].tolist() == [1, 1]
    assert mesh.extras["face_colormap_index"].tolist() == [0, 300]  # not a colour: not 0..255


def test_a_quad_declared_as_a_triangle_reads_as_a_colormap_index():
    """The format cannot tell them apart: one number after a face's indices is its colour."""
    cube = parse_both(_cube_line(11, "3 0 1 4 2"))
    assert cube.polygons[0].tolist() == [0, 1, 4]
    assert cube.extras["face_colormap_index"].tolist() == [2, -1, -1, -1, -1, -1]


def test_cgal_extra_face_line_is_ignored_with_a_warning(tmp_path):
    with pytest.warns(OFFWarning) as caught:
        mesh = parse_both(CGAL_EXTRA_FACE, name="cgal.off")
    assert mesh.n_faces == 4 and mesh.faces[3].tolist() == [1, 2, 3]
    assert len(caught) == 2  # one per path
    warning = caught[0].message
    assert str(warning) == (
        "cgal.off, line 11: 1 line of data after the last of the 4 faces declared on line 2, "
        "from this one on ('3 1 2 3'), ignored: the mesh is read as declared (strict=True makes "
        "this an error)"
    )
    assert (warning.path, warning.line) == ("cgal.off", 11)
    assert caught[0].filename == __file__  # the warning points at the caller of read_off
    assert isinstance(warning, UserWarning) and tpskin.OFFWarning is OFFWarning
    assert pickle.loads(pickle.dumps(warning)).line == 11

    path = tmp_path / "cgal.off"
    path.write_text(CGAL_EXTRA_FACE + "# the end\n\n3 0 1 2\n")
    with pytest.warns(OFFWarning, match=rf"^{re.escape(str(path))}, line 11: 2 lines of data"):
        read_off(path)


def test_face_colours_of_each_face_its_own_write_back_as_read():
    mesh = read_off_text(GEOMVIEW_PYRAMID)
    text = format_off(mesh)
    assert text.splitlines()[-5:] == [
        "4 3 2 1 0",
        "3 0 1 4 2",
        "3 1 2 4 1.0 0.0 0.0",
        "3 2 3 4 0.0 0.5 1.0 0.5",
        "3 3 0 4 0.0 1.0 0.0 1.0",
    ]
    assert_same_mesh(parse_both(text), mesh)
    ints = read_off_text(
        "OFF\n3 2 0\n" + TRIANGLE.format("", "", "") + "3 0 1 2 9\n3 0 2 1 1 2 3\n"
    )
    assert format_off(ints).splitlines()[-2:] == ["3 0 1 2 9", "3 0 2 1 1 2 3"]
    assert format_off(ints, colors=False).splitlines()[-2:] == ["3 0 1 2", "3 0 2 1"]


def test_write_rejects_bad_face_colour_sizes():
    mesh = read_off_text(GEOMVIEW_PYRAMID)
    bad = mesh.copy()
    bad.extras["face_color_sizes"] = np.array([0, 1, 3, 4, 2])
    with pytest.raises(ValueError, match=r'"face_color_sizes"\]\[4\] is 2: expected 0, 1, 3 or 4'):
        format_off(bad)
    bad = mesh.copy()
    bad.extras["face_colormap_index"] = np.array([-1, -1, -1, -1, -1])
    with pytest.raises(ValueError, match=r"is -1, but .* is 1: a colormap index is a non-negative"):
        format_off(bad)
    bad = mesh.copy()
    del bad.extras["face_colormap_index"]
    with pytest.raises(ValueError, match=r'but mesh.extras\["face_colormap_index"\] is missing'):
        format_off(bad)
    bad = mesh.copy()
    bad.face_colors = bad.face_colors[:, :3]
    with pytest.raises(ValueError, match=r"mesh.face_colors must have shape \(n_polygons, 4\)"):
        format_off(bad)
    with pytest.raises(ValueError, match=r'"face_color_sizes"\] must have shape \(n_faces,\)'):
        format_off(mesh, triangulate=True)  # one colour per polygon, but triangles written


STRICT_REJECTIONS = {
    "CGAL's extra face": (
        CGAL_EXTRA_FACE,
        11,
        "unexpected data after the last of the 4 faces declared on line 2 ('3 1 2 3'): the "
        "counts must match the file (strict=True)",
    ),
    "data after the last face": (
        CUBE + "4 0 1 2 3\n",
        17,
        "unexpected data after the last of the 6 faces declared on line 2 ('4 0 1 2 3')",
    ),
    "number after the last face": (CUBE + "# end\n0\n", 18, "after the last of the 6"),
    "fewer faces declared": (CUBE.replace("8 6 12", "8 5 12"), 16, "of the 5 faces declared"),
}


@pytest.mark.parametrize(
    ("text", "line", "reason"), STRICT_REJECTIONS.values(), ids=STRICT_REJECTIONS.keys()
)
def test_strict_rejects_data_after_the_faces(text, line, reason):
    for kernels in ("auto", "numpy"):
        with pytest.raises(OFFError) as caught:
            read_off_text(text, name="cube.off", strict=True, kernels=kernels)
        assert (caught.value.path, caught.value.line) == ("cube.off", line)
        assert reason in caught.value.reason, caught.value.reason
        with pytest.warns(OFFWarning, match=rf"^cube\.off, line {line}: "):
            read_off_text(text, name="cube.off", kernels=kernels)


def test_all_triangles_means_no_polygons():
    mesh = parse_both("OFF\n3 1 0\n" + TRIANGLE.format("", "", "") + "3 0 2 1\n")
    assert mesh.polygons is None and "face_to_polygon" not in mesh.extras
    assert mesh.faces.tolist() == [[0, 2, 1]]


def test_degenerate_faces_and_unused_vertices_are_kept():
    mesh = parse_both("OFF\n4 1 0\n" + TRIANGLE.format("", "", "") + "5 5 5\n3 0 0 1\n")
    assert mesh.n_vertices == 4 and mesh.faces.tolist() == [[0, 0, 1]]


@pytest.mark.parametrize("text", ["OFF\n0 0 0\n", "OFF\n0 0 0", "OFF 0 0 0\n# nothing\n\n"])
def test_empty_mesh(text):
    mesh = parse_both(text)
    assert mesh.vertices.shape == (0, 3) and mesh.faces.shape == (0, 3)


def test_vertices_without_faces():
    mesh = parse_both("OFF\n3 0 0\n" + TRIANGLE.format("", "", ""))
    assert mesh.n_vertices == 3 and mesh.n_faces == 0


def test_latin1_comment_is_ignored():
    data = CUBE.replace("OFF\n", "OFF # cub\xe9\n").encode("latin-1")
    assert_cube(parse_both(data))


def test_read_off_takes_str_and_path(tmp_path):
    path = tmp_path / "cube.off"
    path.write_text(CUBE)
    for given_path in (path, str(path)):
        assert_cube(read_off(given_path))
    assert_cube(read_off_text(CUBE.encode()))
    with pytest.raises(TypeError, match="str or bytes"):
        read_off_text(42)
    assert_cube(tpskin.read_off(path))  # the package exports it


# ------------------------------------------------------------------------------------------------
# rejections: the message names the file, the line and what was expected

TRI = "OFF\n3 1 3\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"


def _cube_line(line, new):
    lines = CUBE.splitlines()
    lines[line - 1] = new
    return "\n".join(lines) + "\n"


REJECTIONS = {
    "missing coordinate": (
        _cube_line(10, "1 1"),
        10,
        "expected 3 vertex coordinates, got 2 ('1 1')",
    ),
    "extra coordinate": (_cube_line(5, "0 1 0 1"), 5, "expected 3 vertex coordinates, got 4"),
    "a coordinate on the wrong line": (
        CUBE.replace("1 0 0\n0 1 0\n", "1 0\n0 0 1 0\n"),
        4,
        "expected 3 vertex coordinates, got 2 ('1 0')",
    ),
    "two indices on the wrong line": (
        CUBE.replace("4 1 5 7 4\n4 3 6 7 5", "4 1 5 7 4 3 6\n7 5"),
        12,
        "the face declares 4 vertices but 6 numbers follow ('4 1 5 7 4 3 6')",
    ),
    "triangles, an index on the wrong line": (
        TRI.replace("3 1 3", "3 2 3").replace("3 0 1 2\n", "3 0 1\n2 3 0 1 2\n"),
        6,
        "the face declares 3 vertices but lists 2 indices ('3 0 1')",
    ),
    "colours without COFF": (_cube_line(3, "0 0 0 255 0 0"), 3, "the header would then say COFF"),
    "non-numeric token": (
        _cube_line(4, "1 zero 0"),
        4,
        "expected a number for coordinate y, got 'zero'",
    ),
    "decimal comma": (_cube_line(4, "1,5 0 0"), 4, "expected a number for coordinate x, got '1,5'"),
    "NaN": (_cube_line(6, "0 0 NaN"), 6, "coordinate z must be finite, got 'NaN'"),
    "infinity": (_cube_line(6, "-inf 0 0"), 6, "coordinate x must be finite, got '-inf'"),
    "overflow": (_cube_line(6, "1e309 0 0"), 6, "got '1e309', which overflows float64"),
    "hexadecimal": (_cube_line(6, "0x1 0 0"), 6, "got '0x1'"),
    "vertices on one line": ("OFF\n8 6 12\n0 0 0\n1 0 0\n0 1 0\n" + "0 " * 15, 6, "got 15"),
    "file ends in the vertices": (
        "OFF\n4 0 0\n0 0 0\n1 0 0\n0 1 0\n# the end\n",
        6,
        "the file ends after 3 of the 4 vertices declared on line 2",
    ),
    "file ends in the faces": (
        "\n".join(CUBE.splitlines()[:14]) + "\n",
        14,
        "the file ends after 4 of the 6 faces declared on line 2",
    ),
    "index out of range": (
        _cube_line(13, "4 1 5 8 4"),
        13,
        "vertex index 8 is out of range: line 2 declares 8 vertices, numbered 0 to 7",
    ),
    "negative index": (_cube_line(11, "4 0 1 -4 2"), 11, "negative vertex index -4"),
    "1-based indices": (TRI.replace("3 0 1 2", "3 1 2 3"), 6, "vertex index 3 is out of range"),
    "float index": (
        TRI.replace("3 0 1 2", "3 0 1.0 2"),
        6,
        "expected integer vertex indices, got '1.0'",
    ),
    "pentagon declared as a triangle": (
        _cube_line(11, "3 0 1 4 2 5"),
        11,
        "the face declares 3 vertices but 5 numbers follow ('3 0 1 4 2 5'); expected 3 indices, "
        "optionally followed by a colour: one colormap index, r g b or r g b a",
    ),
    "face colour of 5 numbers": (
        TRI.replace("3 0 1 2", "3 0 1 2 1 2 3 4 5"),
        6,
        "the face declares 3 vertices but 8 numbers follow",
    ),
    "colormap index not an integer": (
        TRI.replace("3 0 1 2", "3 0 1 2 0.5"),
        6,
        "one number after the face's 3 indices is a colormap index, a non-negative integer; "
        "got '0.5' ('3 0 1 2 0.5')",
    ),
    "negative colormap index": (TRI.replace("3 0 1 2", "3 0 1 2 -1"), 6, "got '-1'"),
    "face colour component not a number": (
        TRI.replace("3 0 1 2", "3 0 1 2 255 red 0"),
        6,
        "expected a number for a colour component, got 'red'",
    ),
    "triangle declared as a quad": (
        _cube_line(11, "4 0 1 4"),
        11,
        "the face declares 4 vertices but lists 3 indices ('4 0 1 4')",
    ),
    "face of two vertices": (
        _cube_line(12, "2 1 5"),
        12,
        "a face needs at least 3 vertices, got 2",
    ),
    "face of no vertices": (_cube_line(12, "0"), 12, "a face needs at least 3 vertices, got 0"),
    "face size not an integer": (_cube_line(12, "four 1 5 7 4"), 12, "expected a face"),
    "too few vertices declared": (
        CUBE.replace("8 6 12", "7 6 12"),
        10,
        "a face needs at least 3 vertices, got 1 ('1 1 1'); a vertex? line 2 declares 7 vertices",
    ),
    "too few float vertices declared": (
        TRI.replace("3 1 3", "2 1 3").replace("0 1 0", "0.5 1 0"),
        5,
        "expected a face: its number of vertices (an integer >= 3), then its vertex indices, "
        "got '0.5 1 0'; a vertex? line 2 declares 2 vertices",
    ),
    "too many vertices declared": (
        CUBE.replace("8 6 12", "9 6 12"),
        11,
        "expected 3 vertex coordinates, got 5 ('4 0 1 4 2'); a face? line 2 declares 9 vertices",
    ),
    "integer colour above 255": (
        TRI.replace("3 0 1 2", "3 0 1 2 256 0 0"),
        6,
        "integer colour components must be in 0..255, got 256",
    ),
    "COFF vertex with 2 colour components": (
        "COFF\n3 1 3\n0 0 0 1 1\n1 0 0 1 1\n0 1 0 1 1\n3 0 1 2\n",
        3,
        "expected 6 or 7 numbers per vertex (x y z r g b [a]) in a COFF file, got 5",
    ),
    "COFF vertex lines disagree": (
        "COFF\n3 1 3\n0 0 0 1 1 1\n1 0 0 1 1 1 1\n0 1 0 1 1 1\n3 0 1 2\n",
        4,
        "expected 6 numbers per vertex (x y z r g b) as on line 3, got 7",
    ),
    "absurd vertex count": (
        "OFF\n1000000000000 1 0\n0 0 0\n3 0 0 0\n",
        2,
        "the counts declare 1000000000000 vertices and 1 faces, one line each, which need at least",
    ),
    "counts not integers": (CUBE.replace("8 6 12", "8.0 6 12"), 2, "expected the counts"),
    "negative count": (
        CUBE.replace("8 6 12", "8 -6 12"),
        2,
        "(non-negative integers), got '8 -6 12'",
    ),
    "too many counts": (CUBE.replace("8 6 12", "8 6 12 1"), 2, "expected the counts"),
    "one count": (CUBE.replace("8 6 12", "8"), 2, "expected the counts"),
    "no counts": ("OFF\n# nothing\n", 2, "the file ends after the header: expected the counts"),
    "binary OFF": ("OFF BINARY\n\x00\x00\x00\x08", 1, "binary OFF is not supported"),
    "no header": (
        CUBE.replace("OFF\n", "", 1),
        1,
        "expected the header keyword 'OFF' before the counts",
    ),
    "unknown header": (CUBE.replace("OFF", "PLY", 1), 1, "expected an OFF header ('OFF', 'COFF'"),
    "lower-case header": (CUBE.replace("OFF", "off", 1), 1, "got 'off'"),
    "repeated prefix": (CUBE.replace("OFF", "CCOFF", 1), 1, "got 'CCOFF'"),
    "4OFF": ("4OFF\n1 0 0\n0 0 0 1\n", 1, "'4OFF' files have 4 or n coordinates"),
    "nOFF": ("nOFF\n3\n1 0 0\n0 0 0\n", 1, "'nOFF' files have 4 or n coordinates"),
    "empty file": ("", 1, "the file is empty: expected an OFF header"),
    "only blank lines": ("\n\n \n", 3, "the file is empty"),
    "only comments": ("# OFF\n# 8 6 12\n", 2, "the file has only comments"),
    "NUL byte": (_cube_line(7, "1\x00 1 0"), 7, r"expected a number for coordinate x, got '1\x00'"),
    "the lecture's listing on the slide 'But' (40 vertices declared, 15 given)": (
        LECTURE_TRUNCATED_OFF,
        18,
        "expected 3 vertex coordinates, got 4 ('3 20 4 1'); a face? line 2 declares 40 vertices",
    ),
}


@pytest.mark.parametrize(("text", "line", "reason"), REJECTIONS.values(), ids=REJECTIONS.keys())
def test_rejections_name_the_file_and_the_line(text, line, reason):
    for kernels, strict in (("auto", False), ("numpy", False), ("auto", True), ("numpy", True)):
        with pytest.raises(OFFError) as caught:
            read_off_text(_bytes(text), name="cube.off", kernels=kernels, strict=strict)
        error = caught.value
        assert str(error).startswith(f"cube.off, line {line}: "), str(error)
        assert reason in error.reason, error.reason
        assert (error.path, error.line) == ("cube.off", line)
        assert isinstance(error, ValueError)


def test_error_names_the_file_as_given_and_pickles(tmp_path):
    path = tmp_path / "bad.off"
    path.write_text(_cube_line(10, "1 1"))
    with pytest.raises(
        OFFError, match=r"bad\.off, line 10: expected 3 vertex coordinates"
    ) as caught:
        read_off(path)
    assert caught.value.path == str(path)
    again = pickle.loads(pickle.dumps(caught.value))
    assert str(again) == str(caught.value) and again.line == 10


def test_absurd_counts_fail_at_once_without_allocating():
    data = b"OFF\n1000000000000 1000000000000 0\n" + b"0 0 0\n" * 170  # about 1 kB
    tracemalloc.start()
    try:
        with pytest.raises(OFFError, match="line 2: the counts declare 1000000000000 vertices"):
            read_off_text(data, name="big.off")
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < 100_000


def test_fewer_lines_than_counts_fails_at_the_end_not_by_allocating():
    """Counts a few times too big but not absurd: the careful path reports where the file ends."""
    text = "OFF\n100 0 0\n" + "0 0 0\n" * 40
    with pytest.raises(OFFError, match="line 42: the file ends after 40 of the 100 vertices"):
        read_off_text(text)


# ------------------------------------------------------------------------------------------------
# writing


def test_write_cube_keeps_quads_and_counts_edges():
    cube = read_off_text(CUBE)
    text = format_off(cube)
    lines = text.splitlines()
    assert lines[:3] == ["OFF", "8 6 12", "0.0 0.0 0.0"]
    assert lines[10:] == ["4 " + " ".join(map(str, q)) for q in CUBE_QUADS]
    assert_same_mesh(parse_both(text), cube)


def test_write_triangulated():
    cube = read_off_text(CUBE)
    lines = format_off(cube, triangulate=True).splitlines()
    assert lines[1] == "8 12 18"  # 12 cube edges and 6 quad diagonals
    assert lines[10:] == [f"3 {a} {b} {c}" for a, b, c in cube.faces.tolist()]
    again = parse_both("\n".join(lines))
    assert again.polygons is None
    np.testing.assert_array_equal(again.faces, cube.faces)


def test_write_colours_normals_texture_and_comment():
    mesh = Mesh(
        [[0, 0, 0], [1, 0, 0], [0, 1, 0]],
        [[0, 1, 2]],
        vertex_colors=np.array([[255, 0, 0, 255], [0, 255, 0, 255], [0, 0, 255, 255]], np.uint8),
        face_colors=np.array([[0.25, 0.5, 1.0]]),
        extras={"normals": [[0, 0, 1.0]] * 3, "texture_coords": [[0, 0], [1, 0], [0, 1.0]]},
    )
    text = format_off(mesh, normals=True, texture_coords=True, comment="made by\ntpskin")
    lines = text.splitlines()
    assert lines[:4] == ["STCNOFF", "# made by", "# tpskin", "3 1 3"]
    assert lines[4] == "0.0 0.0 0.0 0.0 0.0 1.0 255 0 0 255 0.0 0.0"
    assert lines[7] == "3 0 1 2 0.25 0.5 1.0"
    again = parse_both(text)
    assert again.vertex_colors.dtype == np.int64 and again.face_colors.dtype == np.float64
    np.testing.assert_array_equal(again.vertex_colors, mesh.vertex_colors)
    np.testing.assert_array_equal(again.face_colors, mesh.face_colors)
    np.testing.assert_array_equal(again.extras["normals"], mesh.extras["normals"])
    np.testing.assert_array_equal(again.extras["texture_coords"], mesh.extras["texture_coords"])
    plain = format_off(mesh, colors=False).splitlines()
    assert plain[0] == "OFF" and plain[2] == "0.0 0.0 0.0" and plain[-1] == "3 0 1 2"


def test_write_off_then_read_off_is_bit_identical(tmp_path):
    mesh = torus(12, 8)
    rng = np.random.default_rng(7)
    mesh = mesh.with_vertices(mesh.vertices * rng.uniform(-1e3, 1e3, size=mesh.vertices.shape))
    before = mesh.vertices.copy()
    path = tmp_path / "torus.off"
    write_off(path, mesh)
    np.testing.assert_array_equal(mesh.vertices, before)  # the input is not modified
    again = read_off(path)
    np.testing.assert_array_equal(again.vertices.view(np.uint64), mesh.vertices.view(np.uint64))
    np.testing.assert_array_equal(again.faces, mesh.faces)
    # the counted edges: a closed triangle mesh has 3 F / 2 of them, and a torus V - E + F = 0
    assert again.extras["n_edges"] == 3 * mesh.n_faces // 2
    assert mesh.n_vertices - again.extras["n_edges"] + mesh.n_faces == 0
    write_off(str(path), again)
    assert_same_mesh(read_off(path), again)


def test_write_rejects_bad_meshes():
    cube = read_off_text(CUBE)
    with pytest.raises(TypeError, match="tpskin.Mesh"):
        format_off((cube.vertices, cube.faces))
    bad = cube.copy()
    bad.polygons[2] = np.array([0, 1])
    with pytest.raises(
        ValueError, match=r"mesh.polygons\[2\] must have at least 3 vertices, got 2"
    ):
        format_off(bad)
    bad = cube.copy()
    bad.polygons[4] = np.array([0, 1, 8])
    with pytest.raises(
        ValueError, match=r"mesh.polygons\[4\] holds 8, which is not a vertex index"
    ):
        format_off(bad)
    bad = cube.copy()
    bad.face_colors = np.zeros((6, 3), np.int64)
    with pytest.raises(ValueError, match=r"mesh.face_colors must have shape \(n_faces, 3\)"):
        format_off(bad, triangulate=True)  # one colour per quad, but 12 triangles written
    bad.vertex_colors = np.full((8, 3), 300)
    with pytest.raises(ValueError, match=r"must be in 0..255, got 300..300"):
        format_off(bad)
    with pytest.raises(ValueError, match=r'mesh.extras\["normals"\] is needed'):
        format_off(cube, normals=True)


# ------------------------------------------------------------------------------------------------
# properties

finite_floats = st.floats(allow_nan=False, allow_infinity=False, width=64)
interesting = st.sampled_from(
    [
        0.0,
        -0.0,
        5e-324,
        -5e-324,
        2.2250738585072014e-308,
        1.7976931348623157e308,
        -1.7976931348623157e308,
        0.1,
        1 / 3,
        1e22,
        1e23,
        9007199254740993.0,
    ]
)


@st.composite
def meshes(draw):
    n = draw(st.integers(1, 12))
    coordinates = draw(
        st.lists(st.one_of(finite_floats, interesting), min_size=3 * n, max_size=3 * n)
    )
    vertices = np.array(coordinates, dtype=np.float64).reshape(n, 3)
    sizes = draw(st.lists(st.integers(3, 6), max_size=8))
    polygons = [
        np.array(draw(st.lists(st.integers(0, n - 1), min_size=k, max_size=k))) for k in sizes
    ]
    if polygons and draw(st.booleans()):  # sometimes polygons, sometimes triangles only
        fans = [[p[0], p[i], p[i + 1]] for p in polygons for i in range(1, len(p) - 1)]
        mesh = Mesh(vertices, fans, polygons=[p.astype(np.int64) for p in polygons])
    else:
        faces = np.array(
            draw(st.lists(st.integers(0, n - 1), min_size=3 * len(sizes), max_size=3 * len(sizes)))
        )
        mesh = Mesh(vertices, faces.reshape(-1, 3))
    kind = draw(st.sampled_from(["none", "int", "float"]))
    width = draw(st.sampled_from([3, 4]))
    if kind == "int":
        mesh.vertex_colors = np.array(
            draw(st.lists(st.integers(0, 255), min_size=n * width, max_size=n * width))
        ).reshape(n, width)
    elif kind == "float":
        mesh.vertex_colors = np.array(
            draw(st.lists(finite_floats, min_size=n * width, max_size=n * width))
        ).reshape(n, width)
    # face colours: none, one r g b [a] per face, or each face its own (Geomview)
    n_written = len(mesh.polygons) if mesh.polygons is not None else mesh.n_faces
    face_kind = draw(st.sampled_from(["none", "int", "float"]))
    if face_kind != "none" and n_written:
        numbers = st.integers(0, 255) if face_kind == "int" else finite_floats
        mesh.face_colors = np.array(
            draw(st.lists(numbers, min_size=4 * n_written, max_size=4 * n_written))
        ).reshape(n_written, 4)[:, : draw(st.sampled_from([3, 4]))]
        if draw(st.booleans()):
            sizes = draw(
                st.lists(st.sampled_from([0, 1, 3, 4]), min_size=n_written, max_size=n_written)
            )
            if 4 in sizes and mesh.face_colors.shape[1] == 3:
                mesh.face_colors = np.column_stack([mesh.face_colors, mesh.face_colors[:, :1]])
            mesh.extras["face_color_sizes"] = np.array(sizes)
            index = draw(st.lists(st.integers(0, 10**6), min_size=n_written, max_size=n_written))
            mesh.extras["face_colormap_index"] = np.array(index)
    return mesh


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(meshes())
def test_round_trip_is_bit_identical(mesh):
    text = format_off(mesh)
    again = parse_both(text)
    np.testing.assert_array_equal(again.vertices.view(np.uint64), mesh.vertices.view(np.uint64))
    np.testing.assert_array_equal(again.faces, mesh.faces)
    written = mesh.faces.tolist() if mesh.polygons is None else [p.tolist() for p in mesh.polygons]
    if any(len(p) > 3 for p in written):
        assert [p.tolist() for p in again.polygons] == written
    else:
        assert again.polygons is None
    if mesh.vertex_colors is not None:
        assert again.vertex_colors.dtype == mesh.vertex_colors.dtype
        np.testing.assert_array_equal(again.vertex_colors, mesh.vertex_colors)
    edges = {frozenset((p[i], p[(i + 1) % len(p)])) for p in written for i in range(len(p))}
    assert again.extras["n_edges"] == len(edges)
    assert format_off(again) == text  # face colours included, each face its own


# ------------------------------------------------------------------------------------------------
# independent readers


def test_trimesh_meshio_and_libigl_read_the_same_torus(tmp_path):
    trimesh = pytest.importorskip("trimesh")
    meshio = pytest.importorskip("meshio")
    igl = pytest.importorskip("igl")
    mesh = torus(30, 16)
    path = tmp_path / "torus.off"
    write_off(path, mesh, comment="a torus for the independent readers")
    ours = read_off(path)

    theirs = trimesh.load(str(path), process=False)
    np.testing.assert_array_equal(ours.vertices, theirs.vertices)
    np.testing.assert_array_equal(ours.faces, theirs.faces)

    theirs = meshio.read(str(path))
    np.testing.assert_array_equal(ours.vertices, theirs.points)
    np.testing.assert_array_equal(ours.faces, theirs.cells_dict["triangle"])

    vertices, faces = igl.read_triangle_mesh(str(path))
    np.testing.assert_array_equal(ours.vertices, vertices)
    np.testing.assert_array_equal(ours.faces, faces)


def test_trimesh_reads_our_quads_as_the_same_surface(tmp_path):
    """trimesh splits quads along the other diagonal order; the triangles still tile each quad."""
    trimesh = pytest.importorskip("trimesh")
    path = tmp_path / "cube.off"
    path.write_text(CUBE)
    theirs = trimesh.load(str(path), process=False)
    ours = read_off(path)
    np.testing.assert_array_equal(ours.vertices, theirs.vertices)
    assert theirs.area == pytest.approx(6.0)
    a, b, c = (ours.vertices[ours.faces[:, i]] for i in range(3))
    assert 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1).sum() == pytest.approx(theirs.area)

"""Tests of tpskin._fast.off, the vectorised path behind `tpskin.read_off`: which files it reads by
itself, which it hands to the careful line-by-line loop, and, on damaged files, that it never
disagrees with that loop (``read_off_text(..., kernels="numpy")``, the reference)."""

import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_off import (
    CGAL_EXTRA_FACE,
    CUBE,
    GEOMVIEW_PYRAMID,
    TRIANGLE,
    VARIANTS,
    assert_same_mesh,
    meshes,
    torus,
)

from tpskin import OFFError, OFFWarning, format_off, read_off_text
from tpskin._fast import off as fast_off


def fast_path_reads(text, monkeypatch, **options):
    """Whether `read_off_text` had `fast_off.parse_body` read the file (rather than hand it over)."""
    results = []
    parse_body = fast_off.parse_body

    def spy(*args, **kwargs):
        results.append(parse_body(*args, **kwargs))
        return results[-1]

    with monkeypatch.context() as patch, warnings.catch_warnings():
        patch.setattr(fast_off, "parse_body", spy)
        warnings.simplefilter("ignore", OFFWarning)  # CGAL's extra line; tested in test_off.py
        try:
            mesh = read_off_text(text, **options)
        except OFFError:  # the careful loop found an error: the fast path had handed over
            mesh = None
    assert len(results) == 1
    if results[0] is not None:  # what it read is what read_off_text returned
        np.testing.assert_array_equal(mesh.faces, results[0].faces)
    return results[0] is not None


REGULAR = {
    **VARIANTS,
    "the lecture's cube": CUBE,
    "comments and blank lines before the header": "\n# made by tpskin\n\nOFF\n\n# counts\n8 6 12\n"
    + CUBE.split("8 6 12\n", 1)[1],
    "extreme floats": "OFF\n3 1 0\n-0.0 5e-324 1.7976931348623157e308\n-1e-300 0.1 -2.5e-308\n"
    "1 2 3\n3 0 1 2\n",
    "COFF, integer RGBA": "COFF\n3 1 3\n"
    + TRIANGLE.format(" 255 0 0 255", " 0 255 0 255", " 0 0 255 128")
    + "3 0 1 2\n",
    "COFF, float RGB": "COFF\n3 1 3\n"
    + TRIANGLE.format(" 1.0 0 0", " 0 1 0", " 0 0 1")
    + "3 0 1 2\n",
    "STCNOFF": "STCNOFF\n3 1 3\n"
    + TRIANGLE.format(" 0 0 1 255 0 0 0.25 0.5", " 0 0 1 0 255 0 1 0", " 0 0 -1 0 0 255 0 1e-1")
    + "3 0 1 2\n",
    "integer RGB face colours": "OFF\n4 2 5\n"
    + TRIANGLE.format("", "", "")
    + "1 1 0\n3 0 1 2 255 128 0\n3 1 3 2 255 128 0\n",
    "integer RGBA face colours": "OFF\n4 2 5\n"
    + TRIANGLE.format("", "", "")
    + "1 1 0\n3 0 1 2 255 128 0 64\n3 1 3 2 255 128 0 64\n",
    "polygons with colours": "OFF\n7 4 0\n"
    + "0 0 0\n" * 7
    + "3 0 1 2 9 9 9\n4 0 1 2 3 1 2 3\n5 0 1 2 3 4 4 5 6\n6 6 5 4 3 2 1 0 0 0\n",
    "empty": "OFF\n0 0 0\n",
    "vertices without faces": "OFF\n3 0 0\n" + TRIANGLE.format("", "", ""),
}

HANDED_OVER = {
    "float face colours": "OFF\n3 1 0\n" + TRIANGLE.format("", "", "") + "3 0 1 2 1.0 0.5 0\n",
    "Geomview's face colours, each face its own": GEOMVIEW_PYRAMID,
    "a colormap index on every face": "OFF\n3 1 0\n" + TRIANGLE.format("", "", "") + "3 0 1 2 7\n",
    "CGAL's extra face line": CGAL_EXTRA_FACE,
    "an index out of range": "OFF\n3 1 0\n" + TRIANGLE.format("", "", "") + "3 0 1 3\n",
    "a missing coordinate": "OFF\n3 1 0\n0 0 0\n1 0\n0 1 0\n3 0 1 2\n",
    "a NaN": "OFF\n3 1 0\n0 0 nan\n1 0 0\n0 1 0\n3 0 1 2\n",
}


@pytest.mark.parametrize("text", REGULAR.values(), ids=REGULAR.keys())
def test_regular_files_are_read_by_the_fast_path(text, monkeypatch):
    assert fast_path_reads(text, monkeypatch)


@pytest.mark.parametrize("text", HANDED_OVER.values(), ids=HANDED_OVER.keys())
def test_irregular_files_are_handed_to_the_careful_loop(text, monkeypatch):
    assert not fast_path_reads(text, monkeypatch)


def test_kernels_numpy_never_calls_the_fast_path(monkeypatch):
    """The one switch of tpskin._fast: the keyword, else TPSKIN_KERNELS; fast= is its old spelling."""

    def refuse(*args, **kwargs):
        raise AssertionError("parse_body called with kernels='numpy'")

    monkeypatch.setattr(fast_off, "parse_body", refuse)
    assert read_off_text(CUBE, kernels="numpy").n_faces == 12
    monkeypatch.setenv("TPSKIN_KERNELS", "numpy")
    assert read_off_text(CUBE).n_faces == 12
    with pytest.warns(DeprecationWarning, match=r"fast=\.\.\.\) is deprecated: use kernels="):
        assert read_off_text(CUBE, fast=False).n_faces == 12
    with pytest.raises(TypeError, match="not both"):
        read_off_text(CUBE, kernels="numpy", fast=False)
    with pytest.raises(ValueError, match=r"kernels must be one of .*got 'fast'"):
        read_off_text(CUBE, kernels="fast")


def test_deprecated_fast_true_takes_the_fast_path(monkeypatch):
    monkeypatch.delenv("TPSKIN_KERNELS", raising=False)
    with pytest.warns(DeprecationWarning, match="kernels='auto' \\(fast=True\\)"):
        assert fast_path_reads(CUBE, monkeypatch, fast=True)


def test_parse_body_gives_the_blocks():
    data = b"COFF 3 1 0\n0 0 0 255 0 0\n1 0 0 0 255 0\n0 1 0 0 0 255\n4 0 1 2 0\n"
    body = fast_off.parse_body(
        data, 11, n_vertices=3, n_faces=1, vertex_sizes=(6, 7), color_column=3
    )
    assert body.vertex_values.shape == (3, 6) and body.vertex_values.dtype == np.float64
    assert body.vertex_colors_are_float is False
    assert body.faces.tolist() == [[0, 1, 2], [0, 2, 0]]
    assert [p.tolist() for p in body.polygons] == [[0, 1, 2, 0]]
    assert body.face_to_polygon.tolist() == [0, 0] and body.face_colors is None


def test_fan_triangulate_matches_the_loop():
    rng = np.random.default_rng(3)
    sizes = rng.integers(3, 9, size=50)
    flat = rng.integers(0, 100, size=int(sizes.sum()))
    expected, polygon_of = [], []
    for j, p in enumerate(np.split(flat, np.cumsum(sizes)[:-1])):
        for i in range(1, len(p) - 1):  # the careful loop of tpskin.off
            expected.append([p[0], p[i], p[i + 1]])
            polygon_of.append(j)
    triangles, polygon = fast_off.fan_triangulate(flat, sizes)
    assert triangles.tolist() == expected and polygon.tolist() == polygon_of


def test_fast_path_handles_a_large_regular_file(monkeypatch):
    mesh = torus(60, 30)
    text = format_off(mesh)
    assert fast_path_reads(text, monkeypatch)
    again = read_off_text(text)
    np.testing.assert_array_equal(again.vertices.view(np.uint64), mesh.vertices.view(np.uint64))
    np.testing.assert_array_equal(again.faces, mesh.faces)


# ------------------------------------------------------------------------------------------------
# the fast path never disagrees with the careful loop

NASTY = [
    b"nan",
    b"inf",
    b"-",
    b"+",
    b".",
    b"1e",
    b"e5",
    b"1-2",
    b"1.2.3",
    b"0x1",
    b"1_0",
    b"+-1",
    b"-0",
    b"+3",
    b"1e999",
    b"99999999999999999999",
    b"-1",
    b"3",
    b"4",
    b"0",
    b"1.5",
    b"255",
    b"300",
    b"#",
    b"\t",
    b"\r\n",
    b"\n",
    b"\r",
    b" ",
    b"\x00",
    b"\x0b",
    b"\x1c",
    b"\xa0",
    b"\xc3\xa9",
    b"OFF",
    b"e",
    b"E3",
]


@st.composite
def damaged_files(draw):
    """A valid file (perhaps with polygons, colours, comments), then a few random edits."""
    mesh = draw(meshes())
    data = bytearray(format_off(mesh, colors=draw(st.booleans())).encode())
    for _ in range(draw(st.integers(0, 3))):
        at = draw(st.integers(0, len(data)))
        action = draw(st.sampled_from(["insert", "delete", "replace", "move a line end"]))
        piece = draw(st.sampled_from(NASTY))
        spaces = [i for i, c in enumerate(data) if c in b" \n"]
        if action == "move a line end" and spaces:  # ' ' <-> '\n': tokens change lines
            i = spaces[at % len(spaces)]
            data[i] = ord(" ") if data[i] == ord("\n") else ord("\n")
        elif action == "insert":
            data[at:at] = piece
        elif action == "delete":
            del data[at : at + draw(st.integers(1, 3))]
        else:
            data[at : at + 1] = piece
    return bytes(data)


def outcome(data, kernels, strict):
    """The mesh, or the error message, that one path gives, with the warnings it gives."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            result = read_off_text(data, name="fuzz.off", kernels=kernels, strict=strict)
        except OFFError as error:
            result = str(error)
    return result, [str(w.message) for w in caught]


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(damaged_files(), st.booleans())
def test_fast_path_never_disagrees_with_the_careful_one(data, strict):
    """Whatever the file, the vectorised path gives the careful path's mesh or hands over to it:
    it never accepts a file the careful path rejects, nor returns another mesh, nor warns
    differently."""
    (fast, fast_warnings), (careful, careful_warnings) = (
        outcome(data, kernels="auto", strict=strict),
        outcome(data, kernels="numpy", strict=strict),
    )
    assert fast_warnings == careful_warnings
    if isinstance(careful, str):
        assert fast == careful
    else:
        assert not isinstance(fast, str), fast
        assert_same_mesh(fast, careful)

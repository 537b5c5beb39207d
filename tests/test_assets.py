"""The lab's meshes: the lecture's examples exactly, generators closed / manifold / outward as
claimed, and shipped OFF files that are exactly what assets/make_assets.py writes."""

import importlib.util
import os
import tempfile

import numpy as np
import pytest

import tpskin
from tpskin import assets
from tpskin.topology import boundary_loops, check_manifold, euler_characteristic

MAKE_ASSETS = assets.ASSETS_DIR / "make_assets.py"


def _signed_volume(mesh):
    """Signed volume: the sum over faces of det(a, b, c) / 6, positive when the faces point out."""
    a, b, c = (mesh.vertices[mesh.faces[:, k]] for k in range(3))
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


def _make_assets_module():
    spec = importlib.util.spec_from_file_location("make_assets", MAKE_ASSETS)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


# ----------------------------------------------------------------------------------- the lecture's


def test_tetrahedron_is_the_lecture_s(tetrahedron):
    tet = assets.tetrahedron()
    assert tet.vertices.tolist() == tetrahedron[0].tolist()
    assert tet.faces.tolist() == [[0, 1, 3], [0, 3, 2], [0, 2, 1], [1, 2, 3]]
    assert check_manifold(tet.faces).is_closed and check_manifold(tet.faces)
    assert _signed_volume(tet) == pytest.approx(1 / 6)  # outward


def test_cube_is_the_lecture_s():
    cube = assets.cube()
    assert cube.vertices.tolist() == [
        [0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 0], [1, 0, 1], [0, 1, 1], [1, 1, 1],
    ]  # fmt: skip
    quads = "4 0 1 4 2 / 4 1 5 7 4 / 4 3 6 7 5 / 4 2 6 3 0 / 4 2 4 7 6 / 4 0 3 5 1"
    assert [[4, *p.tolist()] for p in cube.polygons] == [
        [int(i) for i in q.split()] for q in quads.split("/")
    ]
    assert all(p.dtype == np.int64 for p in cube.polygons)
    assert cube.faces.tolist()[:2] == [[0, 1, 4], [0, 4, 2]]  # fan of the first quad
    assert cube.n_faces == 12
    report = check_manifold(cube.faces)
    assert report and report.is_closed and euler_characteristic(cube.faces) == 2
    # the lecture's quads turn clockwise seen from outside: inside out
    assert _signed_volume(cube) == pytest.approx(-1.0)
    outward = assets.cube(outward=True)
    assert _signed_volume(outward) == pytest.approx(1.0)
    assert [p[0] for p in outward.polygons] == [p[0] for p in cube.polygons]
    assert outward.polygons[0].tolist() == [0, 2, 4, 1]
    assert np.array_equal(outward.vertices, cube.vertices)


def test_generators_return_fresh_meshes():
    a, b = assets.cube(), assets.cube()
    a.vertices[0] = 9.0
    a.polygons[0][0] = 7
    assert b.vertices[0].tolist() == [0, 0, 0] and b.polygons[0][0] == 0


# ------------------------------------------------------------------------------------ generators

CLOSED = {
    "tetrahedron": (assets.tetrahedron(), 2),
    "cube(outward=True)": (assets.cube(outward=True), 2),
    "icosphere(0)": (assets.icosphere(0), 2),
    "icosphere(3)": (assets.icosphere(3), 2),
    "uv_sphere": (assets.uv_sphere(), 2),
    "uv_sphere(3, 2)": (assets.uv_sphere(3, 2), 2),
    "torus": (assets.torus(), 0),
    "cylinder": (assets.cylinder(), 2),
    "cylinder(n_rings=5)": (assets.cylinder(7, n_rings=5), 2),
    "arm": (assets.arm(), 2),
    "arm(3, 2)": (assets.arm(3, 2), 2),
}


@pytest.mark.parametrize("name", CLOSED)
def test_closed_manifold_and_outward(name):
    mesh, chi = CLOSED[name]
    report = check_manifold(mesh.faces, mesh.n_vertices)
    assert report and report.is_closed, str(report)
    assert len(report.isolated_vertices) == 0
    assert euler_characteristic(mesh.faces, mesh.n_vertices) == chi
    assert _signed_volume(mesh) > 0
    assert mesh.vertices.dtype == np.float64 and mesh.faces.dtype == np.int64
    # no face is degenerate or tiny
    assert tpskin.face_areas(mesh.vertices, mesh.faces).min() > 1e-6


def test_icosphere(icosahedron):
    for s in range(4):
        ico = assets.icosphere(s, radius=2.0)
        assert (ico.n_vertices, ico.n_faces) == (10 * 4**s + 2, 20 * 4**s)
        assert np.allclose(np.linalg.norm(ico.vertices, axis=1), 2.0)
    vertices, faces = icosahedron
    assert np.allclose(assets.icosphere(0).vertices, vertices)
    assert assets.icosphere(0).faces.tolist() == faces.tolist()
    # subdivision makes the triangles more even, and the volume closer to the ball's
    assert _signed_volume(assets.icosphere(4)) == pytest.approx(4 / 3 * np.pi, rel=0.01)


def test_uv_sphere():
    s = assets.uv_sphere(16, 8, radius=3.0)
    assert (s.n_vertices, s.n_faces) == (2 + 16 * 7, 2 * 16 * 7)
    assert s.vertices[0].tolist() == [0, 0, 3] and s.vertices[-1].tolist() == [0, 0, -3]
    assert np.allclose(np.linalg.norm(s.vertices, axis=1), 3.0)
    areas = tpskin.face_areas(s.vertices, s.faces)
    assert areas.max() / areas.min() > 2.5  # smaller triangles towards the poles


def test_torus():
    big, small, n_major, n_minor = 2.0, 0.5, 64, 32
    t = assets.torus(n_major, n_minor, major_radius=big, minor_radius=small)
    assert (t.n_vertices, t.n_faces) == (n_major * n_minor, 2 * n_major * n_minor)
    distance_to_circle = np.hypot(
        np.hypot(t.vertices[:, 0], t.vertices[:, 1]) - big, t.vertices[:, 2]
    )
    assert np.allclose(distance_to_circle, small)
    assert _signed_volume(t) == pytest.approx(2 * np.pi**2 * big * small**2, rel=0.01)
    assert boundary_loops(t.faces) == []


def test_grid():
    g = assets.grid(4, 3, width=2.0, depth=1.0)
    assert (g.n_vertices, g.n_faces) == (12, 12)
    assert g.vertices[:, 2].tolist() == [0] * 12 and g.vertices.max(axis=0).tolist() == [2, 1, 0]
    assert np.allclose(tpskin.face_normals(g.vertices, g.faces), [0, 0, 1])
    assert tpskin.face_areas(g.vertices, g.faces).sum() == pytest.approx(2.0)
    (loop,) = boundary_loops(g.faces)
    assert len(loop) == 2 * (3 + 2)


def test_arm():
    limb = assets.arm(32, 64, 2.0, 0.2)
    assert (limb.n_vertices, limb.n_faces) == (32 * 64 + 2, 2 * 32 * 63 + 2 * 32)
    x = limb.vertices[:, 0]
    assert x.min() == 0.0 and x.max() == 2.0
    rings = x[: 32 * 64].reshape(64, 32)
    assert np.all(rings == rings[:, :1])  # each ring at one x
    assert np.allclose(np.diff(rings[:, 0]), 2.0 / 63)  # evenly spaced
    assert np.allclose(np.hypot(limb.vertices[:-2, 1], limb.vertices[:-2, 2]), 0.2)
    assert limb.vertices[-2:].tolist() == [[0, 0, 0], [2, 0, 0]]  # the caps' centres
    # side faces point away from the axis, caps along -x and +x
    normals = tpskin.face_normals(limb.vertices, limb.faces)
    side = 2 * 32 * 63
    centres = limb.vertices[limb.faces[:side]].mean(axis=1) * [0, 1, 1]
    assert np.all(np.einsum("ij,ij->i", normals[:side], centres) > 0)
    assert np.allclose(normals[side : side + 32], [-1, 0, 0]) and np.allclose(
        normals[side + 32 :], [1, 0, 0]
    )
    prism = 0.5 * 32 * np.sin(2 * np.pi / 32) * 0.2**2 * 2.0  # the volume of the faceted tube
    assert _signed_volume(limb) == pytest.approx(prism)
    # odd ring count: a ring exactly at the elbow
    assert 1.0 in assets.arm(8, 5).vertices[:, 0]


def test_open_arm():
    tube = assets.arm(16, 10, capped=False)
    assert tube.n_vertices == 160
    report = check_manifold(tube.faces)
    assert report and not report.is_closed
    loops = boundary_loops(tube.faces)
    assert len(loops) == 2
    assert {tuple(np.unique(tube.vertices[loop, 0]).tolist()) for loop in loops} == {(0.0,), (2.0,)}


def test_cylinder():
    cyl = assets.cylinder()
    assert (cyl.n_vertices, cyl.n_faces) == (66, 128)
    assert cyl.vertices[-2:].tolist() == [[0, 0, -1], [0, 0, 1]]
    assert np.allclose(np.hypot(cyl.vertices[:-2, 0], cyl.vertices[:-2, 1]), 0.5)
    areas = tpskin.face_areas(cyl.vertices, cyl.faces)
    assert areas.max() / areas.min() > 4  # tall side triangles, small cap slivers
    edges = np.linalg.norm(
        cyl.vertices[cyl.faces] - cyl.vertices[np.roll(cyl.faces, 1, axis=1)], axis=2
    )
    assert (edges.max(axis=1) / edges.min(axis=1)).min() > 5  # every triangle is a needle


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: assets.icosphere(-1), "subdivisions must be an integer >= 0, got -1"),
        (lambda: assets.icosphere(1.5), "subdivisions must be an integer"),
        (lambda: assets.arm(2), "n_around must be an integer >= 3, got 2"),
        (lambda: assets.arm(8, 1), "n_rings must be an integer >= 2, got 1"),
        (lambda: assets.arm(8, 4, -1.0), "length must be a positive number"),
        (lambda: assets.torus(major_radius=1, minor_radius=2), "minor_radius must be smaller"),
        (lambda: assets.uv_sphere(8, 1), "n_latitude must be an integer >= 2"),
        (lambda: assets.grid(1, 3), "n_x must be an integer >= 2"),
        (lambda: assets.cylinder(radius=0), "radius must be a positive number"),
        (
            lambda: assets.path("bunny"),
            "unknown asset 'bunny': expected one of 'cube', 'tetrahedron'",
        ),
    ],
)
def test_bad_parameters(call, message):
    with pytest.raises(ValueError, match=message):
        call()


# ---------------------------------------------------------------------------------- shipped files


def test_shipped_files_are_what_make_assets_writes(tmp_path):
    written = _make_assets_module().write_all(tmp_path)
    expected = [f"{name}.off" for name in assets.SHIPPED]
    expected += [f"{name}{suffix}" for name in assets.CHARACTERS for suffix in (".off", ".json")]
    assert sorted(p.name for p in written) == sorted(expected)
    for fresh in written:
        shipped = assets.ASSETS_DIR / fresh.name
        assert shipped.read_bytes() == fresh.read_bytes(), (
            f"{shipped} is out of date: run python assets/make_assets.py"
        )
    assert _make_assets_module().main(["--check"]) == 0


def test_make_assets_check_notices_a_stale_file(tmp_path, capsys):
    module = _make_assets_module()
    module.write_all(tmp_path)
    (tmp_path / "cube.off").write_text("OFF\n0 0 0\n")
    assert module.main(["--check", "--output", str(tmp_path)]) == 1
    assert "cube.off" in capsys.readouterr().out


@pytest.mark.parametrize("name", assets.SHIPPED)
def test_shipped_files_are_small_and_read_back_exactly(name):
    p = assets.path(name)
    assert p == assets.ASSETS_DIR / f"{name}.off" and p.is_file()
    assert p.stat().st_size < 100_000
    loaded, generated = assets.load(name), assets.SHIPPED[name]()
    assert np.array_equal(loaded.vertices.view(np.uint64), generated.vertices.view(np.uint64))
    assert np.array_equal(loaded.faces, generated.faces)
    assert (loaded.polygons is None) == (generated.polygons is None)
    if generated.polygons is not None:
        assert [p.tolist() for p in loaded.polygons] == [p.tolist() for p in generated.polygons]


def test_shipped_cube_is_the_lecture_s_listing():
    lines = assets.path("cube").read_text().splitlines()
    assert lines[:2] == ["OFF", "8 6 12"]
    assert [
        [float(x) for x in line.split()] for line in lines[2:10]
    ] == assets.cube().vertices.tolist()
    assert lines[10:] == [
        "4 0 1 4 2",
        "4 1 5 7 4",
        "4 3 6 7 5",
        "4 2 6 3 0",
        "4 2 4 7 6",
        "4 0 3 5 1",
    ]


def test_path_accepts_the_suffix():
    assert assets.path("tetrahedron.off") == assets.path("tetrahedron")


def test_missing_files_are_generated_into_the_user_cache(tmp_path, monkeypatch):
    """No shipped file where tpskin looks: path() writes the generated mesh where the user can write."""
    monkeypatch.setattr(assets, "ASSETS_DIR", tmp_path / "not-shipped")
    monkeypatch.setenv("TPSKIN_CACHE_DIR", str(tmp_path / "cache"))
    for name in assets.SHIPPED:
        p = assets.path(name)
        assert p == tmp_path / "cache" / "assets" / f"{name}.off"
        shipped = MAKE_ASSETS.parent / f"{name}.off"
        assert p.read_bytes() == shipped.read_bytes()
        assert assets.load(name).n_faces == assets.SHIPPED[name]().n_faces
    assert not list((tmp_path / "cache" / "assets").glob("*.tmp"))
    assert not (tmp_path / "not-shipped").exists(), (
        "nothing is written where the files were looked for"
    )


def test_the_user_cache_follows_xdg_and_falls_back_when_unwritable(tmp_path, monkeypatch):
    from tpskin._kit import user_folder

    monkeypatch.delenv("TPSKIN_CACHE_DIR", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert user_folder() == tmp_path / "xdg" / "tpskin"
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")
    monkeypatch.setenv("XDG_CACHE_HOME", str(blocker))  # ~/.cache/tpskin cannot be made
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path / "tmp"))
    (tmp_path / "tmp").mkdir()
    assert user_folder().parent == tmp_path / "tmp" and user_folder().name.startswith("tpskin-")
    monkeypatch.setenv("TPSKIN_CACHE_DIR", str(blocker / "sub"))
    with pytest.raises(OSError, match="set TPSKIN_CACHE_DIR"):
        user_folder()


def test_the_temporary_fallback_is_private_and_never_another_users(tmp_path, monkeypatch):
    """A classmate who makes /tmp/tpskin-<uid> first (open to all, or a link) gets nothing of ours."""
    import stat

    from tpskin._kit import private_temp_folder

    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    mine = private_temp_folder("tpskin")
    assert mine == tmp_path / f"tpskin-{os.getuid()}"
    assert stat.S_IMODE(mine.stat().st_mode) == 0o700
    assert private_temp_folder("tpskin") == mine  # the same folder next time
    hostile = tmp_path / f"taken-{os.getuid()}"
    hostile.mkdir()
    hostile.chmod(0o777)  # made first, open to everyone
    other = private_temp_folder("taken")
    assert other != hostile and other.parent == tmp_path and other.name.startswith(hostile.name)
    assert stat.S_IMODE(other.stat().st_mode) == 0o700
    target = tmp_path / "elsewhere"
    target.mkdir(mode=0o700)
    (tmp_path / f"linked-{os.getuid()}").symlink_to(target)  # a link to a folder of theirs
    assert private_temp_folder("linked").resolve() != target


def test_assets_come_from_the_package_data_or_the_checkout():
    from tpskin import _kit

    assert _kit.origin("assets") == ("installed package" if _kit.PACKAGED.is_dir() else "checkout")
    assert assets.ASSETS_DIR == _kit.folder("assets") and (assets.ASSETS_DIR / "cube.off").is_file()
    with pytest.raises(ValueError, match="unknown workbook folder 'solutions'"):
        _kit.folder("solutions")


def test_lecture_cube_listing_is_what_cube_generates():
    from tpskin import read_off_text
    from tpskin.assets import LECTURE_CUBE_OFF, cube

    listed, generated = read_off_text(LECTURE_CUBE_OFF), cube()
    np.testing.assert_array_equal(listed.vertices, generated.vertices)
    np.testing.assert_array_equal(listed.faces, generated.faces)
    assert [p.tolist() for p in listed.polygons] == [p.tolist() for p in generated.polygons]


# ------------------------------------------------------------------------------------ characters


@pytest.mark.parametrize("name", assets.CHARACTERS)
def test_shipped_characters_are_small_text_files(name):
    off, rig = assets.ASSETS_DIR / f"{name}.off", assets.ASSETS_DIR / f"{name}.json"
    assert off.stat().st_size < 400_000 and rig.stat().st_size < 50_000
    assert off.read_text().startswith("OFF\n")
    mesh = tpskin.read_off(off)
    skeleton, clips, info = assets.rig_from_json(rig.read_text())
    assert info["name"] == name
    assert info["weights"] == {"method": "bone_heat_weights", "max_influences": 4, "heat": 4.0}
    loaded = getattr(assets, name)()
    np.testing.assert_array_equal(loaded.mesh.vertices, mesh.vertices)
    np.testing.assert_array_equal(loaded.skeleton.bind_frames, skeleton.bind_frames)
    assert list(loaded.clips) == list(clips)


def test_character_weights_errors():
    with pytest.raises(ValueError, match="method must be one of"):
        assets.character_weights(assets.cube(outward=True), None, method="painted")


def test_missing_character_files_say_how_to_make_them(tmp_path, monkeypatch):
    monkeypatch.setattr(assets, "ASSETS_DIR", tmp_path)
    with pytest.raises(
        FileNotFoundError, match=r"hand.off is missing: .*reinstall tpskin.*make_assets.py"
    ):
        assets.hand()

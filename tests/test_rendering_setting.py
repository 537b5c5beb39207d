"""The one setting that picks where live views render: ``TPSKIN_RENDERING`` and `tpskin.viewer.set_rendering`."""

import numpy as np
import pytest

from tpskin import assets, viewer
from tpskin.viewer import environment
from tpskin.viewer.browser_rendering import BrowserScene, single_precision


@pytest.fixture(autouse=True)
def no_choice(monkeypatch):
    monkeypatch.delenv("TPSKIN_RENDERING", raising=False)
    viewer.set_rendering(None)
    yield
    viewer.set_rendering(None)


def test_server_side_pictures_stay_the_default():
    assert viewer.rendering() == "server"


@pytest.mark.parametrize(
    ("value", "expected"), [("browser", "browser"), (" Browser ", "browser"), ("server", "server")]
)
def test_the_environment_variable_picks_the_rendering(monkeypatch, value, expected):
    monkeypatch.setenv("TPSKIN_RENDERING", value)
    assert viewer.rendering() == expected


def test_an_empty_variable_is_the_default(monkeypatch):
    monkeypatch.setenv("TPSKIN_RENDERING", "")
    assert viewer.rendering() == "server"


@pytest.mark.parametrize("value", ["gpu", "client", "1"])
def test_an_unknown_value_names_the_variable_and_the_allowed_values(monkeypatch, value):
    monkeypatch.setenv("TPSKIN_RENDERING", value)
    with pytest.raises(ValueError) as error:
        viewer.rendering()
    message = str(error.value)
    assert "TPSKIN_RENDERING" in message and repr(value) in message
    assert "'server'" in message and "'browser'" in message


def test_a_live_figure_refuses_an_unknown_value_when_it_is_made(monkeypatch):
    monkeypatch.setenv("TPSKIN_VIEWER", "live")
    monkeypatch.setenv("TPSKIN_RENDERING", "webgl")
    with pytest.raises(ValueError, match="TPSKIN_RENDERING"):
        viewer.Figure()


def test_static_and_image_figures_ignore_the_setting(monkeypatch):
    monkeypatch.setenv("TPSKIN_RENDERING", "browser")
    fig = viewer.Figure(mode="static", window_size=(64, 48))
    assert fig.rendering == "server"
    fig.close()


def test_set_rendering_overrides_the_variable_until_reset(monkeypatch):
    monkeypatch.setenv("TPSKIN_RENDERING", "server")
    viewer.set_rendering("browser")
    assert viewer.rendering() == "browser"
    viewer.set_rendering(None)
    assert viewer.rendering() == "server"


@pytest.mark.parametrize("value", ["gpu", "", 3])
def test_set_rendering_refuses_anything_else(value):
    with pytest.raises(ValueError, match="set_rendering"):
        viewer.set_rendering(value)
    assert environment.rendering() == "server"


def test_single_precision_keeps_the_positions_and_the_datasets(monkeypatch):
    monkeypatch.setenv("TPSKIN_VIEWER", "static")
    mesh = assets.arm(n_around=12, n_rings=9)
    fig = viewer.Figure(window_size=(64, 48))
    fig.add_mesh(mesh, name="arm", shading="smooth", scalars=mesh.vertices[:, 0])
    poly = fig.layers["arm"].poly
    single_precision(fig.plotter)
    assert fig.layers["arm"].poly is poly
    assert poly.points.dtype == np.float32 and poly.point_data["Normals"].dtype == np.float32
    assert poly.point_data["values"].dtype == np.float32
    np.testing.assert_allclose(poly.points, mesh.vertices, rtol=1e-6, atol=1e-6)
    fig.update("arm", mesh.vertices + 1.0)  # the figure writes into the float32 points
    np.testing.assert_allclose(poly.points, mesh.vertices + 1.0, rtol=1e-6, atol=1e-6)
    fig.close()


def test_a_browser_figure_sends_deltas_with_the_moved_points_only(monkeypatch):
    """Off-screen, no browser: the live figure's pushes publish trame-vtk's delta; the points' hash changes
    with every move, the triangles' never; the whole scene is stored once the pushes stop."""
    monkeypatch.setenv("TPSKIN_VIEWER", "live")
    viewer.set_rendering("browser")
    mesh = assets.arm(n_around=16, n_rings=11)
    fig = viewer.Figure(window_size=(120, 90))
    fig.add_mesh(mesh, name="arm")
    fig.widget()
    live = fig._live
    assert isinstance(live, BrowserScene), live
    server = fig._view.viewer.server
    sent = []
    protocol = server.protocol
    monkeypatch.setattr(protocol, "publish", lambda topic, data, **k: sent.append((topic, data)))
    for k in range(3):
        fig.update("arm", mesh.vertices + [0.0, 0.0, 0.1 * k])
    deltas = [data for topic, data in sent if topic == "trame.vtk.delta"]
    assert live.pushes == 3 and len(deltas) == 3, [topic for topic, _ in sent]
    hashes = [_array_hashes(delta) for delta in deltas]
    points = [h["points"] for h in hashes]
    polys = [h["polys"] for h in hashes]
    assert len(set(points)) == 3, points  # a new hash per move: the browser fetches those
    assert len(set(polys)) == 1, polys  # the triangles: fetched once, with the first scene
    live.store_scene()
    (view,) = fig._view.viewer.views
    scene = server.state[view._VtkLocalView__scene_id]
    assert _array_hashes(scene)["points"] == points[-1]
    picture = fig.image()  # rendered in the kernel for a screenshot
    assert len(np.unique(picture.reshape(-1, 3), axis=0)) > 2
    fig.close()


def _array_hashes(description):
    found = {}

    def walk(node):
        if isinstance(node, dict):
            properties = node.get("properties") or {}
            for name in ("points", "polys"):
                if isinstance(properties.get(name), dict) and "hash" in properties[name]:
                    found[name] = properties[name]["hash"]
            for child in node.get("dependencies") or []:
                walk(child)

    walk(description)
    return found

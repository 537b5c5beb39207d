"""One viewer for every notebook: live in JupyterLab, a picture everywhere else.

The only module of tpskin that imports pyvista. A `Figure` holds one pyvista plotter and the meshes drawn
in it; `Figure.update` changes their points **in place** and renders once (never re-adding a mesh), and
`interact` binds ipywidgets sliders to a function that returns new vertex positions.

Three display modes, chosen by `display_mode` (override with the ``TPSKIN_VIEWER`` environment variable):

``"live"``
    In a Jupyter kernel with pyvista's trame backend: a 3D view you can rotate, streamed by trame.
``"image"``
    In a Jupyter kernel without trame (or ``TPSKIN_VIEWER=image``): an off-screen picture in an
    ``ipywidgets.Image`` that sliders re-render. Works wherever widgets work (VS Code, JupyterHub, ...).
``"static"``
    No browser at all (nbval, CI, a script): one off-screen picture, displayed as PNG in a notebook or
    written with `Figure.screenshot`.

Slider callbacks never render on the thread they arrive on: JupyterLab 4.6 delivers widget messages on a
kernel side thread ("comms over subshells"), and rendering VTK there crashes the kernel. The callback only
records the newest slider values and asks the kernel's main event loop to run one update; values that arrive
while an update is pending are merged into it, so a fast drag never piles up renders and the last position
is always the one shown.

In live mode with server-side rendering a figure sends its new picture itself (`_LiveImages`): one render,
encoded and published to the view at once, instead of pyvista's ``plotter.render()`` (which renders twice,
and whose trame view publishes the *previous* picture, the new one following only when trame-vtk's
stale-image timer fires half a second later). While updates keep coming the picture is drawn without
multisampling (a third of the cost with software OpenGL) and, once they stop, drawn again with it.
"""

from __future__ import annotations

import asyncio
import collections
import contextlib
import io
import os
import threading
import time
import weakref
from collections.abc import Callable, Mapping

import numpy as np

from ._validate import as_array, as_faces, as_points
from .mesh import Mesh

__all__ = ["Figure", "display_mode", "interact", "show"]

_MODES = ("live", "image", "static")


def _in_kernel() -> bool:
    try:
        from IPython import get_ipython
    except ImportError:
        return False
    shell = get_ipython()
    return shell is not None and getattr(shell, "kernel", None) is not None


def _execution_count():
    try:
        from IPython import get_ipython
    except ImportError:
        return None
    shell = get_ipython()
    return None if shell is None else shell.execution_count


def _trame_available() -> bool:
    try:
        import trame_pyvista  # noqa: F401  (registers pyvista's trame backends)
        import trame_vtk  # noqa: F401
    except ImportError:
        return False
    return True


def display_mode() -> str:
    """How figures are displayed here: ``"live"``, ``"image"`` or ``"static"`` (see the module notes).

    ``TPSKIN_VIEWER`` forces a mode; otherwise a Jupyter kernel gets ``"live"`` when pyvista's trame
    backend is installed and ``"image"`` when not, and anything else gets ``"static"``.
    """
    forced = os.environ.get("TPSKIN_VIEWER", "").strip().lower()
    if forced:
        if forced not in _MODES:
            raise ValueError(f"TPSKIN_VIEWER must be one of {_MODES}, got {forced!r}")
        return forced
    if not _in_kernel():
        return "static"
    return "live" if _trame_available() else "image"


def _prepare_offscreen() -> None:
    """Send VTK straight to EGL when there is no X display (no 'bad X server connection' noise)."""
    if not os.environ.get("DISPLAY") and os.name == "posix" and not _is_macos():
        os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")


def _is_macos() -> bool:
    import sys

    return sys.platform == "darwin"


def _no_wasm_download() -> None:
    """Keep trame-vtklocal (a dependency of trame-pyvista) from downloading VTK.wasm at start-up.

    Our live views render on the server; the wasm files are only for trame-vtklocal's browser-side
    rendering, which tpskin does not use. Without this, the first live view tries to reach an outside host
    and, offline, prints a traceback under the cell. Pointing ``VTK_WASM_DIR_OVERRIDE`` at an empty folder
    is trame-vtklocal's own switch for using local files instead.
    """
    if "VTK_WASM_DIR_OVERRIDE" not in os.environ:
        import tempfile

        folder = os.path.join(tempfile.gettempdir(), "tpskin-no-vtk-wasm")
        os.makedirs(folder, exist_ok=True)
        os.environ["VTK_WASM_DIR_OVERRIDE"] = folder


def _behind_jupyterhub() -> None:
    """On JupyterHub the browser is not on the kernel's machine: reach trame through jupyter-server-proxy.

    JupyterHub sets ``JUPYTERHUB_SERVICE_PREFIX`` (``/user/<name>/``); the live view's address then goes
    through ``<prefix>proxy/<port>``. An explicit ``PYVISTA_TRAME_SERVER_PROXY_PREFIX`` wins (docs/live-views.md).
    """
    prefix = os.environ.get("JUPYTERHUB_SERVICE_PREFIX")
    if not prefix or os.environ.get("PYVISTA_TRAME_SERVER_PROXY_PREFIX"):
        return
    import pyvista as pv

    pv.global_theme.trame.server_proxy_enabled = True
    pv.global_theme.trame.server_proxy_prefix = prefix.rstrip("/") + "/proxy/"


def _as_vertices_faces(mesh, faces=None):
    if isinstance(mesh, Mesh):
        if faces is not None:
            raise ValueError("pass either a Mesh or (vertices, faces), not a Mesh and faces")
        return mesh.vertices, mesh.faces
    if faces is None:
        raise ValueError("faces is required when mesh is an array of vertices")
    vertices = as_points(mesh, "vertices")
    return vertices, as_faces(faces, len(vertices), "faces")


class _Layer:
    """One drawn object: its pyvista data set, actor and how to refresh derived data."""

    def __init__(self, kind, poly, actor, *, smooth=False, normals_glyph=None, faces=None):
        self.kind = kind
        self.poly = poly
        self.actor = actor
        self.smooth = smooth
        self.normals_glyph = normals_glyph  # (glyph PolyData, scale, where) or None
        self.faces = faces


class Figure:
    """A 3D view of one or more meshes, updated in place.

    Parameters
    ----------
    window_size : (int, int)
        Width and height of the picture in pixels.
    title : str, optional
        Text drawn in the top-left corner.
    background : str
        Background colour.

    Examples
    --------
    >>> import numpy as np
    >>> from tpskin import Mesh
    >>> tet = Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], [[0, 1, 3], [0, 3, 2], [0, 2, 1], [1, 2, 3]])
    >>> fig = Figure(window_size=(200, 150))
    >>> fig.add_mesh(tet, name="tet")
    'tet'
    >>> image = fig.image()          # an (height, width, 3) uint8 picture rendered off-screen
    >>> image.shape, len(np.unique(image.reshape(-1, 3), axis=0)) > 2
    ((150, 200, 3), True)
    >>> fig.update("tet", tet.vertices + [0.0, 0.0, 1.0])   # move it in place
    >>> fig.close()
    """

    def __init__(
        self,
        *,
        window_size=(600, 400),
        title=None,
        background="white",
        n_views=1,
        titles=None,
        link_views=True,
    ):
        import pyvista as pv

        _prepare_offscreen()
        self.mode = display_mode()
        self.window_size = tuple(int(s) for s in window_size)
        if int(n_views) < 1:
            raise ValueError(f"n_views must be at least 1, got {n_views}")
        self.n_views = int(n_views)
        off_screen = self.mode != "live"
        self.plotter = pv.Plotter(
            off_screen=off_screen,
            notebook=self.mode == "live",
            window_size=self.window_size,
            shape=(1, self.n_views),
            border=False,
        )
        self.plotter.set_background(background)
        titles = list(titles) if titles is not None else [title] + [None] * (self.n_views - 1)
        if len(titles) != self.n_views:
            raise ValueError(
                f"titles must have one entry per view ({self.n_views}), got {len(titles)}"
            )
        for k, text in enumerate(titles):
            if text:
                self.plotter.subplot(0, k)
                # lower left: the live view's toolbar covers the top
                self.plotter.add_text(text, position="lower_left", font_size=10, color="black")
        self._linked = bool(link_views)
        if self.n_views > 1 and link_views:
            self.plotter.link_views()
        self._layers: dict[str, _Layer] = {}
        self._camera_set = False
        self._image_widget = None
        self._view = None
        self._live = None  # _LiveImages once the live view is shown
        self._closed = False

    # ------------------------------------------------------------------ drawing
    def add_mesh(
        self,
        mesh,
        faces=None,
        *,
        name=None,
        color="#e8c07d",
        edges=True,
        shading="flat",
        scalars=None,
        cmap="viridis",
        clim=None,
        opacity=1.0,
        normals=None,
        normals_scale=None,
        show_scalar_bar=False,
        at=0,
    ):
        """Draw a triangle mesh.

        Parameters
        ----------
        mesh : Mesh or array_like, shape (n_vertices, 3)
            A `Mesh`, or the vertices (then ``faces`` is required).
        faces : array_like, shape (n_faces, 3), optional
        name : str, optional
            Name used by `update`; defaults to ``"mesh"``, ``"mesh1"``, ...
        edges : bool
            Draw the triangles' edges.
        shading : {"flat", "smooth"}
            One colour per face, or lighting interpolated from per-vertex normals (recomputed on update).
        scalars : array_like, shape (n_vertices,) or (n_vertices, 3), optional
            Per-vertex values drawn with ``cmap`` (e.g. skinning weights), or RGB colours in [0, 1].
        normals : {None, "faces", "vertices"}
            Draw normals as arrows at face centres or at vertices.
        at : int
            Which view of a figure made with ``n_views > 1`` (0 is the leftmost).

        Returns
        -------
        str
            The layer's name.
        """
        import pyvista as pv

        if shading not in ("flat", "smooth"):
            raise ValueError(f"shading must be 'flat' or 'smooth', got {shading!r}")
        if normals not in (None, "faces", "vertices"):
            raise ValueError(f"normals must be None, 'faces' or 'vertices', got {normals!r}")
        vertices, faces = _as_vertices_faces(mesh, faces)
        name = self._new_name(name, "mesh")
        self._select_view(at)
        poly = pv.PolyData.from_regular_faces(vertices.copy(), faces)
        kwargs = {}
        if scalars is not None:
            values = np.asarray(scalars, dtype=np.float64)
            if values.shape[0] != len(vertices):
                raise ValueError(
                    f"scalars must have n_vertices = {len(vertices)} rows, got shape {values.shape}"
                )
            if values.ndim == 2 and values.shape[1] == 3:
                poly.point_data["colors"] = np.clip(values * 255, 0, 255).astype(np.uint8)
                kwargs.update(scalars="colors", rgb=True)
            else:
                poly.point_data["values"] = values
                kwargs.update(
                    scalars="values", cmap=cmap, clim=clim, show_scalar_bar=show_scalar_bar
                )
        else:
            kwargs["color"] = color
        smooth = shading == "smooth"
        if smooth:
            self._set_point_normals(poly, vertices, faces)
        actor = self.plotter.add_mesh(
            poly,
            show_edges=edges,
            edge_color="#404040",
            line_width=1,
            opacity=opacity,
            smooth_shading=False,
            name=name,
            ambient=0.3,
            diffuse=0.75,
            specular=0.15,
            **kwargs,
        )
        # pyvista's smooth_shading=False sets flat interpolation; our smooth layers bring their own normals
        actor.prop.interpolation = "gouraud" if smooth else "flat"
        glyph = None
        if normals is not None:
            scale = normals_scale or 0.1 * float(np.ptp(vertices, axis=0).max() or 1.0)
            glyph_poly = self._normals_glyph(vertices, faces, normals, scale)
            self.plotter.add_mesh(glyph_poly, color="#c0392b", name=name + "-normals")
            glyph = (glyph_poly, scale, normals)
        self._layers[name] = _Layer(
            "mesh", poly, actor, smooth=smooth, normals_glyph=glyph, faces=faces
        )
        return name

    def add_points(self, points, *, name=None, color="#2c3e50", size=12.0, at=0):
        """Draw points as spheres (joints, a rotation centre, ...)."""
        import pyvista as pv

        pts = as_points(points, "points", count="n_points")
        name = self._new_name(name, "points")
        self._select_view(at)
        poly = pv.PolyData(pts.copy())
        actor = self.plotter.add_mesh(
            poly, color=color, point_size=size, render_points_as_spheres=True, name=name
        )
        self._layers[name] = _Layer("points", poly, actor)
        return name

    def add_labels(self, points, labels=None, *, name=None, size=14, at=0):
        """Write text next to points (by default their indices: vertex numbers of a small mesh)."""
        pts = as_points(points, "points", count="n_points")
        labels = [str(k) for k in range(len(pts))] if labels is None else [str(t) for t in labels]
        if len(labels) != len(pts):
            raise ValueError(
                f"labels must have one entry per point ({len(pts)}), got {len(labels)}"
            )
        name = self._new_name(name, "labels")
        self._select_view(at)
        actor = self.plotter.add_point_labels(
            pts,
            labels,
            font_size=size,
            point_size=1,
            shape_opacity=0.6,
            always_visible=True,
            name=name,
        )
        self._layers[name] = _Layer("labels", None, actor)
        return name

    def add_lines(self, segments, *, name=None, color="#2c3e50", width=4.0, at=0):
        """Draw segments, shape (n_segments, 2, 3) (bones, axes, ...)."""
        import pyvista as pv

        segs = np.asarray(segments, dtype=np.float64)
        if segs.ndim != 3 or segs.shape[1:] != (2, 3):
            raise ValueError(f"segments must have shape (n_segments, 2, 3), got {segs.shape}")
        name = self._new_name(name, "lines")
        self._select_view(at)
        n = len(segs)
        lines = np.column_stack([np.full(n, 2), 2 * np.arange(n), 2 * np.arange(n) + 1]).ravel()
        poly = pv.PolyData(segs.reshape(-1, 3).copy(), lines=lines)
        actor = self.plotter.add_mesh(poly, color=color, line_width=width, name=name)
        self._layers[name] = _Layer("lines", poly, actor)
        return name

    def _select_view(self, at):
        if not 0 <= int(at) < self.n_views:
            raise ValueError(f"at must be a view index in [0, {self.n_views}), got {at}")
        self.plotter.subplot(0, int(at))

    def _new_name(self, name, base):
        if name is None:
            name, k = base, 1
            while name in self._layers:
                name, k = f"{base}{k}", k + 1
        elif name in self._layers:
            raise ValueError(f"a layer named {name!r} already exists in this figure; use update()")
        return name

    @staticmethod
    def _set_point_normals(poly, vertices, faces):
        from .normals import vertex_normals

        poly.point_data["Normals"] = vertex_normals(vertices, faces, weighting="area")
        poly.point_data.active_normals_name = "Normals"

    @staticmethod
    def _normals_glyph(vertices, faces, where, scale):
        import pyvista as pv

        from .normals import face_normals, vertex_normals

        if where == "faces":
            base, direction = vertices[faces].mean(axis=1), face_normals(vertices, faces)
        else:
            base, direction = vertices, vertex_normals(vertices, faces)
        n = len(base)
        pts = np.concatenate([base, base + scale * direction])
        lines = np.column_stack([np.full(n, 2), np.arange(n), np.arange(n) + n]).ravel()
        return pv.PolyData(pts, lines=lines)

    # ------------------------------------------------------------------ updating
    def update(self, name, points, *, scalars=None, render=True):
        """Move a layer's points in place (same connectivity) and render once.

        Parameters
        ----------
        name : str
            The layer's name returned by `add_mesh`, `add_points` or `add_lines`.
        points : array_like
            New positions, the same count as before (``(n_segments, 2, 3)`` for lines).
        scalars : array_like, optional
            New per-vertex values for a mesh drawn with ``scalars``.
        """
        layer = self._layer(name)
        if layer.poly is None:
            raise ValueError(f"{name!r} is a text layer; it cannot be moved")
        new = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        if new.shape != layer.poly.points.shape:
            raise ValueError(
                f"{name!r} has {layer.poly.n_points} points, got an array of shape {np.shape(points)}"
            )
        if not np.all(np.isfinite(new)):
            raise ValueError(f"new points for {name!r} contain NaN or infinite values")
        layer.poly.points[:] = new
        if layer.smooth:
            self._set_point_normals(layer.poly, new, layer.faces)
        if layer.normals_glyph is not None:
            glyph, scale, where = layer.normals_glyph
            glyph.points[:] = self._normals_glyph(new, layer.faces, where, scale).points
        if scalars is not None:
            key = "colors" if "colors" in layer.poly.point_data else "values"
            values = np.asarray(scalars, dtype=np.float64)
            layer.poly.point_data[key] = (
                np.clip(values * 255, 0, 255).astype(np.uint8) if key == "colors" else values
            )
        if render:
            self.render()

    def _layer(self, name):
        try:
            return self._layers[name]
        except KeyError:
            raise KeyError(
                f"no layer named {name!r}; this figure has {sorted(self._layers)}"
            ) from None

    def render(self):
        """Redraw once (live: pushes the new picture to the browser; image mode: refreshes the picture)."""
        self._check_open()
        if self.mode == "image" and self._image_widget is not None:
            self._image_widget.value = self.png()
        elif self._live is not None:
            self._live.push()
        else:
            self.plotter.render()

    # ------------------------------------------------------------------ output
    def _ensure_camera(self):
        if not self._camera_set:
            self.set_view("oblique")

    def set_view(self, view="oblique", *, zoom=1.0):
        """Place the camera.

        ``"oblique"`` (the default: from the front right, a little above, z up), ``"isometric"``, or a
        plane ``"xy"``, ``"xz"``, ``"yz"`` (looking along the third axis; ``"-xz"`` from the other side).
        ``zoom`` > 1 comes closer.
        """
        self._check_open()
        negative = view.startswith("-")
        plane = view.lstrip("-")
        if plane not in ("oblique", "isometric", "xy", "xz", "yz", "yx", "zx", "zy"):
            raise ValueError(
                f"view must be 'oblique', 'isometric', 'xy', 'xz', 'yz' (optionally '-'), got {view!r}"
            )
        for k in range(self.n_views):
            self.plotter.subplot(0, k)
            if plane == "oblique":
                sign = -1.0 if negative else 1.0
                self.plotter.camera_position = [
                    (sign * 1.0, sign * -2.2, 1.3),
                    (0.0, 0.0, 0.0),
                    (0.0, 0.0, 1.0),
                ]
            elif plane == "isometric":
                self.plotter.view_isometric(negative=negative)
            else:
                getattr(self.plotter, f"view_{plane}")(negative=negative)
            if (
                self.n_views > 1 and self._linked
            ):  # one shared camera: fit it to what every view shows
                self.plotter.renderer.reset_camera(bounds=self._union_bounds())
            else:
                self.plotter.reset_camera()
            self.plotter.camera.zoom(0.9 * zoom)  # a margin around the bounds
            if self.n_views > 1 and self._linked:
                break
        self._camera_set = True

    def look_at(self, center, *, direction=(0.0, -1.0, 0.0), distance=None, up=(0.0, 0.0, 1.0)):
        """Point the camera at ``center`` from ``center - distance * direction`` (a close-up on a joint).

        ``direction`` is where the camera looks (default: along +y, i.e. the xz plane seen from the front);
        ``distance`` defaults to the size of what is drawn.
        """
        self._check_open()
        center = as_array(center, "center", (3,))
        direction = as_array(direction, "direction", (3,))
        norm = float(np.linalg.norm(direction))
        if norm == 0.0:
            raise ValueError("direction must be a non-zero vector")
        if distance is None:
            b = np.asarray(self._union_bounds()).reshape(3, 2)
            distance = 2.0 * float(np.linalg.norm(b[:, 1] - b[:, 0]) or 1.0)
        if not distance > 0:
            raise ValueError(f"distance must be positive, got {distance}")
        position = center - float(distance) * direction / norm
        for k in range(self.n_views):
            self.plotter.subplot(0, k)
            self.plotter.camera_position = [
                tuple(position),
                tuple(center),
                tuple(float(u) for u in up),
            ]
            self.plotter.renderer.ResetCameraClippingRange()
            if self.n_views > 1 and self._linked:
                break
        self._camera_set = True

    def _union_bounds(self):
        boxes = []
        for renderer in self.plotter.renderers:
            b = np.asarray(renderer.ComputeVisiblePropBounds(), dtype=float)
            if np.all(np.isfinite(b)) and b[1] >= b[0]:
                boxes.append(b)
        if not boxes:
            return (-1.0, 1.0, -1.0, 1.0, -1.0, 1.0)
        boxes = np.array(boxes)
        return tuple(
            np.ravel(np.column_stack([boxes[:, 0::2].min(axis=0), boxes[:, 1::2].max(axis=0)]))
        )

    def image(self) -> np.ndarray:
        """Render off-screen and return the picture, shape (height, width, 3) uint8."""
        self._check_open()
        self._ensure_camera()
        if self._live is not None:
            self._live.still()
        return np.asarray(self.plotter.screenshot(None, return_img=True))

    def png(self) -> bytes:
        """The current picture as PNG bytes."""
        from PIL import Image

        buffer = io.BytesIO()
        Image.fromarray(self.image()).save(buffer, format="PNG")
        return buffer.getvalue()

    def screenshot(self, path):
        """Write the current picture to ``path`` (PNG)."""
        with open(path, "wb") as f:
            f.write(self.png())
        return path

    def widget(self):
        """The view as an ipywidget (live trame view, or an ``ipywidgets.Image`` in image mode)."""
        self._check_open()
        self._ensure_camera()
        if self._view is not None:
            return self._view
        if self.mode == "live":
            _no_wasm_download()
            _behind_jupyterhub()
            with contextlib.redirect_stdout(
                io.StringIO()
            ):  # trame-vtklocal prints where its files are
                self._view = self.plotter.show(jupyter_backend="trame", return_viewer=True)
            self._live = _LiveImages.for_view(self.plotter, self._view)
        else:
            import ipywidgets as widgets

            self._image_widget = widgets.Image(
                value=self.png(),
                format="png",
                width=self.window_size[0],
                height=self.window_size[1],
            )
            self._view = self._image_widget
        return self._view

    def show(self):
        """Display the figure: a live view in JupyterLab, a PNG in a headless notebook.

        In a plain script (no kernel) nothing is displayed; use `screenshot` or `image` instead.
        """
        self._check_open()
        self._shown_in = _execution_count()
        if self.mode == "static":
            if _in_kernel():
                from IPython.display import Image, display

                display(Image(data=self.png(), format="png"))
            return None
        from IPython.display import display

        display(self.widget())
        return None

    def _ipython_display_(self):
        # `viewer.show(mesh)` at the end of a cell returns the figure it has just displayed: don't show it twice
        if getattr(self, "_shown_in", None) is None or self._shown_in != _execution_count():
            self.show()

    def close(self):
        """Free the render window (and, when live, the figure's trame view)."""
        if self._closed:
            return
        self._closed = True
        view = self._view
        self._view = self._image_widget = None
        if self._live is not None:
            self._live.close()
            self._live = None
        if view is not None and hasattr(view, "close"):
            view.close()
        self.plotter.close()
        self.plotter.deep_clean()

    def _check_open(self):
        if self._closed:
            raise RuntimeError("this figure was closed; make a new Figure")

    def __repr__(self):
        return f"<tpskin Figure ({self.mode}) with layers {sorted(self._layers)}>"


class _LiveImages:
    """Send a live view's new picture to the browser now, rendered once (server-side rendering only).

    ``plotter.render()`` renders, then calls the trame view's ``update()``, which renders again, hands the
    pixels to trame-vtk's encoder thread and publishes the picture that thread finished *last time*; the
    new one follows only when the stale-image timer (``delta_stale_time_before_render``, 0.5 s) fires, and
    is postponed again by every update that comes before. The 'trame' view also serialises the whole
    geometry on every update, for client-side rendering it does not show. `push` instead:

    * renders once, reads the pixels back, encodes a JPEG here and publishes it on the view's image topic
      right away (about 2 ms on top of the render for 600x400);
    * draws without multisampling while updates keep coming (MSAA 4x costs 3x the whole render with
      llvmpipe) and, ``refine_after`` seconds after the last one, once more with the figure's own setting,
      this time through trame-vtk's image cache (``vtkWebApplication.StillRenderToBuffer``) so that trame's
      own later pushes (camera moved with the mouse, resize) start from the current picture;
    * leaves the geometry alone while the view renders on the server, and sends it when the view's toolbar
      switches to client-side rendering (then `push` does what ``plotter.render()`` does).

    Everything here belongs to one figure (its render window, its view id, its state key); it only runs on
    the main thread (the trame server's loop), and hands itself over to that loop when called elsewhere.
    Anything unexpected in trame's internals makes `for_view` return None: the figure then keeps using
    ``plotter.render()``.
    """

    TOPIC = "viewport.image.push.subscription"

    def __init__(self, plotter, viewer, helper, *, quality=90, still_quality=98, refine_after=0.5):
        from vtkmodules.vtkRenderingCore import vtkWindowToImageFilter

        self._plotter = weakref.ref(plotter)
        self._server = viewer.server
        self._views = list(viewer.views)
        self._rw = plotter.render_window
        self._app = helper._vtk_core  # the vtkWebApplication of trame-vtk's image delivery
        self._view_id = helper.id(self._rw)
        self._mode_key = getattr(viewer, "SERVER_RENDERING", None)
        self._still_samples = self._rw.GetMultiSamples()
        self._quality = int(quality)
        self._still_quality = int(still_quality)
        self._failed = False
        self._refine_after = float(refine_after)
        self._refine_handle = None
        self._geometry_stale = False
        self._loop = _running_loop()
        self._w2i = vtkWindowToImageFilter()
        self._w2i.SetInput(self._rw)
        self._w2i.ReadFrontBufferOff()
        self._w2i.ShouldRerenderOff()
        self.closed = False
        self.last_push_ms = None
        if self._mode_key is not None:
            me = weakref.ref(self)

            def on_mode(**state):  # the toolbar's server/client rendering toggle
                live = me()
                if live is not None and not live.closed and not state.get(live._mode_key, True):
                    live._send_geometry()

            self._server.state.change(self._mode_key)(on_mode)

    @classmethod
    def for_view(cls, plotter, widget, **kwargs):
        """The picture sender of a view returned by ``plotter.show(return_viewer=True)``, or None."""
        try:
            from trame_vtk.modules.vtk import get_helper

            viewer = widget.viewer
            helper = get_helper(viewer.server)
            if helper is None or not hasattr(helper, "_vtk_core") or not viewer.views:
                return None
            return cls(plotter, viewer, helper, **kwargs)
        except Exception:  # another trame-pyvista: keep pyvista's own path
            return None

    def _server_rendering(self):
        if self._mode_key is None:
            return True
        return bool(self._server.state[self._mode_key])

    def push(self):
        """Render the figure once and send the picture; falls back to ``plotter.render()`` when client-side."""
        plotter = self._plotter()
        if plotter is None or self.closed:
            return
        if threading.current_thread() is not threading.main_thread():
            if self._loop is not None and not self._loop.is_closed():
                self._loop.call_soon_threadsafe(self.push)
            return
        if self._failed or self._server.protocol is None or not self._server_rendering():
            self.still()
            plotter.render()  # client-side rendering needs the geometry: pyvista's full update
            self._geometry_stale = False
            return
        self._cancel_refine()
        loop = _running_loop()
        try:
            if loop is not None and self._refine_after >= 0:
                self._rw.SetMultiSamples(0)
                self._send(plotter, still=False)
                self._refine_handle = loop.call_later(self._refine_after, self._refine)
            else:  # nothing would come back to refine the picture: draw it at full quality now
                self._rw.SetMultiSamples(self._still_samples)
                self._send(plotter, still=True)
        except Exception:  # trame's internals changed under us: pyvista's own path from now on
            self._failed = True
            self.still()
            plotter.render()

    def _send(self, plotter, *, still):
        from PIL import Image
        from vtkmodules.util.numpy_support import vtk_to_numpy

        t0 = time.perf_counter()
        plotter.renderers.on_plotter_render()
        for callback in list(
            getattr(plotter, "_on_render_callbacks", ())
        ):  # but the trame views' update()
            if not any(
                callback is getattr(view, "_plotter_render_callback", None) for view in self._views
            ):
                callback(plotter)
        quality = self._still_quality if still else self._quality
        if still:  # the render, and trame's cached copy of its picture
            self._app.InvalidateCache(self._rw)
            self._app.StillRenderToBuffer(self._rw, 0, quality)
        else:
            self._rw.Render()
        self._w2i.Modified()
        self._w2i.Update()
        image = self._w2i.GetOutput()
        width, height, _ = image.GetDimensions()
        pixels = vtk_to_numpy(image.GetPointData().GetScalars()).reshape(height, width, -1)[
            ::-1, :, :3
        ]
        buffer = io.BytesIO()
        Image.fromarray(np.ascontiguousarray(pixels)).save(buffer, format="JPEG", quality=quality)
        jpeg = buffer.getvalue()
        work_ms = int(round(1e3 * (time.perf_counter() - t0)))
        self._server.protocol.publish(
            self.TOPIC,
            {
                "image": jpeg,
                "format": "jpeg",
                "id": self._view_id,
                "global_id": self._view_id,
                "size": [width, height],
                "memsize": len(jpeg),
                "stale": False,
                "mtime": 0,
                "localTime": 0,
                "workTime": work_ms,
            },
        )
        self._geometry_stale = True
        self.last_push_ms = work_ms

    def _refine(self):
        self._refine_handle = None
        plotter = self._plotter()
        if plotter is None or self.closed or self._rw.GetMultiSamples() == self._still_samples:
            return
        self._rw.SetMultiSamples(self._still_samples)
        if not self._failed and self._server.protocol is not None and self._server_rendering():
            try:
                self._send(plotter, still=True)
            except Exception:
                self._failed = True
                plotter.render()

    def still(self):
        """Back to the figure's own anti-aliasing now (before a screenshot, or client-side rendering)."""
        self._cancel_refine()
        if self._rw is not None:
            self._rw.SetMultiSamples(self._still_samples)

    def _send_geometry(self):
        if not self._geometry_stale:
            return
        self._geometry_stale = False
        self.still()
        for view in self._views:
            if callable(getattr(type(view), "update_geometry", None)):
                view.update_geometry()

    def _cancel_refine(self):
        if self._refine_handle is not None:
            self._refine_handle.cancel()
            self._refine_handle = None

    def close(self):
        self.closed = True
        self.still()
        self._rw = None


def _running_loop():
    try:
        return asyncio.get_running_loop()
    except RuntimeError:
        return None


def show(mesh, faces=None, **kwargs):
    """Draw one mesh and display it (``kwargs`` go to `Figure.add_mesh`, plus ``window_size``, ``title``).

    Returns the `Figure`, so it can be updated later.
    """
    fig_kwargs = {k: kwargs.pop(k) for k in ("window_size", "title") if k in kwargs}
    view = kwargs.pop("view", "oblique")
    fig = Figure(**fig_kwargs)
    fig.add_mesh(mesh, faces, **kwargs)
    fig.set_view(view)
    fig.show()
    return fig


# ---------------------------------------------------------------------- sliders
class _MainLoopScheduler:
    """Run the newest pending update on the kernel's main thread, merging bursts.

    Slider callbacks may arrive on another thread (JupyterLab 4.6's comms over subshells); VTK must only
    render on the main thread, where the kernel's asyncio loop and the trame server live.
    """

    def __init__(self, run):
        self._run = run
        self._lock = threading.Lock()
        self._pending: dict | None = None
        self._scheduled = False
        try:
            self._loop = asyncio.get_running_loop()
        except RuntimeError:
            self._loop = None
        self._main = threading.main_thread()
        self.error: BaseException | None = None

    def submit(self, values: Mapping):
        with self._lock:
            self._pending = {**(self._pending or {}), **values}
            if self._scheduled:
                return
            self._scheduled = True
        if self._loop is not None and not self._loop.is_closed():
            self._loop.call_soon_threadsafe(self._flush)
        elif threading.current_thread() is self._main:
            self._flush()
        else:  # no loop to hand over to: better to skip a frame than crash the kernel
            with self._lock:
                self._scheduled = False

    def _flush(self):
        with self._lock:
            values, self._pending, self._scheduled = self._pending, None, False
        if values is not None:
            self._run(values)


def _make_slider(name, spec):
    import ipywidgets as widgets

    if isinstance(spec, widgets.ValueWidget):
        return spec
    if isinstance(spec, Mapping):
        spec = dict(spec)
        kind = spec.pop("kind", "float")
        cls = widgets.IntSlider if kind == "int" else widgets.FloatSlider
        spec.setdefault("description", name)
        spec.setdefault("continuous_update", True)
        return cls(**spec)
    values = tuple(spec)
    if len(values) not in (3, 4):
        raise ValueError(
            f"slider {name!r} must be (min, max, value) or (min, max, value, step), got {spec!r}"
        )
    lo, hi, value = values[:3]
    step = values[3] if len(values) == 4 else (hi - lo) / 100
    if all(isinstance(v, (int, np.integer)) for v in values):
        return widgets.IntSlider(
            min=lo, max=hi, value=value, step=step or 1, description=name, continuous_update=True
        )
    return widgets.FloatSlider(
        min=lo,
        max=hi,
        value=value,
        step=step,
        description=name,
        continuous_update=True,
        readout_format=".3g",
    )


# Every live `Interactive`, weakly (it never keeps one alive): lets a test ask a kernel where its slider
# messages arrived. Holds no state that figures share.
_INTERACTIVES: weakref.WeakSet = weakref.WeakSet()


def thread_report() -> dict:
    """Where the slider messages of this kernel's interactive figures arrived, and where they were drawn.

    ``{"arrived": {thread: count}, "updated": {thread: count}}``, thread names cut at the first ``-``
    (``subshell`` for JupyterLab 4.6's side threads). Updates always run on ``MainThread``.
    """
    total = {"arrived": collections.Counter(), "updated": collections.Counter()}
    for inter in list(_INTERACTIVES):
        for key in total:
            total[key].update(inter.threads[key])
    return {key: dict(value) for key, value in total.items()}


class Interactive:
    """What `interact` returns: the figure, its sliders, and the last error raised by the callback."""

    def __init__(self, figure, sliders, callback, target, play=None):
        self.figure = figure
        self.sliders = sliders
        self.callback = callback
        self.target = target
        self.play = play
        self.error: str | None = None
        self._scheduler = _MainLoopScheduler(self._apply)
        self._message = None
        self_ref = weakref.ref(self)

        # where slider messages arrived and where updates ran (thread names: counts), for diagnostics
        self.threads = {"arrived": collections.Counter(), "updated": collections.Counter()}

        def on_change(change, _name=None):
            me = self_ref()
            if me is not None:
                me.threads["arrived"][threading.current_thread().name.split("-")[0]] += 1
                me._scheduler.submit({change["owner"]._tpskin_name: change["new"]})

        for key, slider in sliders.items():
            slider._tpskin_name = key
            slider.observe(on_change, names="value")
        _INTERACTIVES.add(self)

    @property
    def values(self):
        return {key: s.value for key, s in self.sliders.items()}

    def _apply(self, _changed):
        values = self.values  # always draw the newest position of every slider
        self.threads["updated"][threading.current_thread().name.split("-")[0]] += 1
        try:
            result = self.callback(**values)
            if not isinstance(result, Mapping):
                result = {self.target: result}
            for name, value in result.items():
                if isinstance(value, Mapping):  # {"points": ..., "scalars": ...}
                    unknown = set(value) - {"points", "scalars"}
                    if unknown:
                        raise ValueError(
                            f"layer {name!r}: unknown keys {sorted(unknown)}; use 'points' and 'scalars'"
                        )
                    points = value.get("points")
                    if points is None:
                        points = self.figure._layer(name).poly.points
                    self.figure.update(name, points, scalars=value.get("scalars"), render=False)
                else:
                    self.figure.update(name, value, render=False)
            self.figure.render()
            self.error = None
            text = ""
        except Exception as exc:  # shown next to the sliders; the kernel and the view stay alive
            self.error = f"{type(exc).__name__}: {exc}"
            text = f"<span style='color:#c0392b'>⚠ {self.error}</span>"
        if self._message is not None:
            self._message.value = text

    def update(self, **values):
        """Set slider values from code and redraw (what a slider drag does)."""
        for key, value in values.items():
            if key not in self.sliders:
                raise KeyError(f"no slider named {key!r}; sliders are {sorted(self.sliders)}")
            self.sliders[key].value = value
        self._apply(values)

    def widget(self):
        import ipywidgets as widgets

        self._message = widgets.HTML("")
        controls = list(self.sliders.values())
        if self.play is not None:
            controls = [self.play, *controls]
        return widgets.VBox(
            [
                widgets.HBox(controls[:1]),
                *[widgets.HBox([c]) for c in controls[1:]],
                self.figure.widget(),
                self._message,
            ]
        )

    def show(self):
        from IPython.display import display

        if self.figure.mode == "static":
            self.figure.show()
        else:
            display(self.widget())

    def _ipython_display_(self):
        self.show()


def interact(
    figure_or_mesh, callback: Callable, *, target=None, play=None, interval=100, **sliders
):
    """Bind sliders to a function returning new vertex positions, and display the result.

    Parameters
    ----------
    figure_or_mesh : Figure or Mesh
        The figure to animate (its layer ``target`` is updated), or a mesh to draw in a new figure.
    callback : callable
        Called with every slider's value as keyword arguments; returns the new vertices of ``target``
        (an (n_vertices, 3) array) or a dict ``{layer name: new points}`` to move several layers; a value
        may also be a dict ``{"points": ..., "scalars": ...}`` to recolour a layer drawn with ``scalars``.
    target : str, optional
        The layer moved when ``callback`` returns an array; defaults to the figure's first layer.
    play : str, optional
        Name of a slider to drive with an ``ipywidgets.Play`` control (time, for animations).
    interval : int
        Milliseconds between two frames of the Play control.
    **sliders
        One per keyword: ``(min, max, value)``, ``(min, max, value, step)``, a dict of slider options,
        or a ready ipywidgets slider.

    Returns
    -------
    Interactive
        Holds ``figure``, ``sliders`` and ``update(**values)``; displays itself when it ends a cell.

    Notes
    -----
    Live and image modes redraw at every slider move; static mode (no browser) draws the initial
    position only. Errors raised by ``callback`` are shown under the sliders instead of killing the view.
    """
    import ipywidgets as widgets

    if isinstance(figure_or_mesh, Figure):
        figure = figure_or_mesh
    else:
        figure = Figure()
        figure.add_mesh(figure_or_mesh)
    if not figure._layers:
        raise ValueError("the figure has nothing drawn in it; add a mesh first")
    target = target or next(iter(figure._layers))
    figure._layer(target)
    if not sliders:
        raise ValueError("interact needs at least one slider, e.g. angle=(0.0, 3.14, 0.0)")
    made = {key: _make_slider(key, spec) for key, spec in sliders.items()}
    play_widget = None
    if play is not None:
        if play not in made:
            raise ValueError(f"play={play!r} is not one of the sliders {sorted(made)}")
        s = made[play]
        n_steps = max(1, round((s.max - s.min) / (s.step or 1)))
        play_widget = widgets.Play(
            min=0, max=n_steps, step=1, interval=interval, description="play"
        )

        def to_slider(change):
            s.value = s.min + change["new"] * (s.max - s.min) / n_steps

        play_widget.observe(to_slider, names="value")
    inter = Interactive(figure, made, callback, target, play_widget)
    inter._apply({})  # draw the initial position (errors shown, not raised)
    if inter.error is not None:
        raise RuntimeError(f"the callback failed on the sliders' initial values: {inter.error}")
    return inter

"""`Figure`: meshes, points, labels and lines in one pyvista plotter, updated in place; and `show`."""

from __future__ import annotations

import contextlib
import io
import types
import typing

import numpy as np

from .._validate import as_array, as_faces, as_points
from ..mesh import Mesh
from . import _server, _trame_internals
from .browser_rendering import BrowserScene, single_precision
from .environment import (
    behind_jupyterhub,
    display_mode,
    execution_count,
    grading,
    in_kernel,
    no_wasm_download,
    prepare_offscreen,
    rendering,
)
from .live import LiveImages

__all__ = ["Figure", "Layer", "show"]


def _as_vertices_faces(mesh, faces=None):
    if isinstance(mesh, Mesh):
        if faces is not None:
            raise ValueError("pass either a Mesh or (vertices, faces), not a Mesh and faces")
        return mesh.vertices, mesh.faces
    if faces is None:
        raise ValueError("faces is required when mesh is an array of vertices")
    vertices = as_points(mesh, "vertices")
    return vertices, as_faces(faces, len(vertices), "faces")


class Layer:
    """One drawn object of a `Figure`, as `Figure.layers` gives it (read it; `Figure.update` moves it).

    Attributes
    ----------
    kind : {"mesh", "points", "labels", "lines"}
        What `Figure.add_mesh`, `add_points`, `add_labels` or `add_lines` drew.
    at : int
        The view it is drawn in (0 is the leftmost).
    poly : pyvista.PolyData or None
        Its points and connectivity as drawn (None for labels); ``poly.points`` are the current positions.
    actor : pyvista.Actor
        Its VTK actor (colour, lighting, visibility).
    """

    def __init__(self, kind, poly, actor, *, smooth=False, normals_glyph=None, faces=None, at=0):
        self.kind = kind
        self.at = at  # the view it is drawn in
        self.poly = poly
        self.actor = actor
        self.smooth = smooth
        self.normals_glyph = normals_glyph  # (glyph PolyData, scale, where) or None
        self.faces = faces


class _LayerUpdate(typing.NamedTuple):
    """A layer's new arrays, made by `Figure._prepare_update`, written by `Figure._apply_update`."""

    layer: Layer
    points: np.ndarray
    normals: np.ndarray | None
    glyph_points: np.ndarray | None
    scalars_key: str | None
    scalars: np.ndarray | None


class _Unplotted:
    """`Figure.plotter` under `tpskin grade`: takes every call and attribute, draws nothing.

    Importing pyvista's plotting (VTK's rendering and matplotlib) and opening a render window is about
    a second in each graded notebook's fresh kernel, for pictures nobody looks at. A notebook's own
    ``fig.plotter.camera.position = ...`` still runs; what it reads back is this object again.
    """

    def __getattr__(self, name):
        if name.startswith("__"):
            raise AttributeError(name)
        return self

    def __setattr__(self, name, value):
        pass

    def __call__(self, *args, **kwargs):
        return self

    def __getitem__(self, key):
        return self

    def __iter__(self):
        return iter(())

    def __repr__(self):
        return "<not drawn: tpskin grade>"


class Figure:
    """A 3D view of one or more meshes, updated in place.

    Parameters
    ----------
    window_size : (int, int), default (600, 400)
        Width and height of the picture in pixels (all views together).
    title : str, optional
        Text written in the lower-left corner of the first view (the live view's toolbar covers the top).
    background : str, default "white"
        Background colour (any colour pyvista knows: a name or ``"#rrggbb"``).
    n_views : int, default 1
        Number of views side by side, left to right; ``add_mesh(..., at=k)`` draws in view ``k``.
    titles : sequence of str, optional
        One title per view (None or ``""`` for none); replaces ``title``.
    link_views : bool, default True
        With ``n_views > 1``: one camera shared by every view (rotating one rotates all), framed on
        everything drawn; otherwise each view has its own camera.
    mode : {None, "live", "image", "static"}
        How the figure is displayed; None (the default) takes `display_mode`. ``"static"`` draws
        off-screen in any kernel (a figure only timed or saved, never shown live).

    Attributes
    ----------
    mode : {"live", "image", "static"}
        How the figure is displayed, from `display_mode` when it was made.
    rendering : {"server", "browser"}
        Where a live view is rendered, from `~tpskin.viewer.environment.rendering` when the figure was
        made (``TPSKIN_RENDERING``, or `~tpskin.viewer.set_rendering`); always ``"server"`` in image and
        static modes.
    plotter : pyvista.Plotter
        The plotter behind the figure, for what the figure does not offer. Under `tpskin grade`
        (``TPSKIN_GRADING=1`` when the figure is made) there is none: an object that accepts every
        call and draws nothing stands in, and `image` gives a blank picture (checks never depend on
        pictures).

    Raises
    ------
    ValueError
        If ``n_views`` is less than 1, ``titles`` has not one entry per view, or ``mode`` is not one
        of the above; in live mode, if ``TPSKIN_RENDERING`` is neither ``"server"`` nor ``"browser"``.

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
        mode=None,
    ):
        if mode not in (None, "live", "image", "static"):
            raise ValueError(f"mode must be None, 'live', 'image' or 'static', got {mode!r}")
        prepare_offscreen()
        self.mode = mode or display_mode()
        self.rendering = rendering() if self.mode == "live" else "server"
        self.window_size = tuple(int(s) for s in window_size)
        if int(n_views) < 1:
            raise ValueError(f"n_views must be at least 1, got {n_views}")
        self.n_views = int(n_views)
        if grading():
            self.plotter = _Unplotted()
        else:
            import pyvista as pv

            self.plotter = pv.Plotter(
                off_screen=self.mode != "live",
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
        # One size for every pane's title, the largest (up to 14 px) at which the longest fits its
        # pane (a corner annotation would scale each title with its own length instead)
        pane_width = self.window_size[0] / self.n_views
        longest = max((len(t) for t in titles if t), default=1)
        title_size = int(max(8, min(14, (pane_width - 16) / (0.9 * longest))))
        for k, text in enumerate(titles):
            if text:
                self.plotter.subplot(0, k)
                # lower left, in pixels: the live view's toolbar covers the top
                self.plotter.add_text(text, position=(8, 6), font_size=title_size, color="black")
        self._linked = bool(link_views)
        if self.n_views > 1 and link_views:
            self.plotter.link_views()
        self._layers: dict[str, Layer] = {}
        self._camera_set = False
        self._camera_request = None  # ("view", view, zoom) from set_view, "look_at", or None
        self._motion_bounds: dict[
            int, tuple
        ] = {}  # per view: where moving layers go (frame_motion)
        self._image_widget = None
        self._view = None
        self._live = None  # LiveImages once the live view is shown
        self._picking = None  # the PickHandler of on_pick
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
        scalar_bar_title=None,
        at=0,
    ):
        """Draw a triangle mesh.

        Parameters
        ----------
        mesh : Mesh or array_like, shape (n_vertices, 3)
            A `Mesh`, or the vertices (then ``faces`` is required).
        faces : array_like, shape (n_faces, 3), optional
            Vertex indices of each triangle, counter-clockwise seen from outside; only with vertices.
        name : str, optional
            Name used by `update`; defaults to ``"mesh"``, ``"mesh1"``, ...
        color : str, default "#e8c07d"
            The surface's colour when ``scalars`` is not given.
        edges : bool, default True
            Draw the triangles' edges (dark grey).
        shading : {"flat", "smooth"}
            One colour per face, or lighting interpolated from per-vertex normals (recomputed on update).
        scalars : array_like, shape (n_vertices,) or (n_vertices, 3), optional
            Per-vertex values drawn with ``cmap`` (e.g. skinning weights), or RGB colours in [0, 1].
        cmap : str, default "viridis"
            Matplotlib colour map for one value per vertex.
        clim : (float, float), optional
            Values drawn with the first and last colour of ``cmap``; defaults to the range of ``scalars``
            when the mesh is added (it stays fixed when `update` changes the values).
        opacity : float, default 1.0
            1 opaque, 0 invisible.
        normals : {None, "faces", "vertices"}
            Draw normals as red segments at face centres or at vertices (moved by `update`).
        normals_scale : float, optional
            Length of those segments; defaults to a tenth of the mesh's largest extent.
        show_scalar_bar : bool, default False
            Draw the colour bar of ``cmap`` (one value per vertex only), upright at the right edge of
            its view, with three ticks.
        scalar_bar_title : str, optional
            The quantity the colours show, written above the colour bar (``"weight of the forearm"``);
            defaults to the layer's name. Two bars of one figure need two titles.
        at : int, default 0
            Which view of a figure made with ``n_views > 1`` (0 is the leftmost).

        Returns
        -------
        str
            The layer's name.

        Raises
        ------
        ValueError
            If ``shading``, ``normals`` or ``at`` is not one of the values above, if ``faces`` is given
            with a `Mesh` or missing with vertices, if ``scalars`` has not one row per vertex, or if
            ``name`` is already taken.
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
        kwargs = _colour_kwargs(
            poly,
            scalars,
            color=color,
            cmap=cmap,
            clim=clim,
            scalar_bar_title=(scalar_bar_title or name) if show_scalar_bar else None,
        )
        smooth = shading == "smooth"
        if smooth:
            self._set_point_normals(poly, self._smooth_normals(vertices, faces))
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
        self._layers[name] = Layer(
            "mesh", poly, actor, smooth=smooth, normals_glyph=glyph, faces=faces, at=int(at)
        )
        return name

    def add_points(self, points, *, name=None, color="#2c3e50", size=12.0, at=0):
        """Draw points as spheres (joints, a rotation centre, ...).

        Parameters
        ----------
        points : array_like, shape (n_points, 3)
            Where to draw them.
        name : str, optional
            Name used by `update`; defaults to ``"points"``, ``"points1"``, ...
        color : str, default "#2c3e50"
            Their colour.
        size : float, default 12.0
            Their diameter on screen, in pixels.
        at : int, default 0
            Which view of a figure made with ``n_views > 1``.

        Returns
        -------
        str
            The layer's name.
        """
        import pyvista as pv

        pts = as_points(points, "points", count="n_points")
        name = self._new_name(name, "points")
        self._select_view(at)
        poly = pv.PolyData(pts.copy())
        actor = self.plotter.add_mesh(
            poly, color=color, point_size=size, render_points_as_spheres=True, name=name
        )
        self._layers[name] = Layer("points", poly, actor, at=int(at))
        return name

    def add_labels(self, points, labels=None, *, name=None, size=14, at=0):
        """Write text next to points (by default their indices: vertex numbers of a small mesh).

        Parameters
        ----------
        points : array_like, shape (n_points, 3)
            Where the labels go.
        labels : sequence, optional
            One label per point (converted with ``str``); defaults to ``0, 1, ..., n_points - 1``.
        name : str, optional
            The layer's name; defaults to ``"labels"``, ``"labels1"``, ... Labels cannot be moved by `update`.
        size : int, default 14
            Font size in points.
        at : int, default 0
            Which view of a figure made with ``n_views > 1``.

        Returns
        -------
        str
            The layer's name.
        """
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
        self._layers[name] = Layer("labels", None, actor, at=int(at))
        return name

    def add_lines(self, segments, *, name=None, color="#2c3e50", width=4.0, at=0):
        """Draw segments (bones, axes, ...).

        Parameters
        ----------
        segments : array_like, shape (n_segments, 2, 3)
            The two end points of each segment.
        name : str, optional
            Name used by `update`; defaults to ``"lines"``, ``"lines1"``, ...
        color : str, default "#2c3e50"
            Their colour.
        width : float, default 4.0
            Line width in pixels.
        at : int, default 0
            Which view of a figure made with ``n_views > 1``.

        Returns
        -------
        str
            The layer's name.
        """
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
        self._layers[name] = Layer("lines", poly, actor, at=int(at))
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
    def _smooth_normals(vertices, faces):
        """The per-vertex normals a smooth layer is drawn with (area-weighted)."""
        from ..normals import vertex_normals

        return vertex_normals(vertices, faces, weighting="area")

    @staticmethod
    def _set_point_normals(poly, normals):
        poly.point_data["Normals"] = normals
        poly.point_data.active_normals_name = "Normals"

    @classmethod
    def _normals_glyph(cls, vertices, faces, where, scale):
        import pyvista as pv

        pts = cls._normals_glyph_points(vertices, faces, where, scale)
        n = len(pts) // 2
        lines = np.column_stack([np.full(n, 2), np.arange(n), np.arange(n) + n]).ravel()
        return pv.PolyData(pts, lines=lines)

    @staticmethod
    def _normals_glyph_points(vertices, faces, where, scale):
        """The normals' segments, ``(2 n, 3)``: their bases, then their tips."""
        from ..normals import face_normals, vertex_normals

        if where == "faces":
            base, direction = vertices[faces].mean(axis=1), face_normals(vertices, faces)
        else:
            base, direction = vertices, vertex_normals(vertices, faces)
        return np.concatenate([base, base + scale * direction])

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
        render : bool, default True
            Redraw now; pass False to move several layers and call `render` once.

        Raises
        ------
        ValueError
            If the point count differs, the points are not finite, or the layer is text.
        KeyError
            If there is no layer ``name``.
        """
        self._apply_update(self._prepare_update(name, points, scalars=scalars))
        if render:
            self.render()

    def _prepare_update(self, name, points, *, scalars=None):
        """What `update` writes into layer ``name``: checked, copied, normals computed; VTK untouched.

        Safe on another thread than the one drawing (`sliders.Interactive` computes it on the
        slider's worker thread while the main thread renders). The points are copied: the caller may
        reuse its array for the next frame. Raises as `update` does.
        """
        layer = self._layer(name)
        if layer.poly is None:
            raise ValueError(f"{name!r} is a text layer; it cannot be moved")
        new = np.array(points, dtype=np.float64).reshape(-1, 3)
        if new.shape != layer.poly.points.shape:
            raise ValueError(
                f"{name!r} has {layer.poly.n_points} points, got an array of shape {np.shape(points)}"
            )
        if not np.all(np.isfinite(new)):
            raise ValueError(f"new points for {name!r} contain NaN or infinite values")
        normals = self._smooth_normals(new, layer.faces) if layer.smooth else None
        glyph = None
        if layer.normals_glyph is not None:
            _, scale, where = layer.normals_glyph
            glyph = self._normals_glyph_points(new, layer.faces, where, scale)
        key = values = None
        if scalars is not None:
            key = "colors" if "colors" in layer.poly.point_data else "values"
            values = np.array(scalars, dtype=np.float64)  # a copy, as the points
            if key == "colors":
                values = np.clip(values * 255, 0, 255).astype(np.uint8)
        return _LayerUpdate(layer, new, normals, glyph, key, values)

    @staticmethod
    def _changes_nothing(update):
        """Whether `_apply_update` would leave its layer as it is (same points, same scalars)."""
        poly = update.layer.poly
        if not np.array_equal(update.points, poly.points):
            return False
        if update.scalars_key is None:
            return True
        now = poly.point_data.get(update.scalars_key)
        return now is not None and np.array_equal(update.scalars, now)

    @classmethod
    def _apply_update(cls, update):
        """Write a `_prepare_update` into its layer's VTK arrays (on the thread that draws)."""
        poly = update.layer.poly
        poly.points[:] = update.points
        if update.normals is not None:
            cls._set_point_normals(poly, update.normals)
        if update.glyph_points is not None:
            update.layer.normals_glyph[0].points[:] = update.glyph_points
        if update.scalars_key is not None:
            poly.point_data[update.scalars_key] = update.scalars

    def remove(self, name):
        """Take a layer out of the figure (its actors too); draw it again with `add_mesh` & co.

        Parameters
        ----------
        name : str
            The layer's name.

        Raises
        ------
        KeyError
            If there is no layer ``name``.
        """
        self._check_open()
        layer = self._layer(name)
        self.plotter.remove_actor(layer.actor, render=False)
        if layer.normals_glyph is not None:
            self.plotter.remove_actor(name + "-normals", render=False)
        del self._layers[name]

    @property
    def layers(self):
        """What the figure draws: a read-only ``{name: Layer}`` mapping, in the order it was drawn.

        Examples
        --------
        >>> fig = Figure(window_size=(64, 64), mode="static")
        >>> fig.add_points([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]], name="ends")
        'ends'
        >>> layer = fig.layers["ends"]
        >>> layer.kind, layer.at, layer.poly.n_points
        ('points', 0, 2)
        >>> fig.close()
        """
        return types.MappingProxyType(self._layers)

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
        if grading():
            return
        if self.mode == "image" and self._image_widget is not None:
            self._image_widget.value = self.png()
        elif self._live is not None:
            self._live.push()
        else:
            self.plotter.render()

    # ------------------------------------------------------------------ picking
    def on_pick(self, callback, *, layers=None, active=None):
        """Call ``callback(pick)`` with the vertex under the mouse when it clicks or drags on a mesh.

        In a live view (rendered on the server, the default) a press on one of ``layers`` starts a stroke
        instead of turning the camera, and every position of the drag is picked; ``callback`` runs on the
        kernel's main thread with a `~tpskin.viewer.picking.Pick` (``layer``, ``vertex``, ``point``, and
        ``vertices``: every vertex picked since its last call, when a drag goes faster than the callback).
        A press anywhere else turns the camera as usual. In image and static modes nothing is picked and
        nothing fails: the handler's ``available`` is False and its ``message`` says so, in one line.

        Parameters
        ----------
        callback : callable
            ``callback(pick)``; exceptions it raises are kept in the handler's ``error``, never raised
            in the view.
        layers : str or sequence of str, optional
            The mesh layers that can be picked; defaults to every mesh of the figure.
        active : callable, optional
            Asked at each press on a layer; False lets that press turn the camera (e.g. while a brush is
            in a "look" mode). None: always picking.

        Returns
        -------
        PickHandler
            With ``available``, ``message``, ``error``, ``picks``, ``calls`` and ``close()``. A second
            `on_pick` replaces the first.

        Raises
        ------
        ValueError
            If a layer of ``layers`` is not a mesh, or the figure has no mesh to pick.
        KeyError
            If the figure has no layer of a name in ``layers``.
        """
        from .picking import PickHandler

        self._check_open()
        if layers is None:
            layers = [name for name, layer in self._layers.items() if layer.kind == "mesh"]
        elif isinstance(layers, str):
            layers = [layers]
        layers = list(layers)
        for name in layers:
            if self._layer(name).kind != "mesh":
                raise ValueError(
                    f"only meshes can be picked; {name!r} is a {self._layers[name].kind} layer"
                )
        if not layers:
            raise ValueError("on_pick needs a mesh to pick; add one first")
        if self._picking is not None:
            self._picking.close()
        self._picking = PickHandler(self, callback, layers=layers, active=active)
        if self.rendering == "browser":  # the browser keeps the mouse to itself (vtk.js's camera)
            self._picking.close()
            self._picking.available = False
            self._picking.message = (
                "Mouse: cannot pick in this view (rendered in the browser); "
                "use the sliders instead."
            )
        return self._picking

    # ------------------------------------------------------------------ output
    def _ensure_camera(self):
        if not self._camera_set:
            self.set_view("oblique")

    def set_view(self, view="oblique", *, zoom=1.0):
        """Place the camera of every view, framing what is drawn.

        Parameters
        ----------
        view : str, default "oblique"
            ``"oblique"`` (from the front right, a little above, z up), ``"isometric"``, or a plane
            ``"xy"``, ``"xz"``, ``"yz"`` (looking along the third axis); a leading ``"-"`` (``"-xz"``)
            looks from the other side.
        zoom : float, default 1.0
            Greater than 1 comes closer.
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
            linked = self.n_views > 1 and self._linked  # one shared camera: fit it to every view
            self.plotter.renderer.reset_camera(
                bounds=self._union_bounds() if linked else self._view_bounds(k)
            )
            self.plotter.camera.zoom(0.9 * zoom)  # a margin around the bounds
            if linked:
                break
        self._camera_set = True
        self._camera_request = ("view", view, zoom)

    def frame_motion(self, bounds_by_view):
        """Frame also where layers will move: the camera then keeps the whole motion in the picture.

        `interact` calls it with the bounds its callback reaches over the sliders' range. The camera set
        by `set_view` (or the default one) is placed again with these bounds included; a camera placed by
        `look_at` or `frame` (a close-up) is left alone.

        Parameters
        ----------
        bounds_by_view : mapping of int to (float, float, float, float, float, float)
            ``{view index: (xmin, xmax, ymin, ymax, zmin, zmax)}``, added to what each view shows now
            (and to the bounds given before).
        """
        self._check_open()
        for k, bounds in bounds_by_view.items():
            if not 0 <= int(k) < self.n_views:
                raise ValueError(f"view index must be in [0, {self.n_views}), got {k}")
            self._motion_bounds[int(k)] = _merge_bounds([self._motion_bounds.get(int(k)), bounds])
        if self._camera_request == "look_at":
            return
        view, zoom = ("oblique", 1.0)
        if self._camera_request is not None:
            _, view, zoom = self._camera_request
        self.set_view(view, zoom=zoom)

    def refit(self):
        """Frame what the views show now, the camera still looking from where it is; then redraw.

        For a mesh a slider has moved out of the picture (the refit button next to `interact`'s
        sliders calls it). The camera's direction and up are kept (a view rotated with the mouse stays
        rotated); only its distance and target change.
        """
        self._check_open()
        linked = self.n_views > 1 and self._linked
        for k in range(self.n_views):
            self.plotter.subplot(0, k)
            shown = (
                self._union_bounds()
                if linked
                else _merge_bounds([tuple(self.plotter.renderers[k].ComputeVisiblePropBounds())])
            )
            if shown is not None:
                self.plotter.renderer.reset_camera(render=False, bounds=shown)
                self.plotter.camera.zoom(0.9)
            if linked:
                break
        self._camera_set = True
        self.render()

    def look_at(self, center, *, direction=(0.0, -1.0, 0.0), distance=None, up=(0.0, 0.0, 1.0)):
        """Point the camera at ``center`` from ``center - distance * direction`` (a close-up on a joint).

        Parameters
        ----------
        center : array_like, shape (3,)
            The point looked at.
        direction : array_like, shape (3,), default (0, -1, 0)
            Where the camera looks (any length but zero); by default it sits on the +y side of
            ``center`` and looks along -y at the xz plane.
        distance : float, optional
            From the camera to ``center``; defaults to twice the diagonal of what is drawn.
        up : array_like, shape (3,), default (0, 0, 1)
            The direction that points up on screen.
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
        self._place_camera(range(self.n_views), position, center, up)

    def frame(self, points, *, at=None, direction=(0.0, -1.0, 0.0), up=(0.0, 0.0, 1.0), zoom=1.0):
        """Aim the camera along ``direction`` at ``points``, as close as it can with all of them in view.

        The close-up of a joint (the points of the skin near it), or the whole of a motion (every pose
        of a clip): the camera looks at the centre of the points' box, from the distance at which the
        farthest point across or up reaches the edge of the view (less a margin of a few percent).

        Parameters
        ----------
        points : array_like, shape (n_points, 3)
            What must be in the picture (at least one point).
        at : int, optional
            The view to aim (0 is the leftmost); None aims every view. Views linked by ``link_views``
            share one camera: aiming one aims them all.
        direction : array_like, shape (3,), default (0, -1, 0)
            Where the camera looks, as in `look_at` (by default from the +y side along -y).
        up : array_like, shape (3,), default (0, 0, 1)
            The direction that points up on screen (not parallel to ``direction``).
        zoom : float, default 1.0
            Greater than 1 comes closer (the points then overflow the view), less than 1 steps back.

        Raises
        ------
        ValueError
            If ``points`` is empty or not finite, ``direction`` is zero or parallel to ``up``, ``zoom``
            is not positive, or ``at`` is not a view index.

        Notes
        -----
        With the camera's axes ``right``, ``screen_up`` and ``forward`` and the box's centre ``c``, a point
        ``p`` at ``x = (p - c) . right``, ``y = (p - c) . screen_up``, ``z = (p - c) . forward`` is in view
        from a camera at distance ``d`` when ``|x| <= (d + z) tan(a_x)`` and ``|y| <= (d + z) tan(a_y)``,
        ``2 a_y`` the camera's vertical view angle and ``tan(a_x) = (width / height) tan(a_y)``: ``d`` is
        the largest of ``|x| / tan(a_x) - z`` and ``|y| / tan(a_y) - z``.

        Examples
        --------
        >>> cube = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], dtype=float)
        >>> fig = Figure(window_size=(120, 90), mode="static")
        >>> _ = fig.add_points(cube)
        >>> fig.frame(cube, direction=(0.0, 1.0, 0.0))     # from the -y side, looking along +y
        >>> camera = fig.plotter.camera
        >>> np.round(camera.focal_point, 6).tolist(), bool(camera.position[1] < 0.0)
        ([0.5, 0.5, 0.5], True)
        >>> fig.close()
        """
        self._check_open()
        points = as_points(points, "points")
        if len(points) == 0:
            raise ValueError("points must hold at least one point")
        if at is not None:
            self._select_view(at)
        forward = as_array(direction, "direction", (3,))
        up = as_array(up, "up", (3,))
        if not np.linalg.norm(forward) > 0:
            raise ValueError("direction must be a non-zero vector")
        forward = forward / np.linalg.norm(forward)
        right = np.cross(forward, up)
        if not np.linalg.norm(right) > 1e-9 * max(1.0, float(np.linalg.norm(up))):
            raise ValueError(f"up must not be parallel to direction, got up={up.tolist()}")
        right /= np.linalg.norm(right)
        screen_up = np.cross(right, forward)
        if not float(zoom) > 0:
            raise ValueError(f"zoom must be positive, got {zoom}")
        views = range(self.n_views) if at is None else [int(at)]
        center = (points.min(axis=0) + points.max(axis=0)) / 2
        offsets = points - center
        angle = (
            30.0 if grading() else self.plotter.renderers[views[0]].GetActiveCamera().GetViewAngle()
        )
        tan_y = np.tan(np.radians(angle / 2))
        tan_x = tan_y * (self.window_size[0] / self.n_views) / self.window_size[1]
        depth = offsets @ forward
        needed = np.maximum(
            np.abs(offsets @ right) / tan_x - depth, np.abs(offsets @ screen_up) / tan_y - depth
        )
        # a margin of 6 %; never closer than the points' box allows (a single point, a flat set)
        extent = float(np.linalg.norm(points.max(axis=0) - points.min(axis=0)))
        distance = max(1.06 * float(needed.max()), 0.5 * extent, 1e-6) / float(zoom)
        self._place_camera(views, center - distance * forward, center, up)

    def _place_camera(self, views, position, center, up):
        for k in views:
            self.plotter.subplot(0, k)
            self.plotter.camera_position = [
                tuple(float(c) for c in position),
                tuple(float(c) for c in center),
                tuple(float(u) for u in up),
            ]
            self.plotter.renderer.ResetCameraClippingRange()
            if self.n_views > 1 and self._linked:
                break
        self._camera_set = True
        self._camera_request = "look_at"

    def _view_bounds(self, k):
        """What view ``k`` shows now, and where its layers move (`frame_motion`)."""
        renderer = self.plotter.renderers[k]
        shown = tuple(renderer.ComputeVisiblePropBounds())
        merged = _merge_bounds([shown, self._motion_bounds.get(k)])
        return merged if merged is not None else (-1.0, 1.0, -1.0, 1.0, -1.0, 1.0)

    def _union_bounds(self):
        merged = _merge_bounds([self._view_bounds(k) for k in range(self.n_views)])
        return merged if merged is not None else (-1.0, 1.0, -1.0, 1.0, -1.0, 1.0)

    def image(self) -> np.ndarray:
        """Render off-screen and return the picture.

        Returns
        -------
        ndarray, shape (height, width, 3), dtype uint8
            The RGB picture, at full quality (anti-aliased) also in live mode; white when the figure
            was made under `tpskin grade`, which draws nothing.
        """
        self._check_open()
        if isinstance(self.plotter, _Unplotted):
            return np.full((self.window_size[1], self.window_size[0], 3), 255, dtype=np.uint8)
        self._ensure_camera()
        if self._live is not None:
            self._live.still()
        else:  # pyvista's screenshot renders only the first time: show what update() changed since
            self.plotter.render()
        return np.asarray(self.plotter.screenshot(None, return_img=True))

    def png(self) -> bytes:
        """The current picture as PNG bytes."""
        from PIL import Image

        buffer = io.BytesIO()
        Image.fromarray(self.image()).save(buffer, format="PNG")
        return buffer.getvalue()

    def screenshot(self, path):
        """Write the current picture to a PNG file.

        Parameters
        ----------
        path : str or path-like
            Where to write it.

        Returns
        -------
        str or path-like
            ``path``.
        """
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
            no_wasm_download()
            behind_jupyterhub()
            browser = self.rendering == "browser"
            if browser:  # the first scene in single precision too (what vtk.js draws)
                single_precision(self.plotter)
            with contextlib.redirect_stdout(
                io.StringIO()
            ):  # trame-vtklocal prints where its files are
                # the toolbar starts folded into one small round button in the top-left corner;
                # the view's page loads only when scrolled to (after Run All, views loading all at once
                # kept the first one blank for long: benchmarks/README.md, views after Run All)
                self._view = self.plotter.show(
                    jupyter_backend="client" if browser else "trame",
                    return_viewer=True,
                    jupyter_kwargs={
                        "name": _server.view_server(),  # this kernel's: loopback, its own secret
                        "collapse_menu": True,
                        "handler": _server.with_secret(_trame_internals.lazy_view_widget),
                    },
                )
            sender = BrowserScene if browser else LiveImages
            self._live = sender.for_view(self.plotter, self._view)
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
        self._shown_in = execution_count()
        if grading():  # `tpskin grade`: nobody looks at the picture
            return None
        if self.mode == "static":
            if in_kernel():
                from IPython.display import Image, display

                display(Image(data=self.png(), format="png"))
            return None
        from IPython.display import display

        display(self.widget())
        return None

    def _ipython_display_(self):
        # `viewer.show(mesh)` at the end of a cell returns the figure it has just displayed: don't show it twice
        if getattr(self, "_shown_in", None) is None or self._shown_in != execution_count():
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
        if self._picking is not None:
            self._picking.close()
            self._picking = None
        if view is not None and hasattr(view, "close"):
            view.close()
        self.plotter.close()
        self.plotter.deep_clean()

    def _check_open(self):
        if self._closed:
            raise RuntimeError("this figure was closed; make a new Figure")

    def __repr__(self):
        return f"<tpskin Figure ({self.mode}) with layers {sorted(self._layers)}>"


def _colour_kwargs(poly, scalars, *, color, cmap, clim, scalar_bar_title):
    """``plotter.add_mesh``'s colour arguments for `Figure.add_mesh`, its scalars stored on ``poly``.

    No ``scalars``: the plain ``color``; one value per vertex: ``cmap`` over ``clim``, with an upright
    colour bar at the view's right edge when ``scalar_bar_title`` is given; three values per vertex:
    RGB colours in [0, 1].
    """
    if scalars is None:
        return {"color": color}
    values = np.asarray(scalars, dtype=np.float64)
    if values.shape[0] != poly.n_points:
        raise ValueError(
            f"scalars must have n_vertices = {poly.n_points} rows, got shape {values.shape}"
        )
    if values.ndim == 2 and values.shape[1] == 3:
        poly.point_data["colors"] = np.clip(values * 255, 0, 255).astype(np.uint8)
        return {"scalars": "colors", "rgb": True}
    poly.point_data["values"] = values
    kwargs = {"scalars": "values", "cmap": cmap, "clim": clim}
    kwargs["show_scalar_bar"] = scalar_bar_title is not None
    if scalar_bar_title is not None:
        kwargs["scalar_bar_args"] = {**_SCALAR_BAR, "title": scalar_bar_title}
    return kwargs


# The colour bar of a mesh's values: upright at the right edge of its view, three ticks.
_SCALAR_BAR = {
    "vertical": True,
    "position_x": 0.86,
    "position_y": 0.12,
    "width": 0.05,
    "height": 0.55,
    "n_labels": 3,
    "fmt": "%.2g",
    "title_font_size": 14,
    "label_font_size": 12,
    "color": "black",
}


def _merge_bounds(boxes):
    """The box around every valid ``(xmin, xmax, ymin, ymax, zmin, zmax)`` in ``boxes`` (None if none)."""
    valid = []
    for box in boxes:
        if box is None:
            continue
        b = np.asarray(box, dtype=float)
        if b.shape == (6,) and np.all(np.isfinite(b)) and np.all(b[1::2] >= b[0::2]):
            valid.append(b)
    if not valid:
        return None
    valid = np.array(valid)
    return tuple(
        float(x)
        for x in np.ravel(np.column_stack([valid[:, 0::2].min(axis=0), valid[:, 1::2].max(axis=0)]))
    )


def show(mesh, faces=None, *, window_size=(600, 400), title=None, view="oblique", **mesh_options):
    """Draw one mesh and display it.

    Parameters
    ----------
    mesh : Mesh or array_like, shape (n_vertices, 3)
        A `Mesh`, or the vertices (then ``faces`` is required).
    faces : array_like, shape (n_faces, 3), optional
        Vertex indices of each triangle; only with vertices.
    window_size : (int, int), default (600, 400)
        Width and height of the picture in pixels.
    title : str, optional
        Text written in the lower-left corner.
    view : str, default "oblique"
        The camera, as in `Figure.set_view`.
    **mesh_options
        Passed to `Figure.add_mesh` (``scalars``, ``shading``, ``edges``, ...).

    Returns
    -------
    Figure
        The figure, displayed already, so that it can be updated later.
    """
    fig = Figure(window_size=window_size, title=title)
    fig.add_mesh(mesh, faces, **mesh_options)
    fig.set_view(view)
    fig.show()
    return fig

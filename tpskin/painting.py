"""Painted weights (the lecture's *méthode 2 : un artiste peint directement sur le maillage*).

An artist corrects skinning weights where the automatic ones are wrong: a brush adds (or removes)
one bone's weight around a vertex, the other bones' weights of every touched vertex are scaled so
that each row still sums to 1, and every dab can be undone. `WeightPainter` holds the weights
being painted, the brush and the undo stack, and saves and loads the result (``.npz``).

What the brush does to one vertex at distance ``d`` from the brush's centre, with the bone's weight
``w_b`` and the brush's influence ``f = strength * falloff(d / radius)`` (0 beyond the radius):

* ``mode="add"``: ``w_b <- w_b + f (1 - w_b)`` (never past 1);
* ``mode="remove"``: ``w_b <- w_b (1 - f)``;
* then every other bone ``j``: ``w_j <- w_j (1 - w_b') / (1 - w_b)``, so the row sums to 1 again
  and the other bones keep their proportions. Weight removed from a vertex that follows this bone
  alone has nowhere to go: that vertex keeps it (paint another bone there instead).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import dijkstra

from ._validate import as_faces, as_points
from .topology import unique_edges
from .weights import to_dense, validate_weights

__all__ = ["FALLOFFS", "WeightPainter"]

#: The brush's profiles: influence at ``s = distance / radius`` in [0, 1] (0 beyond).
FALLOFFS = {
    "smooth": lambda s: (1.0 - s**2) ** 2,
    "linear": lambda s: 1.0 - s,
    "constant": lambda s: np.ones_like(s),
}


class WeightPainter:
    """Skinning weights being painted: the brush, the undo stack, save and load.

    Parameters
    ----------
    vertices : array_like, shape (n_vertices, 3)
        The bind-pose mesh painted on.
    faces : array_like, shape (n_faces, 3)
        Its triangles (the geodesic brush walks along their edges).
    weights : array_like (n_vertices, n_bones), or tuple (bone_indices, bone_weights)
        The weights to start from (any layout of `tpskin.validate_weights`); painted as dense
        (a ``(bone_indices, bone_weights)`` pair has ``len(bone_names)`` bones, else as many as
        its largest index says).
    bone_names : sequence of str, optional
        Names by which `paint` may name the bones (``Skeleton.names``).
    distance : {"geodesic", "euclidean"}, default "geodesic"
        How the brush measures distances: along the mesh's edges (shortest edge paths, so the brush
        does not leak onto a neighbouring finger through the air) or straight through space.

    Attributes
    ----------
    vertices, faces : ndarray
        Copies of the mesh.
    n_bones : int
    bone_names : list of str or None
    distance : str
    n_undo, n_redo : int
        How many dabs `undo` and `redo` can take back.

    Examples
    --------
    Two bones on a strip of four vertices; paint bone 1 at vertex 0 with a small brush:

    >>> import numpy as np
    >>> v = np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]])
    >>> f = [[0, 1, 2], [1, 3, 2]]
    >>> painter = WeightPainter(v, f, [[1.0, 0.0]] * 4)
    >>> painter.paint(0, 1, radius=0.5, strength=0.5).tolist()   # the vertices it changed
    [0]
    >>> painter.weights[0].tolist()
    [0.5, 0.5]
    >>> painter.undo(), painter.weights[0].tolist()
    (True, [1.0, 0.0])
    """

    def __init__(self, vertices, faces, weights, *, bone_names=None, distance="geodesic"):
        self.vertices = as_points(vertices)
        n = len(self.vertices)
        self.faces = as_faces(faces, n)
        if distance not in ("geodesic", "euclidean"):
            raise ValueError(f"distance must be 'geodesic' or 'euclidean', got {distance!r}")
        self.distance = distance
        w = validate_weights(weights, n_vertices=n)
        if isinstance(w, tuple):
            n_bones = int(w[0].max()) + 1 if bone_names is None else len(bone_names)
            w = to_dense(w, n_bones)
        self._weights = w
        self.n_bones = w.shape[1]
        self.bone_names = None if bone_names is None else [str(b) for b in bone_names]
        if self.bone_names is not None and len(self.bone_names) != self.n_bones:
            raise ValueError(
                f"bone_names must name the {self.n_bones} bones of the weights, got "
                f"{len(self.bone_names)} names"
            )
        edges = unique_edges(self.faces, n)
        lengths = np.linalg.norm(self.vertices[edges[:, 0]] - self.vertices[edges[:, 1]], axis=1)
        self._graph = sp.csr_matrix((lengths, (edges[:, 0], edges[:, 1])), shape=(n, n))
        self._undo: list[tuple[np.ndarray, np.ndarray]] = []  # (rows, their weights before)
        self._redo: list[tuple[np.ndarray, np.ndarray]] = []
        self._joinable = False  # the top undo step is the last paint's: join=True may add to it

    # ------------------------------------------------------------------ reading
    @property
    def weights(self):
        """A copy of the current weights, dense ``(n_vertices, n_bones)``, rows summing to 1."""
        return self._weights.copy()

    @property
    def n_undo(self):
        return len(self._undo)

    @property
    def n_redo(self):
        return len(self._redo)

    def bone_index(self, bone):
        """The index of ``bone``, given as an index or as one of ``bone_names``."""
        if isinstance(bone, str):
            if self.bone_names is None or bone not in self.bone_names:
                known = self.bone_names or "none (bone_names not given)"
                raise ValueError(f"bone {bone!r} is not a bone name; names: {known}")
            return self.bone_names.index(bone)
        if isinstance(bone, bool) or not isinstance(bone, (int, np.integer)):
            raise ValueError(f"bone must be an index or a bone name, got {bone!r}")
        if not 0 <= bone < self.n_bones:
            raise ValueError(
                f"bone = {bone} is not a bone: expected 0 <= bone < n_bones = {self.n_bones}"
            )
        return int(bone)

    def distances(self, center, radius):
        """Distance of every vertex to vertex ``center`` (``inf`` beyond ``radius`` when geodesic)."""
        center = self._vertex(center)
        if self.distance == "euclidean":
            return np.linalg.norm(self.vertices - self.vertices[center], axis=1)
        return dijkstra(self._graph, directed=False, indices=center, limit=float(radius))

    def influence(self, center, *, radius, strength=1.0, falloff="smooth"):
        """The brush's influence ``f`` at every vertex, in [0, strength] (0 beyond ``radius``).

        Parameters
        ----------
        center : int
            The vertex under the brush.
        radius : float
            The brush's size, > 0 (in the mesh's units).
        strength : float, default 1.0
            The influence at the centre, in [0, 1].
        falloff : {"smooth", "linear", "constant"}
            The profile (see `FALLOFFS`).

        Returns
        -------
        ndarray, shape (n_vertices,)
        """
        if not (np.isfinite(radius) and radius > 0):
            raise ValueError(f"radius must be a positive distance, got {radius!r}")
        if not (0.0 <= strength <= 1.0):
            raise ValueError(f"strength must be in [0, 1], got {strength!r}")
        if falloff not in FALLOFFS:
            raise ValueError(f"falloff must be one of {sorted(FALLOFFS)}, got {falloff!r}")
        s = self.distances(center, radius) / radius
        inside = s <= 1.0
        out = np.zeros(len(self.vertices))
        out[inside] = strength * FALLOFFS[falloff](s[inside])
        return out

    # ------------------------------------------------------------------ painting
    def paint(
        self, center, bone, *, radius, strength=0.5, mode="add", falloff="smooth", join=False
    ):
        """One dab of the brush: add or remove ``bone``'s weight around ``center``; one undo step.

        Parameters
        ----------
        center : int or sequence of int
            The vertex under the brush, or several (a stroke: one dab at each, one undo step).
        bone : int or str
            The bone painted (an index, or a name of ``bone_names``).
        radius, strength, falloff
            The brush, as in `influence`.
        mode : {"add", "remove"}
            Add weight towards 1, or take it away towards 0 (see the module notes).
        join : bool, default False
            Add these dabs to the undo step of the previous `paint` (the rest of one mouse stroke,
            painted in several calls): `undo` then takes the whole stroke back at once. After `undo`,
            `redo` or `load` there is nothing to join: a new step begins.

        Returns
        -------
        ndarray of int
            The vertices whose weights changed, in increasing order (empty: nothing to undo).

        Raises
        ------
        ValueError
            For a vertex or bone that does not exist, ``radius <= 0``, ``strength`` outside [0, 1],
            or an unknown ``mode`` or ``falloff``.
        """
        if mode not in ("add", "remove"):
            raise ValueError(f"mode must be 'add' or 'remove', got {mode!r}")
        b = self.bone_index(bone)
        centers = np.atleast_1d(center)
        before = self._weights.copy()
        w = self._weights
        for c in centers:
            f = self.influence(c, radius=radius, strength=strength, falloff=falloff)
            rows = np.flatnonzero(f > 0)
            old = w[rows, b]
            new = old + f[rows] * (1.0 - old) if mode == "add" else old * (1.0 - f[rows])
            others = w[rows].sum(axis=1) - old  # what the other bones hold, 1 - old
            stuck = others <= 1e-12  # nothing else to give the removed weight to
            new = np.where(stuck, np.maximum(new, old), new)
            scale = np.divide(1.0 - new, others, out=np.zeros_like(new), where=~stuck)
            w[rows] *= scale[:, None]
            w[rows, b] = new
            w[rows] /= w[rows].sum(axis=1, keepdims=True)  # exactly 1 again, up to rounding
        changed = np.flatnonzero(np.any(w != before, axis=1))
        if join and self._joinable and self._undo:
            if len(changed):  # the step keeps each row's weights from before the stroke
                rows, values = self._undo[-1]
                new = np.setdiff1d(changed, rows)
                merged = np.concatenate([rows, new])
                order = np.argsort(merged)
                self._undo[-1] = (merged[order], np.concatenate([values, before[new]])[order])
                self._redo.clear()
        elif len(changed):
            self._undo.append((changed, before[changed]))
            self._redo.clear()
            self._joinable = True
        else:  # a stroke that starts by changing nothing: its next dabs make the step
            self._joinable = False
        return changed

    def _vertex(self, v):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)):
            raise ValueError(f"center must be a vertex index, got {v!r}")
        if not 0 <= v < len(self.vertices):
            raise ValueError(
                f"center = {v} is not a vertex: expected 0 <= center < n_vertices = {len(self.vertices)}"
            )
        return int(v)

    # ------------------------------------------------------------------ undo, save, load
    def _swap(self, source, target):
        if not source:
            return False
        self._joinable = False
        rows, values = source.pop()
        target.append((rows, self._weights[rows].copy()))
        self._weights[rows] = values
        return True

    def undo(self):
        """Take back the last dab (or load); False when there is nothing to undo."""
        return self._swap(self._undo, self._redo)

    def redo(self):
        """Do again the last dab taken back; False when there is nothing to redo."""
        return self._swap(self._redo, self._undo)

    def save(self, path):
        """Write the weights to ``path`` (``.npz``: ``weights`` and, if known, ``bone_names``)."""
        path = Path(path)
        extra = {} if self.bone_names is None else {"bone_names": np.array(self.bone_names)}
        with path.open("wb") as file:
            np.savez_compressed(file, weights=self._weights, **extra)
        return path

    def load(self, path):
        """Replace the weights by those saved in ``path`` by `save` (one undo step).

        Raises
        ------
        ValueError
            If the file's weights are not ``(n_vertices, n_bones)`` of this mesh and rig, not valid
            weights, or were saved with other bone names.
        """
        with np.load(Path(path), allow_pickle=False) as data:
            loaded = validate_weights(
                data["weights"],
                n_vertices=len(self.vertices),
                n_bones=self.n_bones,
                name=f"the weights in {Path(path).name}",
            )
            names = data["bone_names"].tolist() if "bone_names" in data else None
        if names is not None and self.bone_names is not None and names != self.bone_names:
            raise ValueError(
                f"{Path(path).name} was painted for the bones {names}, not {self.bone_names}"
            )
        changed = np.flatnonzero(np.any(loaded != self._weights, axis=1))
        self._joinable = False
        if len(changed):
            self._undo.append((changed, self._weights[changed].copy()))
            self._redo.clear()
            self._weights[changed] = loaded[changed]
        return changed

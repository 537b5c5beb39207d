"""Random inputs for the cases the student has not seen (`tpskin.checks.unseen_cases`).

Every function takes the generator ``rng`` the check gives the exercise, so that one seed gives the
same inputs. The inputs are small (a few points, a few bones): a check runs them in a moment.
"""

import numpy as np

from ..rotations import rotation_matrix


def rotations(rng, n):
    """``n`` rotation matrices about random axes by angles in (-pi, pi): shape (n, 3, 3)."""
    return rotation_matrix(rng.normal(size=(n, 3)), rng.uniform(-np.pi, np.pi, size=n))


def rigid_transforms(rng, n, *, spread=1.0):
    """``n`` random rigid 4x4 transforms (a rotation, then a translation of size ~``spread``)."""
    transforms = np.tile(np.eye(4), (n, 1, 1))
    transforms[:, :3, :3] = rotations(rng, n)
    transforms[:, :3, 3] = spread * rng.normal(size=(n, 3))
    return transforms


def unit_quaternions(rng, n):
    """``n`` random unit quaternions ``[w, x, y, z]``, either sign: shape (n, 4)."""
    q = rng.normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def triangles(rng, n_vertices, n_faces):
    """``n_faces`` triangles of three distinct vertices among ``n_vertices``: shape (n_faces, 3)."""
    return np.array(
        [rng.choice(n_vertices, size=3, replace=False) for _ in range(n_faces)], dtype=np.int64
    )


def weights(rng, n_vertices, n_bones):
    """Non-negative weights whose rows sum to 1, one bone clearly the largest in each row."""
    w = rng.uniform(0.0, 1.0, size=(n_vertices, n_bones))
    w[np.arange(n_vertices), rng.integers(n_bones, size=n_vertices)] += 1.0
    return w / w.sum(axis=1, keepdims=True)

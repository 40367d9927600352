"""Procedural shapes: a sphere, a torus, a flat patch with boundary, and the 1D path of Figure 2."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from msk.graph import Graph
from msk.mesh import Mesh


def sphere(subdivisions: int = 4, radius: float = 1.0) -> Mesh:
    """Icosphere: the icosahedron subdivided ``subdivisions`` times, projected to the sphere.

    Has ``10 * 4**subdivisions + 2`` vertices (2,562 for the default).

    Examples
    --------
    >>> import math, msk
    >>> mesh = msk.sphere(2)
    >>> mesh.n_vertices == 10 * 4**2 + 2
    True
    >>> mesh.area < 4 * math.pi                 # inscribed in the unit sphere
    True
    """
    p = (1 + 5**0.5) / 2
    V = np.array([[-1, p, 0], [1, p, 0], [-1, -p, 0], [1, -p, 0], [0, -1, p], [0, 1, p],
                  [0, -1, -p], [0, 1, -p], [p, 0, -1], [p, 0, 1], [-p, 0, -1], [-p, 0, 1]], float)
    F = np.array([[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9], [5, 11, 4],
                  [11, 10, 2], [10, 7, 6], [7, 1, 8], [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8],
                  [3, 8, 9], [4, 9, 5], [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1]])
    for _ in range(subdivisions):
        V, F = _midpoint_subdivide(V, F)
    V = radius * V / np.linalg.norm(V, axis=1, keepdims=True)
    return Mesh(V, F, name=f"sphere{subdivisions}")


def _midpoint_subdivide(V: np.ndarray, F: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Split each triangle into four at its edge midpoints (shared midpoints, no duplicates)."""
    half = np.sort(np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1)
    E, inverse = np.unique(half, axis=0, return_inverse=True)
    mid = len(V) + inverse.reshape(3, -1).T          # (m, 3): midpoint of edges 01, 12, 20
    V = np.vstack([V, 0.5 * (V[E[:, 0]] + V[E[:, 1]])])
    a, b, c = F.T
    ab, bc, ca = mid.T
    F = np.concatenate([np.stack([a, ab, ca], 1), np.stack([ab, b, bc], 1),
                        np.stack([ca, bc, c], 1), np.stack([ab, bc, ca], 1)])
    return V, F


def torus(n_major: int = 64, n_minor: int = 32, R: float = 1.0, r: float = 0.4) -> Mesh:
    """Torus of radii ``R`` > ``r`` on an ``n_major`` x ``n_minor`` grid (closed, genus one).

    Examples
    --------
    >>> import msk
    >>> mesh = msk.torus(16, 8)
    >>> mesh.n_vertices, mesh.n_vertices - len(mesh.edges) + mesh.n_faces   # Euler characteristic 0
    (128, 0)
    """
    u = 2 * np.pi * np.arange(n_major) / n_major
    v = 2 * np.pi * np.arange(n_minor) / n_minor
    U, Vv = np.meshgrid(u, v, indexing="ij")
    X = np.stack([(R + r * np.cos(Vv)) * np.cos(U), (R + r * np.cos(Vv)) * np.sin(U),
                  r * np.sin(Vv)], axis=-1).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(n_major), np.arange(n_minor), indexing="ij")
    i, j = i.ravel(), j.ravel()
    a = i * n_minor + j
    b = ((i + 1) % n_major) * n_minor + j
    c = ((i + 1) % n_major) * n_minor + (j + 1) % n_minor
    d = i * n_minor + (j + 1) % n_minor
    F = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    return Mesh(X, F, name="torus")


def patch(n: int = 41, size: float = 1.0) -> Mesh:
    """Flat ``size`` x ``size`` square in the z = 0 plane, ``n`` x ``n`` vertices, one boundary loop.

    Each grid cell is cut along alternating diagonals so the triangulation has no preferred direction.

    Examples
    --------
    >>> import msk
    >>> mesh = msk.patch(11)
    >>> mesh.n_vertices, mesh.n_faces, round(mesh.area, 12), len(mesh.boundary_loops)
    (121, 200, 1.0, 1)
    """
    x = np.linspace(0, size, n)
    X, Y = np.meshgrid(x, x, indexing="ij")
    V = np.stack([X.ravel(), Y.ravel(), np.zeros(n * n)], axis=1)
    i, j = np.meshgrid(np.arange(n - 1), np.arange(n - 1), indexing="ij")
    i, j = i.ravel(), j.ravel()
    a, b, c, d = i * n + j, (i + 1) * n + j, (i + 1) * n + j + 1, i * n + j + 1
    flip = (i + j) % 2 == 1
    t1 = np.where(flip[:, None], np.stack([a, b, d], 1), np.stack([a, b, c], 1))
    t2 = np.where(flip[:, None], np.stack([b, c, d], 1), np.stack([a, c, d], 1))
    return Mesh(V, np.concatenate([t1, t2]), name="patch")


class Path1D(Graph):
    """A uniform path graph on [-length/2, length/2]: the 1D analogue of a mesh (Figure 2).

    The :class:`msk.Graph` of linear finite elements: edge weights 1/h (h = length / (n - 1)) and
    masses the lengths of the dual cells (h, h/2 at the ends), so ``laplacian`` is the stiffness
    matrix (1/h) tridiag(-1, 2, -1) with Neumann ends and ``area`` the length; ``x`` (n,) are
    the positions.

    Examples
    --------
    >>> import msk
    >>> path = msk.Path1D(5)
    >>> path.x.tolist(), float(path.vertex_areas.sum())       # the dual cells add up to the length
    ([-1.0, -0.5, 0.0, 0.5, 1.0], 2.0)
    """

    def __init__(self, n: int = 2001, length: float = 2.0):
        h = length / (n - 1)
        masses = np.full(n, h)
        masses[[0, -1]] = h / 2
        edges = np.column_stack([np.arange(n - 1), np.arange(1, n)])
        W = sp.coo_matrix((np.full(n - 1, 1 / h), edges.T), shape=(n, n))
        super().__init__(W + W.T, masses, name="path1d")
        self.n, self.length = n, length

    @property
    def x(self) -> np.ndarray:
        return np.linspace(-self.length / 2, self.length / 2, self.n)

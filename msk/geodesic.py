"""Geodesic distances on a triangle mesh, and farthest point sampling.

:func:`pair_distances` measures the geodesic between given pairs of vertices with potpourri3d's
``EdgeFlipGeodesicSolver`` (Sharp and Crane, "You Can Find Geodesic Paths in Triangle Meshes by
Just Flipping Edges", SIGGRAPH Asia 2020): the edge-graph shortest path is straightened by
intrinsic edge flips into a locally shortest geodesic of the polyhedral surface, exact to
round-off (checked: 2e-11 on a flat patch; on an icosphere it differs from the great circle by
the inscribed-polyhedron error, O(h^2): at most 2.8e-3 relative on 642 vertices, 7e-4 on 2,562).
One path per pair costs a Dijkstra search and the flips, about 6 ms on the 13,380-vertex human,
with no factorisation and no time step; the heat method (``MeshHeatMethodDistanceSolver``) is as
fast per source but off by 2 % (median) and up to 12 % on the human, too much for errors measured
in fractions of sqrt(area). The path is locally, not provably globally, shortest; it starts from
the edge-graph shortest path and only shortens, so it is never longer than that path.

:func:`farthest_points` spreads vertices over a mesh by Dijkstra distances along its edges, which
is enough to spread points (it overestimates geodesics by a few percent) and needs only scipy.
"""

from __future__ import annotations

import weakref

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import dijkstra

from msk.errors import KernelError
from msk.mesh import Mesh

_SOLVERS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def pair_distances(mesh: Mesh, a, b) -> np.ndarray:
    """Geodesic distances between vertex pairs ``(a[i], b[i])`` on the surface of ``mesh``.

    Parameters
    ----------
    mesh : Mesh
        A connected manifold triangle mesh.
    a, b : (k,) int array_like
        Vertex indices, ``0 <= a[i], b[i] < n``.

    Returns
    -------
    (k,) float64
        Length of the locally shortest geodesic path from ``a[i]`` to ``b[i]`` (units of the
        positions); 0 where ``a[i] == b[i]``.

    Raises
    ------
    KernelError
        If ``a`` and ``b`` differ in shape or hold an index out of range.
    """
    a, b = (np.asarray(v, dtype=np.int64).ravel() for v in (a, b))
    if a.shape != b.shape:
        raise KernelError(f"a and b must have the same length, got {len(a)} and {len(b)}")
    bad = np.flatnonzero((a < 0) | (a >= mesh.n_vertices) | (b < 0) | (b >= mesh.n_vertices))
    if len(bad):
        raise KernelError(f"pair {bad[0]} ({a[bad[0]]}, {b[bad[0]]}) is out of range; valid "
                          f"vertices are 0..{mesh.n_vertices - 1}")
    solver = _edge_flip_solver(mesh)
    d = np.zeros(len(a))
    for i in np.flatnonzero(a != b):
        path = solver.find_geodesic_path(int(a[i]), int(b[i]))
        d[i] = np.linalg.norm(np.diff(path, axis=0), axis=1).sum()
    return d


def farthest_points(mesh: Mesh, k: int, *, seed=0) -> np.ndarray:
    """``k`` vertices spread over the mesh by farthest point sampling.

    The first vertex is drawn with ``numpy.random.default_rng(seed)``; each next one is the vertex
    farthest (by Dijkstra distance along the edges) from those already chosen.

    Parameters
    ----------
    mesh : Mesh
        A connected mesh.
    k : int
        Number of vertices, ``1 <= k <= n``.
    seed : int
        Seed of the first vertex.

    Returns
    -------
    (k,) int64
        Distinct vertex indices, in the order chosen.

    Examples
    --------
    >>> import msk
    >>> points = msk.farthest_points(msk.patch(11), 4)
    >>> points.shape, len(set(points.tolist())), int(points[1]) in (0, 10, 110, 120)   # then a corner
    ((4,), 4, True)
    """
    n = mesh.n_vertices
    if not 1 <= k <= n:
        raise KernelError(f"k = {k} points is out of range; the valid range is 1..{n}")
    E = mesh.edges
    length = np.linalg.norm(mesh.V[E[:, 0]] - mesh.V[E[:, 1]], axis=1)
    graph = sp.coo_matrix((length, (E[:, 0], E[:, 1])), shape=(n, n)).tocsr()
    chosen = [int(np.random.default_rng(seed).integers(n))]
    nearest = np.full(n, np.inf)
    for _ in range(k - 1):
        nearest = np.minimum(nearest, dijkstra(graph, directed=False, indices=chosen[-1]))
        nearest[chosen] = -1.0          # ties at zero distance (coincident vertices) stay apart
        chosen.append(int(np.argmax(nearest)))
    return np.array(chosen, dtype=np.int64)


def _edge_flip_solver(mesh: Mesh):
    """potpourri3d's EdgeFlipGeodesicSolver of ``mesh``, built once and cached with the mesh."""
    solver = _SOLVERS.get(mesh)
    if solver is None:
        import potpourri3d

        solver = potpourri3d.EdgeFlipGeodesicSolver(np.array(mesh.V), np.array(mesh.F))
        _SOLVERS[mesh] = solver
    return solver

"""Per-vertex functions carried from one mesh to another: through a vertex map where one exists,
else by the closest point of the source surface and barycentric interpolation.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from msk.mesh import Mesh


def closest_points(mesh: Mesh, points, *, k_max: int = 64) -> tuple[np.ndarray, np.ndarray,
                                                                       np.ndarray]:
    """The closest point of the surface ``mesh`` to each of ``points``.

    Candidate faces are the 8 nearest by centroid (cKDTree), projected onto exactly. A face
    outside them has its centroid at least the 8th distance ``c8`` away and every point of it
    within ``r`` of its centroid (``r`` the largest centroid-to-corner distance of the mesh), so
    the answer is exact when ``c8 - r`` exceeds the distance found; the other points are searched
    again among their ``k_max`` nearest faces. Exact, except for points still undecided then
    (far from the surface: beyond about the ``k_max``-th centroid distance minus ``r``), which
    get the best of their ``k_max`` nearest faces.

    Parameters
    ----------
    mesh : Mesh
    points : (p, 3) array_like
    k_max : int
        Candidates in the second search.

    Returns
    -------
    faces : (p,) int64
        Face holding the closest point.
    bary : (p, 3) float64
        Its barycentric coordinates in that face (nonnegative, sum 1).
    distance : (p,) float64
        Distance from the point to the surface (units of the positions).
    """
    points = np.asarray(points, dtype=np.float64)
    corners = mesh.V[mesh.F]                                 # (m, 3, 3)
    centroids = corners.mean(axis=1)
    reach = np.linalg.norm(corners - centroids[:, None], axis=2).max()
    tree = cKDTree(centroids)
    p, m = len(points), mesh.n_faces
    faces = np.zeros(p, np.int64)
    bary = np.zeros((p, 3))
    distance = np.full(p, np.inf)
    chunk = 4096                                             # bounds the (chunk, k, 3, 3) arrays
    for start in range(0, p, chunk):
        pending = np.arange(start, min(start + chunk, p))
        for k in (min(8, m), min(k_max, m)):
            dc, candidates = tree.query(points[pending], k=k)
            dc, candidates = dc.reshape(len(pending), k), candidates.reshape(len(pending), k)
            x = points[pending, None, :]
            b = _closest_on_triangles(x, *np.moveaxis(corners[candidates], 2, 0))
            q = np.einsum("pkc,pkcd->pkd", b, corners[candidates])
            dist = np.linalg.norm(q - x, axis=2)
            best = np.argmin(dist, axis=1)
            rows = np.arange(len(pending))
            faces[pending] = candidates[rows, best]
            bary[pending] = b[rows, best]
            distance[pending] = dist[rows, best]
            pending = pending[(dc[:, -1] - reach < distance[pending]) & (k < m)]
            if not pending.size:
                break
    return faces, bary, distance


def _closest_on_triangles(p, a, b, c) -> np.ndarray:
    """Barycentric coordinates (..., 3) of the point of triangle abc closest to p, all (..., 3).

    Ericson, Real-Time Collision Detection (2005), 5.1.5: tests the Voronoi regions of the
    vertices, then of the edges, else the interior; the first region that holds p wins.
    """
    def dot(u, v):
        return np.einsum("...i,...i->...", u, v)

    ab, ac, ap, bp, cp = b - a, c - a, p - a, p - b, p - c
    d1, d2, d3 = dot(ab, ap), dot(ac, ap), dot(ab, bp)
    d4, d5, d6 = dot(ac, bp), dot(ab, cp), dot(ac, cp)
    va, vb, vc = d3 * d6 - d5 * d4, d5 * d2 - d1 * d6, d1 * d4 - d3 * d2
    with np.errstate(divide="ignore", invalid="ignore"):
        v_ab = d1 / (d1 - d3)
        w_ac = d2 / (d2 - d6)
        w_bc = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        v_in, w_in = vb / (va + vb + vc), vc / (va + vb + vc)
    one, zero = np.ones_like(d1), np.zeros_like(d1)
    regions = [
        ((d1 <= 0) & (d2 <= 0), (one, zero, zero)),
        ((d3 >= 0) & (d4 <= d3), (zero, one, zero)),
        ((vc <= 0) & (d1 >= 0) & (d3 <= 0), (1 - v_ab, v_ab, zero)),
        ((d6 >= 0) & (d5 <= d6), (zero, zero, one)),
        ((vb <= 0) & (d2 >= 0) & (d6 <= 0), (1 - w_ac, zero, w_ac)),
        ((va <= 0) & (d4 - d3 >= 0) & (d5 - d6 >= 0), (zero, 1 - w_bc, w_bc)),
    ]
    result = np.stack([1 - v_in - w_in, v_in, w_in], axis=-1)
    for mask, coords in reversed(regions):      # the first region listed takes precedence
        result = np.where(mask[..., None], np.stack(coords, axis=-1), result)
    return result


def transfer(values, source: Mesh, target: Mesh, *, vertex_map=None) -> np.ndarray:
    """A per-vertex function of ``source`` carried to the vertices of ``target``.

    Through ``vertex_map`` where it names a source vertex, else by the closest point of the
    source surface (:func:`closest_points`) and barycentric interpolation, which reproduces any
    function linear in the positions at target vertices lying on the source surface.

    Parameters
    ----------
    values : (n_source,) or (n_source, c) array_like
    source, target : Mesh
    vertex_map : (n_target,) int array_like, optional
        ``vertex_map[j]`` is the source vertex matching target vertex ``j``, -1 for none: a
        variant's ``vertex_map`` from the original to the variant, ``variant.inverse_map(n)``
        from the variant to the original.

    Returns
    -------
    (n_target,) or (n_target, c) float64
    """
    values = np.asarray(values, dtype=np.float64)
    if len(values) != source.n_vertices:
        raise ValueError(f"values has {len(values)} rows, the source mesh {source.n_vertices} "
                         "vertices")
    out = np.empty((target.n_vertices, *values.shape[1:]))
    todo = np.ones(target.n_vertices, bool)
    if vertex_map is not None:
        vertex_map = np.asarray(vertex_map, dtype=np.int64)
        if vertex_map.shape != (target.n_vertices,):
            raise ValueError(f"vertex_map must have shape ({target.n_vertices},), got "
                             f"{vertex_map.shape}")
        todo = vertex_map < 0
        out[~todo] = values[vertex_map[~todo]]
    if todo.any():
        faces, bary, _ = closest_points(source, target.V[todo])
        out[todo] = np.einsum("pc,pc...->p...", bary, values[source.F[faces]])
    return out


def match_vertex(y: int, source: Mesh, target: Mesh, vertex_map=None) -> int:
    """The vertex of ``target`` matching vertex ``y`` of ``source``.

    The target vertex that ``vertex_map`` (as in :func:`transfer`: target to source) sends to
    ``y`` if there is one, else the target vertex nearest to ``source.V[y]``.
    """
    if vertex_map is not None:
        hits = np.flatnonzero(np.asarray(vertex_map) == y)
        if hits.size:
            return int(hits[0])
    return int(np.argmin(((target.V - source.V[y]) ** 2).sum(axis=1)))

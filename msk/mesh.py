"""The triangle mesh: validation on construction, and the topology the kernels need.

A :class:`Mesh` holds ``V`` (n, 3) float64 vertex positions and ``F`` (m, 3) int64 faces.
It never repairs itself; :meth:`Mesh.repaired` is the explicit path for users who want it.
Operators are computed once and cached: the Laplacian a mesh carries (the cotangent one with mixed
Voronoi areas by default, or the intrinsic Delaunay one with its lumped masses) and its quality.
"""

from __future__ import annotations

from functools import cached_property

import numpy as np
import scipy.sparse as sp

from msk.domain import Domain
from msk.errors import MeshError
from msk.operators import LAPLACIANS, face_areas, laplacian_and_areas, vertex_normals


class Mesh(Domain):
    """A validated triangle mesh (a :class:`msk.domain.Domain`).

    Parameters
    ----------
    V : array_like, (n, 3)
        Vertex positions (converted to float64).
    F : array_like, (m, 3)
        Triangles as vertex indices (converted to int64).
    name : str, optional
        A label used in messages and figures.
    laplacian : {"cotan", "intrinsic-delaunay"}
        The operator behind :attr:`laplacian` and :attr:`vertex_areas`, hence behind every kernel on
        this mesh (see :func:`msk.operators.laplacian_and_areas`); "cotan" is the paper's.

    Raises
    ------
    MeshError
        If the input is not a valid triangle mesh; the message names the problem and the first
        offending vertex or face. Disconnected components and boundaries are valid.
    ValueError
        For an unknown ``laplacian``.

    Examples
    --------
    >>> import msk
    >>> mesh = msk.Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    >>> mesh.area, len(mesh.boundary_loops)
    (0.5, 1)
    """

    def __init__(self, V, F, *, name: str | None = None, laplacian: str = "cotan"):
        if laplacian not in LAPLACIANS:
            raise ValueError(f"unknown laplacian {laplacian!r}; expected one of {', '.join(LAPLACIANS)}")
        self.name = name or "mesh"
        self.laplacian_kind = laplacian
        self.V, self.F = _validated(V, F, self.name)
        self.V.setflags(write=False)
        self.F.setflags(write=False)

    def __repr__(self) -> str:
        kind = "" if self.laplacian_kind == "cotan" else f", laplacian={self.laplacian_kind!r}"
        return (f"Mesh({self.name!r}, vertices={self.n_vertices}, faces={self.n_faces}, "
                f"components={self.n_components}, boundary_loops={len(self.boundary_loops)}{kind})")

    def with_laplacian(self, kind: str) -> Mesh:
        """A copy of this mesh (same vertices, faces and name) carrying the Laplacian ``kind``."""
        return Mesh(self.V, self.F, name=self.name, laplacian=kind)

    # ---- sizes and measures -------------------------------------------------------------
    @property
    def n_vertices(self) -> int:
        return self.V.shape[0]

    @property
    def n_faces(self) -> int:
        return self.F.shape[0]

    @cached_property
    def face_areas(self) -> np.ndarray:
        """(m,) triangle areas."""
        return face_areas(self.V, self.F)

    @property
    def area(self) -> float:
        """Total surface area."""
        return float(self.face_areas.sum())

    @cached_property
    def mean_edge_length(self) -> float:
        E = self.edges
        return float(np.linalg.norm(self.V[E[:, 0]] - self.V[E[:, 1]], axis=1).mean())

    # ---- operators ----------------------------------------------------------------------
    @cached_property
    def _operator(self) -> tuple[sp.csc_matrix, np.ndarray]:
        return laplacian_and_areas(self.V, self.F, self.laplacian_kind)

    @property
    def laplacian(self) -> sp.csc_matrix:
        """(n, n) Laplacian L of :attr:`laplacian_kind` (symmetric PSD, rows sum to zero)."""
        return self._operator[0]

    @property
    def vertex_areas(self) -> np.ndarray:
        """(n,) vertex areas w of :attr:`laplacian_kind` (mixed Voronoi for "cotan", lumped masses
        for "intrinsic-delaunay"); ``w.sum()`` is :attr:`area`."""
        return self._operator[1]

    @cached_property
    def quality(self):
        """:class:`msk.quality.MeshQuality` of this mesh and its Laplacian."""
        from msk.quality import quality

        return quality(self.V, self.F, laplacian=self.laplacian_kind, operator=self._operator)

    @cached_property
    def vertex_normals(self) -> np.ndarray:
        """(n, 3) unit normals, area-weighted average of the incident face normals."""
        return vertex_normals(self.V, self.F)

    # ---- topology -----------------------------------------------------------------------
    @cached_property
    def edges(self) -> np.ndarray:
        """(e, 2) unique undirected edges, each row sorted ascending."""
        return _edge_counts(self.F)[0]

    @cached_property
    def adjacency(self) -> sp.csr_matrix:
        """(n, n) boolean vertex adjacency (one-ring), symmetric, no diagonal."""
        E, n = self.edges, self.n_vertices
        A = sp.coo_matrix((np.ones(len(E), bool), (E[:, 0], E[:, 1])), shape=(n, n))
        return (A + A.T).tocsr()

    @cached_property
    def boundary_loops(self) -> list[np.ndarray]:
        """Boundary loops, each an array of vertex ids in order along the loop."""
        E, counts = _edge_counts(self.F)
        return _chain_loops(E[counts == 1])

    @property
    def is_closed(self) -> bool:
        return not self.boundary_loops

    def submesh(self, faces) -> tuple[Mesh, np.ndarray]:
        """The mesh made of the faces selected by ``faces`` (boolean mask or indices).

        Returns
        -------
        sub : Mesh
            Vertices keep their relative order; positions are shared exactly; the same Laplacian kind.
        vertex_map : (n_sub,) int64
            ``vertex_map[j]`` is the vertex of ``self`` that vertex ``j`` of ``sub`` came from.
        """
        V, F, vertex_map = compact(self.V, self.F[np.asarray(faces)])
        return Mesh(V, F, name=f"{self.name}-part", laplacian=self.laplacian_kind), vertex_map

    def part(self, vertices) -> tuple[Mesh, np.ndarray]:
        """The faces touching ``vertices``: on those vertices its cotangent Laplacian is the whole
        mesh's (:meth:`msk.domain.Domain.part`); see :meth:`submesh` for ``vertex_map``."""
        return self.submesh(np.isin(self.F, vertices).any(axis=1))

    def repaired(self) -> tuple[Mesh, np.ndarray]:
        """A valid copy (same Laplacian kind) built with pymeshlab's cleaning filters, and the map of
        old to new vertex ids; see :func:`msk.repair.repair`."""
        from msk.repair import repair

        mesh, old_to_new = repair(self.V, self.F, name=self.name)
        return mesh.with_laplacian(self.laplacian_kind), old_to_new

    def summary(self) -> dict:
        """Sizes and topology as a plain dict (what ``msk info`` prints)."""
        return {
            "name": self.name,
            "vertices": self.n_vertices,
            "faces": self.n_faces,
            "area": self.area,
            "mean_edge_length": self.mean_edge_length,
            "components": self.n_components,
            "boundary_loops": len(self.boundary_loops),
            "closed": self.is_closed,
        }


def compact(V, F) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Drop the vertices no face uses, keeping the order of the others.

    Returns ``(V_kept, F_renumbered, vertex_map)`` where ``vertex_map[j]`` is the old index of new
    vertex ``j``.
    """
    V, F = np.asarray(V), np.asarray(F, dtype=np.int64)
    vertex_map = np.unique(F)
    new_index = np.full(len(V), -1, np.int64)
    new_index[vertex_map] = np.arange(len(vertex_map))
    return V[vertex_map], new_index[F], vertex_map


# ---- validation -------------------------------------------------------------------------

def _validated(V, F, name: str) -> tuple[np.ndarray, np.ndarray]:
    V = np.array(V, dtype=np.float64)
    F = np.asarray(F)
    if V.ndim != 2 or V.shape[1] != 3:
        raise MeshError(f"{name}: V must have shape (n, 3), got {V.shape}")
    if F.ndim != 2 or F.shape[1] != 3:
        raise MeshError(f"{name}: faces must be triangles, F must have shape (m, 3), got {F.shape}")
    if len(F) == 0:
        raise MeshError(f"{name}: the mesh has no faces")
    if not np.issubdtype(F.dtype, np.integer):
        if not np.all(np.isfinite(F)) or np.any(F != np.round(F)):
            raise MeshError(f"{name}: F must hold integer vertex indices")
    F = np.array(F, dtype=np.int64)
    n = len(V)

    bad = np.flatnonzero(~np.isfinite(V).all(axis=1))
    if len(bad):
        raise MeshError(f"{name}: vertex {bad[0]} has a non-finite coordinate {V[bad[0]].tolist()}")
    bad = np.flatnonzero(((F < 0) | (F >= n)).any(axis=1))
    if len(bad):
        f = bad[0]
        raise MeshError(f"{name}: face {f} refers to vertex {F[f].tolist()} but the valid range is "
                        f"0..{n - 1}")
    bad = np.flatnonzero((F[:, 0] == F[:, 1]) | (F[:, 1] == F[:, 2]) | (F[:, 0] == F[:, 2]))
    if len(bad):
        raise MeshError(f"{name}: face {bad[0]} repeats a vertex: {F[bad[0]].tolist()}")

    A = face_areas(V, F)
    e = np.stack([V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 1]], V[F[:, 0]] - V[F[:, 2]]], 1)
    longest2 = (e**2).sum(axis=2).max(axis=1)
    bad = np.flatnonzero(A <= 1e-12 * longest2)
    if len(bad):
        raise MeshError(f"{name}: face {bad[0]} {F[bad[0]].tolist()} is degenerate (zero area)")

    key = np.sort(F, axis=1)
    _, first, counts = np.unique(key, axis=0, return_index=True, return_counts=True)
    if np.any(counts > 1):
        dup_key = key[first[np.flatnonzero(counts > 1)[0]]]
        faces = np.flatnonzero((key == dup_key).all(axis=1))
        raise MeshError(f"{name}: faces {faces[0]} and {faces[1]} use the same vertices "
                        f"{dup_key.tolist()}")

    E, counts = _edge_counts(F)
    bad = np.flatnonzero(counts > 2)
    if len(bad):
        edge = E[bad[0]]
        faces = np.flatnonzero(np.isin(F, edge).sum(axis=1) == 2)
        raise MeshError(f"{name}: edge {edge.tolist()} is shared by {counts[bad[0]]} faces "
                        f"{faces.tolist()}; msk needs a manifold mesh (at most two faces an edge)")

    used = np.zeros(n, bool)
    used[F.ravel()] = True
    bad = np.flatnonzero(~used)
    if len(bad):
        raise MeshError(f"{name}: vertex {bad[0]} is used by no face "
                        f"({len(bad)} unused vertices in all)")
    return V, F


def _edge_counts(F: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unique undirected edges (e, 2), rows sorted, and the number of faces on each (e,)."""
    half = np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]])
    half.sort(axis=1)
    E, counts = np.unique(half, axis=0, return_counts=True)
    return E, counts


def _chain_loops(boundary_edges: np.ndarray) -> list[np.ndarray]:
    """Order boundary edges into closed loops of vertex ids."""
    if len(boundary_edges) == 0:
        return []
    neighbours: dict[int, list[int]] = {}
    for a, b in boundary_edges.tolist():
        neighbours.setdefault(a, []).append(b)
        neighbours.setdefault(b, []).append(a)
    unvisited = set(neighbours)
    loops = []
    while unvisited:
        start = min(unvisited)
        loop, prev, cur = [start], None, start
        unvisited.discard(start)
        while True:
            nxt = [v for v in neighbours[cur] if v != prev and v in unvisited]
            if not nxt:
                break
            prev, cur = cur, nxt[0]
            loop.append(cur)
            unvisited.discard(cur)
        loops.append(np.array(loop, dtype=np.int64))
    return loops

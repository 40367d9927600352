"""What the kernels read from a domain, and the topology every domain derives from it.

A domain is a :class:`msk.Mesh`, a :class:`msk.PointCloud` or a :class:`msk.Graph`: ``n_vertices``
vertices (points, nodes) with

- ``laplacian`` L, (n, n) sparse, symmetric positive semi-definite, rows summing to zero;
- ``vertex_areas`` w, (n,) positive masses (vertex areas on a mesh), ``area = w.sum()``;
- ``adjacency``, (n, n) boolean, the vertices each vertex's row of L couples to;
- :meth:`Domain.part`, the sub-domain around some vertices whose Laplacian agrees with L on them
  (the partial model the local solver's working set solves on).

The kernels, their certificate, the local solver's rings and parts and the coarse problem read
only these, so every one of them holds on every domain.
"""

from __future__ import annotations

from functools import cached_property

import numpy as np
from scipy.sparse.csgraph import connected_components


class Domain:
    """Base of the kernels' domains: rings and components from ``adjacency``."""

    name: str

    @property
    def n_vertices(self) -> int:
        return self.adjacency.shape[0]

    @property
    def area(self) -> float:
        """Total mass ``sum(w)`` (the surface area on a mesh)."""
        return float(np.sum(self.vertex_areas))

    def ring(self, vertices, k: int = 1) -> np.ndarray:
        """Sorted vertex ids within ``k`` edges of ``vertices`` (the k-ring, including them)."""
        mask = np.zeros(self.n_vertices, bool)
        mask[np.asarray(vertices, dtype=np.int64)] = True
        A = self.adjacency
        for _ in range(k):
            mask = mask | (A @ mask)
        return np.flatnonzero(mask)

    @cached_property
    def component_labels(self) -> np.ndarray:
        """(n,) connected-component id of each vertex."""
        return connected_components(self.adjacency, directed=False)[1]

    @property
    def n_components(self) -> int:
        return int(self.component_labels.max()) + 1

    def part(self, vertices) -> tuple[Domain, np.ndarray]:
        """The sub-domain around ``vertices`` (sorted ids) whose Laplacian rows on ``vertices`` are
        those of the whole; returns it and ``vertex_map`` (its vertex j is vertex_map[j] here)."""
        raise NotImplementedError

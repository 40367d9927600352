"""Weighted graphs with node masses: the kernels beyond surfaces (the paper's future work).

A :class:`Graph` holds a symmetric non-negative weight matrix W (n, n) and positive node masses m
(n,). Its Laplacian is ``L = diag(W 1) - W`` and its masses play the vertex areas' part, so the
kernels solve, on any graph::

    min ||M^-1/2 L f||^2  s.t.  sum_i m_i |f_i| <= t,  f_y = 1   (and sum_i m_i f_i = 0 for B_t)

With degree masses ``m = W 1`` the operator ``M^-1 L`` is the random-walk Laplacian; with uniform
masses (1 per node) ``L`` itself.
"""

from __future__ import annotations

from functools import cached_property

import numpy as np
import scipy.sparse as sp

from msk.domain import Domain
from msk.errors import MeshError

MASSES = ("degree", "uniform")


class Graph(Domain):
    """A weighted undirected graph with node masses (a :class:`msk.domain.Domain`).

    Parameters
    ----------
    weights : (n, n) array_like or sparse matrix
        Symmetric, finite, non-negative edge weights. The diagonal is ignored (a self-loop does not
        change a graph Laplacian).
    masses : "degree", "uniform" or (n,) array_like
        The node masses: the weighted degree ``W 1``, 1 per node, or given (positive, finite).
    name : str, optional
        A label used in messages.

    Raises
    ------
    MeshError
        Naming the first offending entry or node: a shape that is not square, a non-finite or
        negative weight, an asymmetric pair, a node without edges, a mass that is not positive.

    Examples
    --------
    >>> import msk
    >>> g = msk.Graph.from_edges([[0, 1], [1, 2]])            # a path of three nodes
    >>> g.laplacian.toarray().tolist(), g.vertex_areas.tolist()
    ([[1.0, -1.0, 0.0], [-1.0, 2.0, -1.0], [0.0, -1.0, 1.0]], [1.0, 2.0, 1.0])
    """

    def __init__(self, weights, masses="degree", *, name: str | None = None):
        self.name = name or "graph"
        self.weights = _validated_weights(weights, self.name)
        self.mass_kind = masses if isinstance(masses, str) else "given"
        self._masses = _masses(self.weights, masses, self.name)

    def __repr__(self) -> str:
        return (f"{type(self).__name__}({self.name!r}, nodes={self.n_vertices}, edges={self.n_edges}, "
                f"components={self.n_components}, masses={self.mass_kind!r})")

    @classmethod
    def from_edges(cls, edges, weights=None, *, n: int | None = None, masses="degree",
                   name: str | None = None) -> Graph:
        """The graph of the undirected ``edges`` (e, 2) with ``weights`` (e,) (1 if None) on
        ``n`` nodes (``edges.max() + 1`` if None); a repeated edge adds its weights."""
        E = np.asarray(edges)
        if E.ndim != 2 or E.shape[1] != 2 or not np.issubdtype(E.dtype, np.integer):
            raise MeshError(f"{name or 'graph'}: edges must be an (e, 2) integer array, got shape "
                            f"{E.shape} and dtype {E.dtype}")
        n = int(E.max()) + 1 if n is None else int(n)
        bad = np.flatnonzero(((E < 0) | (E >= n)).any(axis=1))
        if len(bad):
            raise MeshError(f"{name or 'graph'}: edge {bad[0]} {E[bad[0]].tolist()} refers to a node "
                            f"outside 0..{n - 1}")
        c = np.ones(len(E)) if weights is None else np.asarray(weights, dtype=np.float64)
        W = sp.coo_matrix((c, (E[:, 0], E[:, 1])), shape=(n, n))
        return cls(W + W.T, masses, name=name)

    @classmethod
    def knn(cls, X, k: int = 10, *, masses="degree", name: str | None = None) -> Graph:
        """The k-nearest-neighbour graph of the rows of ``X`` (n, d), with self-tuning Gaussian
        weights ``exp(-|x_i - x_j|^2 / (s_i s_j))``, ``s_i`` the distance from x_i to its k-th
        neighbour (Zelnik-Manor and Perona 2004); i and j are joined if either is among the
        other's k nearest."""
        from scipy.spatial import cKDTree

        X = np.asarray(X, dtype=np.float64)
        if X.ndim != 2 or not 0 < k < len(X):
            raise MeshError(f"{name or 'graph'}: knn needs an (n, d) array with n > k = {k}, got shape "
                            f"{X.shape}")
        bad = np.flatnonzero(~np.isfinite(X).all(axis=1))
        if len(bad):
            raise MeshError(f"{name or 'graph'}: row {bad[0]} of X is not finite")
        distance, index = cKDTree(X).query(X, k + 1)
        s = np.maximum(distance[:, -1], np.finfo(float).tiny)
        rows = np.repeat(np.arange(len(X)), k)
        cols, d = index[:, 1:].ravel(), distance[:, 1:].ravel()
        W = sp.coo_matrix((np.exp(-d**2 / (s[rows] * s[cols])), (rows, cols)), shape=(len(X),) * 2)
        return cls(W.tocsr().maximum(W.T.tocsr()), masses, name=name)

    # ---- what the kernels read ----------------------------------------------------------
    @property
    def n_edges(self) -> int:
        return self.weights.nnz // 2

    @property
    def vertex_areas(self) -> np.ndarray:
        """(n,) node masses (see ``masses``)."""
        return self._masses

    @cached_property
    def laplacian(self) -> sp.csc_matrix:
        """(n, n) ``diag(W 1) - W`` (symmetric PSD, rows sum to zero)."""
        degree = np.asarray(self.weights.sum(axis=1)).ravel()
        return (sp.diags(degree) - self.weights).tocsc()

    @cached_property
    def adjacency(self) -> sp.csr_matrix:
        """(n, n) boolean, True where the weight is positive."""
        return (self.weights > 0).tocsr()

    def part(self, vertices) -> tuple[Graph, np.ndarray]:
        """The subgraph on ``vertices`` and their neighbours, with the whole graph's masses: its
        Laplacian rows on ``vertices`` are the whole's (:meth:`msk.domain.Domain.part`)."""
        keep = self.ring(vertices, 1)
        return Graph(self.weights[keep][:, keep], self._masses[keep], name=f"{self.name}-part"), keep

    def summary(self) -> dict:
        """Sizes, masses and conditioning as a plain dict (what ``msk info`` prints)."""
        from msk.quality import stiffness

        return {"name": self.name, "nodes": self.n_vertices, "edges": self.n_edges,
                "components": self.n_components, "masses": self.mass_kind, "total_mass": self.area,
                "stiffness": stiffness(self.laplacian, self._masses)}


def _validated_weights(weights, name: str) -> sp.csr_matrix:
    W = sp.csr_matrix(weights, dtype=np.float64)
    if W.shape[0] != W.shape[1] or W.shape[0] < 2:
        raise MeshError(f"{name}: weights must be a square matrix of at least 2 nodes, got shape "
                        f"{W.shape}")
    W.setdiag(0)
    W.eliminate_zeros()
    W.sort_indices()
    coo = W.tocoo()
    bad = np.flatnonzero(~np.isfinite(coo.data) | (coo.data < 0))
    if len(bad):
        i, j = coo.row[bad[0]], coo.col[bad[0]]
        raise MeshError(f"{name}: weight ({i}, {j}) = {float(coo.data[bad[0]])!r}; weights must be "
                        "finite and non-negative")
    D = (W - W.T).tocoo()
    bad = np.flatnonzero(np.abs(D.data) > 1e-12 * np.abs(W).max())
    if len(bad):
        i, j = D.row[bad[0]], D.col[bad[0]]
        raise MeshError(f"{name}: weights are not symmetric: ({i}, {j}) = {W[i, j]!r} but ({j}, {i}) = "
                        f"{W[j, i]!r}")
    W = ((W + W.T) / 2).tocsr()
    lonely = np.flatnonzero(np.diff(W.indptr) == 0)
    if len(lonely):
        raise MeshError(f"{name}: node {lonely[0]} has no edges ({len(lonely)} such nodes in all)")
    W.data.setflags(write=False)
    return W


def _masses(W: sp.csr_matrix, masses, name: str) -> np.ndarray:
    if isinstance(masses, str):
        if masses not in MASSES:
            raise ValueError(f"unknown masses {masses!r}; expected one of {', '.join(MASSES)} or an "
                             "array")
        m = np.asarray(W.sum(axis=1)).ravel() if masses == "degree" else np.ones(W.shape[0])
    else:
        m = np.array(masses, dtype=np.float64)
        if m.shape != (W.shape[0],):
            raise MeshError(f"{name}: {m.size} masses for {W.shape[0]} nodes")
        bad = np.flatnonzero(~np.isfinite(m) | (m <= 0))
        if len(bad):
            raise MeshError(f"{name}: node {bad[0]} has mass {float(m[bad[0]])!r}; masses must be positive")
    m.setflags(write=False)
    return m

"""Discrete operators on a triangle mesh ``(V, F)``: the cotangent Laplacian and Voronoi areas.

The Laplace-Beltrami operator is ``W^-1 L`` with ``W = diag(vertex_areas(V, F))``; integrals of a
vertex function ``f`` are ``vertex_areas(V, F) @ f`` (design: Meyer et al. 2003).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp


def face_areas(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """(m,) areas of the triangles ``F`` of ``V``.

    Examples
    --------
    >>> import msk
    >>> mesh = msk.patch(11)
    >>> areas = msk.face_areas(mesh.V, mesh.F)
    >>> areas.shape, round(float(areas.sum()), 12)
    ((200,), 1.0)
    """
    V = np.asarray(V, dtype=np.float64)
    F = np.asarray(F, dtype=np.int64)
    return 0.5 * np.linalg.norm(np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]), axis=1)


def vertex_normals(V, F) -> np.ndarray:
    """(n, 3) unit vertex normals, the area-weighted average of the incident face normals."""
    V = np.asarray(V, dtype=np.float64)
    F = np.asarray(F, dtype=np.int64)
    fn = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    N = np.zeros_like(V)
    for c in range(3):
        np.add.at(N, F[:, c], fn)
    return N / np.maximum(np.linalg.norm(N, axis=1, keepdims=True), 1e-300)


def _corner_cotangents(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """(m, 3) cotangent of the angle at each corner of each triangle."""
    cot = np.empty(F.shape, dtype=np.float64)
    for c in range(3):
        a = V[F[:, (c + 1) % 3]] - V[F[:, c]]
        b = V[F[:, (c + 2) % 3]] - V[F[:, c]]
        cot[:, c] = (a * b).sum(axis=1) / np.linalg.norm(np.cross(a, b), axis=1)
    return cot


def cotan_laplacian(V, F) -> sp.csc_matrix:
    """The conformal cotangent Laplacian.

    Parameters
    ----------
    V : (n, 3) float array
    F : (m, 3) int array

    Returns
    -------
    L : (n, n) scipy.sparse.csc_matrix
        ``L[i, j] = -(cot a_ij + cot b_ij) / 2`` for an edge ij (one term on a boundary edge), the
        diagonal makes rows sum to zero. Symmetric positive semidefinite (libigl's ``-cotmatrix``).
        Units: none (scale invariant).

    Examples
    --------
    >>> import msk
    >>> mesh = msk.patch(11)
    >>> L = msk.cotan_laplacian(mesh.V, mesh.F)
    >>> L.shape, (L - L.T).nnz, bool(abs(L.sum(axis=1)).max() < 1e-12)
    ((121, 121), 0, True)
    >>> bool(abs(L @ mesh.V[:, 0])[60] < 1e-12)   # a linear function is harmonic inside a flat mesh
    True
    """
    V = np.asarray(V, dtype=np.float64)
    F = np.asarray(F, dtype=np.int64)
    n = len(V)
    cot = _corner_cotangents(V, F)
    # the corner c faces the edge between corners c+1 and c+2
    i = np.concatenate([F[:, 1], F[:, 2], F[:, 0]])
    j = np.concatenate([F[:, 2], F[:, 0], F[:, 1]])
    w = -0.5 * np.concatenate([cot[:, 0], cot[:, 1], cot[:, 2]])
    off = sp.coo_matrix((w, (i, j)), shape=(n, n))
    off = off + off.T
    diag = -np.asarray(off.sum(axis=1)).ravel()
    return (off + sp.diags(diag)).tocsc()


def vertex_areas(V, F) -> np.ndarray:
    """Mixed Voronoi vertex areas of Meyer et al. 2003 (libigl's ``massmatrix(..., VORONOI)``).

    A non-obtuse triangle gives each corner its Voronoi region ``(|e_b|^2 cot b + |e_c|^2 cot c)/8``;
    an obtuse triangle gives half its area to the obtuse corner and a quarter to each other corner.

    Returns
    -------
    w : (n,) float64
        Area per vertex (units of ``V`` squared); ``w.sum()`` is the surface area.

    Examples
    --------
    >>> import msk
    >>> mesh = msk.patch(11)                    # grid step 0.1
    >>> w = msk.vertex_areas(mesh.V, mesh.F)
    >>> round(float(w.sum()), 12), round(float(w[60]), 12)   # an inner vertex owns one cell
    (1.0, 0.01)
    """
    V = np.asarray(V, dtype=np.float64)
    F = np.asarray(F, dtype=np.int64)
    cot = _corner_cotangents(V, F)
    sq = np.stack([((V[F[:, (c + 1) % 3]] - V[F[:, (c + 2) % 3]]) ** 2).sum(axis=1)
                   for c in range(3)], axis=1)       # squared length of the edge opposite corner c
    A = face_areas(V, F)
    share = np.empty(F.shape, dtype=np.float64)
    for c in range(3):
        c1, c2 = (c + 1) % 3, (c + 2) % 3
        share[:, c] = (sq[:, c1] * cot[:, c1] + sq[:, c2] * cot[:, c2]) / 8.0
    obtuse = cot < 0                                  # cot < 0 exactly when the angle > 90 degrees
    any_obtuse = obtuse.any(axis=1)
    share[any_obtuse] = np.where(obtuse[any_obtuse], 0.5, 0.25) * A[any_obtuse, None]
    w = np.zeros(len(V))
    np.add.at(w, F.ravel(), share.ravel())
    return w


LAPLACIANS = ("cotan", "intrinsic-delaunay")
"""The Laplacians a :class:`msk.Mesh` can carry: the paper's cotangent one (the default) and the
intrinsic Delaunay one of Sharp and Crane 2020."""

MOLLIFY_FACTOR = 1e-5
"""robust-laplacian's default mollification: edges lengthened by at most this times the mean edge."""


def intrinsic_delaunay_laplacian(V, F) -> tuple[sp.csc_matrix, np.ndarray]:
    """The intrinsic Delaunay Laplacian and its lumped masses (robust-laplacian, Sharp and Crane 2020).

    The edge lengths are mollified (``MOLLIFY_FACTOR``), the intrinsic triangulation is flipped to
    Delaunay, and the cotangent Laplacian of that triangulation is returned: every edge weight is
    non-negative. On a mesh that is already Delaunay nothing flips and ``L`` is
    :func:`cotan_laplacian`.

    Returns
    -------
    L : (n, n) scipy.sparse.csc_matrix
        Symmetric positive semidefinite, rows sum to zero (the sign of :func:`cotan_laplacian`).
    w : (n,) float64
        Barycentric lumped masses of the intrinsic mesh (units of ``V`` squared), rescaled by
        ``area / sum`` so that ``w.sum()`` is the surface area of ``(V, F)`` (mollification adds
        about 1e-5 relative area on meshes with needles, nothing otherwise).

    Examples
    --------
    >>> import msk
    >>> mesh = msk.patch(11)                    # a Delaunay mesh: the same L as the cotan one
    >>> L, w = msk.intrinsic_delaunay_laplacian(mesh.V, mesh.F)
    >>> bool(abs(L - mesh.laplacian).max() < 1e-12), round(float(w.sum()), 12)
    (True, 1.0)
    """
    import robust_laplacian

    V = np.array(V, dtype=np.float64)
    F = np.array(F, dtype=np.int64)
    L, M = robust_laplacian.mesh_laplacian(V, F, mollify_factor=MOLLIFY_FACTOR)
    w = M.diagonal()
    return sp.csc_matrix(L), w * (face_areas(V, F).sum() / w.sum())


def laplacian_and_areas(V, F, kind: str = "cotan") -> tuple[sp.csc_matrix, np.ndarray]:
    """``(L, w)`` of the Laplacian ``kind`` (one of :data:`LAPLACIANS`).

    ``"cotan"``: :func:`cotan_laplacian` and the mixed Voronoi :func:`vertex_areas`;
    ``"intrinsic-delaunay"``: :func:`intrinsic_delaunay_laplacian`.
    """
    if kind == "cotan":
        return cotan_laplacian(V, F), vertex_areas(V, F)
    if kind == "intrinsic-delaunay":
        return intrinsic_delaunay_laplacian(V, F)
    raise ValueError(f"unknown laplacian {kind!r}; expected one of {', '.join(LAPLACIANS)}")

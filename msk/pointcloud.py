"""Point clouds: the kernels on scanned points, with no mesh.

A :class:`PointCloud` carries the point-cloud Laplacian and lumped masses of robust-laplacian
(Sharp and Crane, "A Laplacian for Nonmanifold Triangle Meshes", SGP 2020: the intrinsic Delaunay
Laplacian of a tufted cover of local triangulations of each point's ``n_neighbors`` nearest
points). Its masses approximate the surface area around each point (they sum to about the
sampled surface's area), so scales and ``t_max`` mean what they mean on a mesh of the surface.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from msk.errors import MeshError
from msk.graph import Graph

POINT_FORMATS = (".ply", ".xyz", ".npy")
# robust-laplacian's intrinsic Delaunay flips leave an edge whose cotangent weight is above
# -1e-6 (geometry-central's flipToDelaunay, delaunayEPS): such a weight is Delaunay to that
# tolerance and is taken as zero (cotangent weights have no units; a 32K-point cloud of the human
# has one of -1.6e-7)
DELAUNAY_EPS = 1e-6


class PointCloud(Graph):
    """Points in 3D with robust-laplacian's point-cloud Laplacian (a :class:`msk.Graph`).

    Parameters
    ----------
    V : (n, 3) array_like
        Point positions (converted to float64).
    n_neighbors : int
        Points in each local triangulation (robust-laplacian's ``n_neighbors``; its default 30).
    mollify : float
        robust-laplacian's ``mollify_factor``, relative to the mean edge length (default 1e-5).
    name : str, optional

    Raises
    ------
    MeshError
        Naming the first non-finite or repeated point, or too few points for ``n_neighbors``.

    Examples
    --------
    >>> import msk
    >>> cloud = msk.PointCloud(msk.sphere(3).V)               # 642 points on the unit sphere
    >>> cloud.n_vertices, round(cloud.area / (4 * 3.14159265), 2)   # masses add up to the area
    (642, 1.0)
    """

    def __init__(self, V, *, n_neighbors: int = 30, mollify: float = 1e-5, name: str | None = None):
        import robust_laplacian

        name = name or "points"
        V = _validated_points(V, n_neighbors, name)
        L, M = robust_laplacian.point_cloud_laplacian(V, mollify_factor=mollify, n_neighbors=n_neighbors)
        super().__init__(delaunay_weights(L), M.diagonal(), name=name)
        self.mass_kind = "robust-laplacian"
        self.V = V
        self.V.setflags(write=False)
        self.n_neighbors = n_neighbors

    @classmethod
    def from_mesh(cls, mesh, **options) -> PointCloud:
        """The vertices of ``mesh`` as a point cloud (its faces forgotten)."""
        return cls(mesh.V, name=f"{mesh.name}-points", **options)

    def summary(self) -> dict:
        """Sizes, masses and conditioning as a plain dict (what ``msk info`` prints)."""
        return {"points": self.n_vertices, "n_neighbors": self.n_neighbors} | super().summary()


def delaunay_weights(L: sp.spmatrix) -> sp.csr_matrix:
    """(n, n) edge weights ``-L_ij`` of an intrinsic Delaunay Laplacian, those in
    ``[-DELAUNAY_EPS, 0)`` set to zero (:data:`DELAUNAY_EPS`); a weight below that stays, and
    :class:`msk.Graph` names it."""
    L = sp.csr_matrix(L, dtype=np.float64)
    W = -(L - sp.diags(L.diagonal())).tocsr()
    W.data[(W.data < 0) & (W.data >= -DELAUNAY_EPS)] = 0.0
    W.eliminate_zeros()
    return W


def read_points(path) -> np.ndarray:
    """(n, 3) float64 points of a ``.ply`` (its vertices; faces, if any, ignored), ``.xyz`` (text,
    the first three columns of each line) or ``.npy`` ((n, 3) array) file, in file order."""
    from pathlib import Path

    path = Path(path)
    if not path.is_file():
        raise MeshError(f"{path}: no such file")
    suffix = path.suffix.lower()
    if suffix not in POINT_FORMATS:
        raise MeshError(f"{path}: unsupported point format {suffix!r}; msk reads points from "
                        f"{', '.join(POINT_FORMATS)}")
    try:
        if suffix == ".npy":
            V = np.load(path, allow_pickle=False)
        elif suffix == ".xyz":
            V = np.loadtxt(path, ndmin=2, usecols=(0, 1, 2))
        else:
            import meshio

            V = meshio.read(path).points
    except Exception as exc:  # a parser's own error, reported with the file name
        raise MeshError(f"{path}: cannot be read as points ({exc})") from exc
    V = np.asarray(V, dtype=np.float64)
    if V.ndim != 2 or V.shape[1] != 3:
        raise MeshError(f"{path}: points must have shape (n, 3), got {V.shape}")
    return V


def sample_surface(mesh, n: int, *, seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``n`` points drawn uniformly by area on the surface of ``mesh`` (seeded, deterministic).

    Returns
    -------
    points : (n, 3) float64
    faces : (n,) int64, the face each point lies in
    bary : (n, 3) float64, its barycentric coordinates there (a mesh function f is
        ``(bary * f[mesh.F[faces]]).sum(1)`` at the points)
    """
    rng = np.random.default_rng(seed)
    A = mesh.face_areas
    faces = rng.choice(len(A), size=n, p=A / A.sum())
    r1, r2 = rng.random(n), rng.random(n)
    s = np.sqrt(r1)
    bary = np.column_stack([1 - s, s * (1 - r2), s * r2])
    points = np.einsum("pc,pcd->pd", bary, mesh.V[mesh.F[faces]])
    return points, faces.astype(np.int64), bary


def _validated_points(V, n_neighbors: int, name: str) -> np.ndarray:
    V = np.array(V, dtype=np.float64)
    if V.ndim != 2 or V.shape[1] != 3:
        raise MeshError(f"{name}: points must have shape (n, 3), got {V.shape}")
    if not 2 < n_neighbors < len(V):
        raise MeshError(f"{name}: {len(V)} points are too few for n_neighbors = {n_neighbors} (need "
                        "more points than neighbours, and n_neighbors >= 3)")
    bad = np.flatnonzero(~np.isfinite(V).all(axis=1))
    if len(bad):
        raise MeshError(f"{name}: point {bad[0]} has a non-finite coordinate {V[bad[0]].tolist()}")
    _, first, inverse = np.unique(V, axis=0, return_index=True, return_inverse=True)
    repeated = np.flatnonzero(first[inverse.ravel()] != np.arange(len(V)))
    if len(repeated):
        i = repeated[0]
        raise MeshError(f"{name}: point {i} repeats point {first[inverse.ravel()[i]]} "
                        f"{V[i].tolist()} ({len(repeated)} repeated points in all)")
    return V

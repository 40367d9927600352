"""Mesh quality: how badly shaped triangles condition the Laplacian, and what to do about it.

The number that matters for the kernels is the stiffness ``max_i (W^-1 L)_ii * Area``: the largest
diagonal entry of the Laplace-Beltrami operator on the mesh scaled to unit area, which bounds its
largest eigenvalue within a factor 2. It is dimensionless and invariant under scaling of the mesh.
A uniform ``n x n`` grid of the unit square has stiffness ``4 (n - 1)**2``, about 4 per vertex:
on well-shaped meshes it grows with the vertex count, which the limit leaves room for (a 53K
remeshed bunny: 3.8e5). Measured: the clean data sets 6.4e3 (patch) to 4.3e7 (human, whose thin
triangles dominate), their decimations 5e4 to 2.2e7, the human subdivided to 53K 2.7e8, a vertex
moved to within 1e-9 of a neighbour 2e11 to 2e12, scans and CAD exports 1e8 to 5e9.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

STIFFNESS_LIMIT = 1e8
"""Above this stiffness kernels are ill-conditioned: twice the largest of the clean data sets
(human, 4.3e7) and of their decimations; the smallest of the needle meshes measured is 2e11."""
SMALL_ANGLE = 10.0
"""Degrees: a face with a smaller angle is a needle or a cap."""
CAP_ANGLE = 160.0
"""Degrees: a face with a small angle and an angle above this is a cap."""
TINY_AREA = 1e-3
"""A vertex area below this times the mean vertex area is tiny."""


@dataclass(frozen=True)
class MeshQuality:
    """Shape measures of a triangle mesh and its Laplacian (see :func:`quality`).

    Attributes
    ----------
    laplacian : str
        The Laplacian kind measured ("cotan" or "intrinsic-delaunay").
    stiffness : float
        ``max_i L_ii / w_i * Area`` (dimensionless, scale invariant).
    smallest_angle : float
        Smallest corner angle of any face, degrees.
    needles : int
        Faces with an angle below 10 degrees and none above 160: one short edge, opposite the
        small angle.
    caps : int
        Faces with an angle below 10 degrees and one above 160 (hence two small angles): a vertex
        close to the opposite edge.
    tiny_areas : int
        Vertices whose area ``w_i`` is below 1e-3 times the mean vertex area.
    smallest_area_ratio : float
        ``min(w) / mean(w)``.
    """

    laplacian: str
    stiffness: float
    smallest_angle: float
    needles: int
    caps: int
    tiny_areas: int
    smallest_area_ratio: float

    @property
    def ill_conditioned(self) -> bool:
        """Whether the stiffness exceeds :data:`STIFFNESS_LIMIT`."""
        return self.stiffness > STIFFNESS_LIMIT

    @property
    def advice(self) -> str:
        """One sentence: the verdict, and what to do when the mesh is ill-conditioned."""
        if not self.ill_conditioned:
            return f"well-conditioned: stiffness {self.stiffness:.3g} <= {STIFFNESS_LIMIT:.0e}"
        fixes = ([] if self.laplacian == "intrinsic-delaunay"
                 else ['use laplacian="intrinsic-delaunay" (msk --laplacian intrinsic-delaunay)'])
        fixes += ["remesh it (msk.variants.remeshed)", "or repair it (Mesh.repaired)"]
        return (f"ill-conditioned: stiffness {self.stiffness:.3g} > {STIFFNESS_LIMIT:.0e} "
                f"({self.needles} needles, {self.caps} caps, {self.tiny_areas} tiny vertex areas); "
                f"kernels on it may fail to certify or be inaccurate: {', '.join(fixes)}")

    def as_dict(self) -> dict:
        """The measures, the verdict and the advice as a plain dict (what ``msk info`` prints)."""
        return {"laplacian": self.laplacian, "stiffness": self.stiffness,
                "smallest_angle": self.smallest_angle, "needles": self.needles, "caps": self.caps,
                "tiny_areas": self.tiny_areas, "smallest_area_ratio": self.smallest_area_ratio,
                "ill_conditioned": self.ill_conditioned, "advice": self.advice}


def stiffness(L, w) -> float:
    """``max_i (W^-1 L)_ii * sum(w)`` (dimensionless, scale-invariant): the largest diagonal entry
    of the Laplace-Beltrami operator of the mesh scaled to unit area. ``L`` (n, n) sparse, ``w``
    (n,) vertex areas."""
    w = np.asarray(w, dtype=np.float64)
    return float((L.diagonal() / w).max() * w.sum())


def corner_angles(V, F) -> np.ndarray:
    """(m, 3) angle at each corner of each triangle, degrees (``atan2`` of sine and cosine)."""
    V = np.asarray(V, dtype=np.float64)
    F = np.asarray(F, dtype=np.int64)
    angles = np.empty(F.shape)
    for c in range(3):
        a = V[F[:, (c + 1) % 3]] - V[F[:, c]]
        b = V[F[:, (c + 2) % 3]] - V[F[:, c]]
        angles[:, c] = np.degrees(np.arctan2(np.linalg.norm(np.cross(a, b), axis=1),
                                             (a * b).sum(axis=1)))
    return angles


def quality(V, F, *, laplacian: str = "cotan", operator=None) -> MeshQuality:
    """The quality of the mesh ``(V, F)`` with the Laplacian ``laplacian``.

    Parameters
    ----------
    V : (n, 3) float array
    F : (m, 3) int array
    laplacian : {"cotan", "intrinsic-delaunay"}
        Which ``(L, w)`` the stiffness and the vertex areas are of; the angles are of ``(V, F)``.
    operator : (L, w), optional
        That Laplacian and its vertex areas if already built (:attr:`msk.Mesh.quality` passes
        its own).

    Returns
    -------
    MeshQuality

    Examples
    --------
    >>> import msk
    >>> q = msk.patch(11).quality              # a uniform grid of step 1/10: angles 45, 45, 90
    >>> round(q.smallest_angle, 9), q.needles, q.caps, q.tiny_areas
    (45.0, 0, 0, 0)
    >>> round(q.stiffness, 9), q.ill_conditioned   # 4 (n - 1)**2 for an n x n grid
    (400.0, False)
    """
    from msk.operators import laplacian_and_areas

    L, w = laplacian_and_areas(V, F, laplacian) if operator is None else operator
    angles = corner_angles(V, F)
    small = angles.min(axis=1) < SMALL_ANGLE
    cap = small & (angles.max(axis=1) > CAP_ANGLE)
    mean = w.mean()
    return MeshQuality(
        laplacian=laplacian,
        stiffness=stiffness(L, w),
        smallest_angle=float(angles.min()),
        needles=int((small & ~cap).sum()),
        caps=int(cap.sum()),
        tiny_areas=int((w < TINY_AREA * mean).sum()),
        smallest_area_ratio=float(w.min() / mean),
    )

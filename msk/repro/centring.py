"""How a kernel sits around its centre y (the comparison with the heat kernel, Figure 6, C12).

- :func:`support_area`: the area where a kernel is nonzero, or above a fraction of its maximum
  (the heat kernel is nowhere zero);
- :func:`matched_kernel`: P_t or B_t whose support has a given area, by a search on log(scale);
- :func:`isoline_distances`: geodesic distances from y along an isoline;
- :func:`centring`: drift of the maximum and of the half-maximum centroid from y, and the spread
  of the distance from y along isolines (0 for isolines that are geodesic circles about y).

Geodesics are exact (:func:`msk.geodesic.pair_distances`).
"""

from __future__ import annotations

import numpy as np

from msk.certificate import SUPPORT_TOL
from msk.checks import check_vertex
from msk.errors import KernelError
from msk.geodesic import pair_distances
from msk.kernel import Kernel, kernel, tmax, tmin


def support_area(mesh, values, threshold: float | None = None) -> float:
    """Area (units of the mesh) where ``values`` (n,) is nonzero (``|values|`` above the solvers'
    support tolerance), or, with ``threshold`` in (0, 1), where ``values >= threshold * max``."""
    v = _checked(mesh, values)
    if threshold is None:
        return float(mesh.vertex_areas[np.abs(v) > SUPPORT_TOL].sum())
    if not 0 < threshold < 1:
        raise KernelError(f"threshold must be in (0, 1) (a fraction of the maximum), got {threshold}")
    return float(mesh.vertex_areas[v >= threshold * v.max()].sum())


def matched_kernel(mesh, y: int, kind: str, area: float, *, tol: float = 0.03,
                   steps: int = 30) -> tuple[Kernel, float]:
    """The kernel of ``kind`` at ``y`` whose support area is ``area`` (relative ``tol``).

    The support area grows with t (C2), about like a power of it: each step interpolates
    log(area) linearly in log(scale) between the two ends of a bracket, starting from the
    smallest feasible scale (support about the area of y) and scale 1 (the whole mesh), the guess
    kept inside the middle 60 % of the bracket so that it shrinks at every step. Stops within
    ``tol`` or after ``steps`` solves and returns the closest kernel found, with its support area.
    """
    y = check_vertex(y, mesh.n_vertices)
    if not 0 < area <= mesh.area * (1 + 1e-9):
        raise KernelError(f"area must be in (0, mesh area = {mesh.area:.6g}], got {area}")
    t_max = tmax(mesh, y, kind)
    lo = (np.log(tmin(mesh, y, kind) / t_max * (1 + 1e-9)), np.log(mesh.vertex_areas[y]))
    hi = (0.0, np.log(mesh.area))
    best = None
    for _ in range(steps):
        guess = lo[0] + (np.log(area) - lo[1]) * (hi[0] - lo[0]) / (hi[1] - lo[1])
        guess = float(np.clip(guess, lo[0] + 0.2 * (hi[0] - lo[0]), hi[0] - 0.2 * (hi[0] - lo[0])))
        k = kernel(mesh, y, kind, scale=float(np.exp(guess)), t_max=t_max)
        found = support_area(mesh, k.values)
        if best is None or abs(found - area) < abs(best[1] - area):
            best = (k, found)
        if abs(found / area - 1) <= tol:
            break
        if found < area:
            lo = (guess, np.log(found))
        else:
            hi = (guess, np.log(found))
    return best


def isoline_distances(mesh, values, y: int, level: float, points: int = 100) -> np.ndarray:
    """Geodesic distances from ``y`` to the isoline ``values = level``.

    The isoline crosses an edge where its two values are on either side of ``level``; at most
    ``points`` such edges are used (evenly spaced in the edge list), and the distance at the
    crossing is interpolated linearly between the exact distances of the edge's ends.

    Returns
    -------
    (k,) float64, k <= points (empty when the isoline is empty); units of the mesh
    """
    v = _checked(mesh, values)
    y = check_vertex(y, mesh.n_vertices)
    if points < 1:
        raise KernelError(f"points must be >= 1, got {points}")
    E = mesh.edges
    a, b = v[E[:, 0]] - level, v[E[:, 1]] - level
    crossing = np.flatnonzero(a * b < 0)
    if len(crossing) == 0:
        return np.empty(0)
    crossing = crossing[np.unique(np.linspace(0, len(crossing) - 1, points).round().astype(int))]
    ends = np.unique(E[crossing])
    distance = np.zeros(mesh.n_vertices)
    distance[ends] = pair_distances(mesh, np.full(len(ends), y), ends)
    lam = a[crossing] / (a[crossing] - b[crossing])
    return (1 - lam) * distance[E[crossing, 0]] + lam * distance[E[crossing, 1]]


def centring(mesh, values, y: int, area: float, levels=(0.25, 0.5, 0.75),
             points: int = 100) -> list[dict]:
    """How centred on ``y`` a kernel is; lengths relative to ``r = sqrt(area / pi)``.

    Parameters
    ----------
    values : (n,) kernel values (positive near y)
    area : the support area the lengths are relative to (a disc of radius r has it)
    levels : isolines at ``level * max(values)``, each in (0, 1)

    Returns
    -------
    list of dict, one per level: ``max_drift`` (geodesic distance from y to the largest value,
    / r), ``centroid_drift`` (distance from y to the centroid of the region where the kernel is
    at least half its maximum, weights w K, / r), ``circularity`` (std / mean of the geodesic
    distance from y along the isoline; NaN for an empty isoline), ``isoline_radius`` (its mean,
    / r), ``isoline_points``.
    """
    v = _checked(mesh, values)
    y = check_vertex(y, mesh.n_vertices)
    if not area > 0:
        raise KernelError(f"area must be > 0, got {area}")
    r = float(np.sqrt(area / np.pi))
    top = v.max()
    half = v >= 0.5 * top
    weight = mesh.vertex_areas[half] * v[half]
    centroid = weight @ mesh.V[half] / weight.sum()
    base = {"max_drift": float(pair_distances(mesh, [y], [int(np.argmax(v))])[0] / r),
            "centroid_drift": float(np.linalg.norm(centroid - mesh.V[y]) / r), "support_radius": r}
    rows = []
    for level in levels:
        if not 0 < level < 1:
            raise KernelError(f"levels must be in (0, 1) (fractions of the maximum), got {level}")
        d = isoline_distances(mesh, v, y, level * top, points)
        rows.append(base | {"level": level, "isoline_points": len(d),
                            "circularity": float(d.std() / d.mean()) if len(d) else np.nan,
                            "isoline_radius": float(d.mean() / r) if len(d) else np.nan})
    return rows


def _checked(mesh, values) -> np.ndarray:
    v = np.asarray(values, dtype=np.float64)
    if v.shape != (mesh.n_vertices,) or not np.all(np.isfinite(v)):
        raise KernelError(f"values must be finite with shape ({mesh.n_vertices},), got shape {v.shape}")
    return v

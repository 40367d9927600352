"""Scattered-data interpolation on a mesh with kernel columns (Rustamov 2011, Section 7).

Given values ``g_i`` at anchor vertices ``y_1..y_m``, the interpolant is::

    g(x) = sum_j c_j K(x, y_j),   M c = g,   M_ij = K(y_i, y_j)

where ``K(., y_j)`` is the kernel column centred at ``y_j``, so ``M_ij`` is column j read at vertex
``y_i`` (``M = C[anchors]`` for the (n, m) matrix ``C`` of the columns). P_t and B_t are not
symmetric in general (``K(y_i, y_j) != K(y_j, y_i)``), so M is not either; the heat and global
biharmonic kernels are.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from msk.checks import check_vertices
from msk.errors import KernelError
from msk.kernel import kernel as one_kernel
from msk.kernel import kernels
from msk.spectral import global_biharmonic_kernel, heat_kernel

KERNELS = ("prebiharmonic", "biharmonic", "heat", "global-biharmonic")
SINGULAR_CONDITION = 1e12   # cond(M) above this: the anchors' values cannot be trusted


@dataclass(frozen=True)
class Interpolation:
    """An interpolant and how well it reproduces its anchors.

    Attributes
    ----------
    values : (n,) float64
        ``g(x)`` at every vertex.
    coefficients : (m,) float64
        ``c``, one per anchor (units of the values over those of the kernel).
    condition : float
        2-norm condition number of M.
    residual : float
        ``max_i |g(y_i) - g_i|``.
    kernel : str
        One of :data:`KERNELS`.
    t : float or None
        Budget (area units) for P_t; time on the unit-area mesh for the heat kernel; the budget
        of the first anchor for B_t (each anchor has its own ``t_max``); None for the global
        biharmonic kernel.
    """

    values: np.ndarray
    coefficients: np.ndarray
    condition: float
    residual: float
    kernel: str
    t: float | None


def interpolate(mesh, anchors, values, *, kernel: str = "prebiharmonic", scale=None, t=None,
                n_jobs: int = 2, return_details: bool = False):
    """The kernel interpolant of ``values`` given at the vertices ``anchors``.

    Parameters
    ----------
    mesh : Mesh
    anchors : (m,) int array_like
        Distinct vertex indices.
    values : (m,) float array_like
        The function at the anchors.
    kernel : {"prebiharmonic", "biharmonic", "heat", "global-biharmonic"}
        The columns ``K(., y_j)``: P_t, B_t, the heat kernel ``H_t`` of the unit-area mesh, or
        the global biharmonic kernel G (which has no scale).
    scale, t : float, optional
        At most one. P_t: ``scale = t / Area``, default ``1 / m`` (the paper's ``t = t_max / m``).
        B_t: ``scale = t / t_max(y_j)`` per anchor, default ``1 / m``; or one budget ``t`` (area
        units) for all anchors. Heat (by the spectral sum, eigenpairs shared by the anchors, terms
        below 1e-6 dropped): ``t`` only, a time on the unit-area mesh, default
        ``1 / (4 m)``: the disk holding 86 % of the heat, of radius ``2 sqrt(2 t)``, then has area
        ``8 pi t = 6.3 / m``, about the support of P_t at ``t = Area / m`` (5.4 Area / m).
        Global biharmonic: neither.
    n_jobs : int
        Processes for the P_t and B_t columns (:func:`msk.kernels`).
    return_details : bool
        Return an :class:`Interpolation` instead of the values alone.

    Returns
    -------
    (n,) float64, or Interpolation if ``return_details``

    Raises
    ------
    KernelError
        If an anchor is out of range or repeated, ``values`` does not match ``anchors``, the
        kernel or its scale is invalid, or M is singular (condition number above
        :data:`SINGULAR_CONDITION`).

    Notes
    -----
    The default P_t (and heat) scale shrinks with the anchor spacing: M is near the identity
    (condition 2 to 4 measured) and the interpolant is local, but it does not converge as m
    grows (rms error 0.15 to 0.17 for z on ``msk.sphere(3)`` at m = 10, 40, 160). At a fixed
    scale the error falls about tenfold per fourfold m (scale 0.4: 0.021, 0.0023, 0.0002), as
    with G, at the price of a larger condition number.

    Every B_t and G column has ``w' K(., y) = 0``, so their interpolant has zero area-weighted
    mean whatever the data; subtract the data's mean first if that matters.

    Examples
    --------
    >>> import msk
    >>> f = msk.interpolate(msk.patch(11), [0, 60, 120], [1.0, 2.0, 3.0], n_jobs=1)
    >>> f.shape, f[[0, 60, 120]].round(9).tolist()
    ((121,), [1.0, 2.0, 3.0])
    """
    anchors = _anchors(mesh, anchors)
    g = np.asarray(values, dtype=np.float64)
    if g.shape != anchors.shape:
        raise KernelError(f"values has shape {g.shape} but there are {len(anchors)} anchors; give "
                          "one value per anchor")
    if not np.all(np.isfinite(g)):
        raise KernelError(f"values must be finite; value {np.flatnonzero(~np.isfinite(g))[0]} "
                          "is not")
    C, t = _columns(mesh, anchors, kernel, scale, t, n_jobs)
    M = C[anchors]
    condition = float(np.linalg.cond(M))
    if not condition <= SINGULAR_CONDITION:
        raise KernelError(f"the {len(anchors)} x {len(anchors)} matrix K(y_i, y_j) of the "
                          f"{kernel} kernel is singular (condition number {condition:.3g} > "
                          f"{SINGULAR_CONDITION:g}); use a smaller scale or t, or fewer anchors")
    c = np.linalg.solve(M, g)
    residual = float(np.abs(M @ c - g).max())
    out = C @ c
    if not return_details:
        return out
    return Interpolation(out, c, condition, residual, kernel, t)


def _anchors(mesh, anchors) -> np.ndarray:
    a = check_vertices(mesh, anchors, "anchor")
    unique, counts = np.unique(a, return_counts=True)
    if np.any(counts > 1):
        v = unique[np.flatnonzero(counts > 1)[0]]
        raise KernelError(f"vertex {v} is an anchor {counts[unique == v][0]} times; anchors must "
                          "be distinct (M would be singular)")
    return a


def _columns(mesh, anchors, kernel, scale, t, n_jobs) -> tuple[np.ndarray, float | None]:
    """(n, m) kernel columns at the anchors, and the t used (see :class:`Interpolation`)."""

    m = len(anchors)
    if kernel not in KERNELS:
        raise KernelError(f"unknown kernel {kernel!r}; choose one of {', '.join(KERNELS)}")
    if scale is not None and t is not None:
        raise KernelError("give at most one of scale (t / t_max) and t")
    if kernel == "global-biharmonic":
        if scale is not None or t is not None:
            raise KernelError("the global biharmonic kernel has no scale; give neither scale nor t")
        return np.column_stack([global_biharmonic_kernel(mesh, int(y)).values
                                for y in anchors]), None
    if kernel == "heat":
        if scale is not None:
            raise KernelError("the heat kernel takes t (time on the unit-area mesh), not scale")
        t = 1.0 / (4 * m) if t is None else float(t)
        # the spectral sum: its eigenpairs are computed once for all the anchors (the matrix
        # exponential costs one ||t W^-1 L||-long run per anchor: minutes on a 3K-vertex cow)
        return np.column_stack([heat_kernel(mesh, int(y), t, method="spectral").values
                                for y in anchors]), t
    if kernel == "biharmonic" and t is not None:
        columns = [one_kernel(mesh, int(y), kernel, t=t) for y in anchors]
    else:
        if scale is None:
            scale = 1.0 / m if t is None else float(t) / mesh.area
        columns = [k for (k,) in kernels(mesh, anchors.tolist(), [scale], kernel,
                                         n_jobs=n_jobs, progress=False)]
    return np.column_stack([k.values for k in columns]), columns[0].t

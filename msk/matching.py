"""Shape correspondence by multiscale kernel descriptors (Rustamov 2011, Section 7, Figure 8).

A vertex x is described by the kernels centred at a few landmarks ``z_i``, read at x over a range
of scales: ``b_i(t_j)(x) = B_{t_j}(x, z_i)`` for the biharmonic kernel, ``H_{t_j}(x, z_i)`` for the
heat kernel. Given landmarks matched by hand between a source and a target shape, a source vertex
x goes to the target vertex y minimising ``sum_ij (b~_i(t_j)(y) - b_i(t_j)(x))^2`` (nearest
neighbour in descriptor space, by a k-d tree). :func:`evaluate` scores a map as in the Princeton
protocol (Kim, Lipman and Funkhouser, "Blended Intrinsic Maps", SIGGRAPH 2011): geodesic distance
on the target between the predicted and the true vertex over ``sqrt(target area)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree
from scipy.spatial.distance import pdist

from msk.checks import check_vertices
from msk.errors import KernelError
from msk.geodesic import pair_distances
from msk.kernel import kernels, tmax, tmin
from msk.spectral import global_biharmonic_kernel, heat_kernels

DESCRIPTORS = ("biharmonic", "heat", "global-biharmonic")
# whether a descriptor's columns are divided by their area-weighted RMS (by rule app_correspondence's error)
NORMALISE = {"biharmonic": True, "heat": False, "global-biharmonic": False}
THRESHOLDS = np.linspace(0.0, 0.25, 26)    # error grid of the cumulative curve (sqrt-area units)
MIN_BUDGET_FACTOR = 1.05                   # B_t budgets are at least this times tmin = 2 w_z


def descriptor_times(kind: str, n_scales: int = 20) -> np.ndarray:
    """The scales of the descriptor ``kind``.

    Returns
    -------
    (n_scales,) float64
        Biharmonic: ``t / t_max`` linear in [0.001, 1]. Heat: ``t`` on the unit-area mesh,
        log-spaced in [0.001, 1]. Global biharmonic: ``[1.0]`` (the ``t -> t_max`` limit of
        B_t), whatever ``n_scales``.
    """
    _check_descriptor(kind)
    if kind == "global-biharmonic":
        return np.ones(1)
    if isinstance(n_scales, bool) or not isinstance(n_scales, int) or n_scales < 1:
        raise KernelError(f"n_scales must be an integer >= 1, got {n_scales!r}")
    if kind == "biharmonic":
        return np.linspace(0.001, 1.0, n_scales)
    return np.logspace(-3.0, 0.0, n_scales)


def descriptors(mesh, landmarks, *, kind: str = "biharmonic", n_scales: int = 20,
                normalise: bool | None = None, solver: str = "auto",
                n_jobs: int = 2) -> np.ndarray:
    """Multiscale descriptors of every vertex with respect to the landmark vertices.

    Parameters
    ----------
    mesh : Mesh
    landmarks : (k,) int array_like
        Landmark vertices ``z_i``.
    kind : {"biharmonic", "heat", "global-biharmonic"}
        ``B_t(x, z)`` at the scales of :func:`descriptor_times`, by :func:`msk.kernels`; on a
        coarse mesh the smallest budgets can fall below ``tmin(z) = 2 w_z`` (the smallest
        feasible), so every scale is raised to at least ``MIN_BUDGET_FACTOR tmin(z) / t_max(z)``
        (the largest over the landmarks), where B_t is a spike at z either way. ``H_t(x, z)``
        of the unit-area mesh by :func:`msk.heat_kernels` with ``method="rational"`` (exact to
        2.6e-14 of the exponential; eight complex sparse LUs per time, shared by the landmarks).
        At 5 landmarks the spectral sum, which needs about 1,100 eigenpairs at t = 0.001, took
        249 s of CPU on the 13K human against 8.6 s, and 9.1 s against 1.7 s on the 2.9K cow
        (``benchmarks/bench_heat.py --descriptors``); expm is out of reach on the stiff human.
        ``G(x, z) / G(z, z)``.
    n_scales : int
        Scales per landmark (not used by "global-biharmonic", which has one).
    normalise : bool, optional
        Divide each column by its area-weighted RMS ``sqrt(w' c^2 / Area)``; default
        :data:`NORMALISE` of ``kind``.
    solver : str
        B_t only: the solver of :func:`msk.kernels`.
    n_jobs : int
        B_t only: processes, one landmark each (:func:`msk.kernels`).

    Returns
    -------
    (n, k * len(times)) float64
        Column ``i * len(times) + j`` is landmark i at scale j (``times = descriptor_times``).
        Unnormalised values are dimensionless for B_t and G (1 at z), densities on the unit-area
        mesh for the heat kernel.

    Examples
    --------
    >>> import msk
    >>> D = msk.descriptors(msk.patch(11), [0, 60], n_scales=3, normalise=False, n_jobs=1)
    >>> D.shape, D[0, 0:3].round(9).tolist(), D[60, 3:6].round(9).tolist()   # B_t(z, z) = 1
    ((121, 6), [1.0, 1.0, 1.0], [1.0, 1.0, 1.0])
    """

    times = descriptor_times(kind, n_scales)
    landmarks = check_vertices(mesh, landmarks, "landmark").tolist()
    if kind == "global-biharmonic":
        D = np.column_stack([global_biharmonic_kernel(mesh, z).limit for z in landmarks])
    elif kind == "heat":
        D = np.column_stack([h.values for family in heat_kernels(mesh, landmarks, times,
                                                                 method="rational")
                             for h in family])
    else:
        lowest = max(MIN_BUDGET_FACTOR * tmin(mesh, z, kind) / tmax(mesh, z, kind)
                     for z in landmarks)
        families = kernels(mesh, landmarks, np.maximum(times, lowest), kind, solver=solver,
                           n_jobs=n_jobs, progress=False)
        D = np.column_stack([k.values for family in families for k in family])
    if NORMALISE[kind] if normalise is None else normalise:
        D = normalised_columns(mesh, D)
    return D


def normalised_columns(mesh, D) -> np.ndarray:
    """Each column of ``D`` (n, c) divided by its area-weighted RMS ``sqrt(w' c^2 / Area)``.

    The normalisation of :func:`descriptors`, applied to descriptors stored unnormalised.
    """
    D = np.asarray(D, dtype=np.float64)
    w = np.asarray(mesh.vertex_areas)
    if D.ndim != 2 or len(D) != len(w):
        raise KernelError(f"descriptors must be (n_vertices, c) = ({len(w)}, c), got {D.shape}")
    return D / np.sqrt(w @ D**2 / w.sum())


def nearest(source_descriptors, target_descriptors) -> np.ndarray:
    """For each source row, the index of the nearest target row (Euclidean, k-d tree).

    Parameters
    ----------
    source_descriptors : (n_source, d) array_like
    target_descriptors : (n_target, d) array_like

    Returns
    -------
    (n_source,) int64
    """
    S, T = np.asarray(source_descriptors), np.asarray(target_descriptors)
    if S.ndim != 2 or T.ndim != 2 or S.shape[1] != T.shape[1]:
        raise KernelError(f"descriptors must be 2D with the same width, got {S.shape} and "
                          f"{T.shape}")
    return cKDTree(T).query(S)[1].astype(np.int64)


def correspondence(source, target, landmarks, *, descriptor: str = "biharmonic",
                   n_scales: int = 20, normalise: bool | None = None,
                   n_jobs: int = 2) -> np.ndarray:
    """A map from the vertices of ``source`` to those of ``target`` by landmark descriptors.

    Parameters
    ----------
    source, target : Mesh
    landmarks : sequence of (source vertex, target vertex) pairs
        At least one pair; the same number of landmarks describes both shapes.
    descriptor, n_scales, normalise, n_jobs
        As ``kind`` etc. in :func:`descriptors`.

    Returns
    -------
    (n_source,) int64
        The target vertex of each source vertex.

    Examples
    --------
    >>> import numpy as np, msk
    >>> source = msk.patch(11)
    >>> turned = msk.Mesh(source.V[:, [1, 0, 2]] * [-1, 1, 1], source.F)   # rotated a quarter turn
    >>> f = msk.correspondence(source, turned, [(0, 0), (5, 5)], n_scales=3, n_jobs=1)
    >>> bool((f == np.arange(source.n_vertices)).all())      # intrinsic: the identity map
    True
    """
    pairs = np.asarray(landmarks)
    if pairs.ndim != 2 or pairs.shape[1] != 2 or len(pairs) == 0:
        raise KernelError(f"landmarks must be a list of (source vertex, target vertex) pairs, got "
                          f"an array of shape {pairs.shape}")
    options = {"kind": descriptor, "n_scales": n_scales, "normalise": normalise,
               "n_jobs": n_jobs}
    return nearest(descriptors(source, pairs[:, 0], **options),
                   descriptors(target, pairs[:, 1], **options))


def evaluate(target, predicted, truth, *, sample: int | None = 500, seed=0,
             thresholds=THRESHOLDS) -> dict:
    """Geodesic error of a map on the target (Princeton protocol).

    Parameters
    ----------
    target : Mesh
    predicted, truth : (k,) int array_like
        Predicted and true target vertex of each evaluated source vertex.
    sample : int or None
        Evaluate ``sample`` pairs drawn without replacement (``numpy.random.default_rng(seed)``)
        when there are more; None evaluates all. One geodesic path per pair
        (:func:`msk.geodesic.pair_distances`, about 6 ms on a 13K-vertex mesh, 0 for exact
        pairs), so 500 pairs take about 3 s; the standard error of the mean is then
        ``std / sqrt(500)``.
    seed : int
    thresholds : (g,) array_like
        Errors (units of ``sqrt(target area)``) at which the cumulative curve is read.

    Returns
    -------
    dict
        ``mean``: mean error; ``thresholds`` (g,) and ``fraction`` (g,): the fraction of pairs
        with error <= each threshold; ``within_0.05``, ``within_0.25``; ``exact``: fraction with
        ``predicted == truth``; ``errors`` (s,) and ``pairs`` (s,) the evaluated pairs' errors and
        their indices into ``predicted``.

    Examples
    --------
    >>> import msk
    >>> mesh = msk.patch(11)                       # unit square: errors are lengths
    >>> result = msk.evaluate(mesh, [10, 5], [0, 5])      # one pair a side (length 1) off, one exact
    >>> round(result["mean"], 9), result["exact"]
    (0.5, 0.5)
    """
    predicted, truth = (np.asarray(v, dtype=np.int64).ravel() for v in (predicted, truth))
    if predicted.shape != truth.shape or len(predicted) == 0:
        raise KernelError(f"predicted and truth must be non-empty and of the same length, got "
                          f"{len(predicted)} and {len(truth)}")
    pairs = np.arange(len(predicted))
    if sample is not None and len(pairs) > sample:
        pairs = np.sort(np.random.default_rng(seed).choice(len(pairs), sample, replace=False))
    errors = pair_distances(target, predicted[pairs], truth[pairs]) / np.sqrt(target.area)
    thresholds = np.asarray(thresholds, dtype=np.float64)
    return {"mean": float(errors.mean()), "thresholds": thresholds,
            "fraction": (errors[None, :] <= thresholds[:, None]).mean(axis=1),
            "within_0.05": float(np.mean(errors <= 0.05)),
            "within_0.25": float(np.mean(errors <= 0.25)),
            "exact": float(np.mean(predicted[pairs] == truth[pairs])),
            "errors": errors, "pairs": pairs}


@dataclass(frozen=True)
class Separation:
    """How well one landmark's descriptor curves tell points apart (Figure 8, measured).

    Attributes
    ----------
    curves : (p, s) float64
        ``curves[a]`` is the curve of ``points[a]``: ``B_t(x, z)`` or ``H_t(x, z)`` (raw, as
        plotted in Figure 8) at ``times``.
    times : (s,) float64
        ``t / t_max`` (biharmonic) or ``t`` on the unit-area mesh (heat).
    score : float
        ``min_{a != b} ||curves[a] - curves[b]|| / median_a ||curves[a]||``.
    closest : (int, int)
        Indices into ``points`` of the pair attaining the minimum.
    n_close : int
        Pairs closer than ``close`` times the median norm.
    n_pairs : int
        ``p (p - 1) / 2``.
    """

    curves: np.ndarray
    times: np.ndarray
    score: float
    closest: tuple[int, int]
    n_close: int
    n_pairs: int


def separation(mesh, z: int, points, *, kind: str = "biharmonic", n_scales: int = 20,
               close: float = 0.05, n_jobs: int = 2) -> Separation:
    """The descriptor curves of ``points`` for the landmark ``z``, and how distinct they are.

    Parameters
    ----------
    mesh : Mesh
    z : int
        The landmark vertex.
    points : (p,) int array_like
        At least two vertices, e.g. :func:`msk.geodesic.farthest_points`.
    kind : {"biharmonic", "heat"}
    n_scales : int
    close : float
        Relative distance below which a pair counts as close.
    n_jobs : int
        Processes for the B_t solves.

    Returns
    -------
    Separation

    Examples
    --------
    >>> import msk
    >>> s = msk.separation(msk.patch(11), 60, [0, 10, 5], kind="heat", n_scales=5)
    >>> s.curves.shape, s.n_pairs, s.closest     # corners 0 and 10 mirror each other about z = 60
    ((3, 5), 3, (0, 1))
    >>> round(s.score, 6)
    0.0
    """
    if kind not in ("biharmonic", "heat"):
        raise KernelError(f"separation compares curves of 'biharmonic' or 'heat', got {kind!r}")
    points = check_vertices(mesh, points, "point")
    if len(points) < 2:
        raise KernelError(f"separation needs at least 2 points, got {len(points)}")
    curves = descriptors(mesh, [z], kind=kind, n_scales=n_scales, normalise=False,
                         n_jobs=n_jobs)[points]
    return curve_separation(curves, descriptor_times(kind, n_scales), close=close)


def curve_separation(curves, times, *, close: float = 0.05) -> Separation:
    """How distinct the descriptor curves ``curves`` (p, s) at ``times`` (s,) are.

    The measure of :func:`separation`, for curves already computed (e.g. the columns of one
    landmark of stored descriptors, read at the points).
    """
    curves, times = np.asarray(curves, dtype=np.float64), np.asarray(times, dtype=np.float64)
    if curves.ndim != 2 or len(curves) < 2 or curves.shape[1] != len(times):
        raise KernelError(f"curves must be (p >= 2, {len(times)}) for {len(times)} times, got "
                          f"{curves.shape}")
    scale = float(np.median(np.linalg.norm(curves, axis=1)))
    d = pdist(curves) / scale
    a, b = np.triu_indices(len(curves), k=1)
    i = int(np.argmin(d))
    return Separation(curves, times, float(d[i]), (int(a[i]), int(b[i])),
                      int(np.sum(d < close)), len(d))


def _check_descriptor(kind: str) -> None:
    if kind not in DESCRIPTORS:
        raise KernelError(f"unknown descriptor {kind!r}; choose one of {', '.join(DESCRIPTORS)}")

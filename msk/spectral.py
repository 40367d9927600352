"""Global biharmonic kernel, biharmonic distance and heat kernel of a domain.

A *domain* is any object with ``laplacian`` L (n, n) (sparse, symmetric positive semidefinite, rows
summing to zero) and ``vertex_areas`` w (n,): a :class:`msk.Mesh` or a :class:`msk.Path1D`.
With ``W = diag(w)`` and ``A = w.sum()`` (the area), the eigenpairs ``L phi_i = lambda_i W phi_i``,
``phi' W phi = I``, ``lambda_0 = 0`` define

* the global biharmonic kernel ``G = sum_{i>0} phi_i phi_i' / lambda_i^2`` (units: area);
* the biharmonic distance ``d(x, y)^2 = G(x, x) + G(y, y) - 2 G(x, y)`` (units: length);
* the heat kernel ``H_t = sum_i exp(-t lambda_i) phi_i phi_i'`` of the domain scaled to unit area
  (``w -> w / A``, L unchanged), as in the paper, so ``t`` is a time on the unit-area domain.
  That is exact for surfaces, whose cotangent L is scale invariant; on a 1D path (L scales as
  1 / length) it is the operator ``A W^-1 L``, i.e. time ``t A`` on the path at its own size.

``G = S W S`` where ``S = sum_{i>0} phi_i phi_i' / lambda_i`` is the W-pseudo-inverse of L:
``u = S r`` solves ``L u = r - w (1'r) / A`` with ``w'u = 0``. A column of G is therefore two solves
with one sparse factorisation of L grounded at one vertex, which :class:`BiharmonicSolver` keeps.
Solvers and eigenpairs are cached per domain (weakly), so repeated calls reuse them.
"""

from __future__ import annotations

import math
import time
import weakref
from contextlib import contextmanager
from dataclasses import dataclass
from numbers import Integral

import numpy as np
import scipy.linalg
import scipy.sparse as sp
import scipy.sparse.linalg as sla
from scipy.sparse.csgraph import connected_components

from msk.checks import check_vertex
from msk.errors import KernelError

HEAT_METHODS = ("auto", "expm", "rational", "spectral")
# "auto" takes expm while t ||W^-1 L||_1 <= 150 n^0.4 (2.0e3 at 642 vertices, 1.0e4 at 41K), where
# the two cost the same on icospheres of 642 to 41K vertices (benchmarks/bench_heat.py)
_AUTO_EXPM_COEF, _AUTO_EXPM_POWER = 150.0, 0.4
EXACT_DISTANCE_MAX_VERTICES = 5000   # exact biharmonic distance: one solve per vertex
DENSE_EIGEN_MAX_VERTICES = 3000      # all eigenpairs by a dense solver when eigsh cannot help
_EIGSH_SHIFT = -1e-2                 # shift-invert point, below lambda_0 = 0 (unit-area domain)
_EIGSH_START = 32                    # first number of eigenpairs asked of eigsh
_BLOCK = 256                         # right-hand sides per block solve

_CACHES: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()

# Poles theta_j and residues alpha_j (one of each conjugate pair) of the best (Chebyshev) rational
# approximation of type (16, 16) to exp(z) on (-inf, 0], exp(z) ~ alpha_0 + 2 Re sum_j
# alpha_j / (z - theta_j) (Trefethen, Weideman & Schmelzer, "Talbot quadratures and rational
# approximations", BIT 46 (2006) 653-670, section 4; its near-best Caratheodory-Fejer form), to 20
# digits from M. Pusa, "Correction to partial fraction decomposition coefficients for Chebyshev
# rational approximation on the negative real axis" (2012). alpha_0 = 2.1e-16 is dropped, so that
# the approximant of exp(-x) decays like 2.8e-12 / x as x -> inf, as exp(-x) does (the stiff modes of
# a sliver). Its error in double precision is 2.6e-14 at most and 4e-15 beyond x = 30, where most
# of a mesh's modes are (tests/test_spectral.py::test_cf_coefficients_approximate_exp): the error
# of H_t(y, y) is the sum of the errors at t lambda_i weighted by phi_i(y)^2, which add up to 1 / w_y.
# Type (14, 14) has one pole less but 3e-14 beyond x = 30.
_CF_POLES = np.array([
    -1.0843917078696988026e1 + 1.9277446167181652284e1j,
    -5.2649713434426468895e0 + 1.6220221473167927305e1j,
    5.9481522689511774808e0 + 3.5874573620183222829e0j,
    3.5091036084149180974e0 + 8.4361989858843750826e0j,
    6.4161776990994341923e0 + 1.1941223933701386874e0j,
    1.4193758971856659786e0 + 1.0925363484496722585e1j,
    4.9931747377179963991e0 + 5.9968817136039422260e0j,
    -1.4139284624888862114e0 + 1.3497725698892745389e1j])
_CF_RESIDUES = np.array([
    -5.0901521865224915650e-7 - 2.4220017652852287970e-5j,
    2.1151742182466030907e-4 + 4.3892969647380673918e-3j,
    1.1339775178483930527e2 + 1.0194721704215856450e2j,
    1.5059585270023467528e1 - 5.7514052776421819979e0j,
    -6.4500878025539646595e1 - 2.2459440762652096056e2j,
    -1.4793007113557999718e0 + 1.7686588323782937906e0j,
    -6.2518392463207918892e1 - 1.1190391094283228480e1j,
    4.1023136835410021273e-2 - 1.5743466173455468191e-1j])
_REFINEMENTS = 2                     # steps of iterative refinement of each solve of "rational"


# ---- results ----------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class GlobalBiharmonicKernel:
    """One column ``G(., y)`` of the global biharmonic kernel.

    Attributes
    ----------
    values : (n,) float64
        ``G(v_i, y)`` in the domain's units (area); ``w @ values == 0``.
    y : int
        The centre vertex.
    t_max : float
        ``sum_i w_i |G(v_i, y)| / G(y, y)`` (area units; divided by the area on the unit-area
        domain).
    residual : float
        ``||L W^-1 L g - (e_y - w/A)|| / ||e_y - w/A||``, the certificate of the solve.
    seconds : float
        Wall time of the column (excluding the factorisation, which is cached).
    """

    values: np.ndarray
    y: int
    t_max: float
    residual: float
    seconds: float
    kind: str = "global_biharmonic"

    @property
    def limit(self) -> np.ndarray:
        """(n,) ``f* = G(., y) / G(y, y)``, the minimiser of ``f' L W^-1 L f`` s.t. ``f_y = 1``,
        ``w'f = 0``."""
        return self.values / self.values[self.y]


@dataclass(frozen=True, eq=False)
class HeatKernel:
    """One column ``H_t(., y)`` of the heat kernel of the unit-area domain.

    Attributes
    ----------
    values : (n,) float64
        ``H_t(v_i, y)``, a density on the unit-area domain (``(w / A) @ values == 1``). For the
        domain at its own size, ``H_{t A}(v_i, y) = values[i] / A``.
    y : int
        The centre vertex.
    t : float
        Time on the unit-area domain.
    method : str
        The method used: ``"expm"``, ``"rational"`` or ``"spectral"`` (``"auto"`` takes one of the
        first two).
    seconds : float
        Wall time from the start of the call until this kernel was ready.
    n_eigenpairs : int or None
        Eigenpairs summed (spectral), None otherwise.
    truncation : float or None
        Spectral: ``exp(-t lambda)`` for the largest eigenvalue summed, a bound on every dropped
        term's factor (0.0 when the whole spectrum is summed); None otherwise.
    mass : float
        ``(w / A) @ values``, which is 1 up to round-off and truncation.
    """

    values: np.ndarray
    y: int
    t: float
    method: str
    seconds: float
    n_eigenpairs: int | None
    truncation: float | None
    mass: float
    kind: str = "heat"


# ---- global biharmonic kernel -------------------------------------------------------------

class BiharmonicSolver:
    """One sparse factorisation of the domain's Laplacian, giving columns of G on demand.

    L is grounded at its last vertex (that row and column dropped, leaving a sparse SPD matrix)
    and factorised by ``scipy.sparse.linalg.splu``; ``S r`` is the grounded solve shifted to
    ``w'u = 0``, exact for right-hand sides with ``1'r = 0`` since the rows of L sum to zero.

    Parameters
    ----------
    domain
        Object with ``laplacian`` (n, n) and ``vertex_areas`` (n,); must be connected.

    Attributes
    ----------
    n : int
        Number of vertices.
    w : (n,) float64
        Vertex areas.
    factor_seconds : float
        Wall time of the factorisation.
    """

    def __init__(self, domain):
        self._L, self.w = _operators(domain)
        _require_connected(self._L)
        self.n = len(self.w)
        self._area = float(self.w.sum())
        start = time.perf_counter()
        self._lu = sla.splu(self._L[:-1, :-1].tocsc())
        self.factor_seconds = time.perf_counter() - start

    def pseudo_inverse(self, R: np.ndarray) -> np.ndarray:
        """``S R`` for R (n,) or (n, m) whose columns sum to zero: ``L U = R``, ``w'U = 0``."""
        U = np.zeros_like(R, dtype=np.float64)
        U[:-1] = self._lu.solve(np.asarray(R[:-1], dtype=np.float64))
        return U - (self.w @ U) / self._area

    def column(self, y: int) -> np.ndarray:
        """(n,) ``G(., y)``: solves ``L W^-1 L g = e_y - w/A`` with ``w'g = 0``."""
        u = self.pseudo_inverse(self._source(y))
        return self.pseudo_inverse(self.w * u)

    def residual(self, g: np.ndarray, y: int) -> float:
        """Relative residual of ``g`` in ``L W^-1 L g = e_y - w/A``."""
        r = self._source(y)
        return float(np.linalg.norm(self._L @ ((self._L @ g) / self.w) - r) / np.linalg.norm(r))

    def squared_distances(self, y: int) -> np.ndarray:
        """(n,) exact ``d(v_x, y)^2 = ||S (e_x - e_y)||_W^2``: one solve per vertex, in blocks.

        No cancellation: ``d(y, y) == 0`` and small distances keep their relative accuracy.
        """
        n, w = self.n, self.w
        u_y = self.pseudo_inverse(self._source(y))
        d2 = np.empty(n)
        for first in range(0, n, _BLOCK):
            cols = np.arange(first, min(first + _BLOCK, n))
            R = np.tile(-w[:, None] / self._area, (1, len(cols)))
            R[cols, np.arange(len(cols))] += 1.0
            D = self.pseudo_inverse(R) - u_y[:, None]
            d2[cols] = w @ D**2
        d2[y] = 0.0
        return d2

    def _source(self, y: int) -> np.ndarray:
        r = -self.w / self._area
        r[y] += 1.0
        return r


def biharmonic_solver(domain) -> BiharmonicSolver:
    """The :class:`BiharmonicSolver` of ``domain``, factorised on first use and cached."""
    cache = _cache(domain)
    if "solver" not in cache:
        cache["solver"] = BiharmonicSolver(domain)
    return cache["solver"]


def global_biharmonic_kernel(domain, y: int) -> GlobalBiharmonicKernel:
    """The column ``G(., y)`` of the global biharmonic kernel, by the cached factorisation.

    Parameters
    ----------
    domain
        Object with ``laplacian`` (n, n) and ``vertex_areas`` (n,); must be connected.
    y : int
        Centre vertex, ``0 <= y < n``.

    Returns
    -------
    GlobalBiharmonicKernel
        ``values`` (n,) in area units, ``t_max``, ``limit`` (the paper's ``f*``) and a residual.

    Raises
    ------
    KernelError
        If ``y`` is not a vertex or the domain is disconnected.

    Examples
    --------
    >>> import msk
    >>> mesh = msk.patch(11)
    >>> G = msk.global_biharmonic_kernel(mesh, 60)
    >>> G.values.shape, float(G.limit[60]), abs(float(mesh.vertex_areas @ G.values)) < 1e-12
    ((121,), 1.0, True)
    """
    solver = biharmonic_solver(domain)
    y = check_vertex(y, solver.n)
    start = time.perf_counter()
    g = solver.column(y)
    seconds = time.perf_counter() - start
    w = solver.w
    return GlobalBiharmonicKernel(values=_frozen(g), y=y, t_max=float(w @ np.abs(g) / g[y]),
                                  residual=solver.residual(g, y), seconds=seconds)


def biharmonic_distance(domain, y: int, *, k_eig: int | None = None) -> np.ndarray:
    """Biharmonic distance (Lipman et al. 2010) from vertex ``y`` to every vertex.

    ``d(x, y)^2 = sum_{i>0} (phi_i(x) - phi_i(y))^2 / lambda_i^2`` with the eigenpairs of the domain
    at its own size, so distances are in length units.

    Parameters
    ----------
    domain
        Object with ``laplacian`` (n, n) and ``vertex_areas`` (n,); must be connected.
    y : int
        Vertex, ``0 <= y < n``.
    k_eig : int, optional
        Sum the first ``k_eig`` non-constant eigenpairs (``1 <= k_eig <= n - 1``), as Lipman et al.
        do; the eigenpairs are cached on the domain. ``None`` (default) is exact: it needs
        ``S e_x`` for every vertex x, i.e. n solves reusing the factorisation of
        :func:`biharmonic_solver`, so it is offered for ``n <= EXACT_DISTANCE_MAX_VERTICES`` (5000)
        only; the diagonal of G has no cheaper exact route with a sparse LU.

    Returns
    -------
    (n,) float64
        ``d(v_x, y)``; ``d(y, y) == 0``.

    Raises
    ------
    KernelError
        If ``y`` or ``k_eig`` is out of range, the domain is disconnected, or the exact mode is
        asked for a domain with more than ``EXACT_DISTANCE_MAX_VERTICES`` vertices.

    Examples
    --------
    >>> import numpy as np, msk
    >>> d = msk.biharmonic_distance(msk.patch(11), 60)
    >>> d.shape, float(d[60]), bool((np.delete(d, 60) > 0).all())
    ((121,), 0.0, True)
    >>> bool(np.isclose(d[0], d[120]))        # opposite corners, mirror images about the centre
    True
    """
    L, w = _operators(domain)
    n = len(w)
    y = check_vertex(y, n)
    if k_eig is None:
        if n > EXACT_DISTANCE_MAX_VERTICES:
            raise KernelError(f"exact biharmonic distance needs n <= {EXACT_DISTANCE_MAX_VERTICES} "
                              f"vertices, the domain has {n}; pass k_eig in 1..{n - 1}")
        return np.sqrt(biharmonic_solver(domain).squared_distances(y))
    if isinstance(k_eig, bool) or not isinstance(k_eig, Integral) or not 1 <= k_eig <= n - 1:
        raise KernelError(f"k_eig={k_eig!r} is out of range: the valid range is 1..{n - 1}")
    _require_connected(L)
    lam, phi = laplace_eigenpairs(domain, int(k_eig) + 1)
    # unit-area eigenpairs: lambda = lambda_u / A, phi = phi_u / sqrt(A)
    d2 = w.sum() * (((phi[:, 1:] - phi[y, 1:]) / lam[1:]) ** 2).sum(axis=1)
    return np.sqrt(d2)


# ---- eigenpairs ---------------------------------------------------------------------------

def laplace_eigenpairs(domain, k: int) -> tuple[np.ndarray, np.ndarray]:
    """The ``k`` smallest eigenpairs of the unit-area domain, cached (the same bytes for the same
    ``k``, whatever was asked before).

    Solves ``L phi = lambda (W / A) phi`` with ``phi' (W / A) phi = I`` by
    ``scipy.sparse.linalg.eigsh`` in shift-invert mode (shift ``-1e-2``), or by a dense solver
    for all n pairs when ``k > n / 2`` and ``n <= DENSE_EIGEN_MAX_VERTICES`` (3000). For the
    domain at its own size the eigenvalues are ``lambda / A``, the eigenvectors ``phi / sqrt(A)``.

    Parameters
    ----------
    domain
        Object with ``laplacian`` (n, n) and ``vertex_areas`` (n,).
    k : int
        ``1 <= k <= n``.

    Returns
    -------
    lam : (k,) float64
        Ascending eigenvalues (units: 1 / unit area).
    phi : (n, k) float64
        Eigenvectors (columns). Both are read-only views of the cache.

    Raises
    ------
    KernelError
        If ``k`` is out of range, or more than n / 2 pairs are needed on a domain too large for the
        dense solver.
    """
    L, w = _operators(domain)
    n = len(w)
    if not 1 <= k <= n:
        raise KernelError(f"k={k} eigenpairs is out of range: the valid range is 1..{n}")
    # cached per number solved for, so that a request's answer does not depend on what was asked
    # before (eigsh's first k pairs differ in their last bits with the number it is asked for)
    cache = _cache(domain).setdefault("eigenpairs", {})
    solved = k if k <= n // 2 else n
    if solved not in cache:
        W = w / w.sum()
        if k <= n // 2:
            # a fixed start vector: ARPACK's own depends on its earlier calls in the process
            start = np.random.default_rng(0).standard_normal(n)
            lam, phi = sla.eigsh(L, k, M=sp.diags(W).tocsc(), sigma=_EIGSH_SHIFT, which="LM",
                                 v0=start)
        elif n <= DENSE_EIGEN_MAX_VERTICES:
            lam, phi = scipy.linalg.eigh(L.toarray(), np.diag(W))
        else:
            raise KernelError(f"{k} eigenpairs of a domain with {n} vertices: eigsh serves at most "
                              f"{n // 2} and the dense solver n <= {DENSE_EIGEN_MAX_VERTICES}; "
                              f"use method='expm'")
        order = np.argsort(lam)
        cache[solved] = (_frozen(lam[order]), _frozen(phi[:, order]))
    lam, phi = cache[solved]
    return lam[:k], phi[:, :k]


# ---- heat kernel --------------------------------------------------------------------------

def heat_kernel(domain, y: int, t: float, *, method: str = "auto",
                tol: float = 1e-6) -> HeatKernel:
    """The column ``H_t(., y)`` of the heat kernel of the unit-area domain.

    Parameters
    ----------
    domain
        Object with ``laplacian`` (n, n) and ``vertex_areas`` (n,).
    y : int
        Centre vertex, ``0 <= y < n``.
    t : float
        Time on the unit-area domain, ``t > 0``.
    method : {"auto", "expm", "rational", "spectral"}
        ``"expm"``: ``exp(-t W^-1 L) e_y / w_y`` with the unit-area ``w``, by
        ``scipy.sparse.linalg.expm_multiply``; its cost grows like ``t ||W^-1 L||_1``, so it is
        fast for small t on a well-shaped mesh and takes minutes on a mesh with slivers (where
        ``||W^-1 L||_1`` is 1e7 to 1e13, against about 10 n on an icosphere). ``"rational"``: the
        same exponential by the best rational approximation of exp on the negative real axis (type
        (16, 16), error 2.6e-14 at most, 4e-15 beyond 30), ``-2 Re sum_j alpha_j (t L + theta_j
        W)^-1 e_y`` over 8 complex poles: one sparse LU per pole, each solve refined twice with
        ``L x`` summed edge by edge (so that the huge weights of slivers do not leak heat). Its cost
        depends on n, not on t or the stiffness. The approximation's error is at most
        ``2.6e-14 / sqrt(w_x w_y)`` at vertex x (unit-area w), so largest at y, where
        ``H_t(y, y) >= 1``; measured within 8e-12 of expm's largest value on icospheres of up to
        41K vertices (``benchmarks/bench_heat.py``). ``"auto"`` (:func:`auto_heat_method`, the
        default): ``"expm"`` where it is the faster, ``t ||W^-1 L||_1 <= 150 n^0.4`` (2e3 at
        642 vertices, 1e4 at 41K), else ``"rational"``.
        ``"spectral"``: the eigen-sum over as many eigenpairs as needed for ``exp(-t lambda) < tol``
        at the largest eigenvalue summed (the paper's criterion); the number computed grows
        geometrically and is cached on the domain, so it is fast for large t and for further
        centres, but approximate.
    tol : float
        Truncation tolerance of ``"spectral"``, ``0 < tol < 1``; not used by the others.

    Returns
    -------
    HeatKernel

    Raises
    ------
    KernelError
        If ``y``, ``t``, ``method`` or ``tol`` is out of range.

    Examples
    --------
    >>> import msk
    >>> mesh = msk.patch(11)                        # of unit area already
    >>> h = msk.heat_kernel(mesh, 60, 0.01)
    >>> h.values.shape, h.method, round(float(mesh.vertex_areas @ h.values), 6)   # heat is conserved
    ((121,), 'expm', 1.0)
    """
    return heat_kernel_family(domain, y, [t], method=method, tol=tol)[0]


def heat_kernel_family(domain, y: int, ts, *, method: str = "auto",
                       tol: float = 1e-6) -> tuple[HeatKernel, ...]:
    """Columns ``H_t(., y)`` for many times, sharing the work (see :func:`heat_kernel`).

    ``"expm"`` steps from one time to the next, ``H_{t'} = exp(-(t' - t) W^-1 L) H_t``, so the cost
    is that of the largest t alone; ``"rational"`` factorises anew for each t; ``"auto"`` chooses
    per t (expm stepping through the times it takes); ``"spectral"`` computes the eigenpairs once,
    for the smallest t.

    Parameters
    ----------
    ts : array_like, (m,)
        Times on the unit-area domain, each ``> 0``, in any order.

    Returns
    -------
    tuple of HeatKernel
        One per time, in the order of ``ts``.
    """
    return heat_kernels(domain, [y], ts, method=method, tol=tol)[0]


def heat_kernels(domain, ys, ts, *, method: str = "auto",
                 tol: float = 1e-6) -> list[tuple[HeatKernel, ...]]:
    """Columns ``H_t(., y)`` for many centres and times: :func:`heat_kernel_family` for every
    centre at once, each time's work shared by the centres (``"rational"``: one set of sparse LUs
    per time, solved for all the centres; ``"expm"``: the steps applied to all the columns;
    ``"spectral"``: one set of eigenpairs).

    Parameters
    ----------
    ys : array_like, (k,) int
        Centre vertices.
    ts : array_like, (m,)
        Times on the unit-area domain, each ``> 0``, in any order.

    Returns
    -------
    list of tuple of HeatKernel
        ``result[i][j]`` is ``H_{ts[j]}(., ys[i])``; ``seconds`` counts from the start of the call.

    Examples
    --------
    >>> import msk
    >>> Hs = msk.heat_kernels(msk.patch(11), [0, 60], [0.01, 0.1])
    >>> [[(h.y, h.t, h.method) for h in row] for row in Hs]
    [[(0, 0.01, 'expm'), (0, 0.1, 'expm')], [(60, 0.01, 'expm'), (60, 0.1, 'expm')]]
    >>> abs(float(Hs[0][1].values[60] - Hs[1][1].values[0])) < 1e-12     # H_t(x, y) = H_t(y, x)
    True
    """
    start = time.perf_counter()
    L, w = _operators(domain)
    n = len(w)
    ys = [check_vertex(y, n) for y in np.atleast_1d(ys).tolist()]
    ts = np.asarray(ts, dtype=np.float64)
    if ts.ndim != 1 or len(ts) == 0 or not np.all(np.isfinite(ts) & (ts > 0)):
        raise KernelError(f"t must be finite and in the range t > 0, got {ts.tolist()}")
    if method not in HEAT_METHODS:
        raise KernelError(f"method={method!r} is unknown: the valid methods are {HEAT_METHODS}")
    if not 0 < tol < 1:
        raise KernelError(f"tol={tol!r} is out of range: the valid range is 0 < tol < 1")
    W = w / w.sum()
    used = [auto_heat_method(domain, t) if method == "auto" else method for t in ts]
    kernels: dict[tuple[int, int], HeatKernel] = {}

    def done(j, H, m=None, truncation=None):
        for i, y in enumerate(ys):
            kernels[i, j] = HeatKernel(values=_frozen(H[:, i]), y=y, t=float(ts[j]), method=used[j],
                                       seconds=time.perf_counter() - start, n_eigenpairs=m,
                                       truncation=truncation, mass=float(W @ H[:, i]))

    order = np.argsort(ts)
    if "expm" in used:
        A = (sp.diags(1.0 / W) @ L).tocsr()
        H, t_prev = np.zeros((n, len(ys))), 0.0
        H[ys, np.arange(len(ys))] = 1.0 / W[ys]
        for j in (j for j in order if used[j] == "expm"):
            with _seeded_global_random():
                H = sla.expm_multiply(-(ts[j] - t_prev) * A, H)
            t_prev = ts[j]
            done(j, H)
    for j in (j for j in order if used[j] == "rational"):
        done(j, _rational_heat(L, W, ys, ts[j]))
    for j in (j for j in order if used[j] == "spectral"):
        cut = -math.log(tol) / ts[j]
        # the eigenpairs a single call at this t would use (the same bytes as it)
        lam, phi = _eigenpairs_for(domain, n, cut)
        m = min(len(lam), int(np.searchsorted(lam, cut, side="right")) + 1)
        H = phi[:, :m] @ (np.exp(-ts[j] * lam[:m])[:, None] * phi[ys, :m].T)
        done(j, H, m, 0.0 if m == n else float(np.exp(-ts[j] * lam[m - 1])))
    return [tuple(kernels[i, j] for j in range(len(ts))) for i in range(len(ys))]


def expm_norm(domain, t: float) -> float:
    """``t ||W^-1 L||_1`` (unit-area W): what the cost of ``method="expm"`` at time ``t`` grows
    with (``scipy.sparse.linalg.expm_multiply`` takes steps in proportion to it)."""
    L, w = _operators(domain)
    return t * float((abs(L) @ (w.sum() / w)).max())       # L being symmetric


def auto_heat_method(domain, t: float) -> str:
    """The method ``method="auto"`` takes at time ``t``: ``"expm"`` if
    ``t ||W^-1 L||_1 <= 150 n^0.4`` (:func:`expm_norm`; n vertices), else ``"rational"``."""
    n = len(np.asarray(domain.vertex_areas))
    return "expm" if expm_norm(domain, t) <= _AUTO_EXPM_COEF * n ** _AUTO_EXPM_POWER else "rational"


def _rational_heat(L: sp.csc_matrix, W: np.ndarray, ys: list, t: float) -> np.ndarray:
    """(n, k) ``exp(-t W^-1 L) e_y / W_y`` for each ``y`` of ``ys`` by the rational approximant (W
    unit-area): ``-2 Re sum_j alpha_j X_j`` with ``(t L + theta_j W) X_j = [e_y ...]``, since
    ``(t W^-1 L + theta I)^-1 = (t L + theta W)^-1 W`` and ``W e_y / W_y = e_y``.

    Each solve is refined with residuals whose ``L x`` is :func:`_edge_laplacian`'s: by LU alone,
    the weights ~1e9 of a sliver's edge cost ``eps t 1e9`` of heat
    (tests/test_spectral.py::test_rational_needs_refinement_on_needle).
    """
    from threadpoolctl import threadpool_limits

    lap = _edge_laplacian(L)
    Wd = sp.diags(W)
    B = np.zeros((len(W), len(ys)), dtype=np.complex128)
    B[ys, np.arange(len(ys))] = 1.0
    H = np.zeros(B.shape)
    # SuperLU's BLAS calls are small: with two OpenBLAS threads on a busy 2-core machine its
    # factorisations took 3 to 70 times as long as with one (icospheres of 2.5K and 10K vertices)
    with threadpool_limits(1, user_api="blas"):
        for alpha, theta in zip(_CF_RESIDUES, _CF_POLES):
            lu = sla.splu((t * L + theta * Wd).tocsc())
            X = lu.solve(B)
            for _ in range(_REFINEMENTS):
                X += lu.solve(B - t * lap(X) - theta * (W[:, None] * X))
            H -= 2 * (alpha * X).real
    return H


def _edge_laplacian(L: sp.csc_matrix):
    """``x -> L x`` summed as ``(L x)_i = sum_{j != i} L_ij (x_j - x_i)`` (rows of L sum to zero):
    the differences are formed first, so a huge weight between two vertices of nearly equal
    values adds a small flux, not the rounding of two huge products."""
    C = L.tocoo()
    off = C.row != C.col
    rows, cols = C.row[off], C.col[off]
    scatter = sp.csr_matrix((C.data[off], (rows, np.arange(len(rows)))),
                            shape=(L.shape[0], len(rows)))
    return lambda x: scatter @ (x[cols] - x[rows])


def _eigenpairs_for(domain, n: int, lam_needed: float) -> tuple[np.ndarray, np.ndarray]:
    """Eigenpairs up to one above ``lam_needed`` (or all n): k doubles, or jumps by Weyl's law;
    straight to all n by the dense solver when more than n / 4 are needed and n is small enough
    (eigsh for 1,100 pairs of 3,000 vertices takes minutes, the dense solver 18 to 50 s)."""
    k = min(n, _EIGSH_START)
    lam, phi = laplace_eigenpairs(domain, k)
    while lam[-1] <= lam_needed and k < n:
        # Weyl's law: lambda_k grows linearly in k on a surface (faster on a curve)
        k = min(n, max(2 * k, math.ceil(1.2 * k * lam_needed / max(lam[-1], 1e-12))))
        if k > n // 4 and n <= DENSE_EIGEN_MAX_VERTICES:
            k = n
        lam, phi = laplace_eigenpairs(domain, k)
    return lam, phi


# ---- helpers ------------------------------------------------------------------------------

def _cache(domain) -> dict:
    """Per-domain cache, dropped with the domain; a fresh dict if it cannot be weakly keyed."""
    try:
        return _CACHES.setdefault(domain, {})
    except TypeError:
        return {}


def _operators(domain) -> tuple[sp.csc_matrix, np.ndarray]:
    """``(L, w)`` of ``domain`` as CSC float64 and a float64 array, shapes checked."""
    L = sp.csc_matrix(domain.laplacian, dtype=np.float64)
    w = np.asarray(domain.vertex_areas, dtype=np.float64)
    if w.ndim != 1 or L.shape != (len(w), len(w)) or len(w) < 2 or not np.all(w > 0):
        raise KernelError(f"the domain needs laplacian (n, n) and positive vertex_areas (n,), "
                          f"n >= 2; got {L.shape} and {w.shape}")
    return L, w


def _require_connected(L: sp.csc_matrix) -> None:
    graph = abs(L) > 0
    n_parts, labels = connected_components(graph, directed=False)
    if n_parts > 1:
        raise KernelError(f"the biharmonic kernel needs a connected domain, this one has {n_parts} "
                          f"components (vertex {np.flatnonzero(labels == 1)[0]} is in the second); "
                          f"use one component, e.g. Mesh.submesh")




@contextmanager
def _seeded_global_random(seed: int = 0):
    """numpy's global random state seeded for a block, and restored after it.

    scipy's ``expm_multiply`` estimates norms of powers of its matrix with random sign vectors
    drawn from that state, which otherwise depends on what the process drew before.
    """
    state = np.random.get_state()
    np.random.seed(seed)
    try:
        yield
    finally:
        np.random.set_state(state)


def _frozen(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=np.float64)
    a.setflags(write=False)
    return a

"""B_t's sign pattern where its support is a large part of the mesh with a zero band: ADMM.

Where B_t's support is a third of the mesh or more, the active set from the coarse kernel does
not settle it (:mod:`msk.local`), and the whole-mesh interior point takes about forty
factorisations. There B_t's positive and negative parts are apart, a band of exact zeros between
them, and the alternating direction method of multipliers forms that band on one sparse Cholesky.
With the areas in units of their mean (:meth:`msk.qp.Problem.normalised`), ``Q = L W^-1 L`` and
``f = g`` split::

    f <- argmin f'Qf + rho/2 |f - g + u|^2  s.t.  f_y = 1, w'f = 0     (2Q + rho I, factorised once)
    g <- the projection of f + u onto {w'|g| <= t}: g_i = soft(z_i, kappa w_i), exact zeros
    u <- u + f - g

(over-relaxed by :data:`RELAXATION`). ``rho kappa`` tends to the budget's multiplier ``lam``, and
``rho`` is :data:`RHO_PER_LAM` ``lam``; ``rho`` starts at :data:`RHO_START`, and after :data:`PROBE`
iterations, once the budget binds (``kappa > 0``), the matrix is factorised once more with the rho
that ``rho kappa`` asks, if it is more than twice off. After :data:`ITERATIONS` iterations more,
``g``'s zeros are the band to a few hundred vertices at its edges (B_t at t_max/16 at the 28K
bunny's five centres of benchmarks/bench_splitting.py: bands of 9.9K to 15.2K vertices; ``g`` is
zero at 386 to 676 vertices of the support and nonzero at 143 to 1,173 of the band, and within
4.7e-4 of the kernel), and :mod:`msk.local`'s active set finishes from ``g``'s support and signs:
B_t to machine precision, certified like every other answer.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from msk import qp
from msk.factor import cholmod

RELAXATION = 1.6
# rho over the budget's multiplier. benchmarks/bench_splitting.py --sweep (the bunny's first centre,
# t_max/16): g is wrong at 938 + 380 vertices (of the support + of the band) at 2, 460 + 175 at 20,
# 313 + 80 at 60, 197 + 39 at 200 (the benchmark's five centres certify at 20)
RHO_PER_LAM = 20.0
RHO_START = 3e-4       # rho of the first PROBE iterations (areas in units of their mean)
PROBE = 25
# iterations the probe may wait for the budget to bind (kappa > 0): on the 53K bunny (Table 1's) at
# t_max/4 it had not bound after 25 at centre 27081, and with rho left at RHO_START ADMM ended with
# 249 wrong signs (bench_splitting.py --size 53000 --scale 1/4, before this wait;
# tests/test_splitting.py shows the wait on a patch)
PROBE_WAIT = 75
ITERATIONS = 100


def admm(problem: qp.Problem) -> np.ndarray:
    """(n,) float64: ADMM's last ``g`` for B_t (``problem`` in the exact form, zero mean), with
    exact zeros, ``g_y`` near 1 and ``w'|g| = t``."""
    if problem.formulation != "exact" or not problem.zero_mean:
        raise ValueError("ADMM is written for B_t (the exact form with zero mean)")
    w, t = problem.normalised()
    n, y = problem.n, problem.y
    L = sp.csc_matrix(problem.L)
    Q = (L.T @ sp.diags(1.0 / w) @ L).tocsc()
    A = np.zeros((2, n))
    A[0, y], A[1] = 1.0, w
    b = np.array([1.0, 0.0])
    g, u = np.zeros(n), np.zeros(n)
    g[y] = 1.0
    rho, kappa, solve = RHO_START, 0.0, _f_step(Q, A, b, RHO_START)
    probed, iteration, last = False, 0, PROBE + PROBE_WAIT + ITERATIONS
    while iteration < last:
        f = solve(rho * (g - u))
        relaxed = RELAXATION * f + (1.0 - RELAXATION) * g
        g, kappa = _project(relaxed + u, w, t, kappa)
        u += relaxed - g
        iteration += 1
        # the probe, once the budget binds (kappa > 0), then ITERATIONS more
        wanted = RHO_PER_LAM * rho * kappa
        if not probed and iteration >= PROBE and (wanted > 0 or iteration == PROBE + PROBE_WAIT):
            probed, last = True, iteration + ITERATIONS
            if wanted > 0 and not 0.5 <= wanted / rho <= 2.0:
                u *= rho / wanted              # u is the multiplier over rho
                rho, solve = wanted, _f_step(Q, A, b, wanted)
    return g


def _f_step(Q, A, b, rho):
    """The f-step's solver: ``r -> argmin f'Qf + rho/2 |f|^2 - f'r  s.t.  A f = b`` (one
    Cholesky of ``2Q + rho I``, CHOLMOD; the two constraints by their Schur complement)."""
    cholesky = cholmod(2.0 * Q + rho * sp.identity(Q.shape[0]))

    def inverse(r):
        x = np.zeros_like(r)
        cholesky(np.ascontiguousarray(r), x)
        return x

    Z = inverse(np.ascontiguousarray(A.T))
    S = A @ Z

    def solve(r):
        x = inverse(r)
        return x - Z @ np.linalg.solve(S, A @ x - b)

    return solve


def _project(z: np.ndarray, w: np.ndarray, t: float, kappa: float = 0.0) -> tuple[np.ndarray, float]:
    """The Euclidean projection of ``z`` (n,) onto ``{g : w'|g| <= t}`` and its threshold:
    ``g_i = sign(z_i) max(|z_i| - kappa w_i, 0)``, ``kappa >= 0`` (0 inside the ball).

    ``kappa`` solves ``phi(kappa) = sum w max(|z| - kappa w, 0) = t``, piecewise linear, convex and
    decreasing: Newton's method from the ``kappa`` given (the last one) reaches its exact root in
    a few steps, each O(n), as the set ``|z| > kappa w`` stops changing."""
    a = np.abs(z)
    if w @ a <= t:
        return z.copy(), 0.0
    if kappa <= 0.0 or w @ np.maximum(a - kappa * w, 0.0) < t:
        kappa = 0.0                 # from the left of the root Newton's steps rise to it
    inside = None
    while True:
        now = a > kappa * w
        if inside is not None and np.array_equal(now, inside):
            break
        inside = now
        kappa = float((w[inside] @ a[inside] - t) / (w[inside] @ w[inside]))
    return np.sign(z) * np.maximum(a - kappa * w, 0.0), kappa

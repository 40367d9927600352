"""The kernel problem solved on a support without squaring the Laplacian (a primal active set).

For a support ``A`` with signs ``s`` (``B = A minus {y}``; ``B+``, ``B-`` its positive and negative
parts) the minimiser of ``r' W^-1 r`` over ``r = L f`` with ``f`` zero off ``A`` and the constraints
as equalities solves a saddle-point system in the scaled unknowns ``x = col f_B``,
``q = W^-1/2 L f`` (the rows R that ``L_B`` touches) and the multipliers ``m``::

    [ 0  M'  C' ] [x]   [0]       M = W^-1/2 L_RB / col   (col: the norms of its columns)
    [ M  -I  0  ] [q] = [d]       d = -W^-1/2 L_Ry
    [ C  0   0  ] [m]   [v]       C f_B = v: the budget and integral rows

whose condition number is that of ``W^-1/2 L`` (the stiffness), not its square as for
``Q = L W^-1 L``: the LDL' of ``Q_BB`` (:mod:`msk.local`) loses every digit of the kernel away from a
needle when the budget stretches the needle's edge (``Q`` then has entries 1e23 against 1e5).

For B_t the budget and integral rows are taken as the positive and the negative mass::

    sum_{B+} w f = t/2 - w_y,    sum_{B-} w f = -t/2

(their sum is the integral row, their difference the budget row), so that the solve gives the
multipliers of the two sides, ``alpha = lam + mu`` (``g = -alpha`` on ``B+``) and ``beta = lam - mu``
(``g = beta`` on ``B-``), directly. At t = 1.05 t_min on the icosphere with a needle of 1e-9 at the
centre, alpha = 7.6e22 and beta = 1.0e13: lam and mu are both 3.8e22 and their difference, which
decides where the negative mass goes, is lost to rounding (1e7) when it is formed from them
(tests/test_hard_meshes.py, test_kernel_near_tmin_next_to_a_needle).

:func:`descent` is a primal active-set method on these solves: feasible iterates, an objective that
never increases, one vertex joining the support at a time.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from msk.certificate import SUPPORT_TOL, gradient

REFINEMENT_STEPS = 3       # iterative refinement of the saddle-point solve
NOISE = 64.0               # dual violations below NOISE * eps * (size of the gradient's terms) are rounding


def equality_solve(problem, active: np.ndarray, signs: np.ndarray, *, budget: bool = True):
    """The minimiser on the support ``active`` with signs ``signs``, the constraints as equalities.

    Parameters
    ----------
    problem : :class:`msk.qp.Problem` (whole mesh); ``problem.y`` is taken into the support
    active : (n,) bool support
    signs : (n,) float, the sign of each vertex of ``active`` (exact form; ignored for nonneg)
    budget : whether the budget row is imposed (else only ``f_y = 1`` and, for B_t, the integral)

    Returns
    -------
    f : (n,) float64, zero off ``active``, ``f_y = 1``
    alpha, beta : the multipliers of the two sides per unit area, from the solve (not from ``g``):
        ``g_i = -alpha`` on the positive support, ``g_i = beta`` on the negative one. For B_t
        ``alpha = lam + mu``, ``beta = lam - mu``; for P_t both are ``lam`` (0 without the budget).

    Raises ValueError when the rows cannot be met on the support (B_t with no negative vertex, or
    with the budget and no positive vertex but y).
    """
    L, w, y, n = problem.L.tocsc(), problem.w, problem.y, problem.n
    B = np.flatnonzero(active)
    B = B[B != y]
    exact = problem.formulation == "exact"
    s = np.where(signs[B] < 0, -1.0, 1.0) if exact else np.ones(len(B))
    pos, neg = s > 0, s < 0
    if problem.zero_mean and not neg.any():
        raise ValueError("no negative vertex: the integral cannot vanish")
    if problem.zero_mean and budget:
        if not pos.any():
            raise ValueError("no positive vertex but y: the budget cannot bind")
        rows = [np.where(pos, w[B], 0.0), np.where(neg, w[B], 0.0)]
        values = [problem.t / 2 - w[y], -problem.t / 2]
    elif problem.zero_mean:
        rows, values = [w[B]], [-w[y]]
    elif budget:
        rows, values = [w[B] * s], [problem.t - w[y]]
    else:
        rows, values = [], []
    f = np.zeros(n)
    f[y] = 1.0
    if len(B) == 0:
        if rows:
            raise ValueError("no vertex to carry the constraints")
        return f, 0.0, 0.0
    LB = L[:, B]
    ly = L[:, [y]]
    R = np.unique(np.concatenate([LB.indices, ly.indices]))
    row_scale = 1.0 / np.sqrt(w[R])
    M = sp.diags(row_scale) @ LB[R]
    col = np.sqrt(np.asarray(M.multiply(M).sum(axis=0)).ravel())
    col[col == 0] = 1.0
    M = (M @ sp.diags(1.0 / col)).tocsc()
    nb, nr, k = len(B), len(R), len(rows)
    blocks = [[None, M.T], [M, -sp.identity(nr)]]
    if k:
        C = sp.csr_matrix(np.array(rows) / col)
        blocks = [blocks[0] + [C.T], blocks[1] + [None], [C, None, None]]
    K = sp.bmat(blocks, format="csc")
    rhs = np.concatenate([np.zeros(nb), -row_scale * ly[R].toarray().ravel(),
                          np.asarray(values, float)])
    lu = spla.splu(K, permc_spec="COLAMD", diag_pivot_thresh=1.0)
    z = lu.solve(rhs)
    for _ in range(REFINEMENT_STEPS):
        z = z + lu.solve(rhs - K @ z)
    if not np.all(np.isfinite(z)):
        raise ValueError("non-finite solution")
    f[B] = z[:nb] / col
    # stationarity (w g / 2)_B = -C' m: g = -2 m_k on the vertices of row k
    m = 2.0 * z[nb + nr:]
    if problem.zero_mean and budget:
        return f, float(m[0]), float(-m[1])
    if problem.zero_mean:
        return f, float(m[0]), float(-m[0])        # lam = 0: alpha = mu = -beta
    lam = float(m[0]) if budget else 0.0
    return f, lam, lam


def feasible_start(problem, f0=None) -> np.ndarray:
    """A feasible point near ``f0`` (e.g. an interior-point answer): ``f_y = 1``, values of at most
    :data:`msk.certificate.SUPPORT_TOL` zeroed, the positive and negative parts scaled to meet the
    integral (B_t) and the budget. Without a usable ``f0``: ``e_y`` for P_t, and for B_t
    ``e_y - (w_y / w_j) e_j`` with j the neighbour of y of largest area."""
    w, y, t, n = problem.w, problem.y, problem.t, problem.n
    f = np.zeros(n) if f0 is None or not np.all(np.isfinite(f0)) else np.array(f0, float)
    f[np.abs(f) <= SUPPORT_TOL] = 0.0
    if problem.formulation == "nonneg":
        f = np.maximum(f, 0.0)
    f[y] = 0.0
    plus, minus = np.maximum(f, 0.0), np.maximum(-f, 0.0)
    if problem.zero_mean:
        if not float(w @ minus) > 0:
            j = problem.L[:, [y]].indices
            j = j[j != y]
            j = int(j[np.argmax(w[j])])
            f = np.zeros(n)
            f[y], f[j] = 1.0, -w[y] / w[j]
            return f
        positive = min(float(w @ plus), problem.t / 2 - w[y])
        plus = plus * (positive / float(w @ plus)) if positive > 0 else 0.0 * plus
        minus = minus * ((w[y] + positive) / float(w @ minus))
        f = plus - minus
    else:
        mass = float(w @ (plus + minus))
        if mass > t - w[y]:
            f = f * ((t - w[y]) / mass)
    f[y] = 1.0
    return f


def descent(problem, f0=None, *, max_iter: int = 500):
    """The kernel of ``problem`` by a primal active-set method from :func:`feasible_start` (f0).

    Every iterate is feasible and the objective never increases. A step goes to the minimiser on
    the working support (:func:`equality_solve`, with the budget row while it binds) or stops where
    a vertex reaches zero (it leaves the support) or where the budget fills (it binds from then on).
    At the minimiser on the support a budget with a negative multiplier is freed; else the vertex
    off the support that breaks the dual condition (``-alpha <= g <= beta``; ``g + lam >= 0`` for
    the nonneg form) by the most, in units of its diagonal ``H_ii`` of the per-area Hessian, joins
    with the sign of its violation; with none, the point is the kernel.

    Parameters
    ----------
    problem : whole-mesh :class:`msk.qp.Problem`
    f0 : (n,) or None, a point to start near (its support, signs and values)
    max_iter : steps before giving up

    Returns
    -------
    f : (n,) the kernel, or None if it was not reached
    info : dict of method, iterations, support size, whether the budget binds
    """
    L, w, y, t = problem.L, problem.w, problem.y, problem.t
    exact = problem.formulation == "exact"
    f = feasible_start(problem, f0)
    active = f != 0
    s = np.where(f < 0, -1.0, 1.0)
    binding = bool(w @ np.abs(f) >= t * (1 - 1e-12))
    absolute = abs(L)
    diagonal = 2.0 * np.asarray(L.multiply(L).T @ (1.0 / w)).ravel() / w
    info = {"method": "descent", "iterations": 0}
    for iteration in range(1, max_iter + 1):
        info = {"method": "descent", "iterations": iteration, "support": int(active.sum()),
                "budget_binding": binding}
        try:
            target, alpha, beta = equality_solve(problem, active, s, budget=binding)
        except (ValueError, RuntimeError, np.linalg.LinAlgError):
            return None, info | {"converged": False}
        d = target - f
        # the longest step in [0, 1] that keeps every sign and the budget
        step, block = 1.0, None
        moving = np.flatnonzero(active & (s * d < 0))
        moving = moving[moving != y]
        if len(moving):
            ratios = (s[moving] * f[moving]) / (-s[moving] * d[moving])
            j = int(np.argmin(ratios))
            if ratios[j] < step:
                step, block = max(float(ratios[j]), 0.0), int(moving[j])
        if not binding:
            used, slope = float(w @ (s * f * active)), float(w @ (s * d * active))
            if slope > 0 and (t - used) / slope < step:
                step, block = max((t - used) / slope, 0.0), "budget"
        if block is None:
            f = target
        else:
            f = f + step * d
            f[y] = 1.0
        if block == "budget":
            binding = True
            continue
        if block is not None:
            f[block] = 0.0
            active[block] = False
            continue
        lam = (alpha + beta) / 2 if problem.zero_mean else alpha
        if binding and lam < 0:
            binding = False
            continue
        g = gradient(L, w, f)
        level = np.abs(f) + SUPPORT_TOL * np.abs(f).max()
        noise = NOISE * np.finfo(float).eps * 2.0 * (absolute @ ((absolute @ level) / w)) / w
        below = np.where(~active, -alpha - g - noise, 0.0)               # joins with sign +1
        above = np.where(~active & exact, g - beta - noise, 0.0)         # joins with sign -1
        worst = np.maximum(below, above) / diagonal
        j = int(np.argmax(worst))
        if not worst[j] > 0:
            return f, info
        active[j] = True
        s[j] = 1.0 if below[j] >= above[j] else -1.0
    return None, info | {"converged": False}

"""KKT certificate of a kernel, computed from the values alone (independently of any solver).

With ``Q = L W^-1 L`` and the per-area gradient ``g = 2 Q f / w``, a minimiser satisfies, for every
vertex i other than y, with multipliers ``lam >= 0`` (L1 budget) and ``mu`` (integral, B_t only)::

    exact form:   f_i != 0  ->  g_i + mu + lam sign(f_i) = 0,    f_i = 0  ->  |g_i + mu| <= lam
    nonneg form:  f_i >  0  ->  g_i + mu + lam = 0,              f_i = 0  ->   g_i + mu + lam >= 0

plus ``f_y = 1``, ``w' f = 0`` (B_t), ``sum w|f| <= t`` (or ``w' f <= t``, ``f >= 0``), and
``lam (t - sum w|f|) = 0``. The multipliers are fitted by least squares on the support. The
stationarity and sign conditions are measured together by the proximal-gradient residual
``|f - prox(f - (g + mu)/c)|`` with ``c`` the size of ``g`` on the support: it vanishes exactly at
a KKT point and needs no guess of which tiny values are zeros.

On a badly shaped mesh (slivers, tiny vertex areas) the fourth-order operator amplifies the last
digits of any computed kernel into large residuals next to the slivers, which would refuse answers
as exact as the mesh allows. So the multipliers are fitted with each vertex weighted by the size of
the terms of its gradient, and the certificate's ``accuracy`` divides the residual at each vertex by
its amplification ``a_i = max(1, (|H| |f|~ + lam + |mu|)_i / c)``, ``|H| = 2 W^-1 |L| W^-1 |L|``,
``|f|~ = |f| + SUPPORT_TOL max|f|``: the residual a relative change of the values (values below the
support threshold counted at it) and multipliers by one unit could make there. On a
well-shaped mesh ``a = 1`` and the accuracy is the residual; next to a sliver it is the relative
perturbation of the values that accounts for the residual. A kernel passes when its feasibility
residuals (f_y = 1, integral, budget, complementarity) and its accuracy are below
:data:`TOLERANCE`.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from msk.quality import stiffness

SUPPORT_TOL = 1e-7      # |f_i| above this (kernels are 1 at y) counts as support
TOLERANCE = 1e-5        # largest relative residual (feasibility) and accuracy a certified kernel may have


@dataclass(frozen=True)
class Certificate:
    """Residuals of the KKT conditions (all dimensionless, relative) and the fitted multipliers."""

    center: float           # |f_y - 1|
    integral: float         # |w' f| / sum(w |f|)   (B_t; 0 for P_t)
    budget: float           # max(0, sum w|f| - t) / t
    stationarity: float     # proximal-gradient residual on the support
    dual: float             # proximal-gradient residual off the support
    complementarity: float  # lam-weighted budget slack
    lam: float              # multiplier of the L1 budget, per unit area (>= 0)
    mu: float               # multiplier of the integral constraint (0 for P_t)
    budget_active: bool
    passed: bool
    accuracy: float = 0.0   # the residual in units of its amplification (see the module's text)
    stiffness: float = 0.0  # the mesh's conditioning: max (W^-1 L)_ii * Area

    @property
    def worst(self) -> float:
        """The largest of the feasibility residuals and the accuracy (dimensionless): the kernel
        passes when it is within the tolerance. ``stationarity`` and ``dual`` are the optimality
        residuals before they are divided by their amplification."""
        return max(self.center, self.integral, self.budget, self.complementarity, self.accuracy)

    @property
    def amplified(self) -> bool:
        """True where the optimality residual passes only in units of its amplification (next
        to slivers): the values are then as exact as the mesh allows, not to the tolerance."""
        return max(self.stationarity, self.dual) > TOLERANCE

    def as_dict(self) -> dict:
        return asdict(self) | {"worst": self.worst, "amplified": self.amplified}


def gradient(L, w, f) -> np.ndarray:
    """(n,) per-area gradient ``2 W^-1 L W^-1 L f`` of the objective ``f' L W^-1 L f``.

    ``L`` (n, n) sparse, ``w`` (n,) vertex areas, ``f`` (n,); units of ``f`` per area^2.
    """
    return 2.0 * (L @ ((L @ f) / w)) / w


def _multipliers(f, g, spread, others, zero_mean: bool, formulation: str,
                 unit: float) -> tuple[float, float]:
    """Weighted least-squares fit of (lam >= 0, mu) to g_i = -mu - lam sign(f_i) on the clear
    support (values above 1e-4 ``unit``, else above SUPPORT_TOL ``unit``), each equation divided by
    ``spread_i``, the size of the terms that make up ``g_i`` (so that a vertex whose gradient is
    mostly rounding, next to a sliver, does not set them)."""
    for threshold in (1e-4 * unit, SUPPORT_TOL * unit):
        support = others & (np.abs(f) > threshold)
        if support.sum() >= 2:
            break
    if not support.any():
        return 0.0, 0.0
    weight = 1.0 / spread[support]
    s = np.sign(f[support]) if formulation == "exact" else np.ones(support.sum())
    gs = g[support] * weight
    if not zero_mean:
        return max(-float((s * weight) @ gs) / float((s * weight) @ (s * weight)), 0.0), 0.0
    coef = np.linalg.lstsq(np.column_stack([-s * weight, -weight]), gs, rcond=None)[0]
    if coef[0] < 0:
        return 0.0, -float(weight @ gs) / float(weight @ weight)
    return float(coef[0]), float(coef[1])


def certify(L, w, y: int, t: float, f, *, zero_mean: bool, formulation: str,
            tolerance: float = TOLERANCE) -> Certificate:
    """Check the KKT conditions of the whole-mesh problem at ``f``.

    Parameters
    ----------
    L : (n, n) sparse cotangent Laplacian
    w : (n,) vertex areas
    y : vertex index of the centre
    t : L1 budget (absolute, units of area)
    f : (n,) candidate kernel
    zero_mean : True for B_t
    formulation : "exact" or "nonneg"
    """
    f = np.asarray(f, dtype=np.float64)
    w = np.asarray(w, dtype=np.float64)
    mass = float(np.abs(f) @ w)
    g = gradient(L, w, f)
    absolute_L = abs(L)
    # |H| (|f| + SUPPORT_TOL max|f|): the size of the terms of g, with values below the support
    # threshold (zeros to a solver) counted at that threshold
    level = np.abs(f) + SUPPORT_TOL * np.abs(f).max()
    spread = 2.0 * (absolute_L @ ((absolute_L @ level) / w)) / w
    others = np.ones(len(f), bool)
    others[y] = False
    # the values off y are at most 1 (a kernel's peak is at y) but far less where the budget left
    # after y is tiny (t near t_min at a vertex of tiny area: values of 1e-10 there are the kernel,
    # not rounding): the support is read relative to the largest of them
    unit = min(float(np.abs(f[others]).max()), 1.0) if others.any() else 1.0
    support = others & (np.abs(f) > SUPPORT_TOL * unit)
    lam, mu = _multipliers(f, g, np.maximum(spread, np.finfo(float).tiny), others, zero_mean,
                           formulation, unit)
    # g has units 1/area^2; 1/Area^2 is its size for a smooth function spread over the whole
    # domain, the floor that keeps the residual meaningful when the budget is inactive (lam = 0)
    floor = 1.0 / float(w.sum()) ** 2
    size = max(float(np.abs(g[support]).max()) if support.any() else 0.0, abs(lam), abs(mu), floor)

    # proximal-gradient (natural) residual with step 1/size: zero exactly at a KKT point
    z = f - (g + mu) / size
    if formulation == "exact":
        prox = np.sign(z) * np.maximum(np.abs(z) - lam / size, 0.0)
    else:
        prox = np.maximum(z - lam / size, 0.0)
    residual = np.abs(f - prox)
    stationarity = float(residual[support].max()) if support.any() else 0.0
    zero = others & ~support
    dual = float(residual[zero].max()) if zero.any() else 0.0
    # the residual a relative change of the values and multipliers by one unit could make: where
    # it exceeds one (next to slivers), the residual is measured in units of it
    amplification = np.maximum((spread + lam + abs(mu)) / size, 1.0)
    accuracy = float((residual / amplification)[others].max()) if others.any() else 0.0

    budget_used = mass if formulation == "exact" else float(w @ f)
    slack = max(t - budget_used, 0.0) / t
    budget_active = lam > 1e-6 * size
    complementarity = slack * lam / size
    cert = Certificate(
        center=abs(f[y] - 1.0),
        integral=abs(float(w @ f)) / mass if zero_mean and mass > 0 else 0.0,
        budget=max(budget_used - t, 0.0) / t,
        stationarity=stationarity, dual=dual, complementarity=complementarity,
        lam=lam, mu=mu, budget_active=bool(budget_active), passed=False, accuracy=accuracy,
        stiffness=stiffness(L, w))
    return Certificate(**(asdict(cert) | {"passed": bool(cert.worst <= tolerance)}))


def certify_problem(problem, f) -> Certificate:
    """:func:`certify` for a :class:`msk.qp.Problem`; a non-finite ``f`` fails (as zeros would)."""
    if not np.all(np.isfinite(f)):
        f = np.zeros(problem.n)
    return certify(problem.L, problem.w, problem.y, problem.t, f,
                   zero_mean=problem.zero_mean, formulation=problem.formulation)

"""The multiscale kernels P_t and B_t (Rustamov 2011, Sections 3 to 5) and their t_max.

``prebiharmonic_kernel(mesh, y, scale=...)`` and ``biharmonic_kernel(mesh, y, scale=...)`` solve::

    min ||W^-1/2 L f||^2  s.t.  sum_i w_i |f_i| <= t,  f_y = 1        (P_t)
                                ... and sum_i w_i f_i = 0             (B_t)

``scale = t / t_max`` with ``t_max = Area`` for P_t and ``t_max(y) = sum w|G(., y)| / G(y, y)``
for B_t. Every kernel returned passes its KKT certificate (:mod:`msk.certificate`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from msk import kkt, local, qp
from msk.certificate import SUPPORT_TOL, Certificate, certify_problem
from msk.checks import check_kind, check_vertex
from msk.errors import KernelError, SolverError
from msk.factor import SupportFactor
from msk.spectral import global_biharmonic_kernel

FORMULATIONS = ("nonneg", "exact")
FALLBACK = "clarabel"
DESCENT_STEPS = 200     # steps of msk.kkt.descent before a kernel falls to the next solver


@dataclass(frozen=True)
class Kernel:
    """A kernel column K_t(., y) and what produced it.

    Attributes
    ----------
    values : (n,) float64
        The kernel at every vertex (dimensionless), 1 at ``y``.
    kind : str
        "prebiharmonic" (P_t) or "biharmonic" (B_t).
    y : int
        Vertex index of the centre.
    t : float
        L1 budget ``sum_i w_i |f_i|`` (units of area).
    scale : float
        ``t / t_max`` (dimensionless; >= 1 gives the limit kernel).
    t_max : float
        The budget at which the L1 constraint stops binding (units of area; see :func:`tmax`).
    solver : str
        What produced ``values``: a name of :data:`msk.qp.SOLVERS` (with "+polish" when active-set
        steps finished it, "+descent" when that solver's answer failed and :func:`msk.kkt.descent`
        found the kernel), "local" (:mod:`msk.local`) or "limit" (the closed form at scale >= 1).
    formulation : str
        "nonneg" (the paper's f >= 0 form of P_t) or "exact" (the |f| form; always for B_t).
    seconds : float
        Wall time of the solve, every attempt included (s).
    certificate : Certificate
        KKT residuals of the whole-mesh problem at ``values`` (:mod:`msk.certificate`).
    attempts : list of dict
        One dict per solve tried (solver or method, status or iterations, seconds, worst residual);
        empty for the limit kernel.
    """

    values: np.ndarray
    kind: str
    y: int
    t: float
    scale: float
    t_max: float
    solver: str
    formulation: str
    seconds: float
    certificate: Certificate
    attempts: list = field(default_factory=list)

    @property
    def is_limit(self) -> bool:
        """True when t >= t_max: the kernel is the limit (1 for P_t, G/G(y,y) for B_t)."""
        return self.scale >= 1.0

    @property
    def support(self) -> np.ndarray:
        """(n,) bool: vertices where the kernel is nonzero (|value| above solver precision)."""
        return np.abs(self.values) > SUPPORT_TOL


def tmax(mesh, y: int, kind: str) -> float:
    """The scale at which the L1 budget stops binding: Area for P_t, sum w|G(.,y)|/G(y,y) for B_t.

    Examples
    --------
    >>> import msk
    >>> mesh = msk.patch(11)
    >>> msk.tmax(mesh, 60, "prebiharmonic") == mesh.area
    True
    >>> msk.tmax(mesh, 60, "biharmonic") == msk.global_biharmonic_kernel(mesh, 60).t_max
    True
    """
    check_kind(kind)
    check_vertex(y, mesh.n_vertices)
    if kind == "prebiharmonic":
        return float(mesh.area)

    return global_biharmonic_kernel(mesh, y).t_max


def tmin(mesh, y: int, kind: str) -> float:
    """Smallest feasible budget: w_y for P_t (f = e_y), 2 w_y for B_t (the rest must carry -w_y)."""
    return (1.0 if kind == "prebiharmonic" else 2.0) * float(mesh.vertex_areas[y])


def prebiharmonic_kernel(mesh, y: int, *, scale=None, t=None, solver: str = "auto",
                         formulation: str = "nonneg") -> Kernel:
    """The multiscale pre-biharmonic kernel P_t(., y).

    Parameters
    ----------
    mesh : Mesh (or any domain with ``laplacian``, ``vertex_areas``, ``area``)
    y : int, vertex index
    scale, t : exactly one; ``scale = t / Area``
    solver : "auto" or one of :data:`msk.qp.SOLVERS`
    formulation : "nonneg" (the paper's f >= 0 form) or "exact" (the |f| form)

    Examples
    --------
    >>> import numpy as np, msk
    >>> mesh = msk.patch(11)
    >>> P = msk.prebiharmonic_kernel(mesh, 60, scale=0.1)
    >>> round(float(P.values[60]), 9), P.certificate.passed, bool((P.values > -1e-9).all())
    (1.0, True, True)
    >>> round(float(mesh.vertex_areas @ np.abs(P.values)), 6)   # the budget t = 0.1 Area, used up
    0.1
    """
    return kernel(mesh, y, "prebiharmonic", scale=scale, t=t, solver=solver,
                  formulation=formulation)


def biharmonic_kernel(mesh, y: int, *, scale=None, t=None, solver: str = "auto") -> Kernel:
    """The multiscale biharmonic kernel B_t(., y); ``scale = t / t_max(y)``. See
    :func:`prebiharmonic_kernel`.

    Examples
    --------
    >>> import msk
    >>> mesh = msk.patch(11)
    >>> B = msk.biharmonic_kernel(mesh, 60, scale=0.2)
    >>> round(float(B.values[60]), 9), B.certificate.passed
    (1.0, True)
    >>> abs(float(mesh.vertex_areas @ B.values)) < 1e-9            # zero mean
    True
    """
    return kernel(mesh, y, "biharmonic", scale=scale, t=t, solver=solver, formulation="exact")


def kernel(mesh, y: int, kind: str, *, scale=None, t=None, solver: str = "auto",
           formulation: str = "nonneg", t_max: float | None = None) -> Kernel:
    """P_t or B_t by ``kind``; see :func:`prebiharmonic_kernel`.

    ``t_max`` may pass a precomputed ``tmax(mesh, y, kind)`` to skip its solve.

    Examples
    --------
    >>> import msk
    >>> K = msk.kernel(msk.patch(11), 60, "prebiharmonic", scale=1.0)   # t = t_max: the limit
    >>> K.solver, K.is_limit, bool((K.values == 1).all())
    ('limit', True, True)
    """
    check_kind(kind)
    y = check_vertex(y, mesh.n_vertices)
    if kind == "biharmonic":
        formulation = "exact"
    if formulation not in FORMULATIONS:
        raise KernelError(f"unknown formulation {formulation!r}; choose one of {FORMULATIONS}")
    if (scale is None) == (t is None):
        raise KernelError("give exactly one of scale (t / t_max) and t (absolute budget)")
    if t_max is None:
        t_max = tmax(mesh, y, kind)
    if t is None:
        if not scale > 0:
            raise KernelError(f"scale must be > 0 (scale = t / t_max), got {scale}")
        t = float(scale) * t_max
    t = float(t)
    lowest = tmin(mesh, y, kind)
    if not t >= lowest:
        raise KernelError(f"t = {t:.6g} is below the smallest feasible budget {lowest:.6g} for "
                          f"{kind} at vertex {y} (scale {lowest / t_max:.3g}); valid t >= {lowest:.6g}")
    scale = t / t_max
    if solver == "auto":
        return _auto(mesh, y, kind, t, t_max, formulation)
    if solver not in qp.SOLVERS:
        raise KernelError(f"unknown solver {solver!r}; choose one of auto, {', '.join(qp.SOLVERS)}")
    problem = qp.kernel_problem(mesh, y, kind, t, formulation)
    return _certified_solve(problem, mesh, kind, scale, t_max, solver)


def _auto(mesh, y, kind, t, t_max, formulation, start: Kernel | None = None,
          factor=None) -> Kernel:
    """``solver="auto"``: the closed form for t >= t_max, else the local solver of
    :mod:`msk.local` (warm-started from ``start``, a kernel of the same centre, and solving with
    ``factor``, a :class:`msk.factor.SupportFactor` of the mesh, if given), else Clarabel on the
    whole mesh (with the faster factoriser for its mesh, :func:`msk.qp.clarabel_for`)."""

    scale = t / t_max
    if scale >= 1.0:
        return _limit_kernel(mesh, y, kind, t, t_max, formulation)
    problem = qp.kernel_problem(mesh, y, kind, t, formulation)
    found = local.solve(mesh, problem, None if start is None else start.values,
                        None if start is None else start.t, factor)
    if found.f is None:
        return _certified_solve(problem, mesh, kind, scale, t_max, qp.clarabel_for(problem.L),
                                tried=found.attempts)
    return Kernel(values=found.f, kind=kind, y=y, t=t, scale=scale, t_max=t_max, solver="local",
                  formulation=formulation, seconds=found.seconds, certificate=found.certificate,
                  attempts=found.attempts)


def _certified_solve(problem: qp.Problem, mesh, kind, scale, t_max, solver, tried=()) -> Kernel:
    """Solve; on a failed certificate polish, then (once) descend from the smallest-budget kernel
    (:func:`_descend`), then retry tighter, then with Clarabel, then with Clarabel through cvxpy;
    else raise SolverError. ``tried``: the attempts made before (the local solver's), kept first in
    the kernel's attempts and counted in its seconds."""
    attempts = list(tried)
    descended = False
    plan = [(solver, False), (solver, True)]
    if solver != FALLBACK:
        plan.append((FALLBACK, True))
    if solver != "cvxpy:CLARABEL":  # cvxpy's own canonical form, which Clarabel sometimes takes better
        plan.append(("cvxpy:CLARABEL", True))
    for name, tight in plan:
        sol = qp.solve(problem, name, tight=tight)
        cert = certify_problem(problem, sol.f)
        attempts.append({"solver": name, "tight": tight, "status": sol.status,
                         "seconds": sol.seconds, "worst_residual": cert.worst,
                         "warnings": list(sol.warnings)})
        if cert.passed:
            return Kernel(values=sol.f, kind=kind, y=problem.y, t=problem.t, scale=scale,
                          t_max=t_max, solver=name, formulation=problem.formulation,
                          seconds=sum(a["seconds"] for a in attempts), certificate=cert,
                          attempts=attempts)
        polished = _polish(problem, sol.f)
        if polished is None and not descended:
            descended = True
            polished = _descend(problem, attempts)
        if polished is not None:
            f, cert, info = polished
            attempts.append(info | {"worst_residual": cert.worst})
            return Kernel(values=f, kind=kind, y=problem.y, t=problem.t, scale=scale,
                          t_max=t_max, solver=f"{name}+{info['method']}",
                          formulation=problem.formulation,
                          seconds=sum(a["seconds"] for a in attempts), certificate=cert,
                          attempts=attempts)
    raise SolverError(f"no solver certified {kind} at vertex {problem.y}, t = {problem.t:.6g}: "
                      + "; ".join(f"{a['solver']}{' (tight)' if a['tight'] else ''}: status "
                                  f"{a['status']}, worst KKT residual {a['worst_residual']:.2e}"
                                  for a in attempts if "solver" in a))


def _polish(problem: qp.Problem, f):
    """Active-set steps from a near-solution ``f`` (its support and signs): exact to rounding.

    An interior-point answer that misses the certificate narrowly has the right support up to a
    few vertices; from there the active set needs two to five steps. Returns ``(f, certificate,
    info)`` or None if ``f`` is not finite or the steps do not certify.
    """

    if not np.all(np.isfinite(f)):
        return None
    support = np.abs(f) > SUPPORT_TOL
    support[problem.y] = True
    polished, _, info = local.active_set(problem, support, np.sign(f), patience=5, max_iter=10)
    if polished is None:
        return None
    cert = certify_problem(problem, polished)
    return (polished, cert, info | {"method": "polish"}) if cert.passed else None


def _descend(problem: qp.Problem, attempts: list):
    """The kernel by :func:`msk.kkt.descent` from the smallest-budget kernel; ``(f, certificate,
    info)`` if it certifies, else None (and the try is added to ``attempts``).

    Next to a needle at budgets below about twice the area of its two vertices, the budget keeps
    the needle's edge stretched: the objective (4e20 on the icosphere with a needle of 1e-9) is
    dominated by that one edge, and what decides the kernel away from the needle is 1e-10 of it,
    which no interior-point answer resolves (Clarabel stops with InsufficientProgress, SCS calls
    the problem infeasible) and the LDL' of Q = L W^-1 L in the polish loses entirely. The supports
    there are a few vertices, which the primal active set on the unsquared system reaches in under
    ten steps (tests/test_hard_meshes.py, test_kernel_near_tmin_next_to_a_needle);
    :data:`DESCENT_STEPS` bounds its cost where the support is large (one vertex joins per step).
    """
    start = time.perf_counter()
    f, info = kkt.descent(problem, max_iter=DESCENT_STEPS)
    info = info | {"seconds": time.perf_counter() - start}
    cert = certify_problem(problem, f) if f is not None else None
    if cert is not None and cert.passed:
        return f, cert, info
    attempts.append({"solver": "descent", "tight": False,
                     "status": "no fixed point" if cert is None else "not certified",
                     "seconds": info["seconds"],
                     "worst_residual": np.inf if cert is None else cert.worst, "warnings": []} | info)
    return None


def _limit_kernel(mesh, y, kind, t, t_max, formulation) -> Kernel:
    """Closed form for t >= t_max (C3, C4): P_t = 1, B_t = G(., y) / G(y, y)."""
    start = time.perf_counter()
    if kind == "prebiharmonic":
        values = np.ones(mesh.n_vertices)
    else:

        values = global_biharmonic_kernel(mesh, y).limit
    seconds = time.perf_counter() - start
    problem = qp.kernel_problem(mesh, y, kind, t, formulation)
    cert = certify_problem(problem, values)
    return Kernel(values=values, kind=kind, y=y, t=t, scale=t / t_max, t_max=t_max, solver="limit",
                  formulation=formulation, seconds=seconds, certificate=cert)


def kernels(mesh, ys, scales, kind: str, *, solver: str = "auto", formulation: str = "nonneg",
            n_jobs: int = 2, progress: bool = True) -> list[list[Kernel]]:
    """A family of kernels: every centre in ``ys`` at every scale in ``scales``.

    t_max is computed once per centre (one factorisation for all of them). Each centre is one task
    of a process pool of ``n_jobs`` workers, kept across the centres; with ``solver="auto"`` its
    scales are solved in increasing order, each warm-started from the previous kernel's support.
    Returns ``result[i][j]`` = kernel at ``ys[i]``, ``scales[j]``.

    Examples
    --------
    >>> import msk
    >>> family = msk.kernels(msk.patch(11), [0, 60], [0.1, 0.5], "prebiharmonic", n_jobs=1,
    ...                      progress=False)
    >>> [[(k.y, k.scale, round(float(k.values[k.y]), 9)) for k in row] for row in family]
    [[(0, 0.1, 1.0), (0, 0.5, 1.0)], [(60, 0.1, 1.0), (60, 0.5, 1.0)]]
    """
    from concurrent.futures import ProcessPoolExecutor

    from tqdm.auto import tqdm

    ys = [check_vertex(y, mesh.n_vertices) for y in ys]
    scales = [float(s) for s in scales]
    tasks = [(y, scales, tmax(mesh, y, kind)) for y in ys]
    options = {"kind": kind, "solver": solver, "formulation": formulation}
    bar = tqdm(total=len(ys) * len(scales), disable=not progress, desc=f"{kind} kernels",
               unit="kernel")
    result = []
    if n_jobs <= 1 or len(tasks) == 1:
        for task in tasks:
            result.append(_family_member(mesh, task, options))
            bar.update(len(scales))
    else:
        with ProcessPoolExecutor(n_jobs) as pool:
            futures = [pool.submit(_family_member, mesh, task, options) for task in tasks]
            for future in futures:
                result.append(future.result())
                bar.update(len(scales))
    bar.close()
    return result


def _family_member(mesh, task, options) -> list[Kernel]:
    """The kernels of one centre at ``scales``, in their given order; with ``solver="auto"``
    solved by increasing scale, each starting from the previous one, with one
    :class:`msk.factor.SupportFactor` for all."""
    y, scales, t_max = task
    if options["solver"] != "auto":
        return [kernel(mesh, y, options["kind"], scale=s, solver=options["solver"],
                       formulation=options["formulation"], t_max=t_max) for s in scales]
    order = sorted(range(len(scales)), key=scales.__getitem__)
    # the smallest scale by kernel(), which checks the request (scales above it are then valid)
    previous = kernel(mesh, y, options["kind"], scale=scales[order[0]],
                      formulation=options["formulation"], t_max=t_max)
    done = {order[0]: previous}
    factor = SupportFactor(mesh.laplacian, mesh.vertex_areas)
    for j in order[1:]:
        done[j] = previous = _auto(mesh, y, previous.kind, scales[j] * t_max, t_max,
                                   previous.formulation, previous, factor)
    return [done[j] for j in range(len(scales))]

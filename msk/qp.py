"""The kernel problems as quadratic programs, and the solvers that take them (Section 5).

With ``r = L f`` and, for the |f| form, ``h >= |f|``::

    min  r' W^-1 r   s.t.  L f - r = 0,  f_y = 1,  [w' f = 0 for B],
         exact:   w' h <= t,  f + h >= 0,  h - f >= 0
         nonneg:  w' f <= t,  f >= 0            (the paper's form for P_t)

Areas are divided by their mean before solving (``w~ = w / mean(w)``, ``t~ = t / mean(w)``): the
minimiser is unchanged and the solvers see numbers of order one.
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from msk.errors import KernelError

SOLVERS = ("clarabel", "clarabel-faer", "osqp", "cvxpy:CLARABEL", "cvxpy:OSQP", "cvxpy:SCS",
           "cvxpy:MOSEK")
# Clarabel's faer (supernodal) factoriser against its QDLDL (benchmarks/bench_factorisers.py): faer
# costs about the same per vertex on every mesh, QDLDL in proportion to the fill of the factor, so
# faer pays from FAER_FROM vertices on, and there only where the LDL' of the mesh graph costs at
# least FAER_FILL flops per vertex (whole solves of B_t at t_max/16: the 28K bunny 6.9K, faer 2.1x
# faster; the subdivided human 2.0K, QDLDL 1.55x faster)
FAER_FROM = 16_000
FAER_FILL = 3_500


@dataclass(frozen=True)
class Problem:
    """One kernel problem on a domain.

    Attributes
    ----------
    L : (n, n) sparse cotangent Laplacian
    w : (n,) vertex areas (units of area)
    y : vertex index of the centre
    t : L1 budget (units of area)
    zero_mean : True for B_t (adds w' f = 0)
    formulation : "exact" (|f|) or "nonneg" (f >= 0)
    """

    L: sp.csc_matrix
    w: np.ndarray
    y: int
    t: float
    zero_mean: bool
    formulation: str

    @property
    def n(self) -> int:
        """Number of vertices."""
        return len(self.w)

    def normalised(self) -> tuple[np.ndarray, float]:
        """``(w / mean(w), t / mean(w))``: the areas (n,) and budget in units of the mean area."""
        unit = self.w.mean()
        return self.w / unit, self.t / unit


def kernel_problem(domain, y: int, kind: str, t: float, formulation: str = "nonneg") -> Problem:
    """The problem of the kernel ``kind`` ("prebiharmonic" or "biharmonic") at vertex ``y`` with
    budget ``t`` on ``domain`` (any :class:`msk.domain.Domain`); B_t is always in the exact form."""
    return Problem(L=domain.laplacian, w=np.asarray(domain.vertex_areas), y=y, t=t,
                   zero_mean=kind == "biharmonic",
                   formulation="exact" if kind == "biharmonic" else formulation)


@dataclass(frozen=True)
class Solution:
    """A solver's answer: ``f`` (n,) (nan where the solver failed), its status string, wall
    ``seconds``, the ``settings`` used and the ``warnings`` it issued (their messages)."""

    f: np.ndarray
    status: str
    seconds: float
    settings: dict
    warnings: tuple = ()


def _standard_form(p: Problem):
    """``min 1/2 x'Px  s.t.  A_eq x = b_eq,  A_in x <= b_in`` over x = [f, r(, h)]."""
    n, L = p.n, p.L.tocsc()
    w, t = p.normalised()
    I = sp.identity(n, format="csc")
    Z = sp.csc_matrix((n, n))
    nv = 3 if p.formulation == "exact" else 2
    blocks = [sp.csc_matrix((n, n))] * nv
    blocks[1] = sp.diags(2.0 / w, format="csc")
    P = sp.block_diag(blocks, format="csc")

    e_y = sp.csc_matrix(([1.0], ([0], [p.y])), shape=(1, n))
    eq = [sp.hstack([L, -I] + [Z] * (nv - 2)), sp.hstack([e_y] + [sp.csc_matrix((1, n))] * (nv - 1))]
    b_eq = [np.zeros(n), [1.0]]
    if p.zero_mean:
        eq.append(sp.hstack([sp.csc_matrix(w[None, :])] + [sp.csc_matrix((1, n))] * (nv - 1)))
        b_eq.append([0.0])
    row = sp.csc_matrix(w[None, :])
    if p.formulation == "exact":
        ineq = [sp.hstack([sp.csc_matrix((1, n)), sp.csc_matrix((1, n)), row]),
                sp.hstack([-I, Z, -I]), sp.hstack([I, Z, -I])]
        b_in = [[t], np.zeros(n), np.zeros(n)]
    else:
        ineq = [sp.hstack([row, sp.csc_matrix((1, n))]), sp.hstack([-I, Z])]
        b_in = [[t], np.zeros(n)]
    A_eq, A_in = sp.vstack(eq, format="csc"), sp.vstack(ineq, format="csc")
    return P, A_eq, np.concatenate(b_eq), A_in, np.concatenate(b_in)


def solve(p: Problem, solver: str, *, tight: bool = False) -> Solution:
    """Solve ``p`` with ``solver`` (one of :data:`SOLVERS`); ``tight`` asks for stricter tolerances.

    "clarabel" is Clarabel with its QDLDL factoriser, "clarabel-faer" with its supernodal one (faer).
    The solver's warnings are returned in the solution, not shown; a solver that raises (cvxpy's
    SolverError on a badly conditioned problem) gives a solution of nan with status "failed: ...".
    """
    start = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            sol = _run(p, solver, tight)
        except KernelError:
            raise
        except (ArithmeticError, RuntimeError, ValueError) as exc:
            sol = _failed(p, exc, time.perf_counter() - start)
    messages = tuple(dict.fromkeys(str(w.message) for w in caught))
    return Solution(f=sol.f, status=sol.status, seconds=sol.seconds, settings=sol.settings,
                    warnings=messages)


def _run(p: Problem, solver: str, tight: bool) -> Solution:
    if solver in ("clarabel", "clarabel-faer"):
        return _clarabel(p, tight, "faer" if solver == "clarabel-faer" else "qdldl")
    if solver == "osqp":
        return _osqp(p, tight)
    if solver.startswith("cvxpy:"):
        return _cvxpy(p, solver.split(":", 1)[1], tight)
    raise KernelError(f"unknown solver {solver!r}; choose one of auto, {', '.join(SOLVERS)}")


def _failed(p: Problem, exc: Exception, seconds: float) -> Solution:
    """The solution of a solver that raised ``exc``: nan values, the error as its status."""
    return Solution(f=np.full(p.n, np.nan), status=f"failed: {type(exc).__name__}: {exc}",
                    seconds=seconds, settings={})


def clarabel_for(L: sp.spmatrix) -> str:
    """The faster Clarabel of :data:`SOLVERS` for a problem with Laplacian ``L`` (n, n): faer from
    :data:`FAER_FROM` vertices on where :func:`elimination_flops` reaches :data:`FAER_FILL`, else
    QDLDL."""
    if L.shape[0] < FAER_FROM:
        return "clarabel"
    return "clarabel-faer" if elimination_flops(L) >= FAER_FILL else "clarabel"


def elimination_flops(L: sp.spmatrix) -> float:
    """Flops per vertex of the LDL' of a matrix with the pattern of ``L`` (n, n), in SuperLU's
    minimum-degree order: the sum over the factor's columns of their squared lengths, over n.

    The matrix is the graph Laplacian of ``L``'s pattern plus the identity (positive definite, so
    the factorisation takes the diagonal pivots). About 0.5 s on 50K vertices."""
    from scipy.sparse.csgraph import laplacian
    from scipy.sparse.linalg import splu

    n = L.shape[0]
    graph = sp.csr_matrix(L, copy=True)
    graph.setdiag(0)
    graph.eliminate_zeros()
    graph.data[:] = 1.0
    M = sp.csc_matrix(laplacian(graph) + sp.identity(n))
    factor = splu(M, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                  options={"SymmetricMode": True})
    lengths = np.diff(factor.L.tocsc().indptr).astype(float)
    return float((lengths ** 2).sum() / n)


def _clarabel(p: Problem, tight: bool, factoriser: str) -> Solution:
    import clarabel

    P, A_eq, b_eq, A_in, b_in = _standard_form(p)
    A = sp.vstack([A_eq, A_in], format="csc")
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    tol = 1e-13 if tight else 1e-11
    settings.tol_gap_abs = settings.tol_gap_rel = settings.tol_feas = tol
    settings.tol_ktratio = 1e-8 if tight else 1e-7
    settings.max_iter = 400
    settings.max_threads = 1  # also keeps Clarabel usable in forked worker processes
    settings.direct_solve_method = factoriser
    cones = [clarabel.ZeroConeT(A_eq.shape[0]), clarabel.NonnegativeConeT(A_in.shape[0])]
    start = time.perf_counter()
    # Clarabel reads only the upper triangle of P, and needs CSC everywhere
    out = clarabel.DefaultSolver(sp.triu(P, format="csc"), np.zeros(P.shape[0]), A,
                                 np.concatenate([b_eq, b_in]), cones, settings).solve()
    seconds = time.perf_counter() - start
    return Solution(f=np.asarray(out.x[: p.n]), status=str(out.status).split(".")[-1],
                    seconds=seconds, settings={"tol": tol, "factoriser": factoriser})


def _osqp(p: Problem, tight: bool) -> Solution:
    import osqp

    P, A_eq, b_eq, A_in, b_in = _standard_form(p)
    A = sp.vstack([A_eq, A_in], format="csc")
    lower = np.concatenate([b_eq, np.full(len(b_in), -np.inf)])
    upper = np.concatenate([b_eq, b_in])
    eps = 1e-10 if tight else 1e-8
    solver = osqp.OSQP()
    solver.setup(sp.triu(P, format="csc"), np.zeros(P.shape[0]), A, lower, upper,
                 eps_abs=eps, eps_rel=eps, polishing=True, max_iter=200_000, verbose=False)
    start = time.perf_counter()
    out = solver.solve(raise_error=False)
    seconds = time.perf_counter() - start
    return Solution(f=np.asarray(out.x[: p.n]), status=str(out.info.status), seconds=seconds,
                    settings={"eps": eps})


def _cvxpy(p: Problem, name: str, tight: bool) -> Solution:
    """The problem written as in the paper, handed to cvxpy's solver ``name``."""
    import cvxpy as cp

    if name not in cp.installed_solvers():
        raise KernelError(f"cvxpy solver {name} is not installed here; installed: "
                          f"{', '.join(cp.installed_solvers())}")
    w, t = p.normalised()
    f, r = cp.Variable(p.n), cp.Variable(p.n)
    objective = cp.Minimize(cp.sum(cp.multiply(1.0 / w, cp.square(r))))
    constraints = [p.L @ f == r, f[p.y] == 1]
    if p.formulation == "exact":
        constraints.append(w @ cp.abs(f) <= t)
    else:
        constraints += [f >= 0, w @ f <= t]
    if p.zero_mean:
        constraints.append(w @ f == 0)
    options = {
        "CLARABEL": {"tol_gap_abs": 1e-10, "tol_gap_rel": 1e-10, "tol_feas": 1e-10},
        "OSQP": {"eps_abs": 1e-8, "eps_rel": 1e-8, "polishing": True, "max_iter": 200_000},
        "SCS": {"eps_abs": 1e-9, "eps_rel": 1e-9, "max_iters": 200_000},
        "MOSEK": {},
    }.get(name, {})
    if tight:
        options = {key: (value / 100 if isinstance(value, float) else value)
                   for key, value in options.items()}
    problem = cp.Problem(objective, constraints)
    start = time.perf_counter()
    try:
        problem.solve(solver=name, **options)
    except cp.error.SolverError as exc:
        return _failed(p, exc, time.perf_counter() - start)
    seconds = time.perf_counter() - start
    values = f.value if f.value is not None else np.full(p.n, np.nan)
    return Solution(f=np.asarray(values), status=str(problem.status), seconds=seconds,
                    settings=options)

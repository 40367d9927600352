"""A kernel solver whose cost follows the kernel's support, not the mesh (``solver="auto"``).

Three exact methods, all checked by the whole-mesh certificate (:mod:`msk.certificate`):

1. **Primal-dual active set** (:func:`active_set`). For a support ``A`` with signs ``s`` the KKT
   conditions are linear: with ``Q = L W^-1 L`` and ``B = A minus {y}``::

       2 Q_BB f_B + 2 Q_By + lam (w s)_B + mu w_B = 0,   (w s)_B' f_B = t - w_y,   w_B' f_B = -w_y

   (the last for B_t only), one sparse LDL' of ``Q_BB`` (two-ring pattern, ``|B|`` rows) per
   iteration. The support is then updated from the sign of ``f`` inside and from the dual condition
   ``|g + mu| <= lam`` (``g + lam >= 0`` for the nonneg form) outside, ``g = 2 Q f / w``. A fixed
   point is a KKT point to machine precision. It can cycle (``Q`` is not an M-matrix): it stops
   after ``patience`` iterations without progress. Forming ``Q`` squares the conditioning: where
   an answer passes only in units of its amplification (next to slivers, on stiff meshes), its
   pattern is solved again without squaring (:func:`msk.kkt.equality_solve`, :func:`_unsquared`).
2. **Working set** (:func:`working_set`), the fallback. The kernel is solved with Clarabel on the
   part of the domain around the two-ring of a region ``R`` (:meth:`msk.domain.Domain.part`: on a
   mesh the faces touching it, on a graph the subgraph on it and its neighbours); by the partial-model
   property (C5) that is the whole-mesh kernel once ``R`` holds the support. Where the whole-mesh
   dual condition fails, ``R`` grows (violators plus 1, 2, 4, ... rings) and the part is solved
   again, while the parts solved add up to at most :data:`WORKING_SET_WORK` of the domain.

3. **ADMM's zeros** (:func:`_by_splitting`), for B_t whose support is a large part of the mesh
   (the active set from the coarse kernel does not settle its sign pattern): ADMM on one
   factorisation of the whole mesh (:func:`msk.splitting.admm`). Where its zeros are a band
   between the positive and negative parts, it has the band to a few hundred vertices at its
   edges, and the active set finishes from there; where it goes round among a few vertices,
   :func:`_settle` solves the kernel over them exactly and it starts again. Where its zeros are
   few (B_t near its limit, no band), :func:`_settle` solves the kernel over all of them exactly,
   ADMM's signs kept elsewhere, and the active set checks the pattern.

:func:`solve` runs the first two in that order, after the third where it applies, from a start
region: the smallest ring of y whose area is :data:`START_AREA` times t where that ring is small;
else the kernel of a coarse version of the problem (:mod:`msk.coarse`, about a tenth of the
vertices): its support and signs start the active set, its support at a wider budget, grown, is the
working set's region; or, along the scales of one centre, the previous kernel's support grown in
proportion to t. The only dense matrices are _settle's: the support's rows by at most
:data:`ZEROS_SETTLED` + 3 columns, and one square of that size.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from msk import kkt, qp, splitting
from msk.certificate import SUPPORT_TOL, Certificate, certify_problem, gradient
from msk.coarse import coarse_kernel, predicted_support
from msk.factor import MAX_DRIFT, SupportFactor
from msk.quality import stiffness
from msk.spectral import global_biharmonic_kernel

# cold start region's area over t, a little above a support's (tuned with benchmarks/bench_solvers.py)
START_AREA = {"nonneg": 6.0, "exact": 8.0, "zero_mean": 20.0}
# fraction of the mesh above which a region goes to the whole-mesh solver (benchmarks/bench_solvers.py)
LARGE = 0.75
# a cold start region of more vertices than this is replaced by the coarse problem's prediction
# (the ring rule overshoots where the support's area is far below START_AREA t, e.g. B_t on meshes
# whose t_max is of the order of their area)
PREDICT_FROM = 5000
# where the active set fails from the ring start (or a warm one), it tries once more from the coarse
# kernel: the ring rule fits the bunny but not every shape. At the five centres of
# benchmarks/bench_start.py on the 13K human, the support's area is 2.3 t to 9.8 t for P_t (the
# rings assume 6 t) and 3.2 t to 19.9 t for B_t (20 t); the retry takes the median B_t at t_max/64
# from 1.41 s to 0.49 s there (whole-mesh clarabel-faer 1.30 s), and where it is not needed it does
# not run
RETRY_FROM_COARSE = True
# an active-set answer that passes only in units of its amplification is solved again on its
# pattern without squaring the Laplacian (_unsquared); on the 13K human the B_t kernels near t_max
# are such answers, which otherwise went to whole-mesh Clarabel (benchmarks/bench_start.py
# --switch unsquared)
UNSQUARED = True
# rings added to the predicted support: an aggregate is about two rings wide
PREDICTED_RINGS = 2
# the active set's patience for |f| (B_t) from the coarse kernel: on the 28K bunny (centre 23892,
# benchmarks/bench_large_support.py) B_t at t_max/64 converges in 38 iterations
# (1.3 s, whole-mesh clarabel-faer 19 s) whose changes rise for at most 4 iterations before a new low;
# at t_max/16 they rise from the second on and it never converges: it stops after 8 (about 4 s)
EXACT_PREDICTED_PATIENCE = 6
# B_t from its limit G/G(y,y) where the support is most of the mesh (the scales of the B_t
# family of benchmarks/bench_solvers.py --family from a third on; its methods column): a vertex
# of the wrong sign flips its sign (the support, hence the factorisation, stays) up to
# LIMIT_FLIPS times, then leaves the support; the removal rule alone cycles there (the zero band
# it opens along the nodal line makes the budget's multiplier negative, and every vertex outside
# then joins). All the flips at once overshoot (the nodal line moves past the band flipped, more
# so as t falls and the multipliers grow): each iteration makes only the LIMIT_DAMPING strongest
# of each kind of change (at least MIN_CHANGES). Tried from LIMIT_FROM t_max on (t_max =
# sum w |limit|): lower, the changes stop falling at most centres, and the iterations before the
# whole mesh are lost.
LIMIT_FLIPS = 8
LIMIT_DAMPING = 0.25
MIN_CHANGES = 8
LIMIT_PATIENCE = 20
LIMIT_ITERATIONS = 60
LIMIT_BUDGET = 2.0
LIMIT_FROM = 0.33
# B_t whose coarse kernel's support is SPLIT_FROM of the mesh or more is solved from ADMM's iterate
# (msk.splitting). Where ADMM leaves at least BAND_FROM of the mesh zero (a band), the kernel is
# first solved exactly over the band's edge (_settle over its EDGE_RINGS rings next to ADMM's
# support) if that has at most ZEROS_SETTLED vertices and under BAND_FROM of the mesh (on the 2K
# bunny the edge is 40 % of the mesh, and settling it takes 0.61 s against 0.25 s for the active
# set, bench_splitting.py --size 2000 --centres 1695 --edge-rings 0), else the active set starts
# from ADMM's support with a budget of SPLIT_BUDGET factorisations of it
# (benchmarks/bench_splitting.py: on the 28K bunny at t_max/16 ADMM's zeros are a band of 9.9K to
# 15.2K vertices, its edge more than ZEROS_SETTLED, and all five centres certify on 2 or 3
# factorisations; on the 53K bunny, --size 53000, the edge is thin at some centres and settled first,
# --edge-rings 0 runs without that).
# Where ADMM leaves fewer zeros (no band) and at most ZEROS_SETTLED, the kernel is solved exactly
# over all of them: at t_max/4 there are 26 to 800 on the 28K bunny, they hold every vertex of a
# wrong sign, and all five centres certify on one factorisation (--scale 1/4). From a settled
# pattern, each change of the active set's step is settled in turn, up to SETTLE_STEPS times
# (_by_settling; the 53K bunny at t_max/16, centre 45066: after its edge, settles of 653, 100, 49,
# 28 and 20 vertices, each step's changes with their ring, then one plain step, then none:
# bench_splitting.py --size 53000 --centres 45066 --scale 1/16 --trace).
SPLIT_FROM = 1 / 3
BAND_FROM = 0.05
EDGE_RINGS = 2
ZEROS_SETTLED = MAX_DRIFT           # their columns stay in the factor
SETTLE_STEPS = 10
SPLIT_BUDGET = 12.0
SPLIT_PATIENCE = 40
# and only on meshes whose stiffness (msk.quality.stiffness) is at most SPLIT_STIFFNESS per vertex
# (bench_splitting.py --stiffness: 3.8 to 11 on the bunny at 3K to 53K vertices, the icosphere and
# the patch; 409 on the cow, 3.2K on the human, 5.0K on the subdivided human); on the subdivided
# human ADMM's iterate is far from the band and the active set does not settle from it (--mesh
# human-subdivided50000 --centres 34084,14293 --force)
SPLIT_STIFFNESS = 100.0
# where the active set from there cycles among at most SETTLE_MAX vertices (those that changed in
# its last SETTLE_WINDOW iterations), _settle solves the kernel over them exactly and the active
# set starts again from that, up to SETTLE_ROUNDS times, each with at least SETTLE_BUDGET
SETTLE_WINDOW = 6
SETTLE_MAX = 128
SETTLE_ROUNDS = 3
SETTLE_BUDGET = 2.0
# ADMM's zeros overshoot the band at its edges (bench_splitting.py's zero_off_band): the active set
# starts from its support and SPLIT_RINGS rings more, a ring vertex with its neighbours' sign
SPLIT_RINGS = 1
# a settled vertex is in the support where one of its two rows |z| <= h has a multiplier below
# SLACK_RATIO of their sum (or |z| > SUPPORT_TOL): at the edge of a support B_t can be far below
# SUPPORT_TOL, where the interior point's values do not tell it from zero
SLACK_RATIO = 1e-4
# the working set's rounds stop once the parts solved would add up to more than this fraction of
# the domain's vertices (an interior-point solve of the whole domain costs about as much). On the
# 53.5K subdivided human (benchmarks/bench_working_set.py) P_t at t_max/256 needs 4 or 5 rounds of
# 7K to 9K vertices; at t_max/16 at vertex 16473 (--scale 1/16 --centres 16473) the coarse
# prediction's first part is 31K vertices and fails, and a second would cost more than the
# whole-mesh solve
WORKING_SET_WORK = 1.0
# an active-set answer that passes only in units of its amplification stands where the working
# set's interior-point answer on its part agrees with it to this (max abs, kernels are 1 at y)
AGREEMENT = 1e-6


@dataclass(frozen=True)
class LocalSolution:
    """What :func:`solve` found: a certified kernel, or None and the attempts that failed.

    Attributes
    ----------
    f : (n,) float64, the kernel (1 at y), or None
    certificate : the whole-mesh certificate of ``f`` (None with it)
    method : "active-set", "working-set", or "none"
    seconds : wall time of the whole local solve
    attempts : one dict per stage (method, iterations or rounds, sizes, seconds, worst residual)
    """

    f: np.ndarray | None
    certificate: Certificate | None
    method: str
    seconds: float
    attempts: list = field(default_factory=list)


def solve(mesh, problem: qp.Problem, start: np.ndarray | None = None,
          start_t: float | None = None, factor: SupportFactor | None = None) -> LocalSolution:
    """The kernel of ``problem`` by the active set (where it fails from the ring start, once more
    from the coarse kernel's support: :data:`RETRY_FROM_COARSE`), then the working set; ``f`` is
    None (and ``certificate`` None) if neither certifies, with the attempts made. A start region
    of more than :data:`LARGE` of the mesh (the whole-mesh solver's case) skips the working set, and for B_t
    the active set too, unless B_t is near its limit (:func:`_from_limit`). B_t whose coarse
    kernel covers a third of the mesh or more is tried first from ADMM's iterate
    (:func:`_by_splitting`).

    Parameters
    ----------
    mesh : Mesh whose ``laplacian`` and ``vertex_areas`` are ``problem.L`` and ``problem.w``
    problem : the whole-mesh problem (n vertices)
    start : (n,) float, optional, a kernel of the same centre at the budget ``start_t`` (warm start)
    start_t : float, the budget of ``start``
    factor : a :class:`msk.factor.SupportFactor` of ``problem.L`` and ``problem.w`` to reuse (the
        scales of one centre share one: neighbouring scales' supports differ at their edges)
    """
    begin = time.perf_counter()
    region, signs, predicted = start_region(mesh, problem, start, start_t)
    exact = problem.formulation == "exact"
    # over LARGE of the mesh the working set is the whole-mesh solve, and B_t's active set does
    # not settle its sign pattern (benchmarks/bench_large_support.py: 40 iterations from the coarse
    # start at t_max/16 and t_max/4 on the bunny, none converged); P_t's converges (12 iterations,
    # 3 factorisations at t_max/4)
    large = region.sum() > LARGE * problem.n
    skipped = {"method": "local", "start_region": int(region.sum()),
               "skipped": f"start region over {LARGE:g} of the vertices"}
    # B_t whose coarse kernel covers a third of the mesh or more: from ADMM's zeros
    band = (exact and problem.zero_mean and predicted and region.sum() >= SPLIT_FROM * problem.n
            and well_shaped(problem))
    attempts = []
    for stage, tried in ((_from_limit, large and exact), (_by_splitting, band)):
        if tried:
            found = stage(mesh, problem, factor, begin, attempts)
            if found.f is not None:
                return found
            attempts = found.attempts
    if large and exact:
        seconds = time.perf_counter() - begin
        return LocalSolution(f=None, certificate=None, method="none", seconds=seconds,
                             attempts=attempts + [skipped | {"seconds": seconds}])
    # for |f| from the coarse kernel the active set stops early once its changes stop falling: it
    # then does not converge (on large supports it cannot settle B_t's sign pattern), and the
    # working set's single interior-point solve is the cheaper (benchmarks/bench_large_support.py);
    # the budget lets the 38 iterations of B_t at t_max/64 on the bunny (27 factorisations) through
    f, last, cert = _from_start(problem, region, signs, predicted, factor, attempts,
                                "coarse" if predicted else "warm" if start is not None else "rings")
    coarse = (from_coarse(mesh, problem) if RETRY_FROM_COARSE and not predicted
              and (cert is None or not cert.passed) else None)
    if coarse is not None:
        # the rings (or a warm start) missed the support: once more from the coarse kernel, and
        # the stages below go on as from a coarse start
        region, predicted = coarse[0], True
        f, last, cert = _from_start(problem, *coarse, True, factor, attempts, "coarse")
    method = "active-set"
    f, cert, stands = _unsquared(problem, f, cert, attempts)
    # where the pattern solved unsquared does not certify, the working set solves again, tight, on
    # the part around it and the start region (P_t at t_max/16 at vertices 16473 and 14293 of the
    # subdivided human, benchmarks/bench_working_set.py: one round of 25K and 22K vertices
    # certifies, where the coarse prediction's part of 31K vertices at 16473 does not, nor at
    # 14293 the part around the support alone, 21K vertices, whose values of 1e-9 in place of
    # zeros fail)
    if cert is not None and cert.passed and not stands:
        method = "working-set"
        passed, passed_cert = f, cert
        f, cert, info = working_set(mesh, problem, region | last, tight=True,
                                    agrees_with=passed)
        attempts.append(info | {"worst_residual": cert.worst if cert else np.inf})
        # where the interior-point answer misses the certificate but agrees with the active
        # set's to AGREEMENT, the two solvers confirm each other and the active set's answer
        # stands
        if info.get("agrees"):
            f, cert, method = passed, passed_cert, "active-set"
    elif (cert is None or not cert.passed) and large:
        f, cert = None, None
        attempts.append(skipped | {"seconds": 0.0})
    elif cert is None or not cert.passed:
        method = "working-set"
        wider = predicted_region(mesh, problem) if predicted else None
        f, cert, info = working_set(mesh, problem, region | last if wider is None else wider)
        attempts.append(info | {"worst_residual": cert.worst if cert else np.inf})
    if cert is None or not cert.passed:
        f, cert, method = None, None, "none"
    return LocalSolution(f=f, certificate=cert, method=method, seconds=time.perf_counter() - begin,
                         attempts=attempts)


def _from_start(problem: qp.Problem, region, signs, predicted: bool, factor, attempts: list,
                start: str):
    """(f, last, certificate): :func:`active_set` from ``region`` and ``signs``, with the budget
    and patience of a coarse start if ``predicted``; appends its info, residual and ``start`` (its
    name) to ``attempts``. ``f`` and the certificate are None where it did not converge."""
    exact = problem.formulation == "exact"
    f, last, info = active_set(problem, region, signs, budget=60.0 if predicted else 40.0,
                               patience=EXACT_PREDICTED_PATIENCE if predicted and exact else 40,
                               factor=factor)
    cert = certify_problem(problem, f) if f is not None else None
    attempts.append(info | {"worst_residual": cert.worst if cert else np.inf, "start": start})
    return f, last, cert


def _unsquared(problem: qp.Problem, f, cert: Certificate | None, attempts: list):
    """(f, certificate, stands): whether the active set's answer ``f`` stands, and the answer.

    It stands as it is where its certificate passes outright. Where it passes only in units of its
    amplification (:attr:`msk.certificate.Certificate.amplified`: next to slivers, or on a stiff
    mesh) its pattern (support and signs) is solved again without squaring the Laplacian
    (:func:`msk.kkt.equality_solve`, one sparse LU of a saddle-point system, an attempt added to
    ``attempts``), and that answer stands where it certifies; else ``f`` is returned, not standing.

    The active set solves with ``Q = L W^-1 L`` formed, which squares the conditioning: next to
    slivers its answer can pass in units of its amplification and still be off by more than an
    interior-point solve of the unsquared form (tests/test_hard_meshes.py,
    test_kernels_agree_with_a_second_solver, fails on the icosphere with a cap without this). Such
    a pass has the pattern right, and the unsquared solve on it is as exact as the mesh allows.
    """
    if cert is None or not cert.passed or not cert.amplified:
        return f, cert, cert is not None and cert.passed
    if not UNSQUARED:
        return f, cert, False
    begin = time.perf_counter()
    try:
        g = kkt.equality_solve(problem, f != 0, np.sign(f))[0]
    except (ValueError, RuntimeError, np.linalg.LinAlgError):
        g = None
    checked = certify_problem(problem, g) if g is not None else None
    attempts.append({"method": "unsquared", "support": int(np.count_nonzero(f)),
                     "seconds": time.perf_counter() - begin,
                     "worst_residual": checked.worst if checked else np.inf})
    return (g, checked, True) if checked is not None and checked.passed else (f, cert, False)


def _from_limit(mesh, problem: qp.Problem, factor, begin, attempts) -> LocalSolution:
    """B_t on a support of most of the mesh: the active set with sign flips
    (:data:`LIMIT_FLIPS`) from the support and signs of the limit ``G(., y)/G(y, y)`` (not tried
    if t is below :data:`LIMIT_FROM` t_max, or for P_t); f None if it fails, with ``attempts``
    and its own."""
    limit = global_biharmonic_kernel(mesh, problem.y).limit if problem.zero_mean else None
    if limit is not None and problem.t >= LIMIT_FROM * float(problem.w @ np.abs(limit)):
        region = np.abs(limit) > SUPPORT_TOL
        region[problem.y] = True
        f, _, info = active_set(problem, region, np.where(region, np.sign(limit), 0.0),
                                patience=LIMIT_PATIENCE, max_iter=LIMIT_ITERATIONS,
                                budget=LIMIT_BUDGET, flips=LIMIT_FLIPS, damping=LIMIT_DAMPING,
                                factor=factor)
        cert = certify_problem(problem, f) if f is not None else None
        attempts = attempts + [info | {"worst_residual": cert.worst if cert else np.inf,
                                       "start": "limit"}]
        f, cert, stands = _unsquared(problem, f, cert, attempts)
        if stands:
            return LocalSolution(f=f, certificate=cert, method="active-set",
                                 seconds=time.perf_counter() - begin, attempts=attempts)
    return LocalSolution(f=None, certificate=None, method="none",
                         seconds=time.perf_counter() - begin, attempts=attempts)


def well_shaped(problem: qp.Problem) -> bool:
    """Whether ADMM's band is tried on ``problem``'s mesh: its stiffness
    (:func:`msk.quality.stiffness`) at most :data:`SPLIT_STIFFNESS` per vertex."""
    return stiffness(problem.L, problem.w) <= SPLIT_STIFFNESS * problem.n


def _by_splitting(mesh, problem: qp.Problem, factor, begin, attempts) -> LocalSolution:
    """B_t from ADMM's iterate (:func:`msk.splitting.admm`). Its pattern is settled
    (:func:`_settle`) over its zeros where they are no band (under :data:`BAND_FROM` of the mesh),
    or over a band's edge (:data:`EDGE_RINGS` rings next to its support) where that is under
    :data:`BAND_FROM` of the mesh and at most :data:`ZEROS_SETTLED`, and finished by
    :func:`_by_settling`; a band with a wider edge goes to the active set from ADMM's support
    grown by :data:`SPLIT_RINGS` rings (:func:`_from_band`, at most :data:`SPLIT_BUDGET`
    factorisations); f None if it does not certify."""
    started = time.perf_counter()
    factor = SupportFactor(problem.L, problem.w) if factor is None else factor
    factorised = factor.factorisations
    g = splitting.admm(problem)
    g[problem.y] = 1.0
    signs = np.sign(g)
    for _ in range(SPLIT_RINGS):           # a ring vertex takes its support neighbours' sign
        signs = np.where(signs != 0, signs, np.sign(mesh.adjacency @ signs))
    region = signs != 0
    # where ADMM's zeros are few, no band (B_t near its limit: 26 to 800 of the bunny's 28K at
    # t_max/4, and they hold every vertex where ADMM's sign is wrong, bench_splitting.py), the
    # kernel is solved exactly over them, the rest of ADMM's signs kept; of a band only its edge,
    # its vertices within EDGE_RINGS rings of ADMM's support (where the kernel's support overshoots
    # ADMM's by more rings than the active set recovers from), and only where it is thin (Table 1's
    # 2K bunny at t_max/16, centre 1695: 0.51 s of CPU with all its zeros settled at cd1ee28, 0.16 s
    # from the band at 194ec0c)
    zeros = g == 0
    banded = zeros.sum() >= BAND_FROM * problem.n
    free = zeros & _rings(mesh, ~zeros, EDGE_RINGS) if banded else zeros
    settled = (_settle(problem, ~zeros, np.sign(g), free, factor, keep=True)
               if 0 < free.sum() <= min(ZEROS_SETTLED, BAND_FROM * problem.n) else None)
    admm_seconds = time.perf_counter() - started
    if settled is None and not banded:
        return LocalSolution(f=None, certificate=None, method="none",
                             seconds=time.perf_counter() - begin,
                             attempts=attempts + [{"method": "admm+active-set", "start": "admm",
                                                   "zeros": int(zeros.sum()), "skipped": "no band",
                                                   "seconds": time.perf_counter() - started,
                                                   "admm_seconds": admm_seconds}])
    info = {"method": "admm+active-set", "iterations": 0, "factorisations": 0, "settled": 0,
            "seconds": 0.0, "zeros": int(zeros.sum())}
    if settled is not None:
        info["settled"] = int(free.sum())
        f = _by_settling(mesh, problem, *settled, factor, info)
    else:
        f = _from_band(problem, region, signs, factor, info)
    if f is None:
        info["converged"] = False
    info["factorisations"] = factor.factorisations - factorised     # _settle's too
    cert = certify_problem(problem, f) if f is not None else None
    attempts = attempts + [info | {"worst_residual": cert.worst if cert else np.inf,
                                   "start": "admm", "admm_seconds": admm_seconds}]
    f, cert, stands = _unsquared(problem, f, cert, attempts)
    seconds = time.perf_counter() - begin
    if stands:
        return LocalSolution(f=f, certificate=cert, method="admm+active-set", seconds=seconds,
                             attempts=attempts)
    return LocalSolution(f=None, certificate=None, method="none", seconds=seconds,
                         attempts=attempts)


def _from_band(problem: qp.Problem, region, signs, factor: SupportFactor, info: dict):
    """(n,) f or None: the active set from ADMM's support ``region`` and ``signs``, and where it
    cycles among a few vertices the exact kernel over them (:func:`_settle`) to start it again,
    within :data:`SPLIT_BUDGET` factorisations in all (each start from a settled pattern at least
    :data:`SETTLE_BUDGET`); adds its iterations, seconds, support and vertices settled to
    ``info``."""
    start, work, first = (region, signs), factor.work, region.sum()
    f = None
    for round_ in range(1 + SETTLE_ROUNDS):
        history = []
        left = SPLIT_BUDGET - (factor.work - work) / first
        f, _, step = active_set(problem, *start, budget=max(left, SETTLE_BUDGET if round_ else 0.0),
                                patience=SPLIT_PATIENCE, factor=factor, history=history)
        info |= {"support": step["support"]} | {
            key: info[key] + step[key] for key in ("iterations", "seconds")}
        if f is not None:
            break
        cycling = _cycling(history, problem.y)
        start = None if cycling is None else _settle(problem, *history[-1], cycling, factor)
        if start is None:
            break
        info["settled"] += int(cycling.sum())
    return f


def _by_settling(mesh, problem: qp.Problem, active: np.ndarray, s: np.ndarray,
                 factor: SupportFactor, info: dict):
    """(n,) f or None: from a settled pattern, the active set's step, but each change (vertices to
    leave the support or to enter it) settled (:func:`_settle` over the changes and their ring),
    up to :data:`SETTLE_STEPS` times; adds its iterations, seconds, support and vertices settled
    to ``info``.

    The plain step moves every violator at once and can swing from a settled pattern where settling
    each change converges (``tests/test_splitting.py``, on a patch whose support edge is removed;
    ``benchmarks/bench_splitting.py --size 53000 --scale 1/16 --trace`` lists the settles on the
    53K bunny)."""
    begin, y, f, before = time.perf_counter(), problem.y, None, None
    for _ in range(SETTLE_STEPS):
        info["iterations"] += 1
        try:
            f, lam, mu, s = _equality_solve(problem, active, s, factor)
        except (np.linalg.LinAlgError, ValueError, RuntimeError):
            f = None
            break
        g = gradient(problem.L, problem.w, f)
        keep = active & (s * f > 0)
        keep[y] = True
        add = _additions(problem.L, g, lam, mu, True, active)
        changed = (active & ~keep) | add
        if not changed.any():
            break
        f = None
        if before is not None and np.array_equal(changed, before):
            # settled again, the same changes: values the small problem does not tell from zero,
            # so the plain step
            active = keep | add
            s = np.where(active, np.where(add, -np.sign(g + mu), s), 0.0)
            continue
        free, before = _rings(mesh, changed, 1), changed
        # many columns are cheaper kept in a factorisation than solved on the one there is
        settled = (_settle(problem, active, s, free, factor, keep=free.sum() > SETTLE_MAX)
                   if free.sum() <= ZEROS_SETTLED else None)
        if settled is None:
            break
        active, s = settled
        info["settled"] += int(free.sum())
    info |= {"support": int(active.sum()), "seconds": info["seconds"] + time.perf_counter() - begin}
    return f


def _rings(mesh, region: np.ndarray, rings: int) -> np.ndarray:
    """(n,) bool: ``region`` grown by ``rings`` rings of neighbours (:meth:`msk.domain.Domain.ring`
    on masks)."""
    grown = np.zeros(len(region), bool)
    grown[mesh.ring(np.flatnonzero(region), rings)] = True
    return grown


def _cycling(history: list, y: int) -> np.ndarray | None:
    """(n,) bool: where the active set of ``history`` cycles, the vertices whose membership or
    sign changed in its last :data:`SETTLE_WINDOW` iterations (not ``y``); None if they are not
    between 1 and :data:`SETTLE_MAX` (or fewer than three iterations)."""
    active, s = history[-1]
    unsettled = np.zeros(len(active), bool)
    for before, signs in history[-SETTLE_WINDOW:-1]:
        unsettled |= (before != active) | (signs != s)
    unsettled[y] = False
    return unsettled if len(history) >= 3 and 0 < unsettled.sum() <= SETTLE_MAX else None


def _settle(problem: qp.Problem, active: np.ndarray, s: np.ndarray, free: np.ndarray,
            factor: SupportFactor, keep: bool = False):
    """The exact kernel over the vertices ``free``, the rest of the pattern kept (exact form).

    The vertices ``C`` of ``free`` become the unknowns ``z = f_C`` of a small problem; the others
    keep the support ``S`` (``active`` but not ``free``) and signs ``s``. On ``S`` the KKT rows
    give ``f_S = -X z - x_y + V c`` with ``[X, x_y] = Q_SS^-1 Q_S,Cy``, ``V = Q_SS^-1 [(w s)_S,
    w_S]`` and ``c`` the two multipliers over -2: every optimum over ``S`` and ``C`` is of that
    form, and its energy is ``[z; 1]' H [z; 1] + c' K c`` with ``H`` the Schur complement
    ``Q_Cy,Cy - Q_Cy,S [X, x_y]`` and ``K = [(w s)_S, w_S]' V``. So the kernel's ``z`` minimises
    that under the budget ``(w s)_S' f_S + w_C'|z| <= t - w_y`` and the integral (Clarabel, dense
    in ``|C| + 2`` unknowns); its zeros and signs on ``C`` complete the pattern. Costs ``|C| + 3``
    solves with ``factor``, two dense ``|S|`` by ``|C| + 3`` matrices and one ``|C|``-square.

    With ``keep``, ``S`` is factorised and ``X`` kept in ``factor`` as the columns of ``C``
    (:meth:`msk.factor.SupportFactor.columns`), so that the solves on the pattern found need no
    new ones (for many free vertices); else ``X`` is solved on the factor as it is (for a few).

    Returns
    -------
    (active, signs) : (n,) bool, (n,) float, the pattern, or None (the small problem unsolved)
    """
    import clarabel

    w, y, n = problem.w, problem.y, problem.n
    free = free & (np.arange(n) != y)
    S = np.flatnonzero(active & ~free & (np.arange(n) != y))
    C = np.flatnonzero(free)
    m, Cy = len(C), np.append(C, y)
    ws = w[S] * s[S]
    M = np.column_stack([ws, w[S]])
    X = factor.columns(S, C) if keep else factor.solve(S, factor.block(S, C).toarray())
    solved = factor.solve(S, np.column_stack([factor.block(S, np.array([y])).toarray(), M]))
    x_y, V = solved[:, 0], solved[:, 1:]
    H = factor.block(Cy, Cy).toarray() - factor.block(Cy, S) @ np.column_stack([X, x_y])
    H, K = (H + H.T) / 2, (M.T @ V + V.T @ M) / 2
    # x = [z (m), c (2), h (m)]: min z'H_zz z + 2 H_zy'z + c'Kc; w'F = 0; budget; |z| <= h
    eye, zeros_m = np.eye(m), np.zeros((m, 2))
    A = np.vstack([
        np.concatenate([w[C] - X.T @ w[S], V.T @ w[S], np.zeros(m)]),
        np.concatenate([-(X.T @ ws), V.T @ ws, w[C]]),
        np.hstack([eye, zeros_m, -eye]),
        np.hstack([-eye, zeros_m, -eye])])
    b = np.concatenate([[w[S] @ x_y - w[y], problem.t - w[y] + ws @ x_y], np.zeros(2 * m)])
    P = np.zeros((2 * m + 2, 2 * m + 2))
    P[:m, :m], P[m:m + 2, m:m + 2] = 2.0 * H[:m, :m], 2.0 * K
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    settings.direct_solve_method = "faer"
    settings.tol_gap_abs = settings.tol_gap_rel = settings.tol_feas = 1e-12
    out = clarabel.DefaultSolver(sp.triu(sp.csc_matrix(P), format="csc"),
                                 np.concatenate([2.0 * H[:m, m], np.zeros(m + 2)]),
                                 sp.csc_matrix(A), b,
                                 [clarabel.ZeroConeT(1), clarabel.NonnegativeConeT(2 * m + 1)],
                                 settings).solve()
    if str(out.status).split(".")[-1] not in ("Solved", "AlmostSolved"):
        return None
    z, duals = np.asarray(out.x[:m]), np.asarray(out.z)
    # a vertex of C is zero where both of its rows z <= h, -z <= h bind (their multipliers add up
    # to the budget's): one of them slack means z != 0, of its sign, however small z is
    up, down = duals[2:2 + m], duals[2 + m:]
    nonzero = np.minimum(up, down) <= SLACK_RATIO * (up + down)
    pattern, signs = active & ~free, np.where(active & ~free, s, 0.0)
    pattern[C] = nonzero | (np.abs(z) > SUPPORT_TOL)
    signs[C] = np.where(pattern[C], np.where(np.abs(z) > SUPPORT_TOL, np.sign(z),
                                             np.where(down < up, 1.0, -1.0)), 0.0)
    pattern[y], signs[y] = True, 1.0
    return pattern, signs


def start_region(mesh, problem: qp.Problem, start=None, start_t=None):
    """The first support guess and its signs.

    Returns
    -------
    region : (n,) bool
        Warm: the support of ``start``, grown ring by ring until its area is 1.2 t / start_t times
        the support's area. Cold: the smallest ring of y of area >= START_AREA * t if that has at
        most :data:`PREDICT_FROM` vertices and :data:`LARGE` of the mesh; else y and the support
        of the coarse kernel at budget t
        (:func:`msk.coarse.coarse_kernel`; the ring of y where the coarse problem has no answer,
        e.g. t below its t_min). On the 28K bunny the coarse support at t is 346 vertices off
        P_t's at t_max/16 (9.6K), where the active set converges from it in 8 iterations (1.3 s),
        from the predicted region (at WIDER t, two rings more: 12.5K vertices) in 25 (2.5 s).
    signs : (n,) float or None
        ``sign(start)`` (or of the coarse kernel) on its support (0 elsewhere), None for a cold
        start from rings.
    predicted : bool, whether ``region`` is the coarse prediction
    """
    w, y = problem.w, problem.y
    if start is None:
        key = "zero_mean" if problem.zero_mean else problem.formulation
        region, target, signs = np.zeros(problem.n, bool), START_AREA[key] * problem.t, None
        region[y] = True
    else:
        region = np.abs(start) > SUPPORT_TOL
        target = 1.2 * float(w[region].sum()) * problem.t / start_t
        signs = np.where(region, np.sign(start), 0.0)
    grown = region.copy()
    while True:
        grown = grown | (mesh.adjacency @ grown)
        if w[grown].sum() >= target or grown.all() or np.array_equal(grown, region):
            break
        region = grown
    # the ring rule fits P_t's support area (about 5.4 t, benchmarks/bench_solvers.py) but not
    # B_t's, whose area over t varies with t_max / area (17 on the bunny, far less where t_max
    # nears the area); past a few thousand vertices the coarse kernel is the better guess
    # a warm start grown by rings, or not grown, takes three to six times the active set's
    # iterations from the coarse kernel on large supports (P_t's family of 20 scales on the bunny,
    # benchmarks/bench_solvers.py): only a start whose support is the whole domain is kept
    if start is not None and region.all():
        return region, signs, False
    if grown.sum() > min(PREDICT_FROM, LARGE * problem.n):
        coarse = from_coarse(mesh, problem)
        if coarse is not None:
            return *coarse, True
    return grown, signs, False


def from_coarse(mesh, problem: qp.Problem):
    """(region, signs): y and the support of the coarse kernel at budget t
    (:func:`msk.coarse.coarse_kernel`), (n,) bool, and its signs there, (n,) float (0 elsewhere);
    None where the coarse problem has no answer."""
    guess = coarse_kernel(mesh, problem)
    if guess is None:
        return None
    region = np.abs(guess) > SUPPORT_TOL
    region[problem.y] = True
    return region, np.where(region, np.sign(guess), 0.0)


def predicted_region(mesh, problem: qp.Problem) -> np.ndarray | None:
    """(n,) bool: y and the coarse kernel's support (:func:`msk.coarse.predicted_support`) grown
    by :data:`PREDICTED_RINGS` rings; None where the coarse problem has no answer."""
    support = predicted_support(mesh, problem)
    if support is None:
        return None
    support[problem.y] = True
    region = np.zeros(problem.n, bool)
    region[mesh.ring(np.flatnonzero(support), PREDICTED_RINGS)] = True
    return region


def active_set(problem: qp.Problem, region: np.ndarray, signs=None, *, patience: int = 40,
               max_iter: int = 100, budget: float = 40.0, flips: int = 0,
               damping: float = 1.0, factor: SupportFactor | None = None,
               history: list | None = None):
    """Primal-dual active set iterations from the support ``region``.

    Parameters
    ----------
    problem : whole-mesh problem
    region : (n,) bool, the first support (must contain y)
    signs : (n,) float or None, the first signs (exact form); where 0 or None they come from the
        budget-free solution on ``region`` (f_y = 1 and, for B_t, w' f = 0)
    patience : stop after this many iterations that do not lower the number of changes (B_t at
        t_max/64 on the bunny: a chaotic first phase of 10 to 20 iterations with the multipliers
        swinging, then the changes shrink steadily; 27 to 71 iterations in all)
    max_iter : stop after this many iterations
    budget : stop once the work of the solves (:attr:`msk.factor.SupportFactor.work`) adds up to
        this many factorisations of the first support (an interior-point solve of that size costs
        about forty; counted in vertices, not seconds, so that the path taken, hence the kernel's
        last bits, does not depend on the machine's load)
    flips : exact form: a vertex of the support whose value has the wrong sign flips its sign
        (stays in the support) up to this many times, then leaves it; 0: it leaves at once
    damping : the fraction of each kind of change (flips, removals, additions) made per
        iteration, the strongest (at least :data:`MIN_CHANGES`); the others wait, their vertices
        as they were
    factor : the :class:`msk.factor.SupportFactor` to solve with (a new one if None)
    history : a list to which each iteration appends its support and signs, ((n,) bool, (n,)
        float), if given

    Returns
    -------
    f : (n,) float64 at the fixed point, or None if there was none
    last : (n,) bool, the last support tried (with the start, a region for :func:`working_set`;
        not the union of all supports tried: on B_t at t_max/64 on a 16K bunny the chaotic first
        phase visits 10K vertices, around a support of 2.6K)
    info : dict of method, iterations, support size, seconds
    """
    begin = time.perf_counter()
    L, w, y, n = problem.L, problem.w, problem.y, problem.n
    exact = problem.formulation == "exact"
    active = region.copy()
    s = np.ones(n) if not exact else np.zeros(n) if signs is None else signs.copy()
    best, stalled, seen = np.inf, 0, set()
    factor = SupportFactor(L, w) if factor is None else factor
    f, first, work, factorisations = None, int(active.sum()), factor.work, factor.factorisations
    flipped = np.zeros(n, int)
    for iteration in range(1, max_iter + 1):
        try:
            f, lam, mu, s = _equality_solve(problem, active, s if exact else np.ones(n), factor)
        except (np.linalg.LinAlgError, ValueError, RuntimeError):
            f = None
            break
        if history is not None:
            history.append((active.copy(), s.copy()))
        g = gradient(L, w, f)
        keep = active & (s * f > 0)
        keep[y] = True
        flip = active & ~keep & (flipped < flips) if exact else np.zeros(n, bool)
        add = _additions(L, g, lam, mu, exact, active)
        changes = int((active & ~keep).sum() + add.sum())
        if changes == 0:
            return f, active, _info("active-set", iteration, active, begin) | {
                "factorisations": factor.factorisations - factorisations}
        if damping < 1.0:
            leave = _strongest(active & ~keep & ~flip, np.abs(f), damping)
            flip = _strongest(flip, np.abs(f), damping)
            add = _strongest(add, np.abs(g + mu) - lam if exact else -(g + mu + lam), damping)
            keep = active & ~leave
        if exact:
            flipped += flip
            keep |= flip
            s = np.where(add, -np.sign(g + mu), np.where(flip, -s, s))
        active = keep | add
        s = np.where(active, s, 0.0)
        # with flips the counts are part of the state: the same signs may follow other counts
        key = hash(np.flatnonzero(active).tobytes() + s[active].tobytes()
                   + (flipped.tobytes() if flips else b""))
        if key in seen:
            break
        seen.add(key)
        best, stalled = (changes, 0) if changes < best else (best, stalled + 1)
        if stalled >= patience or factor.work - work > budget * first:
            break
    return None, active, _info("active-set", iteration, active, begin) | {
        "converged": False, "factorisations": factor.factorisations - factorisations}


def working_set(mesh, problem: qp.Problem, region: np.ndarray, *,
                work: float = WORKING_SET_WORK, tight: bool = False,
                agrees_with: np.ndarray | None = None):
    """Clarabel on the part of the mesh around ``region``, grown until the certificate passes.

    Round k solves :class:`msk.qp.Problem` on ``mesh.part(ring(region, 2))``, zero-pads the part's
    kernel and certifies it on the whole mesh; if it fails, ``region`` takes the kernel's support
    and the whole-mesh dual violators with their ``2^(k-1)``-ring (on the subdivided human the
    violators of one ring's growth turn up a ring further out for up to six rounds). Where that
    leaves the part as it was (no violator, or all inside it), the part is solved once more with
    Clarabel's tight tolerances (its answer's values of 1e-9 where the kernel is zero, amplified
    by the whole mesh's stiffness, fail the certificate on the subdivided human). No part of more
    than :data:`LARGE` of the vertices is solved, nor one that would take the parts' vertices over
    ``work`` times the mesh's. ``tight``: Clarabel's tight tolerances from the first round.
    ``agrees_with``: (n,) another solver's certified answer; the rounds stop at the first that
    misses the certificate but is within :data:`AGREEMENT` of it (``info["agrees"]``).

    Returns
    -------
    f : (n,) float64 or None, the last candidate
    certificate : its whole-mesh certificate (None if none was solved)
    info : dict of method, rounds (``iterations``), the last part's vertices, the parts' vertices
        summed (``vertices_solved``), whether the last was tight, ``agrees``, seconds
    """
    begin = time.perf_counter()
    L, w, y, n = problem.L, problem.w, problem.y, problem.n
    f, cert, info = None, None, {"method": "working-set", "iterations": 0}
    region = region.copy()
    region[y] = True
    spent, solved, previous = 0, 0, None
    while True:
        near = mesh.ring(np.flatnonzero(region), 2)
        if previous is not None and np.array_equal(near, previous):
            if tight:
                break
            tight = True
        if len(near) > LARGE * n or spent + len(near) > work * n:
            break
        spent, solved = spent + len(near), solved + 1
        part, vertex_map = mesh.part(near)
        sub = qp.Problem(L=part.laplacian, w=np.asarray(part.vertex_areas),
                         y=int(np.searchsorted(vertex_map, y)), t=problem.t,
                         zero_mean=problem.zero_mean, formulation=problem.formulation)
        sol = qp.solve(sub, qp.clarabel_for(sub.L), tight=tight)
        f = np.zeros(n)
        f[vertex_map] = sol.f
        cert = certify_problem(problem, f)
        info = {"method": "working-set", "iterations": solved, "part_vertices": len(near),
                "vertices_solved": spent, "tight": tight, "agrees": False,
                "warnings": list(sol.warnings)}
        if cert.passed:
            break
        if agrees_with is not None and np.abs(f - agrees_with).max() <= AGREEMENT:
            info["agrees"] = True
            break
        g = gradient(L, w, f)
        support = np.abs(f) > SUPPORT_TOL
        grow = _additions(L, g, cert.lam, cert.mu, problem.formulation == "exact", support)
        if grow.any():
            region[mesh.ring(np.flatnonzero(grow), 2 ** (solved - 1))] = True
        region |= support
        previous = near
    return f, cert, info | {"seconds": time.perf_counter() - begin}


def _equality_solve(problem: qp.Problem, active: np.ndarray, s: np.ndarray, factor: SupportFactor):
    """Minimise f'Qf on the support ``active`` with the budget and integral rows as equalities.

    Parameters
    ----------
    problem : whole-mesh problem; ``problem.y`` must be in ``active``
    active : (n,) bool support
    s : (n,) signs on ``active``; where 0 they are taken from the budget-free solution
    factor : the problem's :class:`msk.factor.SupportFactor` (its solves with ``Q_BB``)

    Returns
    -------
    f : (n,) float64, zero off ``active``, f_y = 1
    lam, mu : multipliers per unit area of the budget and of the integral (0 for P_t)
    s : (n,) the signs used
    """
    w, y = problem.w, problem.y
    B = np.flatnonzero(active)
    B = B[B != y]
    q = factor.block(B, np.array([y])).toarray().ravel()         # Q_By
    s = s.copy()
    s[y] = 1.0
    exact = problem.formulation == "exact"
    unsigned = np.any(s[B] == 0)
    # the solves: Q_BB^-1 [Q_By, w_B, (w s > 0)_B], the last only for the exact form's signs
    rhs = [q, w[B]] + ([np.where(s[B] > 0, w[B], 0.0)] if exact and not unsigned else [])
    x0, xw, *xplus = factor.solve(B, np.column_stack(rhs)).T
    if unsigned:
        # budget-free solution: f_B = -x0 - mu xw / 2 with w_B' f_B = -w_y
        free = -x0 if not problem.zero_mean else -x0 - xw * (w[y] - w[B] @ x0) / (w[B] @ xw)
        s[B] = np.where(s[B] != 0, s[B], np.where(free >= 0, 1.0, -1.0))
        if exact:
            xplus = [factor.solve(B, np.where(s[B] > 0, w[B], 0.0))]
    # f_B = -x0 - (lam x_s + mu x_w) / 2, the multipliers from the constraint rows c' f_B = v
    xs = 2.0 * xplus[0] - xw if exact else xw                  # w s = 2 w [s > 0] - w
    cols = [xs] + ([xw] if problem.zero_mean else [])
    constraints = [w[B] * s[B]] + ([w[B]] if problem.zero_mean else [])
    values = [problem.t - w[y]] + ([-w[y]] if problem.zero_mean else [])
    M = np.array([[c @ x / 2.0 for x in cols] for c in constraints])
    b = np.array([-(c @ x0) - v for c, v in zip(constraints, values, strict=True)])
    m = np.linalg.solve(M, b)
    fB = -x0 - sum(mj * cj for mj, cj in zip(m, cols, strict=True)) / 2.0
    if not np.all(np.isfinite(fB)):
        raise ValueError("non-finite solution")
    f = np.zeros(problem.n)
    f[B] = fB
    f[y] = 1.0
    return f, float(m[0]), float(m[1]) if problem.zero_mean else 0.0, s


def _additions(L, g, lam, mu, exact: bool, inside: np.ndarray) -> np.ndarray:
    """(n,) bool: the vertices to add to the support ``inside``.

    Those outside that break the dual condition ``|g + mu| <= lam`` (``g + mu + lam >= 0``) where
    ``g != 0``, that is within the two-ring of the support. Beyond it ``g = 0`` and only a wrong mu
    violates, everywhere at once: then only the violators of the nearest ring of ``inside`` that has
    any are added, so that the support grows a ring at a time rather than jumping to the mesh.
    """
    violators = ~inside & (np.abs(g + mu) > lam if exact else g + mu + lam < 0)
    near = violators & (g != 0)
    ring = inside
    while not near.any() and violators.any():
        ring = ring | (abs(L) @ ring > 0)
        near = violators & ring
    return near


def _strongest(chosen: np.ndarray, score: np.ndarray, fraction: float) -> np.ndarray:
    """(n,) bool: of the vertices ``chosen``, the ``fraction`` (at least :data:`MIN_CHANGES`)
    of highest ``score`` (ties by vertex order)."""
    which = np.flatnonzero(chosen)
    count = max(MIN_CHANGES, int(np.ceil(fraction * len(which))))
    if len(which) <= count:
        return chosen
    kept = np.zeros_like(chosen)
    kept[which[np.argsort(-score[which], kind="stable")[:count]]] = True
    return kept


def _info(method, iterations, active, begin) -> dict:
    return {"method": method, "iterations": iterations, "support": int(active.sum()),
            "seconds": time.perf_counter() - begin}

"""Benchmark of a candidate for B_t on large supports (issue 15): orthant-wise Newton (not a test).

Not used by ``solver="auto"`` yet; this measures whether it could be. At t_max/4 on the bunny B_t's
support is nearly the whole mesh (a few zeros; the ``zeros`` column) and what is hard is its sign
pattern, which the primal-dual active set (:func:`msk.local.active_set`) does not settle from the
coarse start (benchmarks/bench_large_support.py). The candidate keeps one factorisation
(:class:`msk.factor.SupportFactor`, bordered as the support drifts) and globalises by descent on the
penalised objective ``f'Qf + lam w'|f|`` at a fixed multiplier ``lam``:

1. an orthant ``s`` (the signs of ``f``; a zero vertex takes the sign its dual condition asks, or stays
   zero), the equality-constrained minimiser ``f^`` on it (f_y = 1, w'f = 0, lam fixed);
2. an exact line search along ``f + a (f^ - f)``, a in [0, 1], on the true (piecewise quadratic)
   objective; it stops at the first kink where the slope turns, so it cannot cycle;
3. once a step of 1 lands in its orthant, the budget solve on that sign pattern
   (:func:`msk.local._equality_solve`) gives the kernel at t; stop when it passes the whole-mesh
   certificate, else take the next ``lam`` by the secant on ``w'|f_lam| - t``;
4. from the pattern that passed, a few steps of the active set (:func:`msk.local.active_set`).

Starts from the coarse kernel (:func:`msk.coarse.coarse_kernel`). On the 28K bunny at
benchmarks/bench_solvers.py's five centres at t_max/4, and at t_max/8 at the first (a zero band
of thousands of vertices: the line search stops at one kink per step there). Beside it,
whole-mesh ``clarabel-faer`` on the same problem (time, and the reference for the difference). Writes
``benchmarks/out/bench_orthant_newton.csv``. Run from the repository root::

    .venv/bin/python benchmarks/bench_orthant_newton.py
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pandas as pd

import msk
from msk import local, qp
from msk.certificate import SUPPORT_TOL, certify_problem, gradient
from msk.coarse import coarse_kernel
from msk.factor import SupportFactor
from msk.io import atomic_path
from msk.kernel import tmax

SCALE = 1 / 4            # and 1/8 at the first centre, where B_t's support has a zero band
OUTER, INNER = 12, 200
POLISH_STEPS = 5


def orthant_step(problem, factor, f, lam, mu):
    """One orthant Newton step at fixed ``lam``: the new ``f``, ``mu``, and whether the full step
    landed in its orthant."""
    L, w, y, n = problem.L, problem.w, problem.y, problem.n
    g = gradient(L, w, f)
    s = np.sign(f)
    zero = f == 0
    s[zero & (g + mu > lam)], s[zero & (g + mu < -lam)], s[y] = -1.0, 1.0, 1.0
    B = np.flatnonzero(s != 0)
    B = B[B != y]
    q = factor.block(B, np.array([y])).toarray().ravel()
    x0, xw, xs = factor.solve(B, np.column_stack([q, w[B], w[B] * s[B]])).T
    mu = (w[y] - w[B] @ x0 - lam * (w[B] @ xs) / 2) / ((w[B] @ xw) / 2)
    target = np.zeros(n)
    target[B], target[y] = -x0 - (lam * xs + mu * xw) / 2, 1.0
    d = target - f
    Qd = L @ ((L @ d) / w)
    a, b = d @ Qd, 2 * f @ Qd                  # f'Qf along the line: a x^2 + b x + const
    with np.errstate(divide="ignore", invalid="ignore"):
        kinks = -f / d
    order = np.flatnonzero((kinks > 0) & (kinks < 1))
    order = order[np.argsort(kinks[order])]
    side = np.where(f != 0, np.sign(f), np.sign(d))
    slope, low, step, kink = lam * np.sum(w * d * side), 0.0, None, None
    for i in order:
        if -(b + slope) / (2 * a) <= kinks[i]:
            break
        slope_after = slope + 2 * lam * w[i] * abs(d[i])
        if 2 * a * kinks[i] + b + slope_after >= 0:
            step, kink = kinks[i], i
            break
        slope, low = slope_after, kinks[i]
    if step is None:
        step = min(max(-(b + slope) / (2 * a), low), 1.0)
    f = f + step * d
    if kink is not None:
        f[kink] = 0.0
    f[np.abs(f) < 1e-15] = 0.0
    landed = step == 1.0 and np.array_equal(np.sign(target), s * (target != 0))
    return f, mu, landed, step


def orthant_newton(mesh, problem):
    """The kernel by orthant Newton from the coarse kernel; (f or None, info)."""
    begin = time.perf_counter()
    factor = SupportFactor(problem.L, problem.w)
    guess = coarse_kernel(mesh, problem)
    region = np.abs(guess) > SUPPORT_TOL
    region[problem.y] = True
    f, lam, mu, _ = local._equality_solve(problem, region, np.sign(guess) * region, factor)
    solves, rounds, tried = 1, 0, []
    for _ in range(OUTER):
        rounds += 1
        for _ in range(INNER):
            f, mu, landed, step = orthant_step(problem, factor, f, lam, mu)
            solves += 1
            if landed or step < 1e-12:
                break
        active = f != 0
        active[problem.y] = True
        kernel, lam_at_t, _, _ = local._equality_solve(problem, active, np.sign(f) * active, factor)
        solves += 1
        cert = certify_problem(problem, kernel)
        if cert.passed:
            # a pattern a vertex or two off the exact one passes at a residual of 1e-6 and lies
            # up to 3e-4 from it; the active set from there takes the last steps (POLISH_STEPS)
            polished, _, info = local.active_set(problem, active, np.sign(kernel) * active,
                                                 patience=2, max_iter=POLISH_STEPS, factor=factor)
            solves += info["iterations"]
            better = certify_problem(problem, polished) if polished is not None else None
            if better is not None and better.passed and better.worst < cert.worst:
                kernel, cert = polished, better
            break
        # the next multiplier: secant on w'|f_lam| - t (decreasing in lam), else the budget solve's
        tried.append((lam, float(problem.w @ np.abs(f)) - problem.t))
        (l0, h0), (l1, h1) = tried[-2] if len(tried) > 1 else (None, None), tried[-1]
        lam = l1 - h1 * (l1 - l0) / (h1 - h0) if len(tried) > 1 and h1 != h0 else lam_at_t
    return (kernel if cert.passed else None), {
        "seconds": time.perf_counter() - begin, "rounds": rounds, "solves": solves,
        "factorisations": factor.factorisations, "certified": cert.passed,
        "kkt_worst": cert.worst}


def main() -> None:
    mesh = msk.load_mesh("bunny")
    # benchmarks/bench_solvers.py's five centres
    centres = [int(c) for c in np.random.default_rng(0).integers(0, mesh.n_vertices, 5)]
    rows = []
    for centre, scale in [(c, SCALE) for c in centres] + [(centres[0], SCALE / 2)]:
        problem = qp.kernel_problem(mesh, centre, "biharmonic", scale * tmax(mesh, centre, "biharmonic"))
        reference = qp.solve(problem, "clarabel-faer")
        f, info = orthant_newton(mesh, problem)
        rows.append({"mesh": mesh.name, "vertices": mesh.n_vertices, "centre": centre, "scale": scale,
                     "zeros": int((np.abs(reference.f) <= SUPPORT_TOL).sum()),
                     "clarabel_faer_seconds": reference.seconds} | info | {
                     "speedup_vs_faer": reference.seconds / info["seconds"],
                     "max_abs_diff": np.nan if f is None else float(np.abs(f - reference.f).max())})
        print(rows[-1], flush=True)
    table = pd.DataFrame(rows)
    out = Path("benchmarks/out")
    out.mkdir(parents=True, exist_ok=True)
    with atomic_path(out / "bench_orthant_newton.csv") as tmp:
        table.to_csv(tmp, index=False)
    print(table.to_markdown(index=False, floatfmt=".3g"))


if __name__ == "__main__":
    main()

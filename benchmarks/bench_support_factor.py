"""Benchmark: the active set's linear algebra (msk.factor.SupportFactor), not a test.

On the 28K bunny at the first of bench_solvers.py's seeded centres, P_t (nonneg) at t_max/256 to
t_max/4, on the support of the coarse kernel (:func:`msk.coarse.coarse_kernel`, the active set's
start on large supports):

- one factorisation of ``Q_BB`` by QDLDL and by CHOLMOD (cholespy), the two factorisers of
  :class:`msk.factor.SupportFactor` (:data:`msk.factor.CHOLMOD_FROM`), and a solve with each, one
  right-hand side and (CHOLMOD) blocks of 16 and 128 (seconds per column);
- at t_max/4, the active set from that start with the Schur-complement updates (:data:`msk.factor.MAX_DRIFT`)
  and with a factorisation at every iteration (``MAX_DRIFT = 0``): iterations, factorisations,
  seconds, and the largest difference between the two kernels.

Medians of ``--repeats`` runs (default 3). Writes ``benchmarks/out/bench_support_factor.csv`` and
prints it. Run from the repository root::

    .venv/bin/python benchmarks/bench_support_factor.py
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
import pandas as pd
import scipy.sparse as sp

import msk
from msk import coarse, factor, local, qp
from msk.certificate import SUPPORT_TOL
from msk.repro.workflow import write_table

SCALES = [1 / 256, 1 / 64, 1 / 16, 1 / 4]      # t / t_max of P_t; the active set runs at the last


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    mesh = msk.load_mesh("bunny")
    y = int(np.random.default_rng(0).integers(0, mesh.n_vertices, 5)[0])
    rows = []
    for scale in SCALES:
        problem = qp.kernel_problem(mesh, y, "prebiharmonic", scale * mesh.area)
        guess = coarse.coarse_kernel(mesh, problem)
        region = np.abs(guess) > SUPPORT_TOL
        region[y] = True
        B = np.flatnonzero(region)
        B = B[B != y]
        Q = factor.SupportFactor(problem.L, problem.w).block(B, B)
        for name, measure in (("qdldl", _qdldl), ("cholmod", _cholmod)):
            rows.append(_median(args.repeats, lambda measure=measure, Q=Q: measure(Q))
                        | {"what": name, "scale": scale, "support": len(B)})
    kernels = {}
    for name, drift in (("active set, Schur updates", factor.MAX_DRIFT),
                        ("active set, a factorisation per iteration", 0)):
        def run(drift=drift, name=name):
            factor.MAX_DRIFT = drift
            begin = time.perf_counter()
            f, _, info = local.active_set(problem, region, None, budget=1e9)
            kernels[name] = f
            return {"seconds": time.perf_counter() - begin, "iterations": info["iterations"],
                    "factorisations": info["factorisations"]}
        limit = factor.MAX_DRIFT
        rows.append(_median(args.repeats, run) | {"what": name, "scale": scale, "support": len(B)})
        factor.MAX_DRIFT = limit
    first, second = kernels.values()
    rows[-1]["max_abs_diff"] = float(np.abs(first - second).max())
    table = pd.DataFrame(rows)
    out = Path("benchmarks/out")
    out.mkdir(parents=True, exist_ok=True)
    write_table(table, out / "bench_support_factor.csv")
    print(table.to_markdown(index=False, floatfmt=".3g"))


def _median(repeats: int, measure) -> dict:
    runs = [measure() for _ in range(repeats)]
    return {key: float(np.median([r[key] for r in runs])) for key in runs[0]}


def _qdldl(Q) -> dict:
    import qdldl

    begin = time.perf_counter()
    solver = qdldl.Solver(sp.triu(Q, format="csc"), upper=True)
    row = {"factorise_seconds": time.perf_counter() - begin}
    b = np.ones(Q.shape[0])
    begin = time.perf_counter()
    for _ in range(16):
        solver.solve(b)
    return row | {"solve_seconds_per_column_1": (time.perf_counter() - begin) / 16}


def _cholmod(Q) -> dict:
    from cholespy import CholeskySolverD, MatrixType

    C = Q.tocoo()
    begin = time.perf_counter()
    solver = CholeskySolverD(Q.shape[0], C.row.astype(np.int32), C.col.astype(np.int32),
                             C.data, MatrixType.COO)
    row = {"factorise_seconds": time.perf_counter() - begin}
    for k in (1, 16, 128):
        b = np.ones((Q.shape[0], k)) if k > 1 else np.ones(Q.shape[0])
        x = np.zeros_like(b)
        begin = time.perf_counter()
        for _ in range(16 if k == 1 else 2):
            solver.solve(b, x)
        row[f"solve_seconds_per_column_{k}"] = (time.perf_counter() - begin) / (
            (16 if k == 1 else 2) * k)
    return row


if __name__ == "__main__":
    main()

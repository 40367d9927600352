"""Benchmark: the active set on large supports, from three starts, against whole-mesh Clarabel.

On the 28K-vertex bunny (or ``--mesh``), at the first of bench_solvers.py's seeded centres, P_t (nonneg) at
t_max/16 and t_max/4 and B_t at t_max/64, t_max/16 and t_max/4: whole-mesh ``clarabel-faer`` (the
baseline and the reference kernel), then :func:`msk.local.active_set` (up to 40 iterations, no
budget) from

- ``reference``: the reference kernel's own support and signs;
- ``coarse``: the support and signs of the coarse problem's kernel at budget t
  (:func:`msk.coarse.coarse_kernel`), the cold start of ``auto`` on supports this large;
- ``whole``: every vertex;

(with the number of factorisations each took: :class:`msk.factor.SupportFactor` updates the others)
and ``auto`` itself. Prints and writes ``benchmarks/out/bench_large_support[_MESH].csv``: per row
the start, iterations, whether it converged, seconds, the ratio to the baseline's seconds and the
largest difference to the reference. Run from the repository root::

    .venv/bin/python benchmarks/bench_large_support.py [--mesh human-subdivided50000] [--starts coarse]

(``--mesh``: a name of :func:`msk.load_mesh` or of the hard-mesh corpus,
:data:`msk.repro.hard_meshes.CORPUS`; the bunny by default. ``--starts``: the starts to run, comma
separated, all three by default.)
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
import pandas as pd

from msk import coarse, local, qp
from msk.certificate import SUPPORT_TOL
from msk.kernel import kernel, tmax
from msk.repro import hard_meshes
from msk.repro.workflow import write_table

CELLS = [("prebiharmonic", 1 / 16), ("prebiharmonic", 1 / 4), ("biharmonic", 1 / 64),
         ("biharmonic", 1 / 16), ("biharmonic", 1 / 4)]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--mesh", default="bunny", help="mesh name (default: bunny)")
    parser.add_argument("--starts", default="reference,coarse,whole",
                        help="comma-separated starts of the active set (default: all three)")
    args = parser.parse_args()
    out = Path("benchmarks/out")
    out.mkdir(parents=True, exist_ok=True)
    mesh = hard_meshes.load(args.mesh)
    mesh.laplacian, mesh.vertex_areas, mesh.adjacency  # noqa: B018
    y = int(np.random.default_rng(0).integers(0, mesh.n_vertices, 5)[0])
    rows = []
    for kind, scale in CELLS:
        t_max = tmax(mesh, y, kind)
        exact = kind == "biharmonic"
        problem = qp.Problem(L=mesh.laplacian, w=np.asarray(mesh.vertex_areas), y=y,
                             t=scale * t_max, zero_mean=exact,
                             formulation="exact" if exact else "nonneg")
        begin = time.perf_counter()
        reference = qp.solve(problem, "clarabel-faer").f
        baseline = time.perf_counter() - begin
        base = {"kind": kind, "scale": scale, "centre": y, "baseline_seconds": baseline,
                "support": int((np.abs(reference) > SUPPORT_TOL).sum())}
        rows.append(base | {"start": "clarabel-faer (baseline)", "seconds": baseline})
        support = np.abs(reference) > SUPPORT_TOL
        guess = coarse.coarse_kernel(mesh, problem)
        predicted = np.abs(guess) > SUPPORT_TOL
        predicted[y] = True
        starts = {"reference": (support, np.sign(reference)), "coarse": (predicted, np.sign(guess)),
                  "whole": (np.ones(mesh.n_vertices, bool), None)}
        for name in args.starts.split(","):
            region, signs = starts[name]
            begin = time.perf_counter()
            f, _, info = local.active_set(problem, region, signs if exact else None,
                                          patience=40, max_iter=40, budget=1e9)
            seconds = time.perf_counter() - begin
            rows.append(base | {"start": name, "start_vertices": int(region.sum()),
                                "iterations": info["iterations"],
                                "factorisations": info["factorisations"],
                                "converged": info.get("converged", True), "seconds": seconds,
                                "max_abs_diff": np.abs(f - reference).max() if f is not None
                                else np.nan})
            print(rows[-1], flush=True)
        begin = time.perf_counter()
        auto = kernel(mesh, y, kind, scale=scale, t_max=t_max)
        rows.append(base | {"start": "auto", "seconds": time.perf_counter() - begin,
                            "method": auto.solver if auto.solver != "local"
                            else auto.attempts[-1]["method"],
                            "max_abs_diff": np.abs(auto.values - reference).max()})
        print(rows[-1], flush=True)
    table = pd.DataFrame(rows)
    table["ratio_to_baseline"] = table.seconds / table.baseline_seconds
    name = "" if args.mesh == "bunny" else f"_{args.mesh}"
    write_table(table, out / f"bench_large_support{name}.csv")
    print(table.drop(columns=["centre", "baseline_seconds"]).to_markdown(index=False,
                                                                        floatfmt=".3g"))


if __name__ == "__main__":
    main()

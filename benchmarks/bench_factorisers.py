"""Benchmark: Clarabel's two factorisers on the whole mesh, by mesh size (not a test).

``solver="clarabel"`` (QDLDL, Clarabel's default) against ``solver="clarabel-faer"`` (its
supernodal factoriser) on the bunny brought to 2K, 6K, 12K vertices (:func:`msk.repro.timing.resized`)
and as it comes (28K), P_t and B_t at t = t_max/4 at the vertex nearest the bunny's centroid:
where faer starts to pay, which sets :data:`msk.qp.FAER_FROM`. Writes
``benchmarks/out/bench_factorisers.csv`` (one row per mesh and kind: seconds of each and their
ratio) and prints it. Run from the repository root::

    .venv/bin/python benchmarks/bench_factorisers.py
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

import msk
from msk import qp
from msk.io import atomic_path
from msk.kernel import tmax
from msk.repro.timing import resized

SIZES = [2000, 6000, 12000, None]      # None: the bunny as it comes
KINDS = ["prebiharmonic", "biharmonic"]
SCALE = 1 / 4


def main() -> None:
    bunny = msk.load_mesh("bunny")
    rows = []
    for size in SIZES:
        mesh = bunny if size is None else resized(bunny, size)
        y = int(np.argmin(np.linalg.norm(mesh.V - mesh.V.mean(axis=0), axis=1)))
        for kind in KINDS:
            problem = qp.Problem(mesh.laplacian, np.asarray(mesh.vertex_areas), y,
                                 SCALE * tmax(mesh, y, kind), zero_mean=kind == "biharmonic",
                                 formulation="exact" if kind == "biharmonic" else "nonneg")
            seconds = {name: qp.solve(problem, name).seconds
                       for name in ("clarabel", "clarabel-faer")}
            rows.append({"mesh": mesh.name, "vertices": mesh.n_vertices, "kind": kind,
                         "scale": SCALE, "qdldl_seconds": seconds["clarabel"],
                         "faer_seconds": seconds["clarabel-faer"],
                         "qdldl_over_faer": seconds["clarabel"] / seconds["clarabel-faer"]})
            print(rows[-1], flush=True)
    table = pd.DataFrame(rows)
    out = Path("benchmarks/out")
    out.mkdir(parents=True, exist_ok=True)
    with atomic_path(out / "bench_factorisers.csv") as tmp:
        table.to_csv(tmp, index=False)
    print(table.to_markdown(index=False, floatfmt=".3g"))


if __name__ == "__main__":
    main()

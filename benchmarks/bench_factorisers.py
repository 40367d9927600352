"""Benchmark: Clarabel's two factorisers on the whole mesh, by mesh and size (not a test).

``solver="clarabel"`` (QDLDL, Clarabel's default) against ``solver="clarabel-faer"`` (its
supernodal factoriser), B_t at t = t_max/16 at the vertex nearest the centroid, on the bunny
brought to 2K, 6K, 12K, 53K vertices (:func:`msk.repro.timing.resized`) and as it comes (28K), the
human remeshed to 25K and 50K, and the subdivided human of the hard-mesh corpus (53.5K): the
seconds of each, beside :func:`msk.qp.elimination_flops` of the mesh: where faer pays, which
sets :data:`msk.qp.FAER_FROM` and :data:`msk.qp.FAER_FILL`, and the factoriser
:func:`msk.qp.clarabel_for` picks. Writes
``benchmarks/out/bench_factorisers.csv`` and prints it. Run from the repository root::

    .venv/bin/python benchmarks/bench_factorisers.py
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from msk import qp
from msk.io import atomic_path
from msk.kernel import tmax
from msk.repro import hard_meshes
from msk.repro.timing import resized

MESHES = [("bunny", 2000), ("bunny", 6000), ("bunny", 12000), ("bunny", None), ("bunny", 53000),
          ("human", 25000), ("human", 50000), ("human-subdivided50000", None)]
SCALE = 1 / 16


def _mesh(name: str, size: int | None):
    mesh = hard_meshes.load(name)
    return mesh if size is None else resized(mesh, size)


def main() -> None:
    rows = []
    for name, size in MESHES:
        mesh = _mesh(name, size)
        y = int(np.argmin(np.linalg.norm(mesh.V - mesh.V.mean(axis=0), axis=1)))
        problem = qp.kernel_problem(mesh, y, "biharmonic", SCALE * tmax(mesh, y, "biharmonic"))
        seconds = {solver: qp.solve(problem, solver).seconds
                   for solver in ("clarabel", "clarabel-faer")}
        rows.append({"mesh": name, "vertices": mesh.n_vertices, "kind": "biharmonic",
                     "scale": SCALE,
                     "elimination_flops_per_vertex": qp.elimination_flops(mesh.laplacian),
                     "qdldl_seconds": seconds["clarabel"],
                     "faer_seconds": seconds["clarabel-faer"],
                     "faer_over_qdldl": seconds["clarabel-faer"] / seconds["clarabel"],
                     "clarabel_for": qp.clarabel_for(mesh.laplacian)})
        print(rows[-1], flush=True)
    table = pd.DataFrame(rows)
    out = Path("benchmarks/out")
    out.mkdir(parents=True, exist_ok=True)
    with atomic_path(out / "bench_factorisers.csv") as tmp:
        table.to_csv(tmp, index=False)
    print(table.to_markdown(index=False, floatfmt=".3g"))


if __name__ == "__main__":
    main()

"""Benchmark: the cotan and the intrinsic Delaunay Laplacian on meshes with slivers (not a test).

Meshes: the cow with 20 needles (20 vertices, none adjacent, each moved to within 1e-9 of a
neighbour; seed 0), the bunny decimated to 3,000 vertices (the first valid seed of 0..9) and the
human subdivided once (midpoint, 53K vertices). On each, with each Laplacian: the stiffness
(:attr:`msk.Mesh.quality`), then P_t and B_t at t = t_max / 16 (solver "auto") at the stiffest
vertex of the cotan operator: wall seconds, whether the KKT certificate passed, and the RMS
difference between the two Laplacians' kernels, weighted by the cotan vertex areas and relative to
the cotan kernel's RMS (none where either failed). Writes ``benchmarks/out/bench_laplacians.csv``
and prints it. Run from the repository root::

    .venv/bin/python benchmarks/bench_laplacians.py
"""

from __future__ import annotations

import time
from pathlib import Path

import cvxpy.error
import numpy as np
import pandas as pd

import msk
from msk import variants
from msk.errors import SolverError
from msk.io import atomic_path

SCALE = 1 / 16
KINDS = ["prebiharmonic", "biharmonic"]
LAPLACIANS = ["cotan", "intrinsic-delaunay"]


def with_needles(mesh: msk.Mesh, count: int, *, seed: int, gap: float = 1e-9) -> msk.Mesh:
    """``mesh`` with ``count`` vertices, no two adjacent, moved to within ``gap`` of a neighbour."""
    rng = np.random.default_rng(seed)
    V = np.array(mesh.V)
    taken = np.zeros(mesh.n_vertices, bool)
    moved = 0
    for i in rng.permutation(mesh.n_vertices):
        ring = mesh.ring([i])
        if taken[ring].any():
            continue
        j = int(mesh.adjacency[i].indices[0])
        V[i] = V[j] + gap * (V[i] - V[j]) / np.linalg.norm(V[i] - V[j])
        taken[ring] = True
        moved += 1
        if moved == count:
            break
    return msk.Mesh(V, mesh.F, name=f"{mesh.name}-{count}needles")


def meshes() -> list[msk.Mesh]:
    return [with_needles(msk.load_mesh("cow"), 20, seed=0),
            variants.first_valid_decimation(msk.load_mesh("bunny"), 3000, seeds=range(10)).mesh,
            variants.subdivided(msk.load_mesh("human"), 50000).mesh]


def solve(mesh: msk.Mesh, y: int, kind: str) -> tuple[np.ndarray | None, float, bool]:
    """``(values, or None when no solver certified one; wall seconds; certified)`` of one kernel."""
    start = time.perf_counter()
    try:
        k = msk.kernel(mesh, y, kind, scale=SCALE)
    except (SolverError, cvxpy.error.SolverError):  # cvxpy's escapes msk.kernel's fallbacks (a bug)
        return None, time.perf_counter() - start, False
    return k.values, time.perf_counter() - start, k.certificate.passed


def main() -> None:
    rows = []
    for cotan in meshes():
        y = int(np.argmax(cotan.laplacian.diagonal() / cotan.vertex_areas))
        w = cotan.vertex_areas
        values = {}
        for laplacian in LAPLACIANS:
            mesh = cotan.with_laplacian(laplacian)
            q = mesh.quality
            for kind in KINDS:
                f, seconds, certified = solve(mesh, y, kind)
                values[laplacian, kind] = f
                rows.append({"mesh": mesh.name, "vertices": mesh.n_vertices, "laplacian": laplacian,
                             "stiffness": q.stiffness, "needles": q.needles, "caps": q.caps, "y": y,
                             "kind": kind, "seconds": seconds, "certified": certified})
                print(rows[-1], flush=True)
        for kind in KINDS:
            a, b = values["intrinsic-delaunay", kind], values["cotan", kind]
            diff = np.nan if a is None or b is None else np.sqrt((w @ (a - b) ** 2) / (w @ b**2))
            for row in rows[-4:]:
                if row["kind"] == kind:
                    row["relative_rms_difference"] = diff
    table = pd.DataFrame(rows)
    out = Path("benchmarks/out")
    out.mkdir(parents=True, exist_ok=True)
    with atomic_path(out / "bench_laplacians.csv") as tmp:
        table.to_csv(tmp, index=False)
    print(table.to_markdown(index=False, floatfmt=".3g"))


if __name__ == "__main__":
    main()

"""Benchmark: B_t from ADMM's zero band (msk.splitting, then msk.local's active set) (not a test).

On the 28K bunny (or ``--mesh``) at bench_solvers.py's five seeded centres (or ``--centres``), B_t at
t_max/16 (or ``--scale``):

- whole-mesh ``clarabel-faer``: the baseline's seconds and the reference kernel;
- ADMM's iterate (:func:`msk.splitting.admm`): its seconds, its zeros, at how many vertices of the
  reference's support it is zero (``zero_off_band``) and at how many of its band (zeros) it is not
  (``nonzero_in_band``), at how many it is nonzero with the wrong sign (``wrong_sign``), its largest
  difference to the reference;
- the local stage (:func:`msk.local._by_splitting`, ADMM then the active set and
  :func:`msk.local._settle`): whether it certified, iterations, factorisations, vertices settled,
  seconds, its largest difference to the reference;
- ``auto`` as a user calls it (``msk.kernel``), with its method: seconds and the speed-up over the
  baseline.

``--force`` runs the local stage also where ``auto`` does not try it (the stiffness gate,
:data:`msk.local.SPLIT_STIFFNESS`), to measure why not. ``--sweep`` instead runs ADMM alone at the
first centre for several :data:`msk.splitting.RHO_PER_LAM`. ``--rings N`` starts the active set from
ADMM's support grown by N rings (:data:`msk.local.SPLIT_RINGS`; a ``rings`` column and a ``_ringsN``
file); ``--edge-rings N`` settles a band's edge of N rings (:data:`msk.local.EDGE_RINGS`, 0: none;
an ``_edgeN`` file). ``--size N`` brings the mesh to about N vertices as Table 1 does
(:func:`msk.repro.timing.resized`; a ``_N`` file). ``--trace`` runs the local stage alone and lists
each call of :func:`msk.local._settle` (its free vertices, the support it returns; a ``_trace``
file). ``--stiffness`` prints the stiffness per vertex of the meshes :mod:`msk.local` names for the
gate. Writes ``benchmarks/out/bench_splitting[_MESH].csv`` (``_sweep``, ``_stiffness``).
Run from the repository root::

    .venv/bin/python benchmarks/bench_splitting.py [--mesh NAME] [--centres 1,2] [--scale 1/16]
        [--size N] [--force] [--rings N] [--edge-rings N] [--sweep] [--trace] [--stiffness]
"""

from __future__ import annotations

import argparse
import time
from fractions import Fraction
from pathlib import Path

import numpy as np
import pandas as pd

import msk
from msk import local, qp, splitting
from msk.certificate import SUPPORT_TOL
from msk.kernel import kernel, tmax
from msk.quality import stiffness
from msk.repro import hard_meshes
from msk.repro.timing import resized
from msk.repro.workflow import write_table

SWEEP = [2.0, 6.0, 20.0, 60.0, 200.0]


def _band(g, reference) -> dict:
    band = np.abs(reference) <= SUPPORT_TOL
    return {"zeros_reference": int(band.sum()), "zeros_admm": int((g == 0).sum()),
            "zero_off_band": int(((g == 0) & ~band).sum()),
            "nonzero_in_band": int((band & (g != 0)).sum()),
            "wrong_sign": int(((g != 0) & ~band & (np.sign(g) != np.sign(reference))).sum()),
            "admm_max_diff": float(np.abs(g - reference).max())}


def _row(mesh, y, scale, force: bool) -> dict:
    t_max = tmax(mesh, y, "biharmonic")
    problem = qp.kernel_problem(mesh, y, "biharmonic", scale * t_max)
    baseline = qp.solve(problem, "clarabel-faer")
    row = {"mesh": mesh.name, "vertices": mesh.n_vertices, "centre": y, "scale": scale,
           "clarabel_faer_seconds": baseline.seconds}
    start = time.perf_counter()
    g = splitting.admm(problem)
    row |= {"admm_seconds": time.perf_counter() - start} | _band(g, baseline.f)
    region, _, _ = local.start_region(mesh, problem)
    row["coarse_zeros"] = int(problem.n - region.sum())
    if local.well_shaped(problem) or force:
        found = local._by_splitting(mesh, problem, None, time.perf_counter(), [])
        stage = found.attempts[-1]
        row |= {"local_certified": found.f is not None, "local_seconds": found.seconds,
                "iterations": stage["iterations"], "factorisations": stage["factorisations"],
                "settled": stage["settled"],
                "local_max_diff": (float(np.abs(found.f - baseline.f).max())
                                   if found.f is not None else np.nan)}
    start = time.perf_counter()
    auto = kernel(mesh, y, "biharmonic", scale=scale, t_max=t_max)
    seconds = time.perf_counter() - start
    method = auto.attempts[-1].get("method", auto.solver) if auto.solver == "local" else auto.solver
    row |= {"auto_seconds": seconds, "auto_method": method,
            "auto_max_diff": float(np.abs(auto.values - baseline.f).max()),
            "speedup_vs_faer": baseline.seconds / seconds}
    return row


def _sweep(mesh, y, scale) -> list[dict]:
    problem = qp.kernel_problem(mesh, y, "biharmonic", scale * tmax(mesh, y, "biharmonic"))
    reference = qp.solve(problem, "clarabel-faer").f
    rows, kept = [], splitting.RHO_PER_LAM
    try:
        for ratio in SWEEP:
            splitting.RHO_PER_LAM = ratio
            start = time.perf_counter()
            g = splitting.admm(problem)
            rows.append({"mesh": mesh.name, "centre": y, "scale": scale, "rho_per_lam": ratio,
                         "admm_seconds": time.perf_counter() - start} | _band(g, reference))
            print(rows[-1], flush=True)
    finally:
        splitting.RHO_PER_LAM = kept
    return rows


def _trace(mesh, y, scale) -> list[dict]:
    """The local stage alone, one row per call of msk.local._settle: its free vertices (ADMM's
    zeros or the band's edge first, then each step's changes and their ring) and the support it
    returns; then the stage's outcome."""
    problem = qp.kernel_problem(mesh, y, "biharmonic", scale * tmax(mesh, y, "biharmonic"))
    rows, settle = [], local._settle

    def traced(problem, active, s, free, factor, keep=False):
        start = time.perf_counter()
        out = settle(problem, active, s, free, factor, keep)
        rows.append({"mesh": mesh.name, "centre": y, "scale": scale, "call": len(rows) + 1,
                     "free": int(free.sum()), "keep": keep,
                     "support": np.nan if out is None else int(out[0].sum()),
                     "seconds": time.perf_counter() - start})
        print(rows[-1], flush=True)
        return out

    local._settle = traced
    try:
        found = local._by_splitting(mesh, problem, None, time.perf_counter(), [])
    finally:
        local._settle = settle
    stage = found.attempts[-1]
    rows.append({"mesh": mesh.name, "centre": y, "scale": scale, "call": "stage",
                 "certified": found.f is not None, "iterations": stage.get("iterations"),
                 "factorisations": stage.get("factorisations"), "seconds": found.seconds})
    return rows


def _stiffness() -> list[dict]:
    bunny = msk.load_mesh("bunny")
    meshes = [("bunny 3K", resized(bunny, 3000)), ("bunny", bunny), ("bunny 53K", resized(bunny, 53000)),
              ("sphere(4)", msk.sphere(4)), ("patch(41)", msk.patch(41)), ("cow", msk.load_mesh("cow")),
              ("human", msk.load_mesh("human")),
              ("human-subdivided50000", hard_meshes.build("human-subdivided50000"))]
    return [{"mesh": name, "vertices": m.n_vertices,
             "stiffness_per_vertex": stiffness(m.laplacian, m.vertex_areas) / m.n_vertices}
            for name, m in meshes]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--mesh", default="bunny")
    parser.add_argument("--centres", help="comma separated vertices (default: bench_solvers.py's five)")
    parser.add_argument("--scale", default="1/16", help="t / t_max (default 1/16)")
    parser.add_argument("--size", type=int, help="the mesh brought to about this many vertices, as Table 1's")
    parser.add_argument("--force", action="store_true", help="run the local stage past the stiffness gate")
    parser.add_argument("--rings", type=int, help="rings added to ADMM's support (default: SPLIT_RINGS)")
    parser.add_argument("--edge-rings", type=int,
                        help="rings of a band's edge settled (default: EDGE_RINGS; 0: none)")
    parser.add_argument("--sweep", action="store_true", help="ADMM alone at several RHO_PER_LAM")
    parser.add_argument("--trace", action="store_true",
                        help="the local stage alone, each call of _settle (no baseline)")
    parser.add_argument("--stiffness", action="store_true", help="stiffness per vertex of the gate's meshes")
    args = parser.parse_args()
    out = Path("benchmarks/out")
    out.mkdir(parents=True, exist_ok=True)
    if args.stiffness:
        table = pd.DataFrame(_stiffness())
        write_table(table, out / "bench_splitting_stiffness.csv")
        print(table.to_markdown(index=False, floatfmt=".3g"))
        return
    mesh = hard_meshes.load(args.mesh)
    mesh = resized(mesh, args.size) if args.size else mesh
    scale = float(Fraction(args.scale))
    centres = ([int(c) for c in args.centres.split(",")] if args.centres else
               [int(c) for c in np.random.default_rng(0).integers(0, mesh.n_vertices, 5)])
    suffix = ("" if args.mesh == "bunny" else f"_{args.mesh}") + (f"_{args.size}" if args.size else "")
    if args.sweep:
        table = pd.DataFrame(_sweep(mesh, centres[0], scale))
        write_table(table, out / f"bench_splitting{suffix}_sweep.csv")
    elif args.trace:
        table = pd.DataFrame([row for y in centres for row in _trace(mesh, y, scale)])
        write_table(table, out / f"bench_splitting{suffix}_trace.csv")
    else:
        kept = local.SPLIT_RINGS, local.EDGE_RINGS
        local.SPLIT_RINGS = kept[0] if args.rings is None else args.rings
        local.EDGE_RINGS = kept[1] if args.edge_rings is None else args.edge_rings
        suffix += "" if args.rings is None else f"_rings{args.rings}"
        suffix += "" if args.edge_rings is None else f"_edge{args.edge_rings}"
        rows = []
        try:
            for y in centres:
                rows.append(_row(mesh, y, scale, args.force)
                            | {"rings": local.SPLIT_RINGS, "edge_rings": local.EDGE_RINGS})
                print(rows[-1], flush=True)
        finally:
            local.SPLIT_RINGS, local.EDGE_RINGS = kept
        table = pd.DataFrame(rows)
        write_table(table, out / f"bench_splitting{suffix}.csv")
        print(f"median speed-up of auto over clarabel-faer: {table.speedup_vs_faer.median():.2f}")
    print(table.to_markdown(index=False, floatfmt=".3g"))


if __name__ == "__main__":
    main()

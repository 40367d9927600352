"""Benchmark: ``solver="auto"`` (msk.local) against Clarabel on the whole mesh (not a test).

On the 28K-vertex bunny, five centres drawn by ``np.random.default_rng(0)``, P_t and B_t at scales
1/256, 1/64, 1/16, 1/4 and 1, each kernel by ``auto`` and on the whole mesh by ``clarabel``
(Clarabel as it comes: the baseline) and ``clarabel-faer`` (its supernodal factoriser, which
``auto`` uses for its whole-mesh fallback on meshes this large), all at the same (default)
tolerance. Writes

- ``benchmarks/out/bench_solvers.csv``: one row per measurement (kind, scale, centre, solver, method,
  seconds, support_vertices, max_abs_diff_vs_clarabel, kkt_worst);
- ``benchmarks/out/bench_solvers_summary.csv``: medians per (kind, scale, solver) and speed-ups;
- ``benchmarks/out/bench_solvers_extra.csv``: a 20-scale family against one kernel at t_max and
  one whole-mesh ``clarabel-faer`` kernel at t_max/4 (the target: at most twice that), a fixed
  absolute t on the bunny against the bunny subdivided once (112K vertices), and peak memory;
- with ``--results PATH`` (the workflow's rule bench_solvers), all of them in one tidy CSV there.
- with ``--family``, only the family and the kernels it is compared with (about four minutes):
  ``benchmarks/out/bench_solvers_family.csv``;
- with ``--cells biharmonic:1/16,...``, only those (kind, scale) cells at the five centres, by
  ``auto`` and both Clarabels: ``benchmarks/out/bench_solvers_cells.csv`` (per kernel) and
  ``bench_solvers_cells_summary.csv`` (medians and speed-ups, as the summary's).

t_max is computed once per centre and passed to both solvers (its time is reported apart); the
mesh's Laplacian, areas and adjacency are built before timing. Run from the repository root::

    .venv/bin/python benchmarks/bench_solvers.py [--quick | --family | --cells KIND:SCALE,...]
"""

from __future__ import annotations

import argparse
import multiprocessing
import time
import tracemalloc
from concurrent.futures import ProcessPoolExecutor
from fractions import Fraction
from pathlib import Path

import numpy as np
import pandas as pd

import msk
from msk import variants
from msk.errors import SolverError
from msk.io import atomic_path
from msk.kernel import kernel, kernels, tmax

SCALES = [1 / 256, 1 / 64, 1 / 16, 1 / 4, 1.0]
KINDS = ["prebiharmonic", "biharmonic"]
SUPPORT_AREA = {"prebiharmonic": 5.4, "biharmonic": 17.0}   # support area / t (measured)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true",
                        help="2 centres, no Clarabel above scale 1/64, a 5-scale family")
    parser.add_argument("--out", default="benchmarks/out", help="output folder (default benchmarks/out/)")
    parser.add_argument("--results", help="also write one tidy CSV of the summary (medians, speed-ups) "
                        "and the extra measures (family, refinement, peak memory) there")
    parser.add_argument("--results-md", help="and its Markdown rendering there")
    parser.add_argument("--memory", action="store_true",
                        help="only the peak-memory rows, replaced in bench_solvers_extra.csv")
    parser.add_argument("--family", action="store_true",
                        help="only the 20-scale family at the first centre and the kernels it is "
                        "compared with, into bench_solvers_family.csv")
    parser.add_argument("--cells", help="only these kind:scale cells, comma separated (e.g. "
                        "biharmonic:1/16), into bench_solvers_cells[_summary].csv")
    args = parser.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    bunny = _prepared(msk.load_mesh("bunny"))
    centres = [int(c) for c in np.random.default_rng(0).integers(0, bunny.n_vertices, 5)]
    if args.quick:
        centres = centres[:2]
    if args.memory:
        path = out / "bench_solvers_extra.csv"
        kept = pd.read_csv(path) if path.exists() else pd.DataFrame({"measure": []})
        rows = pd.DataFrame(_memory(centres[0], quick=args.quick))
        pd.concat([kept[kept.measure != "memory"], rows]).to_csv(path, index=False)
        print(rows.to_markdown(index=False, floatfmt=".4g"))
        return

    if args.family:
        rows = pd.DataFrame(_family(bunny, centres[0], _baselines(bunny, centres[0]), 20))
        rows.to_csv(out / "bench_solvers_family.csv", index=False)
        print(rows.to_markdown(index=False, floatfmt=".4g"))
        return

    if args.cells:
        cells = [(kind, float(Fraction(scale))) for kind, scale in
                 (cell.split(":") for cell in args.cells.split(","))]
        table = pd.DataFrame(_table(bunny, centres, quick=False, cells=cells))
        table.to_csv(out / "bench_solvers_cells.csv", index=False)
        summary = _summary(table)
        summary.to_csv(out / "bench_solvers_cells_summary.csv", index=False)
        print(summary.to_markdown(index=False, floatfmt=".3g"))
        return

    rows = _table(bunny, centres, quick=args.quick)
    table = pd.DataFrame(rows)
    table.to_csv(out / "bench_solvers.csv", index=False)
    summary = _summary(table)
    summary.to_csv(out / "bench_solvers_summary.csv", index=False)
    print(summary.to_markdown(index=False, floatfmt=".3g"))

    extra = []
    for measure in (lambda: _refinement(bunny, centres[0]),
                    lambda: _memory(centres[0], quick=args.quick),
                    lambda: _family(bunny, centres[0], table, 5 if args.quick else 20)):
        extra += measure()
        pd.DataFrame(extra).to_csv(out / "bench_solvers_extra.csv", index=False)
    print()
    print(pd.DataFrame(extra).to_markdown(index=False, floatfmt=".4g"))
    if args.results:
        _results(summary, pd.DataFrame(extra), args.results, args.results_md)


def _results(summary: pd.DataFrame, extra: pd.DataFrame, csv_path, md_path) -> None:
    """One tidy table: a row per (kind, scale) of medians and speed-ups (measure "speedup"), then
    the family, refinement and peak-memory rows; Markdown beside it (the memory rows apart)."""
    from msk.repro.workflow import pipe_table, write_table

    table = pd.concat([summary.assign(measure="speedup"), extra], ignore_index=True)
    table = table[["measure"] + [c for c in table.columns if c != "measure"]]
    write_table(table, csv_path)
    if md_path:
        memory = extra[extra.measure == "memory"].dropna(axis=1, how="all")
        text = (pipe_table(summary, ".3g") + "\n\nPeak memory of one kernel:\n\n"
                + pipe_table(memory, ".4g") + "\n")
        with atomic_path(md_path) as tmp:
            Path(tmp).write_text(text)


def _prepared(mesh):
    """Build the cached operators before any timing."""
    mesh.laplacian, mesh.vertex_areas, mesh.adjacency  # noqa: B018
    return mesh


def _table(mesh, centres, *, quick: bool, cells=None) -> list[dict]:
    """Per kernel rows at every kind and scale, or only the (kind, scale) ``cells``."""
    rows = []
    for kind in KINDS:
        if cells is not None and kind not in {k for k, _ in cells}:
            continue
        for y in centres:
            start = time.perf_counter()
            t_max = tmax(mesh, y, kind)
            rows.append({"kind": kind, "scale": np.nan, "centre": y, "solver": "tmax",
                         "method": "tmax", "seconds": time.perf_counter() - start})
            for scale in SCALES if cells is None else [s for k, s in cells if k == kind]:
                auto = _timed(mesh, y, kind, scale, t_max, "auto")
                reference = faer = None
                if not (quick and scale > 1 / 64):
                    reference = _timed(mesh, y, kind, scale, t_max, "clarabel")
                    faer = _timed(mesh, y, kind, scale, t_max, "clarabel-faer")
                for name, found in (("auto", auto), ("clarabel", reference),
                                    ("clarabel-faer", faer)):
                    if found is None:
                        continue
                    k, seconds = found
                    row = {"kind": kind, "scale": scale, "centre": y, "solver": name,
                           "seconds": seconds}
                    if k is not None:
                        diff = (np.abs(k.values - reference[0].values).max()
                                if reference is not None and reference[0] is not None else np.nan)
                        row |= {"method": _method(k), "support_vertices": int(k.support.sum()),
                                "max_abs_diff_vs_clarabel": diff,
                                "kkt_worst": k.certificate.worst}
                    else:
                        row["method"] = "failed"
                    rows.append(row)
                    print(f"{kind:13s} {scale:8.5f} y={y:6d} {name:13s} {row['method']:12s} "
                          f"{seconds:8.3f} s", flush=True)
    return rows


def _timed(mesh, y, kind, scale, t_max, solver):
    start = time.perf_counter()
    try:
        k = kernel(mesh, y, kind, scale=scale, t_max=t_max, solver=solver)
    except SolverError:
        k = None
    return k, time.perf_counter() - start


def _method(k) -> str:
    if k.solver == "local":
        return k.attempts[-1]["method"]
    return k.solver


def _summary(table: pd.DataFrame) -> pd.DataFrame:
    solved = table[table.solver.isin(["auto", "clarabel", "clarabel-faer"])]
    med = (solved.groupby(["kind", "scale", "solver"]).seconds.median()
           .unstack("solver").reset_index())
    wide = solved.pivot_table(index=["kind", "scale", "centre"], columns="solver",
                              values="seconds").reset_index()
    per_centre = (wide.clarabel / wide.auto).groupby([wide.kind, wide.scale]).median()
    med["speedup_of_medians"] = med.clarabel / med.auto
    med["median_speedup"] = [per_centre.get((k, s), np.nan) for k, s in zip(med.kind, med.scale,
                                                                             strict=True)]
    med["speedup_vs_faer"] = med["clarabel-faer"] / med.auto
    stats = solved[solved.solver == "auto"].groupby(["kind", "scale"]).agg(
        auto_support_median=("support_vertices", "median"),
        max_abs_diff=("max_abs_diff_vs_clarabel", "max"),
        kkt_worst=("kkt_worst", "max"),
        methods=("method", lambda m: ",".join(sorted(set(m)))))
    return med.merge(stats.reset_index(), on=["kind", "scale"]).rename(
        columns={"auto": "auto_seconds", "clarabel": "clarabel_seconds",
                 "clarabel-faer": "clarabel_faer_seconds"})


def _baselines(mesh, y) -> pd.DataFrame:
    """The rows of :func:`_table` that :func:`_family` compares with, alone: per kind, Clarabel and
    auto at t_max and clarabel-faer at t_max/4 (seconds)."""
    rows = []
    for kind in KINDS:
        t_max = tmax(mesh, y, kind)
        for solver, scale in (("clarabel", 1.0), ("auto", 1.0), ("clarabel-faer", 1 / 4)):
            start = time.perf_counter()
            kernel(mesh, y, kind, scale=scale, t_max=t_max, solver=solver)
            rows.append({"kind": kind, "centre": y, "scale": scale, "solver": solver,
                         "seconds": time.perf_counter() - start})
    return pd.DataFrame(rows)


def _family(mesh, y, table, n_scales: int) -> list[dict]:
    """A family of ``n_scales`` scales, t / t_max linear in [0.001, 1], against one kernel at
    t_max (Clarabel on the whole mesh, and auto, from ``table``)."""
    rows = []
    scales = np.linspace(0.001, 1.0, n_scales)
    for kind in KINDS:
        start = time.perf_counter()
        family = kernels(mesh, [y], scales, kind, n_jobs=1, progress=False)[0]
        seconds = time.perf_counter() - start
        at = table[(table.kind == kind) & (table.centre == y) & (table.scale == 1.0)]
        clarabel = at[at.solver == "clarabel"].seconds
        auto = at[at.solver == "auto"].seconds
        clarabel = float(clarabel.iloc[0]) if len(clarabel) else np.nan
        quarter = table[(table.kind == kind) & (table.centre == y) & (table.scale == 1 / 4)
                        & (table.solver == "clarabel-faer")].seconds
        quarter = float(quarter.iloc[0]) if len(quarter) else np.nan
        rows.append({"measure": "family", "kind": kind, "centre": y, "n_kernels": n_scales,
                     "seconds": seconds, "one_kernel_at_tmax_clarabel_seconds": clarabel,
                     "ratio_vs_clarabel_at_tmax": seconds / clarabel,
                     "one_faer_kernel_at_quarter_tmax_seconds": quarter,
                     "ratio_vs_faer_at_quarter_tmax": seconds / quarter,
                     "one_kernel_at_tmax_auto_seconds": float(auto.iloc[0]),
                     "methods": ",".join(_method(k) for k in family),
                     "kkt_worst": max(k.certificate.worst for k in family)})
        print(rows[-1], flush=True)
    return rows


def _subdivided(mesh):
    """The mesh subdivided once at edge midpoints (:func:`msk.variants.subdivided`)."""
    return variants.subdivided(mesh, mesh.n_vertices + 1).mesh


def _refinement(mesh, y) -> list[dict]:
    """The same absolute t (support ~1,500 vertices on ``mesh``) on ``mesh`` and on it subdivided;
    also t / 4 on the subdivided mesh (the same number of support vertices)."""
    fine = _prepared(_subdivided(mesh))
    rows = []
    for kind in KINDS:
        t = SUPPORT_AREA[kind] ** -1 * mesh.area * 1500 / mesh.n_vertices
        for name, m, budget in ((mesh.name, mesh, t), (fine.name, fine, t),
                                (fine.name + " t/4", fine, t / 4)):
            t_max = tmax(m, y, kind)
            start = time.perf_counter()
            k = kernel(m, y, kind, t=budget, t_max=t_max)
            seconds = time.perf_counter() - start
            rows.append({"measure": "refinement", "kind": kind, "centre": y, "mesh": name,
                         "mesh_vertices": m.n_vertices, "t": budget, "seconds": seconds,
                         "support_vertices": int(k.support.sum()), "methods": _method(k),
                         "kkt_worst": k.certificate.worst})
            print(rows[-1], flush=True)
        base = rows[-3]["seconds"]
        rows[-2]["ratio_vs_coarse"] = rows[-2]["seconds"] / base
        rows[-1]["ratio_vs_coarse"] = rows[-1]["seconds"] / base
    return rows


def _memory(y, *, quick: bool) -> list[dict]:
    """Peak memory of one kernel, each in a fresh (spawned) process, so that memory this process
    freed earlier, still resident, cannot hide it: the rise of that process's peak resident size
    during the kernel (VmHWM, Linux, reset through /proc/self/clear_refs) above its resident size
    before it (mesh and operators built), and the peak of the allocations Python sees
    (tracemalloc: numpy and scipy arrays, not the solvers' own)."""
    cases = [("bunny", kind, "auto", scale) for kind in KINDS for scale in (1 / 256, 1 / 16, 1 / 4)]
    cases += [("bunny-subdivided", "prebiharmonic", "auto", 1 / 256)]
    if not quick:
        cases += [("bunny", "prebiharmonic", "clarabel", 1 / 16)]
        cases += [("bunny", kind, "clarabel-faer", 1 / 16) for kind in KINDS]
    rows = []
    for case in cases:
        with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as pool:
            rows.append(pool.submit(_memory_of, y, *case).result())
        print(rows[-1], flush=True)
    return rows


def _memory_of(y: int, mesh_name: str, kind: str, solver: str, scale: float) -> dict:
    """One row of :func:`_memory`, in the process that runs it."""
    mesh = _prepared(msk.load_mesh("bunny"))
    if mesh_name != "bunny":
        mesh = _prepared(_subdivided(mesh))
    mesh.laplacian.multiply(mesh.laplacian)    # warm what the certificate builds
    t_max = tmax(mesh, y, kind)
    Path("/proc/self/clear_refs").write_text("5")
    base = _status_kib("VmRSS")
    tracemalloc.start()
    kernel(mesh, y, kind, scale=scale, solver=solver, t_max=t_max)
    traced = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    peak = _status_kib("VmHWM")
    return {"measure": "memory", "kind": kind, "centre": y, "mesh": mesh.name,
            "mesh_vertices": mesh.n_vertices, "solver": solver, "scale": scale,
            "baseline_MiB": base / 1024, "peak_MiB": peak / 1024,
            "solve_MiB": (peak - base) / 1024, "tracemalloc_peak_MiB": traced / 2**20}


def _status_kib(field: str) -> int:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith(field + ":"):
            return int(line.split()[1])
    raise RuntimeError(f"{field} not in /proc/self/status")


if __name__ == "__main__":
    main()

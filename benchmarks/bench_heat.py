"""Benchmark: the heat kernel by ``expm`` against ``rational`` (not a test).

``expm`` (scipy's ``expm_multiply``) costs about ``t ||W^-1 L||_1`` sparse products, ``rational``
eight complex sparse LUs whatever t and the stiffness: this measures where they cross, which sets
the rule of ``method="auto"`` (:func:`msk.spectral.auto_heat_method`).

- crossover: icospheres of 642 to 40,962 vertices and the 28K bunny, centre vertex 0, at times
  with ``t ||W^-1 L||_1`` from 30 to 3e4; one row per (mesh, t), the CPU seconds of each method,
  their ratio and the largest difference relative to the largest value;
- stiff: meshes of the hard-mesh corpus and the human at t = 0.01 (the hard-mesh table's time),
  centre their stiffest vertex: the rational's seconds and mass, what ``auto`` takes, and expm
  stopped at the hard-mesh table's cap of 10 s;
- descriptors (``--descriptors``, alone): the heat descriptors of the correspondence
  (:func:`msk.descriptors`, 20 times log-spaced in [0.001, 1]) at 5 landmarks by farthest point
  sampling, on the cow (2.9K vertices, all eigenpairs by the dense solver) and the 13K human (eigsh),
  by ``rational`` (:func:`msk.heat_kernels`, LUs shared by the landmarks, what the descriptors use)
  and by ``spectral`` (their method before): CPU seconds, ratio, and the largest difference relative
  to each column's largest value. Writes ``benchmarks/out/bench_heat_descriptors.csv``.

Each call runs in a forked child (:func:`msk.repro.timing.timed_call`) with one BLAS thread, as the
workflow's rules do. Writes ``benchmarks/out/bench_heat.csv`` (both parts, column ``part``) and
prints the tables and the crossover per mesh. Run from the repository root::

    .venv/bin/python benchmarks/bench_heat.py [--quick | --descriptors]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pandas as pd
from threadpoolctl import threadpool_limits

import msk
from msk.io import atomic_path
from msk.matching import descriptor_times
from msk.repro.hard_meshes import build, stiffest_vertex
from msk.repro.timing import timed_call
from msk.spectral import auto_heat_method, heat_kernel, heat_kernels

T_NORMS = [30, 100, 300, 1e3, 3e3, 1e4, 3e4]
STIFF = ["sphere3-needle-1e-9", "sphere3-cap", "sphere3-tiny-area", "cow-needles-1e-8", "cow-cap",
         "cow-tiny-area", "bunny10k", "human"]
CAP, STIFF_CAP = 60.0, 10.0


def norm_1(mesh) -> float:
    """``||W^-1 L||_1`` with the unit-area W."""
    W = mesh.vertex_areas / mesh.area
    return float((abs(mesh.laplacian) @ (1.0 / W)).max())


def timed_heat(mesh, y, t, method, cap):
    """(CPU seconds or None if over the cap, values or None)."""
    def call():
        return {"values": heat_kernel(mesh, y, t, method=method).values}
    seconds, info = timed_call(call, cap)
    if seconds is None:
        return None, None
    return info["cpu_seconds"], info["values"]


def crossover(meshes) -> pd.DataFrame:
    rows = []
    for mesh in meshes:
        mesh.laplacian, mesh.vertex_areas  # noqa: B018  (built before timing, shared by children)
        norm = norm_1(mesh)
        over = False
        for t_norm in T_NORMS:
            t = t_norm / norm
            rational, r = timed_heat(mesh, 0, t, "rational", CAP)
            expm, e = (None, None) if over else timed_heat(mesh, 0, t, "expm", CAP)
            over = expm is None
            rows.append({"part": "crossover", "mesh": mesh.name, "vertices": mesh.n_vertices,
                         "stiffness": mesh.quality.stiffness, "t": t, "t_norm": t_norm,
                         "auto": auto_heat_method(mesh, t),
                         "expm_seconds": expm, "rational_seconds": rational,
                         "expm_over_rational": None if expm is None else expm / rational,
                         "max_diff": None if e is None else float(np.abs(r - e).max() / np.abs(e).max())})
            print(rows[-1], flush=True)
    return pd.DataFrame(rows)


def stiff(names, t=0.01) -> pd.DataFrame:
    rows = []
    for name in names:
        mesh = msk.load_mesh(name) if name in msk.DATASETS else build(name)
        mesh.laplacian, mesh.vertex_areas  # noqa: B018
        y = stiffest_vertex(mesh)
        rational, r = timed_heat(mesh, y, t, "rational", CAP)
        expm, _ = timed_heat(mesh, y, t, "expm", STIFF_CAP)
        W = mesh.vertex_areas / mesh.area
        rows.append({"part": "stiff", "mesh": name, "vertices": mesh.n_vertices,
                     "stiffness": mesh.quality.stiffness, "t": t, "t_norm": t * norm_1(mesh),
                     "auto": auto_heat_method(mesh, t),
                     "expm_seconds": expm, "rational_seconds": rational,
                     "mass_error": None if r is None else float(W @ r - 1),
                     "note": f"y = {y}" + ("" if expm is not None else f", expm over {STIFF_CAP:g} s")})
        print(rows[-1], flush=True)
    return pd.DataFrame(rows)


def descriptor_columns(names=("cow", "human"), landmarks=5, cap=1800.0) -> pd.DataFrame:
    """The heat descriptors' columns by ``rational`` and ``spectral``, one row per (mesh, method)."""
    rows = []
    times = descriptor_times("heat", 20)
    for name in names:
        mesh = msk.load_mesh(name)
        mesh.laplacian, mesh.vertex_areas  # noqa: B018
        ys = msk.farthest_points(mesh, landmarks).tolist()
        seconds, values = {}, {}
        for method in ("rational", "spectral"):
            def call(method=method, mesh=mesh, ys=ys):
                return {"values": np.column_stack([k.values for row in heat_kernels(
                    mesh, ys, times, method=method) for k in row])}
            _, info = timed_call(call, cap)
            seconds[method] = np.nan if info is None else info["cpu_seconds"]
            values[method] = None if info is None else info["values"]
        r, e = values["rational"], values["spectral"]
        diff = np.nan if r is None or e is None else float(
            (np.abs(r - e).max(axis=0) / np.abs(r).max(axis=0)).max())
        for method in seconds:
            rows.append({"mesh": name, "vertices": mesh.n_vertices, "landmarks": len(ys),
                         "times": len(times), "method": method, "cpu_seconds": seconds[method],
                         "spectral_over_rational": seconds["spectral"] / seconds["rational"],
                         "max_diff_relative": diff})
        print(rows[-2:], flush=True)
    return pd.DataFrame(rows)


def summary(table: pd.DataFrame) -> pd.DataFrame:
    """Per mesh: the t ||W^-1 L||_1 where expm's seconds reach the rational's (log-linear
    interpolation between the measured times; NaN if they do not cross)."""
    rows = []
    for mesh, part in table.groupby("mesh", sort=False):
        part = part.dropna(subset=["expm_over_rational"])
        x, q = np.log(part.t_norm.to_numpy()), np.log(part.expm_over_rational.to_numpy(float))
        cross = np.nan
        for i in np.flatnonzero((q[:-1] < 0) & (q[1:] >= 0))[:1]:
            cross = float(np.exp(x[i] - q[i] * (x[i + 1] - x[i]) / (q[i + 1] - q[i])))
        rows.append({"mesh": mesh, "vertices": int(part.vertices.iloc[0]),
                     "rational_seconds": float(part.rational_seconds.median()),
                     "crossover_t_norm": cross})
    return pd.DataFrame(rows)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="the two smallest spheres, 2 stiff meshes")
    parser.add_argument("--descriptors", action="store_true",
                        help="only the heat descriptors by rational and spectral (cow, 13K human)")
    args = parser.parse_args()
    threadpool_limits(1)
    out = Path("benchmarks/out")
    out.mkdir(parents=True, exist_ok=True)
    if args.descriptors:
        table = descriptor_columns()
        with atomic_path(out / "bench_heat_descriptors.csv") as tmp:
            table.to_csv(tmp, index=False)
        print(table.to_markdown(index=False, floatfmt=".3g"))
        return
    levels = [3, 4] if args.quick else [3, 4, 5, 6]
    meshes = [msk.sphere(k) for k in levels] + ([] if args.quick else [msk.load_mesh("bunny")])
    table = crossover(meshes)
    hard = stiff(STIFF[:2] if args.quick else STIFF)
    with atomic_path(out / "bench_heat.csv") as tmp:
        pd.concat([table, hard], ignore_index=True).to_csv(tmp, index=False)
    print(table.drop(columns=["part"]).to_markdown(index=False, floatfmt=".3g"))
    print(summary(table).to_markdown(index=False, floatfmt=".3g"))
    print(hard.drop(columns=["part"]).to_markdown(index=False, floatfmt=".3g"))


if __name__ == "__main__":
    main()

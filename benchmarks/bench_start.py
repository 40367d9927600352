"""Benchmark: ``auto`` with and without one of its stages, against whole-mesh Clarabel.

The stage (``--switch``) is one of the switches of :mod:`msk.local`:

- ``retry`` (:data:`msk.local.RETRY_FROM_COARSE`): where the active set fails from the ring start,
  ``auto`` tries once more from the coarse kernel's support and signs before the working set and
  the whole-mesh fallback;
- ``unsquared`` (:data:`msk.local.UNSQUARED`): an active-set answer that passes only in units of
  its amplification is solved again on its pattern without squaring the Laplacian, before the
  working set's tight interior-point solve and the whole-mesh fallback.

On the 13K human (or ``--mesh``, a name of :func:`msk.load_mesh` or of the hard-mesh corpus), at
five centres drawn by ``np.random.default_rng(0)`` (or ``--centres``), P_t and B_t at t_max/256,
t_max/64, t_max/16 and t_max/4 (or ``--scales``): whole-mesh ``clarabel-faer`` (the baseline and
the reference kernel), then ``auto`` with the stage (``with``) and without it (``without``), in
turn first, each kernel's stages named. The support area over t is printed per cell: the ring
start assumes a fixed ratio (:data:`msk.local.START_AREA`).

Prints the medians per cell and writes ``benchmarks/out/bench_start_SWITCH_MESH.csv`` (per
kernel: kind, scale, centre, variant, seconds, solver, stages, support vertices, support area over
t, the largest difference to the baseline's kernel, and ``objective_gap``, the kernel's
objective ``f' L W^-1 L f`` over the baseline's, less 1: negative where it is the lower, as next to
slivers, where an interior-point answer is the less exact) and ``bench_start_SWITCH_MESH_summary.csv``
(medians per kind, scale and variant; the baseline's median over each variant's, and ``without``
over ``with``). Run from the repository root (about 6 minutes on the human)::

    .venv/bin/python benchmarks/bench_start.py [--switch retry] [--mesh human] [--size N]
        [--centres 11380,8522] [--scales 1/64,1/16] [--kinds biharmonic]

(``--size N``: the mesh brought to about N vertices as Table 1 does, :func:`msk.repro.timing.resized`;
the files are then named ``MESH_N``.)

With ``--family N``, each centre's family of N scales (t / t_max linear in [0.001, 1], as
``benchmarks/bench_solvers.py``'s, from just above t_min / t_max where that is higher) by
:func:`msk.kernels` with the stage and without it, in turn first, against whole-mesh
``clarabel-faer`` at each of its scales below 1 (the reference) and at t_max/4 (the issue's
yardstick: a family in at most twice that). Writes
``bench_start_SWITCH_MESH_family.csv`` (per kernel: kind, centre, scale, variant, seconds, solver,
stages, largest difference to the reference) and ``..._family_summary.csv`` (per kind, centre and
variant: the family's wall seconds, over one clarabel-faer kernel at t_max/4, the sum of
clarabel-faer over the scales, and the kernels that fell to a whole-mesh solver)::

    .venv/bin/python benchmarks/bench_start.py --switch unsquared --family 20 --kinds biharmonic
"""

from __future__ import annotations

import argparse
import time
from fractions import Fraction
from pathlib import Path

import numpy as np
import pandas as pd

import msk
from msk import local, qp
from msk.certificate import SUPPORT_TOL
from msk.kernel import tmin
from msk.repro import hard_meshes
from msk.repro.timing import resized
from msk.repro.workflow import write_table

KINDS = ["prebiharmonic", "biharmonic"]
SWITCHES = {"retry": "RETRY_FROM_COARSE", "unsquared": "UNSQUARED"}


def stages(K: msk.Kernel) -> str:
    """The kernel's attempts in a line: method or solver, start, iterations, the working set's
    last part (vertices), seconds."""
    return ", ".join(f"{a.get('method', a.get('solver'))}"
                     f"{' from ' + a['start'] if 'start' in a else ''}"
                     f"{' ' + str(a['iterations']) + ' it' if 'iterations' in a else ''}"
                     f"{' part ' + str(a['part_vertices']) if 'part_vertices' in a else ''}"
                     f" {a.get('seconds', 0.0):.2g} s" for a in K.attempts)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--switch", default="retry", choices=sorted(SWITCHES),
                        help="the stage of msk.local timed with and without (default: retry)")
    parser.add_argument("--mesh", default="human", help="mesh name (default: human)")
    parser.add_argument("--centres", help="comma-separated vertices (default: five seeded)")
    parser.add_argument("--scales", default="1/256,1/64,1/16,1/4", help="t over t_max, comma separated")
    parser.add_argument("--kinds", default=",".join(KINDS), help="comma separated (default: both)")
    parser.add_argument("--size", type=int, help="the mesh brought to about this many vertices, as Table 1's")
    parser.add_argument("--family", type=int, metavar="N",
                        help="time families of N scales per centre instead of single kernels")
    args = parser.parse_args()
    out = Path("benchmarks/out")
    out.mkdir(parents=True, exist_ok=True)
    mesh = hard_meshes.load(args.mesh)
    mesh = resized(mesh, args.size) if args.size else mesh
    w = mesh.vertex_areas
    centres = ([int(c) for c in args.centres.split(",")] if args.centres else
               [int(c) for c in np.random.default_rng(0).integers(0, mesh.n_vertices, 5)])
    name = args.switch + "_" + args.mesh.replace("/", "_") + (f"_{args.size}" if args.size else "")
    if args.family:
        return families(mesh, centres, args.kinds.split(","), args.family, SWITCHES[args.switch],
                        out / f"bench_start_{name}_family")
    scales = [Fraction(s) for s in args.scales.split(",")]
    switch, rows = SWITCHES[args.switch], []
    for kind in args.kinds.split(","):
        for scale in scales:
            for y in centres:
                t_max = msk.tmax(mesh, y, kind)
                t = float(scale) * t_max
                problem = qp.kernel_problem(mesh, y, kind, t, "nonneg")
                def objective(f, L=problem.L, w=problem.w):
                    return float((L @ f) @ ((L @ f) / w))
                begin = time.perf_counter()
                reference = qp.solve(problem, "clarabel-faer").f
                cell = {"kind": kind, "scale": str(scale), "centre": y}
                rows.append(cell | {"variant": "clarabel-faer", "solver": "clarabel-faer",
                                    "seconds": time.perf_counter() - begin})
                variants = (("with", True), ("without", False))
                for variant, on in variants if len(rows) % 2 else variants[::-1]:  # both first in turn
                    setattr(local, switch, on)
                    begin = time.perf_counter()
                    K = msk.kernel(mesh, y, kind, t=t, t_max=t_max)
                    seconds = time.perf_counter() - begin
                    support = np.abs(K.values) > SUPPORT_TOL
                    rows.append(cell | {"variant": variant, "solver": K.solver, "seconds": seconds,
                                        "stages": stages(K), "support_vertices": int(support.sum()),
                                        "support_area_over_t": float(w[support].sum()) / t,
                                        "max_abs_diff": float(np.abs(K.values - reference).max()),
                                    "objective_gap": objective(K.values) / objective(reference) - 1})
                setattr(local, switch, True)
                print(pd.DataFrame(rows[-3:]).drop(columns=["stages"]).to_string(
                    index=False, float_format="%.3g", header=False), flush=True)
    table = pd.DataFrame(rows)
    medians = table.pivot_table(index=["kind", "scale"], columns="variant", values="seconds",
                                aggfunc="median")
    ratio = table[table.variant == "with"].groupby(["kind", "scale"]).support_area_over_t
    summary = pd.DataFrame({"clarabel_faer_seconds": medians["clarabel-faer"],
                            "with_seconds": medians["with"], "without_seconds": medians["without"],
                            "baseline_over_with": medians["clarabel-faer"] / medians["with"],
                            "baseline_over_without": medians["clarabel-faer"] / medians["without"],
                            "without_over_with": medians["without"] / medians["with"],
                            "support_area_over_t_min": ratio.min(),
                            "support_area_over_t_max": ratio.max()}).reset_index()
    print(summary.to_string(index=False, float_format="%.3g"))
    write_table(table, out / f"bench_start_{name}.csv")
    write_table(summary, out / f"bench_start_{name}_summary.csv")


def families(mesh, centres, kinds, n_scales: int, switch: str, stem: Path) -> None:
    """The ``--family`` measurement (see the module's docstring) into ``stem``.csv and
    ``stem``_summary.csv."""
    rows, sums = [], []
    for kind in kinds:
        for y in centres:
            t_max = msk.tmax(mesh, y, kind)
            # from 0.001, or just above the smallest feasible scale where that is higher
            lowest = max(0.001, 1.01 * tmin(mesh, y, kind) / t_max)
            scales = list(np.linspace(lowest, 1.0, n_scales))
            reference, faer = {}, {}
            for scale in [s for s in scales if s < 1.0] + [0.25]:
                problem = qp.kernel_problem(mesh, y, kind, scale * t_max, "nonneg")
                begin = time.perf_counter()
                reference[scale] = qp.solve(problem, "clarabel-faer").f
                faer[scale] = time.perf_counter() - begin
            cell = {"kind": kind, "centre": y}
            variants = (("with", True), ("without", False))
            for variant, on in variants if len(sums) % 4 < 2 else variants[::-1]:
                setattr(local, switch, on)
                begin = time.perf_counter()
                family = msk.kernels(mesh, [y], scales, kind, n_jobs=1, progress=False)[0]
                seconds = time.perf_counter() - begin
                setattr(local, switch, True)
                rows += [cell | {"scale": s, "variant": variant, "seconds": K.seconds,
                                 "solver": K.solver, "stages": stages(K),
                                 "max_abs_diff": float(np.abs(K.values - reference[s]).max())
                                 if s in reference else np.nan} for s, K in zip(scales, family)]
                whole = sum(K.solver not in ("local", "limit") for K in family)
                sums.append(cell | {"variant": variant, "family_seconds": seconds,
                                    "faer_quarter_seconds": faer[0.25],
                                    "over_faer_quarter": seconds / faer[0.25],
                                    "faer_family_seconds": sum(faer.values()) - faer[0.25],
                                    "whole_mesh_kernels": whole,
                                    "max_abs_diff": max(r["max_abs_diff"] for r in rows[-n_scales:]
                                                        if np.isfinite(r["max_abs_diff"]))})
                print(pd.DataFrame(sums[-1:]).to_string(index=False, float_format="%.3g",
                                                        header=len(sums) == 1), flush=True)
    summary = pd.DataFrame(sums)
    print(summary.pivot_table(index="kind", columns="variant",
                              values=["family_seconds", "over_faer_quarter"],
                              aggfunc="median").to_string(float_format="%.3g"))
    write_table(pd.DataFrame(rows), stem.with_name(stem.name + ".csv"))
    write_table(summary, stem.with_name(stem.name + "_summary.csv"))


if __name__ == "__main__":
    main()

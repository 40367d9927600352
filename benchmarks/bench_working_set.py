"""Benchmark: the working set's start region where ``auto``'s active set fails, against whole-mesh Clarabel.

On the 53.5K subdivided human (the hard-mesh corpus's ``human-subdivided50000``, Table 1's
``human-subdivided53514``; or ``--mesh``), P_t at t_max/256 (or ``--scale``) at the Table 1
centres where ``auto`` went to the whole mesh in the paper run at 8d04cab, when the working set
stopped after four rounds (27351 and 14437; or ``--centres``): whole-mesh ``clarabel-faer`` (the
baseline), ``auto`` itself, and :func:`msk.local.working_set` (its default rounds) from two
regions after the active set's failed attempt from the ring start:

- ``rings``: the ring start and the active set's last support (what ``auto`` gives it);
- ``coarse``: the support of the coarse problem's kernel (:func:`msk.local.predicted_region`);
- ``rings, tight`` and ``support, tight``: with Clarabel's tight tolerances, from the first and
  from the last support alone (what ``auto`` solves again where the active set's answer passes
  only in units of its amplification, now and before 4fbc37a).

``auto``'s row names the local solver's stages (iterations or rounds, seconds). At
``--scale 1/16 --centres 14293,16473`` (the paper runs at 3b3fe31 and at 8d04cab sent these to
the whole mesh) the active set's answer passes only in units of its amplification, and ``auto``
solves again, tight, on the part around its support and the start region; a stage
``working-set (agrees)`` would say that answer missed the certificate but agreed with the active
set's to :data:`msk.local.AGREEMENT`, which then stands.

Prints and writes ``benchmarks/out/bench_working_set.csv``: per row the centre, the start, the
rounds, whether the certificate passed, the part's vertices, seconds, and the baseline's seconds
over these. Run from the repository root (about 3 minutes)::

    .venv/bin/python benchmarks/bench_working_set.py [--mesh NAME] [--centres 27351,14437] [--scale 1/256]
"""

from __future__ import annotations

import argparse
import time
from fractions import Fraction
from pathlib import Path

import pandas as pd

import msk
from msk import local, qp
from msk.repro import hard_meshes
from msk.repro.workflow import write_table


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--mesh", default="human-subdivided50000", help="a mesh name")
    parser.add_argument("--centres", default="27351,14437", help="comma-separated vertices")
    parser.add_argument("--scale", default="1/256", help="t over t_max, e.g. 1/16")
    args = parser.parse_args()
    scale = float(Fraction(args.scale))
    out = Path("benchmarks/out")
    out.mkdir(parents=True, exist_ok=True)
    mesh = hard_meshes.load(args.mesh)
    rows = []
    for y in (int(c) for c in args.centres.split(",")):
        t = scale * msk.tmax(mesh, y, "prebiharmonic")
        problem = qp.kernel_problem(mesh, y, "prebiharmonic", t)
        begin = time.perf_counter()
        qp.solve(problem, "clarabel-faer")
        baseline = time.perf_counter() - begin
        row = {"mesh": mesh.name, "centre": y, "scale": scale, "baseline_seconds": baseline}
        rows.append(row | {"start": "clarabel-faer (baseline)", "seconds": baseline})
        begin = time.perf_counter()
        K = msk.kernel(mesh, y, "prebiharmonic", t=t)
        stages = ", ".join(f"{a['method']}{' (agrees)' if a.get('agrees') else ''}"
                           f" {a.get('iterations', 0)} it {a.get('seconds', 0.0):.3g} s"
                           for a in K.attempts)
        rows.append(row | {"start": f"auto ({K.solver})", "stages": stages,
                           "seconds": time.perf_counter() - begin})
        region, signs, _ = local.start_region(mesh, problem)
        _, last, _ = local.active_set(problem, region, signs, budget=40.0, patience=40)
        starts = (("rings", region | last, False), ("rings, tight", region | last, True),
                  ("support, tight", last, True),
                  ("coarse", local.predicted_region(mesh, problem), False))
        for name, start, tight in starts:
            begin = time.perf_counter()
            _, cert, info = local.working_set(mesh, problem, start, tight=tight)
            rows.append(row | {"start": name, "start_region": int(start.sum()),
                               "rounds": info["iterations"], "part_vertices": info.get("part_vertices"),
                               "passed": bool(cert is not None and cert.passed),
                               "seconds": time.perf_counter() - begin})
    table = pd.DataFrame(rows)
    table["baseline_over_this"] = table["baseline_seconds"] / table["seconds"]
    print(table.drop(columns=["baseline_seconds"]).to_string(index=False, float_format="%.3g"))
    write_table(table, out / "bench_working_set.csv")


if __name__ == "__main__":
    main()

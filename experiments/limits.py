"""Rule limits (C3, C4): the whole-mesh QP at and just above t_max against the closed-form limits.

The solver's raw answer is measured (not the certified path, which would retry or refuse): at
t = t_max exactly the problem is degenerate and its answer is the point of the measurement.
"""

import numpy as np
import pandas as pd

from msk import qp
from msk.certificate import certify
from msk.kernel import tmax
from msk.repro.workflow import load_saved_mesh, start_log, write_table
from msk.spectral import global_biharmonic_kernel

log = start_log(snakemake)  # noqa: F821
cfg = snakemake.params.cfg  # noqa: F821
rows = []
for path in snakemake.input:  # noqa: F821
    mesh = load_saved_mesh(path)
    y = snakemake.params.centres[mesh.name]  # noqa: F821
    limits = {"prebiharmonic": np.ones(mesh.n_vertices),
              "biharmonic": global_biharmonic_kernel(mesh, y).limit}
    for kind, limit in limits.items():
        formulation = "nonneg" if kind == "prebiharmonic" else "exact"
        for scale in cfg["scales"]:
            t = scale * tmax(mesh, y, kind)
            problem = qp.Problem(mesh.laplacian, mesh.vertex_areas, y, t,
                                 zero_mean=kind == "biharmonic", formulation=formulation)
            sol = qp.solve(problem, cfg["solver"])
            cert = certify(mesh.laplacian, mesh.vertex_areas, y, t, sol.f,
                           zero_mean=problem.zero_mean, formulation=formulation)
            rows.append({"mesh": mesh.name, "vertices": mesh.n_vertices, "y": y, "kind": kind,
                         "scale": scale, "solver": cfg["solver"], "status": sol.status,
                         "max_abs_deviation": float(np.abs(sol.f - limit).max()),
                         "kkt_worst": cert.worst, "certified": cert.passed,
                         "seconds": sol.seconds})
            log.info("%s", rows[-1])
write_table(pd.DataFrame(rows), snakemake.output.csv, snakemake.output.md, floatfmt=".3g")  # noqa: F821

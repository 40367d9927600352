"""Rule solver_agreement (C7, C9): every solver on the same kernels; the exact vs nonneg form of P_t."""

import numpy as np
import pandas as pd

from msk.errors import SolverError
from msk.kernel import kernel
from msk.repro.workflow import load_saved_mesh, start_log, write_table

log = start_log(snakemake)  # noqa: F821
cfg = snakemake.params.cfg  # noqa: F821
mesh = load_saved_mesh(snakemake.input[0])  # noqa: F821
y = snakemake.params.centres[mesh.name]  # noqa: F821
rows = []
for kind, formulation in [("prebiharmonic", "nonneg"), ("prebiharmonic", "exact"),
                          ("biharmonic", "exact")]:
    for scale in cfg["scales"]:
        reference = kernel(mesh, y, kind, scale=scale, solver="clarabel", formulation=formulation)
        for solver in cfg["solvers"]:
            try:
                k = kernel(mesh, y, kind, scale=scale, solver=solver, formulation=formulation)
            except SolverError as exc:
                log.warning("%s", exc)
                rows.append({"kind": kind, "formulation": formulation, "scale": scale,
                             "solver": solver, "certified_by": "none"})
                continue
            rows.append({"mesh": mesh.name, "y": y, "kind": kind, "formulation": formulation,
                         "scale": scale, "solver": solver, "certified_by": k.solver,
                         "attempts": len(k.attempts),
                         "max_abs_diff_vs_clarabel": float(np.abs(k.values - reference.values).max()),
                         "min_value": float(k.values.min()), "kkt_worst": k.certificate.worst,
                         "seconds": sum(a["seconds"] for a in k.attempts)})
            log.info("%s", rows[-1])
table = pd.DataFrame(rows)
write_table(table, snakemake.output.csv, snakemake.output.md, floatfmt=".3g")  # noqa: F821

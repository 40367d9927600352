"""Rule support_growth (C1, C2): supports on a fine grid of t; growth through two-rings."""

import numpy as np
import pandas as pd

from msk.kernel import kernels
from msk.workflow import load_saved_mesh, start_log, write_table

log = start_log(snakemake)  # noqa: F821
cfg = snakemake.params.cfg  # noqa: F821
mesh = load_saved_mesh(snakemake.input[0])  # noqa: F821
y = snakemake.params.centres[mesh.name]  # noqa: F821
scales = np.geomspace(cfg["smallest"], cfg["largest"], cfg["steps"])
rows = []
for kind in ["prebiharmonic", "biharmonic"]:
    family = kernels(mesh, [y], scales, kind, solver=snakemake.params.solver, progress=False)[0]  # noqa: F821
    previous = None
    for k in family:
        support = np.flatnonzero(k.support)
        row = {"mesh": mesh.name, "y": y, "kind": kind, "scale": k.scale, "t": k.t,
               "support_vertices": len(support),
               "support_area_fraction": float(mesh.vertex_areas[support].sum() / mesh.area),
               "solver": k.solver, "kkt_worst": k.certificate.worst}
        if previous is not None:
            grown = np.setdiff1d(support, mesh.ring(previous, 2))
            row["outside_two_ring"] = len(grown)
            row["lost_vertices"] = len(np.setdiff1d(previous, support))
        rows.append(row)
        previous = support
    log.info("%s done", kind)
write_table(pd.DataFrame(rows), snakemake.output.csv)  # noqa: F821

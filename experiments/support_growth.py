"""Rule support_growth (C1, C2): supports over a grid of t, and growth from t to t (1 + eps).

C2 says supp(P_{t+eps}) is inside the two-ring of supp(P_t) for small enough eps: each scale of
the grid is paired with the scale (1 + eps) times larger.
"""

import numpy as np
import pandas as pd

from msk.kernel import kernels
from msk.repro.workflow import load_saved_mesh, start_log, write_table

log = start_log(snakemake)  # noqa: F821
cfg = snakemake.params.cfg  # noqa: F821
mesh = load_saved_mesh(snakemake.input[0])  # noqa: F821
y = snakemake.params.centres[mesh.name]  # noqa: F821
base = np.geomspace(cfg["smallest"], cfg["largest"], cfg["steps"])
scales = np.sort(np.concatenate([base, base * (1 + cfg["eps"])]))
rows = []
for kind in ["prebiharmonic", "biharmonic"]:
    family = kernels(mesh, [y], scales, kind, solver=snakemake.params.solver, progress=False)[0]  # noqa: F821
    for k, bigger in zip(family[0::2], family[1::2]):
        support, grown = np.flatnonzero(k.support), np.flatnonzero(bigger.support)
        rows.append({"mesh": mesh.name, "y": y, "kind": kind, "scale": k.scale, "t": k.t,
                     "eps": cfg["eps"], "support_vertices": len(support),
                     "support_area_fraction": float(mesh.vertex_areas[support].sum() / mesh.area),
                     "outside_two_ring": len(np.setdiff1d(grown, mesh.ring(support, 2))),
                     "lost_vertices": len(np.setdiff1d(support, grown)),
                     "solver": k.solver,
                     "kkt_worst": max(k.certificate.worst, bigger.certificate.worst)})
    log.info("%s done", kind)
write_table(pd.DataFrame(rows), snakemake.output.csv)  # noqa: F821

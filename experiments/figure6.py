"""Rule figure6 (C12): the heat kernel beside P_t and B_t of the same support area (paper Figure 6).

On the model scaled to unit area, the heat kernel H_t(., y) at each t of the config (by the
spectral sum, truncated below 1e-6, one set of eigenpairs for all t). Its support is where
H >= ``heat_threshold`` times its maximum (the heat kernel is nowhere exactly zero). For P_t and
B_t, the scale t / t_max whose support area (where |K| > the solvers' support tolerance) matches
the heat support's is found by a bracketed search on log(scale) (:func:`msk.repro.centring.matched_kernel`).

Measured for each kernel by :func:`msk.repro.centring.centring`, lengths relative to the radius of a
disc of the (matched) support area: the drift from y of its maximum and of its half-maximum
centroid, and the circularity of its isolines about y (std / mean of the geodesic distance from y
along each isoline; 0 for geodesic circles about y).
"""

import numpy as np
import pandas as pd

from msk import variants
from msk.datasets import DATASETS
from msk.render import figure_grid, render
from msk.repro.centring import centring, matched_kernel, support_area
from msk.repro.workflow import load_saved_mesh, start_log, write_table
from msk.spectral import heat_kernel_family

log = start_log(snakemake)  # noqa: F821
cfg = snakemake.params.cfg  # noqa: F821
size = snakemake.params.size  # noqa: F821
original = load_saved_mesh(snakemake.input.mesh)  # noqa: F821
mesh = variants.scaled(original, 1 / np.sqrt(original.area)).mesh
y = cfg["y"]
entry = DATASETS[original.name]
ts = sorted(cfg["heat_t"])
heat = heat_kernel_family(mesh, y, ts, method="spectral")
log.info("heat kernels at t = %s by the spectral sum (%d eigenpairs): %.1f s", ts,
         max(h.n_eigenpairs for h in heat), max(h.seconds for h in heat))
rows, images, titles = [], [], []
for h in heat:
    area = support_area(mesh, h.values, cfg["heat_threshold"])
    found = {"heat": (h.values, None, area)}
    for kind, label in (("prebiharmonic", "P"), ("biharmonic", "B")):
        k, k_area = matched_kernel(mesh, y, kind, area, tol=cfg["area_tolerance"])
        found[label] = (k.values, k, k_area)
        log.info("t = %g: heat support %.4f; %s scale %.4g support %.4f (%.2f s)", h.t, area, label,
                 k.scale, k_area, k.seconds)
    for label, (values, k, k_area) in found.items():
        common = {"mesh": original.name, "vertices": mesh.n_vertices, "y": y, "heat_t": h.t,
                  "kernel": label, "scale": np.nan if k is None else k.scale,
                  "support_area_fraction": k_area, "heat_support_area_fraction": area,
                  "kkt_worst": np.nan if k is None else k.certificate.worst}
        rows += [common | m for m in centring(mesh, values, y, area, cfg["levels"],
                                              cfg["points_per_isoline"])]
        images.append(render(mesh, values, view=entry.view, up=entry.up, size=(size, size),
                             markers=[y]))
        titles.append(f"heat t=1/{round(1 / h.t)}" if k is None else f"{label} t={k.scale:.2g} t_max")
table = pd.DataFrame(rows)
write_table(table, snakemake.output.csv)  # noqa: F821
summary = (table.groupby(["heat_t", "kernel"], sort=False)
           .agg(scale=("scale", "first"), support_area_fraction=("support_area_fraction", "first"),
                max_drift=("max_drift", "first"), centroid_drift=("centroid_drift", "first")))
spread = table.pivot_table(index=["heat_t", "kernel"], columns="level", values="circularity")
spread.columns = [f"circularity at {level:g} max" for level in spread.columns]
summary = summary.join(spread).reset_index()
write_table(summary, snakemake.output.summary, snakemake.output.md, floatfmt=".3g")  # noqa: F821
figure_grid(images, titles, ncols=3, path=snakemake.output.figure)  # noqa: F821

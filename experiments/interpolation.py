"""Rule interpolation: RBF interpolation with kernel columns (C13, Figure 7).

On a sphere (``msk.sphere``) the known smooth function ``z`` (a first spherical harmonic) is
sampled at m farthest-point anchors (seeded) and interpolated (``msk.interpolate``) with: P_t at
the paper's t = Area / m, P_t at one fixed scale, the heat kernel at its default t = 1 / (4m)
(unit area; a support like that of P_t at Area / m) and the global biharmonic kernel. Measured:
the anchor residual max |g(y_i) - g_i|, the area-weighted RMS and the max error against z over
all vertices, and the 2-norm condition number of M. Figure 7: a shape with a few anchors and
prescribed values, interpolated by each kernel; and the sphere's interpolants at one m.
"""

import time

import numpy as np
import pandas as pd

import msk
from msk.datasets import DATASETS
from msk.interpolation import interpolate
from msk.render import figure_grid, render
from msk.repro.workflow import start_log, write_table

log = start_log(snakemake)  # noqa: F821
cfg = snakemake.params.cfg  # noqa: F821
seed, size = snakemake.params.seed, snakemake.params.size  # noqa: F821
sphere = msk.sphere(cfg["sphere"])
truth = sphere.V[:, 2]
w = sphere.vertex_areas
METHODS = [  # (label, kernel, options of msk.interpolate as a function of m)
    ("P_t, t = Area/m", "prebiharmonic", lambda m: {}),
    (f"P_t, t = {cfg['fixed_scale']:g} Area", "prebiharmonic",
     lambda m: {"scale": cfg["fixed_scale"]}),
    ("heat, t = 1/(4m)", "heat", lambda m: {}),
    ("global biharmonic", "global-biharmonic", lambda m: {}),
]
rows, shown = [], {}
for m in cfg["anchors"]:
    anchors = msk.farthest_points(sphere, m, seed=seed)
    for label, kernel, options in METHODS:
        start = time.perf_counter()
        fit = interpolate(sphere, anchors, truth[anchors], kernel=kernel, return_details=True,
                          n_jobs=snakemake.threads, **options(m))  # noqa: F821
        error = fit.values - truth
        rows.append({"mesh": sphere.name, "vertices": sphere.n_vertices, "function": "z",
                     "kernel": kernel, "method": label, "anchors": m, "t": fit.t,
                     "anchor_residual": fit.residual, "condition": fit.condition,
                     "rms_error": float(np.sqrt(w @ error**2 / w.sum())),
                     "max_error": float(np.abs(error).max()),
                     "seconds": time.perf_counter() - start})
        log.info("%s", rows[-1])
        if m == cfg["figure"]["sphere_anchors"]:
            shown[label] = (fit.values, anchors)
write_table(pd.DataFrame(rows), snakemake.output.csv, snakemake.output.md)  # noqa: F821

# Figure 7: the shape with prescribed values at a few anchors, then the sphere at one m
fig_cfg = cfg["figure"]
shape = msk.load_mesh(fig_cfg["mesh"])
entry = DATASETS[fig_cfg["mesh"]]
anchors = msk.farthest_points(shape, len(fig_cfg["values"]), seed=seed)
images = [render(shape, view=entry.view, up=entry.up, size=(size, size), markers=anchors)]
titles = [f"{shape.name}: {len(anchors)} anchors"]
for label, kernel, options in METHODS:
    fit = interpolate(shape, anchors, fig_cfg["values"], kernel=kernel, return_details=True,
                      n_jobs=snakemake.threads, **options(len(anchors)))  # noqa: F821
    log.info("%s on %s: residual %.2e, condition %.3g", label, shape.name, fit.residual,
             fit.condition)
    images.append(render(shape, fit.values, view=entry.view, up=entry.up, size=(size, size),
                         markers=anchors))
    titles.append(label)
images.append(render(sphere, truth, size=(size, size)))
titles.append("sphere: z")
for label, (values, marks) in shown.items():
    images.append(render(sphere, values, size=(size, size), markers=marks))
    titles.append(f"{label}, m = {len(marks)}")
figure_grid(images, titles, ncols=len(METHODS) + 1, path=snakemake.output.figure)  # noqa: F821

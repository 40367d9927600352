"""Rule figure8: how well descriptor curves for one landmark z tell points apart (Figure 8).

z is the shape's first landmark; the points are spread by farthest point sampling (seeded) and
exclude z. For each descriptor, ``msk.matching.curve_separation`` of the raw curves
``B_t(x, z)`` (t/t_max linear in [0.001, 1]), ``H_t(x, z)`` (t log-spaced in [0.001, 1], unit
area) and of the single value ``G(x, z)/G(z, z)``: the smallest distance between two points'
curves over the median curve norm, and the pairs closer than ``close`` of it.
"""

import json

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from msk.colormap import paper_colors
from msk.datasets import DATASETS
from msk.geodesic import farthest_points
from msk.matching import curve_separation
from msk.render import render
from msk.repro.workflow import load_saved_mesh, save_figure, start_log, write_table

log = start_log(snakemake)  # noqa: F821
p = snakemake.params  # noqa: F821
mesh = load_saved_mesh(snakemake.input.mesh)  # noqa: F821
z = json.loads(open(snakemake.input.landmarks).read())["landmarks"][p.shape][0]  # noqa: F821
points = [v for v in farthest_points(mesh, p.points + 1, seed=p.seed).tolist() if v != z]
points = np.array(points[:p.points])
rows, found = [], {}
for kind, path in zip(p.kinds, snakemake.input.descriptors, strict=True):  # noqa: F821
    with np.load(path) as data:
        times = data["times"]
        curves = data["D"][points][:, :len(times)]          # the columns of landmark 0 = z
    sep = found[kind] = curve_separation(curves, times, close=p.close)
    rows.append({"mesh": p.shape, "descriptor": kind, "z": z, "points": len(points),
                 "scales": len(times), "min_relative_distance": sep.score,
                 "closest_a": int(points[sep.closest[0]]), "closest_b": int(points[sep.closest[1]]),
                 "close_threshold": p.close, "close_pairs": sep.n_close, "pairs": sep.n_pairs})
    log.info("%s", rows[-1])
write_table(pd.DataFrame(rows), snakemake.output.csv, snakemake.output.md)  # noqa: F821

# the shape with a coloured disk (2-ring) per point, and each point's curves in its colour
levels = np.linspace(-1, 1, len(points))
values = np.full(mesh.n_vertices, np.nan)
for v, level in zip(points, levels, strict=True):
    values[mesh.ring([v], 2)] = level
colours = paper_colors(levels)   # max |levels| = 1: the legend of the render
entry = DATASETS.get(p.shape)
view = {"view": entry.view, "up": entry.up} if entry else {}
image = render(mesh, values, size=(p.size, p.size), isolines=0, scale_to_max=False, markers=[z],
               **view)
fig = Figure(figsize=(12, 3.6))
axes = fig.subplots(1, 3, gridspec_kw={"width_ratios": [1, 1.2, 1.2]})
axes[0].imshow(image)
axes[0].set_axis_off()
axes[0].set_title(f"{p.shape}: z (black) and {len(points)} points", fontsize=9)
for ax, kind, label, log_x in ((axes[1], "biharmonic", "t / t_max", False),
                               (axes[2], "heat", "t (unit area)", True)):
    sep = found[kind]
    for curve, colour in zip(sep.curves, colours, strict=True):
        ax.plot(sep.times, curve, color=colour, marker=".", lw=1)
    a, b = sep.closest
    ax.set_title(f"{kind}: closest pair at {sep.score:.3g} of the median norm "
                 f"({sep.n_close} pairs < {p.close:g})", fontsize=8)
    ax.set_xlabel(label)
    ax.set_ylabel("B_t(x, z)" if kind == "biharmonic" else "H_t(x, z)")
    if log_x:
        ax.set_xscale("log")
    ax.grid(alpha=0.3)
    for i in (a, b):
        ax.plot(sep.times, sep.curves[i], color=colours[i], lw=2.5)
fig.tight_layout()
save_figure(fig, snakemake.output.figure)  # noqa: F821

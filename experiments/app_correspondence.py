"""Rule app_correspondence: maps from landmark descriptors on every pair, Princeton-protocol error.

For each pair (source, target with the source's connectivity, true map = identity), descriptor
kind and landmark count k (the first k of the source's farthest points), every source vertex goes
to the target vertex with the nearest descriptor (``msk.matching.nearest``); the geodesic
error on the target (``msk.evaluate``: potpourri3d's exact edge-flip geodesics) over
sqrt(target area) is measured on the same ``sample`` source vertices for every kind and k.
"""

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from msk.matching import NORMALISE, THRESHOLDS, evaluate, nearest, normalised_columns
from msk.repro.workflow import load_saved_mesh, save_figure, start_log, write_table

log = start_log(snakemake)  # noqa: F821
p = snakemake.params  # noqa: F821
meshes = {name: load_saved_mesh(path)
          for name, path in zip(p.names, snakemake.input.meshes, strict=True)}  # noqa: F821
stored = {}
for path, (shape, kind) in zip(snakemake.input.descriptors, p.descriptor_keys, strict=True):  # noqa: F821
    with np.load(path) as data:
        D = data["D"]
        stored[shape, kind] = (normalised_columns(meshes[shape], D) if NORMALISE[kind] else D,
                               len(data["times"]))

rows, curves = [], []
for group, source, target in p.pairs:
    n = meshes[source].n_vertices
    for kind in p.kinds:
        (Ds, per), (Dt, _) = stored[source, kind], stored[target, kind]
        for k in p.landmarks:
            found = nearest(Ds[:, :k * per], Dt[:, :k * per])
            result = evaluate(meshes[target], found, np.arange(n), sample=p.sample, seed=p.seed)
            rows.append({"group": group, "source": source, "target": target, "vertices": n,
                         "descriptor": kind, "landmarks": k, "columns": k * per,
                         "evaluated": len(result["errors"]), "mean_error": result["mean"],
                         "within_0.05": result["within_0.05"],
                         "within_0.25": result["within_0.25"], "exact": result["exact"]})
            curves += [{**{key: rows[-1][key] for key in ("group", "source", "target", "descriptor",
                                                          "landmarks")},
                        "threshold": float(x), "fraction": float(f)}
                       for x, f in zip(result["thresholds"], result["fraction"], strict=True)]
            log.info("%s", rows[-1])
table = pd.DataFrame(rows)
write_table(table, snakemake.output.csv)  # noqa: F821
write_table(pd.DataFrame(curves), snakemake.output.curves)  # noqa: F821
summary = (table.groupby(["group", "landmarks", "descriptor"], sort=False)
           .agg(pairs=("target", "size"), mean_error=("mean_error", "mean"),
                worst_pair_mean_error=("mean_error", "max"), within_0_05=("within_0.05", "mean"),
                within_0_25=("within_0.25", "mean"), exact=("exact", "mean"))
           .reset_index())
write_table(summary, snakemake.output.summary, snakemake.output.md)  # noqa: F821

# cumulative curves, averaged over the pairs of each group
mean_curves = pd.DataFrame(curves).groupby(["group", "landmarks", "descriptor", "threshold"],
                                           sort=False).fraction.mean().reset_index()
groups = list(dict.fromkeys(g for g, _, _ in p.pairs))
colours = {"biharmonic": "tab:red", "heat": "tab:blue", "global-biharmonic": "tab:gray"}
fig = Figure(figsize=(3.2 * len(p.landmarks), 2.8 * len(groups)))
axes = fig.subplots(len(groups), len(p.landmarks), squeeze=False, sharex=True, sharey=True)
for r, group in enumerate(groups):
    for c, k in enumerate(p.landmarks):
        ax = axes[r, c]
        for kind in p.kinds:
            part = mean_curves[(mean_curves.group == group) & (mean_curves.landmarks == k)
                               & (mean_curves.descriptor == kind)]
            err = summary[(summary.group == group) & (summary.landmarks == k)
                          & (summary.descriptor == kind)].mean_error.iloc[0]
            ax.plot(part.threshold, part.fraction, color=colours[kind],
                    label=f"{kind} (mean {err:.3f})")
        ax.set_title(f"{group}, {k} landmarks", fontsize=9)
        ax.set_xlim(0, THRESHOLDS[-1])
        ax.set_ylim(0, 1.02)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="lower right")
        if r == len(groups) - 1:
            ax.set_xlabel("geodesic error / sqrt(area)")
        if c == 0:
            ax.set_ylabel("fraction of vertices")
fig.tight_layout()
save_figure(fig, snakemake.output.figure)  # noqa: F821

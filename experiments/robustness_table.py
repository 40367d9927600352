"""Rule robustness_table: the shards of one robustness experiment in one table, and its plot of
the differences (max and area-weighted RMS, kernels 1 at y) against noise level, vertex count or
scale."""

from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from msk.io import atomic_path
from msk.repro.workflow import save_figure, start_log, write_table

log = start_log(snakemake)  # noqa: F821
experiment = snakemake.wildcards.experiment  # noqa: F821
table = pd.concat([pd.read_csv(path) for path in snakemake.input], ignore_index=True)  # noqa: F821

# per experiment: the plot's x column, the columns naming one line, and the Markdown's own columns
LAYOUT = {
    "noise": ("sigma", ["direction", "scale"], ["direction", "sigma"]),
    "tessellation": ("variant_n_vertices", ["scale"], ["variant_n_vertices", "centre_offset"]),
    "deformation": ("scale", ["variant"], ["variant", "mesh", "edge_distortion_median",
                                           "edge_distortion_p95"]),
    "partial": ("scale", ["variant"], ["variant", "mesh", "t", "variant_n_vertices",
                                       "support_outside_part"]),
}
x, lines, own = LAYOUT[experiment]
order = {"noise": ["direction", "sigma", "kind", "scale"],
         "tessellation": ["variant_n_vertices", "kind", "scale"]}.get(experiment,
                                                                      ["variant", "kind", "scale"])
table = table.sort_values(order, ascending=[c != "variant_n_vertices" for c in order], kind="stable")
MEASURES = ["max_abs", "rms", "rms_support", "iou", "correlation", "transfer", "same"]
markdown = table[list(dict.fromkeys([*own, "kind", "scale", *MEASURES]))]
write_table(table, snakemake.output.csv)  # noqa: F821
with atomic_path(snakemake.output.md) as tmp:  # noqa: F821
    Path(tmp).write_text(markdown.to_markdown(index=False, floatfmt=".3g") + "\n")

fig = Figure(figsize=(10, 7))
axes = fig.subplots(2, 2, sharex=True)
for col, kind in enumerate(["prebiharmonic", "biharmonic"]):
    part = table[table.kind == kind]
    for r, (measure, label) in enumerate([("rms_support", "RMS difference on the supports"),
                                          ("max_abs", "max |difference|")]):
        ax = axes[r, col]
        first = None
        for key, group in part.groupby(lines, sort=False):
            key = key if isinstance(key, tuple) else (key,)
            group = group.sort_values(x)
            name = ", ".join(f"{c} {v:g}" if isinstance(v, float) else str(v)
                             for c, v in zip(lines, key))
            first = first or name
            ax.plot(group[x], np.maximum(group[measure], 1e-16), marker="o", label=name)
            if experiment == "partial":
                out = group[group.support_outside_part > 0]
                ax.scatter(out[x], np.maximum(out[measure], 1e-16), marker="x", color="black",
                           zorder=3, label="support crosses the cut" if name == first else None)
        ax.set_yscale("log")
        ax.grid(True, which="both", alpha=0.3)
        ax.set_ylabel(label)
        if r == 0:
            ax.set_title(f"{'P' if kind == 'prebiharmonic' else 'B'}_t ({experiment})")
        if r == 1:
            ax.set_xlabel({"sigma": "noise sigma / mean edge length",
                           "variant_n_vertices": "vertices of the decimated mesh",
                           "scale": "t / t_max (original)"}[x])
        if x in ("scale", "variant_n_vertices"):
            ax.set_xscale("log")
axes[0, 1].legend(fontsize=7)
fig.suptitle(f"Kernel on the variant against the original ({'; '.join(table.transfer.unique())}); "
             "kernels are 1 at y", fontsize=10)
save_figure(fig, snakemake.output.plot)  # noqa: F821
log.info("%d rows", len(table))

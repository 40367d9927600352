"""Rule robustness_variant: one variant of a mesh, its kernels, and their differences from the
original's kernels (one shard of a robustness table).

The shard (from rules/robustness.smk) names the variant and how to compare: at the same scale
t / t_max or the same budget t, on which mesh, and by which transfer.
"""

import numpy as np
import pandas as pd

from msk import variants
from msk.certificate import SUPPORT_TOL
from msk.repro.robustness import save_family, support_outside, variant_family
from msk.repro.workflow import load_kernel, load_saved_mesh, start_log, write_table

log = start_log(snakemake)  # noqa: F821
shard = snakemake.params.shard  # noqa: F821
spec = shard["variant"]
original = load_saved_mesh(snakemake.input.mesh)  # noqa: F821
references = [load_kernel(path) for path in snakemake.input.references]  # noqa: F821
y = shard["y"]


def make_variant():
    kind = spec["type"]
    if kind == "noise":
        return variants.noisy(original, spec["sigma"], seed=spec["seed"], direction=spec["direction"])
    if kind == "decimate":
        # face orders tried until one gives a valid mesh: on the paper config's 50K bunny, the
        # first five orders all left duplicate faces at 28K vertices (the sixth did not)
        seeds = range(spec["seed"], spec["seed"] + 12)
        return variants.first_valid_decimation(original, spec["n_vertices"], seeds)
    if kind == "pose":
        return variants.human_pose(spec["pose"])
    if kind == "bend":
        return variants.bent(original, angle_deg=spec["angle_deg"])
    if kind == "rigid":
        return variants.rigid(original, seed=spec["seed"])
    if kind == "scale":
        return variants.scaled(original, spec["factor"])
    if kind == "submesh":
        # the union of the supports at scale `around`, with its 2-ring: the exact partial model
        around = [values for values, meta in references if np.isclose(meta["scale"], spec["around"])]
        support = np.any([np.abs(v) > SUPPORT_TOL for v in around], axis=0)
        return variants.submesh_around(original, support, spec["rings"])
    if kind == "cut":
        # remeshed at the part's own mean edge length, so that only the connectivity changes
        plain = variants.plane_cut(original, spec["normal"], spec["offset"], keep=spec["keep"])
        return variants.plane_cut(original, spec["normal"], spec["offset"], keep=spec["keep"],
                                  remesh=True, target_edge=plain.mesh.mean_edge_length)
    raise ValueError(f"unknown variant type {kind!r}")


variant = make_variant()
log.info("%s: %d vertices (original %s, %d)", variant.description, variant.mesh.n_vertices,
         original.name, original.n_vertices)
rows, family = variant_family(original, references, variant, y, same=shard["same"], on=shard["on"],
                              by=shard["by"], support_tol=shard["support_tol"])
w = snakemake.wildcards  # noqa: F821
table = pd.DataFrame(rows)
table.insert(0, "variant", w.variant)
table.insert(1, "mesh", original.name)
table.insert(2, "description", variant.description)
table["same"] = "t / t_max" if shard["same"] == "scale" else "t"
for key in ("median", "p95", "max"):
    table[f"edge_distortion_{key}"] = (variant.distortion or {}).get(key, np.nan)
if w.experiment == "partial":
    table["support_outside_part"] = [support_outside(original, values, variant.mesh)
                                     for values, _ in references]
if w.experiment == "noise":
    table["sigma"], table["direction"] = spec["sigma"], spec["direction"]
for row in rows:
    log.info("%s scale %.3g: max %.2e rms %.2e iou %.3f corr %.5f (%s)", row["kind"], row["scale"],
             row["max_abs"], row["rms"], row["iou"], row["correlation"], row["solver"])
write_table(table, snakemake.output.csv)  # noqa: F821
save_family(snakemake.output.family, variant.mesh, family,  # noqa: F821
            [meta["scale"] for _, meta in references])

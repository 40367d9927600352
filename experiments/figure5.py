"""Rule figure5: the paper's Figure 5, original and variant side by side: noise, tessellation,
near-isometric deformation, partial model.

Both images of a row are drawn on the fixed legend [-1, 1] (the kernels are 1 at y) with the same
view; for the partial model the original is shown on the region the part covers, so that both
are framed alike.
"""

import numpy as np
import pandas as pd

from msk.datasets import DATASETS
from msk.render import figure_grid, render
from msk.repro.robustness import load_family
from msk.repro.workflow import load_kernel, load_saved_mesh, start_log
from msk.transfer import closest_points

log = start_log(snakemake)  # noqa: F821
size = (snakemake.params.size, snakemake.params.size)  # noqa: F821
LETTER = {"prebiharmonic": "P", "biharmonic": "B"}
images, titles = [], []
for panel, mesh_path, ref_path, family_path in zip(snakemake.params.panels,  # noqa: F821
                                                   snakemake.input.meshes,  # noqa: F821
                                                   snakemake.input.references,  # noqa: F821
                                                   snakemake.input.families):  # noqa: F821
    original = load_saved_mesh(mesh_path)
    f, meta = load_kernel(ref_path)
    variant, family = load_family(family_path)
    g = next(k for k in family if k["kind"] == panel["kind"]
             and np.isclose(k["reference_scale"], panel["scale"]))
    rows = pd.read_csv(family_path.removesuffix(".npz") + ".csv")
    row = rows[(rows.kind == panel["kind"]) & np.isclose(rows.scale, panel["scale"])].iloc[0]
    shown, y = original, meta["y"]
    if panel["experiment"] == "partial":
        # the original's faces on the part's region (every corner within half an edge of it)
        _, _, distance = closest_points(variant, original.V)
        near = distance <= 0.5 * original.mean_edge_length
        shown, kept = original.submesh(near[original.F].all(axis=1))
        f = f[kept]
        y = int(np.flatnonzero(kept == y)[0])
    entry = DATASETS.get(original.name.split("-sub")[0])
    view = {"view": entry.view, "up": entry.up} if entry else {}
    if "view" in panel:
        view["view"] = panel["view"]
    letter = LETTER[panel["kind"]]
    # one legend and one set of isoline levels for the pair
    levels = (min(f.min(), g["values"].min()), max(f.max(), g["values"].max()))
    images.append(render(shown, f, size=size, scale_to_max=False, isoline_range=levels, markers=[y],
                         **view))
    titles.append(f"{panel['experiment']}: {original.name}, {letter} at {panel['scale']:g} t_max")
    images.append(render(variant, g["values"], size=size, scale_to_max=False, isoline_range=levels,
                         markers=[g["y"]], **view))
    titles.append(f"{panel['variant']}: RMS {row.rms_support:.3f}, max {row.max_abs:.2f}")
    log.info("%s %s: %d -> %d vertices, rms on the support %.3g, max %.3g", panel["experiment"],
             panel["variant"], original.n_vertices, variant.n_vertices, row.rms_support, row.max_abs)
figure_grid(images, titles, ncols=2, path=snakemake.output[0])  # noqa: F821

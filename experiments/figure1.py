"""Rule figure1: B_t on one shape at six scales up to t_max (the paper's Figure 1), and its supports."""

import pandas as pd

from msk.certificate import SUPPORT_TOL
from msk.datasets import DATASETS
from msk.render import figure_grid, render
from msk.repro.workflow import load_kernel, load_saved_mesh, start_log, write_table

log = start_log(snakemake)  # noqa: F821
mesh = load_saved_mesh(snakemake.input.mesh)  # noqa: F821
entry = DATASETS[mesh.name]
size = snakemake.params.size  # noqa: F821
images, titles, rows = [], [], []
for path in snakemake.input.kernels:  # noqa: F821
    values, meta = load_kernel(path)
    images.append(render(mesh, values, view=entry.view, up=entry.up, size=(size, size),
                         markers=[meta["y"]]))
    titles.append(f"t = {meta['scale']:.3g} t_max")
    support = abs(values) > SUPPORT_TOL
    rows.append({"mesh": mesh.name, "kind": meta["kind"], "y": meta["y"], "scale": meta["scale"],
                 "t": meta["t"], "t_max": meta["t_max"], "solver": meta["solver"],
                 "support_vertices": int(support.sum()),
                 "support_area_fraction": float(mesh.vertex_areas[support].sum() / mesh.area),
                 "min_value": float(values.min()), "kkt_worst": meta["certificate"]["worst"],
                 "seconds": meta["seconds"]})
    log.info("%s", rows[-1])
figure_grid(images, titles, ncols=len(images), path=snakemake.output.figure)  # noqa: F821
write_table(pd.DataFrame(rows), snakemake.output.csv)  # noqa: F821

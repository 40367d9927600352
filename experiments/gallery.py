"""Rule gallery: every data set of the config, shaded, from its preferred view, in one figure."""

from msk.datasets import DATASETS
from msk.render import figure_grid, render
from msk.repro.workflow import load_saved_mesh, start_log

log = start_log(snakemake)  # noqa: F821
size = snakemake.params.size  # noqa: F821
images, titles = [], []
for path in snakemake.input:  # noqa: F821
    mesh = load_saved_mesh(path)
    entry = DATASETS[mesh.name]
    images.append(render(mesh, view=entry.view, up=entry.up, size=(size, size)))
    titles.append(f"{mesh.name} ({mesh.n_vertices:,} v)")
    log.info("rendered %s", mesh.name)
figure_grid(images, titles, ncols=min(5, len(images)), path=snakemake.output[0])  # noqa: F821

"""Rule figure4: P_t and B_t on several models at several scales (the paper's Figure 4)."""

from msk.datasets import DATASETS
from msk.render import figure_grid, render
from msk.repro.workflow import load_kernel, load_saved_mesh, start_log

log = start_log(snakemake)  # noqa: F821
size = snakemake.params.size  # noqa: F821
meshes = {}
images, titles = [], []
for path in snakemake.input.kernels:  # noqa: F821
    name = path.split("/")[-2]
    if name not in meshes:
        meshes[name] = load_saved_mesh(next(p for p in snakemake.input.meshes  # noqa: F821
                                            if p.endswith(f"/{name}.npz")))
    mesh, entry = meshes[name], DATASETS[name]
    values, meta = load_kernel(path)
    images.append(render(mesh, values, view=entry.view, up=entry.up, size=(size, size),
                         markers=[meta["y"]]))
    letter = "P" if meta["kind"] == "prebiharmonic" else "B"
    titles.append(f"{name}: {letter}, t = {meta['scale']:.3g} t_max")
    log.info("%s %s scale %s solver %s", name, meta["kind"], meta["scale"], meta["solver"])
figure_grid(images, titles, ncols=len(snakemake.params.scales), path=snakemake.output[0])  # noqa: F821

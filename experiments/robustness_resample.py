"""Rule resampled_mesh: ``<data set>-sub<n>``, the data set refined by butterfly subdivision
(pymeshlab; it keeps the original vertices and places the new ones on a smooth surface through
them) until it has at least n vertices, then decimated (fast_simplification) to about n: a finer
tessellation of the same shape, the top of the tessellation sweep in the paper config (the paper
goes from 50K to 5K vertices). Midpoint subdivision would keep the surface exactly, but its new
vertices lie on the old edges and quadric decimation turns those into zero-area faces."""

from msk import variants
from msk.datasets import load_mesh
from msk.mesh import Mesh
from msk.repro.workflow import save_mesh, start_log

log = start_log(snakemake)  # noqa: F821
base, n = snakemake.wildcards.base, int(snakemake.wildcards.n)  # noqa: F821
original = load_mesh(base)
fine = variants.subdivided(original, n, scheme="butterfly")
log.info("%s", fine.description)
mesh = fine.mesh
if mesh.n_vertices > 1.01 * n:
    coarse = variants.decimated(mesh, n, seed=0)
    log.info("%s", coarse.description)
    mesh = coarse.mesh
save_mesh(snakemake.output[0], Mesh(mesh.V, mesh.F, name=f"{base}-sub{n}"))  # noqa: F821
log.info("%d vertices, area %.6g (%s: %.6g)", mesh.n_vertices, mesh.area, base, original.area)

"""Rule kernel: one kernel column K_t(., y) on a prepared mesh, cached as .npz."""

from msk.kernel import kernel
from msk.repro.workflow import load_saved_mesh, save_kernel, start_log

log = start_log(snakemake)  # noqa: F821
w = snakemake.wildcards  # noqa: F821
mesh = load_saved_mesh(snakemake.input[0])  # noqa: F821
k = kernel(mesh, int(w.y), w.kind, scale=float(w.scale), solver=snakemake.params.solver)  # noqa: F821
log.info("%s y=%d scale=%s t=%.6g solver=%s %.2f s support=%d worst KKT residual %.2e",
         k.kind, k.y, w.scale, k.t, k.solver, k.seconds, k.support.sum(), k.certificate.worst)
save_kernel(snakemake.output[0], k)  # noqa: F821

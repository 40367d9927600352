"""Rule kernel: one kernel column K_t(., y) on a prepared mesh, cached as .npz."""

from msk.repro.kernel_tables import kernel_main

kernel_main(snakemake)  # noqa: F821 (snakemake is injected by the script directive)

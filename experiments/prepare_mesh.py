"""Rule prepare_mesh: load a data set by name with the run's Laplacian, validate it, store it."""

from msk.repro.kernel_tables import prepare_mesh_main

prepare_mesh_main(snakemake)  # noqa: F821 (snakemake is injected by the script directive)

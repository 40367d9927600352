"""Rule export_mesh: a data set written to a mesh file."""

from msk.repro.kernel_tables import export_mesh_main

export_mesh_main(snakemake)  # noqa: F821 (snakemake is injected by the script directive)

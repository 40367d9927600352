"""Rule hard_mesh: every method of msk on one mesh of the corpus of hard meshes."""

from msk.repro.hard_meshes import hard_mesh_main

hard_mesh_main(snakemake)  # noqa: F821 (snakemake is injected by the script directive)

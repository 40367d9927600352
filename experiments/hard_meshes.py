"""Rule hard_meshes: every method of msk on each mesh of the corpus of hard meshes."""

from msk.repro.hard_meshes import hard_meshes_main

hard_meshes_main(snakemake)  # noqa: F821 (snakemake is injected by the script directive)

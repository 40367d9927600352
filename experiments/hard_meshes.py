"""Rule hard_meshes: the tables of the corpus of hard meshes (rule hard_mesh) in one."""

from msk.repro.hard_meshes import hard_meshes_main

hard_meshes_main(snakemake)  # noqa: F821 (snakemake is injected by the script directive)

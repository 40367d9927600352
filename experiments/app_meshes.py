"""Rule app_meshes: the shape pairs of the correspondence experiment, and their landmarks."""

from msk.repro.applications import app_meshes_main

app_meshes_main(snakemake)  # noqa: F821 (snakemake is injected by the script directive)

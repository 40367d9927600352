"""Rule app_descriptors: the multiscale descriptors of one shape for one kind, unnormalised."""

from msk.repro.applications import app_descriptors_main

app_descriptors_main(snakemake)  # noqa: F821 (snakemake is injected by the script directive)

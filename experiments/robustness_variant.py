"""Rule robustness_variant: one variant of a mesh, its kernels, and their differences from the original's."""

from msk.repro.robustness import robustness_variant_main

robustness_variant_main(snakemake)  # noqa: F821 (snakemake is injected by the script directive)

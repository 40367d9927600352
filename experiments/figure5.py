"""Rule figure5: original and variant side by side (noise, tessellation, deformation, part): Figure 5."""

from msk.repro.figures import figure5_main

figure5_main(snakemake)  # noqa: F821 (snakemake is injected by the script directive)

"""Rule figure4: P_t and B_t on one model at several scales (one image of the paper's Figure 4)."""

from msk.repro.figures import figure4_main

figure4_main(snakemake)  # noqa: F821 (snakemake is injected by the script directive)

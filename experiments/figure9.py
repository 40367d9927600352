"""Rule figure9: dense maps from two landmarks drawn as in the paper's Figure 9."""

from msk.repro.figures import figure9_main

figure9_main(snakemake)  # noqa: F821 (snakemake is injected by the script directive)

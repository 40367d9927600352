"""Rule figure6 (C12): the heat kernel beside P_t and B_t of the same support area (paper Figure 6)."""

from msk.repro.figures import figure6_main

figure6_main(snakemake)  # noqa: F821 (snakemake is injected by the script directive)

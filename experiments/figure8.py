"""Rule figure8: how well descriptor curves for one landmark z tell points apart (Figure 8)."""

from msk.repro.figures import figure8_main

figure8_main(snakemake)  # noqa: F821 (snakemake is injected by the script directive)

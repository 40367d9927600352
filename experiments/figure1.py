"""Rule figure1: B_t on one shape at several scales up to t_max (the paper's Figure 1), and its supports."""

from msk.repro.figures import figure1_main

figure1_main(snakemake)  # noqa: F821 (snakemake is injected by the script directive)

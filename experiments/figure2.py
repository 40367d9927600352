"""Rule figure2: P_t and B_t in 1D at two budgets t and 2t (the paper's Figure 2), and the C10 check."""

from msk.repro.figures import figure2_main

figure2_main(snakemake)  # noqa: F821 (snakemake is injected by the script directive)

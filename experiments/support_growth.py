"""Rule support_growth (C1, C2): supports over a grid of t, and growth from t to t (1 + eps)."""

from msk.repro.kernel_tables import support_growth_main

support_growth_main(snakemake)  # noqa: F821 (snakemake is injected by the script directive)

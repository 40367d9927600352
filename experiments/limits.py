"""Rule limits (C3, C4): the whole-mesh QP at and just above t_max against the closed-form limits."""

from msk.repro.kernel_tables import limits_main

limits_main(snakemake)  # noqa: F821 (snakemake is injected by the script directive)

"""Rule solver_agreement (C7, C9): every solver on the same kernels; the exact vs nonneg form of P_t."""

from msk.repro.kernel_tables import solver_agreement_main

solver_agreement_main(snakemake)  # noqa: F821 (snakemake is injected by the script directive)

"""Rule check_verdicts: fail if a claim's verdict is worse than in a baseline report (CI)."""

from msk.repro.report import check_main

check_main(snakemake)  # noqa: F821

"""Rule html_report: the reader's page (results/index.html), claims first, then figures and tables."""

from msk.repro.html_report import main

main(snakemake)  # noqa: F821 (snakemake is injected by the script directive)

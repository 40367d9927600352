"""Rule report: each claim of the paper beside what the tables measured, with a verdict by code."""

from msk.repro.report import main

main(snakemake)  # noqa: F821

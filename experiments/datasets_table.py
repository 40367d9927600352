"""Rule datasets_table: one row per mesh with sizes, area and topology."""

from msk.repro.kernel_tables import datasets_table_main

datasets_table_main(snakemake)  # noqa: F821 (snakemake is injected by the script directive)

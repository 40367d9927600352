"""Rule robustness_table: the shards of one robustness experiment in one table, and its plot."""

from msk.repro.robustness import robustness_table_main

robustness_table_main(snakemake)  # noqa: F821 (snakemake is injected by the script directive)

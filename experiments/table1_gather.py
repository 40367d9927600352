"""Rule table1_gather: Table 1 from the per-mesh timings, beside the paper's, and its log-log plot."""

from msk.repro.table1 import gather_main

gather_main(snakemake)  # noqa: F821

"""Rule table1_time: every Table 1 method on one mesh, in this one process (one job per mesh)."""

from msk.repro.table1 import time_main

time_main(snakemake)  # noqa: F821

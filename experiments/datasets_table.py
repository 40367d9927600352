"""Rule datasets_table: one row per mesh with sizes, area and topology."""

import pandas as pd

from msk.repro.workflow import load_saved_mesh, start_log, write_table

log = start_log(snakemake)  # noqa: F821
rows = [load_saved_mesh(path).summary() for path in snakemake.input]  # noqa: F821
write_table(pd.DataFrame(rows), snakemake.output.csv, snakemake.output.md)  # noqa: F821
log.info("%d meshes", len(rows))

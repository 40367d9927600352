"""Rule prepare_mesh: load a data set by name, validate it, store V and F."""

import msk
from msk.repro.workflow import save_mesh, start_log

log = start_log(snakemake)  # noqa: F821 (snakemake is injected by the script directive)
mesh = msk.load_mesh(snakemake.wildcards.name)  # noqa: F821
log.info("%r", mesh)
save_mesh(snakemake.output[0], mesh)  # noqa: F821

"""Rule provenance: commit, config, date, machine and versions beside results/ and paper_figures/."""

from msk.repro.workflow import provenance, start_log, write_json

log = start_log(snakemake)  # noqa: F821
record = provenance(dict(snakemake.params.config))  # noqa: F821
for path in snakemake.output:  # noqa: F821
    write_json(path, record)
log.info("commit %s", record["commit"])

"""Rule provenance: commit, config, date, machine and versions beside results/ and paper_figures/."""

from msk.repro.workflow import provenance_main

provenance_main(snakemake)  # noqa: F821

"""Rule gallery: every data set of the config, shaded, from its preferred view, in one figure."""

from msk.repro.figures import gallery_main

gallery_main(snakemake)  # noqa: F821 (snakemake is injected by the script directive)

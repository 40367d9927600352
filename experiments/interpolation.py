"""Rule interpolation: RBF interpolation with kernel columns on a sphere (C13), and Figure 7."""

from msk.repro.applications import interpolation_main

interpolation_main(snakemake)  # noqa: F821 (snakemake is injected by the script directive)

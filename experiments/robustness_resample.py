"""Rule resampled_mesh: <data set>-sub<n>, the data set subdivided, then decimated to about n vertices."""

from msk.repro.robustness import resampled_mesh_main

resampled_mesh_main(snakemake)  # noqa: F821 (snakemake is injected by the script directive)

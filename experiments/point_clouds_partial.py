"""Rule point_clouds_partial: a point cloud cut by a plane against the whole cloud."""

from msk.repro.point_clouds import point_clouds_partial_main

point_clouds_partial_main(snakemake)  # noqa: F821 (snakemake is injected by the script directive)

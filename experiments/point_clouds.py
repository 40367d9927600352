"""Rule point_clouds: kernels on point clouds of a mesh against the mesh's, and noise on the points."""

from msk.repro.point_clouds import point_clouds_main

point_clouds_main(snakemake)  # noqa: F821 (snakemake is injected by the script directive)
